//! Geometry types, triangle meshes and their topology, mesh I/O and (soon)
//! scalar fields for **tp**, the topology-preserving isosurface extractor.
//!
//! ```
//! use tp_field::shapes;
//!
//! // A torus built by the crate itself: one closed component of genus 1.
//! let torus = shapes::torus(2.0, 0.5, 32, 16);
//! let report = torus.report();
//! assert!(report.closed && report.manifold && report.oriented);
//! assert_eq!((report.components.len(), report.euler, report.genus), (1, 0, Some(1)));
//! ```
//!
//! # Conventions
//! `f64` everywhere (glam's `DVec3`), right-handed coordinates, triangles
//! counter-clockwise seen from outside (outward normals), fields negative
//! inside.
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
mod bvh;
mod csg;
mod exact;
mod field;
mod interval;
mod manifold;
mod mesh;
pub mod mesh_sdf;
mod num;
pub mod poly;
mod primitives;
pub mod selfx;
pub mod shapes;
pub mod testing;
mod topology;
mod transform;
mod weld;

#[cfg(feature = "io")]
pub mod io;
#[cfg(feature = "io")]
pub mod scene;

pub use aabb::Aabb;
pub use bvh::{f32_down, f32_up};
pub use csg::{CsgError, Difference, Field, Intersection, Union};
pub use field::{Piece, PieceSurface, ScalarField};
pub use interval::Interval;
pub use manifold::{ClosedManifold, ManifoldError, TopologyError};
pub use mesh::{Mesh, MeshError, TriangleId, VertexId};
pub use mesh_sdf::{MeshSdf, SdfError, SdfOptions, SignMethod, SignMode};
pub use poly::{Poly3, RootCount};
pub use primitives::{
    Capsule, Cone, Cuboid, Cylinder, Ellipsoid, Plane, Polynomial, Quadric, Sphere, Torus,
};
pub use topology::{ComponentReport, TopologyReport};
pub use transform::{Complement, Offset, Similarity, TransformError, Transformed};
pub use weld::{WeldReport, Welded};

pub use glam::{DAffine3, DMat3, DQuat, DVec3};
