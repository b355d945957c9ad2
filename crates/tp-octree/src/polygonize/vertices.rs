//! The positions of the mesh vertices: exact for a single triangle
//! crossing, else roots refined on the field, and the chords' middle
//! vertices.

use tp_field::{DVec3, ScalarField};

use crate::criteria::{segment_crossings, EdgeMark};
use crate::octree::lattice::{EdgeKey, VertexKind};

use super::{Key, Leaves};

impl Leaves<'_> {
    /// The position of the vertex `key`, placed with `field` (the whole
    /// field on a leaf that has it).
    fn position(&self, field: &dyn ScalarField, key: Key) -> DVec3 {
        let mark = match key.kind() {
            VertexKind::Crossing(_) => self.tree.hints().mark_at(key.edge()),
            VertexKind::Middle { .. } => None,
        };
        self.position_at(field, key, mark)
    }

    /// [`Leaves::position`], given what E recorded of the key's edge.
    pub(super) fn position_at(
        &self,
        field: &dyn ScalarField,
        key: Key,
        mark: Option<EdgeMark>,
    ) -> DVec3 {
        let edge = key.edge();
        let kind = match key.kind() {
            VertexKind::Middle { normal, upper } => return self.middle(field, edge, normal, upper),
            VertexKind::Crossing(j) => j,
        };
        let (lo, hi) = (edge.lo(), edge.hi());
        let (pa, pb) = (self.tree.point(lo), self.tree.point(hi));
        if let (Some(EdgeMark::Crossing(t)), 0) = (mark, kind) {
            return pa.lerp(pb, t);
        }
        // Root refinement starts from the ends' values: a corner whose
        // sign was derived from crossings has only its sign, and gets the
        // field's magnitude there.
        let valued = |v: f64, p: DVec3| {
            if v.abs() != crate::criteria::SIGN_ONLY {
                return v;
            }
            let f = field.value(p).abs();
            if f.is_finite() {
                v.signum() * f.max(crate::criteria::SIGN_ONLY)
            } else {
                v
            }
        };
        let (fa, fb) = (valued(self.value(lo), pa), valued(self.value(hi), pb));
        if (fa < 0.0) != (fb < 0.0) {
            if let Some(p) = field.surface().and_then(|sf| sf.crossing_point(pa, pb)) {
                return p;
            }
            if let Some(p) = single_triangle_crossing(field, pa, pb) {
                return p;
            }
            return refine_root(field, pa, pb, fa, fb);
        }
        // Two crossings: one on each side of the witness between them (as
        // E found it, or found again).
        let neg = fa < 0.0;
        let split = match mark {
            Some(EdgeMark::Split(t)) => Some(t),
            _ => segment_crossings(field, pa, pb, neg, neg)
                .filter(|x| x.count == 2)
                .map(|x| x.split),
        };
        if let Some(split) = split {
            let w = pa.lerp(pb, split);
            let fw = field.value(w);
            return if kind == 0 {
                refine_root(field, pa, w, fa, fw)
            } else {
                refine_root(field, w, pb, fw, fb)
            };
        }
        pa.lerp(pb, (1.0 + f64::from(kind)) / 3.0)
    }

    /// The middle vertex of the chord joining the two crossings of the
    /// square side `edge` on the square with normal `normal` on the
    /// `upper` side of it: between the crossings, a quarter of their
    /// distance into the square.
    fn middle(&self, field: &dyn ScalarField, edge: EdgeKey, normal: usize, upper: bool) -> DVec3 {
        let (lo, axis) = (edge.lo(), edge.axis());
        let mut ends = Vec::with_capacity(2);
        self.side_crossings(lo, axis, edge.log(), 2, &mut ends);
        let p: Vec<DVec3> = ends.iter().map(|&k| self.position(field, k)).collect();
        let (a, b) = match p.as_slice() {
            [a, b] => (*a, *b),
            _ => (self.tree.point(lo), self.tree.point(edge.hi())),
        };
        let w = 3 - normal - axis;
        let mut d = DVec3::ZERO;
        d[w] = if upper { 1.0 } else { -1.0 };
        0.5 * (a + b) + 0.25 * a.distance(b) * d
    }
}

/// The exact crossing point when the only surface pieces near the segment
/// are triangles and exactly one of them crosses it (the usual case for a
/// mesh's distance field): cheaper and more accurate than refining on the
/// field. `None` otherwise.
fn single_triangle_crossing(field: &dyn ScalarField, pa: DVec3, pb: DVec3) -> Option<DVec3> {
    let mut pieces = Vec::new();
    let b = tp_field::Aabb::new(pa, pb);
    if !field.surface().is_some_and(|sf| sf.pieces(&b, &mut pieces)) {
        return None;
    }
    let mut hit = None;
    for piece in &pieces {
        let tp_field::PieceSurface::Triangle(t) = &piece.surface else {
            return None;
        };
        match piece.count_crossings(pa, pb) {
            tp_field::RootCount::Exact(0) => {}
            tp_field::RootCount::Exact(1) if hit.is_none() => hit = Some((piece, *t)),
            _ => return None,
        }
    }
    let (piece, t) = hit?;
    let m = &piece.to_local;
    let (la, lb) = (m.transform_point3(pa), m.transform_point3(pb));
    let n = (t[1] - t[0]).cross(t[2] - t[0]);
    let (sa, sb) = (n.dot(la - t[0]), n.dot(lb - t[0]));
    let s = sa / (sa - sb);
    (s.is_finite() && (0.0..=1.0).contains(&s)).then(|| pa.lerp(pb, s))
}

/// A point of the segment where the field changes sign ([`tp_mc::refine_root`],
/// Illinois regula falsi, to `1e-10` of the edge), or the midpoint if the
/// end values do not differ in sign.
pub(crate) fn refine_root(
    field: &dyn ScalarField,
    pa: DVec3,
    pb: DVec3,
    fa: f64,
    fb: f64,
) -> DVec3 {
    if (fa < 0.0) == (fb < 0.0) || !fa.is_finite() || !fb.is_finite() {
        return pa.lerp(pb, 0.5);
    }
    let t = tp_mc::refine_root(|t| field.value(pa.lerp(pb, t)), fa, fb, 1e-10, 48);
    pa.lerp(pb, t.clamp(0.0, 1.0))
}
