//! The exact surface of a cell whose pieces lie in at most three planes
//! (ADR 0016): a flat face, a crease or a corner of a polyhedron.
//!
//! The planes cut the cell into regions, and the field has one sign on
//! each (its surface lies in the pieces, so in the planes). When the
//! planes pass through one point `c` of the cell (any point of the plane
//! for one plane, a point of the crease line for two, the corner for
//! three), every region is a cone from `c` clipped by the cell: one point
//! of each, a little way from `c`, tells its sign. The surface is where two
//! regions of different sign meet, so it too is a cone from `c` cut off by
//! the cell, and the polygonizer measures its polygon against it exactly
//! (`crate::polygonize`).

use tp_field::{Aabb, DVec3};

/// How far off a plane, as a fraction of the tolerance of lying on one, a
/// point's side of it is trusted: the tolerance is far above the rounding
/// of the planes' equations, and stretches of a segment are at least the
/// tolerance long.
const OFF: f64 = 1.0 / 1024.0;

/// The planes `n . x = d` (unit `n`) of a cell and the sign of each region
/// between them.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Planar {
    planes: [(DVec3, f64); 3],
    k: usize,
    /// Bit `r` set when the region `r` is inside the solid; bit `i` of `r`
    /// set means `n_i . x > d_i` there.
    inside: u8,
}

impl Planar {
    /// The planes of a cell `b` and their regions' signs from `sign`
    /// (negative inside), when they pass through one point of `b` at a
    /// distance above `margin` from its faces and cross there at more than
    /// a sliver: `None` otherwise. One plane's sides are its own.
    pub(crate) fn of_cell(
        planes: &[(DVec3, f64)],
        b: &Aabb,
        margin: f64,
        sign: impl Fn(DVec3) -> f64,
    ) -> Option<Planar> {
        let k = planes.len();
        if k == 1 {
            return Some(Planar {
                planes: [planes[0]; 3],
                k,
                inside: 0b01,
            });
        }
        if !(2..=3).contains(&k) {
            return None;
        }
        let (lo, hi) = (b.min + DVec3::splat(margin), b.max - DVec3::splat(margin));
        let n: Vec<DVec3> = planes.iter().map(|p| p.0).collect();
        // A third row for a crease: the line's direction.
        let third = if k == 3 { n[2] } else { n[0].cross(n[1]) };
        let m = glam::DMat3::from_cols(n[0], n[1], third).transpose();
        if m.determinant().abs() < 1e-6 {
            return None;
        }
        let inv = m.inverse();
        // Columns `a_j` of the inverse: `n_i . a_j` is 1 for `i == j`, else 0.
        let a = [inv.x_axis, inv.y_axis, inv.z_axis];
        let c = if k == 3 {
            let c = inv * DVec3::new(planes[0].1, planes[1].1, planes[2].1);
            (0..3).all(|i| c[i] > lo[i] && c[i] < hi[i]).then_some(c)?
        } else {
            // The crease line's middle within the shrunken cell.
            let p = inv * DVec3::new(planes[0].1, planes[1].1, 0.0);
            let (t0, t1) = clip(p, third, lo, hi)?;
            p + 0.5 * (t0 + t1) * third
        };
        let room = (0..3)
            .map(|i| (c[i] - b.min[i]).min(b.max[i] - c[i]))
            .fold(f64::INFINITY, f64::min);
        let mut inside = 0u8;
        for r in 0..1usize << k {
            let w: DVec3 = (0..k)
                .map(|i| if r >> i & 1 == 1 { a[i] } else { -a[i] })
                .sum();
            // `n_i . x - d_i` is `+-t` at the witness.
            let t = 0.5 * room / w.length();
            if t.is_nan() || t <= margin {
                return None;
            }
            let v = sign(c + t * w);
            if !v.is_finite() || v == 0.0 {
                return None;
            }
            inside |= u8::from(v < 0.0) << r;
        }
        Some(Planar {
            planes: std::array::from_fn(|i| planes[i.min(k - 1)]),
            k,
            inside,
        })
    }

