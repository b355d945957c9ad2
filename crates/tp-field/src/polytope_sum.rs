//! [`PolytopeSum`]: a closed triangle mesh A plus a convex polytope B (the
//! Minkowski sum, issue 19, ADR 0013), or A minus B (the erosion), as a
//! field with surface access.
//!
//! With B's vertices taken relative to a point `o` inside it (`B' = B -
//! o`), the sum is `A + B' + o`, and `A + B'` is where the gauge distance of
//! B' to A, `d(y) = min over a in A of g(y - a)` with `g(v) = min {t : v in
//! t B'}`, is at most 1. For one triangle T the support function of `T +
//! t B'` is `h_T + t h_B'`, and every facet normal of that polytope is a
//! facet normal of B', the triangle's normal (either way) or the cross
//! product of an edge of T with an edge of B'; over those directions `m`,
//! `d(y, T) = max(0, max_m (m . y - h_T(m)) / h_B'(m))`, exactly. The field
//! is `min(d, 2) - 1` outside A and `max(sd_A / r, -2) - 1` inside (`sd_A`
//! the mesh's signed distance, `r` B's inradius about `o`): continuous,
//! `1/r`-Lipschitz, negative exactly inside the sum.
//!
//! The surface is made of the convolution's facets, each the sum of a
//! feature of A and a feature of B with a common outward normal: a
//! triangle plus B's vertex furthest along its normal, an edge plus an edge
//! of B whose normal arcs cross (only convex edges of A have one), a vertex
//! plus a face of B whose normal the vertex supports (no neighbour of the
//! vertex beyond the face's plane through it). A point of the boundary is
//! `a + b` with such features, so the facets of the triangles that reach
//! gauge distance 1 in a box hold the surface there; decisions with
//! rounding keep a facet when in doubt. The erosion is the complement of
//! the complement's sum with `-B`: the same construction on the mesh
//! turned inside out, negated.

use std::collections::BTreeSet;

use glam::DVec3;

use crate::field::{Piece, PieceSurface, Surface};
use crate::mesh_sdf::{closest_on_triangle, triangle_box_overlap};
use crate::{Aabb, EdgeMap, Interval, Mesh, MeshSdf, ScalarField, SdfError};

/// Why a polytope sum cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PolytopeSumError {
    /// The solid is not a closed oriented manifold (its edges need their
    /// two faces).
    #[error("the solid must be a closed oriented manifold for a polytope sum")]
    NotClosed,
    /// The tool is not a convex polytope with volume.
    #[error("the tool must be a convex polytope with volume")]
    NotConvex,
    /// The solid's distance field.
    #[error(transparent)]
    Sdf(#[from] SdfError),
}

/// A mesh plus (or minus) a convex polytope; see the module docs.
#[derive(Debug)]
pub struct PolytopeSum {
    /// The solid (turned inside out for an erosion) and its distance.
    mesh: Mesh,
    sdf: MeshSdf,
    /// Per triangle and side, the triangle across it.
    across: Vec<[u32; 3]>,
    /// Per vertex, its neighbours (CSR).
    nbr_start: Vec<u32>,
    nbrs: Vec<u32>,
    /// The tool as given (summed with the mesh's vertices for the facets)
    /// and relative to `o` (for the gauge), its triangles, and its edges
    /// with the outward unit normals of their two faces.
    tool: Vec<DVec3>,
    centred: Vec<DVec3>,
    faces: Vec<[u32; 3]>,
    edges: Vec<([u32; 2], [DVec3; 2])>,
    /// The tool's edges that are edges of the polytope (not inside a
    /// face) and its face planes, one per flat group of triangles, for the
    /// gauge.
    gauge_edges: Vec<GaugeEdge>,
    planes: Vec<(DVec3, f64)>,
    /// The tool's triangles in each plane of `planes`.
    plane_faces: Vec<Vec<u32>>,
    o: DVec3,
    /// Inradius and circumradius of the centred tool about the origin.
    r_in: f64,
    r_out: f64,
    /// The erosion: values negated, pieces flipped.
    erode: bool,
    bounds: Aabb,
}

