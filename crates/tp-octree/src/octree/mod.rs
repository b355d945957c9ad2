//! Adaptive subdivision of a cubic domain under the sampling criteria.

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use rustc_hash::{FxHashMap, FxHashSet};
use tp_field::{Aabb, DVec3, Piece, ScalarField};

use crate::criteria;
use crate::error::OctreeError;

pub(crate) mod lattice;

use lattice::{morton, CellKey, Corner, EdgeKey, FaceKey, GroupSlot, PointKey};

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

/// Options of [`Octree::build`] and [`crate::extract`].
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

/// An adaptive octree whose leaves passed (or are reported as failing) the
/// sampling criteria; see the [crate docs](crate).
pub struct Octree {
    origin: DVec3,
    width: f64,
    depth: u32,
    eps: f64,
    /// The first level whose cells are at most `eps` on a side.
    eps_level: u32,
    corners: Samples,
    /// The samples taken below the eps level again, in a map small enough
    /// to stay in cache: the extraction asks for many lattice points of
    /// those levels (face centres, edge midpoints of leaves) that were
    /// mostly never sampled.
    deep: FxHashMap<PointKey, f64>,
    leaves: Vec<Leaf>,
    /// The corner signs of each leaf (bit `c`: corner `c` negative) where
    /// the criteria read them (certified surface leaves), else 0: the
    /// extraction reads the signs of its squares' corners from here
    /// instead of the samples.
    cases: Vec<u8>,
    /// Per leaf, for a certified surface leaf none of whose edges crosses
    /// the surface twice: the star sides of its faces with four crossings
    /// (bit `f`: inside, as [`criteria::CellInfo::face_neg`]); else
    /// [`NOT_PLAIN`]. Away from split cells (`beside_split`), such a leaf's
    /// loops depend on these bits and its case alone.
    pub(crate) plain: Vec<u8>,
    /// The cells at or below the eps level that share a
    /// face or an edge with a split cell of their level: the only ones
    /// there that can have sampled points inside their faces and edges.
    beside_split: FxHashSet<CellKey>,
    /// Lattice edges of certified leaves that cross the
    /// surface twice (a sharp crease cut by the edge).
    doubles: FxHashSet<EdgeKey>,
    /// Faces of
    /// certified leaves with four or more crossings, and whether their star
    /// point is inside (which decides how the crossings pair up).
    face_neg: FxHashMap<FaceKey, bool>,
    /// Crossing parameters of single-triangle crossings of certified
    /// leaves' lowest-corner edges ([`criteria::CellInfo::at`]), sorted by
    /// edge.
    crossings: Vec<(EdgeKey, criteria::EdgeMark)>,
    /// The field each leaf was certified with: 0 for the whole field, `k`
    /// for the restriction `restrictions[k - 1]` (found by the field's
    /// [`ScalarField::meets_surface_restricted`] on a box, from the field
    /// with the index it holds), which is the whole field on the leaf.
    owners: Vec<u32>,
    restrictions: Vec<(u32, Aabb)>,
}

impl std::fmt::Debug for Octree {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Octree")
            .field("domain", &self.domain())
            .field("depth", &self.depth)
            .field("eps", &self.eps)
            .field("corners", &self.corners.len())
            .field("leaves", &self.leaves.len())
            .finish()
    }
}

/// [`Octree::plain`] of a leaf whose loops need the general polygonizer.
pub(crate) const NOT_PLAIN: u8 = 0x80;

/// The field's samples by lattice point, in maps by a hash of
/// the key, so that a batch of new samples is inserted in parallel (one
/// map's inserts were a serial 0.09 s of the armadillo union at 1/512).
#[derive(Clone)]
struct Samples {
    shards: Vec<FxHashMap<PointKey, f64>>,
}

impl Default for Samples {
    fn default() -> Self {
        Samples {
            shards: vec![FxHashMap::default(); 1 << Samples::BITS],
        }
    }
}

impl Samples {
    const BITS: u32 = 6;

    #[inline]
    fn shard(k: PointKey) -> usize {
        (k.bits().wrapping_mul(0x9e37_79b9_7f4a_7c15) >> (64 - Samples::BITS)) as usize
    }

    #[inline]
    fn get(&self, k: PointKey) -> Option<f64> {
        self.shards[Samples::shard(k)].get(&k).copied()
    }

    fn contains_key(&self, k: PointKey) -> bool {
        self.shards[Samples::shard(k)].contains_key(&k)
    }

    fn len(&self) -> usize {
        self.shards.iter().map(FxHashMap::len).sum()
    }

    /// Inserts the derived signs of `results` ([`Octree::classify_group`]):
    /// a point not held yet gets its value; a point held keeps its value,
    /// which must have the same sign. Returns false if some sign differs.
    /// (All derived values of a point are equal when their signs are, so
    /// the order of insertion does not matter.)
    fn insert_derived(&mut self, results: &[Classified]) -> bool {
        let n = self.shards.len();
        let buckets: Vec<Vec<Vec<(PointKey, f64)>>> = results
            .par_chunks(64)
            .map(|run| {
                let mut b = vec![Vec::with_capacity(32); n];
                for &(k, v) in run.iter().flat_map(Classified::derived) {
                    b[Samples::shard(k)].push((k, v));
                }
                b
            })
            .collect();
        self.shards
            .par_iter_mut()
            .enumerate()
            .map(|(i, map)| {
                map.reserve(buckets.iter().map(|b| b[i].len()).sum::<usize>() / 2);
                let mut agree = true;
                for &(k, v) in buckets.iter().flat_map(|b| &b[i]) {
                    let held = *map.entry(k).or_insert(v);
                    agree &= (held < 0.0) == (v < 0.0);
                }
                agree
            })
            .reduce(|| true, |a, b| a && b)
    }

    /// Removes the derived signs (the values of magnitude
    /// [`criteria::SIGN_ONLY`]).
    fn remove_derived(&mut self) {
        self.shards
            .par_iter_mut()
            .for_each(|map| map.retain(|_, v| v.abs() != criteria::SIGN_ONLY));
    }

    /// Inserts (or overwrites) the samples of `batch`, in parallel for
    /// large batches.
    fn insert_all(&mut self, batch: &[(PointKey, f64)]) {
        if batch.len() < 4096 {
            for &(k, v) in batch {
                self.shards[Samples::shard(k)].insert(k, v);
            }
            return;
        }
        let mut by_shard: Vec<Vec<(PointKey, f64)>> = vec![Vec::new(); self.shards.len()];
        for &(k, v) in batch {
            by_shard[Samples::shard(k)].push((k, v));
        }
        self.shards
            .par_iter_mut()
            .zip(by_shard)
            .for_each(|(map, part)| map.extend(part));
    }
}

