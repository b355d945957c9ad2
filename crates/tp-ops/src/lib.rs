//! The applications of **tp**, built on the certified octree.
//!
//! - [`boolean`]: boundary evaluation of Booleans of meshes and algebraic
//!   primitives (two operands), [`evaluate`]: of any CSG tree given as a
//!   scene ([`tp_field::scene`]); both return the mesh with its
//!   [`Certificate`](tp_octree::Certificate).
//!
//! An application builds a [`Solid`] (a field with its label and
//! warnings; [`Solid::load`] reads a mesh file, a built-in `@NAME` mesh or
//! a scene file) and hands it to [`certify`] with the one extraction
//! config every application takes, [`Options`] (presets
//! [`Options::fast`], [`Options::balanced`], [`Options::precise`]; its
//! [`Exec`](tp_field::exec::Exec) holds the thread pool, the cancel token
//! and the progress sink).
//!
//! Layout: `operand.rs` (operands and the loader), `error.rs`,
//! `certify.rs` (the certified extraction), and one file per application
//! (`boolean.rs`, `minkowski.rs`: offsets by a signed distance and sums
//! with a ball or a convex polytope; `simplify/`: [`simplify`] and
//! [`remesh`] by checked edits, ADR 0014).
//!
//! Minkowski sums of two non-convex solids are planned (see
//! `docs/ARCHITECTURE.md`).
//!
//! ```
//! use std::sync::Arc;
//! use tp_ops::{boolean, Op, Operand, Options};
//! use tp_ops::tp_field::{shapes, Cylinder, DVec3, Field};
//!
//! // A cube (a mesh) minus a cylinder (a primitive) through it: genus 1.
//! let cube = Operand::Mesh(shapes::cuboid(DVec3::splat(2.0)));
//! let hole = Operand::Field(Arc::new(Cylinder { radius: 0.4, height: 3.0 }) as Field);
//! let out = boolean(&cube, &hole, Op::Difference, &Options::fast())?;
//! assert!(out.certificate.certified);
//! assert_eq!(out.certificate.topology.genus, Some(1));
//! # Ok::<(), tp_ops::BooleanError>(())
//! ```

mod boolean;
mod certify;
mod error;
mod minkowski;
mod operand;
mod simplify;
mod through_mesh;

pub use boolean::{boolean, evaluate, Op};
pub use certify::{certify, evaluate_field};
pub use error::{BooleanError, LoadError, ParseOpError};
pub use minkowski::{minkowski, minkowski_mesh, offset, MinkowskiOp, OffsetError, Tool};
pub use operand::{load_mesh, Operand, Solid};
pub use simplify::{remesh, simplify, RemeshOptions, Remeshed, Simplified, SimplifyError, Target};
pub use through_mesh::{minkowski_through_mesh, offset_through_mesh};
pub use tp_octree::{Eps, Options};

pub use tp_field;
pub use tp_octree;
