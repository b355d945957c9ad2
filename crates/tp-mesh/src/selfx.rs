//! Exact tests for self-intersections of a triangle mesh (two triangles
//! meeting other than along the vertices and edges they share), with
//! `robust`'s adaptive orientation predicates.
//!
//! Pseudonormal signs are correct only for meshes without them; a mesh that
//! is a closed oriented manifold combinatorially but self-intersects gets
//! the winding-number sign instead (see `tp_field::MeshSdf`).

use glam::DVec3;

use crate::exact::QuickPlane;
use robust::{orient2d, orient3d, Coord, Coord3D};

fn c3(p: DVec3) -> Coord3D<f64> {
    Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// `robust::orient3d` on `DVec3`s: positive when `d` is below the plane of
/// `a, b, c` (where they appear clockwise), zero exactly when coplanar.
pub(crate) fn o3(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> f64 {
    orient3d(c3(a), c3(b), c3(c), c3(d))
}

/// The two axes of the coordinate plane onto which the triangle projects
/// best (its normal's largest component dropped).
fn plane_axes(a: DVec3, b: DVec3, c: DVec3) -> (usize, usize) {
    let n = (b - a).cross(c - a).abs();
    if n.x >= n.y && n.x >= n.z {
        (1, 2)
    } else if n.y >= n.z {
        (2, 0)
    } else {
        (0, 1)
    }
}

fn o2(a: DVec3, b: DVec3, c: DVec3, (u, v): (usize, usize)) -> f64 {
    let p = |x: DVec3| Coord { x: x[u], y: x[v] };
    orient2d(p(a), p(b), p(c))
}

/// Whether two coplanar triangles' interiors overlap (strictly: touching
/// along edges or at points does not count; a fan of triangles around a
/// vertex of a flat face is not an intersection).
fn coplanar_overlap(t: &[DVec3; 3], s: &[DVec3; 3]) -> bool {
    let axes = plane_axes(t[0], t[1], t[2]);
    let ot = o2(t[0], t[1], t[2], axes).signum();
    let os = o2(s[0], s[1], s[2], axes).signum();
    if ot == 0.0 || os == 0.0 {
        return false;
    }
    // Strictly inside: on the inner side of all three edges.
    let inside = |p: DVec3, q: &[DVec3; 3], o: f64| {
        (0..3).all(|i| o2(q[i], q[(i + 1) % 3], p, axes) * o > 0.0)
    };
    // Proper crossing of two segments.
    let cross = |a: DVec3, b: DVec3, c: DVec3, d: DVec3| {
        let (s1, s2) = (o2(a, b, c, axes), o2(a, b, d, axes));
        let (s3, s4) = (o2(c, d, a, axes), o2(c, d, b, axes));
        s1 * s2 < 0.0 && s3 * s4 < 0.0
    };
    if (0..3).any(|i| inside(t[i], s, os) || inside(s[i], t, ot)) {
        return true;
    }
    if (0..3).any(|i| (0..3).any(|j| cross(t[i], t[(i + 1) % 3], s[j], s[(j + 1) % 3]))) {
        return true;
    }
    // Identical triangles (or one inside the other touching the boundary):
    // the centroid of one strictly inside the other.
    let ct = (t[0] + t[1] + t[2]) / 3.0;
    let cs = (s[0] + s[1] + s[2]) / 3.0;
    inside(ct, s, os) || inside(cs, t, ot)
}

/// Whether the closed segment `pq` meets the closed triangle `t`, for a
/// segment not in the triangle's plane.
fn segment_meets(p: DVec3, q: DVec3, t: &[DVec3; 3]) -> bool {
    let (sp, sq) = (o3(t[0], t[1], t[2], p), o3(t[0], t[1], t[2], q));
    if sp * sq > 0.0 || (sp == 0.0 && sq == 0.0) {
        return false;
    }
    let s: [f64; 3] = std::array::from_fn(|i| o3(p, q, t[i], t[(i + 1) % 3]));
    s.iter().all(|&x| x >= 0.0) || s.iter().all(|&x| x <= 0.0)
}

/// Whether triangles `t` and `s` (non-degenerate) intersect other than in
/// the vertices they share (vertices are shared when their coordinates are
/// equal) and the edge between two shared vertices.
#[must_use]
pub fn triangles_intersect(t: &[DVec3; 3], s: &[DVec3; 3]) -> bool {
    let mut shared = [(0usize, 0usize); 3];
    let mut n = 0;
    for (i, p) in t.iter().enumerate() {
        for (j, q) in s.iter().enumerate() {
            if p == q && n < 3 {
                shared[n] = (i, j);
                n += 1;
            }
        }
    }
    // Quick rejections in floating point where the sides are certain (each
    // implies the exact test's answer below).
    let mut others = [DVec3::ZERO; 3];
    let mut no = 0;
    for (j, &q) in s.iter().enumerate() {
        if shared[..n].iter().all(|&(_, sj)| sj != j) {
            others[no] = q;
            no += 1;
        }
    }
    if n < 3 && QuickPlane::new(t).one_side(&others[..no]) {
        return false;
    }
    if n == 0 && QuickPlane::new(s).one_side(t) {
        return false;
    }
    // Sides of s's vertices with respect to t's plane; a shared vertex is
    // on it exactly (not computed: an exact zero is the predicates' slowest
    // case, and most tested pairs are neighbours).
    if n >= 2 {
        // Sharing an edge: they meet elsewhere only if coplanar.
        let k = (0..3).find(|&j| shared[..n].iter().all(|&(_, sj)| sj != j));
        return match k {
            Some(k) if o3(t[0], t[1], t[2], s[k]) != 0.0 => false,
            _ => coplanar_overlap(t, s),
        };
    }
    let side_s: [f64; 3] = std::array::from_fn(|j| {
        if n == 1 && shared[0].1 == j {
            0.0
        } else {
            o3(t[0], t[1], t[2], s[j])
        }
    });
    if side_s.iter().all(|&x| x == 0.0) {
        return coplanar_overlap(t, s);
    }
    let strictly_one_side = |x: &[f64]| x.iter().all(|&v| v > 0.0) || x.iter().all(|&v| v < 0.0);
    match n {
        0 => {
            if strictly_one_side(&side_s) {
                return false;
            }
            let side_t: [f64; 3] = std::array::from_fn(|i| o3(s[0], s[1], s[2], t[i]));
            if strictly_one_side(&side_t) {
                return false;
            }
            (0..3).any(|i| segment_meets(t[i], t[(i + 1) % 3], s))
                || (0..3).any(|j| segment_meets(s[j], s[(j + 1) % 3], t))
        }
        1 => {
            // Sharing v: they meet elsewhere iff an edge opposite v crosses
            // the other triangle, or an edge from v runs into it (only
            // possible if that edge lies in the other's plane).
            let (i, j) = shared[0];
            let (b, c) = (t[(i + 1) % 3], t[(i + 2) % 3]);
            let (e, f) = (s[(j + 1) % 3], s[(j + 2) % 3]);
            let v = t[i];
            let (se, sf) = (side_s[(j + 1) % 3], side_s[(j + 2) % 3]);
            if se * sf > 0.0 {
                // s meets t's plane only in v.
                return false;
            }
            let (sb, sc) = (o3(s[0], s[1], s[2], b), o3(s[0], s[1], s[2], c));
            if sb * sc > 0.0 {
                return false;
            }
            if segment_meets(b, c, s) || segment_meets(e, f, t) {
                return true;
            }
            let runs_into = |x: DVec3, side: f64, q: &[DVec3; 3], y: DVec3, z: DVec3| {
                if side != 0.0 {
                    return false;
                }
                // x in q's plane: is the direction v -> x strictly inside
                // q's angle at v (between v -> y and v -> z)?
                let axes = plane_axes(q[0], q[1], q[2]);
                let turn = o2(v, y, z, axes).signum();
                o2(v, y, x, axes) * turn > 0.0 && o2(v, x, z, axes) * turn > 0.0
            };
            runs_into(b, sb, s, e, f)
                || runs_into(c, sc, s, e, f)
                || runs_into(e, se, t, b, c)
                || runs_into(f, sf, t, b, c)
        }
        _ => unreachable!("two or more shared vertices handled above"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> [DVec3; 3] {
        [a, b, c].map(DVec3::from_array)
    }

    #[test]
    fn crossing_and_separate_triangles() {
        let t = tri([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        // Pierces t's interior.
        let s = tri([0.2, 0.2, -1.0], [0.3, 0.2, 1.0], [0.2, 0.3, 1.0]);
        assert!(triangles_intersect(&t, &s) && triangles_intersect(&s, &t));
        // Above t.
        let s = tri([0.2, 0.2, 0.1], [0.3, 0.2, 1.0], [0.2, 0.3, 1.0]);
        assert!(!triangles_intersect(&t, &s));
        // Touching t's interior with a vertex.
        let s = tri([0.2, 0.2, 0.0], [0.3, 0.2, 1.0], [0.2, 0.3, 1.0]);
        assert!(triangles_intersect(&t, &s));
    }

    #[test]
    fn shared_vertices_and_edges() {
        let t = tri([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        // A neighbour across an edge, bent: only the edge in common.
        let s = tri([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.5]);
        assert!(!triangles_intersect(&t, &s));
        // Coplanar neighbour across the edge.
        let s = tri([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]);
        assert!(!triangles_intersect(&t, &s));
        // Folded back over t (coplanar, same side of the shared edge).
        let s = tri([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.2, 0.2, 0.0]);
        assert!(triangles_intersect(&t, &s));
        // Sharing the origin only, in a fan of a flat face.
        let s = tri([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.5, 0.0]);
        assert!(!triangles_intersect(&t, &s));
        // Sharing the origin, the opposite edge crossing t (a fin folded
        // through its neighbour).
        let s = tri([0.0, 0.0, 0.0], [0.5, 0.2, -1.0], [0.2, 0.5, 1.0]);
        assert!(triangles_intersect(&t, &s));
        // Sharing the origin, leaving upwards: only the vertex.
        let s = tri([0.0, 0.0, 0.0], [0.5, 0.2, 1.0], [0.2, 0.5, 1.0]);
        assert!(!triangles_intersect(&t, &s));
    }
}
