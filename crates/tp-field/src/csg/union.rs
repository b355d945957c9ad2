//! [`Union`]: the minimum over the children, pruned by their boxes.

use glam::DVec3;

use super::children::Children;
use super::{combined_meets, CsgError, Field};
use crate::field::Piece;
use crate::{Aabb, Interval, ScalarField, Surface};

/// `min` over the children: the union of their solids.
pub struct Union {
    children: Children,
    /// For each child, the union of it alone (made when first needed): the
    /// child clamped by its bounds as this union clamps it, which is this
    /// union where the child alone decides it and the clamp may act.
    solo: Vec<std::sync::OnceLock<Union>>,
}

impl std::fmt::Debug for Union {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Union")
            .field("children", &self.children.fields.len())
            .field("bvh", &self.children.has_tree())
            .finish()
    }
}

impl Union {
    /// The union of `children`.
    ///
    /// # Errors
    /// [`CsgError::NoOperands`] for no children.
    pub fn new(children: Vec<Field>) -> Result<Self, CsgError> {
        if children.is_empty() {
            return Err(CsgError::NoOperands("union"));
        }
        let n = children.len();
        Ok(Union {
            children: Children::new(children),
            solo: (0..n).map(|_| std::sync::OnceLock::new()).collect(),
        })
    }

    /// Number of children.
    #[must_use]
    pub fn len(&self) -> usize {
        self.children.fields.len()
    }

    /// Always false: a union has at least one child.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Whether evaluation goes through the bounding-volume hierarchy.
    #[must_use]
    pub fn uses_bvh(&self) -> bool {
        self.children.has_tree()
    }
}

/// Children up to which CSG nodes evaluate batches child by child (each
/// child's own batch evaluation, coherent for meshes) instead of point by
/// point with the bounding-box pruning of [`Union::value`].
const BATCH_CHILDREN: usize = 4;

impl ScalarField for Union {
    fn value(&self, p: DVec3) -> f64 {
        self.children.min_at(p).0
    }
    fn values(&self, points: &[DVec3], out: &mut [f64]) {
        let c = &self.children;
        if c.fields.len() > BATCH_CHILDREN {
            for (o, &p) in out.iter_mut().zip(points) {
                *o = self.value(p);
            }
            return;
        }
        // The minimum over all children equals the pruned one of `value`
        // (a child is pruned only where it cannot be below the minimum).
        let n = points.len();
        if self.values_anchored(points, out) {
            return;
        }
        out[..n].fill(f64::INFINITY);
        let mut tmp = vec![0.0; n];
        for i in 0..c.fields.len() {
            c.fields[i].values(points, &mut tmp);
            if let Some(bx) = &c.boxes[i] {
                for (t, &p) in tmp.iter_mut().zip(points) {
                    *t = t.max(bx.value(p));
                }
            }
            for (o, &t) in out.iter_mut().zip(&tmp) {
                *o = o.min(t);
            }
        }
    }
    fn interval(&self, b: &Aabb) -> Interval {
        self.children.min_interval(b)
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        match self.children.min_at(p).1 {
            Some(i) => {
                let c = &self.children;
                match &c.boxes[i] {
                    Some(bx) if bx.value(p) > c.fields[i].value(p) => {
                        crate::num::gradient_of(|x, y, z| bx.cuboid.eval(x, y, z), p - bx.center)
                    }
                    _ => c.fields[i].gradient(p),
                }
            }
            None => DVec3::ZERO,
        }
    }
    fn lipschitz(&self) -> Option<f64> {
        self.children.lipschitz()
    }
    fn is_distance_outside(&self) -> bool {
        // The minimum of fields each at least the distance to its solid is
        // at least the distance to their union.
        self.children.fields.iter().all(|f| f.is_distance_outside())
    }
    fn bounds(&self) -> Option<Aabb> {
        self.children.bounds()
    }
    fn surface(&self) -> Option<&dyn Surface> {
        Some(self)
    }
}