    /// The planes.
    pub(crate) fn planes(&self) -> &[(DVec3, f64)] {
        &self.planes[..self.k]
    }

    /// The region of `x`, `None` within `tol` of a plane.
    pub(crate) fn region(&self, x: DVec3, tol: f64) -> Option<usize> {
        let mut r = 0;
        for (i, &(n, d)) in self.planes().iter().enumerate() {
            let h = n.dot(x) - d;
            if h.abs() <= tol {
                return None;
            }
            r |= usize::from(h > 0.0) << i;
        }
        Some(r)
    }

    /// Whether region `r` is inside.
    pub(crate) fn is_inside(&self, r: usize) -> bool {
        self.inside >> r & 1 == 1
    }

    /// The planes the surface lies on (bit `i`): those across which some
    /// region changes sign.
    pub(crate) fn used(&self) -> u8 {
        let mut used = 0;
        for r in 0..1usize << self.k {
            for i in 0..self.k {
                if self.is_inside(r) != self.is_inside(r ^ 1 << i) {
                    used |= 1 << i;
                }
            }
        }
        used
    }

    /// Whether `x`, on plane `i` and off the others by `tol`, is on the
    /// surface: the regions on its two sides differ.
    fn on_surface(&self, x: DVec3, i: usize, tol: f64) -> bool {
        let mut r = 0;
        for (j, &(n, d)) in self.planes().iter().enumerate() {
            if j == i {
                continue;
            }
            let h = n.dot(x) - d;
            if h.abs() <= tol {
                return false;
            }
            r |= usize::from(h > 0.0) << j;
        }
        self.is_inside(r) != self.is_inside(r | 1 << i)
    }

    /// The parameters in `0..=1` where the segment `a -> b` meets the
    /// planes, sorted, with `0` and `1`; cuts nearer than `tol` (along the
    /// segment) to an end or to each other are one (a plane through an
    /// end, two planes crossing on the segment).
    fn cuts(&self, a: DVec3, b: DVec3, tol: f64) -> Vec<f64> {
        let gap = tol / a.distance(b).max(f64::MIN_POSITIVE);
        let mut ts = Vec::with_capacity(self.k);
        for &(n, d) in self.planes() {
            let (ha, hb) = (n.dot(a) - d, n.dot(b) - d);
            if ha != hb {
                let t = ha / (ha - hb);
                if t > gap && t < 1.0 - gap {
                    ts.push(t);
                }
            }
        }
        ts.sort_by(f64::total_cmp);
        let mut out = vec![0.0];
        for t in ts {
            if t - out[out.len() - 1] > gap {
                out.push(t);
            }
        }
        out.push(1.0);
        out
    }

    /// The `nth` point (from `a`) where the segment `a -> b` crosses the
    /// surface: between the stretches of different sign the planes cut it
    /// into; `None` unless one or two changes, each stretch off the planes
    /// at its middle. Stretches shorter than `tol` are ignored: with no change
    /// between the others, the crossing is the one end within `tol` of a
    /// plane.
    pub(crate) fn crossing(&self, a: DVec3, b: DVec3, nth: usize, tol: f64) -> Option<DVec3> {
        let ts = self.cuts(a, b, tol);
        let mut sides = Vec::with_capacity(ts.len());
        for w in ts.windows(2) {
            let m = a + 0.5 * (w[0] + w[1]) * (b - a);
            sides.push(self.is_inside(self.region(m, OFF * tol)?));
        }
        let changes: Vec<f64> = (1..sides.len())
            .filter(|&i| sides[i] != sides[i - 1])
            .map(|i| ts[i])
            .collect();
        match (changes.len(), nth) {
            (0, _) => {}
            (1, 0) | (2, 0 | 1) => return Some(a + changes[nth] * (b - a)),
            _ => return None,
        }
        // No change along the stretches: a crossing the sub-edge has lies
        // within `tol` of one end, where a plane passes.
        let near = |p: DVec3| {
            self.planes()
                .iter()
                .any(|&(n, d)| (n.dot(p) - d).abs() <= tol)
        };
        match (near(a), near(b)) {
            (true, false) => Some(a),
            (false, true) => Some(b),
            _ => None,
        }
    }

