//! The sign of the distance: angle-weighted pseudonormals, and the
//! generalized winding number (hierarchical with dipoles, exact where that
//! does not decide, exact crossings on cycles).

use glam::DVec3;

use super::crossings::orient;
use super::{Feature, MeshSdf, SignMethod};
use crate::Mesh;

#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Dipole {
    center: DVec3,
    radius: f64,
    /// Sum of area vectors `(b - a) x (c - a) / 2`.
    normal: DVec3,
    area: f64,
}

/// Solid angle of triangle `abc` seen from `p` (Van Oosterom and Strackee),
/// positive when `p` is on the inner side of the counter-clockwise triangle.
#[must_use]
pub fn solid_angle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (a, b, c) = (a - p, b - p, c - p);
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let det = a.dot(b.cross(c));
    let den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    2.0 * det.atan2(den)
}

/// How far from 1/2 an approximate winding number must be to be trusted
/// without a proof from the error bound.
const WINDING_MARGIN: f64 = 0.25;

/// Normals of a mesh's kept triangles (zero for the others), by input
/// triangle and vertex id.
pub(super) struct Normals {
    pub(super) face: Vec<DVec3>,
    /// Edge `k` (from corner `k` to `k + 1`) of each triangle: the sum of
    /// the unit normals of the kept triangles on that edge.
    pub(super) edge: Vec<[DVec3; 3]>,
    /// Angle-weighted sums of the unit normals around each vertex.
    pub(super) vert: Vec<DVec3>,
    /// Whether the kept triangles form a cycle (every undirected edge
    /// traversed as often from each end, as on any closed oriented surface,
    /// manifold or not), so that the winding number is an integer off the
    /// surface that changes by one across each triangle.
    pub(super) cycle: bool,
}