/// An edge of the tool for the gauge: its vector and first end (centred),
/// and its two faces' normals.
#[derive(Debug, Clone, Copy)]
struct GaugeEdge {
    vector: DVec3,
    start: DVec3,
    normals: [DVec3; 2],
}

impl PolytopeSum {
    /// `a + b` (`erode` false) or `a - b` (`erode` true, the points `x`
    /// with `x + b` inside `a`), for a closed outward mesh `a` and a convex
    /// closed outward mesh `b`.
    ///
    /// # Errors
    /// [`PolytopeSumError`] when `a` is not closed or `b` not convex.
    pub fn new(a: &Mesh, b: &Mesh, erode: bool) -> Result<Self, PolytopeSumError> {
        if !a.report().is_closed_manifold() {
            return Err(PolytopeSumError::NotClosed);
        }
        if !b.is_convex() {
            return Err(PolytopeSumError::NotConvex);
        }
        // The erosion: the complement (a turned inside out) plus -b.
        let (mesh, tool) = if erode {
            let mut m = a.clone();
            m.flip();
            let mut t = Mesh::new(
                b.positions().iter().map(|&p| -p).collect(),
                b.triangles().to_vec(),
            )
            .expect("same size");
            t.flip();
            (m, t)
        } else {
            (a.clone(), b.clone())
        };
        let sdf = MeshSdf::new(&mesh)?;
        let edges = EdgeMap::new(&mesh);
        let mut across = vec![[u32::MAX; 3]; mesh.triangle_count()];
        let mut nbr: Vec<BTreeSet<u32>> = vec![BTreeSet::new(); mesh.vertex_count()];
        for e in edges.iter() {
            let sides = edges.sides(e);
            let [p, q] = edges.vertices(e);
            nbr[p as usize].insert(q);
            nbr[q as usize].insert(p);
            if let [s, t] = sides {
                across[s.triangle as usize][usize::from(s.slot)] = t.triangle;
                across[t.triangle as usize][usize::from(t.slot)] = s.triangle;
            }
        }
        let mut nbr_start = vec![0u32];
        let mut nbrs = Vec::new();
        for set in &nbr {
            nbrs.extend(set.iter().copied());
            nbr_start.push(nbrs.len() as u32);
        }
        let o = tool.positions().iter().copied().sum::<DVec3>() / tool.vertex_count() as f64;
        let centred: Vec<DVec3> = tool.positions().iter().map(|&p| p - o).collect();
        let faces = tool.triangles().to_vec();
        let normals: Vec<DVec3> = tool
            .triangle_positions()
            .map(|[p, q, r]| (q - p).cross(r - p).normalize())
            .collect();
        let tool_edges = EdgeMap::new(&tool);
        let edges_b: Vec<([u32; 2], [DVec3; 2])> = tool_edges
            .iter()
            .filter_map(|e| match tool_edges.sides(e) {
                [s, t] => Some((
                    tool_edges.vertices(e),
                    [normals[s.triangle as usize], normals[t.triangle as usize]],
                )),
                _ => None,
            })
            .collect();
        // The tool's edges for the gauge's directions, without the ones
        // inside a face (both triangles exactly in one plane): those are no
        // edges of the polytope, so their directions are no facet normal.
        // The triangles joined across those are the faces' planes.
        let mut gauge_edges = Vec::new();
        let mut group = crate::UnionFind::new(faces.len());
        for e in tool_edges.iter() {
            let [s, t] = tool_edges.sides(e) else {
                continue;
            };
            let far = [s, t].map(|s| {
                let f = faces[s.triangle as usize];
                tool.positions()[f[(usize::from(s.slot) + 2) % 3] as usize]
            });
            let [p, q] = tool_edges.vertices(e);
            let at = |v: u32| tool.positions()[v as usize];
            if crate::coplanar::on_plane(&[at(p), at(q), far[0]], far[1]) {
                group.union(s.triangle, t.triangle);
            } else {
                gauge_edges.push(GaugeEdge {
                    vector: centred[q as usize] - centred[p as usize],
                    start: centred[p as usize],
                    normals: [normals[s.triangle as usize], normals[t.triangle as usize]],
                });
            }
        }
        let mut plane_of_root = vec![usize::MAX; faces.len()];
        let mut planes: Vec<(DVec3, f64)> = Vec::new();
        let mut plane_faces: Vec<Vec<u32>> = Vec::new();
        for t in 0..faces.len() {
            let r = group.find(t as u32) as usize;
            if plane_of_root[r] == usize::MAX {
                plane_of_root[r] = planes.len();
                let n = normals[r];
                let h = centred
                    .iter()
                    .map(|p| n.dot(*p))
                    .fold(f64::NEG_INFINITY, f64::max);
                planes.push((n, h));
                plane_faces.push(Vec::new());
            }
            plane_faces[plane_of_root[r]].push(t as u32);
        }
        let r_in = faces
            .iter()
            .zip(&normals)
            .map(|(f, n)| n.dot(centred[f[0] as usize]))
            .fold(f64::INFINITY, f64::min);
        let r_out = centred.iter().map(|p| p.length()).fold(0.0, f64::max);
        if !(r_in > 0.0 && r_out.is_finite()) {
            return Err(PolytopeSumError::NotConvex);
        }
        let bounds = if erode {
            // Inside a moved by -v for every vertex v of b.
            let ab = a.bounds();
            b.positions().iter().fold(
                Aabb::new(DVec3::splat(f64::NEG_INFINITY), DVec3::splat(f64::INFINITY)),
                |acc, &v| Aabb::new(acc.min.max(ab.min - v), acc.max.min(ab.max - v)),
            )
        } else {
            let (ab, bb) = (a.bounds(), b.bounds());
            Aabb::new(ab.min + bb.min, ab.max + bb.max)
        };
        Ok(PolytopeSum {
            mesh,
            sdf,
            across,
            nbr_start,
            nbrs,
            tool: tool.positions().to_vec(),
            centred,
            faces,
            edges: edges_b,
            gauge_edges,
            planes,
            plane_faces,
            o,
            r_in,
            r_out,
            erode,
            bounds,
        })
    }

