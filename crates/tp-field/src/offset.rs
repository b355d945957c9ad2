//! [`Offset`]: a field grown or shrunk by a distance, and the surface
//! pieces of the offset of an exact distance field (issue 19).
//!
//! The set at distance `r` from a triangle mesh (a mesh plus a ball of
//! radius `r`, or minus one for `r < 0`) is made of pieces of three kinds:
//! each triangle's plane moved by `r` along its normal, a cylinder of
//! radius `|r|` around each edge that bends the right way (convex to grow,
//! concave to shrink), and a sphere of radius `|r|` around each vertex.
//! Every point at distance `|r|` has a closest point on some triangle, in
//! its inside, on an edge or at a vertex, and lies on the matching piece;
//! so these pieces, for the triangles within `|r|` of a box, list every
//! piece of the offset surface that meets the box, which is what the
//! octree's criteria need. Pieces are infinite (a plane, not the offset
//! face); crossings where the field does not vanish are filtered by the
//! criteria as for CSG.

use std::collections::BTreeMap;

use glam::{DAffine3, DVec3};

use crate::coplanar::{coincidence, collinear, Coincidence};
use crate::field::{Piece, PieceSurface, Surface};
use crate::mesh_sdf::CrossingTriangle;
use crate::{Aabb, Interval, Poly3, ScalarField};

/// `f - distance`: grows the solid by `distance` (shrinks it for a negative
/// one). Exact for exact distance fields; for a field whose surface access
/// says it is the distance to its pieces ([`Surface::is_distance`], a
/// mesh's distance field), the offset has surface access too, so it can be
/// certified.
#[derive(Clone, Debug)]
pub struct Offset<F> {
    /// The field being offset.
    pub node: F,
    /// The offset distance.
    pub distance: f64,
}

impl<F: ScalarField> Offset<F> {
    /// Whether the node is the exact distance to its pieces.
    fn node_is_distance(&self) -> bool {
        self.node.surface().is_some_and(|s| s.is_distance())
    }
}

impl<F: ScalarField> ScalarField for Offset<F> {
    fn value(&self, p: DVec3) -> f64 {
        self.node.value(p) - self.distance
    }
    fn interval(&self, b: &Aabb) -> Interval {
        self.node.interval(b) - self.distance
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        self.node.gradient(p)
    }
    fn values(&self, points: &[DVec3], out: &mut [f64]) {
        self.node.values(points, out);
        for o in &mut out[..points.len()] {
            *o -= self.distance;
        }
    }
    fn lipschitz(&self) -> Option<f64> {
        self.node.lipschitz()
    }
    fn bounds(&self) -> Option<Aabb> {
        // Shrinking keeps the solid inside the old one; growing a distance
        // field grows its bounds by the distance; other fields do not
        // promise how far their solid reaches.
        if self.distance <= 0.0 {
            self.node.bounds()
        } else if self.node_is_distance() || self.node.is_distance_outside() {
            self.node.bounds().map(|b| b.padded(self.distance))
        } else {
            None
        }
    }
    fn surface(&self) -> Option<&dyn Surface> {
        let plain = self.distance == 0.0 && self.node.surface().is_some();
        let offset = self.distance.is_finite() && self.node_is_distance();
        (plain || offset).then_some(self as &dyn Surface)
    }
}

impl<F: ScalarField> Surface for Offset<F> {
    fn pieces(&self, b: &Aabb, out: &mut Vec<Piece>) -> bool {
        let Some(node) = self.node.surface() else {
            return false;
        };
        if self.distance == 0.0 {
            return node.pieces(b, out);
        }
        offset_pieces(node, self.distance, b, out)
    }
}

/// An edge's ends and the faces (indices) on its sides.
type EdgeFaces = (DVec3, DVec3, Vec<usize>);

/// A triangle of the node with its unit outward normal.
struct Face {
    piece: Piece,
    t: [DVec3; 3],
    n: DVec3,
}

/// Exact position bits, `-0.0` as `0.0`.
fn key(p: DVec3) -> [u64; 3] {
    p.to_array().map(|x| if x == 0.0 { 0 } else { x.to_bits() })
}