/// The pieces of a group of up to eight cells from one query, each listed
/// once with the cells it may meet (bit `c`: cell `c` of the group), and
/// whether each cell's list is complete.
struct GroupPieces {
    ok: [bool; 8],
    pieces: Vec<Piece>,
    masks: Vec<u8>,
    /// The cells that have any piece.
    any: u8,
}

impl GroupPieces {
    /// Whether cell `c` is known to meet no surface piece.
    fn is_empty(&self, c: usize) -> bool {
        self.ok[c] && self.any >> c & 1 == 0
    }
}

/// The fields cells are evaluated with: the whole field first, then the
/// restrictions of it found for boxes, each listed once (by address).
struct Fields<'f> {
    list: Vec<&'f dyn ScalarField>,
    index: FxHashMap<usize, Vec<u32>>,
    /// For each listed restriction, the field index and the box it was
    /// found from.
    found: Vec<(u32, Aabb)>,
}

impl<'f> Fields<'f> {
    fn new(field: &'f dyn ScalarField) -> Self {
        let addr = std::ptr::from_ref(field).cast::<()>() as usize;
        Fields {
            list: vec![field],
            index: FxHashMap::from_iter([(addr, vec![0])]),
            found: Vec::new(),
        }
    }

    /// The index of `f` (found for box `b` from the field with index
    /// `from`), listed if new.
    fn id(&mut self, f: &'f dyn ScalarField, from: u32, b: Aabb) -> u32 {
        let addr = std::ptr::from_ref(f).cast::<()>() as usize;
        let same = self.index.entry(addr).or_default();
        // Same address and same type (a wrapper and its first field can
        // share an address).
        if let Some(&k) = same
            .iter()
            .find(|&&k| std::ptr::eq(self.list[k as usize], f))
        {
            return k;
        }
        let k = self.list.len() as u32;
        same.push(k);
        self.list.push(f);
        self.found.push((from, b));
        k
    }
}

/// What [`Octree::classify_group`] found for a group (fixed-size, so a
/// chunk's groups take one allocation).
struct Classified {
    /// Per cell (the first `cells`), `None` when cancelled.
    outcomes: [Option<Outcome>; 8],
    cells: u8,
    /// The corners whose signs were derived from crossing parities (the
    /// first `derived_len`), with their values ([`criteria::SIGN_ONLY`]
    /// magnitudes but the centre's).
    derived: [(PointKey, f64); 27],
    derived_len: u8,
    /// The signs could not be derived: the group is to be sampled and
    /// classified again.
    fallback: bool,
}

impl Default for Classified {
    fn default() -> Self {
        Classified {
            outcomes: [const { None }; 8],
            cells: 0,
            derived: [(PointKey::new([0; 3]), 0.0); 27],
            derived_len: 0,
            fallback: false,
        }
    }
}

impl Classified {
    /// The cells' outcomes, `None` where cancelled.
    fn cells(&self) -> &[Option<Outcome>] {
        &self.outcomes[..usize::from(self.cells)]
    }

    fn derived(&self) -> &[(PointKey, f64)] {
        &self.derived[..usize::from(self.derived_len)]
    }

    fn push(&mut self, outcome: Option<Outcome>) {
        self.outcomes[usize::from(self.cells)] = outcome;
        self.cells += 1;
    }
}

#[derive(Clone, Copy)]
enum Outcome {
    Leaf(LeafKind),
    /// A certified surface cell.
    Surface(criteria::CellInfo),
    /// Larger than `eps`.
    Split,
    /// Failing a criterion below `max_depth`.
    Refine(Criterion),
}

impl Octree {
    /// Subdivides the domain until every leaf is empty, proved free of
    /// surface, certified by E, F, C and H, or still failing at the maximum
    /// depth.
    ///
    /// # Errors
    /// Impossible parameters ([`OctreeError::InvalidEps`],
    /// [`OctreeError::DepthTooLarge`], [`OctreeError::EpsTooSmall`],
    /// [`OctreeError::NoDomain`]), [`OctreeError::CellBudget`],
    /// [`OctreeError::Cancelled`], and [`OctreeError::Mc`] holding
    /// [`tp_mc::McError::ThreadPool`] if a dedicated pool cannot be created.
    pub fn build(field: &dyn ScalarField, options: &Options<'_>) -> Result<Octree, OctreeError> {
        tp_mc::run_in_pool(options.threads, || Self::build_in_pool(field, options))?
    }

