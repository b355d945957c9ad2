//! Boolean combinations of fields: n-ary [`Union`], [`Intersection`] and
//! [`Difference`].
//!
//! A union over many children (Minkowski sums produce thousands of convex
//! pieces) evaluates through a bounding-volume hierarchy over the children's
//! [`ScalarField::bounds`] (obvhs), visiting children nearest first and
//! skipping every subtree whose box is farther than the best value found.
//! To make that skipping exact for any field, a bounded child `f_i` with box
//! `B_i` enters the union as `max(f_i, d_i)`, `d_i` the exact signed distance
//! to `B_i`: this has the same sign and zero set as `f_i` (the solid lies in
//! the box), stays 1-Lipschitz, is bounded below by the distance to the box
//! outside it, and *equals* `f_i` when `f_i` is an exact signed distance.

use std::sync::Arc;

use crate::{Aabb, ScalarField};

mod children;
mod difference;
mod intersection;
mod union;

pub use difference::Difference;
pub use intersection::Intersection;
pub use union::Union;

/// A field chosen at run time, as CSG nodes hold them.
pub type Field = Arc<dyn ScalarField>;

/// Why a CSG node could not be built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum CsgError {
    /// A union or intersection of nothing, or a difference without a first
    /// operand.
    #[error("a {0} needs at least one operand")]
    NoOperands(&'static str),
}

/// Whether `f`, whose surface provably does not meet the box `b` (its
/// piece list there is complete and empty), is positive on `b` (`Some(true)`)
/// or negative (`Some(false)`): it has one sign throughout, its enclosure's
/// or else its value's at the centre (near the surface, just outside the
/// box, the enclosure cannot tell).
fn quiet_sign(f: &dyn ScalarField, b: &Aabb) -> Option<bool> {
    let i = f.interval(b);
    if i.is_positive() {
        return Some(true);
    }
    if i.is_negative() {
        return Some(false);
    }
    let v = f.value(b.center());
    (v != 0.0 && v.is_finite()).then_some(v > 0.0)
}

/// [`ScalarField::meets_surface`] of a minimum (`covering = -1`, a union)
/// or maximum (`covering = 1`, an intersection) of `fields`: its surface
/// lies on theirs, so none meets `b` where no child's does; and where some
/// child's does, a child without surface on `b` whose sign there (it has
/// one) is `covering` hides all the others' (one value query at the
/// centre, which spares splitting the boxes around an operand's surface
/// inside another operand down to `eps`).
fn combined_meets<'a>(fields: impl Iterator<Item = &'a Field>, b: &Aabb, covering: f64) -> Meets {
    let mut unknown = false;
    let mut meeting = Vec::new();
    let mut quiet: Vec<(usize, f64)> = Vec::new();
    let fields: Vec<&Field> = fields.collect();
    for (k, f) in fields.iter().enumerate() {
        match f.surface().and_then(|sf| sf.meets_surface(b)) {
            Some(true) => meeting.push(k),
            Some(false) => quiet.push((k, 0.0)),
            None => unknown = true,
        }
    }
    if meeting.is_empty() {
        return Meets {
            meets: (!unknown).then_some(false),
            sole: None,
            quiet: Vec::new(),
        };
    }
    let p = b.center();
    for (k, v) in &mut quiet {
        *v = fields[*k].value(p);
        if *v * covering > 0.0 {
            return Meets {
                meets: Some(false),
                sole: None,
                quiet: Vec::new(),
            };
        }
    }
    Meets {
        meets: Some(true),
        sole: (!unknown && meeting.len() == 1).then(|| meeting[0]),
        quiet,
    }
}

/// What [`combined_meets`] found: the answer; when it is `Some(true)` and
/// only one field's surface may meet the box (every other could tell), that
/// field; and the others' values at the box's centre. Fields by their
/// position in the iteration.
struct Meets {
    meets: Option<bool>,
    sole: Option<usize>,
    quiet: Vec<(usize, f64)>,
}
