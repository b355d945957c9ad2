//! [`Difference`]: the first operand minus the union of the others.

use std::sync::Arc;

use glam::DVec3;

use super::{CsgError, Field, Union};
use crate::field::Piece;
use crate::{Aabb, Interval, ScalarField, Surface};

/// `max(first, -min(rest))`: `first` minus the union of the others.
pub struct Difference {
    first: Field,
    minus: Union,
}

impl std::fmt::Debug for Difference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Difference")
            .field("minus", &self.minus)
            .finish()
    }
}

impl Difference {
    /// `first` minus every field of `minus` (a difference with nothing to
    /// subtract is `first` itself).
    ///
    /// # Errors
    /// Never today; kept fallible like the other CSG constructors.
    pub fn new(first: Field, minus: Vec<Field>) -> Result<Self, CsgError> {
        let minus = if minus.is_empty() {
            // max(f, -inf-like): subtract an empty solid.
            Union::new(vec![Arc::new(Nothing) as Field])?
        } else {
            Union::new(minus)?
        };
        Ok(Difference { first, minus })
    }
}

/// The empty solid: `+inf` everywhere.
#[derive(Clone, Copy, Debug)]
struct Nothing;

impl ScalarField for Nothing {
    fn value(&self, _: DVec3) -> f64 {
        f64::INFINITY
    }
    fn interval(&self, _: &Aabb) -> Interval {
        Interval::new(f64::INFINITY, f64::INFINITY)
    }
    fn gradient(&self, _: DVec3) -> DVec3 {
        DVec3::ZERO
    }
    fn lipschitz(&self) -> Option<f64> {
        Some(0.0)
    }
    fn bounds(&self) -> Option<Aabb> {
        Some(Aabb::EMPTY)
    }
    fn surface(&self) -> Option<&dyn Surface> {
        Some(self)
    }
}

impl Surface for Nothing {
    fn pieces(&self, _: &Aabb, _: &mut Vec<Piece>) -> bool {
        true
    }
    fn meets_surface(&self, _: &Aabb) -> Option<bool> {
        Some(false)
    }
}

impl ScalarField for Difference {
    fn value(&self, p: DVec3) -> f64 {
        self.first.value(p).max(-self.minus.value(p))
    }
    fn values(&self, points: &[DVec3], out: &mut [f64]) {
        let n = points.len();
        self.first.values(points, out);
        let mut tmp = vec![0.0; n];
        self.minus.values(points, &mut tmp);
        for (o, &t) in out.iter_mut().zip(&tmp) {
            *o = o.max(-t);
        }
    }
    fn interval(&self, b: &Aabb) -> Interval {
        self.first.interval(b).max(-self.minus.interval(b))
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        if self.first.value(p) >= -self.minus.value(p) {
            self.first.gradient(p)
        } else {
            -self.minus.gradient(p)
        }
    }
    fn lipschitz(&self) -> Option<f64> {
        Some(self.first.lipschitz()?.max(self.minus.lipschitz()?))
    }
    fn bounds(&self) -> Option<Aabb> {
        self.first.bounds()
    }
    fn surface(&self) -> Option<&dyn Surface> {
        Some(self)
    }
}

impl Surface for Difference {
    fn pieces(&self, b: &Aabb, out: &mut Vec<Piece>) -> bool {
        // max(first, -minus): no surface where first is positive or minus
        // negative (the result is positive), nor where first is negative
        // and minus positive (negative). Pieces first; enclosures only for
        // operands that have none on the box and whose sign then matters.
        let start = out.len();
        if !self.first.surface().is_some_and(|sf| sf.pieces(b, out)) {
            out.truncate(start);
            return false;
        }
        let first_has = out.len() > start;
        let mut minus = Vec::new();
        let (ok, minus_negative) = self.minus.pieces_and_sign(b, &mut minus, first_has);
        if !ok {
            out.truncate(start);
            return false;
        }
        if minus_negative {
            out.truncate(start);
            return true;
        }
        if !first_has && (minus.is_empty() || super::quiet_sign(&*self.first, b) == Some(true)) {
            return true;
        }
        for mut piece in minus {
            piece.flipped = !piece.flipped;
            out.push(piece);
        }
        true
    }
    fn meets_surface(&self, b: &Aabb) -> Option<bool> {
        // `max(first, -minus)`: the surface lies on the operands'; an
        // operand without surface on `b` has one sign there, and `first`
        // positive or `minus` negative makes the result positive.
        let first = self.first.surface()?.meets_surface(b)?;
        let Some(minus) = self.minus.meets_surface(b) else {
            return first.then_some(true);
        };
        if !first && !minus {
            return Some(false);
        }
        let p = b.center();
        let hidden = (!first && self.first.value(p) > 0.0) || (!minus && self.minus.value(p) < 0.0);
        Some(!hidden)
    }
}
