//! Marching Cubes for **tp**.
//!
//! Planned contents (see `docs/ARCHITECTURE.md`): the 256-case tables
//! generated from first principles, a per-cell polygonizer, watertight
//! uniform-grid extraction and the trait through which any cell complex is
//! polygonized. Nothing is implemented yet; the crate exists so that the
//! dependency order `tp-field -> tp-mc -> tp-octree -> tp-ops -> tp-cli` is
//! fixed from the start.

pub use tp_field;
