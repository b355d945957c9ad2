//! The applications of **tp**.
//!
//! Planned contents (see `docs/ARCHITECTURE.md`): Boolean boundary
//! evaluation, Minkowski sums, simplification and remeshing as free
//! functions with config structs. Nothing is implemented yet.

pub use tp_octree;
