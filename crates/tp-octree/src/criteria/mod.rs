//! The sampling criteria E, F and C of docs/design.md section 4, tested
//! on the surface pieces that meet one cell.
//!
//! Every test is conservative: it may reject a cell whose surface is
//! simple (the cell is then split, or reported at the maximum depth), but
//! it accepts only when the property holds, up to the floating-point margin
//! `tau` of the star-shape tests (see `docs/adr/0005-octree.md`).
//!
//! - `prep`: the pieces prepared once per cell or group of siblings;
//! - `edge`: E, crossing counts of the cell's edges;
//! - `face`: F, on the cell's faces;
//! - `star`: the star tests of F and C (the LP, [`crate::lp`]);
//! - `cell`: C's topology of the cell boundary.

use tp_field::{Aabb, DVec3, ScalarField};

use crate::octree::lattice::{Corner, GroupSlot};
use crate::Criterion;

mod cell;
mod edge;
mod face;
mod prep;
mod regular;
mod star;
#[cfg(test)]
mod tests;

pub(crate) use cell::face_chords;
pub(crate) use edge::{axis_edge_crosses, segment_crossings, EdgeCrossings};
pub(crate) use prep::{group_slots, prepare, prepare_group, Prep, CELL_SLOTS};

use cell::boundary_is_disks_memo;
use edge::{edge_crossings, CellEdge};
use face::{FaceAnswer, Faces};
use star::{star_fast, star_ok};

/// The magnitude given to a corner whose sign was derived from crossing
/// parities (`octree/parity.rs`) rather than sampled: the smallest
/// positive normal `f64`, so every Lipschitz argument on it (a face or a
/// cell proved free of surface by its corners' distances) fails and the
/// pieces decide instead.
pub(crate) const SIGN_ONLY: f64 = f64::MIN_POSITIVE;

/// What the criteria proved about a certified cell that the extraction
/// needs beyond the corner signs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct CellInfo {
    /// Bit `e`: edge `e` (cube numbering) crosses the surface twice (its
    /// ends have equal signs).
    pub doubles: u16,
    /// Bit `f`: face `f` has four or more crossings, so its pairing depends
    /// on the star point's side (`face_neg`).
    pub multi: u8,
    /// Bit `f`: the star point of face `f` is inside (its negative part is
    /// connected); read for the faces in `multi`.
    pub face_neg: u8,
    /// Whether the surface meets the cell (some edge has a crossing).
    pub surface: bool,
    /// The corner signs (bit `c`: corner `c` negative).
    pub case: u8,
    /// For the edges from the lowest corner along x, y and z (edges 0, 4
    /// and 8): the parameter of their crossing where it is one triangle's
    /// ([`EdgeCrossings::at`]), or for an edge crossed twice the point
    /// between the crossings ([`EdgeCrossings::split`]). Each lattice edge
    /// is the lowest-corner edge of one cell of its size, so each is
    /// computed once, and the extraction places the vertices with it.
    pub at: [Option<EdgeMark>; 3],
    /// Whether two surface pieces that may meet the cell have normals
    /// apart by more than the feature angle (set by the build when sharp
    /// features are on): the polygonizer looks for creases only there.
    pub may_crease: bool,
}

/// Whether two of the pieces `preps` whose boxes meet `b` have normals
/// apart by more than the angle whose cosine is `cos` (or one is not a
/// triangle): only then can the cell have a crease of that angle.
pub(crate) fn may_crease(preps: &[&Prep<'_>], b: &Aabb, cos: f64) -> bool {
    let mut seen: Vec<DVec3> = Vec::new();
    for p in preps {
        let Prep::Tri { n, bbox, .. } = p else {
            return true;
        };
        if !bbox.intersects(b) {
            continue;
        }
        let Some(u) = n.try_normalize() else {
            return true;
        };
        // (A margin for the rounding of the normals.)
        if seen.iter().any(|m| m.dot(u) < cos + 1e-9) {
            return true;
        }
        if !seen.iter().any(|m| m.dot(u) > 1.0 - 1e-12) {
            seen.push(u);
        }
    }
    false
}

/// What E found on a lattice edge that places its vertices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum EdgeMark {
    /// The parameter of its one crossing, a single triangle's.
    Crossing(f64),
    /// Crossed twice: the parameter of a point between the crossings, of
    /// the other sign than the ends.
    Split(f64),
}

