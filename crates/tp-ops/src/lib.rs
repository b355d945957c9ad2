//! The applications of **tp**, built on the certified octree.
//!
//! - [`boolean`]: boundary evaluation of Booleans of meshes and algebraic
//!   primitives (two operands), [`evaluate`]: of any CSG tree given as a
//!   scene ([`tp_field::scene`]); both return the mesh with its
//!   [`Certificate`](tp_octree::Certificate).
//!
//! Minkowski sums, simplification and remeshing are planned (see
//! `docs/ARCHITECTURE.md`).
//!
//! ```
//! use std::sync::Arc;
//! use tp_ops::{boolean, BooleanConfig, Op, Operand};
//! use tp_ops::tp_field::{shapes, Cylinder, DVec3, Field};
//!
//! // A cube (a mesh) minus a cylinder (a primitive) through it: genus 1.
//! let cube = Operand::Mesh(shapes::cuboid(DVec3::splat(2.0)));
//! let hole = Operand::Field(Arc::new(Cylinder { radius: 0.4, height: 3.0 }) as Field);
//! let out = boolean(&cube, &hole, Op::Difference, &BooleanConfig::fast())?;
//! assert!(out.certificate.certified);
//! assert_eq!(out.certificate.topology.genus, Some(1));
//! # Ok::<(), tp_ops::BooleanError>(())
//! ```

mod boolean;

pub use boolean::{boolean, evaluate, evaluate_field, BooleanConfig, BooleanError, Op, Operand};

pub use tp_field;
pub use tp_octree;