    /// `h_B'(m)`: the centred tool's support in direction `m`.
    fn support(&self, m: DVec3) -> f64 {
        self.centred
            .iter()
            .map(|p| m.dot(*p))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The gauge distance of the centred tool from `y` to triangle `t`.
    fn gauge_to(&self, y: DVec3, t: usize) -> f64 {
        let [a, b, c] = self.mesh.triangle(t);
        let mut best = 0.0f64;
        let mut term = |m: DVec3, h: f64| {
            if h > 0.0 {
                let t_hi = m.dot(a).max(m.dot(b)).max(m.dot(c));
                best = best.max((m.dot(y) - t_hi) / h);
            }
        };
        // An edge of the triangle and one of the tool meet in a facet
        // normal `u` (across both) only where the tool's edge is on its
        // silhouette seen along the triangle's edge (its faces' normals on
        // either side of it); `u` is then the direction of that edge's
        // normal arc, and the edge is the tool's support along it.
        for d in [b - a, c - b, a - c] {
            for g in &self.gauge_edges {
                if g.normals[0].dot(d) * g.normals[1].dot(d) > 0.0 {
                    continue;
                }
                let m = d.cross(g.vector);
                let u = if m.dot(g.normals[0] + g.normals[1]) >= 0.0 {
                    m
                } else {
                    -m
                };
                term(u, u.dot(g.start));
            }
        }
        // The triangle's normal both ways, the tool's support from all
        // its vertices; the tool's face planes.
        let n = (b - a).cross(c - a);
        let (lo, hi) = self
            .centred
            .iter()
            .map(|p| n.dot(*p))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                (l.min(x), h.max(x))
            });
        term(n, hi);
        term(-n, -lo);
        for &(n, h) in &self.planes {
            term(n, h);
        }
        best
    }

    fn sum_value(&self, y: DVec3) -> f64 {
        let s = self.sdf.value(y);
        if s <= 0.0 {
            return (s / self.r_in).max(-2.0) - 1.0;
        }
        // Gauge at most s / r_in (the closest point); at least its
        // Euclidean distance over r_out.
        if s >= 2.0 * self.r_out {
            return 1.0;
        }
        // The Euclidean-closest triangle bounds it from above; a triangle
        // nearer in gauge is within r_out times that (g(v) >= |v| / r_out).
        let upper = self
            .gauge_to(y, self.sdf.closest(y).triangle as usize)
            .min(2.0);
        // Nearest first by the cheapest lower bound (the Euclidean distance
        // over r_out, rounded down), then the tool's face planes alone, and
        // the full gauge only of the triangles whose bounds can still win:
        // the same minimum.
        let mut near: Vec<(f64, usize)> = self
            .within_by_distance(y, self.r_out * upper * (1.0 + 1e-12))
            .map(|(dist, t)| (dist / self.r_out * (1.0 - 1e-12), t))
            .filter(|&(low, _)| low < upper)
            .collect();
        near.sort_unstable_by(|p, q| p.0.total_cmp(&q.0).then(p.1.cmp(&q.1)));
        let mut d = upper;
        for (low, t) in near {
            if low >= d {
                break;
            }
            if self.gauge_below(y, t) >= d {
                continue;
            }
            d = d.min(self.gauge_to(y, t));
        }
        d.min(2.0) - 1.0
    }

    /// A lower bound on [`Self::gauge_to`]: the same maximum over the
    /// tool's face normals only (a subset of its directions).
    fn gauge_below(&self, y: DVec3, t: usize) -> f64 {
        let [a, b, c] = self.mesh.triangle(t);
        let mut best = 0.0f64;
        for &(n, h) in &self.planes {
            let h_t = n.dot(a).max(n.dot(b)).max(n.dot(c));
            best = best.max((n.dot(y) - h_t) / h);
        }
        best
    }

    /// The triangles within Euclidean distance `radius` of `y`.
    fn within(&self, y: DVec3, radius: f64) -> impl Iterator<Item = usize> + '_ {
        self.within_by_distance(y, radius).map(|(_, t)| t)
    }

    /// The triangles within `radius` of `y`, with their distance.
    fn within_by_distance(&self, y: DVec3, radius: f64) -> impl Iterator<Item = (f64, usize)> + '_ {
        self.sdf
            .triangles_in(&Aabb::new(y, y).padded(radius))
            .into_iter()
            .map(|t| t as usize)
            .filter_map(move |t| {
                let [a, b, c] = self.mesh.triangle(t);
                let dist = closest_on_triangle(y, a, b, c).0.distance(y);
                (dist <= radius).then_some((dist, t))
            })
    }

    /// The Lipschitz constant of the field (the gauge's), with a margin for
    /// rounding.
    fn slope(&self) -> f64 {
        (1.0 + 1e-9) / self.r_in
    }

    /// The facets of the convolution that may hold the surface in `b` (a
    /// world box).
    fn facets(&self, b: &Aabb, out: &mut Vec<Piece>) {
        let bc = Aabb::new(b.min - self.o, b.max - self.o);
        let c = bc.center();
        let hd = 0.5 * bc.diagonal() * (1.0 + 1e-9);
        let lip = self.slope();
        // A triangle at gauge distance 1 from a point of the box is within
        // r_out of it, so within r_out plus the half-diagonal of the centre.
        let mut kept = Vec::new();
        for t in self.within(c, self.r_out * (1.0 + 1e-9) + hd) {
            // Neither kept nor covering when even the lower bound is past 1.
            let low = self.gauge_below(c, t);
            if low - (lip * hd + 1e-9 * (1.0 + low)) > 1.0 {
                continue;
            }
            let g = self.gauge_to(c, t);
            let slack = lip * hd + 1e-9 * (1.0 + g);
            if g + slack < 1.0 {
                // The box lies inside this triangle plus the tool.
                return;
            }
            if g - slack <= 1.0 {
                kept.push(t);
            }
        }
        if kept.is_empty() {
            return;
        }
        let center = self.sum_value(c);
        if (center.abs() - lip * hd) > 1e-12 * (1.0 + center.abs()) {
            // One sign across the box: no surface.
            return;
        }
        let tol = 1e-9;
        // Facets that may meet the box (padded for rounding; a conservative
        // separating-axis test); the erosion's inside is the other side of
        // the sum's.
        let near = b.padded(1e-9 * (b.diagonal() + b.min.abs().max(b.max.abs()).max_element()));
        let tri = |p: [DVec3; 3], out: &mut Vec<Piece>| {
            if !Aabb::from_points(&p).intersects(&near) || !triangle_box_overlap(&p, &near) {
                return;
            }
            out.push(Piece {
                surface: PieceSurface::Triangle(p),
                to_local: glam::DAffine3::IDENTITY,
                flipped: self.erode,
            });
        };
        let mut seen_edges = BTreeSet::new();
        let mut seen_vertices = BTreeSet::new();
        for &t in &kept {
            let ids = self.mesh.triangles()[t];
            let [a, b, c] = self.mesh.triangle(t);
            let n_t = (b - a).cross(c - a).normalize();
            // Triangle plus the tool's furthest vertices along its normal.
            let top = self.support(n_t);
            for (k, &v) in self.centred.iter().enumerate() {
                if n_t.dot(v) >= top - tol * self.r_out {
                    let w = self.tool[k];
                    tri([a + w, b + w, c + w], out);
                }
            }
            for side in 0..3 {
                let (i, j) = (ids[side], ids[(side + 1) % 3]);
                let key = (i.min(j), i.max(j));
                if !seen_edges.insert(key) {
                    continue;
                }
                let other = self.across[t][side];
                if other == u32::MAX {
                    continue;
                }
                let ot = self.mesh.triangle(other as usize);
                let n_o = (ot[1] - ot[0]).cross(ot[2] - ot[0]).normalize();
                let (pa, pb) = (
                    self.mesh.positions()[i as usize],
                    self.mesh.positions()[j as usize],
                );
                // The third corner of the other face against this face's
                // plane: below (convex), above (concave: no normal arc).
                let third = self.mesh.triangles()[other as usize]
                    .iter()
                    .map(|&v| self.mesh.positions()[v as usize])
                    .find(|&p| p != pa && p != pb)
                    .unwrap_or(pa);
                let bend = n_t.dot(third - pa);
                if bend > tol * (third - pa).length() {
                    continue;
                }
                let d_e = pb - pa;
                let d_hat = d_e.normalize();
                for &([p, q], [g1, g2]) in &self.edges {
                    // No normal of the tool's edge's arc is across the
                    // mesh's edge when both faces' normals lie clearly on
                    // one side of the plane across it (the arc does too);
                    // the test below allows 1e-7 of an angle around an arc
                    // that bends by 0.6 degrees or more, so that margin is
                    // far below 1e-6.
                    if g1.cross(g2).length() >= 1e-2 {
                        let (s1, s2) = (g1.dot(d_hat), g2.dot(d_hat));
                        if (s1 > 1e-6 && s2 > 1e-6) || (s1 < -1e-6 && s2 < -1e-6) {
                            continue;
                        }
                    }
                    let d_b = self.centred[q as usize] - self.centred[p as usize];
                    let m = d_e.cross(d_b);
                    if m.length() <= tol * d_e.length() * d_b.length() {
                        continue;
                    }
                    let m = m.normalize();
                    let found = [m, -m]
                        .into_iter()
                        .find(|&u| in_arc(u, n_t, n_o, tol) && in_arc(u, g1, g2, tol));
                    let Some(u) = found else { continue };
                    let (wp, wq) = (self.tool[p as usize], self.tool[q as usize]);
                    let mut quad = [pa + wp, pb + wp, pb + wq, pa + wq];
                    if (quad[1] - quad[0]).cross(quad[3] - quad[0]).dot(u) < 0.0 {
                        quad.reverse();
                    }
                    tri([quad[0], quad[1], quad[2]], out);
                    tri([quad[0], quad[2], quad[3]], out);
                }
            }
            for &v in &ids {
                if !seen_vertices.insert(v) {
                    continue;
                }
                let pv = self.mesh.positions()[v as usize];
                let around = &self.nbrs
                    [self.nbr_start[v as usize] as usize..self.nbr_start[v as usize + 1] as usize];
                // One test per face of the tool (its triangles in one plane).
                for (&(n, _), triangles) in self.planes.iter().zip(&self.plane_faces) {
                    let supported = around.iter().all(|&w| {
                        let d = self.mesh.positions()[w as usize] - pv;
                        n.dot(d) <= tol * d.length()
                    });
                    if supported {
                        for &f in triangles {
                            let g = self.faces[f as usize].map(|k| pv + self.tool[k as usize]);
                            tri(g, out);
                        }
                    }
                }
            }
        }
    }
}

