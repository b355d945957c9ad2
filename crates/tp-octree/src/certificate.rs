//! The topology certificate returned with every extracted mesh.

use tp_field::tp_mesh::Sig;
use tp_field::{Aabb, TopologyReport};

use crate::octree::{Criterion, LeafKind, Octree};

/// Leaf counts by reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LeafCounts {
    /// The field's interval excludes 0.
    pub empty: usize,
    /// Proved free of surface by the criteria.
    pub no_surface: usize,
    /// Certified surface cells.
    pub surface: usize,
    /// Of those, the cells larger than eps whose surface lies in one plane
    /// ([`crate::Options::flat_cells`]).
    pub flat: usize,
    /// Still failing a criterion at the maximum depth.
    pub uncertified: usize,
}

impl LeafCounts {
    /// All leaves.
    #[must_use]
    pub fn total(&self) -> usize {
        self.empty + self.no_surface + self.surface + self.uncertified
    }
}

/// The sharp features an extraction placed (ADR 0015).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FeatureCounts {
    /// Certified cells whose polygon is fanned from a vertex on the crease
    /// or corner inside it.
    pub vertices: usize,
    /// Points on a crease where it crosses a face square with one chord.
    pub face_points: usize,
    /// Certified cells with a crease that kept the plain polygon (more than
    /// one loop, or the feature point outside the cell).
    pub fallbacks: usize,
}

/// A leaf that could not be certified.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UncertifiedCell {
    /// Its world box.
    pub bounds: Aabb,
    /// Its level.
    pub level: u32,
    /// The criterion it still fails.
    pub criterion: Criterion,
}

/// What an extraction guarantees, and where it could not.
///
/// When [`certified`](Certificate::certified) is `true`, every leaf passed
/// the sampling criteria and the output is a closed, oriented 2-manifold
/// with the genus and components of the exact surface, within
/// [`hausdorff_bound`](Certificate::hausdorff_bound) of it (two-sided),
/// under the assumptions of `docs/guarantee.md`. When it is `false`,
/// [`uncertified`](Certificate::uncertified), [`patch_failures`](Certificate::patch_failures)
/// and [`problems`](Certificate::problems) say where and why.
#[derive(Clone, Debug)]
pub struct Certificate {
    /// Every leaf certified and the output closed, manifold and oriented.
    pub certified: bool,
    /// The requested tolerance (world units).
    pub eps: f64,
    /// The largest diagonal of a certified surface cell: the two-sided
    /// Hausdorff bound achieved (0 when there is no surface).
    pub hausdorff_bound: f64,
    /// The subdivided domain.
    pub domain: Aabb,
    /// The deepest level allowed.
    pub max_depth: u32,
    /// The deepest level of any leaf.
    pub max_depth_reached: u32,
    /// Leaves by reason.
    pub leaves: LeafCounts,
    /// Leaves per level (index = level).
    pub depth_histogram: Vec<usize>,
    /// The uncertified leaves with their boxes and failing criterion.
    pub uncertified: Vec<UncertifiedCell>,
    /// Surface cells whose boundary curves could not be closed into loops,
    /// or whose doubly crossed edges could not be located on the finer
    /// lattice (only possible next to uncertified cells; their polygons are
    /// left out and the result is not certified).
    pub patch_failures: usize,
    /// Distinct lattice points whose field sign the tree holds: sampled,
    /// or derived from exact crossing counts (ADR 0009).
    pub samples: usize,
    /// Topology of the output mesh.
    pub topology: TopologyReport,
    /// Human-readable reasons why the result is not certified (empty when
    /// it is).
    pub problems: Vec<String>,
    /// Warnings about the input that do not void the certificate but say
    /// what it speaks about, e.g. a mesh operand that is not a closed
    /// manifold (its sign comes from the winding number). Filled by callers
    /// that know the inputs (`tp_ops`, the CLI); empty from
    /// [`crate::extract`].
    pub warnings: Vec<tp_field::Warning>,
    /// The sharp features placed (all zero with them turned off).
    pub features: FeatureCounts,
}

