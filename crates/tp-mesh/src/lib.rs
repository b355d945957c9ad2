//! Triangle meshes for **tp**, the topology-preserving isosurface
//! extractor: boxes, indexed meshes and their topology, validated closed
//! manifolds, welding, exact self-intersection, generated test shapes,
//! exact predicates and (feature `io`, on by default) mesh I/O.
//!
//! Nothing here knows about scalar fields: a crate that wants to read a
//! mesh and report its genus takes this crate alone.
//!
//! ```
//! use tp_mesh::{shapes, ClosedManifold, EdgeMap};
//!
//! // A torus built by the crate itself: one closed component of genus 1.
//! let torus = shapes::torus(2.0, 0.5, 32, 16);
//! let report = torus.report();
//! assert!(report.closed && report.manifold && report.oriented);
//! assert_eq!((report.components.len(), report.euler, report.genus), (1, 0, Some(1)));
//! // Every edge of a closed manifold has two oppositely oriented sides.
//! let edges = EdgeMap::new(&torus);
//! assert!(edges.iter().all(|e| edges.sides(e).len() == 2));
//! let solid = ClosedManifold::new(torus).expect("a torus bounds a solid");
//! assert!(solid.mesh().report().volume > 0.0);
//! ```
//!
//! # Conventions
//! `f64` everywhere (glam's `DVec3`), right-handed coordinates, triangles
//! counter-clockwise seen from outside (outward normals).
//!
//! # What is guaranteed
//! - Every [`Mesh`] has finite coordinates and in-range indices.
//! - The [`TopologyReport`] is computed from the mesh's combinatorics alone
//!   (plus exact predicates for degenerate triangles); it makes no repairs.
//! - A [`ClosedManifold`] exists only if every edge has exactly two
//!   oppositely oriented triangles, every vertex is a single disk, and no
//!   triangle is degenerate.
//! - Readers never panic on malformed input: they return [`io::ReadError`]
//!   naming the file and, where the format has them, the line or element.

mod aabb;
mod edges;
pub mod exact;
mod fill;
mod hull;
mod manifold;
mod mesh;
mod number;
mod quality;
mod report_table;
pub mod selfx;
pub mod shapes;
pub mod testing;
mod topology;
pub mod union_find;
mod weld;

#[cfg(feature = "io")]
pub mod io;

pub use aabb::Aabb;
pub use edges::{EdgeId, EdgeMap, Side};
pub use hull::convex_hull;
pub use manifold::{ClosedManifold, ManifoldError, TopologyError};
pub use mesh::{Mesh, MeshError, TriangleId, VertexId};
pub use number::Sig;
pub use quality::{corner_angles, Quality};
pub use report_table::ReportTable;
pub use topology::{ComponentReport, TopologyReport};
pub use union_find::UnionFind;
pub use weld::{Repaired, WeldReport, Welded};

pub use glam::{DAffine3, DMat3, DQuat, DVec3};