/// Whether the unit direction `u` lies on the shorter great-circle arc
/// from `p` to `q` (unit; `p == q` is a point), with slack `tol`.
fn in_arc(u: DVec3, p: DVec3, q: DVec3, tol: f64) -> bool {
    let pq = p.cross(q);
    if pq.length() <= tol {
        // One direction (a flat edge): u must be it.
        return u.dot(p) >= 1.0 - tol;
    }
    // u in the plane of the arc, between its ends.
    u.dot(pq).abs() <= tol * pq.length()
        && p.cross(u).dot(pq) >= -tol
        && u.cross(q).dot(pq) >= -tol
        && u.dot(p + q) >= -tol
}

impl ScalarField for PolytopeSum {
    fn value(&self, p: DVec3) -> f64 {
        let v = self.sum_value(p - self.o);
        if self.erode {
            -v
        } else {
            v
        }
    }
    fn interval(&self, b: &Aabb) -> Interval {
        let c = b.center();
        let v = self.value(c);
        let r = self.slope() * 0.5 * b.diagonal() + 1e-12 * (1.0 + v.abs());
        Interval::new(v - r, v + r)
    }
    fn lipschitz(&self) -> Option<f64> {
        Some(self.slope())
    }
    fn bounds(&self) -> Option<Aabb> {
        Some(self.bounds)
    }
    fn surface(&self) -> Option<&dyn Surface> {
        Some(self)
    }
}

