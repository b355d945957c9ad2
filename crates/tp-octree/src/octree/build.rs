//! The level loop of [`Octree::build`]: the domain first, then level
//! after level the active cells classified (by surface access above the
//! eps level, by the criteria at and below it), refinement below failing
//! cells capped, the leaves kept and the split cells' children made the
//! next level's active cells.

use rayon::prelude::*;
use tp_field::coplanar::FewPlanes;
use tp_field::{Aabb, DVec3, ScalarField, UnionFind};

use super::classify::{Level, Outcome};
use super::hints::Hints;
use super::lattice::{Corner, EdgeKey};
use super::samples::Samples;
use super::{
    Eps, Leaf, LeafKind, Octree, Options, DEFAULT_EXTRA_DEPTH, FLAT_LEVELS, MAX_DEPTH, NOT_PLAIN,
};
use crate::error::OctreeError;
use rustc_hash::FxHashMap;

/// Cells (level, lattice corner) in which no cell may be a flat leaf of
/// several planes ([`Octree::build_splitting`]).
pub(crate) type Forced = rustc_hash::FxHashSet<(u32, [u32; 3])>;

/// The cubic domain, the tolerance and the depths of a build.
struct Frame {
    origin: DVec3,
    width: f64,
    eps: f64,
    eps_level: u32,
    depth: u32,
}

impl Frame {
    /// The frame `o` asks for on `field`.
    fn new(field: &dyn ScalarField, o: &Options) -> Result<Frame, OctreeError> {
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
        Ok(Frame {
            origin,
            width,
            eps,
            eps_level,
            depth,
        })
    }
}

/// The fields cells are evaluated with: the whole field first, then the
/// restrictions of it found for boxes, each listed once (by address).
pub(super) struct Fields<'f> {
    pub(super) list: Vec<&'f dyn ScalarField>,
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

/// The active cells of a level: their lower corners, and the field each
/// is evaluated with (an index into [`Fields::list`]): the given one, or a
/// restriction its parent's `Surface::meets_surface_restricted` found (inherited
/// by its descendants).
pub(super) struct Active {
    pub(super) cells: Vec<[u32; 3]>,
    pub(super) owner: Vec<u32>,
    /// Above the eps level, per cell (empty when none is): whether it lies
    /// in a cell that shared a face, an edge or a corner with a flat leaf
    /// of its level. Such cells have their corners on a flat leaf's box
    /// sampled when the surface meets them, so that the flat leaf's faces
    /// and edges are partitioned by sampled points wherever its neighbours
    /// are finer, as the polygonizer's descent reads them.
    pub(super) near_flat: Vec<bool>,
}

/// The cap on refinement for failing criteria: a tangential contact fails
/// on a whole surface and would grow fourfold per level. Failing cells are
/// grouped into regions: connected sets (across faces, edges and corners)
/// of eps-level cells with failing descendants. While the cells made by
/// refining stay within the cap, every failing cell is split; when a level
/// would exceed it, the regions with the fewest failing cells are split
/// first, within half of what is left (the rest is kept for their later
/// levels), and the others' failing cells are reported instead. A runaway
/// region so stops early while small ones (a near contact, a thin feature)
/// still refine to the end; no region refines less than when the cap
/// stopped every region at once.
#[derive(Default)]
struct RefineCap {
    /// Cells created so far by splitting failing cells.
    refined: usize,
    /// The tree's size when the last cell larger than eps was split (0
    /// before).
    base: usize,
}

/// The 26 neighbours of a lattice cell.
const NEIGHBOURS: [[i32; 3]; 26] = {
    let mut out = [[0; 3]; 26];
    let mut k = 0;
    let mut i = 0;
    while i < 27 {
        if i != 13 {
            out[k] = [i / 9 - 1, (i / 3) % 3 - 1, i % 3 - 1];
            k += 1;
        }
        i += 1;
    }
    out
};

/// Bytes a cell of the next level takes while it is classified (its
/// lattice point, owner, outcome and new corner samples; about 90 on a
/// ball's levels, rounded up), and a leaf's (its record, hint and owner):
/// the estimates the memory budget is checked with before a level is
/// allocated.
const NEXT_CELL_BYTES: usize = 112;
const LEAF_BYTES: usize = 32;

