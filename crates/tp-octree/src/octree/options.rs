//! What [`Octree::build`](super::Octree::build) is asked for and what its
//! leaves are: the tolerance, the options, the criteria and the kinds of
//! leaves.

use std::sync::atomic::AtomicBool;

use tp_field::Aabb;

#[cfg(doc)]
use crate::OctreeError;
#[cfg(doc)]
use tp_field::ScalarField;

/// The deepest supported subdivision level (lattice coordinates and edge
/// keys are packed into 64 bits).
pub const MAX_DEPTH: u32 = 18;

/// How many levels below the `eps` level the criteria may refine by
/// default before a cell is reported as uncertified.
pub const DEFAULT_EXTRA_DEPTH: u32 = 10;

/// The Hausdorff tolerance: the largest edge of a cell that meets the
/// surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Eps {
    /// In world units.
    Absolute(f64),
    /// As a fraction of the diagonal of the solid's bounds.
    Relative(f64),
}

/// Options of [`Octree::build`](super::Octree::build) and [`crate::extract`].
#[derive(Clone, Copy)]
pub struct Options<'a> {
    /// Hausdorff tolerance (criterion H). Default: 1/64 of the diagonal.
    pub eps: Eps,
    /// Deepest level; default: the `eps` level plus
    /// [`DEFAULT_EXTRA_DEPTH`], at most [`MAX_DEPTH`].
    pub max_depth: Option<u32>,
    /// The box to subdivide (made cubic). Default: the field's
    /// [`ScalarField::bounds`], padded by 1/16 of its largest extent and
    /// slightly shifted so that the lattice does not align with the
    /// solid's symmetry planes.
    pub domain: Option<Aabb>,
    /// Cell budget: subdivision down to `eps` that would exceed it stops
    /// with [`OctreeError::CellBudget`]. Refinement below a failing cell is
    /// capped separately, at twice the size of the tree when the last cell
    /// larger than `eps` was split (at least 2^20 cells): past that, failing
    /// cells are reported as uncertified instead of split.
    pub max_cells: usize,
    /// Worker threads: `None` uses rayon's global pool. The output does
    /// not depend on it.
    pub threads: Option<usize>,
    /// Checked between levels and per cell; when set the build stops with
    /// [`OctreeError::Cancelled`].
    pub cancel: Option<&'a AtomicBool>,
    /// Called with the fraction done (`0..=1`), possibly from worker
    /// threads.
    pub progress: Option<&'a (dyn Fn(f32) + Sync)>,
}

impl Default for Options<'_> {
    fn default() -> Self {
        Options {
            eps: Eps::Relative(1.0 / 64.0),
            max_depth: None,
            domain: None,
            max_cells: 40_000_000,
            threads: None,
            cancel: None,
            progress: None,
        }
    }
}

impl std::fmt::Debug for Options<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Options")
            .field("eps", &self.eps)
            .field("max_depth", &self.max_depth)
            .field("domain", &self.domain)
            .field("max_cells", &self.max_cells)
            .field("threads", &self.threads)
            .field("cancel", &self.cancel.is_some())
            .field("progress", &self.progress.is_some())
            .finish()
    }
}

/// The criterion a cell failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Criterion {
    /// E: an edge meets the surface more than once, or the count could not
    /// be certified (or a corner lies exactly on the surface).
    Edge,
    /// F: an ambiguous face, surface on a face without sign change, or a
    /// face section that is not star-shaped.
    Face,
    /// C: no star point of the right sign in the cell.
    Cell,
    /// H: the cell is larger than `eps` at the maximum depth.
    Hausdorff,
    /// The field does not expose its surface pieces, so E, F and C cannot
    /// be tested.
    NoSurfaceAccess,
}

impl Criterion {
    /// Every criterion, in report order.
    pub const ALL: [Criterion; 5] = [
        Criterion::Edge,
        Criterion::Face,
        Criterion::Cell,
        Criterion::Hausdorff,
        Criterion::NoSurfaceAccess,
    ];

    /// A short name (`"E"`, `"F"`, `"C"`, `"H"`, `"surface-access"`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Criterion::Edge => "E",
            Criterion::Face => "F",
            Criterion::Cell => "C",
            Criterion::Hausdorff => "H",
            Criterion::NoSurfaceAccess => "surface-access",
        }
    }
}

/// Why a leaf is a leaf.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LeafKind {
    /// The field's interval on the cell excludes 0.
    Empty,
    /// The criteria prove the surface does not meet the cell (no piece, or
    /// E, F and C with the corners' sign).
    NoSurface,
    /// A surface cell that passed E, F, C and H.
    Surface,
    /// Still failing a criterion at the maximum depth.
    Uncertified(Criterion),
}

/// A leaf cell: level, lower corner on the lattice of the finest level.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Leaf {
    /// Subdivision level (0 is the whole domain).
    pub level: u32,
    /// Lower corner in lattice units of the deepest level.
    pub min: [u32; 3],
    /// Why it is a leaf.
    pub kind: LeafKind,
}