impl Surface for PolytopeSum {
    fn pieces(&self, b: &Aabb, out: &mut Vec<Piece>) -> bool {
        self.facets(b, out);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{random_convex, Rng};

    /// The gauge from every direction the facets of `T + t B'` can have,
    /// both ways, each with the tool's support from all its vertices: the
    /// formula without the silhouette's shortcut, as a reference.
    fn gauge_by_every_direction(sum: &PolytopeSum, y: DVec3, t: usize) -> f64 {
        let [a, b, c] = sum.mesh.triangle(t);
        let tool_edges = EdgeMap::new(&Mesh::new(sum.centred.clone(), sum.faces.clone()).unwrap());
        let mut dirs = vec![(b - a).cross(c - a)];
        for e in tool_edges.iter() {
            let [p, q] = tool_edges.vertices(e);
            let e = sum.centred[q as usize] - sum.centred[p as usize];
            dirs.extend([b - a, c - b, a - c].map(|d| d.cross(e)));
        }
        dirs.extend(sum.faces.iter().map(|f| {
            let [p, q, r] = f.map(|k| sum.centred[k as usize]);
            (q - p).cross(r - p)
        }));
        let mut best = 0.0f64;
        for m in dirs {
            for u in [m, -m] {
                let h = sum.support(u);
                let t_hi = u.dot(a).max(u.dot(b)).max(u.dot(c));
                if h > 0.0 {
                    best = best.max((u.dot(y) - t_hi) / h);
                }
            }
        }
        best
    }

    /// The gauge through the silhouette edges and the face planes is the
    /// gauge over every direction, and its face-normal bound is below it,
    /// for random tools of few and many vertices and a turned box.
    #[test]
    fn the_silhouette_gauge_is_the_gauge_of_every_direction() {
        let mut rng = Rng::new(17);
        let a = random_convex(&mut rng, 12, 1.0, DVec3::ZERO);
        let turned = crate::shapes::cuboid(DVec3::new(0.5, 0.3, 0.2))
            .transformed(&glam::DAffine3::from_rotation_translation(
                glam::DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7),
                DVec3::new(0.3, -0.2, 0.1),
            ))
            .unwrap();
        let turned = crate::convex_hull(turned.positions()).unwrap();
        let tools = [
            random_convex(&mut rng, 6, 0.4, DVec3::new(1.0, 0.5, 0.0)),
            random_convex(&mut rng, 40, 0.4, DVec3::ZERO),
            crate::shapes::cuboid(DVec3::new(0.5, 0.3, 0.2)),
            turned,
        ];
        for (k, b) in tools.iter().enumerate() {
            let sum = PolytopeSum::new(&a, b, false).unwrap();
            for _ in 0..300 {
                let y = DVec3::new(
                    rng.range(-2.0, 2.0),
                    rng.range(-2.0, 2.0),
                    rng.range(-2.0, 2.0),
                );
                let t = (rng.f64() * a.triangle_count() as f64) as usize % a.triangle_count();
                let (got, want) = (sum.gauge_to(y, t), gauge_by_every_direction(&sum, y, t));
                assert!(
                    (got - want).abs() <= 1e-9 * (1.0 + want),
                    "tool {k}: {got} vs {want}"
                );
                assert!(sum.gauge_below(y, t) <= got + 1e-12, "tool {k}");
            }
        }
    }