/// Which failing cells of a level are reported rather than split.
enum Stopped {
    None,
    /// Per active cell: true where the cell's region is stopped.
    Cells(Vec<bool>),
}

impl Stopped {
    fn get(&self, i: usize) -> bool {
        match self {
            Stopped::None => false,
            Stopped::Cells(v) => v[i],
        }
    }
}

impl RefineCap {
    /// Which failing cells among `outcomes` (of the active `cells` of
    /// `level`, after `leaves` leaves) are kept as uncertified leaves
    /// rather than split.
    fn stop(
        &mut self,
        outcomes: &[Outcome],
        cells: &[[u32; 3]],
        level: u32,
        eps_level: u32,
        leaves: usize,
        max: usize,
    ) -> Stopped {
        let refine = outcomes
            .par_iter()
            .filter(|o| matches!(o, Outcome::Refine(_)))
            .count();
        if self.base == 0 && !outcomes.par_iter().any(|o| matches!(o, Outcome::Split)) {
            // The eps level: every cell is now at most eps.
            self.base = leaves + cells.len();
        }
        let cap = (2 * self.base).max(1 << 20).min(max);
        if self.refined + 8 * refine <= cap {
            self.refined += 8 * refine;
            return Stopped::None;
        }
        // Failing cells only occur at or below the eps level.
        let shift = level.saturating_sub(eps_level);
        let ancestor = |m: [u32; 3]| m.map(|c| c >> shift);
        let mut count: FxHashMap<[u32; 3], usize> = FxHashMap::default();
        for (&m, o) in cells.iter().zip(outcomes) {
            if matches!(o, Outcome::Refine(_)) {
                *count.entry(ancestor(m)).or_default() += 1;
            }
        }
        let mut keys: Vec<([u32; 3], usize)> = count.into_iter().collect();
        keys.sort_unstable();
        let index: FxHashMap<[u32; 3], u32> = keys
            .iter()
            .enumerate()
            .map(|(i, &(k, _))| (k, i as u32))
            .collect();
        let mut sets = UnionFind::new(keys.len());
        for (i, &(k, _)) in keys.iter().enumerate() {
            for d in NEIGHBOURS {
                let n = [0, 1, 2].map(|a| k[a].wrapping_add_signed(d[a]));
                if let Some(&j) = index.get(&n) {
                    sets.union(i as u32, j);
                }
            }
        }
        let mut size = vec![0usize; keys.len()];
        for (i, &(_, n)) in keys.iter().enumerate() {
            size[sets.find(i as u32) as usize] += n;
        }
        let mut order: Vec<(usize, u32)> = (0..keys.len() as u32)
            .filter(|&r| sets.find(r) == r)
            .map(|r| (size[r as usize], r))
            .collect();
        order.sort_unstable();
        let mut budget = cap.saturating_sub(self.refined) / 2;
        let mut split = vec![false; keys.len()];
        for (n, root) in order {
            if 8 * n > budget {
                break;
            }
            budget -= 8 * n;
            self.refined += 8 * n;
            split[root as usize] = true;
        }
        let split: Vec<bool> = (0..keys.len() as u32)
            .map(|i| split[sets.find(i) as usize])
            .collect();
        Stopped::Cells(
            cells
                .par_iter()
                .map(|&m| index.get(&ancestor(m)).is_none_or(|&i| !split[i as usize]))
                .collect(),
        )
    }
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
    /// and [`OctreeError::Cancelled`].
    pub fn build(field: &dyn ScalarField, options: &Options) -> Result<Octree, OctreeError> {
        Self::build_splitting(field, options, &Forced::default())
    }

    /// [`Octree::build`] with no flat leaf of several planes inside the
    /// cells of `forced` (level, lattice corner): where such a leaf's
    /// polygon missed the bound in an earlier build (`crate::extract`).
    pub(crate) fn build_splitting(
        field: &dyn ScalarField,
        options: &Options,
        forced: &Forced,
    ) -> Result<Octree, OctreeError> {
        options
            .exec
            .install(|| Self::build_in_pool(field, options, forced))
            .map_err(|e| e.explained(&options.exec))
    }