/// The pieces of the set at distance `r` from `node`'s triangles that may
/// meet `b` (see the module docs); `false` when the node's pieces near `b`
/// are not all triangles in world coordinates.
fn offset_pieces(node: &dyn Surface, r: f64, b: &Aabb, out: &mut Vec<Piece>) -> bool {
    let reach = r.abs();
    let mut near = Vec::new();
    if !node.pieces(&b.padded(reach), &mut near) {
        return false;
    }
    let c = b.center();
    let rho = 0.5 * b.diagonal() * (1.0 + 1e-9);
    let mut faces = Vec::with_capacity(near.len());
    for piece in near {
        let PieceSurface::Triangle(t) = piece.surface else {
            return false;
        };
        if piece.to_local != DAffine3::IDENTITY {
            return false;
        }
        let n = (t[1] - t[0]).cross(t[2] - t[0]);
        let len = n.length();
        if !(len > 0.0 && len.is_finite()) {
            // No area: its points are on its edges, which other triangles
            // of a closed mesh hold; an open mesh's sliver is not handled.
            return false;
        }
        let n = if piece.flipped { -n / len } else { n / len };
        // A face all of whose points are nearer than `reach - rho` or
        // farther than `reach + rho` from the centre has no feature that
        // reaches: dropped (with a margin for rounding). Every face around
        // a feature that reaches is kept, so the tests below that look at
        // a feature's faces see them all.
        let (q, _) = crate::mesh_sdf::closest_on_triangle(c, t[0], t[1], t[2]);
        let far = t.iter().map(|p| p.distance(c)).fold(0.0, f64::max);
        let margin = 1e-12 * (reach + rho + c.abs().max_element());
        if q.distance(c) - margin > reach + rho || far + margin < reach - rho {
            continue;
        }
        faces.push(Face { piece, t, n });
    }
    // Which features reach distance `reach` somewhere in the ball around
    // `b` (which holds the box): their distance from the centre is within
    // `rho` of it.
    let reaches = |d: f64| d - rho <= reach && reach <= d + rho;
    let translated = |poly: Poly3, at: DVec3| Piece {
        surface: PieceSurface::Algebraic(poly),
        to_local: DAffine3::from_translation(-at),
        flipped: r < 0.0,
    };
    let corners = b.corners();
    let slack = 1e-9 * (b.diagonal() + c.abs().max_element());
    // Planes of the faces, moved by r: only above the face (a point whose
    // closest point is inside the face projects into it), so not for a
    // box wholly beyond one of the face's edges. Faces exactly in one
    // plane (a planar quad's two triangles) give it once.
    // Kept planes by their rounded normal: faces exactly in one plane fall
    // together (two that round apart only give the plane twice).
    let mut planes: BTreeMap<[i64; 3], Vec<usize>> = BTreeMap::new();
    for (k, f) in faces.iter().enumerate() {
        let [a, bb, cc] = f.t;
        let beyond = (0..3).any(|i| {
            let (p, q) = (f.t[i], f.t[(i + 1) % 3]);
            let m = (q - p).cross(f.n);
            corners.iter().all(|&x| m.dot(x - p) > slack * m.length())
        });
        if beyond {
            continue;
        }
        let (q, _) = crate::mesh_sdf::closest_on_triangle(c, a, bb, cc);
        let same = |&j: &usize| same_plane(&faces[j], f);
        let bucket = planes.entry(direction_key(f.n)).or_default();
        if (f.n.dot(c - a) - r).abs() <= rho
            && q.distance(c) - rho <= reach
            && !bucket.iter().any(same)
        {
            bucket.push(k);
            out.push(Piece {
                surface: PieceSurface::Algebraic(Poly3::linear(f.n, -f.n.dot(a) - r)),
                to_local: DAffine3::IDENTITY,
                flipped: false,
            });
        }
    }
    // Edges, with the faces on each side.
    let mut edges: BTreeMap<([u64; 3], [u64; 3]), EdgeFaces> = BTreeMap::new();
    let mut vertices: BTreeMap<[u64; 3], (DVec3, Vec<usize>)> = BTreeMap::new();
    for (k, f) in faces.iter().enumerate() {
        for i in 0..3 {
            let (p, q) = (f.t[i], f.t[(i + 1) % 3]);
            let (kp, kq) = (key(p), key(q));
            let e = if kp < kq {
                (kp, kq, p, q)
            } else {
                (kq, kp, q, p)
            };
            edges
                .entry((e.0, e.1))
                .or_insert((e.2, e.3, Vec::new()))
                .2
                .push(k);
            vertices.entry(kp).or_insert((p, Vec::new())).1.push(k);
        }
    }
    // Kept axes by their rounded direction (either way along).
    let mut axes: BTreeMap<[i64; 3], Vec<(DVec3, DVec3)>> = BTreeMap::new();
    for (a, bb, by) in edges.values() {
        // Only where the edge is the closest feature: beyond the lines of
        // the faces beside it (the in-plane normals of the faces at the
        // edge), so not for a box wholly on a face's side of one.
        let inside_face = by.iter().any(|&k| {
            let f = &faces[k];
            let third = f.t.iter().copied().find(|p| p != a && p != bb);
            let Some(w) = third else { return false };
            let e = *bb - *a;
            let mut m = e.cross(f.n);
            if m.dot(w - *a) > 0.0 {
                m = -m;
            }
            corners.iter().all(|&x| m.dot(x - *a) < -slack * m.length())
        });
        if inside_face {
            continue;
        }
        if let [f, g] = by[..] {
            // The bend, exactly: where g's third corner lies against f's
            // plane (below it: convex).
            let third = faces[g].t.iter().copied().find(|p| p != a && p != bb);
            let Some(w) = third else { continue };
            let side = CrossingTriangle::new(&faces[f].t).side(w) * faces[f].piece_sign();
            let flat = side == 0.0 && same_plane(&faces[f], &faces[g]);
            if flat || (r > 0.0 && side > 0.0) || (r < 0.0 && side < 0.0) {
                continue;
            }
        }
        let u = (*bb - *a).normalize();
        let len = (*bb - *a).length();
        let d = {
            let t = (c - *a).dot(u).clamp(0.0, len);
            (*a + t * u).distance(c)
        };
        // Only beside the edge (a point whose closest point is on it
        // projects onto it), so not for a box wholly beyond one of its ends.
        let along = corners.map(|x| (x - *a).dot(u));
        let past = along.iter().all(|&t| t < -slack) || along.iter().all(|&t| t > len + slack);
        if !u.is_finite() || past || !reaches(d) {
            continue;
        }
        // Collinear edges (a long edge cut at vertices along it) share one
        // infinite cylinder: given once.
        let line = if u.to_array().into_iter().find(|&x| x != 0.0) < Some(0.0) {
            -u
        } else {
            u
        };
        let bucket = axes.entry(direction_key(line)).or_default();
        if bucket
            .iter()
            .any(|&(p, q): &(DVec3, DVec3)| collinear(p, q, *a) && collinear(p, q, *bb))
        {
            continue;
        }
        bucket.push((*a, *bb));
        let m = |i: usize, j: usize| f64::from(u8::from(i == j)) - u[i] * u[j];
        let poly = Poly3::quadric(
            [
                [m(0, 0), m(0, 1), m(0, 2)],
                [m(1, 0), m(1, 1), m(1, 2)],
                [m(2, 0), m(2, 1), m(2, 2)],
            ],
            DVec3::ZERO,
            -r * r,
        );
        out.push(translated(poly, *a));
    }
    for (v, by) in vertices.values() {
        // Only where the vertex is the closest feature: no farther along
        // any edge from it than the vertex itself, so not for a box wholly
        // ahead of it along one of its edges.
        let ahead = by.iter().any(|&k| {
            faces[k].t.iter().filter(|p| *p != v).any(|&w| {
                let e = w - *v;
                corners.iter().all(|&x| e.dot(x - *v) > slack * e.length())
            })
        });
        if ahead {
            continue;
        }
        let flat = by
            .iter()
            .all(|&k| k == by[0] || same_plane(&faces[by[0]], &faces[k]));
        if (by.len() > 1 && flat) || !reaches(v.distance(c)) {
            continue;
        }
        let poly = Poly3::quadric(
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            DVec3::ZERO,
            -r * r,
        );
        out.push(translated(poly, *v));
    }
    true
}

/// A unit direction rounded to 1e-6 per coordinate: equal for directions
/// that agree up to rounding (almost always; a pair rounding apart is
/// only compared with the exact tests no more).
fn direction_key(u: DVec3) -> [i64; 3] {
    (u * 1e6).round().to_array().map(|x| x as i64)
}

/// Whether two faces lie exactly in one plane with the same orientation.
/// Their rounded normals must then agree closely, which rules out most
/// pairs before the exact test; a pair the shortcut misses only keeps a
/// piece or a test that could have been dropped.
fn same_plane(f: &Face, g: &Face) -> bool {
    f.n.dot(g.n) > 0.999 && coincidence(&f.piece, &g.piece) == Some(Coincidence::Same)
}

impl Face {
    /// `1` for a triangle counter-clockwise from outside, `-1` flipped.
    fn piece_sign(&self) -> f64 {
        if self.piece.flipped {
            -1.0
        } else {
            1.0
        }
    }
}
