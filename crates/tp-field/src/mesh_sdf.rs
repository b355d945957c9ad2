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

use crate::Warning;
use glam::DVec3;

mod closest;
mod crossings;
mod field;
mod hierarchy;
mod lanes;
mod packet;
mod pieces;
mod shells;
mod sign;

pub use closest::closest_on_triangle;
pub(crate) use crossings::triangle_piece_crossings;
pub use crossings::{segment_crosses_triangle, CrossingTriangle};
pub use pieces::triangle_box_overlap;
pub use sign::solid_angle;

use crate::bvh::{Hierarchy, Node};
use crate::{Aabb, Mesh};
use sign::Dipole;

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
    warning: Option<Warning>,
    skipped: usize,
    margin: f64,
    /// The mesh was verified to bound a solid (a closed oriented manifold
    /// without degenerate triangles or self-intersections, `SignMode::Auto`):
    /// its sign is the parity of exact triangle crossings.
    solid: bool,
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
        let (report, (tree, normals)) = rayon::join(
            || mesh.report(),
            || {
                rayon::join(
                    || {
                        let box_of = |k: usize| Aabb::from_points(&mesh.triangle(keep[k] as usize));
                        Hierarchy::new(keep.len(), box_of, 16)
                    },
                    || sign::normals(mesh, &keep, pseudo, only_if_manifold),
                )
            },
        );
        let solid = report.is_closed_manifold();
        let method = match options.sign {
            SignMode::Auto if solid => SignMethod::Pseudonormal,
            SignMode::Auto | SignMode::WindingNumber => SignMethod::WindingNumber,
            SignMode::Pseudonormal => SignMethod::Pseudonormal,
        };
        let warning = (!solid).then_some(Warning::NotClosedManifold {
            boundary_edges: report.boundary_edges,
            nonmanifold_edges: report.nonmanifold_edges,
            misoriented_edges: report.misoriented_edges,
            degenerate_triangles: report.degenerate_triangles,
            sign: method,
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
            nodes: Vec::new(),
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
        sdf.adopt(tree, mesh, &keep);
        sdf.tri_boxes32 = sdf
            .tri_boxes
            .par_iter()
            .map(|&[lo, hi]| crate::bvh::box32(lo, hi))
            .collect();
        sdf.boxes32 = sdf
            .nodes
            .par_iter()
            .map(|n| crate::bvh::box32(n.min, n.max))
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
                sdf.warning = Some(Warning::SelfIntersecting {
                    pairs: pairs.len(),
                    example: [a, b],
                });
            } else if let Some((shell, container, winding)) = shells::nested(mesh, &report) {
                // A shell inside another of the same orientation: the
                // pseudonormals would make the inner one a cavity.
                sdf.method = SignMethod::WindingNumber;
                sdf.solid = false;
                sdf.warning = Some(Warning::NestedShells {
                    shell,
                    container,
                    winding,
                });
            }
        }
        Ok(sdf)
    }

    /// The sign method in use.
    #[must_use]
    pub fn sign_method(&self) -> SignMethod {
        self.method
    }

    /// A warning when the mesh is not a closed oriented manifold.
    #[must_use]
    pub fn warning(&self) -> Option<&Warning> {
        self.warning.as_ref()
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
}