    fn build_in_pool(
        field: &dyn ScalarField,
        o: &Options,
        forced: &Forced,
    ) -> Result<Octree, OctreeError> {
        let mut tree = Octree::empty(Frame::new(field, o)?);
        tree.crease_cos = o.feature_angle.map(|a| a.to_radians().cos());
        let cancelled = || o.exec.is_cancelled();
        let mut active = Active {
            cells: vec![[0; 3]],
            owner: vec![0],
            near_flat: Vec::new(),
        };
        let mut fields = Fields::new(field);
        let mut cap = RefineCap::default();
        let depth = tree.depth;
        for level in 0..=depth {
            if cancelled() {
                return Err(OctreeError::Cancelled);
            }
            let outcomes = if level >= tree.eps_level {
                let lv = Level {
                    fields: &fields.list,
                    level,
                    s: tree.lattice_size(level),
                    cancelled: &cancelled,
                };
                tree.classify_small_level(&lv, &active)?
            } else {
                tree.classify_large_level(
                    &mut fields,
                    &mut active,
                    level,
                    o.flat_cells.then_some(forced),
                    &cancelled,
                )?
            };
            let stopped = cap.stop(
                &outcomes,
                &active.cells,
                level,
                tree.eps_level,
                tree.leaves.len(),
                o.max_cells,
            );
            tree.gather_marks(&active, &outcomes, level);
            active = tree.keep_level(level, &active, outcomes, &stopped, o)?;
            o.exec.progress((level + 1) as f32 / (depth + 1) as f32);
            if active.cells.is_empty() {
                break;
            }
        }
        tree.hints.sort_marks();
        tree.restrictions = fields.found;
        Ok(tree)
    }

    /// The tree of `frame` before its first level.
    fn empty(frame: Frame) -> Octree {
        Octree {
            origin: frame.origin,
            width: frame.width,
            depth: frame.depth,
            eps: frame.eps,
            eps_level: frame.eps_level,
            corners: Samples::default(),
            deep: FxHashMap::default(),
            leaves: Vec::new(),
            hints: Hints::default(),
            owners: Vec::new(),
            restrictions: Vec::new(),
            crease_cos: None,
            flat: Vec::new(),
        }
    }

    /// Whether the cell at `m` of `level` lies in a cell of `forced`.
    fn within(&self, forced: &Forced, level: u32, m: [u32; 3]) -> bool {
        !forced.is_empty()
            && (level.saturating_sub(FLAT_LEVELS)..=level).any(|l| {
                let s = self.lattice_size(l);
                forced.contains(&(l, m.map(|c| c / s * s)))
            })
    }

    /// A level at or below the eps level. At the eps level, the groups of
    /// a field whose sign is the parity of its crossings take their
    /// corners' signs from their centres and the lattice edges' crossings
    /// instead of sampling them. Two answers for one lattice point that
    /// disagree in sign (a rounding error somewhere) would make cells
    /// disagree: the level is then evaluated again with samples only.
    fn classify_small_level(
        &mut self,
        lv: &Level<'_>,
        active: &Active,
    ) -> Result<Vec<Outcome>, OctreeError> {
        let mut outcomes = Vec::with_capacity(active.cells.len());
        let mut parity = lv.level == self.eps_level;
        loop {
            outcomes.clear();
            if self.classify_small(lv, active, parity, &mut outcomes)? {
                return Ok(outcomes);
            }
            self.corners.remove_derived();
            parity = false;
        }
    }