    /// Whether the segment `x -> y` lies on the surface: in one plane the
    /// surface uses (within `tol`), every stretch between the other planes
    /// on it (but stretches shorter than `tol`).
    pub(crate) fn segment_on_surface(&self, x: DVec3, y: DVec3, tol: f64) -> bool {
        let used = self.used();
        (0..self.k).any(|i| {
            let (n, d) = self.planes[i];
            used >> i & 1 == 1
                && (n.dot(x) - d).abs() <= tol
                && (n.dot(y) - d).abs() <= tol
                && self
                    .cuts(x, y, tol)
                    .windows(2)
                    .all(|w| self.on_surface(x + 0.5 * (w[0] + w[1]) * (y - x), i, OFF * tol))
        })
    }

    /// The point where the surface turns from the plane of `x` to the
    /// plane of `y` on the cell face `x[axis] = at`: where those two planes
    /// and the face meet. `None` unless `x` and `y` lie on two different
    /// planes (within `tol`).
    pub(crate) fn bend(&self, x: DVec3, y: DVec3, axis: usize, at: f64, tol: f64) -> Option<DVec3> {
        let on = |p: DVec3| {
            (0..self.k).find(|&i| (self.planes[i].0.dot(p) - self.planes[i].1).abs() <= tol)
        };
        let (i, j) = (on(x)?, on(y)?);
        if i == j {
            return None;
        }
        let (pi, pj) = (self.planes[i], self.planes[j]);
        let m = glam::DMat3::from_cols(pi.0, pj.0, DVec3::AXES[axis]).transpose();
        if m.determinant().abs() < 1e-9 {
            return None;
        }
        Some(m.inverse() * DVec3::new(pi.1, pj.1, at))
    }

    /// The point nearest `v` where every plane the surface uses meets
    /// (the plane itself, the crease line or the corner): the surface is a
    /// cone from it.
    pub(crate) fn apex(&self, v: DVec3) -> Option<DVec3> {
        let used = self.used();
        let on: Vec<(DVec3, f64)> = (0..self.k)
            .filter(|i| used >> i & 1 == 1)
            .map(|i| self.planes[i])
            .collect();
        match on.as_slice() {
            [(n, d)] => Some(v - (n.dot(v) - d) * *n),
            [p, q] => {
                let u = p.0.cross(q.0);
                let m = glam::DMat3::from_cols(p.0, q.0, u).transpose();
                (m.determinant().abs() > 1e-9).then(|| m.inverse() * DVec3::new(p.1, q.1, u.dot(v)))
            }
            [p, q, r] => {
                let m = glam::DMat3::from_cols(p.0, q.0, r.0).transpose();
                (m.determinant().abs() > 1e-9).then(|| m.inverse() * DVec3::new(p.1, q.1, r.1))
            }
            _ => None,
        }
    }
}

