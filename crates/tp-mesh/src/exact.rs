//! Small exact-arithmetic predicates (Shewchuk-style expansions), such as
//! the tie-breaking rule of the mesh distance's segment-triangle crossings;
//! the orientation predicates themselves come from `robust`.

use glam::DVec3;

#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    let err = (a - (s - bb)) + (b - bb);
    (s, err)
}

#[inline]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

/// Adds `b` to the nonoverlapping expansion `e` (increasing magnitude).
fn grow(e: &mut Vec<f64>, b: f64) {
    let mut q = b;
    for x in e.iter_mut() {
        let (s, h) = two_sum(q, *x);
        *x = h;
        q = s;
    }
    e.push(q);
}

/// The exact sign of `(x0 - x1)(y0 - y1) - (u0 - u1)(v0 - v1)`, each pair
/// given as `(minuend, subtrahend)`: 1, -1 or 0, with no rounding error.
///
/// ```
/// use tp_mesh::exact::sign_cross_of_diffs;
///
/// // (0.1 - 0) (0.3 - 0) - (0.3 - 0) (0.1 - 0) is exactly zero, whatever
/// // the rounding of the products.
/// assert_eq!(sign_cross_of_diffs((0.1, 0.0), (0.3, 0.0), (0.3, 0.0), (0.1, 0.0)), 0);
/// assert_eq!(sign_cross_of_diffs((1.0, 0.0), (1.0, 0.0), (1e-300, 0.0), (1.0, 0.0)), 1);
/// ```
#[must_use]
pub fn sign_cross_of_diffs(x: (f64, f64), y: (f64, f64), u: (f64, f64), v: (f64, f64)) -> i8 {
    let x = two_sum(x.0, -x.1);
    let y = two_sum(y.0, -y.1);
    let u = two_sum(u.0, -u.1);
    let v = two_sum(v.0, -v.1);
    let mut e: Vec<f64> = Vec::with_capacity(17);
    for (a, b, sign) in [(x, y, 1.0), (u, v, -1.0)] {
        for ai in [a.0, a.1] {
            for bi in [b.0, b.1] {
                let (hi, lo) = two_prod(ai, bi);
                grow(&mut e, sign * lo);
                grow(&mut e, sign * hi);
            }
        }
    }
    match e.iter().rev().find(|&&c| c != 0.0) {
        Some(&c) if c > 0.0 => 1,
        Some(_) => -1,
        None => 0,
    }
}

/// The sides of points with respect to a triangle's plane in plain floating
/// point, with Shewchuk's static error bound for the same expression: the
/// sign of `(q - a) . ((b - a) x (c - a))` where it is certain.
#[derive(Clone, Copy, Debug)]
pub struct QuickPlane {
    a: DVec3,
    n: DVec3,
    /// Componentwise sums of the absolute cross-product terms.
    perm: DVec3,
}

impl QuickPlane {
    /// The plane of the triangle `t`.
    #[inline]
    #[must_use]
    pub fn new(t: &[DVec3; 3]) -> Self {
        let (u, v) = (t[1] - t[0], t[2] - t[0]);
        QuickPlane {
            a: t[0],
            n: u.cross(v),
            perm: DVec3::new(
                (u.y * v.z).abs() + (u.z * v.y).abs(),
                (u.z * v.x).abs() + (u.x * v.z).abs(),
                (u.x * v.y).abs() + (u.y * v.x).abs(),
            ),
        }
    }

    /// `Some(+-1)` when the side of `q` is certain (nonzero), else `None`.
    #[inline]
    #[must_use]
    pub fn side(&self, q: DVec3) -> Option<f64> {
        let d = q - self.a;
        let x = d.dot(self.n);
        // o3derrboundA is (7 + 56 eps) eps < 7.8e-16 of the permanent.
        let bound = 2e-15 * d.abs().dot(self.perm);
        (x.abs() > bound).then(|| x.signum())
    }

    /// Whether all of `qs` are certainly strictly on one side.
    pub(crate) fn one_side(&self, qs: &[DVec3]) -> bool {
        let mut first = None;
        for &q in qs {
            match (self.side(q), first) {
                (None, _) => return false,
                (Some(x), None) => first = Some(x),
                (Some(x), Some(f)) if x != f => return false,
                _ => {}
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_where_floating_point_cancels() {
        // (1 + 2^-52 - 1) * 1 - 0 = 2^-52: tiny but positive.
        let e = f64::EPSILON;
        assert_eq!(
            sign_cross_of_diffs((1.0 + e, 1.0), (1.0, 0.0), (0.0, 0.0), (0.0, 0.0)),
            1
        );
        // (a - b)(c - d) - (a - b)(c - d) = 0 exactly.
        assert_eq!(
            sign_cross_of_diffs((0.1, 0.3), (0.7, 0.2), (0.1, 0.3), (0.7, 0.2)),
            0
        );
        // 3 * 1e-17 vs (1e-8)^2 * 3: products below the rounding of a sum.
        assert_eq!(
            sign_cross_of_diffs((1e-8, 0.0), (1e-8, 0.0), (1e-16, 0.0), (0.5, 0.0)),
            1
        );
        assert_eq!(
            sign_cross_of_diffs((1e-8, 0.0), (1e-8, 0.0), (1e-16, 0.0), (2.0, 0.0)),
            -1
        );
    }
}