    fn build_in_pool(field: &dyn ScalarField, o: &Options<'_>) -> Result<Octree, OctreeError> {
        let solid = o.domain.or_else(|| field.bounds());
        let Some(bounds) = solid.filter(|b| {
            !b.is_empty() && b.min.is_finite() && b.max.is_finite() && b.size().max_element() > 0.0
        }) else {
            return Err(match o.domain {
                Some(b) => OctreeError::InvalidDomain(b),
                None => OctreeError::NoDomain,
            });
        };
        let ext = bounds.size().max_element();
        let eps = match o.eps {
            Eps::Absolute(e) => e,
            Eps::Relative(r) => r * bounds.diagonal(),
        };
        if !(eps.is_finite() && eps > 0.0) {
            return Err(OctreeError::InvalidEps(eps));
        }
        // The eps level: the first whose cells are at most eps on a side.
        let level_for = |w: f64| (w / eps).log2().ceil().max(0.0);
        let (origin, width, eps_level) = if o.domain.is_some() {
            (bounds.min, ext, level_for(ext))
        } else {
            // The solid's bounds padded by 1/16 of the extent and eps, then
            // widened so that the eps level's cells are eps on a side (less
            // 1e-12 of it, for rounding): criterion H allows cells of
            // exactly eps, and a cell count that depends on where eps
            // falls between powers of two (up to 4x more surface cells)
            // buys nothing.
            const SHIFT: [f64; 3] = [0.007_31, 0.004_19, 0.005_87];
            let padded = ext * (1.0 + 2.0 / 16.0 + 2.0 * 0.007_31) + 2.0 * eps;
            let level = level_for(padded);
            let w = (eps * level.exp2() * (1.0 - 1e-12)).max(padded);
            let c = bounds.center() + DVec3::from_array(SHIFT) * ext;
            (c - DVec3::splat(0.5 * w), w, level)
        };
        if eps_level > f64::from(MAX_DEPTH) {
            return Err(OctreeError::EpsTooSmall {
                eps,
                width,
                needed: eps_level as u32,
                max: MAX_DEPTH,
            });
        }
        let eps_level = eps_level as u32;
        let depth = match o.max_depth {
            Some(d) if d > MAX_DEPTH => {
                return Err(OctreeError::DepthTooLarge {
                    got: d,
                    max: MAX_DEPTH,
                })
            }
            Some(d) => d,
            None => (eps_level + DEFAULT_EXTRA_DEPTH).min(MAX_DEPTH),
        };
        let mut tree = Octree {
            origin,
            width,
            depth,
            eps,
            eps_level,
            corners: Samples::default(),
            deep: FxHashMap::default(),
            leaves: Vec::new(),
            cases: Vec::new(),
            plain: Vec::new(),
            beside_split: FxHashSet::default(),
            doubles: FxHashSet::default(),
            face_neg: FxHashMap::default(),
            crossings: Vec::new(),
            owners: Vec::new(),
            restrictions: Vec::new(),
        };
        let cancelled = || o.cancel.is_some_and(|c| c.load(Ordering::Relaxed));
        let mut active: Vec<[u32; 3]> = vec![[0; 3]];
        // The field each active cell is evaluated with (an index into
        // `fields`): the given one, or a restriction its parent's
        // `meets_surface_restricted` found (inherited by its descendants).
        let mut fields = Fields::new(field);
        let mut owner: Vec<u32> = vec![0];
        let (mut refined, mut refine_base) = (0usize, 0usize);
        for level in 0..=depth {
            if cancelled() {
                return Err(OctreeError::Cancelled);
            }
            let s = 1u32 << (depth - level);
            // At and below the eps level, a cell that no surface piece
            // meets is a leaf whatever its corners are: ask first, sample
            // only the corners of the others, and classify them with the
            // pieces already fetched (in chunks, to bound the memory the
            // piece lists take: 8192 cells' lists stay in cache until they
            // are classified, 1.2x faster than 32768 on the armadillo at
            // 1/512, and larger batches of samples gain little).
            let small = level >= tree.eps_level;
            let mut outcomes: Vec<Outcome> = Vec::with_capacity(active.len());
            if small {
                // At the eps level, the groups of a field whose sign is the
                // parity of its crossings take their corners' signs from
                // their centres and the lattice edges' crossings instead of
                // sampling them. Two answers for one lattice point that
                // disagree in sign (a rounding error somewhere) would make
                // cells disagree: the level is then evaluated again with
                // samples only.
                let mut parity = level == tree.eps_level;
                loop {
                    outcomes.clear();
                    let agreed = tree.classify_small(
                        &fields.list,
                        &active,
                        &owner,
                        level,
                        parity,
                        &mut outcomes,
                        &cancelled,
                    )?;
                    if agreed {
                        break;
                    }
                    tree.corners.remove_derived();
                    parity = false;
                }
            } else {
                // Above the eps level (and above the deepest level, whose
                // cells are reported with their corners) a cell is split
                // if the surface meets it and a leaf otherwise: a field
                // with surface access tells without samples (a mesh stops
                // at the first triangle in the box), and the corners of
                // the cells far from the surface are never evaluated
                // (0.2 s of the armadillo at 1/512). Fields that cannot
                // tell are sampled and classified.
                // A split cell's children are evaluated with the
                // restriction of its field to it, if the field has one.
                type Decided<'f> = Option<(Outcome, Option<&'f dyn ScalarField>)>;
                let decided: Option<Vec<Decided<'_>>> = (level < depth)
                    .then(|| {
                        active
                            .par_iter()
                            .zip(&owner)
                            .map(|(&m, &id)| {
                                if cancelled() {
                                    return Some(None);
                                }
                                let f = fields.list[id as usize];
                                match f.meets_surface_restricted(&tree.cell_box(m, s)) {
                                    (Some(true), sub) => Some(Some((Outcome::Split, sub))),
                                    (Some(false), _) => {
                                        Some(Some((Outcome::Leaf(LeafKind::NoSurface), None)))
                                    }
                                    (None, _) => None,
                                }
                            })
                            .collect()
                    })
                    .flatten();
                outcomes = match decided {
                    Some(part) => {
                        let part: Vec<_> = part
                            .into_iter()
                            .collect::<Option<_>>()
                            .ok_or(OctreeError::Cancelled)?;
                        part.into_iter()
                            .zip(active.iter().zip(&mut owner))
                            .map(|((out, sub), (&m, id))| {
                                if let Some(f) = sub {
                                    *id = fields.id(f, *id, tree.cell_box(m, s));
                                }
                                out
                            })
                            .collect()
                    }
                    None => {
                        tree.sample_corners(&fields.list, &active, &owner, s);
                        let part: Option<Vec<Outcome>> = active
                            .par_iter()
                            .zip(&owner)
                            .map_init(Vec::new, |pieces, (&m, &id)| {
                                (!cancelled()).then(|| {
                                    let f = fields.list[id as usize];
                                    tree.classify(f, m, level, None, pieces, None, None)
                                })
                            })
                            .collect();
                        part.ok_or(OctreeError::Cancelled)?
                    }
                };
            }
            // Refinement for failing criteria is capped: a tangential
            // contact fails on a whole surface and would grow fourfold per
            // level. Past the cap the failing cells of a level are reported
            // instead of split.
            let refine = outcomes
                .par_iter()
                .filter(|o| matches!(o, Outcome::Refine(_)))
                .count();
            if refine_base == 0 && !outcomes.par_iter().any(|o| matches!(o, Outcome::Split)) {
                // The eps level: every cell is now at most eps.
                refine_base = tree.leaves.len() + active.len();
            }
            let cap = (2 * refine_base).max(1 << 20).min(o.max_cells);
            let stop_refining = refined + 8 * refine > cap;
            if !stop_refining {
                refined += 8 * refine;
            }
            // E's marks of the certified cells, gathered in parallel (the
            // loop below keeps the rest, one cell after another).
            let log = tree.depth - level;
            tree.crossings
                .par_extend(active.par_iter().zip(&outcomes).flat_map_iter(|(&m, out)| {
                    let at = match out {
                        Outcome::Surface(info) => info.at,
                        _ => [None; 3],
                    };
                    (0..3).filter_map(move |axis| at[axis].map(|t| (EdgeKey::new(m, axis, log), t)))
                }));
            // Room for this level's leaves and the next level's cells at
            // once (growing the lists cost 0.02 s of the armadillo union's
            // 660 k cells at its eps level).
            let splits = outcomes
                .par_iter()
                .filter(|o| match o {
                    Outcome::Split => true,
                    Outcome::Refine(_) => !stop_refining,
                    _ => false,
                })
                .count();
            let leaves = active.len() - splits;
            tree.leaves.reserve(leaves);
            tree.cases.reserve(leaves);
            tree.plain.reserve(leaves);
            tree.owners.reserve(leaves);
            let mut next = Vec::with_capacity(8 * splits);
            let mut next_owner = Vec::with_capacity(8 * splits);
            for ((&m, &id), out) in active.iter().zip(&owner).zip(outcomes) {
                let (mut case, mut plain) = (0, NOT_PLAIN);
                let kind = match out {
                    Outcome::Leaf(kind) => kind,
                    Outcome::Surface(info) => {
                        tree.record(m, level, &info);
                        case = info.case;
                        if info.doubles == 0 {
                            plain = info.face_neg;
                        }
                        LeafKind::Surface
                    }
                    Outcome::Refine(c) if stop_refining => LeafKind::Uncertified(c),
                    Outcome::Split | Outcome::Refine(_) => {
                        if small {
                            tree.mark_beside_split(m, level);
                        }
                        let h = s / 2;
                        next.extend(Corner::ALL.map(|c| c.of(m, h)));
                        next_owner.extend([id; 8]);
                        continue;
                    }
                };
                tree.leaves.push(Leaf {
                    level,
                    min: m,
                    kind,
                });
                tree.cases.push(case);
                tree.plain.push(plain);
                tree.owners.push(id);
            }
            let cells = tree.leaves.len() + next.len();
            if cells > o.max_cells {
                return Err(OctreeError::CellBudget {
                    cells,
                    budget: o.max_cells,
                    level: level + 1,
                });
            }
            if let Some(p) = o.progress {
                p((level + 1) as f32 / (depth + 1) as f32);
            }
            active = next;
            owner = next_owner;
            if active.is_empty() {
                break;
            }
        }
        tree.crossings.par_sort_unstable_by_key(|c| c.0);
        tree.restrictions = fields.found;
        Ok(tree)
    }

    /// Classifies the cells `active` (with their fields' indices `owner`)
    /// of a level at or below the eps level, appending to `outcomes`, in
    /// chunks (to bound the memory the piece lists take: 8192 cells' lists
    /// stay in cache until they are classified, 1.2x faster than 32768 on
    /// the armadillo at 1/512, and larger batches of samples gain little).
    /// A cell that no surface piece meets is a leaf whatever its corners
    /// are: its pieces are asked first, and only the corners of the others
    /// are sampled, or with `parity` derived where the field allows it (the
    /// centres' values are kept as samples). Returns false if
    /// a derived sign disagreed with another answer for its point.
    #[allow(clippy::too_many_arguments)]
    fn classify_small(
        &mut self,
        fields: &[&dyn ScalarField],
        active: &[[u32; 3]],
        owner: &[u32],
        level: u32,
        parity: bool,
        outcomes: &mut Vec<Outcome>,
        cancelled: &(dyn Fn() -> bool + Sync),
    ) -> Result<bool, OctreeError> {
        const CHUNK: usize = 1 << 13;
        let s = self.lattice_size(level);
        // The corners of the cells with pieces of the groups still pending.
        let with_pieces = |chunk: &[[u32; 3]], owners: &[u32], pending: &[Option<GroupPieces>]| {
            chunk
                .chunks(8)
                .zip(owners.chunks(8))
                .zip(pending)
                .filter_map(|(cells, got)| got.as_ref().map(|got| (cells, got)))
                .flat_map(|((group, ids), got)| {
                    group
                        .iter()
                        .zip(ids)
                        .enumerate()
                        .filter(|&(c, _)| !got.is_empty(c))
                        .map(|(_, (&m, &id))| (m, id))
                })
                .unzip::<_, _, Vec<[u32; 3]>, Vec<u32>>()
        };
        for (chunk, owners) in active.chunks(CHUNK).zip(owner.chunks(CHUNK)) {
            // Cells come in groups of eight siblings: one query for their
            // parent, sorted among them by the field. A group that can take
            // its signs from crossings is classified at once, with its
            // pieces still in cache; the others keep their pieces until
            // their corners are sampled.
            let tree = &*self;
            let first: Vec<(Classified, Option<GroupPieces>)> = chunk
                .par_chunks(8)
                .zip(owners.par_chunks(8))
                .map_init(Vec::new, |scratch, (group, ids)| {
                    let got = tree.fetch_pieces(fields, group, ids, s);
                    if parity && tree.parity_group(fields, group, ids, s, &got) {
                        let f = fields[ids[0] as usize];
                        let centre = f.value(tree.point(group[0].map(|x| x + s)));
                        let done = tree.classify_group(
                            fields,
                            group,
                            ids,
                            level,
                            &got,
                            Some(centre),
                            scratch,
                            cancelled,
                        );
                        if !done.fallback {
                            return (done, None);
                        }
                    }
                    (Classified::default(), Some(got))
                })
                .collect();
            let (mut results, pending): (Vec<Classified>, Vec<Option<GroupPieces>>) =
                first.into_iter().unzip();
            if !self.corners.insert_derived(&results) {
                return Ok(false);
            }
            // The other groups (and those whose signs could not be
            // derived): sampled, after the derived signs went in (which
            // they then share), and classified.
            let again: Vec<usize> = (0..pending.len())
                .filter(|&g| pending[g].is_some())
                .collect();
            if !again.is_empty() {
                let (needed, needed_by) = with_pieces(chunk, owners, &pending);
                self.sample_corners(fields, &needed, &needed_by, s);
                let tree = &*self;
                let redone: Vec<Classified> = again
                    .par_iter()
                    .map_init(Vec::new, |scratch, &g| {
                        let cells = g * 8..(g * 8 + 8).min(chunk.len());
                        let got = pending[g].as_ref().expect("pending group");
                        tree.classify_group(
                            fields,
                            &chunk[cells.clone()],
                            &owners[cells],
                            level,
                            got,
                            None,
                            scratch,
                            cancelled,
                        )
                    })
                    .collect();
                for (&g, r) in again.iter().zip(redone) {
                    results[g] = r;
                }
            }
            if results
                .iter()
                .any(|r| r.cells().iter().any(Option::is_none))
            {
                return Err(OctreeError::Cancelled);
            }
            outcomes.par_extend(
                results
                    .par_iter()
                    .flat_map_iter(|r| r.cells().iter().flatten().copied()),
            );
        }
        Ok(true)
    }

    /// Records the cells of `level` that share a face or an edge with the
    /// cell at `m` of that level, which is split.
    fn mark_beside_split(&mut self, m: [u32; 3], level: u32) {
        let s = self.lattice_size(level);
        let n = 1u32 << self.depth;
        for d in 0..27u32 {
            let off = [d % 3, d / 3 % 3, d / 9];
            if !(1..=2).contains(&off.iter().filter(|&&o| o != 1).count()) {
                continue;
            }
            // The neighbour's lower corner, if it lies in the domain.
            let p: Option<Vec<u32>> = (0..3)
                .map(|k| (m[k] + off[k] * s).checked_sub(s).filter(|&x| x < n))
                .collect();
            if let Some(p) = p {
                self.beside_split
                    .insert(CellKey::new([p[0], p[1], p[2]], level));
            }
        }
    }

    /// Keeps what the extraction needs of a certified cell's criteria
    /// besides E's marks (`crossings`, gathered for a whole level): its
    /// doubly crossed edges and the star sides of its faces with four or
    /// more crossings (the first cell to record a face wins; certified
    /// neighbours agree).
    fn record(&mut self, m: [u32; 3], level: u32, info: &criteria::CellInfo) {
        let s = self.lattice_size(level);
        let log = self.depth - level;
        for e in 0..12 {
            if info.doubles >> e & 1 == 1 {
                self.doubles.insert(EdgeKey::of_cell(m, e, s));
            }
        }
        for f in 0..6 {
            if info.multi >> f & 1 == 1 {
                let axis = f / 2;
                let mut o = m;
                o[axis] += (f as u32 % 2) * s;
                self.face_neg
                    .entry(FaceKey::new(o, axis, log))
                    .or_insert(info.face_neg >> f & 1 == 1);
            }
        }
    }

    /// Whether the lattice edge `key` of a certified leaf crosses the
    /// surface twice.
    pub(crate) fn is_double(&self, key: EdgeKey) -> bool {
        self.doubles.contains(&key)
    }

    /// What E recorded of the lattice edge `key`, if a certified leaf has
    /// it as its lowest-corner edge and one triangle crosses it or it is
    /// crossed twice.
    pub(crate) fn mark_at(&self, key: EdgeKey) -> Option<criteria::EdgeMark> {
        self.crossings
            .binary_search_by_key(&key, |c| c.0)
            .ok()
            .map(|i| self.crossings[i].1)
    }

    /// The recorded [`Octree::mark_at`] by edge key, sorted.
    pub(crate) fn marks(&self) -> &[(EdgeKey, criteria::EdgeMark)] {
        &self.crossings
    }

    /// The recorded star side of the face `key`, if a certified leaf has
    /// that face with four or more crossings.
    pub(crate) fn face_star_neg(&self, key: FaceKey) -> Option<bool> {
        self.face_neg.get(&key).copied()
    }

    /// Whether `group` (cells of size `s`, evaluated with the fields `ids`)
    /// is the eight children of one cell, in order, with one field.
    fn is_sibling_group(&self, group: &[[u32; 3]], ids: &[u32], s: u32) -> bool {
        group.len() == 8
            && group[0].iter().all(|&x| x % (2 * s) == 0)
            && (0..8).all(|c| group[c] == Corner::new(c).of(group[0], s) && ids[c] == ids[0])
    }

    /// The pieces of each cell of `group` (of size `s`), with one query
    /// for their parent if they are the eight children of one cell.
    fn fetch_pieces(
        &self,
        fields: &[&dyn ScalarField],
        group: &[[u32; 3]],
        ids: &[u32],
        s: u32,
    ) -> GroupPieces {
        let mut got = GroupPieces {
            ok: [true; 8],
            pieces: Vec::new(),
            masks: Vec::new(),
            any: 0,
        };
        if self.is_sibling_group(group, ids, s) {
            let field = fields[ids[0] as usize];
            let octants: [Aabb; 8] = std::array::from_fn(|c| self.cell_box(group[c], s));
            let parent = self.cell_box(group[0], 2 * s);
            got.ok =
                field.pieces_of_octants_masked(&parent, &octants, &mut got.pieces, &mut got.masks);
        } else {
            for (c, (&m, &id)) in group.iter().zip(ids).enumerate() {
                got.ok[c] = fields[id as usize].pieces(&self.cell_box(m, s), &mut got.pieces);
                got.masks.resize(got.pieces.len(), 1 << c);
            }
        }
        got.any = got.masks.iter().fold(0, |a, &m| a | m);
        got
    }

    /// The world points of the 3 x 3 x 3 lattice of the group of eight
    /// siblings of size `s` at `min` (slots of [`criteria::group_slots`]).
    fn group_lattice(&self, min: [u32; 3], s: u32) -> [DVec3; 27] {
        std::array::from_fn(|g| self.point(GroupSlot::from_index(g).point(min, s)))
    }

    /// Whether the cells of `group` can take their corners' signs from
    /// crossing parities ([`criteria::group_signs_by_parity`]): eight
    /// siblings with complete lists, some pieces, and a field whose sign is
    /// the parity of its crossings.
    fn parity_group(
        &self,
        fields: &[&dyn ScalarField],
        group: &[[u32; 3]],
        ids: &[u32],
        s: u32,
        got: &GroupPieces,
    ) -> bool {
        got.any != 0
            && got.ok.iter().all(|&ok| ok)
            && self.is_sibling_group(group, ids, s)
            && fields[ids[0] as usize].sign_is_crossing_parity()
    }

    /// Classifies the cells of `group` at an eps level or below with the
    /// pieces fetched for them: eight siblings' pieces are prepared once
    /// for the group and they share their answers on common edges and
    /// faces; other cells are prepared one by one. With `centre` (the
    /// field's value at the group's centre), the corners' signs come from
    /// the centre's and the crossings of the lattice edges, not from
    /// samples, and are returned in [`Classified::derived`] (the corners
    /// of the cells with pieces); the group is marked
    /// [`Classified::fallback`], unclassified, where they cannot be
    /// derived. `None` for a cell when cancelled.
    #[allow(clippy::too_many_arguments)]
    fn classify_group(
        &self,
        fields: &[&dyn ScalarField],
        group: &[[u32; 3]],
        ids: &[u32],
        level: u32,
        got: &GroupPieces,
        centre: Option<f64>,
        scratch: &mut Vec<Piece>,
        cancelled: &dyn Fn() -> bool,
    ) -> Classified {
        let s = self.lattice_size(level);
        let siblings = self.is_sibling_group(group, ids, s);
        let mut shared = criteria::Shared::default();
        let lattice = siblings.then(|| self.group_lattice(group[0], s));
        let group_preps = match &lattice {
            Some(lattice) if got.any != 0 => {
                criteria::prepare_group(&got.pieces, &got.masks, lattice)
            }
            _ => Vec::new(),
        };
        let mut done = Classified::default();
        // The lattice points' values: the centre's sampled, the others'
        // signs from the parities of the edges' crossings.
        let mut derived = None;
        if let Some(centre) = centre {
            let Some(lattice) = &lattice else {
                done.fallback = true;
                return done;
            };
            // A centre (nearly) on the surface has no certain sign.
            let trusted = centre.is_finite() && centre.abs() > 1e-7 * self.eps;
            let neg = trusted
                .then(|| {
                    criteria::group_signs_by_parity(
                        &group_preps,
                        &got.masks,
                        lattice,
                        centre < 0.0,
                        &mut shared,
                    )
                })
                .flatten();
            let Some(neg) = neg else {
                done.fallback = true;
                return done;
            };
            let values: [f64; 27] = std::array::from_fn(|g| match (g, neg >> g & 1 == 1) {
                (g, _) if g == GroupSlot::CENTRE.index() => centre,
                (_, true) => -criteria::SIGN_ONLY,
                (_, false) => criteria::SIGN_ONLY,
            });
            let mut used = 0u32;
            for c in (0..8).filter(|&c| !got.is_empty(c)) {
                used |= criteria::group_slots(c)
                    .iter()
                    .fold(0, |acc, &g| acc | 1 << g);
            }
            let min = group[0];
            while used != 0 {
                let g = used.trailing_zeros();
                used &= used - 1;
                let p = GroupSlot::from_index(g as usize).point(min, s);
                done.derived[usize::from(done.derived_len)] =
                    (PointKey::new(p), values[g as usize]);
                done.derived_len += 1;
            }
            derived = Some(values);
        }
        let mut cell: Vec<&criteria::Prep<'_>> = Vec::with_capacity(group_preps.len());
        for (c, (&m, &id)) in group.iter().zip(ids).enumerate() {
            if cancelled() {
                done.push(None);
                continue;
            }
            if got.is_empty(c) {
                done.push(Some(Outcome::Leaf(LeafKind::NoSurface)));
                continue;
            }
            let f = fields[id as usize];
            let outcome = if siblings {
                cell.clear();
                cell.extend(
                    group_preps
                        .iter()
                        .zip(&got.masks)
                        .filter(|(_, &mk)| mk >> c & 1 == 1)
                        .map(|(p, _)| p),
                );
                let slots = criteria::group_slots(c);
                let vals = derived.map(|v| slots.map(|g| v[usize::from(g)]));
                let fetched = Some((got.ok[c], &cell[..], &slots));
                self.classify(
                    f,
                    m,
                    level,
                    fetched,
                    scratch,
                    Some(&mut shared),
                    vals.as_ref(),
                )
            } else {
                // The cell's pieces are one run of the list (fetched cell
                // after cell).
                let has = |mk: &u8| mk >> c & 1 == 1;
                let run = match got.masks.iter().position(has) {
                    Some(a) => a..got.masks.iter().rposition(has).map_or(a, |z| z + 1),
                    None => 0..0,
                };
                let preps = criteria::prepare(&got.pieces[run], Some(&self.cell_box(m, s)));
                let refs: Vec<&criteria::Prep<'_>> = preps.iter().collect();
                let fetched = Some((got.ok[c], &refs[..], &criteria::CELL_SLOTS));
                self.classify(f, m, level, fetched, scratch, None, None)
            };
            done.push(Some(outcome));
        }
        done
    }

    /// Evaluates the field once at every corner of `cells` not sampled
    /// yet, in parallel, in a fixed order; `owners[i]` is the index in
    /// `fields` of the field cell `i` is evaluated with (all equal to the
    /// whole field on their cells; a corner shared by cells with different
    /// ones is evaluated with the last in `fields`).
    fn sample_corners(
        &mut self,
        fields: &[&dyn ScalarField],
        cells: &[[u32; 3]],
        owners: &[u32],
        s: u32,
    ) {
        // The corners with their Morton codes, each run of siblings'
        // shared corners listed once (27 lattice points for eight cells),
        // then sorted by code and deduplicated: evaluated in Morton order,
        // runs of consecutive points are compact blocks, which fields with
        // coherent batches (mesh distances in packets of eight) exploit.
        let high = !(2 * s - 1);
        let mut keys: Vec<(u64, PointKey, u32)> = cells
            .par_chunks(1024)
            .zip(owners.par_chunks(1024))
            .flat_map_iter(|(run, ids)| {
                let mut out = Vec::with_capacity(run.len() * 4);
                let mut i = 0;
                while i < run.len() {
                    let parent = run[i].map(|x| x & high);
                    let id = ids[i];
                    let mut mask = 0u32;
                    while i < run.len() && run[i].map(|x| x & high) == parent && ids[i] == id {
                        let o: [u32; 3] = std::array::from_fn(|k| (run[i][k] - parent[k]) / s);
                        for c in Corner::ALL {
                            let d = c.offset();
                            mask |= 1
                                << GroupSlot::new([o[0] + d[0], o[1] + d[1], o[2] + d[2]]).index();
                        }
                        i += 1;
                    }
                    while mask != 0 {
                        let b = mask.trailing_zeros();
                        mask &= mask - 1;
                        let p = GroupSlot::from_index(b as usize).point(parent, s);
                        out.push((morton(p), PointKey::new(p), id));
                    }
                }
                out
            })
            .collect();
        keys.par_sort_unstable_by_key(|k| (k.0, u32::MAX - k.2));
        keys.dedup_by_key(|k| k.0);
        let keys: Vec<(u64, PointKey, u32)> = keys
            .into_par_iter()
            .filter(|k| !self.corners.contains_key(k.1))
            .collect();
        let points: Vec<DVec3> = keys
            .par_iter()
            .map(|&(_, k, _)| self.point(k.point()))
            .collect();
        let mut values = vec![0.0; points.len()];
        // Batches of up to 256 consecutive points of one field.
        let mut batches: Vec<(u32, usize, &mut [f64])> = Vec::with_capacity(keys.len() / 256 + 1);
        let (mut rest, mut a) = (values.as_mut_slice(), 0);
        while a < keys.len() {
            let id = keys[a].2;
            let mut z = a + 1;
            while z < keys.len() && z - a < 256 && keys[z].2 == id {
                z += 1;
            }
            let (head, tail) = std::mem::take(&mut rest).split_at_mut(z - a);
            batches.push((id, a, head));
            rest = tail;
            a = z;
        }
        batches
            .into_par_iter()
            .for_each(|(id, a, out)| fields[id as usize].values(&points[a..a + out.len()], out));
        let sampled: Vec<(PointKey, f64)> = keys
            .iter()
            .zip(values)
            .map(|(&(_, k, _), v)| (k, v))
            .collect();
        if self.below_eps(s) {
            self.deep.extend(sampled.iter().copied());
        }
        self.corners.insert_all(&sampled);
    }

    /// Classifies one cell, with its pieces already fetched and prepared
    /// (`fetched`: whether the field gave surface access, the pieces, the
    /// slots of the cell's corners in their sides), or else fetched into
    /// `scratch`, a buffer reused between cells of one worker; with the
    /// corners' values `given` (signs derived from crossings), or else
    /// their samples.
    #[allow(clippy::too_many_arguments)]
    fn classify(
        &self,
        field: &dyn ScalarField,
        m: [u32; 3],
        level: u32,
        fetched: Option<(bool, &[&criteria::Prep<'_>], &[u8; 8])>,
        scratch: &mut Vec<Piece>,
        shared: Option<&mut criteria::Shared>,
        given: Option<&[f64; 8]>,
    ) -> Outcome {
        let s = 1u32 << (self.depth - level);
        let b = self.cell_box(m, s);
        let vals: [f64; 8] = match given {
            Some(v) => *v,
            None => std::array::from_fn(|c| {
                self.corners
                    .get(PointKey::new(Corner::new(c).of(m, s)))
                    .expect("sampled corner")
            }),
        };
        let case = (0..8).fold(0u8, |acc, c| acc | (u8::from(vals[c] < 0.0) << c));
        // With a Lipschitz bound L, a corner value v has the sign of v on
        // the ball of radius |v| / L; every point of the cube is within half
        // a diagonal of a corner, so equal signs and |v| > L * half-diagonal
        // at every corner prove the cell empty without another evaluation.
        if let Some(l) = field.lipschitz().filter(|l| l.is_finite() && *l >= 0.0) {
            let half = 0.5 * b.diagonal();
            let scale = b.min.abs().max(b.max.abs()).max_element();
            let reach = l * half * (1.0 + 1e-9) + 1e-12 * scale;
            if (case == 0 || case == 255) && vals.iter().all(|v| v.abs() > reach) {
                return Outcome::Leaf(LeafKind::Empty);
            }
        }
        let small = level >= self.eps_level;
        // At the eps level the pieces query comes first (or was made by
        // the caller, `fetched`): a field that can enumerate its surface
        // answers "none here" for sign-definite boxes itself, which saves
        // the separate interval evaluation.
        let access = match fetched {
            Some((ok, _, _)) => small && ok,
            None => {
                scratch.clear();
                small && field.pieces(&b, scratch)
            }
        };
        // An enclosure can only prove a cell empty when its corners agree
        // in sign (with a sign change it contains 0): skip it otherwise.
        // A coarse cell that no surface piece meets has one sign: a leaf,
        // without an enclosure (for a mesh, a distance query from its
        // centre) where surface access tells cheaply (a mesh's hierarchy
        // stops at the first triangle in the box). At the eps level the
        // pieces were listed already.
        if !small && (case == 0 || case == 255) && field.meets_surface(&b) == Some(false) {
            return Outcome::Leaf(LeafKind::NoSurface);
        }
        if !access && (case == 0 || case == 255) {
            let iv = field.interval(&b);
            if !iv.contains_zero() {
                return Outcome::Leaf(LeafKind::Empty);
            }
        }
        let fail = |c: Criterion| {
            if level < self.depth {
                Outcome::Refine(c)
            } else {
                Outcome::Leaf(LeafKind::Uncertified(c))
            }
        };
        if !small {
            return if level < self.depth {
                Outcome::Split
            } else {
                Outcome::Leaf(LeafKind::Uncertified(Criterion::Hausdorff))
            };
        }
        if !access {
            return Outcome::Leaf(LeafKind::Uncertified(Criterion::NoSurfaceAccess));
        }
        let owned: Vec<criteria::Prep<'_>>;
        let refs: Vec<&criteria::Prep<'_>>;
        let (preps, slots) = match fetched {
            Some((_, preps, slots)) => (preps, slots),
            None => {
                owned = criteria::prepare(scratch, Some(&b));
                refs = owned.iter().collect();
                (&refs[..], &criteria::CELL_SLOTS)
            }
        };
        if preps.is_empty() {
            return if case == 0 || case == 255 {
                Outcome::Leaf(LeafKind::NoSurface)
            } else {
                fail(Criterion::Edge)
            };
        }
        // The cell's place among its siblings, for answers they share.
        let shared = shared.map(|sh| (sh, Corner::of_child(m, s)));
        match criteria::check_cell(field, preps, slots, &b, &vals, shared) {
            Ok(info) if !info.surface => Outcome::Leaf(LeafKind::NoSurface),
            Ok(info) => Outcome::Surface(info),
            Err(c) => fail(c),
        }
    }

    /// An octree from given leaves and samples (for tests of the
    /// extraction on hand-made configurations).
    #[cfg(test)]
    pub(crate) fn from_parts(depth: u32, leaves: Vec<Leaf>, samples: &[([u32; 3], f64)]) -> Self {
        let deep: FxHashMap<PointKey, f64> = samples
            .iter()
            .map(|&(p, v)| (PointKey::new(p), v))
            .collect();
        let mut corners = Samples::default();
        corners.insert_all(&deep.iter().map(|(&k, &v)| (k, v)).collect::<Vec<_>>());
        let n = leaves.len();
        let cases = leaves
            .iter()
            .map(|l| {
                let s = 1 << (depth - l.level);
                (0..8).fold(0u8, |acc, c| {
                    let v = corners.get(PointKey::new(Corner::new(c).of(l.min, s)));
                    acc | u8::from(v.is_some_and(|v| v < 0.0)) << c
                })
            })
            .collect();
        Octree {
            origin: DVec3::ZERO,
            width: f64::from(1u32 << depth),
            depth,
            eps: 1.0,
            eps_level: depth,
            deep,
            corners,
            plain: vec![NOT_PLAIN; n],
            beside_split: FxHashSet::default(),
            cases,
            leaves,
            doubles: FxHashSet::default(),
            face_neg: FxHashMap::default(),
            crossings: Vec::new(),
            owners: vec![0; n],
            restrictions: Vec::new(),
        }
    }

    /// The world point of a lattice point.
    #[inline]
    pub(crate) fn point(&self, p: [u32; 3]) -> DVec3 {
        let scale = self.width / f64::from(1u32 << self.depth);
        self.origin + DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])) * scale
    }

    fn cell_box(&self, m: [u32; 3], s: u32) -> Aabb {
        Aabb::new(self.point(m), self.point([m[0] + s, m[1] + s, m[2] + s]))
    }

    /// The sampled field value at a lattice point, if it was sampled; for
    /// a point whose sign was derived from exact crossing counts instead
    /// (a verified closed mesh at the eps level, ADR 0009), that sign times
    /// `f64::MIN_POSITIVE` (no magnitude was computed).
    #[must_use]
    pub fn value_at(&self, p: [u32; 3]) -> Option<f64> {
        self.corners.get(PointKey::new(p))
    }

    /// Whether cells of lattice size `s` (a power of two) are below the eps
    /// level.
    fn below_eps(&self, s: u32) -> bool {
        self.depth - s.trailing_zeros() > self.eps_level
    }

    /// [`Octree::value_at`] for a point `p` that lies on the lattice of
    /// cells of size `s` but not on that of size `2 * s` (the centre of a
    /// face or the midpoint of an edge of size `2 * s`): only cells of size
    /// `s` or smaller can have sampled it, so below the eps level the
    /// small map of those samples answers.
    pub(crate) fn value_at_size(&self, p: [u32; 3], s: u32) -> Option<f64> {
        if self.below_eps(s) {
            self.deep.get(&PointKey::new(p)).copied()
        } else {
            self.value_at(p)
        }
    }

    /// The corner signs of leaf `i` (bit `c`: corner `c` negative) if it
    /// is a certified surface leaf.
    /// The field each leaf was certified with (index into
    /// [`Octree::restricted_fields`]).
    pub(crate) fn leaf_owner(&self, i: usize) -> u32 {
        self.owners[i]
    }

    /// The fields the leaves were certified with, from the whole `field`
    /// the tree was built on: it first, then its restrictions found again
    /// (the same calls on the same boxes). Only `field` if one of them is
    /// not found (another field than the tree's).
    pub(crate) fn restricted_fields<'f>(
        &self,
        field: &'f dyn ScalarField,
    ) -> Vec<&'f dyn ScalarField> {
        let mut list = vec![field];
        for &(from, b) in &self.restrictions {
            match list[from as usize].meets_surface_restricted(&b) {
                (Some(true), Some(f)) => list.push(f),
                _ => return vec![field; self.restrictions.len() + 1],
            }
        }
        list
    }

    pub(crate) fn leaf_case(&self, i: usize) -> Option<u8> {
        (self.leaves[i].kind == LeafKind::Surface).then(|| self.cases[i])
    }

    /// For a certified surface leaf at or below the eps level with no
    /// double crossing on its edges and no split neighbour across a face
    /// or an edge (so no sampled point inside its faces and edges): its
    /// case and the star sides of its faces with four crossings. Its loops
    /// are then those of a lone cell with these signs.
    pub(crate) fn plain_leaf(&self, i: usize) -> Option<(u8, u8)> {
        let (leaf, plain) = (&self.leaves[i], self.plain[i]);
        if plain == NOT_PLAIN || leaf.level < self.eps_level || leaf.kind != LeafKind::Surface {
            return None;
        }
        if !self.beside_split.is_empty()
            && self
                .beside_split
                .contains(&CellKey::new(leaf.min, leaf.level))
        {
            return None;
        }
        Some((self.cases[i], plain))
    }

    /// The octree of one certified surface leaf (level 0 of depth 1) with
    /// corner signs `case` and star sides `face_neg` on every face: what
    /// the polygonizer's loops of a plain leaf are computed on.
    pub(crate) fn lone_cell(case: u8, face_neg: u8) -> Self {
        let leaf = Leaf {
            level: 0,
            min: [0; 3],
            kind: LeafKind::Surface,
        };
        let corners: Vec<(PointKey, f64)> = (0..8)
            .map(|c| {
                (
                    PointKey::new(Corner::new(c).of([0; 3], 2)),
                    if case >> c & 1 == 1 { -1.0 } else { 1.0 },
                )
            })
            .collect();
        let face_neg = (0..6)
            .map(|f| {
                let axis = f / 2;
                let mut o = [0; 3];
                o[axis] = 2 * (f as u32 % 2);
                (FaceKey::new(o, axis, 1), face_neg >> f & 1 == 1)
            })
            .collect();
        Octree {
            origin: DVec3::ZERO,
            width: 2.0,
            depth: 1,
            eps: 2.0,
            eps_level: 0,
            corners: {
                let mut samples = Samples::default();
                samples.insert_all(&corners);
                samples
            },
            deep: FxHashMap::default(),
            leaves: vec![leaf],
            cases: vec![case],
            plain: vec![NOT_PLAIN],
            beside_split: FxHashSet::default(),
            doubles: FxHashSet::default(),
            face_neg,
            crossings: Vec::new(),
            owners: vec![0],
            restrictions: Vec::new(),
        }
    }

    /// The leaves, level by level, each level in a fixed order.
    #[must_use]
    pub fn leaves(&self) -> &[Leaf] {
        &self.leaves
    }

    /// The world box of a leaf.
    #[must_use]
    pub fn leaf_box(&self, leaf: &Leaf) -> Aabb {
        self.cell_box(leaf.min, self.lattice_size(leaf.level))
    }

    /// A leaf's edge length in lattice units.
    #[must_use]
    pub fn lattice_size(&self, level: u32) -> u32 {
        1 << (self.depth - level)
    }

    /// The subdivided (cubic) domain.
    #[must_use]
    pub fn domain(&self) -> Aabb {
        Aabb::new(self.origin, self.origin + DVec3::splat(self.width))
    }

    /// The deepest level allowed.
    #[must_use]
    pub fn depth(&self) -> u32 {
        self.depth
    }

    /// The Hausdorff tolerance in world units.
    #[must_use]
    pub fn eps(&self) -> f64 {
        self.eps
    }

    /// Number of distinct lattice points whose field sign the tree holds:
    /// evaluated, or derived from exact crossing counts (see
    /// [`Octree::value_at`]).
    #[must_use]
    pub fn samples(&self) -> usize {
        self.corners.len()
    }

    /// How many leaves were certified with a restriction of the field to a
    /// box around them ([`ScalarField::meets_surface_restricted`]) rather
    /// than the whole field.
    #[must_use]
    pub fn restricted_leaves(&self) -> usize {
        self.owners.iter().filter(|&&o| o != 0).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sharded samples hold what one map holds after the same batches
    /// (small ones inserted one by one, large ones in parallel), later
    /// values overwriting earlier ones.
    #[test]
    fn samples_hold_what_one_map_holds() {
        let mut rng = tp_field::testing::Rng::new(5);
        let (mut samples, mut map) = (Samples::default(), FxHashMap::default());
        for n in [10, 5000, 3, 20000, 4095, 4096] {
            let batch: Vec<(PointKey, f64)> = (0..n)
                .map(|_| {
                    let p = [0; 3].map(|_: u32| (rng.f64() * 64.0) as u32);
                    (PointKey::new(p), rng.f64())
                })
                .collect();
            // Within a batch keys are distinct, as the octree's are.
            let mut seen = FxHashSet::default();
            let batch: Vec<_> = batch.into_iter().filter(|e| seen.insert(e.0)).collect();
            samples.insert_all(&batch);
            map.extend(batch.iter().copied());
            assert_eq!(samples.len(), map.len());
        }
        assert!(map.iter().all(|(&k, &v)| samples.get(k) == Some(v)));
        assert!(samples.shards.iter().filter(|s| !s.is_empty()).count() > 32);
        assert_eq!(samples.get(PointKey::new([100, 0, 0])), None);
        assert!(!samples.contains_key(PointKey::new([100, 0, 0])));
    }
}