/// Face normals of the kept triangles and, with `pseudo`, the edge and
/// vertex pseudonormals; with `pseudo` false or when `only_if_manifold`
/// and some edge does not have exactly two oppositely directed triangles
/// (the pseudonormals would not be the sign), edges and vertices get none.
/// Every sum runs in triangle order, so the result is the same for any
/// thread count.
pub(super) fn normals(mesh: &Mesh, keep: &[u32], pseudo: bool, only_if_manifold: bool) -> Normals {
    use rayon::prelude::*;
    let tris = mesh.triangles();
    // Zero exactly for the triangles not kept (zero area).
    let face: Vec<DVec3> = (0..tris.len())
        .into_par_iter()
        .map(|t| {
            let p = mesh.triangle(t);
            (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero()
        })
        .collect();
    let edges = tp_mesh::EdgeMap::of_triangles(mesh, keep);
    let cycle = edges.is_balanced();
    let pseudo = pseudo && (!only_if_manifold || edges.is_oriented_manifold());
    let mut normals = Normals {
        face,
        edge: Vec::new(),
        vert: Vec::new(),
        cycle,
    };
    if !pseudo {
        return normals;
    }
    let face = &normals.face;
    let angles: Vec<[f64; 3]> = (0..tris.len())
        .into_par_iter()
        .map(|t| {
            let p = mesh.triangle(t);
            std::array::from_fn(|k| (p[(k + 1) % 3] - p[k]).angle_between(p[(k + 2) % 3] - p[k]))
        })
        .collect();
    let mut vert = vec![DVec3::ZERO; mesh.vertex_count()];
    for &t in keep {
        let (tri, n) = (tris[t as usize], face[t as usize]);
        for k in 0..3 {
            let a = angles[t as usize][k];
            if a.is_finite() {
                vert[tri[k] as usize] += a * n;
            }
        }
    }
    let mut edge = vec![[DVec3::ZERO; 3]; tris.len()];
    for e in edges.iter() {
        let sides = edges.sides(e);
        let sum = sides
            .iter()
            .fold(DVec3::ZERO, |acc, h| acc + face[h.triangle as usize]);
        for h in sides {
            edge[h.triangle as usize][h.slot as usize] = sum;
        }
    }
    normals.edge = edge;
    normals.vert = vert;
    normals
}

impl MeshSdf {
    pub(super) fn fit_dipoles(&mut self, n: usize) -> Dipole {
        let node = self.nodes[n];
        let d = if node.count > 0 {
            let range = node.a as usize..(node.a + node.count) as usize;
            let mut normal = DVec3::ZERO;
            let mut area = 0.0;
            let mut moment = DVec3::ZERO;
            for [a, b, c] in &self.tris[range.clone()] {
                let av = 0.5 * (*b - *a).cross(*c - *a);
                let s = av.length();
                normal += av;
                area += s;
                moment += s * (*a + *b + *c) / 3.0;
            }
            let center = if area > 0.0 {
                moment / area
            } else {
                0.5 * (node.min + node.max)
            };
            let radius = self.tris[range]
                .iter()
                .flat_map(|t| t.iter())
                .map(|p| p.distance(center))
                .fold(0.0, f64::max);
            Dipole {
                center,
                radius,
                normal,
                area,
            }
        } else {
            let l = self.fit_dipoles(node.a as usize);
            let r = self.fit_dipoles(node.b as usize);
            let area = l.area + r.area;
            let center = if area > 0.0 {
                (l.area * l.center + r.area * r.center) / area
            } else {
                0.5 * (node.min + node.max)
            };
            let radius =
                (center.distance(l.center) + l.radius).max(center.distance(r.center) + r.radius);
            Dipole {
                center,
                radius,
                normal: l.normal + r.normal,
                area,
            }
        };
        self.dipoles[n] = d;
        d
    }

    /// The generalized winding number at `p` (about 1 inside a closed
    /// outward mesh, 0 outside), to decide which side of 1/2 a point is on:
    /// the hierarchical approximation where it is decisive (see the module
    /// docs), the exact sum where it is not.
    #[must_use]
    pub fn winding_number(&self, p: DVec3) -> f64 {
        let (w, err) = self.winding_approx(p, self.beta);
        // Accepted when the rigorous bound decides the side of 1/2, or when
        // the approximation is farther from 1/2 than WINDING_MARGIN, many
        // times its observed error at beta >= 2; otherwise the exact sum.
        if (w - 0.5).abs() > err.min(WINDING_MARGIN) {
            return w;
        }
        self.winding_exact(p)
    }

    /// The exact sum of solid angles over all triangles, `/ 4 pi`.
    #[must_use]
    pub fn winding_exact(&self, p: DVec3) -> f64 {
        self.tris
            .iter()
            .map(|&[a, b, c]| solid_angle(p, a, b, c))
            .sum::<f64>()
            / (4.0 * std::f64::consts::PI)
    }

    fn winding_approx(&self, p: DVec3, beta: f64) -> (f64, f64) {
        let four_pi = 4.0 * std::f64::consts::PI;
        let (mut w, mut err) = (0.0, 0.0);
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            let d = &self.dipoles[n as usize];
            let r = p - d.center;
            let dist = r.length();
            if dist > beta * d.radius && d.radius > 0.0 {
                // Dipole: integral of n . (x - p) / |x - p|^3 with x at the
                // centre; the integrand's gradient is at most 2 / |y - p|^3.
                w += -d.normal.dot(r) / (dist * dist * dist);
                err += 2.0 * d.area * d.radius / (dist - d.radius).powi(3);
                continue;
            }
            if node.count > 0 {
                for s in node.a as usize..(node.a + node.count) as usize {
                    let [a, b, c] = self.tris[s];
                    w += solid_angle(p, a, b, c);
                }
            } else {
                stack.push(node.a);
                stack.push(node.b);
            }
        }
        // Rounding of the sums themselves.
        let total = w / four_pi;
        (total, err / four_pi + 1e-12 * (1.0 + total.abs()))
    }

    pub(super) fn sign_at(&self, p: DVec3, s: usize, q: DVec3, f: Feature) -> f64 {
        match self.method {
            SignMethod::Pseudonormal => {
                let n = match f {
                    Feature::Face => self.face_n[self.ids[s] as usize],
                    Feature::Edge(k) => self.edge_n[self.ids[s] as usize][k as usize],
                    Feature::Vertex(k) => {
                        self.vert_n[self.corners[self.ids[s] as usize][k as usize] as usize]
                    }
                };
                if (p - q).dot(n) < 0.0 {
                    -1.0
                } else {
                    1.0
                }
            }
            SignMethod::WindingNumber => {
                if self.winding_number(p) > 0.5 {
                    -1.0
                } else {
                    1.0
                }
            }
        }
    }

    /// The winding number's change from `a` to `b` on a closed mesh: the
    /// crossings of the open segment, `+1` entering (from the side the
    /// triangle's normal points to), `-1` leaving; `None` when a crossing
    /// is degenerate (as for [`Self::count_crossings`]).
    pub(super) fn signed_crossings(&self, a: DVec3, b: DVec3) -> Option<i32> {
        let mut w = 0;
        self.visit_crossed(a, b, |s| {
            let t = &self.tris[s];
            // orient > 0: `a` on the side opposite the normal.
            w += if orient(t[0], t[1], t[2], a) > 0.0 {
                -1
            } else {
                1
            };
            true
        })
        .then_some(w)
    }
}
