//! Classifying a level's cells: leaf (empty, free of surface, certified
//! or uncertified), split, or refined for a failing criterion. At and
//! below the eps level cells come in groups of eight siblings whose pieces
//! are fetched with one query and prepared once (ADR 0007, ADR 0008).

use rayon::prelude::*;
use tp_field::{Aabb, DVec3, Piece, ScalarField};

use super::build::Active;
use super::lattice::{Corner, GroupSlot, PointKey};
use super::{Criterion, LeafKind, Octree};
use crate::criteria;
use crate::error::OctreeError;

/// What classifying a level's cells needs besides the tree and the cells.
pub(super) struct Level<'a> {
    /// The fields cells are evaluated with, by the index each cell holds.
    pub(super) fields: &'a [&'a dyn ScalarField],
    pub(super) level: u32,
    /// The lattice size of its cells.
    pub(super) s: u32,
    pub(super) cancelled: &'a (dyn Fn() -> bool + Sync),
}

/// A cell's verdict.
#[derive(Clone)]
pub(super) enum Outcome {
    Leaf(LeafKind),
    /// A certified surface cell.
    Surface(criteria::CellInfo),
    /// A certified surface cell above the eps level whose surface lies in
    /// one plane (boxed: rare, and the plane would double the size of
    /// every outcome).
    Flat(Box<super::flat::FlatCell>),
    /// Larger than `eps`.
    Split,
    /// Failing a criterion below `max_depth`.
    Refine(Criterion),
}

/// The pieces of a group of up to eight cells from one query, each listed
/// once with the cells it may meet (bit `c`: cell `c` of the group), and
/// whether each cell's list is complete.
pub(super) struct GroupPieces {
    pub(super) ok: [bool; 8],
    pub(super) pieces: Vec<Piece>,
    pub(super) masks: Vec<u8>,
    /// The cells that have any piece.
    pub(super) any: u8,
}

impl GroupPieces {
    /// Whether cell `c` is known to meet no surface piece.
    pub(super) fn is_empty(&self, c: usize) -> bool {
        self.ok[c] && self.any >> c & 1 == 0
    }
}

/// Up to eight consecutive active cells, and the fields they are
/// evaluated with.
#[derive(Clone, Copy)]
pub(super) struct Group<'a> {
    pub(super) cells: &'a [[u32; 3]],
    pub(super) ids: &'a [u32],
}

/// What [`Octree::classify_group`] found for a group (fixed-size, so a
/// chunk's groups take one allocation).
pub(super) struct Classified {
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
    pub(super) fallback: bool,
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
    pub(super) fn cells(&self) -> &[Option<Outcome>] {
        &self.outcomes[..usize::from(self.cells)]
    }

    pub(super) fn derived(&self) -> &[(PointKey, f64)] {
        &self.derived[..usize::from(self.derived_len)]
    }

    /// Records the derived `values` of the group's lattice points (the
    /// group of siblings at `min` of size `s`) that are corners of its
    /// cells with pieces.
    fn record_derived(&mut self, min: [u32; 3], s: u32, got: &GroupPieces, values: &[f64; 27]) {
        let mut used = 0u32;
        for c in (0..8).filter(|&c| !got.is_empty(c)) {
            used |= criteria::group_slots(c)
                .iter()
                .fold(0, |acc, &g| acc | 1 << g);
        }
        while used != 0 {
            let g = used.trailing_zeros();
            used &= used - 1;
            let p = GroupSlot::from_index(g as usize).point(min, s);
            self.derived[usize::from(self.derived_len)] = (PointKey::new(p), values[g as usize]);
            self.derived_len += 1;
        }
    }

    fn push(&mut self, outcome: Option<Outcome>) {
        self.outcomes[usize::from(self.cells)] = outcome;
        self.cells += 1;
    }
}

/// A cell's pieces, fetched and prepared by the caller.
pub(super) struct Prepared<'a, 'p> {
    /// Whether the field gave surface access.
    pub(super) access: bool,
    pub(super) preps: &'a [&'a criteria::Prep<'p>],
    /// The slots of the cell's corners in the pieces' sides.
    pub(super) slots: &'a [u8; 8],
    /// The answers the cell shares with its siblings.
    pub(super) shared: Option<&'a mut criteria::Shared>,
    /// The corners' values (signs derived from crossings), if not their
    /// samples.
    pub(super) given: Option<&'a [f64; 8]>,
}