impl Certificate {
    pub(crate) fn new(
        tree: &Octree,
        topology: TopologyReport,
        patch_failures: usize,
        features: FeatureCounts,
        flat_bound: f64,
    ) -> Self {
        let mut leaves = LeafCounts::default();
        let mut depth_histogram = vec![0; tree.depth() as usize + 1];
        let mut uncertified = Vec::new();
        // A flat leaf's bound is measured on its polygon (`flat_bound`);
        // any other surface leaf's is its diagonal.
        let mut hausdorff_bound = flat_bound;
        let mut max_depth_reached = 0;
        for (i, l) in tree.leaves().iter().enumerate() {
            depth_histogram[l.level as usize] += 1;
            max_depth_reached = max_depth_reached.max(l.level);
            match l.kind {
                LeafKind::Empty => leaves.empty += 1,
                LeafKind::NoSurface => leaves.no_surface += 1,
                LeafKind::Surface => {
                    leaves.surface += 1;
                    if tree.planar(i).is_some() {
                        leaves.flat += 1;
                    } else {
                        hausdorff_bound = hausdorff_bound.max(tree.leaf_box(l).diagonal());
                    }
                }
                LeafKind::Uncertified(criterion) => {
                    leaves.uncertified += 1;
                    uncertified.push(UncertifiedCell {
                        bounds: tree.leaf_box(l),
                        level: l.level,
                        criterion,
                    });
                }
            }
        }
        let mut problems = Vec::new();
        if !uncertified.is_empty() {
            let by: Vec<String> = Criterion::ALL
                .iter()
                .filter_map(|&c| {
                    let n = uncertified.iter().filter(|u| u.criterion == c).count();
                    (n > 0).then(|| format!("{n} failing {}", c.name()))
                })
                .collect();
            let deepest = uncertified.iter().map(|u| u.level).max().unwrap_or(0);
            problems.push(format!(
                "{} uncertified cells, the deepest at level {deepest} of {} ({})",
                uncertified.len(),
                tree.depth(),
                by.join(", ")
            ));
        }
        if patch_failures > 0 {
            problems.push(format!(
                "{patch_failures} cells' boundary curves could not be closed into loops (next to uncertified cells); \
                 the holes they left are closed by fans"
            ));
        }
        if topology.triangles > 0 && !(topology.closed && topology.manifold && topology.oriented) {
            problems.push(format!(
                "the output is not a closed oriented manifold ({} boundary, {} non-manifold, \
                 {} misoriented edges)",
                topology.boundary_edges, topology.nonmanifold_edges, topology.misoriented_edges
            ));
        }
        Certificate {
            certified: problems.is_empty(),
            eps: tree.eps(),
            hausdorff_bound,
            domain: tree.domain(),
            max_depth: tree.depth(),
            max_depth_reached,
            leaves,
            depth_histogram,
            uncertified,
            patch_failures,
            samples: tree.samples(),
            topology,
            problems,
            warnings: Vec::new(),
            features,
        }
    }

    /// The certificate of an empty solid (its bounds are empty): certified,
    /// no cells, no surface.
    #[must_use]
    pub fn empty(eps: f64) -> Self {
        Certificate {
            certified: true,
            eps,
            hausdorff_bound: 0.0,
            domain: tp_field::Aabb::EMPTY,
            max_depth: 0,
            max_depth_reached: 0,
            leaves: LeafCounts::default(),
            depth_histogram: Vec::new(),
            uncertified: Vec::new(),
            patch_failures: 0,
            samples: 0,
            topology: tp_field::Mesh::empty().report(),
            problems: Vec::new(),
            warnings: Vec::new(),
            features: FeatureCounts::default(),
        }
    }

    /// Uncertified leaves failing `criterion`.
    #[must_use]
    pub fn uncertified_by(&self, criterion: Criterion) -> usize {
        self.uncertified
            .iter()
            .filter(|u| u.criterion == criterion)
            .count()
    }
}

/// The summary a user reads: the leaves, the depth, and either the
/// Hausdorff bound or why the result is not certified (the problems and
/// the first five uncertified cells). Lines are separated by `\n`, without
/// a final newline.
impl std::fmt::Display for Certificate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let l = &self.leaves;
        write!(
            f,
            "{} leaves ({} surface{}, {} empty, {} without surface, {} uncertified), depth {} of {}",
            l.total(),
            l.surface,
            if l.flat > 0 {
                format!(" ({} flat, larger than eps)", l.flat)
            } else {
                String::new()
            },
            l.empty,
            l.no_surface,
            l.uncertified,
            self.max_depth_reached,
            self.max_depth,
        )?;
        if self.certified {
            return write!(
                f,
                "\nCERTIFIED: genus and components as the exact surface, Hausdorff distance <= {}",
                Sig(self.hausdorff_bound)
            );
        }
        write!(f, "\nNOT CERTIFIED:")?;
        for p in &self.problems {
            write!(f, "\n  {p}")?;
        }
        for u in self.uncertified.iter().take(5) {
            let (a, b) = (u.bounds.min, u.bounds.max);
            write!(
                f,
                "\n  cell [{}, {}, {}]..[{}, {}, {}] fails {}",
                Sig(a.x),
                Sig(a.y),
                Sig(a.z),
                Sig(b.x),
                Sig(b.y),
                Sig(b.z),
                u.criterion.name()
            )?;
        }
        if self.uncertified.len() > 5 {
            write!(f, "\n  ... ({} more)", self.uncertified.len() - 5)?;
        }
        Ok(())
    }
}
