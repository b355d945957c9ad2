//! What the build records for the polygonizer besides the leaves and the
//! samples: the criteria's findings that fix how a leaf's boundary curves
//! run, so that the polygonizer need not test them again.

use rayon::prelude::*;
use rustc_hash::{FxHashMap, FxHashSet};

use super::lattice::{CellKey, EdgeKey, FaceKey};
use crate::criteria::{CellInfo, EdgeMark};

/// The polygonizer's hints, held by the [`Octree`](super::Octree).
#[derive(Default)]
pub(crate) struct Hints {
    /// The corner signs of each leaf (bit `c`: corner `c` negative) where
    /// the criteria read them (certified surface leaves), else 0: the
    /// extraction reads the signs of its squares' corners from here
    /// instead of the samples.
    pub(super) cases: Vec<u8>,
    /// Per leaf, for a certified surface leaf none of whose edges crosses
    /// the surface twice: the star sides of its faces with four crossings
    /// (bit `f`: inside, as [`CellInfo::face_neg`]); else
    /// [`NOT_PLAIN`](super::NOT_PLAIN).
    /// Away from split cells (`beside_split`), such a leaf's loops depend
    /// on these bits and its case alone.
    pub(crate) plain: Vec<u8>,
    /// Per leaf, [`CellInfo::may_crease`] for a certified surface leaf,
    /// else false.
    pub(crate) may_crease: Vec<bool>,
    /// The cells at or below the eps level that share a face or an edge
    /// with a split cell of their level: the only ones there that can have
    /// sampled points inside their faces and edges.
    beside_split: FxHashSet<CellKey>,
    /// Lattice edges of certified leaves that cross the surface twice (a
    /// sharp crease cut by the edge).
    doubles: FxHashSet<EdgeKey>,
    /// Faces of certified leaves with four or more crossings, and whether
    /// their star point is inside (which decides how the crossings pair
    /// up).
    face_neg: FxHashMap<FaceKey, bool>,
    /// Crossing parameters of single-triangle crossings of certified
    /// leaves' lowest-corner edges ([`CellInfo::at`]), sorted by edge.
    crossings: Vec<(EdgeKey, EdgeMark)>,
}

impl Hints {
    /// Hints with the given per-leaf cases and star sides of the faces
    /// `face_neg`, and nothing else (for hand-made trees).
    pub(super) fn with(cases: Vec<u8>, plain: Vec<u8>, face_neg: FxHashMap<FaceKey, bool>) -> Self {
        Hints {
            may_crease: vec![false; cases.len()],
            cases,
            plain,
            face_neg,
            ..Hints::default()
        }
    }

    /// Room for `n` more leaves.
    pub(super) fn reserve(&mut self, n: usize) {
        self.cases.reserve(n);
        self.plain.reserve(n);
        self.may_crease.reserve(n);
    }

    /// The next leaf's case, star sides ([`Hints::plain`]) and whether it
    /// may have a crease ([`Hints::may_crease`]).
    pub(super) fn push_leaf(&mut self, case: u8, plain: u8, may_crease: bool) {
        self.cases.push(case);
        self.plain.push(plain);
        self.may_crease.push(may_crease);
    }

    /// Adds E's marks of a level's certified cells.
    pub(super) fn extend_marks(
        &mut self,
        marks: impl ParallelIterator<Item = (EdgeKey, EdgeMark)>,
    ) {
        self.crossings.par_extend(marks);
    }

    /// Sorts E's marks by edge, once the tree is built.
    pub(super) fn sort_marks(&mut self) {
        self.crossings.par_sort_unstable_by_key(|c| c.0);
    }

    /// Records the cells of `level` (of lattice size `s`, in a lattice of
    /// `extent` cells of the deepest level per axis) that share a face or
    /// an edge with the cell at `m`, which is split.
    pub(super) fn mark_beside_split(&mut self, m: [u32; 3], level: u32, s: u32, extent: u32) {
        for d in 0..27u32 {
            let off = [d % 3, d / 3 % 3, d / 9];
            if !(1..=2).contains(&off.iter().filter(|&&o| o != 1).count()) {
                continue;
            }
            // The neighbour's lower corner, if it lies in the domain.
            let p: Option<Vec<u32>> = (0..3)
                .map(|k| (m[k] + off[k] * s).checked_sub(s).filter(|&x| x < extent))
                .collect();
            if let Some(p) = p {
                self.beside_split
                    .insert(CellKey::new([p[0], p[1], p[2]], level));
            }
        }
    }

    /// Keeps what the extraction needs of the certified cell at `m` of
    /// lattice size `s` besides E's marks (gathered for a whole level):
    /// its doubly crossed edges and the star sides of its faces with four
    /// or more crossings (the first cell to record a face wins; certified
    /// neighbours agree).
    pub(super) fn record(&mut self, m: [u32; 3], s: u32, info: &CellInfo) {
        let log = s.trailing_zeros();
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

    /// Whether the cell `key` is beside a split cell of its level.
    #[inline]
    pub(super) fn is_beside_split(&self, key: CellKey) -> bool {
        !self.beside_split.is_empty() && self.beside_split.contains(&key)
    }

    /// Whether the lattice edge `key` of a certified leaf crosses the
    /// surface twice.
    #[inline]
    pub(crate) fn is_double(&self, key: EdgeKey) -> bool {
        self.doubles.contains(&key)
    }

    /// What E recorded of the lattice edge `key`, if a certified leaf has
    /// it as its lowest-corner edge and one triangle crosses it or it is
    /// crossed twice.
    pub(crate) fn mark_at(&self, key: EdgeKey) -> Option<EdgeMark> {
        self.crossings
            .binary_search_by_key(&key, |c| c.0)
            .ok()
            .map(|i| self.crossings[i].1)
    }

    /// The recorded [`Hints::mark_at`] by edge key, sorted.
    pub(crate) fn marks(&self) -> &[(EdgeKey, EdgeMark)] {
        &self.crossings
    }

    /// The recorded star side of the face `key`, if a certified leaf has
    /// that face with four or more crossings.
    #[inline]
    pub(crate) fn face_star_neg(&self, key: FaceKey) -> Option<bool> {
        self.face_neg.get(&key).copied()
    }
}
