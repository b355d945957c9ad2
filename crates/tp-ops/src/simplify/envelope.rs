//! The two-sided distance test of a collapse, conservative both ways.
//!
//! - Every point of a new triangle lies within `delta` of the reference
//!   surface: the triangle is cut into pieces until, for each piece, the
//!   reference's exact distance at its centroid plus the piece's radius
//!   around it is at most `delta` (distance is 1-Lipschitz).
//! - Every point of the reference lies within `delta` of the output: the
//!   reference is cut into pieces (its triangles at first), each owned by
//!   one output triangle with all three of its corners within `delta` of
//!   that triangle. Distance to a triangle is convex, so the whole piece is
//!   then within `delta` of it.

use tp_field::mesh_sdf::closest_on_triangle;
use tp_field::tp_mesh::EdgeMap;
use tp_field::{DVec3, Mesh, MeshSdf};

use super::height::{height_bound, Walk};

/// How far the reference's distance is trusted: `delta` shrunk by a
/// rounding margin relative to the scale of the coordinates.
pub(super) fn trusted(delta: f64, scale: f64) -> f64 {
    delta * (1.0 - 1e-9) - 1e-12 * scale
}

/// Distance from `p` to the closed triangle `t`.
pub(super) fn to_triangle(p: DVec3, t: &[DVec3; 3]) -> f64 {
    p.distance(closest_on_triangle(p, t[0], t[1], t[2]).0)
}

/// The largest distance from a corner of `piece` to triangle `t`: the
/// largest distance from any point of `piece` to `t`.
pub(super) fn piece_to_triangle(piece: &[DVec3; 3], t: &[DVec3; 3]) -> f64 {
    piece.iter().map(|&p| to_triangle(p, t)).fold(0.0, f64::max)
}

/// The largest distance from a corner of `piece` (so from any point of
/// it) to triangle `t`, if it is at most `delta`; stops at the first corner
/// farther.
pub(super) fn piece_within(piece: &[DVec3; 3], t: &[DVec3; 3], delta: f64) -> Option<f64> {
    let mut far = 0.0f64;
    for &p in piece {
        far = far.max(to_triangle(p, t));
        if far > delta {
            return None;
        }
    }
    Some(far)
}

/// The largest distance from a point of triangle `new` to triangle `old`
/// is at most this: the map between them by barycentric coordinates moves
/// no point farther than its farthest-moved corner (corners paired in
/// order, whatever the edit).
pub(super) fn shift(old: &[DVec3; 3], new: &[DVec3; 3]) -> f64 {
    (0..3).map(|i| old[i].distance(new[i])).fold(0.0, f64::max)
}