/// The parameter range of the line `p + t u` inside the box `lo..hi`,
/// `None` if it misses it.
fn clip(p: DVec3, u: DVec3, lo: DVec3, hi: DVec3) -> Option<(f64, f64)> {
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    for i in 0..3 {
        if u[i] == 0.0 {
            if p[i] <= lo[i] || p[i] >= hi[i] {
                return None;
            }
            continue;
        }
        let (a, b) = ((lo[i] - p[i]) / u[i], (hi[i] - p[i]) / u[i]);
        t0 = t0.max(a.min(b));
        t1 = t1.min(a.max(b));
    }
    (t0 < t1).then_some((t0, t1))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The box `[0, 1]^3` minus the octant `x > 0.5, y > 0.5` (a concave
    /// crease along `x = y = 0.5`), by its two planes.
    fn notch() -> (Planar, Aabb) {
        let b = Aabb::new(DVec3::ZERO, DVec3::ONE);
        let planes = [(-DVec3::X, -0.5), (-DVec3::Y, -0.5)];
        // Inside: x < 0.5 or y < 0.5, i.e. outside the notch.
        let sign = |p: DVec3| if p.x > 0.5 && p.y > 0.5 { 1.0 } else { -1.0 };
        (Planar::of_cell(&planes, &b, 1e-9, sign).unwrap(), b)
    }

    #[test]
    fn a_crease_is_found_with_its_regions() {
        let (p, _) = notch();
        assert_eq!(p.used(), 0b11);
        // Region 0: -x + 0.5 < 0 and -y + 0.5 < 0, the notch: outside.
        assert!(!p.is_inside(0));
        assert!(p.is_inside(1) && p.is_inside(2) && p.is_inside(3));
        // The crease line nearest a point.
        let c = p.apex(DVec3::new(0.4, 0.7, 0.3)).unwrap();
        assert!((c - DVec3::new(0.5, 0.5, 0.3)).length() < 1e-12);
        // Two parallel planes have no crease.
        let b = Aabb::new(DVec3::ZERO, DVec3::ONE);
        let slab = [(DVec3::X, 0.6), (-DVec3::X, -0.4)];
        assert!(Planar::of_cell(&slab, &b, 1e-9, |_| 1.0).is_none());
        // A crease line outside the cell gives nothing either.
        let far = [(-DVec3::X, -1.5), (-DVec3::Y, -0.5)];
        assert!(Planar::of_cell(&far, &b, 1e-9, |_| 1.0).is_none());
    }

    #[test]
    fn crossings_and_segments_follow_the_surface() {
        let (p, _) = notch();
        let tol = 1e-9;
        // The edge y = 1, z = 0 from x = 0 to 1 crosses at x = 0.5.
        let x = p
            .crossing(DVec3::new(0.0, 1.0, 0.0), DVec3::new(1.0, 1.0, 0.0), 0, tol)
            .unwrap();
        assert!((x - DVec3::new(0.5, 1.0, 0.0)).length() < 1e-12);
        // y = 0: both ends inside, through the plane x = 0.5 where no
        // surface is.
        assert!(p
            .crossing(DVec3::new(0.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0), 0, tol)
            .is_none());
        // The edge x = 0.55, z = 0 from y = 0.45 up to 0.6 (but for its
        // stretch in the notch) leaves the solid at y = 0.5 and comes back
        // at... nowhere: once. Across the notch's corner from (0.45, 0.55)
        // to (0.6, 0.55): out at x = 0.5.
        let (lo, hi) = (DVec3::new(0.45, 0.55, 0.0), DVec3::new(0.6, 0.55, 0.0));
        let x = p.crossing(lo, hi, 0, tol).unwrap();
        assert!((x.x - 0.5).abs() < 1e-12);
        assert!(p.crossing(lo, hi, 1, tol).is_none());
        // On the face z = 0, the surface runs from (0.5, 1) to the crease
        // at (0.5, 0.5) and on to (1, 0.5), not straight across.
        let (a, c, e) = (
            DVec3::new(0.5, 1.0, 0.0),
            DVec3::new(0.5, 0.5, 0.0),
            DVec3::new(1.0, 0.5, 0.0),
        );
        assert!(p.segment_on_surface(a, c, tol));
        assert!(p.segment_on_surface(c, e, tol));
        assert!(!p.segment_on_surface(a, e, tol));
        // Past the crease, the plane x = 0.5 holds no surface.
        assert!(!p.segment_on_surface(a, DVec3::new(0.5, 0.0, 0.0), tol));
        let bend = p.bend(a, e, 2, 0.0, tol).unwrap();
        assert!((bend - c).length() < 1e-12);
    }
}
