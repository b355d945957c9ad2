//! [`ScalarField`] for [`MeshSdf`].

use glam::DVec3;

use super::MeshSdf;
use crate::field::Piece;
use crate::{Aabb, Interval, ScalarField, Surface};

/// How many triangles near a box off the planes found so far
/// [`Surface::pieces_in_few_planes`] tests exactly for missing it.
const EXACT_TESTS: u32 = 2;

thread_local! {
    /// The field (by address) and triangle slot of this thread's last point
    /// query: a seed for the next one.
    static LAST_CLOSEST: std::cell::Cell<(usize, usize)> = const { std::cell::Cell::new((0, usize::MAX)) };
}

impl ScalarField for MeshSdf {
    fn value(&self, p: DVec3) -> f64 {
        // Seeded by the closest triangle of this thread's previous query on
        // this field (callers such as the octree query nearby points one
        // after another); the seed only bounds the search, the answer is
        // the same without it.
        let me = std::ptr::from_ref(self) as usize;
        let mut seed = LAST_CLOSEST.with(|c| {
            let (sdf, slot) = c.get();
            (sdf == me && slot < self.tris.len()).then_some(slot)
        });
        let v = self.signed_with(p, f64::INFINITY, None, &mut seed);
        if let Some(slot) = seed {
            LAST_CLOSEST.with(|c| c.set((me, slot)));
        }
        v
    }
    fn interval(&self, b: &Aabb) -> Interval {
        if b.is_empty() {
            return Interval::ENTIRE;
        }
        let c = b.center();
        let r = 0.5 * b.diagonal();
        if !r.is_finite() {
            return Interval::ENTIRE;
        }
        // The value at `c` is computed with rounding errors that grow with `|c|`.
        let slack = self.margin + 1e-14 * (c.abs().max_element() + r);
        Interval::around(self.value(c), r + slack)
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        let (d2, s, q, _) = self
            .closest_within(p, f64::INFINITY)
            .expect("non-empty mesh");
        if d2 == 0.0 {
            return self.face_n[self.ids[s] as usize];
        }
        let v = self.value(p);
        (p - q) / d2.sqrt() * v.signum()
    }
    fn values(&self, points: &[DVec3], out: &mut [f64]) {
        assert!(out.len() >= points.len(), "output slice too short");
        self.values_packets(points, &mut out[..points.len()]);
    }
    fn lipschitz(&self) -> Option<f64> {
        Some(1.0)
    }
    fn is_distance_outside(&self) -> bool {
        true
    }
    fn bounds(&self) -> Option<Aabb> {
        // The vertices' box, exactly: the solid (any winding-number region
        // too) lies in their convex hull, and an intersection of solids
        // that only touch gets a flat box.
        Some(self.bounds)
    }
    fn surface(&self) -> Option<&dyn Surface> {
        Some(self)
    }
}

impl Surface for MeshSdf {
    fn is_distance(&self) -> bool {
        true
    }
    fn sign_is_crossing_parity(&self) -> bool {
        self.solid
    }
    fn crossing_point(&self, a: DVec3, b: DVec3) -> Option<DVec3> {
        // The one triangle the open segment crosses (exact count, as in
        // `count_crossings`), and its plane's intersection with the segment.
        let mut hit = None;
        let single = self.visit_crossed(a, b, |s| hit.replace(s).is_none());
        let t = self.tris[hit.filter(|_| single)?];
        let n = (t[1] - t[0]).cross(t[2] - t[0]);
        let (sa, sb) = (n.dot(a - t[0]), n.dot(b - t[0]));
        let s = sa / (sa - sb);
        (s.is_finite() && (0.0..=1.0).contains(&s)).then(|| a.lerp(b, s))
    }
    fn pieces(&self, b: &Aabb, out: &mut Vec<Piece>) -> bool {
        // No interval test first: a box that meets a triangle meets the
        // surface, so it is never sign-definite, and one that meets none
        // gets none from the BVH anyway.
        out.extend(self.slots_in(b).into_iter().map(|s| self.piece(s)));
        true
    }
    fn pieces_of_octants(
        &self,
        parent: &Aabb,
        octants: &[Aabb; 8],
        out: &mut [Vec<Piece>; 8],
    ) -> [bool; 8] {
        let (slots, masks) = self.octant_slots(parent, octants);
        for (&s, &m) in slots.iter().zip(&masks) {
            for (o, list) in out.iter_mut().enumerate() {
                if m >> o & 1 == 1 {
                    list.push(self.piece(s));
                }
            }
        }
        [true; 8]
    }
    fn pieces_of_octants_masked(
        &self,
        parent: &Aabb,
        octants: &[Aabb; 8],
        out: &mut Vec<Piece>,
        masks: &mut Vec<u8>,
    ) -> [bool; 8] {
        let (slots, m) = self.octant_slots(parent, octants);
        out.extend(slots.iter().map(|&s| self.piece(s)));
        masks.extend(m);
        [true; 8]
    }
    fn pieces_in_few_planes(
        &self,
        b: &Aabb,
        planes: crate::coplanar::FewPlanes,
        out: &mut Vec<Piece>,
    ) -> bool {
        // The triangles whose boxes and planes meet `b` are kept when they
        // lie in the plane of one of at most `planes.max` triangles found
        // so (a superset of the pieces is allowed); one off those planes
        // founds a plane, or past the most or at too mild an angle ends the
        // traversal unless the exact overlap test finds it missing `b` (at
        // most `EXACT_TESTS` times: the test is dear, and on curved parts
        // nearly every such triangle meets the box anyway).
        let bb = b.padded(self.margin);
        let (c, h) = (bb.center(), 0.5 * (bb.max - bb.min));
        let (mut few, mut tests) = (true, 0);
        // The index in `out` of each plane's first triangle.
        let mut firsts: Vec<usize> = Vec::with_capacity(planes.max);
        let mut normals = Vec::with_capacity(planes.max);
        self.visit_leaves(&bb, |s| {
            let [lo, hi] = self.tri_boxes[s];
            if !(lo.cmple(bb.max).all() && hi.cmpge(bb.min).all()) {
                return true;
            }
            let t = &self.tris[s];
            let n = (t[1] - t[0]).cross(t[2] - t[0]);
            // The plane's distance from the centre against the box's reach
            // along its normal, with room for rounding: beyond, the
            // triangle misses the box.
            let (d, r) = (n.dot(c - t[0]).abs(), n.abs().dot(h));
            let scale = c.abs().max(t[0].abs()).max_element();
            if d > r * (1.0 + 1e-9) + 1e-9 * n.length() * scale {
                return true;
            }
            let piece = self.piece(s);
            let on_plane = firsts.iter().any(|&f| {
                crate::coplanar::coincidence(&out[f], &piece)
                    == Some(crate::coplanar::Coincidence::Same)
            });
            if on_plane {
                out.push(piece);
                return true;
            }
            if firsts.len() < planes.max && planes.sharp(&mut normals, t) {
                firsts.push(out.len());
                out.push(piece);
                return true;
            }
            if tests < EXACT_TESTS && !self.slot_meets_exactly(s, &bb) {
                tests += 1;
                return true;
            }
            few = false;
            false
        });
        few && !firsts.is_empty()
    }
    fn meets_surface(&self, b: &Aabb) -> Option<bool> {
        // The test of `slots_in`, stopping at the first triangle.
        let bb = b.padded(self.margin);
        let mut hit = false;
        self.visit_leaves(&bb, |s| {
            hit = self.slot_meets(s, &bb);
            !hit
        });
        Some(hit)
    }
}
