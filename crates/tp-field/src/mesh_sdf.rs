//! Signed distance to a triangle mesh: [`MeshSdf`].
//!
//! - **Distance**: exact closest point (face, edge or vertex) through a
//!   bounding-volume hierarchy (built with obvhs, refitted with exact `f64`
//!   boxes), nearest-first with pruning. Grids and batches are evaluated in
//!   packets of eight nearby points that share one descent (`f32` lanes,
//!   see `mesh_sdf/packet.rs`); single points start from the closest
//!   triangle of the thread's previous query. Both give exactly the answer
//!   of a query from scratch.
//! - **Sign**: angle-weighted pseudonormals (Bærentzen and Aanæs) for closed,
//!   consistently oriented manifolds; otherwise the generalized winding
//!   number (Jacobson et al.), evaluated hierarchically with a dipole
//!   approximation (Barill et al.). The approximation is accepted when a
//!   rigorous bound on its truncation error decides the side of 1/2, or
//!   when it lies more than 0.25 from 1/2 (far more than its observed error
//!   at `beta = 2`); otherwise — near holes and cracks, where the value is
//!   truly close to 1/2 — the exact sum over all triangles decides. Away
//!   from the surface a grid sample inherits the sign of its neighbour when
//!   no surface can lie between them; when the triangles form a cycle
//!   (every edge traversed equally often both ways: any closed oriented
//!   surface, manifold or not) the winding number is an integer off the
//!   surface, and a grid sample near it gets its neighbour's plus the
//!   signed exact crossings of the segment between them. The choice of
//!   method is automatic from the topology report, can be overridden, and
//!   is reported.
//! - **Crossings**: the exact number of crossings of a segment with the
//!   surface, with orientation predicates and a consistent symbolic
//!   perturbation of the segment for hits on shared edges and vertices.

use glam::{DVec3, Vec3A};

mod lanes;
mod packet;

use crate::field::{Piece, PieceSurface};
use crate::{Aabb, Interval, Mesh, RootCount, ScalarField};

/// How the sign of the distance is decided.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SignMode {
    /// Pseudonormals for closed oriented manifolds without
    /// self-intersections, the winding number otherwise (with a warning).
    #[default]
    Auto,
    /// Angle-weighted pseudonormals (correct only for closed, consistently
    /// oriented manifolds).
    Pseudonormal,
    /// The generalized winding number (robust to holes, cracks,
    /// self-intersections and non-manifold parts).
    WindingNumber,
}

/// The method actually used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum SignMethod {
    /// Angle-weighted pseudonormals.
    Pseudonormal,
    /// Generalized winding number (inside where it exceeds 1/2).
    WindingNumber,
}

/// Options for [`MeshSdf::with_options`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SdfOptions {
    /// Sign method.
    pub sign: SignMode,
    /// Winding-number accuracy: a BVH node is approximated by its dipole
    /// when the query is farther than `beta` times its radius (default 2,
    /// as in Barill et al.).
    pub winding_beta: f64,
}

impl Default for SdfOptions {
    fn default() -> Self {
        SdfOptions {
            sign: SignMode::Auto,
            winding_beta: 2.0,
        }
    }
}

/// Why a signed distance field could not be built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum SdfError {
    /// No triangle with non-zero area.
    #[error("the mesh has no non-degenerate triangle")]
    Empty,
}

/// The feature of a triangle closest to a query point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feature {
    /// The interior of the face.
    Face,
    /// The edge from corner `k` to corner `k + 1 (mod 3)`.
    Edge(u8),
    /// Corner `k`.
    Vertex(u8),
}

/// The closest point of the surface to a query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Closest {
    /// The closest point.
    pub point: DVec3,
    /// Unsigned distance.
    pub distance: f64,
    /// Index of the triangle in the input mesh.
    pub triangle: u32,
    /// Which feature of it.
    pub feature: Feature,
}

#[derive(Clone, Copy, Debug)]
struct Node {
    min: DVec3,
    max: DVec3,
    /// Leaves: first triangle slot; inner nodes: left child.
    a: u32,
    /// Leaves: triangle count; inner nodes: 0.
    count: u32,
    /// Inner nodes: right child.
    b: u32,
}

#[derive(Clone, Copy, Debug, Default)]
struct Dipole {
    center: DVec3,
    radius: f64,
    /// Sum of area vectors `(b - a) x (c - a) / 2`.
    normal: DVec3,
    area: f64,
}

/// Closest point on triangle `abc` to `p` (Ericson, *Real-Time Collision
/// Detection*, 5.1.5), with the feature it lies on.
#[must_use]
#[inline(always)]
pub fn closest_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> (DVec3, Feature) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, Feature::Vertex(0));
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, Feature::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + v * ab, Feature::Edge(0));
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, Feature::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + w * ac, Feature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + w * (c - b), Feature::Edge(1));
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (a + ab * v + ac * w, Feature::Face)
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

fn box_dist2(p: DVec3, min: DVec3, max: DVec3) -> f64 {
    let d = (min - p).max(p - max).max(DVec3::ZERO);
    d.length_squared()
}

fn to32(b: &Aabb) -> obvhs::aabb::Aabb {
    let [x0, y0, z0, x1, y1, z1] = packet::box32(b.min, b.max);
    obvhs::aabb::Aabb::new(Vec3A::new(x0, y0, z0), Vec3A::new(x1, y1, z1))
}

thread_local! {
    /// The field (by address) and triangle slot of this thread's last point
    /// query: a seed for the next one.
    static LAST_CLOSEST: std::cell::Cell<(usize, usize)> = const { std::cell::Cell::new((0, usize::MAX)) };
}

/// How far from 1/2 an approximate winding number must be to be trusted
/// without a proof from the error bound.
const WINDING_MARGIN: f64 = 0.25;

/// Signed distance to a triangle mesh (see the module docs). Negative
/// inside; 1-Lipschitz.
#[derive(Clone, Debug)]
pub struct MeshSdf {
    tris: Vec<[DVec3; 3]>,
    tri_boxes: Vec<[DVec3; 2]>,
    /// `tri_boxes` and the nodes' boxes rounded outwards to `f32`, for
    /// packet queries.
    tri_boxes32: Vec<[f32; 6]>,
    boxes32: Vec<[f32; 6]>,
    nodes32: Vec<packet::Node32>,
    tris32: Vec<packet::TriF32>,
    /// Largest coordinate magnitude of the mesh.
    scale: f64,
    /// The triangles kept form a cycle (every edge traversed as often in
    /// each direction, as on any closed oriented surface, manifold or not):
    /// the winding number is an integer off the surface.
    closed: bool,
    ids: Vec<u32>,
    nodes: Vec<Node>,
    dipoles: Vec<Dipole>,
    /// Unit normals by input triangle (zero for skipped triangles).
    face_n: Vec<DVec3>,
    /// With pseudonormal signs: edge pseudonormals by input triangle and
    /// edge, vertex pseudonormals by vertex, the input triangles' vertices.
    edge_n: Vec<[DVec3; 3]>,
    vert_n: Vec<DVec3>,
    corners: Vec<[u32; 3]>,
    method: SignMethod,
    beta: f64,
    bounds: Aabb,
    warning: Option<String>,
    skipped: usize,
    margin: f64,
    /// The mesh was verified to bound a solid (a closed oriented manifold
    /// without degenerate triangles or self-intersections, `SignMode::Auto`):
    /// its sign is the parity of exact triangle crossings.
    solid: bool,
}