    /// For two convex polytopes every facet listed lies on the sum's
    /// boundary, oriented outward: the field is ~0 at its centroid,
    /// positive just outside and negative just inside.
    #[test]
    fn convex_facets_lie_on_the_boundary_facing_out() {
        let mut rng = Rng::new(5);
        let a = random_convex(&mut rng, 9, 1.0, DVec3::ZERO);
        let b = random_convex(&mut rng, 7, 0.4, DVec3::new(2.0, -1.0, 0.5));
        let sum = PolytopeSum::new(&a, &b, false).unwrap();
        let mut out = Vec::new();
        let bb = sum.bounds().unwrap().padded(0.1);
        // Small boxes all over the bounds.
        let n = 12;
        let mut bad = 0;
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let s = bb.size() / n as f64;
                    let lo = bb.min + s * DVec3::new(i as f64, j as f64, k as f64);
                    out.clear();
                    sum.pieces(&Aabb::new(lo, lo + s), &mut out);
                    for p in &out {
                        let PieceSurface::Triangle([x, y, z]) = p.surface else {
                            panic!()
                        };
                        let c = (x + y + z) / 3.0;
                        let nrm = (y - x).cross(z - x).normalize();
                        let (inside, outside) =
                            (sum.value(c - 1e-6 * nrm), sum.value(c + 1e-6 * nrm));
                        if !(inside < 0.0 && outside > 0.0) {
                            bad += 1;
                            if bad < 5 {
                                eprintln!(
                                    "facet {x} {y} {z}: value {} inside {inside} outside {outside}",
                                    sum.value(c)
                                );
                            }
                        }
                    }
                }
            }
        }
        assert_eq!(bad, 0);
    }

    /// The field contract (enclosures, Lipschitz bound, surface access
    /// oriented as the solid) on a non-convex solid (a square ring) plus a
    /// turned box and minus it, by the conformance suite.
    #[test]
    fn sums_and_erosions_honour_the_field_contract() {
        let ring = crate::shapes::voxels([3, 3, 1], 1.0, |x, y, _| !(x == 1 && y == 1));
        let turn = glam::DAffine3::from_rotation_translation(
            glam::DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7),
            DVec3::new(0.3, -0.2, 0.1),
        );
        let tool = crate::convex_hull(
            crate::shapes::cuboid(DVec3::splat(0.3))
                .transformed(&turn)
                .unwrap()
                .positions(),
        )
        .unwrap();
        for (erode, inside, outside) in [
            (false, DVec3::new(0.5, 0.5, 0.5), DVec3::new(1.8, 1.3, 0.6)),
            (true, DVec3::new(0.2, 1.7, 0.4), DVec3::new(-0.5, 0.5, 0.5)),
        ] {
            let f = PolytopeSum::new(&ring, &tool, erode).unwrap();
            let mut c = crate::testing::Conformance::new(f.bounds().unwrap().padded(0.3));
            c.inside = vec![inside];
            c.outside = vec![outside];
            crate::testing::check(&f, &c).unwrap();
        }
    }
}