/// E's and F's answers on the lattice edges and faces of a group of eight
/// sibling cells (slots by axis and lower lattice point of the group's
/// 3x3x3 lattice), so each is computed by the first cell that has it.
pub(crate) struct Shared {
    edges: [Option<Option<EdgeCrossings>>; 81],
    faces: [Option<FaceAnswer>; 81],
}

impl Shared {
    /// The slot of the lattice edge along (or face normal to) `axis` at
    /// the group's lattice point `lo`.
    #[inline]
    fn index(axis: usize, lo: GroupSlot) -> usize {
        axis * 27 + lo.index()
    }

    /// Records E's answer on the group's lattice edge along `axis` from
    /// `lo`, as E would find it for a cell that has it.
    pub(crate) fn set_edge(&mut self, axis: usize, lo: GroupSlot, x: EdgeCrossings) {
        self.edges[Shared::index(axis, lo)] = Some(Some(x));
    }
}

impl Default for Shared {
    fn default() -> Self {
        Shared {
            edges: [None; 81],
            faces: [None; 81],
        }
    }
}

/// Runs E, F and C on the cell `b` with corner values `vals` (cube
/// numbering of `tp_mc::cube`) and the prepared pieces meeting it, whose
/// sides of the cell's corners are in `slots` ([`CELL_SLOTS`] for pieces
/// prepared for the cell, [`group_slots`] for its group's). With `shared`,
/// the answers the cell (its octant in the group) shares with its
/// siblings. Returns what the extraction needs, or the first criterion
/// that fails.
pub(crate) fn check_cell(
    field: &dyn ScalarField,
    preps: &[&Prep<'_>],
    slots: &[u8; 8],
    b: &Aabb,
    vals: &[f64; 8],
    mut shared: Option<(&mut Shared, Corner)>,
) -> Result<CellInfo, Criterion> {
    use tp_mc::cube::EDGES;
    // Corner `c` of the octant `o` of the group's 3x3x3 lattice as a slot
    // index, with an axis.
    let slot = |o: Corner, c: usize, axis: usize| {
        Shared::index(axis, GroupSlot::of_corner(o, Corner::new(c)))
    };
    let corner = |c: usize| Corner::new(c).of_box(b);
    let neg: [bool; 8] = std::array::from_fn(|c| vals[c] < 0.0);
    let case = (0..8).fold(0u8, |acc, c| acc | u8::from(neg[c]) << c);
    if vals.iter().any(|&v| v == 0.0 || !v.is_finite()) {
        return Err(Criterion::Edge);
    }
    // E on the twelve edges: exact counts, at most two.
    let mut counts = [0u8; 12];
    let mut info = CellInfo {
        case,
        ..CellInfo::default()
    };
    for e in 0..12 {
        let [lo, hi] = EDGES[e].map(usize::from);
        let compute = |want_at| {
            edge_crossings(
                field,
                preps,
                corner(lo),
                corner(hi),
                neg[lo],
                neg[hi],
                Some(CellEdge {
                    ends: [lo, hi],
                    slots: [slots[lo], slots[hi]],
                    want_at,
                }),
            )
        };
        // A sibling that has this edge too computed it already (the same
        // triangles meet it: both lists hold every one that does).
        let x = match shared.as_mut() {
            Some((sh, o)) => {
                let k = slot(*o, lo, e / 4);
                *sh.edges[k].get_or_insert_with(|| compute(true))
            }
            None => compute(e % 4 == 0),
        }
        .ok_or(Criterion::Edge)?;
        counts[e] = x.count;
        if e % 4 == 0 {
            info.at[e / 4] = match x.count {
                2 => Some(EdgeMark::Split(x.split)),
                _ => x.at.map(EdgeMark::Crossing),
            };
        }
        if x.count == 2 {
            info.doubles |= 1 << e;
        }
    }
    info.surface = counts.iter().any(|&c| c > 0);
    let scale = b.min.abs().max(b.max.abs()).max_element();
    let tau = 1e-9 * b.size().max_element() + 1e-13 * scale;
    let lipschitz = field.lipschitz().filter(|l| l.is_finite() && *l >= 0.0);
    let faces = Faces {
        field,
        preps,
        slots,
        b,
        vals,
        neg: &neg,
        lipschitz,
        scale,
        tau,
    };
    let shared = shared.as_mut().map(|(sh, o)| (&mut **sh, *o));
    match faces_and_cell(&faces, &counts, shared, &mut info) {
        Ok(()) => Ok(info),
        // Coincident faces of different operands (ADR 0011): the star
        // tests again, on the planes that carry the regularized surface.
        Err(e) => match regular::regular_pieces(field, preps, b, tau) {
            Some(lp) => {
                let faces = Faces {
                    preps: &lp,
                    ..faces
                };
                faces_and_cell(&faces, &counts, None, &mut info).map(|()| info)
            }
            None => Err(e),
        },
    }
}

/// F on the six faces and C on the cell, with the star tests run on
/// `faces.preps`; records the faces' answers in `info`, and with `shared`
/// reuses and records them for the cell's siblings.
fn faces_and_cell(
    faces: &Faces<'_, '_>,
    counts: &[u8; 12],
    mut shared: Option<(&mut Shared, Corner)>,
    info: &mut CellInfo,
) -> Result<(), Criterion> {
    use tp_mc::cube::FACE_EDGES;
    let slot = |o: Corner, c: usize, axis: usize| {
        Shared::index(axis, GroupSlot::of_corner(o, Corner::new(c)))
    };
    let mut touching: Vec<&Prep<'_>> = Vec::with_capacity(faces.preps.len());
    let mut face_neg = [false; 6];
    info.multi = 0;
    info.face_neg = 0;
    for f in 0..6 {
        let crossings: u8 = FACE_EDGES[f].iter().map(|&e| counts[usize::from(e)]).sum();
        let (axis, side) = (f / 2, f % 2);
        let mut face = || faces.answer(f, crossings, &mut touching);
        // The sibling on the other side of an inner face of the group
        // answered it already (the same corners, crossings and pieces).
        let answer = match shared.as_mut() {
            Some((sh, o)) => {
                let k = slot(*o, side << axis, axis);
                *sh.faces[k].get_or_insert_with(face)
            }
            None => face(),
        };
        match answer {
            FaceAnswer::Free => continue,
            FaceAnswer::Fail => return Err(Criterion::Face),
            FaceAnswer::Star(inside) => face_neg[f] = inside,
        }
        if crossings >= 4 {
            info.multi |= 1 << f;
            info.face_neg |= u8::from(face_neg[f]) << f;
        }
    }
    // C: a star point on a side whose opposite part of the cell boundary is
    // a union of disks, one per boundary loop (the surface in the cell is
    // then homeomorphic to that part: one disk per loop).
    let neg = faces.neg;
    let disks = [true, false].map(|inside| boundary_is_disks_memo(neg, counts, &face_neg, inside));
    let required = match disks {
        [false, false] => return Err(Criterion::Cell),
        [true, true] => None,
        [inside, _] => Some(inside),
    };
    let (preps, b, tau) = (faces.preps, faces.b, faces.tau);
    if star_fast(preps, b, None, required, tau)
        .or_else(|| star_ok(preps, b, None, required, tau))
        .is_none()
    {
        return Err(Criterion::Cell);
    }
    Ok(())
}