/// The four triangles of `t` split at its edges' midpoints.
pub(super) fn split4(t: &[DVec3; 3]) -> [[DVec3; 3]; 4] {
    let [a, b, c] = *t;
    let (ab, bc, ca) = ((a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5);
    [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
}

/// At most this many distance queries per triangle before it is refused
/// (or, when measuring, its bound taken as it stands).
const MAX_QUERIES: usize = 512;

/// The reference surface: its triangles, their exact distance, and each
/// triangle's neighbours across its three sides (`u32::MAX` where a side
/// does not have exactly one other triangle).
pub(super) struct Reference<'a> {
    pub(super) mesh: &'a Mesh,
    pub(super) sdf: &'a MeshSdf,
    pub(super) across: Vec<[u32; 3]>,
}

impl<'a> Reference<'a> {
    pub(super) fn new(mesh: &'a Mesh, sdf: &'a MeshSdf) -> Self {
        let mut across = vec![[u32::MAX; 3]; mesh.triangle_count()];
        let edges = EdgeMap::new(mesh);
        for e in edges.iter() {
            if let [a, b] = edges.sides(e) {
                across[a.triangle as usize][a.slot as usize] = b.triangle;
                across[b.triangle as usize][b.slot as usize] = a.triangle;
            }
        }
        Reference { mesh, sdf, across }
    }

    /// The distance from `p` to the surface, the triangle nearest `p` and
    /// its index.
    fn closest(&self, p: DVec3) -> (f64, [DVec3; 3], u32) {
        let c = self.sdf.closest(p);
        (
            c.distance,
            self.mesh.triangle(c.triangle as usize),
            c.triangle,
        )
    }
}

/// A bound at most `delta` on the distance from every point of `t` to the
/// reference surface, or `None` when none is found (conservatively:
/// `None` may be wrong, a bound is not). `local` are triangles with known
/// bounds (the ones `t` replaces). `seed` is a reference triangle near `t`
/// (a hint: the heights' walk starts there, and leaves the triangle under
/// `t`'s centroid in it). Pieces of `t` are refined until their bound is
/// at most `delta`; `None` once some point is proven farther (or the query
/// budget runs out above it).
pub(super) fn triangle_within(
    reference: &Reference<'_>,
    t: &[DVec3; 3],
    local: &[([DVec3; 3], f64)],
    delta: f64,
    stack: &mut Vec<[DVec3; 3]>,
    walk: &mut Walk,
    seed: &mut u32,
) -> Option<f64> {
    // First by heights over the reference near `seed`, without a query.
    if let Some(h) = height_bound(reference, t, seed, delta, walk) {
        return Some(h);
    }
    stack.clear();
    stack.push(*t);
    let r0 = t
        .iter()
        .map(|&p| p.distance((t[0] + t[1] + t[2]) / 3.0))
        .fold(0.0, f64::max);
    let (mut queries, mut seen, mut bound) = (0, 0.0f64, 0.0f64);
    while let Some(piece) = stack.pop() {
        // First without a query: through a triangle `s` whose own bound
        // `b` is known, every point is within its distance to `s` plus `b`.
        let mut through = f64::INFINITY;
        for (s, b) in local {
            // The same minimum as over every corner and triangle, skipping
            // a triangle once a corner shows it cannot beat the best.
            let mut far = *b;
            for &p in &piece {
                far = far.max(to_triangle(p, s) + b);
                if far >= through {
                    break;
                }
            }
            through = through.min(far);
        }
        if through <= delta {
            bound = bound.max(through);
            continue;
        }
        let c = (piece[0] + piece[1] + piece[2]) / 3.0;
        let r = piece.iter().map(|&p| p.distance(c)).fold(0.0, f64::max);
        let (d, near, mut id) = reference.closest(c);
        queries += 1;
        seen = seen.max(d);
        if d - r > delta {
            return None;
        }
        // Two upper bounds: the Lipschitz one, and the farthest corner
        // from the reference triangle nearest the centroid (distance to one
        // triangle is convex).
        let upper = (d + r).min(piece_to_triangle(&piece, &near)).min(through);
        if upper <= delta.max(seen) || queries >= MAX_QUERIES || r <= 1e-6 * r0 {
            if upper > delta {
                return None;
            }
            bound = bound.max(upper);
            continue;
        }
        if let Some(h) = height_bound(reference, &piece, &mut id, delta, walk) {
            bound = bound.max(h);
            continue;
        }
        stack.extend(split4(&piece));
    }
    Some(bound)
}

/// A piece of a triangle by its distance bound, for [`bound_farthest`].
struct Bounded {
    upper: f64,
    piece: [DVec3; 3],
}

impl PartialEq for Bounded {
    fn eq(&self, o: &Self) -> bool {
        self.upper.total_cmp(&o.upper).is_eq()
    }
}
impl Eq for Bounded {}
impl PartialOrd for Bounded {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Bounded {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.upper.total_cmp(&o.upper)
    }
}

/// An upper bound on the largest distance from a point of `t` to the
/// reference surface, refined best first (the piece with the largest bound
/// is halved) until it is at most `floor` (nothing to gain: a larger bound
/// is already known elsewhere), within `slack` of the largest distance
/// seen, or `max_queries` distance queries are spent.
pub(super) fn bound_farthest(
    reference: &Reference<'_>,
    t: &[DVec3; 3],
    floor: f64,
    slack: f64,
    max_queries: usize,
) -> f64 {
    let bounded = |piece: [DVec3; 3]| {
        let c = (piece[0] + piece[1] + piece[2]) / 3.0;
        let r = piece.iter().map(|&p| p.distance(c)).fold(0.0, f64::max);
        let (d, near, _) = reference.closest(c);
        let upper = (d + r).min(piece_to_triangle(&piece, &near));
        (Bounded { upper, piece }, d)
    };
    let mut heap = std::collections::BinaryHeap::new();
    let (first, mut seen) = bounded(*t);
    heap.push(first);
    let mut queries = 1;
    while let Some(top) = heap.peek() {
        if top.upper <= floor.max(seen + slack) || queries + 4 > max_queries {
            return top.upper;
        }
        let top = heap.pop().expect("peeked");
        for half in split4(&top.piece) {
            let (b, d) = bounded(half);
            seen = seen.max(d);
            heap.push(b);
            queries += 1;
        }
    }
    seen
}