/// Normals of a mesh's kept triangles (zero for the others), by input
/// triangle and vertex id.
struct Normals {
    face: Vec<DVec3>,
    /// Edge `k` (from corner `k` to `k + 1`) of each triangle: the sum of
    /// the unit normals of the kept triangles on that edge.
    edge: Vec<[DVec3; 3]>,
    /// Angle-weighted sums of the unit normals around each vertex.
    vert: Vec<DVec3>,
    /// Whether the kept triangles form a cycle (every undirected edge
    /// traversed as often from each end, as on any closed oriented surface,
    /// manifold or not), so that the winding number is an integer off the
    /// surface that changes by one across each triangle.
    cycle: bool,
}

/// Face normals of the kept triangles and, with `pseudo`, the edge and
/// vertex pseudonormals; with `pseudo` false or when `only_if_manifold`
/// and some edge does not have exactly two oppositely directed triangles
/// (the pseudonormals would not be the sign), edges and vertices get none.
/// Every sum runs in triangle order, so the result is the same for any
/// thread count.
fn normals(mesh: &Mesh, keep: &[u32], pseudo: bool, only_if_manifold: bool) -> Normals {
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
    /// The signed distance to `mesh`, sign chosen automatically.
    ///
    /// # Errors
    /// [`SdfError::Empty`] when no triangle has non-zero area.
    pub fn new(mesh: &Mesh) -> Result<Self, SdfError> {
        Self::with_options(mesh, &SdfOptions::default())
    }

    /// The signed distance to `mesh` with explicit options.
    ///
    /// # Errors
    /// [`SdfError::Empty`] when no triangle has non-zero area.
    pub fn with_options(mesh: &Mesh, options: &SdfOptions) -> Result<Self, SdfError> {
        use rayon::prelude::*;
        // Triangles with non-zero area only; their hierarchy is built while
        // the topology report (which decides the sign method) is computed.
        let keep: Vec<u32> = (0..mesh.triangle_count() as u32)
            .into_par_iter()
            .filter(|&t| {
                let [a, b, c] = mesh.triangle(t as usize);
                (b - a).cross(c - a).length_squared() > 0.0
            })
            .collect();
        if keep.is_empty() {
            return Err(SdfError::Empty);
        }
        let skipped = mesh.triangle_count() - keep.len();
        let pseudo = options.sign != SignMode::WindingNumber;
        let only_if_manifold = options.sign == SignMode::Auto;
        let (report, (bvh, normals)) = rayon::join(
            || mesh.report(),
            || {
                rayon::join(
                    || {
                        let boxes: Vec<obvhs::aabb::Aabb> = keep
                            .par_iter()
                            .map(|&t| to32(&Aabb::from_points(&mesh.triangle(t as usize))))
                            .collect();
                        let params = obvhs::BvhBuildParams {
                            max_prims_per_leaf: 16,
                            ..obvhs::BvhBuildParams::fast_build()
                        };
                        obvhs::bvh2::builder::build_bvh2(&boxes, params, &mut Default::default())
                    },
                    || normals(mesh, &keep, pseudo, only_if_manifold),
                )
            },
        );
        let solid = report.is_closed_manifold();
        let method = match options.sign {
            SignMode::Auto if solid => SignMethod::Pseudonormal,
            SignMode::Auto | SignMode::WindingNumber => SignMethod::WindingNumber,
            SignMode::Pseudonormal => SignMethod::Pseudonormal,
        };
        let warning = (!solid).then(|| {
            format!(
                "mesh is not a closed oriented manifold ({} boundary, {} non-manifold, {} misoriented edges, {} degenerate triangles): sign from the {}",
                report.boundary_edges,
                report.nonmanifold_edges,
                report.misoriented_edges,
                report.degenerate_triangles,
                match method {
                    SignMethod::WindingNumber => "generalized winding number",
                    SignMethod::Pseudonormal => "pseudonormals, as requested (may be wrong)",
                }
            )
        });

        let mut sdf = MeshSdf {
            tris: Vec::new(),
            tri_boxes: Vec::new(),
            tri_boxes32: Vec::new(),
            boxes32: Vec::new(),
            nodes32: Vec::new(),
            tris32: Vec::new(),
            scale: 0.0,
            closed: false,
            ids: Vec::new(),
            nodes: Vec::with_capacity(bvh.nodes.len()),
            dipoles: Vec::new(),
            face_n: Vec::new(),
            edge_n: Vec::new(),
            vert_n: Vec::new(),
            corners: Vec::new(),
            method,
            beta: options.winding_beta.max(1.0),
            bounds: mesh.bounds(),
            warning,
            skipped,
            margin: 0.0,
            solid: false,
        };
        sdf.flatten(&bvh, mesh, &keep);
        sdf.tri_boxes32 = sdf
            .tri_boxes
            .par_iter()
            .map(|&[lo, hi]| packet::box32(lo, hi))
            .collect();
        sdf.boxes32 = sdf
            .nodes
            .par_iter()
            .map(|n| packet::box32(n.min, n.max))
            .collect();
        sdf.nodes32 = sdf.packet_nodes();
        sdf.tris32 = sdf
            .tris
            .par_iter()
            .map(|&t| packet::TriF32::new(t))
            .collect();
        sdf.scale = sdf.bounds.min.abs().max(sdf.bounds.max.abs()).max_element();
        sdf.margin = 1e-13 * (1.0 + sdf.bounds.min.abs().max(sdf.bounds.max.abs()).max_element());
        sdf.closed = normals.cycle;
        sdf.face_n = normals.face;
        if method == SignMethod::Pseudonormal {
            sdf.edge_n = normals.edge;
            sdf.vert_n = normals.vert;
            sdf.corners = mesh.triangles().to_vec();
        }
        sdf.dipoles = vec![Dipole::default(); sdf.nodes.len()];
        sdf.fit_dipoles(0);
        if options.sign == SignMode::Auto && method == SignMethod::Pseudonormal {
            // A closed oriented manifold that self-intersects is not the
            // boundary of a solid: pseudonormal signs are inconsistent
            // there, the winding number is not.
            let pairs = sdf.self_intersections();
            sdf.solid = pairs.is_empty() && skipped == 0;
            if let Some(&(a, b)) = pairs.first() {
                sdf.method = SignMethod::WindingNumber;
                sdf.warning = Some(format!(
                    "mesh self-intersects ({} triangle pairs, e.g. triangles {a} and {b}): sign from the generalized winding number",
                    pairs.len()
                ));
            }
        }
        Ok(sdf)
    }

    /// The pairs of triangles (input ids, lower first, sorted) that
    /// intersect other than in the vertices and edge they share, by exact
    /// predicates ([`crate::selfx::triangles_intersect`]); triangles of zero
    /// area are not considered. Parallel; the result does not depend on the
    /// thread count.
    #[must_use]
    pub fn self_intersections(&self) -> Vec<(u32, u32)> {
        use rayon::prelude::*;
        // One traversal per leaf (up to eight triangles) for the leaves
        // whose boxes overlap it, each pair of leaves once.
        let leaves: Vec<u32> = (0..self.nodes.len() as u32)
            .filter(|&n| self.nodes[n as usize].count > 0)
            .collect();
        let mut pairs: Vec<(u32, u32)> = leaves
            .par_iter()
            .flat_map_iter(|&l| {
                let leaf = &self.nodes[l as usize];
                let (lo, hi) = (leaf.min, leaf.max);
                let overlaps = |a: DVec3, b: DVec3| a.cmple(hi).all() && b.cmpge(lo).all();
                let mut out = Vec::new();
                let mut stack = vec![0u32];
                while let Some(n) = stack.pop() {
                    let node = &self.nodes[n as usize];
                    if !overlaps(node.min, node.max) {
                        continue;
                    }
                    if node.count == 0 {
                        stack.push(node.a);
                        stack.push(node.b);
                        continue;
                    }
                    if node.a < leaf.a {
                        continue;
                    }
                    for s in leaf.a as usize..(leaf.a + leaf.count) as usize {
                        let [sl, sh] = self.tri_boxes[s];
                        if !(sl.cmple(node.max).all() && sh.cmpge(node.min).all()) {
                            continue;
                        }
                        let first = if node.a == leaf.a {
                            s + 1
                        } else {
                            node.a as usize
                        };
                        for t in first..(node.a + node.count) as usize {
                            let [tl, th] = self.tri_boxes[t];
                            if tl.cmple(sh).all()
                                && th.cmpge(sl).all()
                                && crate::selfx::triangles_intersect(&self.tris[s], &self.tris[t])
                            {
                                let (a, b) = (self.ids[s], self.ids[t]);
                                out.push((a.min(b), a.max(b)));
                            }
                        }
                    }
                }
                out
            })
            .collect();
        pairs.sort_unstable();
        pairs
    }

    /// Copies the obvhs hierarchy into our layout — the two children of a
    /// node side by side after their parent, leaves' triangles in traversal
    /// order — with exact `f64` boxes: the node structure in one sequential
    /// pass, the triangles and boxes in parallel.
    fn flatten(&mut self, bvh: &obvhs::bvh2::Bvh2, mesh: &Mesh, keep: &[u32]) {
        use rayon::prelude::*;
        // Slot -> index into `keep`, in traversal order.
        let mut order: Vec<u32> = Vec::with_capacity(keep.len());
        let empty = Node {
            min: DVec3::ZERO,
            max: DVec3::ZERO,
            a: 0,
            count: 0,
            b: 0,
        };
        self.nodes.clear();
        self.nodes.push(empty);
        // (obvhs node, our node)
        let mut stack = vec![(0usize, 0u32)];
        while let Some((n, me)) = stack.pop() {
            let node = &bvh.nodes[n];
            if node.is_leaf() {
                let range =
                    node.first_index as usize..(node.first_index + node.prim_count) as usize;
                self.nodes[me as usize].a = order.len() as u32;
                self.nodes[me as usize].count = node.prim_count;
                order.extend_from_slice(&bvh.primitive_indices[range]);
            } else {
                let l = self.nodes.len() as u32;
                self.nodes.push(empty);
                self.nodes.push(empty);
                self.nodes[me as usize].a = l;
                self.nodes[me as usize].b = l + 1;
                // Left subtree first.
                stack.push((node.first_index as usize + 1, l + 1));
                stack.push((node.first_index as usize, l));
            }
        }
        self.ids = order.par_iter().map(|&k| keep[k as usize]).collect();
        self.tris = self
            .ids
            .par_iter()
            .map(|&t| mesh.triangle(t as usize))
            .collect();
        self.tri_boxes = self
            .tris
            .par_iter()
            .map(|&[a, b, c]| [a.min(b).min(c), a.max(b).max(c)])
            .collect();
        let boxes = &self.tri_boxes;
        self.nodes.par_iter_mut().for_each(|n| {
            if n.count > 0 {
                let slots = &boxes[n.a as usize..(n.a + n.count) as usize];
                n.min = slots.iter().fold(DVec3::INFINITY, |m, b| m.min(b[0]));
                n.max = slots.iter().fold(DVec3::NEG_INFINITY, |m, b| m.max(b[1]));
            }
        });
        // Children come after their parent: inner boxes bottom-up.
        for n in (0..self.nodes.len()).rev() {
            let node = self.nodes[n];
            if node.count == 0 {
                let (l, r) = (self.nodes[node.a as usize], self.nodes[node.b as usize]);
                self.nodes[n].min = l.min.min(r.min);
                self.nodes[n].max = l.max.max(r.max);
            }
        }
    }

    fn fit_dipoles(&mut self, n: usize) -> Dipole {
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

    /// The sign method in use.
    #[must_use]
    pub fn sign_method(&self) -> SignMethod {
        self.method
    }

    /// A warning when the mesh is not a closed oriented manifold.
    #[must_use]
    pub fn warning(&self) -> Option<&str> {
        self.warning.as_deref()
    }

    /// Zero-area triangles left out (they bound nothing).
    #[must_use]
    pub fn skipped_triangles(&self) -> usize {
        self.skipped
    }

    /// Number of triangles in the hierarchy.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    /// The closest point of the surface, searching only closer than
    /// `sqrt(bound2)` (pass `f64::INFINITY` for no bound); `None` if nothing
    /// is that close.
    fn closest_within(&self, p: DVec3, bound2: f64) -> Option<(f64, usize, DVec3, Feature)> {
        self.closest_seeded(p, bound2, None)
    }

    /// [`Self::closest_within`] starting from a candidate triangle slot
    /// (the previous query's closest, for coherent queries): its distance
    /// is an upper bound that prunes most of the hierarchy at once.
    fn closest_seeded(
        &self,
        p: DVec3,
        mut bound2: f64,
        seed: Option<usize>,
    ) -> Option<(f64, usize, DVec3, Feature)> {
        let mut best: Option<(f64, usize, DVec3, Feature)> = None;
        if let Some(s) = seed {
            let [a, b, c] = self.tris[s];
            let (q, f) = closest_on_triangle(p, a, b, c);
            let e2 = p.distance_squared(q);
            if e2 <= bound2 {
                bound2 = e2;
                best = Some((e2, s, q, f));
            }
        }
        let mut stack: [(f64, u32); 64] = [(0.0, 0); 64];
        let mut top = 1;
        stack[0] = (box_dist2(p, self.nodes[0].min, self.nodes[0].max), 0);
        while top > 0 {
            top -= 1;
            let (d2, n) = stack[top];
            if d2 > bound2 {
                continue;
            }
            let node = &self.nodes[n as usize];
            if node.count > 0 {
                for s in node.a as usize..(node.a + node.count) as usize {
                    // The triangle's own box: a cheap lower bound.
                    let [lo, hi] = self.tri_boxes[s];
                    if box_dist2(p, lo, hi) > bound2 {
                        continue;
                    }
                    let [a, b, c] = self.tris[s];
                    let (q, f) = closest_on_triangle(p, a, b, c);
                    let e2 = p.distance_squared(q);
                    if e2 < bound2 || (e2 == bound2 && best.is_none()) {
                        bound2 = e2;
                        best = Some((e2, s, q, f));
                    } else if e2 == bound2 {
                        // Ties go to the lower input triangle id: determinism.
                        if let Some(bb) = best {
                            if self.ids[s] < self.ids[bb.1] {
                                best = Some((e2, s, q, f));
                            }
                        }
                    }
                }
            } else {
                let (l, r) = (&self.nodes[node.a as usize], &self.nodes[node.b as usize]);
                let dl = box_dist2(p, l.min, l.max);
                let dr = box_dist2(p, r.min, r.max);
                if top + 2 > stack.len() {
                    // Deeper than any balanced tree over 2^32 triangles;
                    // fall back to a slower but unbounded search.
                    return self.closest_within_slow(p, bound2, best);
                }
                if dl <= dr {
                    stack[top] = (dr, node.b);
                    stack[top + 1] = (dl, node.a);
                } else {
                    stack[top] = (dl, node.a);
                    stack[top + 1] = (dr, node.b);
                }
                top += 2;
            }
        }
        best
    }

    fn closest_within_slow(
        &self,
        p: DVec3,
        mut bound2: f64,
        mut best: Option<(f64, usize, DVec3, Feature)>,
    ) -> Option<(f64, usize, DVec3, Feature)> {
        for (s, &[a, b, c]) in self.tris.iter().enumerate() {
            let (q, f) = closest_on_triangle(p, a, b, c);
            let e2 = p.distance_squared(q);
            if e2 < bound2 || (e2 == bound2 && best.is_none_or(|bb| self.ids[s] < self.ids[bb.1])) {
                bound2 = e2;
                best = Some((e2, s, q, f));
            }
        }
        best
    }

    /// The closest point of the surface to `p`.
    #[must_use]
    pub fn closest(&self, p: DVec3) -> Closest {
        let (d2, s, q, f) = self
            .closest_within(p, f64::INFINITY)
            .expect("non-empty mesh");
        Closest {
            point: q,
            distance: d2.sqrt(),
            triangle: self.ids[s],
            feature: f,
        }
    }

    /// Unsigned distance to the surface.
    #[must_use]
    pub fn unsigned_distance(&self, p: DVec3) -> f64 {
        self.closest(p).distance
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

    fn sign_at(&self, p: DVec3, s: usize, q: DVec3, f: Feature) -> f64 {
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

    /// Signed distance at `p` with a known upper bound `hint` on the
    /// unsigned distance (`f64::INFINITY` for none), and the sign of a point
    /// `known` at distance `< |known_value|` of `p` if one is at hand.
    fn signed_with(
        &self,
        p: DVec3,
        hint: f64,
        known: Option<f64>,
        seed: &mut Option<usize>,
    ) -> f64 {
        let bound = if hint.is_finite() {
            (hint * (1.0 + 1e-12)).powi(2)
        } else {
            f64::INFINITY
        };
        let (d2, s, q, f) = match self.closest_seeded(p, bound, *seed) {
            Some(x) => x,
            None => self
                .closest_within(p, f64::INFINITY)
                .expect("non-empty mesh"),
        };
        *seed = Some(s);
        let d = d2.sqrt();
        if d == 0.0 {
            return 0.0;
        }
        let sign = match known {
            Some(sign) => sign,
            None => self.sign_at(p, s, q, f),
        };
        sign * d
    }

    /// Signed distances at a sequence of points, exploiting coherence
    /// between consecutive ones: the previous distance bounds the next
    /// (1-Lipschitz), and the previous sign carries over when no surface can
    /// lie between them. Identical to evaluating each point alone.
    pub fn values_coherent(&self, points: &[DVec3], out: &mut [f64]) {
        let mut prev: Option<(DVec3, f64)> = None;
        let mut seed = None;
        for (o, &p) in out.iter_mut().zip(points) {
            let v = match prev {
                Some((q, vq)) => {
                    let step = p.distance(q);
                    let known = (step < vq.abs() * (1.0 - 1e-12)).then(|| vq.signum());
                    self.signed_with(p, vq.abs() + step, known, &mut seed)
                }
                None => self.signed_with(p, f64::INFINITY, None, &mut seed),
            };
            *o = v;
            prev = Some((p, v));
        }
    }

    /// Samples the signed distance on a regular grid, `x` fastest
    /// (`index = x + nx * (y + ny * z)`), in parallel over pairs of `z`
    /// slices with rayon, in packets of 2 x 2 x 2 samples that share one
    /// descent of the hierarchy (see `mesh_sdf/packet.rs`); each sample is
    /// identical to [`ScalarField::value`] at its point, for any thread
    /// count. `progress` is called
    /// with the fraction done; returning `false` from `keep_going` cancels
    /// (the result is then `None`).
    pub fn sample_grid(
        &self,
        origin: DVec3,
        spacing: f64,
        dims: [usize; 3],
        progress: &(dyn Fn(f64) + Sync),
        keep_going: &(dyn Fn() -> bool + Sync),
    ) -> Option<Vec<f64>> {
        use rayon::prelude::*;
        let [nx, ny, nz] = dims;
        let mut out = vec![0.0; nx * ny * nz];
        if out.is_empty() {
            return Some(out);
        }
        let done = std::sync::atomic::AtomicUsize::new(0);
        let cancelled = std::sync::atomic::AtomicBool::new(false);
        let slabs = nz.div_ceil(2);
        out.par_chunks_mut(2 * nx * ny)
            .enumerate()
            .for_each(|(k, slab)| {
                if cancelled.load(std::sync::atomic::Ordering::Relaxed) || !keep_going() {
                    cancelled.store(true, std::sync::atomic::Ordering::Relaxed);
                    return;
                }
                self.sample_slab(origin, spacing, [nx, ny], 2 * k, slab);
                let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress(d as f64 / slabs as f64);
            });
        (!cancelled.load(std::sync::atomic::Ordering::Relaxed)).then_some(out)
    }

    /// Triangles (input ids) whose closed triangle may meet the box `b`.
    /// Visits the triangle slots of every leaf whose box meets `b`, until
    /// `visit` returns `false`.
    fn visit_leaves(&self, b: &Aabb, mut visit: impl FnMut(usize) -> bool) {
        // A fixed stack (the tree is far shallower than 64 levels), spilling
        // to the heap only if it were not.
        let mut fixed = [0u32; 64];
        let mut top = 1;
        let mut spill: Vec<u32> = Vec::new();
        loop {
            let n = if let Some(n) = spill.pop() {
                n
            } else if top > 0 {
                top -= 1;
                fixed[top]
            } else {
                break;
            };
            let node = &self.nodes[n as usize];
            if !(Aabb {
                min: node.min,
                max: node.max,
            })
            .intersects(b)
            {
                continue;
            }
            if node.count > 0 {
                for s in node.a as usize..(node.a + node.count) as usize {
                    if !visit(s) {
                        return;
                    }
                }
            } else if top + 2 <= fixed.len() {
                fixed[top] = node.a;
                fixed[top + 1] = node.b;
                top += 2;
            } else {
                spill.push(node.a);
                spill.push(node.b);
            }
        }
    }

    /// Slots of the triangles that may meet the box `b`, in input order.
    /// The triangle in slot `s` as a piece.
    fn piece(&self, s: usize) -> Piece {
        Piece {
            surface: PieceSurface::Triangle(self.tris[s]),
            to_local: glam::DAffine3::IDENTITY,
            flipped: false,
        }
    }

    /// The slots of the triangles that may meet some octant (input order),
    /// each with the octants it may meet (bit `i`: `octants[i]`), with the
    /// test of `slots_in`: one traversal for the parent, whose triangles
    /// are sorted among the octants. Every triangle that meets an octant
    /// meets the parent (the tests never miss one), so each octant gets all
    /// that `pieces` would give it.
    fn octant_slots(&self, parent: &Aabb, octants: &[Aabb; 8]) -> (Vec<usize>, Vec<u8>) {
        let mut slots = self.slots_in(parent);
        let boxes = octants.map(|b| b.padded(self.margin));
        // Octants that split the parent at one point (cube numbering: bit
        // `a` of `c` set for the upper half along axis `a`) are told apart
        // by each triangle's box against the two halves along each axis:
        // exactly the box tests of the octants. A triangle that meets the
        // parent and whose box meets one octant only meets that one (the
        // padded octants cover the padded parent), without the exact test.
        let (low, high) = (octants[0], octants[7]);
        let split = low.min == parent.min
            && high.max == parent.max
            && low.max == high.min
            && octants.iter().enumerate().all(|(c, o)| {
                (0..3).all(|a| {
                    let half = if c >> a & 1 == 1 { &high } else { &low };
                    o.min[a] == half.min[a] && o.max[a] == half.max[a]
                })
            });
        const LOWER: [u8; 3] = [0x55, 0x33, 0x0f];
        let (lp, hp) = (low.padded(self.margin), high.padded(self.margin));
        let mut masks = Vec::with_capacity(slots.len());
        for &s in &slots {
            let mut mask = 0u8;
            if split {
                let [lo, hi] = self.tri_boxes[s];
                let mut boxed = 0xffu8;
                for a in 0..3 {
                    if !(lo[a] <= lp.max[a] && hi[a] >= lp.min[a]) {
                        boxed &= !LOWER[a];
                    }
                    if !(lo[a] <= hp.max[a] && hi[a] >= hp.min[a]) {
                        boxed &= LOWER[a];
                    }
                }
                if boxed.count_ones() == 1 {
                    mask = boxed;
                } else {
                    for (c, bb) in boxes.iter().enumerate() {
                        if boxed >> c & 1 == 1 && self.slot_meets_exactly(s, bb) {
                            mask |= 1 << c;
                        }
                    }
                }
            } else {
                for (c, bb) in boxes.iter().enumerate() {
                    if self.slot_meets(s, bb) {
                        mask |= 1 << c;
                    }
                }
            }
            masks.push(mask);
        }
        let mut k = 0;
        slots.retain(|_| {
            k += 1;
            masks[k - 1] != 0
        });
        masks.retain(|&m| m != 0);
        (slots, masks)
    }

    fn slots_in(&self, b: &Aabb) -> Vec<usize> {
        let bb = b.padded(self.margin);
        let mut out = Vec::new();
        self.visit_leaves(&bb, |s| {
            if self.slot_meets(s, &bb) {
                out.push(s);
            }
            true
        });
        out.sort_unstable_by_key(|&s| self.ids[s]);
        out
    }

    /// Whether the triangle in slot `s` meets the (padded) box `bb`: its
    /// box first, then the exact overlap test.
    fn slot_meets(&self, s: usize, bb: &Aabb) -> bool {
        let [lo, hi] = self.tri_boxes[s];
        if !(lo.cmple(bb.max).all() && hi.cmpge(bb.min).all()) {
            return false;
        }
        self.slot_meets_exactly(s, bb)
    }

    /// [`MeshSdf::slot_meets`] after its box test.
    fn slot_meets_exactly(&self, s: usize, bb: &Aabb) -> bool {
        // A vertex in the box settles it (the exact test, which never
        // misses an overlap, would say so too, at 20 times the cost).
        let t = &self.tris[s];
        t.iter()
            .any(|&p| p.cmpge(bb.min).all() && p.cmple(bb.max).all())
            || triangle_box_overlap(t, bb)
    }

    /// Triangles (input ids, ascending) whose closed triangle may meet the
    /// box `b`.
    #[must_use]
    pub fn triangles_in(&self, b: &Aabb) -> Vec<u32> {
        self.slots_in(b).into_iter().map(|s| self.ids[s]).collect()
    }

    /// The exact number of crossings of the open segment `(a, b)` with the
    /// surface (see [`segment_crosses_triangle`]); `None` when an endpoint
    /// lies on the surface or the segment lies in a triangle's plane.
    #[must_use]
    pub fn count_crossings(&self, a: DVec3, b: DVec3) -> Option<usize> {
        let mut count = 0;
        self.visit_crossed(a, b, |_| {
            count += 1;
            true
        })
        .then_some(count)
    }

    /// Calls `hit` with the slot of every triangle the open segment `(a, b)`
    /// crosses ([`segment_crosses_triangle`]) until it returns `false`;
    /// returns `false` when it did or a crossing is degenerate.
    fn visit_crossed(&self, a: DVec3, b: DVec3, mut hit: impl FnMut(usize) -> bool) -> bool {
        let (lo, hi) = (a.min(b), a.max(b));
        let mut ok = true;
        self.visit_leaves(&Aabb::new(a, b), |s| {
            let [tl, th] = self.tri_boxes[s];
            if tl.cmple(hi).all() && th.cmpge(lo).all() {
                ok = match segment_crosses_triangle(a, b, &self.tris[s]) {
                    Some(true) => hit(s),
                    Some(false) => true,
                    None => false,
                };
            }
            ok
        });
        ok
    }
}

impl MeshSdf {
    /// The winding number's change from `a` to `b` on a closed mesh: the
    /// crossings of the open segment, `+1` entering (from the side the
    /// triangle's normal points to), `-1` leaving; `None` when a crossing
    /// is degenerate (as for [`Self::count_crossings`]).
    fn signed_crossings(&self, a: DVec3, b: DVec3) -> Option<i32> {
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

fn orient(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> f64 {
    let q = |v: DVec3| robust::Coord3D {
        x: v.x,
        y: v.y,
        z: v.z,
    };
    robust::orient3d(q(a), q(b), q(c), q(d))
}

/// Whether the open segment `(a, b)` crosses the triangle `t`.
///
/// Decided with exact orientation predicates. When the segment's line
/// passes exactly through an edge or a vertex of the triangle, the line is
/// perturbed symbolically by the translation `(e, e^2, e^3)`, `e -> 0`: the
/// two triangles sharing an edge (which traverse it in opposite directions)
/// then never both count a crossing, and exactly one triangle of a fan around
/// a vertex does. Returns `None` when the answer depends on more than that:
/// an endpoint in the triangle's plane, or the segment in that plane.
#[must_use]
pub fn segment_crosses_triangle(a: DVec3, b: DVec3, t: &[DVec3; 3]) -> Option<bool> {
    let tri = CrossingTriangle::new(t);
    // The endpoints' sides of the plane: in floating point where the
    // static error bound makes them certain (most segments), else exactly.
    match (tri.quick.side(a), tri.quick.side(b)) {
        (Some(x), Some(y)) if x == y => Some(false),
        (Some(x), Some(y)) => tri.crosses_with_sides(a, b, x, y),
        _ => tri.crosses_with_sides(a, b, tri.exact_side(a), tri.exact_side(b)),
    }
}

/// A triangle prepared for many [`segment_crosses_triangle`] tests: its
/// plane's floating-point filter is computed once, and the sides of the
/// segments' endpoints can be computed once per point
/// ([`CrossingTriangle::side`]) and shared by the segments that meet there.
#[derive(Clone, Copy)]
pub struct CrossingTriangle {
    t: [DVec3; 3],
    quick: crate::exact::QuickPlane,
}

impl std::fmt::Debug for CrossingTriangle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CrossingTriangle")
            .field("t", &self.t)
            .finish_non_exhaustive()
    }
}

impl CrossingTriangle {
    /// Prepares `t`.
    #[must_use]
    #[inline]
    pub fn new(t: &[DVec3; 3]) -> Self {
        CrossingTriangle {
            t: *t,
            quick: crate::exact::QuickPlane::new(t),
        }
    }

    /// The exact side of `p`: the sign (`1.0`, `-1.0` or `0.0` in the
    /// plane) of `(p - t0) . ((t1 - t0) x (t2 - t0))`.
    #[must_use]
    #[inline]
    pub fn side(&self, p: DVec3) -> f64 {
        self.quick.side(p).unwrap_or_else(|| self.exact_side(p))
    }

    fn exact_side(&self, p: DVec3) -> f64 {
        // orient3d is positive below the plane (where the triangle appears
        // clockwise), the opposite of the normal's side.
        let [v0, v1, v2] = self.t;
        let o = orient(v0, v1, v2, p);
        if o > 0.0 {
            -1.0
        } else if o < 0.0 {
            1.0
        } else {
            0.0
        }
    }

    /// [`CrossingTriangle::crosses_with_sides`] for a segment along the
    /// coordinate axis `axis` (`a` and `b` differ in that coordinate only):
    /// the same answer, from orientations in the plane across the axis
    /// (the 3D orientation of the segment with a triangle edge is the
    /// segment's signed length times the 2D orientation of the projected
    /// point and edge, exactly).
    #[must_use]
    pub fn crosses_axis_with_sides(
        &self,
        a: DVec3,
        b: DVec3,
        axis: usize,
        sa: f64,
        sb: f64,
    ) -> Option<bool> {
        if sa == 0.0 || sb == 0.0 || (sa > 0.0) == (sb > 0.0) {
            return self.crosses_with_sides(a, b, sa, sb);
        }
        let t = &self.t;
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let q = |p: DVec3| robust::Coord { x: p[u], y: p[v] };
        // orient3d(a, b, vi, vj) = -(b - a)[axis] * orient2d(a, vi, vj).
        let up = b[axis] > a[axis];
        let d = b - a;
        let mut sign = 0i8;
        for k in 0..3 {
            let (vi, vj) = (t[k], t[(k + 1) % 3]);
            let o = robust::orient2d(q(a), q(vi), q(vj));
            let s = if o == 0.0 {
                perturbed_sign(a, b, vi, vj, d)?
            } else if (o > 0.0) != up {
                1
            } else {
                -1
            };
            if sign == 0 {
                sign = s;
            } else if s != sign {
                return Some(false);
            }
        }
        Some(true)
    }

    /// [`segment_crosses_triangle`] for the segment `a -> b` whose ends
    /// have the sides `sa` and `sb` ([`CrossingTriangle::side`]).
    #[must_use]
    pub fn crosses_with_sides(&self, a: DVec3, b: DVec3, sa: f64, sb: f64) -> Option<bool> {
        let t = &self.t;
        if sa == 0.0 || sb == 0.0 {
            // An endpoint in the plane: a crossing only if it is in the
            // closed triangle, which the caller must treat as unresolved.
            if sa == 0.0 && sb == 0.0 {
                return None;
            }
            let p = if sa == 0.0 { a } else { b };
            return if point_in_triangle_coplanar(p, t) {
                None
            } else {
                Some(false)
            };
        }
        if (sa > 0.0) == (sb > 0.0) {
            return Some(false);
        }
        let d = b - a;
        let mut sign = 0i8;
        for k in 0..3 {
            let (vi, vj) = (t[k], t[(k + 1) % 3]);
            let o = orient(a, b, vi, vj);
            let s = if o > 0.0 {
                1
            } else if o < 0.0 {
                -1
            } else {
                perturbed_sign(a, b, vi, vj, d)?
            };
            if sign == 0 {
                sign = s;
            } else if s != sign {
                return Some(false);
            }
        }
        Some(true)
    }
}

/// Sign of the first non-zero component of `(b - a) x (vi - vj)`, exactly.
fn perturbed_sign(a: DVec3, b: DVec3, vi: DVec3, vj: DVec3, _d: DVec3) -> Option<i8> {
    use crate::exact::sign_cross_of_diffs as s;
    // w.x = d.y e.z - d.z e.y, w.y = d.z e.x - d.x e.z, w.z = d.x e.y - d.y e.x
    let wx = s((b.y, a.y), (vi.z, vj.z), (b.z, a.z), (vi.y, vj.y));
    if wx != 0 {
        return Some(wx);
    }
    let wy = s((b.z, a.z), (vi.x, vj.x), (b.x, a.x), (vi.z, vj.z));
    if wy != 0 {
        return Some(wy);
    }
    let wz = s((b.x, a.x), (vi.y, vj.y), (b.y, a.y), (vi.x, vj.x));
    (wz != 0).then_some(wz)
}

/// Whether `p`, known to lie in the triangle's plane, is in the closed
/// triangle (exact: 2D orientations in the best projection plane).
fn point_in_triangle_coplanar(p: DVec3, t: &[DVec3; 3]) -> bool {
    let n = (t[1] - t[0]).cross(t[2] - t[0]).abs();
    let (i, j) = if n.z >= n.x && n.z >= n.y {
        (0, 1)
    } else if n.y >= n.x {
        (2, 0)
    } else {
        (1, 2)
    };
    let q = |v: DVec3| robust::Coord { x: v[i], y: v[j] };
    let o: [f64; 3] = std::array::from_fn(|k| robust::orient2d(q(t[k]), q(t[(k + 1) % 3]), q(p)));
    (o.iter().all(|&x| x >= 0.0)) || (o.iter().all(|&x| x <= 0.0))
}

/// Conservative triangle-box overlap by separating axes (may report an
/// overlap for a triangle that only nearly touches the box, never misses
/// one beyond rounding of the padded box).
#[must_use]
pub fn triangle_box_overlap(t: &[DVec3; 3], b: &Aabb) -> bool {
    let c = b.center();
    let h = 0.5 * b.size();
    let v = t.map(|p| p - c);
    let e = [v[1] - v[0], v[2] - v[1], v[0] - v[2]];
    // Box face normals.
    for a in 0..3 {
        let (lo, hi) = (
            v[0][a].min(v[1][a]).min(v[2][a]),
            v[0][a].max(v[1][a]).max(v[2][a]),
        );
        if lo > h[a] || hi < -h[a] {
            return false;
        }
    }
    // Triangle normal.
    let n = e[0].cross(e[1]);
    let r = h.dot(n.abs());
    let s = n.dot(v[0]);
    if s.abs() > r * (1.0 + 1e-12) + 1e-300 {
        return false;
    }
    // Edge cross products.
    for ei in e {
        for a in 0..3 {
            let mut u = DVec3::ZERO;
            u[a] = 1.0;
            let axis = u.cross(ei);
            let p = v.map(|x| axis.dot(x));
            let (lo, hi) = (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]));
            let r = h.dot(axis.abs());
            let slack = 1e-12 * (r + lo.abs().max(hi.abs()));
            if lo > r + slack || hi < -r - slack {
                return false;
            }
        }
    }
    true
}

impl ScalarField for MeshSdf {
    fn value(&self, p: DVec3) -> f64 {
        // Seeded by the closest triangle of this thread's previous query on
        // this field (callers such as the octree query nearby points one
        // after another); the seed only bounds the search, the answer is
        // the same without it.
        let me = std::ptr::from_ref(self) as usize;
        let mut seed = LAST_CLOSEST.with(|c| {
            let (sdf, slot) = c.get();
            (sdf == me && slot < self.tris.len()).then_some(slot)
        });
        let v = self.signed_with(p, f64::INFINITY, None, &mut seed);
        if let Some(slot) = seed {
            LAST_CLOSEST.with(|c| c.set((me, slot)));
        }
        v
    }
    fn interval(&self, b: &Aabb) -> Interval {
        if b.is_empty() {
            return Interval::ENTIRE;
        }
        let c = b.center();
        let r = 0.5 * b.diagonal();
        if !r.is_finite() {
            return Interval::ENTIRE;
        }
        // The value at `c` is computed with rounding errors that grow with `|c|`.
        let slack = self.margin + 1e-14 * (c.abs().max_element() + r);
        Interval::around(self.value(c), r + slack)
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        let (d2, s, q, _) = self
            .closest_within(p, f64::INFINITY)
            .expect("non-empty mesh");
        if d2 == 0.0 {
            return self.face_n[self.ids[s] as usize];
        }
        let v = self.value(p);
        (p - q) / d2.sqrt() * v.signum()
    }
    fn values(&self, points: &[DVec3], out: &mut [f64]) {
        assert!(out.len() >= points.len(), "output slice too short");
        self.values_packets(points, &mut out[..points.len()]);
    }
    fn lipschitz(&self) -> Option<f64> {
        Some(1.0)
    }
    fn bounds(&self) -> Option<Aabb> {
        Some(self.bounds.padded(self.margin))
    }
    fn sign_is_crossing_parity(&self) -> bool {
        self.solid
    }
    fn crossing_point(&self, a: DVec3, b: DVec3) -> Option<DVec3> {
        // The one triangle the open segment crosses (exact count, as in
        // `count_crossings`), and its plane's intersection with the segment.
        let mut hit = None;
        let single = self.visit_crossed(a, b, |s| hit.replace(s).is_none());
        let t = self.tris[hit.filter(|_| single)?];
        let n = (t[1] - t[0]).cross(t[2] - t[0]);
        let (sa, sb) = (n.dot(a - t[0]), n.dot(b - t[0]));
        let s = sa / (sa - sb);
        (s.is_finite() && (0.0..=1.0).contains(&s)).then(|| a.lerp(b, s))
    }
    fn pieces(&self, b: &Aabb, out: &mut Vec<Piece>) -> bool {
        // No interval test first: a box that meets a triangle meets the
        // surface, so it is never sign-definite, and one that meets none
        // gets none from the BVH anyway.
        out.extend(self.slots_in(b).into_iter().map(|s| Piece {
            surface: PieceSurface::Triangle(self.tris[s]),
            to_local: glam::DAffine3::IDENTITY,
            flipped: false,
        }));
        true
    }
    fn pieces_of_octants(
        &self,
        parent: &Aabb,
        octants: &[Aabb; 8],
        out: &mut [Vec<Piece>; 8],
    ) -> [bool; 8] {
        let (slots, masks) = self.octant_slots(parent, octants);
        for (&s, &m) in slots.iter().zip(&masks) {
            for (o, list) in out.iter_mut().enumerate() {
                if m >> o & 1 == 1 {
                    list.push(self.piece(s));
                }
            }
        }
        [true; 8]
    }
    fn pieces_of_octants_masked(
        &self,
        parent: &Aabb,
        octants: &[Aabb; 8],
        out: &mut Vec<Piece>,
        masks: &mut Vec<u8>,
    ) -> [bool; 8] {
        let (slots, m) = self.octant_slots(parent, octants);
        out.extend(slots.iter().map(|&s| self.piece(s)));
        masks.extend(m);
        [true; 8]
    }
    fn meets_surface(&self, b: &Aabb) -> Option<bool> {
        // The test of `slots_in`, stopping at the first triangle.
        let bb = b.padded(self.margin);
        let mut hit = false;
        self.visit_leaves(&bb, |s| {
            hit = self.slot_meets(s, &bb);
            !hit
        });
        Some(hit)
    }
}

pub(crate) fn triangle_piece_crossings(t: &[DVec3; 3], a: DVec3, b: DVec3) -> RootCount {
    match segment_crosses_triangle(a, b, t) {
        Some(true) => RootCount::Exact(1),
        Some(false) => RootCount::Exact(0),
        None => RootCount::Unresolved,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each octant's list from one query for the parent holds every
    /// triangle that a query for the octant alone returns, in input order,
    /// both for octants that split the parent at a point (told apart by
    /// the triangles' boxes) and for others (each tested).
    #[test]
    fn octant_lists_hold_the_octants_own_pieces() {
        let mesh = crate::shapes::torus(1.0, 0.3, 96, 48);
        let sdf = MeshSdf::new(&mesh).unwrap();
        let mut rng = crate::testing::Rng::new(11);
        let ids = |list: &[Piece]| -> Vec<[DVec3; 3]> {
            list.iter()
                .map(|p| match p.surface {
                    PieceSurface::Triangle(t) => t,
                    _ => unreachable!(),
                })
                .collect()
        };
        let (mut split, mut checked) = (0, 0);
        for k in 0..400 {
            let c = DVec3::new(
                rng.range(-1.3, 1.3),
                rng.range(-1.3, 1.3),
                rng.range(-0.4, 0.4),
            );
            let h = rng.range(0.005, 0.3);
            let parent = Aabb::new(c - DVec3::splat(h), c + DVec3::splat(h));
            // Every other parent is split off centre, or into overlapping
            // boxes that do not split it.
            let mid = if k % 2 == 0 {
                c
            } else {
                c + DVec3::new(rng.range(-h, h), rng.range(-h, h), rng.range(-h, h))
            };
            let octants: [Aabb; 8] = std::array::from_fn(|i| {
                let corner = parent.corners()[i];
                if k % 4 == 3 {
                    Aabb::new(mid.lerp(corner, -0.1).clamp(parent.min, parent.max), corner)
                } else {
                    Aabb::new(mid, corner)
                }
            });
            split += usize::from(k % 4 != 3);
            let mut lists: [Vec<Piece>; 8] = Default::default();
            assert_eq!(
                sdf.pieces_of_octants(&parent, &octants, &mut lists),
                [true; 8]
            );
            for (o, list) in octants.iter().zip(&lists) {
                let mut own = Vec::new();
                assert!(sdf.pieces(o, &mut own));
                let (got, want) = (ids(list), ids(&own));
                // `want` in order within `got` (a superset is allowed).
                let mut it = got.iter();
                assert!(want.iter().all(|t| it.any(|g| g == t)), "box {k}");
                checked += want.len();
            }
        }
        assert!(
            split > 200 && checked > 2000,
            "{split} split, {checked} checked"
        );
    }

    /// The hierarchy (built by obvhs in parallel) is the same for any
    /// thread count, so every traversal order and every approximate
    /// winding number is too.
    #[test]
    fn hierarchy_does_not_depend_on_the_thread_count() {
        let mesh = crate::shapes::torus(1.0, 0.3, 256, 128);
        let build = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| MeshSdf::new(&mesh).unwrap())
        };
        let key = |s: &MeshSdf| {
            (
                s.ids.clone(),
                s.nodes
                    .iter()
                    .map(|n| (n.min.to_array(), n.max.to_array(), n.a, n.b, n.count))
                    .collect::<Vec<_>>(),
            )
        };
        let one = key(&build(1));
        for threads in [2, 3, 4] {
            assert!(one == key(&build(threads)), "{threads} threads");
        }
    }

    /// The prepared triangle's sides are the exact orientation's (the
    /// float filter never decides a point the exact predicate puts on the
    /// other side or in the plane), and tests from shared sides give
    /// `segment_crosses_triangle`'s answers, on small integer coordinates
    /// where points in the plane and segments through edges and vertices
    /// are common.
    #[test]
    fn prepared_triangle_sides_and_crossings_are_exact() {
        let mut rng = crate::testing::Rng::new(7);
        let grid = |rng: &mut crate::testing::Rng| {
            DVec3::new(
                (rng.f64() * 5.0).floor(),
                (rng.f64() * 5.0).floor(),
                (rng.f64() * 5.0).floor(),
            )
        };
        let (mut zero, mut crossed, mut axis_crossed) = (0, 0, 0);
        for i in 0..20_000 {
            let t = [grid(&mut rng), grid(&mut rng), grid(&mut rng)];
            let n = (t[1] - t[0]).cross(t[2] - t[0]);
            if n == DVec3::ZERO {
                continue;
            }
            let tri = CrossingTriangle::new(&t);
            let (a, b) = if i % 2 == 0 {
                (grid(&mut rng), grid(&mut rng))
            } else {
                // Slightly off the grid: the float filter decides these.
                let jit = DVec3::new(1e-3, -2e-3, 3e-3);
                (grid(&mut rng) + jit * rng.f64(), grid(&mut rng) - jit)
            };
            for p in [a, b] {
                // Exact in floating point on the grid; off it, robust's.
                let exact = if i % 2 == 0 {
                    (p - t[0]).dot(n)
                } else {
                    -orient(t[0], t[1], t[2], p)
                };
                assert_eq!(
                    tri.side(p),
                    exact.signum() * f64::from(u8::from(exact != 0.0))
                );
                zero += usize::from(exact == 0.0);
            }
            let got = tri.crosses_with_sides(a, b, tri.side(a), tri.side(b));
            assert_eq!(got, segment_crosses_triangle(a, b, &t), "{t:?} {a} {b}");
            crossed += usize::from(got == Some(true));
            // The same along an axis, from the 2D orientations: the 3D
            // orientation's sign is recovered exactly.
            let axis = i % 3;
            let mut e = a;
            e[axis] = if i % 4 < 2 {
                b[axis]
            } else {
                2.0 * a[axis] - b[axis]
            };
            if e != a {
                for k in 0..3 {
                    let (vi, vj) = (t[k], t[(k + 1) % 3]);
                    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                    let q = |p: DVec3| robust::Coord { x: p[u], y: p[v] };
                    let o2 = robust::orient2d(q(a), q(vi), q(vj));
                    let o3 = orient(a, e, vi, vj);
                    assert_eq!(
                        o3.signum() * f64::from(u8::from(o3 != 0.0)),
                        -(e[axis] - a[axis]).signum()
                            * o2.signum()
                            * f64::from(u8::from(o2 != 0.0))
                    );
                }
                let got = tri.crosses_axis_with_sides(a, e, axis, tri.side(a), tri.side(e));
                assert_eq!(got, segment_crosses_triangle(a, e, &t), "{t:?} {a} {e}");
                axis_crossed += usize::from(got == Some(true));
            }
        }
        assert!(
            zero > 1000 && crossed > 1000 && axis_crossed > 200,
            "{zero} {crossed} {axis_crossed}"
        );
    }
}
