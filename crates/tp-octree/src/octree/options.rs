//! What [`Octree::build`](super::Octree::build) is asked for and what its
//! leaves are: the tolerance, the options, the criteria and the kinds of
//! leaves.

use tp_field::exec::Exec;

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

/// Options of [`Octree::build`](super::Octree::build) and [`crate::extract`],
/// and the one extraction config every application of tp-ops takes
/// (presets [`Options::fast`], [`Options::balanced`], [`Options::precise`]).
#[derive(Clone, Debug)]
pub struct Options {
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
    /// with [`OctreeError::CellBudget`], before the level is allocated. Refinement below a failing cell is
    /// capped separately, at twice the size of the tree when the last cell
    /// larger than `eps` was split (at least 2^20 cells). The cap is shared
    /// by unresolved regions (connected groups of failing cells), smallest
    /// first: a region that would exceed what is left has its failing cells
    /// reported as uncertified instead of split, and the others go on.
    pub max_cells: usize,
    /// Where it runs and how it is watched: the worker pool (the output
    /// does not depend on it), the cancel token (checked between levels
    /// and per cell; the build then stops with [`OctreeError::Cancelled`]),
    /// the progress sink (the fraction done) and the memory budget
    /// (checked before each level is allocated and watched while it is
    /// built; [`OctreeError::MemoryBudget`]).
    pub exec: Exec,
    /// Sharp features (ADR 0015): creases whose surface normals differ by
    /// more than this angle (degrees) get vertices on them, inside the
    /// certified cells and on their faces, wherever the certificate allows
    /// (the cells' topology argument is unchanged); `None` keeps every
    /// cell's plain polygon. Default: [`DEFAULT_FEATURE_ANGLE`].
    pub feature_angle: Option<f64>,
    /// Cells sized by error (issue 21): a cell up to
    /// [`FLAT_LEVELS`] levels above the `eps` level is a leaf, not split,
    /// when every surface piece that may meet it lies exactly in one plane
    /// and the criteria certify it; its polygon is then the plane's section
    /// of the cell up to the placement of its vertices, and its share of
    /// the Hausdorff bound is measured from them. `false` sizes every
    /// surface cell by `eps`. Default: `true`.
    pub flat_cells: bool,
}

/// How many levels above the `eps` level a flat cell may be a leaf
/// ([`Options::flat_cells`]): cells up to 64 times `eps` on a side.
pub const FLAT_LEVELS: u32 = 6;

/// The default [`Options::feature_angle`], in degrees.
pub const DEFAULT_FEATURE_ANGLE: f64 = 30.0;

/// The default is [`Options::fast`].
impl Default for Options {
    fn default() -> Self {
        Options {
            eps: Eps::Relative(1.0 / 64.0),
            max_depth: None,
            domain: None,
            max_cells: 40_000_000,
            exec: Exec::default(),
            feature_angle: Some(DEFAULT_FEATURE_ANGLE),
            flat_cells: true,
        }
    }
}

impl Options {
    /// The defaults with `eps` the fraction `r` of the solid's diagonal.
    #[must_use]
    pub fn relative(r: f64) -> Self {
        Options {
            eps: Eps::Relative(r),
            ..Options::default()
        }
    }

    /// The defaults with `eps` in world units.
    #[must_use]
    pub fn absolute(eps: f64) -> Self {
        Options {
            eps: Eps::Absolute(eps),
            ..Options::default()
        }
    }

    /// A quick look: `eps` 1/64 of the diagonal.
    #[must_use]
    pub fn fast() -> Self {
        Self::relative(1.0 / 64.0)
    }

    /// The everyday preset: `eps` 1/256 of the diagonal.
    #[must_use]
    pub fn balanced() -> Self {
        Self::relative(1.0 / 256.0)
    }

    /// Fine output: `eps` 1/1024 of the diagonal.
    #[must_use]
    pub fn precise() -> Self {
        Self::relative(1.0 / 1024.0)
    }

    /// The same options running in `exec`.
    #[must_use]
    pub fn with_exec(self, exec: Exec) -> Self {
        Options { exec, ..self }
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