impl Octree {
    /// Classifies the `active` cells of the level `lv` (at or below the eps
    /// level), appending to `outcomes`, in chunks (to bound the memory the
    /// piece lists take: a chunk's lists stay in cache until they are
    /// classified, and larger batches of samples gain little). A cell that
    /// no surface piece meets is a leaf whatever its corners are: its
    /// pieces are asked first, and only the corners of the others are
    /// sampled, or with `parity` derived where the field allows it (the
    /// centres' values are kept as samples). Returns false if a derived
    /// sign disagreed with another answer for its point.
    pub(super) fn classify_small(
        &mut self,
        lv: &Level<'_>,
        active: &Active,
        parity: bool,
        outcomes: &mut Vec<Outcome>,
    ) -> Result<bool, OctreeError> {
        const CHUNK: usize = 1 << 13;
        let s = lv.s;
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
        for (chunk, owners) in active.cells.chunks(CHUNK).zip(active.owner.chunks(CHUNK)) {
            // Cells come in groups of eight siblings: one query for their
            // parent, sorted among them by the field. A group that can take
            // its signs from crossings is classified at once, with its
            // pieces still in cache; the others keep their pieces until
            // their corners are sampled.
            let tree = &*self;
            let first: Vec<(Classified, Option<GroupPieces>)> = chunk
                .par_chunks(8)
                .zip(owners.par_chunks(8))
                .map_init(Vec::new, |scratch, (cells, ids)| {
                    let group = Group { cells, ids };
                    let got = tree.fetch_pieces(lv, group);
                    if parity && tree.parity_group(lv, group, &got) {
                        let f = lv.fields[ids[0] as usize];
                        let centre = f.value(tree.point(cells[0].map(|x| x + s)));
                        let done = tree.classify_group(lv, group, &got, Some(centre), scratch);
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
                self.sample_corners(lv.fields, &needed, &needed_by, s);
                let tree = &*self;
                let redone: Vec<Classified> = again
                    .par_iter()
                    .map_init(Vec::new, |scratch, &g| {
                        let cells = g * 8..(g * 8 + 8).min(chunk.len());
                        let got = pending[g].as_ref().expect("pending group");
                        let group = Group {
                            cells: &chunk[cells.clone()],
                            ids: &owners[cells],
                        };
                        tree.classify_group(lv, group, got, None, scratch)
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
                    .flat_map_iter(|r| r.cells().iter().flatten().cloned()),
            );
        }
        Ok(true)
    }

    /// Whether `group` (cells of size `s`) is the eight children of one
    /// cell, in order, with one field.
    pub(super) fn is_sibling_group(&self, group: Group<'_>, s: u32) -> bool {
        let Group { cells, ids } = group;
        cells.len() == 8
            && cells[0].iter().all(|&x| x % (2 * s) == 0)
            && (0..8).all(|c| cells[c] == Corner::new(c).of(cells[0], s) && ids[c] == ids[0])
    }

    /// The pieces of each cell of `group`, with one query for their parent
    /// if they are the eight children of one cell.
    fn fetch_pieces(&self, lv: &Level<'_>, group: Group<'_>) -> GroupPieces {
        let s = lv.s;
        let mut got = GroupPieces {
            ok: [true; 8],
            pieces: Vec::new(),
            masks: Vec::new(),
            any: 0,
        };
        if self.is_sibling_group(group, s) {
            let field = lv.fields[group.ids[0] as usize];
            let octants: [Aabb; 8] = std::array::from_fn(|c| self.cell_box(group.cells[c], s));
            let parent = self.cell_box(group.cells[0], 2 * s);
            got.ok = field.surface().map_or([false; 8], |sf| {
                sf.pieces_of_octants_masked(&parent, &octants, &mut got.pieces, &mut got.masks)
            });
        } else {
            for (c, (&m, &id)) in group.cells.iter().zip(group.ids).enumerate() {
                let b = self.cell_box(m, s);
                got.ok[c] = lv.fields[id as usize]
                    .surface()
                    .is_some_and(|sf| sf.pieces(&b, &mut got.pieces));
                got.masks.resize(got.pieces.len(), 1 << c);
            }
        }
        got.any = got.masks.iter().fold(0, |a, &m| a | m);
        got
    }

    /// The world points of the 3 x 3 x 3 lattice of the group of eight
    /// siblings of size `s` at `min` (by [`GroupSlot`]).
    fn group_lattice(&self, min: [u32; 3], s: u32) -> [DVec3; 27] {
        std::array::from_fn(|g| self.point(GroupSlot::from_index(g).point(min, s)))
    }

    /// Classifies the cells of `group` at an eps level or below with the
    /// pieces fetched for them: eight siblings' pieces are prepared once
    /// for the group and they share their answers on common edges and
    /// faces; other cells are prepared one by one. With `centre` (the
    /// field's value at the group's centre), the corners' signs come from
    /// the centre's and the crossings of the lattice edges, not from
    /// samples ([`Octree::derive_signs`]). `None` for a cell when
    /// cancelled.
    fn classify_group(
        &self,
        lv: &Level<'_>,
        group: Group<'_>,
        got: &GroupPieces,
        centre: Option<f64>,
        scratch: &mut Vec<Piece>,
    ) -> Classified {
        let s = lv.s;
        let siblings = self.is_sibling_group(group, s);
        let mut shared = criteria::Shared::default();
        let lattice = siblings.then(|| self.group_lattice(group.cells[0], s));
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
            let signs = self.derive_signs(centre, &group_preps, &got.masks, lattice, &mut shared);
            let Some(values) = signs else {
                done.fallback = true;
                return done;
            };
            done.record_derived(group.cells[0], s, got, &values);
            derived = Some(values);
        }
        let mut cell: Vec<&criteria::Prep<'_>> = Vec::with_capacity(group_preps.len());
        for (c, (&m, &id)) in group.cells.iter().zip(group.ids).enumerate() {
            if (lv.cancelled)() {
                done.push(None);
                continue;
            }
            if got.is_empty(c) {
                done.push(Some(Outcome::Leaf(LeafKind::NoSurface)));
                continue;
            }
            let f = lv.fields[id as usize];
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
                let prepared = Prepared {
                    access: got.ok[c],
                    preps: &cell[..],
                    slots: &slots,
                    shared: Some(&mut shared),
                    given: vals.as_ref(),
                };
                self.classify(f, m, lv.level, Some(prepared), scratch)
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
                let prepared = Prepared {
                    access: got.ok[c],
                    preps: &refs[..],
                    slots: &criteria::CELL_SLOTS,
                    shared: None,
                    given: None,
                };
                self.classify(f, m, lv.level, Some(prepared), scratch)
            };
            done.push(Some(outcome));
        }
        done
    }

    /// Classifies the cell at `m` of `level`, with its pieces already
    /// fetched and prepared (`prepared`), or else fetched into `scratch`,
    /// a buffer reused between cells of one worker.
    pub(super) fn classify(
        &self,
        field: &dyn ScalarField,
        m: [u32; 3],
        level: u32,
        prepared: Option<Prepared<'_, '_>>,
        scratch: &mut Vec<Piece>,
    ) -> Outcome {
        let s = 1u32 << (self.depth - level);
        let b = self.cell_box(m, s);
        let vals: [f64; 8] = match prepared.as_ref().and_then(|p| p.given) {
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
        // the caller, `prepared`): a field that can enumerate its surface
        // answers "none here" for sign-definite boxes itself, which saves
        // the separate interval evaluation.
        let access = match &prepared {
            Some(p) => small && p.access,
            None => {
                scratch.clear();
                small && field.surface().is_some_and(|sf| sf.pieces(&b, scratch))
            }
        };
        // An enclosure can only prove a cell empty when its corners agree
        // in sign (with a sign change it contains 0): skip it otherwise.
        // A coarse cell that no surface piece meets has one sign: a leaf,
        // without an enclosure (for a mesh, a distance query from its
        // centre) where surface access tells cheaply (a mesh's hierarchy
        // stops at the first triangle in the box). At the eps level the
        // pieces were listed already.
        let no_surface = || field.surface().and_then(|sf| sf.meets_surface(&b)) == Some(false);
        if !small && (case == 0 || case == 255) && no_surface() {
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
        let (preps, slots, shared) = match prepared {
            Some(p) => (p.preps, p.slots, p.shared),
            None => {
                owned = criteria::prepare(scratch, Some(&b));
                refs = owned.iter().collect();
                (&refs[..], &criteria::CELL_SLOTS, None)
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
            Ok(mut info) => {
                info.may_crease = self
                    .crease_cos
                    .is_some_and(|cos| criteria::may_crease(preps, &b, cos));
                Outcome::Surface(info)
            }
            Err(c) => fail(c),
        }
    }
}
