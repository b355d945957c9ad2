//! Scalar fields for **tp**, the topology-preserving isosurface extractor:
//! the [`ScalarField`] contract, conservative [`Interval`] arithmetic,
//! algebraic primitives with certified root counts ([`Poly3`]), CSG,
//! transforms, scene files (feature `io`) and the exact signed distance to
//! a triangle mesh ([`MeshSdf`]). The meshes themselves come from
//! [`tp_mesh`], re-exported here (`tp_field::Mesh`, `tp_field::io`, ...).
//!
//! ```
//! use tp_field::{Aabb, DVec3, ScalarField, Sphere};
//!
//! let ball = Sphere { radius: 1.0 };
//! assert_eq!(ball.value(DVec3::new(3.0, 0.0, 0.0)), 2.0);
//! // The interval over a box encloses every value in it.
//! let b = Aabb::new(DVec3::splat(0.5), DVec3::splat(0.6));
//! let i = ball.interval(&b);
//! assert!(i.contains(ball.value(DVec3::splat(0.55))));
//! ```
//!
//! # Conventions
//! `f64` everywhere (glam's `DVec3`), right-handed coordinates, triangles
//! counter-clockwise seen from outside (outward normals), fields negative
//! inside.
//!
//! # What is guaranteed
//! - [`ScalarField::interval`] encloses every value over its box (outward
//!   rounding); the conformance suite [`testing::check`] verifies it and the
//!   rest of the contract on any field.
//! - Root counts of the algebraic pieces are exact or reported unresolved
//!   ([`RootCount`]), never guessed.
//! - [`MeshSdf`]'s distance is exact up to rounding; its sign is the
//!   pseudonormal sign on closed oriented manifolds and the generalized
//!   winding number elsewhere (with a warning).

mod bvh;
pub mod coplanar;
mod csg;
pub mod exec;
mod field;
mod interval;
pub mod memory;
pub mod mesh_sdf;
mod num;
mod offset;
pub mod poly;
mod polytope_sum;
mod primitives;
pub mod testing;
mod transform;
mod warning;

#[cfg(feature = "io")]
pub mod scene;

pub use bvh::{f32_down, f32_up};
pub use csg::{CsgError, Difference, Field, Intersection, Union};
pub use field::{Piece, PieceSurface, ScalarField, Surface};
pub use interval::Interval;
pub use mesh_sdf::{MeshSdf, SdfError, SdfOptions, SignMethod, SignMode};
pub use offset::Offset;
pub use poly::{Poly3, RootCount};
pub use polytope_sum::{PolytopeSum, PolytopeSumError};
pub use primitives::{
    Capsule, Cone, Cuboid, Cylinder, Ellipsoid, Plane, Polynomial, Quadric, Sphere, Torus,
};
pub use tp_mesh;
use tp_mesh::exact;
#[cfg(feature = "io")]
pub use tp_mesh::io;
pub use tp_mesh::{
    convex_hull, Aabb, ClosedManifold, ComponentReport, EdgeId, EdgeMap, ManifoldError, Mesh,
    MeshError, Side, TopologyError, TopologyReport, TriangleId, UnionFind, VertexId, WeldReport,
    Welded,
};
pub use tp_mesh::{selfx, shapes};
pub use transform::{Complement, Similarity, TransformError, Transformed};
pub use warning::Warning;

pub use glam::{DAffine3, DMat3, DQuat, DVec3};
