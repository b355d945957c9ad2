//! [`Intersection`]: the maximum over the children.

use glam::DVec3;

use super::{combined_meets, CsgError, Field};
use crate::field::Piece;
use crate::{Aabb, Interval, ScalarField, Surface};

/// `max` over the children: the intersection of their solids.
pub struct Intersection {
    fields: Vec<Field>,
}

impl std::fmt::Debug for Intersection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Intersection")
            .field("children", &self.fields.len())
            .finish()
    }
}

impl Intersection {
    /// The intersection of `children`.
    ///
    /// # Errors
    /// [`CsgError::NoOperands`] for no children.
    pub fn new(children: Vec<Field>) -> Result<Self, CsgError> {
        if children.is_empty() {
            return Err(CsgError::NoOperands("intersection"));
        }
        Ok(Intersection { fields: children })
    }

    fn argmax(&self, p: DVec3) -> (f64, usize) {
        let mut best = (f64::NEG_INFINITY, 0);
        for (i, f) in self.fields.iter().enumerate() {
            let v = f.value(p);
            if v > best.0 {
                best = (v, i);
            }
        }
        best
    }
}

fn max_lipschitz(fields: &[Field]) -> Option<f64> {
    fields
        .iter()
        .try_fold(0.0, |l: f64, f| Some(l.max(f.lipschitz()?)))
}

impl ScalarField for Intersection {
    fn value(&self, p: DVec3) -> f64 {
        self.argmax(p).0
    }
    fn values(&self, points: &[DVec3], out: &mut [f64]) {
        let n = points.len();
        self.fields[0].values(points, out);
        let mut tmp = vec![0.0; n];
        for f in &self.fields[1..] {
            f.values(points, &mut tmp);
            for (o, &t) in out.iter_mut().zip(&tmp) {
                *o = o.max(t);
            }
        }
    }
    fn interval(&self, b: &Aabb) -> Interval {
        let mut it = self.fields.iter().map(|f| f.interval(b));
        let first = it.next().expect("at least one child");
        it.fold(first, Interval::max)
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        self.fields[self.argmax(p).1].gradient(p)
    }
    fn lipschitz(&self) -> Option<f64> {
        max_lipschitz(&self.fields)
    }
    fn bounds(&self) -> Option<Aabb> {
        self.fields
            .iter()
            .filter_map(|f| f.bounds())
            .reduce(|a, b| a.intersection(&b))
    }
    fn surface(&self) -> Option<&dyn Surface> {
        Some(self)
    }
}

impl Surface for Intersection {
    fn pieces(&self, b: &Aabb, out: &mut Vec<Piece>) -> bool {
        // Pieces first (no enclosure needed where no child's surface meets
        // the box); a child without pieces is sign-definite there, and if
        // positive it hides every other child's surface.
        let start = out.len();
        let mut pieceless = Vec::new();
        for f in &self.fields {
            let before = out.len();
            if !f.surface().is_some_and(|sf| sf.pieces(b, out)) {
                out.truncate(start);
                return false;
            }
            if out.len() == before {
                pieceless.push(f);
            }
        }
        if out.len() > start
            && pieceless
                .iter()
                .any(|f| super::quiet_sign(&***f, b) == Some(true))
        {
            out.truncate(start);
        }
        true
    }
    fn meets_surface(&self, b: &Aabb) -> Option<bool> {
        combined_meets(self.fields.iter(), b, 1.0).meets
    }
}
