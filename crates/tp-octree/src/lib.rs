//! The certified adaptive octree of **tp**.
//!
//! **Status: the octree itself is not implemented yet.** Planned contents
//! (see `docs/ARCHITECTURE.md` and DESIGN.md sections 4 and 5): adaptive
//! subdivision under the sampling criteria E, F, C and H, the certification
//! report, and crack-free Marching Cubes over the leaves.
//!
//! What exists today is the building block of the star-shape criteria (C and
//! F3): [`lp`], a maximum-margin linear program in two and three variables
//! (Seidel's randomized algorithm) that finds the point of a box farthest
//! inside a set of half-spaces, with the margin recomputed from the
//! constraints so that callers never trust solver internals.
//!
//! ```
//! use tp_octree::lp::{star_point, HalfSpace, Side};
//! use tp_octree::DVec3;
//!
//! // The eight faces of an octahedron |x| + |y| + |z| <= 1, outward normals.
//! let mut planes = Vec::new();
//! for sx in [-1.0, 1.0] {
//!     for sy in [-1.0, 1.0] {
//!         for sz in [-1.0, 1.0] {
//!             planes.push(HalfSpace::new(DVec3::new(sx, sy, sz), 1.0));
//!         }
//!     }
//! }
//! // From inside the cell [-0.5, 0.5]^3, the best point is the centre,
//! // 1 / sqrt 3 away from every face: the surface is star-shaped from it.
//! let p = star_point(&planes, DVec3::splat(-0.5), DVec3::splat(0.5), 1e-9).unwrap();
//! assert_eq!(p.side, Side::Inside);
//! assert!(p.point.length() < 1e-9);
//! assert!((p.margin - 1.0 / 3f64.sqrt()).abs() < 1e-12);
//! ```
//!
//! # Guarantees and limits
//! See [`lp`]: returned points lie in the box, margins are recomputed in
//! `f64` from the caller's constraints, invalid input is an error rather
//! than a panic, and output is bit-identical for identical input. Optimality
//! is up to the tolerances documented there.

pub mod lp;

pub use glam::DVec2;
pub use tp_mc::tp_field::DVec3;

pub use tp_mc;
