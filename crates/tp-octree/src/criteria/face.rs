//! F on a cell's faces: no surface on a face without crossings, and a
//! star-shaped face section whose star point's side fixes how the
//! crossings pair up.

use tp_field::{Aabb, ScalarField};

use super::prep::{prepare, FaceBox, Prep};
use super::star::{star_fast, star_ok};

/// F's answer on one face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum FaceAnswer {
    /// No surface meets the face.
    Free,
    /// F fails.
    Fail,
    /// F holds, with the star point's side (inside or not).
    Star(bool),
}

/// The cell F is tested on, with what every face's test needs.
pub(super) struct Faces<'a, 'p> {
    pub(super) field: &'a dyn ScalarField,
    pub(super) preps: &'a [&'p Prep<'p>],
    /// The slots of the cell's corners in the pieces' sides.
    pub(super) slots: &'a [u8; 8],
    pub(super) b: &'a Aabb,
    pub(super) vals: &'a [f64; 8],
    pub(super) neg: &'a [bool; 8],
    /// The field's Lipschitz bound, if finite.
    pub(super) lipschitz: Option<f64>,
    /// The largest coordinate magnitude of the cell (for rounding).
    pub(super) scale: f64,
    /// The star tests' margin.
    pub(super) tau: f64,
}

impl<'p> Faces<'_, 'p> {
    /// F on face `f` (cube numbering: normal `f / 2`, upper side if `f` is
    /// odd) with `crossings` crossings on its edges; `touching` is a
    /// buffer for the pieces that meet the face.
    pub(super) fn answer(
        &self,
        f: usize,
        crossings: u8,
        touching: &mut Vec<&'p Prep<'p>>,
    ) -> FaceAnswer {
        let Faces {
            field,
            preps,
            slots,
            b,
            vals,
            neg,
            lipschitz,
            scale,
            tau,
        } = *self;
        let cs = tp_mc::cube::FACES[f].map(usize::from);
        let (axis, side) = (f / 2, f % 2);
        let mut fb = *b;
        if side == 0 {
            fb.max[axis] = b.min[axis];
        } else {
            fb.min[axis] = b.max[axis];
        }
        // The face is free of surface if its corners prove it (Lipschitz
        // fields: every |value| above L times the face's half-diagonal) or,
        // for other fields, if the interval excludes 0.
        let free = match lipschitz {
            Some(l) => {
                let reach = l * 0.5 * fb.diagonal() * (1.0 + 1e-9) + 1e-12 * scale;
                crossings == 0 && cs.iter().all(|&c| vals[c].abs() > reach)
            }
            None => !field.interval(&fb).contains_zero(),
        };
        if free {
            return if crossings > 0 {
                FaceAnswer::Fail
            } else {
                FaceAnswer::Free
            };
        }
        touching.clear();
        let face = FaceBox::new(fb);
        touching.extend(preps.iter().copied().filter(|p| {
            // A triangle whose plane has all four corners of the face strictly
            // on one side cannot meet it.
            if let Prep::Tri {
                corners: Some((_, sides)),
                ..
            } = p
            {
                let side = |c: usize| sides[usize::from(slots[c])];
                let s0 = side(cs[0]);
                if s0 != 0 && cs[1..].iter().all(|&c| side(c) == s0) {
                    return false;
                }
            }
            p.meets(&face)
        }));
        if touching.is_empty() {
            return if crossings == 0 {
                FaceAnswer::Free
            } else {
                FaceAnswer::Fail
            };
        }
        // F3, and F2 for a face without crossings: a star point whose sign is
        // the corners' proves that no surface meets the face (every ray from it
        // ends on the face boundary with its own sign, so it crosses the
        // surface an even number of times, at most once). With crossings, the
        // star point's side fixes how they pair up (F1): the parts of the
        // boundary of the other sign are cut off one by one, the part of its
        // own sign is connected.
        let required = (crossings == 0).then_some(neg[cs[0]]);
        let star = |touching: &[&Prep<'_>]| {
            star_fast(touching, &fb, Some(axis), required, tau)
                .or_else(|| star_ok(touching, &fb, Some(axis), required, tau))
        };
        let own_pieces = || {
            // The face's own pieces: the field lists for the flat box only
            // what holds its surface there (an intersection drops a solid's
            // faces where another is provably outside: two turned solids
            // touching along an edge).
            let mut own = Vec::new();
            if !field.surface()?.pieces(&fb, &mut own) {
                return None;
            }
            // (No corner sides: the star tests do not read them.)
            let preps = prepare(&own, None);
            let refs: Vec<&Prep<'_>> = preps.iter().filter(|p| p.meets(&face)).collect();
            if refs.is_empty() {
                return (crossings == 0).then(|| neg[cs[0]]);
            }
            star(&refs)
        };
        // Failing that, on the face's own pieces.
        let star = star(touching).or_else(own_pieces);
        match star {
            Some(inside) => FaceAnswer::Star(inside),
            // Last resort for a face without crossings: the field's own
            // enclosure may still exclude 0 there (one more evaluation for a
            // mesh, so it is not the first test).
            None if crossings == 0
                && lipschitz.is_some()
                && !field.interval(&fb).contains_zero() =>
            {
                FaceAnswer::Free
            }
            None => FaceAnswer::Fail,
        }
    }
}