impl Surface for Union {
    /// A union of one child (an operand alone, as a restriction of a
    /// larger union is) has its sign: the clamp by the child's padded
    /// bounds is positive only outside them, where the child is too.
    fn sign_is_crossing_parity(&self) -> bool {
        self.children.fields.len() == 1
            && self.children.fields[0]
                .surface()
                .is_some_and(|sf| sf.sign_is_crossing_parity())
    }
    fn pieces(&self, b: &Aabb, out: &mut Vec<Piece>) -> bool {
        self.pieces_and_sign(b, out, false).0
    }
    fn pieces_of_octants(
        &self,
        parent: &Aabb,
        octants: &[Aabb; 8],
        out: &mut [Vec<Piece>; 8],
    ) -> [bool; 8] {
        // `pieces` for each octant, with each child asked once for all
        // eight (a mesh child answers from one traversal): the children
        // whose bounds meet an octant, in index order, each one's pieces.
        let c = &self.children;
        let near: [Vec<usize>; 8] = std::array::from_fn(|o| c.meeting(&octants[o]));
        let start: [usize; 8] = std::array::from_fn(|o| out[o].len());
        let mut ok = [true; 8];
        let mut mine: [Vec<Piece>; 8] = Default::default();
        for i in c.meeting(parent) {
            let wanted: [bool; 8] =
                std::array::from_fn(|o| ok[o] && near[o].binary_search(&i).is_ok());
            if !wanted.contains(&true) {
                continue;
            }
            for m in &mut mine {
                m.clear();
            }
            let got = c.fields[i].surface().map_or([false; 8], |sf| {
                sf.pieces_of_octants(parent, octants, &mut mine)
            });
            for o in 0..8 {
                if !wanted[o] {
                    continue;
                }
                if got[o] {
                    out[o].append(&mut mine[o]);
                } else {
                    out[o].truncate(start[o]);
                    ok[o] = false;
                }
            }
        }
        ok
    }
    fn meets_surface(&self, b: &Aabb) -> Option<bool> {
        // Children whose bounds miss `b` are positive there: they neither
        // meet nor hide anything.
        let c = &self.children;
        combined_meets(c.meeting(b).into_iter().map(|i| &c.fields[i]), b, -1.0).meets
    }
    fn meets_surface_restricted(&self, b: &Aabb) -> (Option<bool>, Option<&dyn ScalarField>) {
        let c = &self.children;
        let near = c.meeting(b);
        let m = combined_meets(near.iter().map(|&i| &c.fields[i]), b, -1.0);
        let sole = match (m.meets, m.sole) {
            (Some(true), Some(k)) => {
                let quiet: Vec<(usize, f64)> = m.quiet.iter().map(|&(q, v)| (near[q], v)).collect();
                self.sole_child(b, near[k], &quiet)
            }
            _ => None,
        };
        (m.meets, sole)
    }
}

impl Union {
    /// Child `i` (the only one whose surface may meet `b`), when it alone
    /// is the union on `b`: every other child is above it across `b`
    /// (Lipschitz bounds from the values at the centre, `quiet` holding
    /// those already known, by child index; children whose bounds stay
    /// farther from `b` than child `i`'s upper bound are above it by their
    /// box clamp) and child `i`'s own box clamp is below it, so the minimum
    /// of the clamped children is child `i`'s value itself.
    fn sole_child(&self, b: &Aabb, i: usize, quiet: &[(usize, f64)]) -> Option<&dyn ScalarField> {
        let c = &self.children;
        let lipschitz = |f: &Field| f.lipschitz().filter(|l| l.is_finite() && *l >= 0.0);
        let p = b.center();
        let r = 0.5 * b.diagonal();
        // Bounds widened well beyond the rounding of the distances and
        // values (relative to the coordinates' and the box's size).
        let slack = 1e-9 * (b.min.abs().max(b.max.abs()).max_element() + r);
        let reach = |l: f64| l * r * (1.0 + 1e-9) + slack;
        let li = lipschitz(&c.fields[i])?;
        let v = c.fields[i].value(p);
        let (lo, hi) = (v - reach(li), v + reach(li));
        if !(lo.is_finite() && hi.is_finite()) {
            return None;
        }
        // Child i as this union clamps it: the child itself where its box
        // clamp stays below it, else the union of it alone (the same clamp).
        let clamped = match &c.boxes[i] {
            Some(bx) if bx.value(p).is_nan() || bx.value(p) + reach(1.0) >= lo => {
                if c.fields.len() == 1 {
                    return None;
                }
                let solo = self.solo[i].get_or_init(|| Union {
                    children: Children::new(vec![c.fields[i].clone()]),
                    solo: vec![std::sync::OnceLock::new()],
                });
                (solo as &dyn ScalarField, hi.max(bx.value(p) + reach(1.0)))
            }
            _ => (&*c.fields[i] as &dyn ScalarField, hi),
        };
        let (field, hi) = clamped;
        for j in c.meeting(&b.padded(hi.max(0.0) + slack)) {
            if j == i {
                continue;
            }
            let vj = match quiet.iter().find(|q| q.0 == j) {
                Some(&(_, vj)) => vj,
                None => c.fields[j].value(p),
            };
            let by_value = vj - reach(lipschitz(&c.fields[j])?);
            let by_box = c.boxes[j]
                .as_ref()
                .map_or(f64::NEG_INFINITY, |bx| bx.value(p) - reach(1.0));
            // (NaN bounds never rule a child out.)
            let lower = by_value.max(by_box);
            if lower.is_nan() || lower <= hi {
                return None;
            }
        }
        Some(field)
    }

