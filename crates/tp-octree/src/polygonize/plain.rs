//! The loops of plain leaves (no doubled edge, no split neighbour) from a
//! table of lone cells by (case, star sides), filled by the general path
//! on first use (ADR 0008).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

use tp_field::{DVec3, ScalarField};

use crate::octree::lattice::{EdgeKey, VertexKey, VertexKind};
use crate::octree::Octree;

use super::loops::Loops;
use super::{Knobs, Leaves, Scratch};

/// The loops of a plain leaf ([`Octree::plain_leaf`]) as those of a lone
/// cell with its signs: every crossing one edge's (cube numbering), loop
/// after loop, each loop with its length and its apex ([`NO_APEX`]: fanned
/// from its centroid).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Plain {
    edges: [u8; 12],
    loops: [(u8, u8); 4],
    n_loops: u8,
}

const NO_APEX: u8 = u8::MAX;

/// The plain loops of every (case, star sides) as they are first needed.
pub(super) type PlainTable = Vec<OnceLock<Option<Plain>>>;

/// An empty table, one entry per case and star sides of the six faces
/// (the index of [`Leaves::plain_cell_loops`]).
pub(super) fn plain_table() -> PlainTable {
    (0..1 << 14).map(|_| OnceLock::new()).collect()
}

/// A field that is never evaluated: the lone cell's corners are all
/// sampled and its edges cross at most once.
struct Unused;
impl ScalarField for Unused {
    fn value(&self, _: DVec3) -> f64 {
        f64::NAN
    }
    fn interval(&self, _: &tp_field::Aabb) -> tp_field::Interval {
        tp_field::Interval::ENTIRE
    }
}

/// The loops the general polygonizer finds on a lone certified cell with
/// corner signs `case` and star sides `face_neg`, as edges; `None` if
/// they do not close or do not fit [`Plain`] (such leaves take the
/// general path).
fn plain_loops(case: u8, face_neg: u8) -> Option<Plain> {
    let tree = Octree::lone_cell(case, face_neg);
    let leaves = Leaves {
        tree: &tree,
        field: &Unused,
        fields: vec![&Unused],
        failures: AtomicUsize::new(0),
        knobs: Knobs {
            use_plain: false,
            face_points: false,
            nudge: DVec3::ZERO,
        },
        cos_feature: None,
    };
    let mut out = Loops::default();
    let leaf = &tree.leaves()[0];
    if !leaves.cell_loops(leaf, Some(case), &mut Scratch::default(), &mut out)
        || leaves.failures.load(Ordering::Relaxed) > 0
        || out.loops.len() > 4
    {
        return None;
    }
    let mut plain = Plain {
        edges: [0; 12],
        loops: [(0, NO_APEX); 4],
        n_loops: out.loops.len() as u8,
    };
    for (slot, &k) in plain.edges.iter_mut().zip(&out.keys) {
        let (lo, axis) = (k.edge().lo(), k.edge().axis());
        let e = (0..12).find(|&e| e / 4 == axis && EdgeKey::of_cell([0; 3], e, 2).lo() == lo)?;
        if k.kind() != VertexKind::Crossing(0) {
            return None;
        }
        *slot = e as u8;
    }
    for (slot, &(n, apex)) in plain.loops.iter_mut().zip(&out.loops) {
        *slot = (n as u8, apex.map_or(NO_APEX, |a| a as u8));
    }
    (out.keys.len() <= 12).then_some(plain)
}

impl Leaves<'_> {
    /// Appends the loops of leaf `i` to `out` from `table` if it is plain
    /// ([`Octree::plain_leaf`]) and its lone cell's loops close; `false`
    /// (nothing appended) otherwise.
    pub(super) fn plain_cell_loops(&self, i: usize, table: &PlainTable, out: &mut Loops) -> bool {
        let Some((case, face_neg)) = self.tree.plain_leaf(i).filter(|_| self.knobs.use_plain)
        else {
            return false;
        };
        let entry = &table[usize::from(case) << 6 | usize::from(face_neg & 63)];
        let Some(plain) = entry.get_or_init(|| plain_loops(case, face_neg)) else {
            return false;
        };
        let leaf = &self.tree.leaves()[i];
        let s = self.tree.lattice_size(leaf.level);
        let mut at = 0;
        for &(n, apex) in &plain.loops[..usize::from(plain.n_loops)] {
            out.keys.extend(
                plain.edges[at..at + usize::from(n)].iter().map(|&e| {
                    VertexKey::crossing(EdgeKey::of_cell(leaf.min, usize::from(e), s), 0)
                }),
            );
            out.loops
                .push((u32::from(n), (apex != NO_APEX).then_some(u32::from(apex))));
            at += usize::from(n);
        }
        true
    }
}