    /// A level above the eps level (and above the deepest level, whose
    /// cells are reported with their corners): a cell is split if the
    /// surface meets it and a leaf otherwise. A field with surface access
    /// tells without samples (a mesh stops at the first triangle in the
    /// box), and the corners of the cells far from the surface are never
    /// evaluated. Fields that cannot tell are sampled and classified. A
    /// split cell's children are evaluated with the restriction of its
    /// field to it, if the field has one (`active`'s owners are updated).
    fn classify_large_level<'f>(
        &mut self,
        fields: &mut Fields<'f>,
        active: &mut Active,
        level: u32,
        flat: Option<&Forced>,
        cancelled: &(dyn Fn() -> bool + Sync),
    ) -> Result<Vec<Outcome>, OctreeError> {
        let s = self.lattice_size(level);
        let tree = &*self;
        // Whether a cell the surface meets may be a flat leaf (its pieces
        // in a few planes, `flat.rs`) rather than split.
        let flat = flat.filter(|_| level + FLAT_LEVELS >= self.eps_level);
        // Creases and corners (two or three planes) only with a feature
        // angle, which gives them their vertices, and only sharper than it.
        let planes = match self.crease_cos {
            Some(cos) => FewPlanes {
                max: 3,
                cos: Some(cos),
            },
            None => FewPlanes::ONE,
        };
        type Decided<'f> = Option<(Outcome, Option<&'f dyn ScalarField>, bool)>;
        let decided: Option<Vec<Decided<'f>>> = (level < self.depth)
            .then(|| {
                active
                    .cells
                    .par_iter()
                    .zip(&active.owner)
                    .map_init(Vec::new, |pieces, (&m, &id)| {
                        if cancelled() {
                            return Some(None);
                        }
                        let f = fields.list[id as usize];
                        let b = tree.cell_box(m, s);
                        match f
                            .surface()
                            .map_or((None, None), |sf| sf.meets_surface_restricted(&b))
                        {
                            (Some(true), sub) => {
                                let g = sub.unwrap_or(f);
                                pieces.clear();
                                // (One plane only where a crease or corner
                                // missed the bound before.)
                                let allowed = flat.map(|f| match tree.within(f, level, m) {
                                    true => FewPlanes::ONE,
                                    false => planes,
                                });
                                let candidate =
                                    allowed.is_some_and(|few| {
                                        g.surface().is_some_and(|sf| {
                                            sf.pieces_in_few_planes(&b, few, pieces)
                                        })
                                    }) && super::flat::worth_a_leaf(pieces, level, tree.eps_level);
                                Some(Some((Outcome::Split, sub, candidate)))
                            }
                            (Some(false), _) => {
                                Some(Some((Outcome::Leaf(LeafKind::NoSurface), None, false)))
                            }
                            (None, _) => None,
                        }
                    })
                    .collect()
            })
            .flatten();
        if let Some(part) = decided {
            let part: Vec<_> = part
                .into_iter()
                .collect::<Option<_>>()
                .ok_or(OctreeError::Cancelled)?;
            let (mut candidates, mut near) = (Vec::new(), Vec::new());
            let mut outcomes: Vec<Outcome> = part
                .into_iter()
                .zip(active.cells.iter().zip(&mut active.owner))
                .enumerate()
                .map(|(i, ((out, sub, candidate), (&m, id)))| {
                    if let Some(f) = sub {
                        *id = fields.id(f, *id, self.cell_box(m, s));
                    }
                    if candidate {
                        candidates.push(i);
                    } else if matches!(out, Outcome::Split)
                        && active.near_flat.get(i).copied().unwrap_or(false)
                    {
                        near.push(i);
                    }
                    out
                })
                .collect();
            self.settle_flat(
                &fields.list,
                active,
                &near,
                &candidates,
                level,
                &mut outcomes,
                cancelled,
            )?;
            return Ok(outcomes);
        }
        self.sample_corners(&fields.list, &active.cells, &active.owner, s);
        let tree = &*self;
        let part: Option<Vec<Outcome>> = active
            .cells
            .par_iter()
            .zip(&active.owner)
            .map_init(Vec::new, |pieces, (&m, &id)| {
                (!cancelled()).then(|| {
                    let f = fields.list[id as usize];
                    tree.classify(f, m, level, None, pieces)
                })
            })
            .collect();
        part.ok_or(OctreeError::Cancelled)
    }

    /// E's marks of the certified cells among `active` (of `level`),
    /// gathered in parallel ([`Octree::keep_level`] keeps the rest, one
    /// cell after another).
    fn gather_marks(&mut self, active: &Active, outcomes: &[Outcome], level: u32) {
        let log = self.depth - level;
        self.hints
            .extend_marks(
                active
                    .cells
                    .par_iter()
                    .zip(outcomes)
                    .flat_map_iter(|(&m, out)| {
                        let at = match out {
                            Outcome::Surface(info) => info.at,
                            Outcome::Flat(flat) => flat.info.at,
                            _ => [None; 3],
                        };
                        (0..3).filter_map(move |axis| {
                            at[axis].map(|t| (EdgeKey::new(m, axis, log), t))
                        })
                    }),
            );
    }

    /// Keeps the leaves among the `active` cells of `level` by their
    /// `outcomes`, with what the polygonizer needs of them, and returns the
    /// children of the others: the next level's active cells. The cells
    /// failing a criterion that `stopped` names are kept as uncertified
    /// leaves.
    fn keep_level(
        &mut self,
        level: u32,
        active: &Active,
        outcomes: Vec<Outcome>,
        stopped: &Stopped,
        o: &Options,
    ) -> Result<Active, OctreeError> {
        let s = self.lattice_size(level);
        let small = level >= self.eps_level;
        // Room for this level's leaves and the next level's cells at once,
        // checked against the budgets before it is taken.
        let splits = outcomes
            .par_iter()
            .enumerate()
            .filter(|(i, o)| match o {
                Outcome::Split => true,
                Outcome::Refine(_) => !stopped.get(*i),
                _ => false,
            })
            .count();
        let leaves = active.cells.len() - splits;
        let cells = self.leaves.len() + leaves + 8 * splits;
        if cells > o.max_cells {
            return Err(OctreeError::CellBudget {
                cells,
                budget: o.max_cells,
                level: level + 1,
            });
        }
        o.exec
            .check_memory((8 * splits * NEXT_CELL_BYTES + leaves * LEAF_BYTES) as u64)
            .map_err(OctreeError::MemoryBudget)?;
        self.leaves.reserve(leaves);
        self.hints.reserve(leaves);
        self.owners.reserve(leaves);
        let mut next = Active {
            cells: Vec::with_capacity(8 * splits),
            owner: Vec::with_capacity(8 * splits),
            near_flat: Vec::new(),
        };
        // The flat leaves of this level, whose neighbours' descendants are
        // sampled down to the eps level.
        let flat_here: rustc_hash::FxHashSet<[u32; 3]> = if level + 1 < self.eps_level {
            active
                .cells
                .iter()
                .zip(&outcomes)
                .filter(|(_, o)| matches!(o, Outcome::Flat(_)))
                .map(|(&m, _)| m)
                .collect()
        } else {
            Default::default()
        };
        let track =
            level + 1 < self.eps_level && (!flat_here.is_empty() || !active.near_flat.is_empty());
        let touches_flat = |m: [u32; 3]| {
            !flat_here.is_empty()
                && NEIGHBOURS.iter().any(|d| {
                    let n = [0, 1, 2].map(|a| m[a].wrapping_add_signed(d[a] * s as i32));
                    flat_here.contains(&n)
                })
        };
        let extent = 1u32 << self.depth;
        for (i, ((&m, &id), out)) in active
            .cells
            .iter()
            .zip(&active.owner)
            .zip(outcomes)
            .enumerate()
        {
            let (mut case, mut plain, mut crease) = (0, NOT_PLAIN, false);
            // A flat leaf is a surface leaf with its plane kept.
            let info = match &out {
                Outcome::Surface(info) => Some(*info),
                Outcome::Flat(flat) => {
                    self.flat.push((self.leaves.len() as u32, flat.planar));
                    Some(flat.info)
                }
                _ => None,
            };
            if let Some(info) = info {
                self.hints.record(m, s, &info);
                case = info.case;
                crease = info.may_crease;
                if info.doubles == 0 {
                    plain = info.face_neg;
                }
            }
            let kind = match out {
                Outcome::Leaf(kind) => kind,
                Outcome::Surface(_) | Outcome::Flat(_) => LeafKind::Surface,
                Outcome::Refine(c) if stopped.get(i) => LeafKind::Uncertified(c),
                Outcome::Split | Outcome::Refine(_) => {
                    if small {
                        self.hints.mark_beside_split(m, level, s, extent);
                    }
                    let h = s / 2;
                    next.cells.extend(Corner::ALL.map(|c| c.of(m, h)));
                    next.owner.extend([id; 8]);
                    if track {
                        let near =
                            active.near_flat.get(i).copied().unwrap_or(false) || touches_flat(m);
                        next.near_flat.extend([near; 8]);
                    }
                    continue;
                }
            };
            self.leaves.push(Leaf {
                level,
                min: m,
                kind,
            });
            self.hints.push_leaf(case, plain, crease);
            self.owners.push(id);
        }
        Ok(next)
    }
}
