//! Errors of the octree.

use tp_field::exec::{Exec, MemoryExceeded};
use tp_field::Aabb;
use tp_mc::McError;

/// Why an octree could not be built or extracted.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OctreeError {
    /// `eps` is not a finite positive number.
    #[error("eps must be a finite positive length, got {0}")]
    InvalidEps(f64),
    /// A maximum depth above [`crate::MAX_DEPTH`].
    #[error("max depth {got} is above the supported {max}")]
    DepthTooLarge {
        /// Requested.
        got: u32,
        /// Supported.
        max: u32,
    },
    /// `eps` so small that the `eps` level is deeper than supported.
    #[error(
        "eps {eps} over a domain of width {width} needs depth {needed}, above the supported {max}"
    )]
    EpsTooSmall {
        /// The tolerance in world units.
        eps: f64,
        /// The domain's edge.
        width: f64,
        /// The depth it needs.
        needed: u32,
        /// Supported.
        max: u32,
    },
    /// The field's solid is unbounded (or empty) and no domain was given.
    #[error(
        "the solid is unbounded or empty (its field gives no bounds); give a domain box \
         (--domain X0 Y0 Z0 X1 Y1 Z1 on the command line, Options::domain in the library) \
         or intersect it with a box"
    )]
    NoDomain,
    /// The given domain is empty, flat or not finite.
    #[error("invalid domain box {0:?}")]
    InvalidDomain(Aabb),
    /// The cell budget would be exceeded.
    #[error(
        "cell budget exceeded: {cells} cells at level {level} (budget {budget}); \
         raise the budget (--max-cells), eps or lower the maximum depth"
    )]
    CellBudget {
        /// Cells there would be.
        cells: usize,
        /// The budget.
        budget: usize,
        /// The level being created.
        level: u32,
    },
    /// The job went past its memory budget
    /// ([`Exec::with_memory_budget`](tp_field::exec::Exec::with_memory_budget)),
    /// or the next level would have.
    #[error("{0}; raise the budget (--max-memory), eps or lower the maximum depth")]
    MemoryBudget(MemoryExceeded),
    /// The cancel flag was set.
    #[error("cancelled")]
    Cancelled,
    /// Polygonization failed, or a dedicated thread pool could not be
    /// created.
    #[error(transparent)]
    Mc(#[from] McError),
}

impl OctreeError {
    /// `Cancelled` said as what stopped it: the memory budget of `exec`
    /// when that was exceeded; other errors unchanged.
    #[must_use]
    pub fn explained(self, exec: &Exec) -> Self {
        match (self, exec.memory_exceeded()) {
            (OctreeError::Cancelled, Some(m)) => OctreeError::MemoryBudget(m),
            (e, _) => e,
        }
    }
}