    /// [`ScalarField::values`] for a batch of nearby points (an octree's
    /// corners in Morton order) of children with Lipschitz bounds: every
    /// child is evaluated at every eighth point (an anchor), which bounds
    /// it at the seven points after; a child is then evaluated only where
    /// those bounds do not rule it out of the minimum (its lower bound
    /// above another child's upper bound). The minimum is exactly the one
    /// over all children: a skipped child is above the child with the
    /// smallest upper bound, which is never skipped. Near one operand's
    /// surface and away from the other's, about one evaluation per point
    /// instead of two. `false` (nothing written) when it does not apply.
    fn values_anchored(&self, points: &[DVec3], out: &mut [f64]) -> bool {
        const STRIDE: usize = 8;
        let c = &self.children;
        let (n, k) = (points.len(), c.fields.len());
        if k < 2 || n < 2 * STRIDE {
            return false;
        }
        let Some(lips) = c
            .fields
            .iter()
            .map(|f| f.lipschitz().filter(|l| l.is_finite() && *l >= 0.0))
            .collect::<Option<Vec<f64>>>()
        else {
            return false;
        };
        let anchors: Vec<DVec3> = points.iter().step_by(STRIDE).copied().collect();
        let at: Vec<Vec<f64>> = c
            .fields
            .iter()
            .map(|f| {
                let mut v = vec![0.0; anchors.len()];
                f.values(&anchors, &mut v);
                v
            })
            .collect();
        // Each point's distance to its anchor and each child's box clamp,
        // computed once.
        let dist: Vec<f64> = (0..n)
            .map(|j| points[j].distance(anchors[j / STRIDE]))
            .collect();
        let boxed: Vec<Option<Vec<f64>>> = c
            .boxes
            .iter()
            .map(|b| {
                b.as_ref()
                    .map(|bx| points.iter().map(|&p| bx.value(p)).collect())
            })
            .collect();
        let clamp = |i: usize, j: usize, v: f64| match &boxed[i] {
            Some(bv) => v.max(bv[j]),
            None => v,
        };
        // Bounds of child i at point j (its box clamp included), widened
        // well beyond the rounding of the distances and values.
        let bounds = |i: usize, j: usize| {
            let v = at[i][j / STRIDE];
            let r = lips[i] * dist[j] * (1.0 + 1e-9) + 1e-9 * (v.abs() + 1e-300);
            if !(v.is_finite() && r.is_finite()) {
                return (f64::NEG_INFINITY, f64::INFINITY);
            }
            (clamp(i, j, v - r), clamp(i, j, v + r))
        };
        let (lower, upper): (Vec<Vec<f64>>, Vec<f64>) = {
            let mut upper = vec![f64::INFINITY; n];
            let lower = (0..k)
                .map(|i| {
                    (0..n)
                        .map(|j| {
                            let (lo, hi) = bounds(i, j);
                            upper[j] = upper[j].min(hi);
                            lo
                        })
                        .collect()
                })
                .collect();
            (lower, upper)
        };
        out[..n].fill(f64::INFINITY);
        let mut wanted = Vec::with_capacity(n);
        let mut pts = Vec::with_capacity(n);
        let mut vals = Vec::with_capacity(n);
        for (i, at_i) in at.iter().enumerate() {
            wanted.clear();
            wanted.extend((0..n).filter(|&j| {
                if j % STRIDE == 0 {
                    return false;
                }
                // NaN bounds never rule a child out.
                let ruled_out = lower[i][j] > upper[j];
                !ruled_out
            }));
            pts.clear();
            pts.extend(wanted.iter().map(|&j| points[j]));
            vals.clear();
            vals.resize(pts.len(), 0.0);
            c.fields[i].values(&pts, &mut vals);
            for (&j, &v) in wanted.iter().zip(&vals) {
                out[j] = out[j].min(clamp(i, j, v));
            }
            for (a, &v) in at_i.iter().enumerate() {
                let j = a * STRIDE;
                out[j] = out[j].min(clamp(i, j, v));
            }
        }
        true
    }

    /// [`ScalarField::pieces`], and with `need_sign` (for [`Difference`])
    /// whether the union is certainly negative on `b` (then nothing is
    /// added). Pieces are asked first: a box that no child's surface meets
    /// needs no enclosure at all (the common case far from the surface);
    /// otherwise a child without pieces there is sign-definite, and if
    /// negative it hides every other child's surface.
    pub(super) fn pieces_and_sign(
        &self,
        b: &Aabb,
        out: &mut Vec<Piece>,
        need_sign: bool,
    ) -> (bool, bool) {
        let c = &self.children;
        let near = c.meeting(b);
        let start = out.len();
        let mut pieceless = Vec::new();
        for &i in &near {
            let before = out.len();
            if !c.fields[i].surface().is_some_and(|sf| sf.pieces(b, out)) {
                out.truncate(start);
                return (false, false);
            }
            if out.len() == before {
                pieceless.push(i);
            }
        }
        // Without `need_sign` the pieces are returned as they are: a child
        // without pieces may hide the others' surface (if negative on `b`),
        // but deciding that costs an enclosure of that child, for a mesh a
        // distance query from deep inside or far outside it, which costs
        // more than the hidden pieces do (the criteria filter crossings by
        // the union's own sign).
        if !need_sign {
            return (true, false);
        }
        if pieceless
            .iter()
            .any(|&i| c.child_interval(i, b).is_negative())
        {
            out.truncate(start);
            return (true, true);
        }
        (true, false)
    }
}
