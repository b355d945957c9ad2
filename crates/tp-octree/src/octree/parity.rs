//! Signs from crossing parity (ADR 0009): at the eps level, a group of
//! eight siblings of a field whose sign is the parity of its exact
//! crossings (a verified closed mesh) is evaluated at its centre only; its
//! other lattice points' signs follow along a spanning tree of lattice
//! edges, by the parities of the edges' crossings.

use tp_field::DVec3;

use super::classify::{Group, GroupPieces, Level};
use super::lattice::GroupSlot;
use super::Octree;
use crate::criteria;

impl Octree {
    /// Whether the cells of `group` can take their corners' signs from
    /// crossing parities ([`group_signs_by_parity`]): eight
    /// siblings with complete lists, some pieces, and a field whose sign is
    /// the parity of its crossings.
    pub(super) fn parity_group(&self, lv: &Level<'_>, group: Group<'_>, got: &GroupPieces) -> bool {
        got.any != 0
            && got.ok.iter().all(|&ok| ok)
            && self.is_sibling_group(group, lv.s)
            && lv.fields[group.ids[0] as usize]
                .surface()
                .is_some_and(|sf| sf.sign_is_crossing_parity())
    }

    /// The values of a group's 27 lattice points (`lattice`) from the
    /// field's value `centre` at its centre: the centre's, and the others'
    /// signs (magnitude [`criteria::SIGN_ONLY`]) from the parities of the
    /// crossings of the group's prepared pieces `preps` (with their octant
    /// `masks`). E's answers found on the way go into `shared`. `None`
    /// where the signs cannot be derived: a centre (nearly) on the surface
    /// has no certain sign, and a piece may not be countable.
    pub(super) fn derive_signs(
        &self,
        centre: f64,
        preps: &[criteria::Prep<'_>],
        masks: &[u8],
        lattice: &[DVec3; 27],
        shared: &mut criteria::Shared,
    ) -> Option<[f64; 27]> {
        let trusted = centre.is_finite() && centre.abs() > 1e-7 * self.eps;
        if !trusted {
            return None;
        }
        let neg = group_signs_by_parity(preps, masks, lattice, centre < 0.0, shared)?;
        Some(std::array::from_fn(|g| match (g, neg >> g & 1 == 1) {
            (g, _) if g == GroupSlot::CENTRE.index() => centre,
            (_, true) => -criteria::SIGN_ONLY,
            (_, false) => criteria::SIGN_ONLY,
        }))
    }
}

/// A spanning tree of the 26 axis edges from the centre (slot 13) of a
/// group's 3 x 3 x 3 lattice to every other point, in an order where each
/// edge starts at a point reached before: `[from, to, lo, hi, axis,
/// octant]`, `lo -> hi` the edge in increasing coordinate (as E orients
/// a cell's edges) and `octant` one of the group's octants that holds it.
static PARITY_TREE: std::sync::LazyLock<[[u8; 6]; 26]> = std::sync::LazyLock::new(|| {
    let slot = |g: [u8; 3]| GroupSlot::new(g.map(u32::from)).index() as u8;
    let mut out = [[0u8; 6]; 26];
    let mut n = 0;
    // x from the centre, then y from the x line, then z from the y = 1
    // ... plane: each point reached from its neighbour towards the centre.
    let mut push = |from: [u8; 3], axis: usize, up: bool| {
        let mut to = from;
        to[axis] = if up { from[axis] + 1 } else { from[axis] - 1 };
        let (lo, hi) = if up { (from, to) } else { (to, from) };
        let oct = (0..3).fold(0u8, |acc, k| acc | u8::from(lo[k].min(1) == 1) << k);
        out[n] = [slot(from), slot(to), slot(lo), slot(hi), axis as u8, oct];
        n += 1;
    };
    for up in [false, true] {
        push([1, 1, 1], 0, up);
    }
    for x in 0..3 {
        for up in [false, true] {
            push([x, 1, 1], 1, up);
        }
    }
    for x in 0..3 {
        for y in 0..3 {
            for up in [false, true] {
                push([x, y, 1], 2, up);
            }
        }
    }
    out
});

/// The signs of the 27 lattice points of a group of eight siblings (bit
/// `g`: point `g` negative), for a field whose sign is the parity of its
/// crossings ([`tp_field::Surface::sign_is_crossing_parity`]): from the centre's
/// sign `centre_neg`, along [`PARITY_TREE`], each edge's crossings with the
/// group's prepared triangles counted exactly, with the same tests E uses
/// on the cells' edges (so E finds the same counts). `None` when a piece
/// is not a triangle prepared in world coordinates or a crossing is not
/// resolved (a lattice point on a triangle): the group is then sampled.
/// E's answers on the tree's edges with at most one crossing, which the
/// counts decide, go into `shared` (as E would find them for the cells).
fn group_signs_by_parity(
    preps: &[criteria::Prep<'_>],
    masks: &[u8],
    lattice: &[DVec3; 27],
    centre_neg: bool,
    shared: &mut criteria::Shared,
) -> Option<u32> {
    let mut neg = u32::from(centre_neg) << 13;
    for &[from, to, lo, hi, axis, oct] in PARITY_TREE.iter() {
        let (lo, hi, axis) = (usize::from(lo), usize::from(hi), usize::from(axis));
        let (a, b) = (lattice[lo], lattice[hi]);
        let (mut count, mut last) = (0u32, None);
        for (p, &m) in preps.iter().zip(masks) {
            if m >> oct & 1 == 0 {
                continue;
            }
            let criteria::Prep::Tri {
                corners: Some((tri, sides)),
                bbox,
                ..
            } = p
            else {
                return None;
            };
            if criteria::axis_edge_crosses(tri, bbox, [sides[lo], sides[hi]], a, b, axis)? {
                count += 1;
                last = Some(p);
            }
        }
        let from_neg = neg >> from & 1 == 1;
        neg |= u32::from(from_neg != (count % 2 == 1)) << to;
        if count <= 1 {
            let x = criteria::EdgeCrossings {
                count: count as u8,
                split: 0.5,
                at: last.and_then(|p| p.crossing_parameter(a, b)),
            };
            shared.set_edge(axis, GroupSlot::from_index(lo), x);
        }
    }
    Some(neg)
}
