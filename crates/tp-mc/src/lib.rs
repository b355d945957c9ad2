//! Marching Cubes for **tp**: case tables generated from first principles,
//! a per-cell polygonizer for any cell complex ([`CellComplex`]), and
//! watertight, deterministic, parallel uniform-grid extraction.
//!
//! ```
//! use tp_mc::{extract_grid, Grid, Settings};
//!
//! // A sphere of radius 0.7 sampled on 32^3 points in [-1, 1]^3 (x fastest).
//! let grid = Grid::cube(32, -1.0, 1.0);
//! let mut values = Vec::with_capacity(grid.len());
//! for z in 0..32 {
//!     for y in 0..32 {
//!         for x in 0..32 {
//!             values.push((grid.point(x, y, z).length() - 0.7) as f32);
//!         }
//!     }
//! }
//! let mesh = extract_grid(&values, &grid, &Settings::default())?;
//! let r = mesh.report();
//! assert!(r.closed && r.manifold && r.oriented);
//! assert_eq!((r.components.len(), r.euler), (1, 2));
//! assert!((r.volume - 4.0 / 3.0 * std::f64::consts::PI * 0.343).abs() < 0.02);
//! # Ok::<(), tp_mc::McError>(())
//! ```
//!
//! # Conventions
//! Fields and samples are **negative inside**; a value equal to the level
//! counts as positive (outside), everywhere. Output triangles are
//! counter-clockwise seen from outside (normals point from negative to
//! positive). Grid sample `(x, y, z)` is `values[x + nx * (y + ny * z)]`
//! (x fastest; numpy C order with shape `(nz, ny, nx)`), at
//! `origin + spacing * (x, y, z)`. Cube corner, edge and face numbering is
//! documented in [`cube`].
//!
//! # What is guaranteed
//! - The tables are generated in code ([`cube::generate_polygons`]) with one
//!   face rule that depends only on a face's own corners, so neighbouring
//!   cells always agree; callers may override ambiguous faces per face
//!   ([`cube::FaceDecision`]), and [`FaceRule::Asymptotic`] (the default for
//!   grids) does so from the face values, identically on both sides.
//! - Every vertex lies strictly inside its lattice edge and is shared by all
//!   cells around that edge: if every border sample is positive, the output
//!   of [`extract_grid`] / [`extract_field`] is closed, 2-manifold and
//!   consistently oriented, with no duplicate triangles (tested on all 256
//!   cases and on random grids). Without a positive border the surface is
//!   open where it meets the border, and otherwise still manifold.
//! - The output (vertex order included) is identical for any thread count.
//! - Malformed input (wrong size, NaN or infinite samples, bad geometry) is
//!   an [`McError`], never a panic.
//!
//! # Limits
//! - Uniform-grid MC reproduces the topology of the sampled field's
//!   piecewise (tri)linear model, not of the exact surface: features smaller
//!   than the spacing can vanish or merge. The certified path is the
//!   adaptive octree (`tp-octree`): it uses this crate's cube numbering
//!   ([`cube`]) and [`refine_root`], but polygonizes its
//!   leaves with its own polygonizer, from the loops the surface draws on
//!   each leaf's boundary. [`CellComplex`] and [`polygonize`] serve other
//!   cell complexes: a sampled grid ([`GridCells`]) or a caller's own,
//!   adaptive ones included (finer crossings on a face through
//!   [`CellComplex::face_polyline`]).
//! - Inside a cell, polygons are disks spanning face-segment cycles: no
//!   interior tunnels (see [`cube`] for what this means on the
//!   body-diagonal configuration).
//! - Crossings are clamped to `[2^-20, 1 - 2^-20]` of the edge, so a sample
//!   exactly at the level yields a vertex a hair away from it, not on it; no
//!   triangle is degenerate because of coincident vertices, but triangles
//!   can still be very thin where the surface passes close to a sample.
//! - Vertices are `u32`-indexed: at most `2^32 - 1` vertices per mesh.

mod complex;
pub mod cube;
mod error;
mod field;
mod grid;
pub mod npy;
mod settings;
mod slabs;
mod triangulate;

pub use complex::{polygonize, Cell, CellComplex, GridCells, VertexKey};
pub use cube::{CellPolygons, FaceDecision};
pub use error::McError;
pub use field::{extract_field, refine_root};
pub use grid::{extract_grid, Grid, GridValue};
pub use settings::{FaceRule, Interpolation, Settings};
pub use triangulate::triangulate_loop;

pub use tp_field;
