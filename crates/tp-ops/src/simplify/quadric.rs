//! Garland and Heckbert's error quadrics: the sum of squared distances to
//! the planes of a vertex's triangles, weighted by their areas, and the
//! point that minimizes it for a collapsed edge.

use nalgebra::{Matrix3, Vector3};
use tp_field::DVec3;

/// `x^T A x + 2 b.x + c` for symmetric `A`: `[a00 a01 a02 a11 a12 a22]`,
/// `b`, `c`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Quadric {
    a: [f64; 6],
    b: [f64; 3],
    c: f64,
}

impl Quadric {
    /// The squared distance to the plane through `p` with unit normal `n`,
    /// times `weight`.
    pub(super) fn plane(n: DVec3, p: DVec3, weight: f64) -> Quadric {
        let d = -n.dot(p);
        let w = weight;
        Quadric {
            a: [
                w * n.x * n.x,
                w * n.x * n.y,
                w * n.x * n.z,
                w * n.y * n.y,
                w * n.y * n.z,
                w * n.z * n.z,
            ],
            b: [w * n.x * d, w * n.y * d, w * n.z * d],
            c: w * d * d,
        }
    }

    /// The quadric of a triangle's plane, weighted by its area.
    pub(super) fn triangle([p, q, r]: [DVec3; 3]) -> Quadric {
        let n = (q - p).cross(r - p);
        let area2 = n.length();
        if area2 == 0.0 {
            return Quadric::default();
        }
        Quadric::plane(n / area2, p, 0.5 * area2)
    }

    pub(super) fn add(&self, o: &Quadric) -> Quadric {
        Quadric {
            a: std::array::from_fn(|i| self.a[i] + o.a[i]),
            b: std::array::from_fn(|i| self.b[i] + o.b[i]),
            c: self.c + o.c,
        }
    }

    fn matrix(&self) -> Matrix3<f64> {
        let a = &self.a;
        Matrix3::new(a[0], a[1], a[2], a[1], a[3], a[4], a[2], a[4], a[5])
    }

    /// The error at `x` (never negative).
    pub(super) fn error(&self, x: DVec3) -> f64 {
        let a = &self.a;
        let q = a[0] * x.x * x.x
            + a[3] * x.y * x.y
            + a[5] * x.z * x.z
            + 2.0 * (a[1] * x.x * x.y + a[2] * x.x * x.z + a[4] * x.y * x.z);
        let l = 2.0 * (self.b[0] * x.x + self.b[1] * x.y + self.b[2] * x.z);
        (q + l + self.c).max(0.0)
    }

    /// The minimizer nearest to `m` (Lindstrom's rule: directions whose
    /// singular value is below 1e-3 of the largest stay at `m`'s, so a flat
    /// or creased neighbourhood does not send the point far along it).
    pub(super) fn minimizer_near(&self, m: DVec3) -> DVec3 {
        let a = self.matrix();
        let mv = Vector3::new(m.x, m.y, m.z);
        let rhs = -Vector3::new(self.b[0], self.b[1], self.b[2]) - a * mv;
        let svd = a.svd(true, true);
        let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
            return m;
        };
        let top = svd.singular_values.max();
        if !(top > 0.0 && top.is_finite()) {
            return m;
        }
        let ut_r = u.transpose() * rhs;
        let mut y = Vector3::zeros();
        for i in 0..3 {
            let s = svd.singular_values[i];
            if s > 1e-3 * top {
                y[i] = ut_r[i] / s;
            }
        }
        let x = mv + vt.transpose() * y;
        let x = DVec3::new(x[0], x[1], x[2]);
        if x.is_finite() {
            x
        } else {
            m
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_planes_meet_at_their_corner() {
        let corner = DVec3::new(1.0, 2.0, 3.0);
        let q = [DVec3::X, DVec3::Y, DVec3::Z]
            .iter()
            .map(|&n| Quadric::plane(n, corner, 1.0))
            .fold(Quadric::default(), |a, b| a.add(&b));
        let x = q.minimizer_near(DVec3::ZERO);
        assert!(x.distance(corner) < 1e-12, "{x}");
        assert!(q.error(x) < 1e-20);
        assert!((q.error(DVec3::new(1.0, 2.0, 4.0)) - 1.0).abs() < 1e-12);
        // One plane: the point moves onto it, not along it.
        let flat = Quadric::plane(DVec3::Z, corner, 1.0);
        let x = flat.minimizer_near(DVec3::new(5.0, 5.0, 0.0));
        assert!(x.distance(DVec3::new(5.0, 5.0, 3.0)) < 1e-12, "{x}");
    }
}
