//! The certified adaptive octree of **tp**.
//!
//! Planned contents (see `docs/ARCHITECTURE.md`): adaptive subdivision under
//! the sampling criteria E, F, C and H, the certification report, and
//! crack-free Marching Cubes over the leaves. Nothing is implemented yet.

pub use tp_mc;
