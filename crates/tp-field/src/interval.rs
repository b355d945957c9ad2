//! Conservative interval arithmetic.
//!
//! Every operation returns an interval that encloses every real result of
//! the operation on points of its inputs, *including* the effect of
//! floating-point rounding: each computed endpoint is widened outward by one
//! ulp (`next_down`/`next_up`), which covers the half-ulp error of a
//! correctly rounded `+ - * / sqrt`. Exact operations (negation, `abs`,
//! `min`, `max`, and sums and differences whose two-sum residual is zero)
//! are not widened.
//!
//! # NaN policy
//! An `Interval` never holds a NaN endpoint. Wherever a NaN would arise (a
//! NaN input, `inf - inf`, `0 * inf`, a division by an interval containing
//! zero), the result is [`Interval::ENTIRE`], `[-inf, +inf]`: enclosure is
//! never given up, only precision. The square root of an interval that is
//! partly negative is taken on its non-negative part; of an entirely
//! negative interval, it is `ENTIRE` (no real result exists; callers treat
//! that as "unknown", never as "empty").

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A closed interval `[lo, hi]` of reals, `lo <= hi`, possibly unbounded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    lo: f64,
    hi: f64,
}

#[inline]
fn down(x: f64) -> f64 {
    // An overflowed result (+inf) may stand for a finite real above
    // f64::MAX, so its lower bound is f64::MAX. next_down does exactly that,
    // and keeps -inf and NaN as they are.
    x.next_down()
}

#[inline]
fn up(x: f64) -> f64 {
    x.next_up()
}

/// Whether the float sum `s = a + b` is the exact sum: its two-sum
/// residual is zero (and nothing overflowed).
#[inline]
fn sum_is_exact(a: f64, b: f64, s: f64) -> bool {
    let bb = s - a;
    s.is_finite() && (a - (s - bb)) + (b - bb) == 0.0
}

/// `a + b` rounded down: the float sum itself when it is exact (a plane
/// through a lattice point stays exactly zero there), else one ulp below.
#[inline]
fn sum_down(a: f64, b: f64) -> f64 {
    let s = a + b;
    if sum_is_exact(a, b, s) {
        s
    } else {
        down(s)
    }
}

/// `a + b` rounded up, as [`sum_down`].
#[inline]
fn sum_up(a: f64, b: f64) -> f64 {
    let s = a + b;
    if sum_is_exact(a, b, s) {
        s
    } else {
        up(s)
    }
}

impl Interval {
    /// `[-inf, +inf]`: the answer when nothing better is known.
    pub const ENTIRE: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };

    /// `[0, 0]`.
    pub const ZERO: Interval = Interval { lo: 0.0, hi: 0.0 };

    /// The interval between `a` and `b` (in either order); `ENTIRE` if
    /// either is NaN.
    #[must_use]
    #[inline]
    pub fn new(a: f64, b: f64) -> Self {
        if a.is_nan() || b.is_nan() {
            Self::ENTIRE
        } else {
            Interval {
                lo: a.min(b),
                hi: a.max(b),
            }
        }
    }

    /// The degenerate interval `[x, x]` (`ENTIRE` for NaN).
    #[must_use]
    #[inline]
    pub fn point(x: f64) -> Self {
        Self::new(x, x)
    }

    /// `[c - r, c + r]` rounded outward, for `r >= 0` (`r` is taken as
    /// `|r|`).
    #[must_use]
    #[inline]
    pub fn around(c: f64, r: f64) -> Self {
        let r = r.abs();
        Self::checked(down(c - r), up(c + r))
    }

    #[inline]
    fn checked(lo: f64, hi: f64) -> Self {
        if lo.is_nan() || hi.is_nan() {
            Self::ENTIRE
        } else {
            Interval { lo, hi }
        }
    }

    /// Lower endpoint.
    #[must_use]
    #[inline]
    pub fn lo(&self) -> f64 {
        self.lo
    }

    /// Upper endpoint.
    #[must_use]
    #[inline]
    pub fn hi(&self) -> f64 {
        self.hi
    }

    /// Whether `x` lies in the interval.
    #[must_use]
    #[inline]
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// Whether `0` lies in the interval, i.e. the sign is not determined.
    #[must_use]
    #[inline]
    pub fn contains_zero(&self) -> bool {
        self.contains(0.0)
    }

    /// Whether every value is `> 0`.
    #[must_use]
    #[inline]
    pub fn is_positive(&self) -> bool {
        self.lo > 0.0
    }

    /// Whether every value is `< 0`.
    #[must_use]
    #[inline]
    pub fn is_negative(&self) -> bool {
        self.hi < 0.0
    }

    /// `hi - lo` (rounded up).
    #[must_use]
    pub fn width(&self) -> f64 {
        up(self.hi - self.lo)
    }

    /// Midpoint (finite endpoints assumed; `0` for `ENTIRE`).
    #[must_use]
    pub fn mid(&self) -> f64 {
        let m = 0.5 * self.lo + 0.5 * self.hi;
        if m.is_finite() {
            m
        } else if self.lo.is_finite() {
            self.lo
        } else if self.hi.is_finite() {
            self.hi
        } else {
            0.0
        }
    }

    /// The smallest interval containing both.
    #[must_use]
    pub fn hull(&self, other: &Interval) -> Interval {
        Interval {
            lo: self.lo.min(other.lo),
            hi: self.hi.max(other.hi),
        }
    }

    /// `{ |x| }`.
    #[must_use]
    pub fn abs(self) -> Interval {
        if self.lo >= 0.0 {
            self
        } else if self.hi <= 0.0 {
            -self
        } else {
            Interval {
                lo: 0.0,
                hi: (-self.lo).max(self.hi),
            }
        }
    }

    /// `{ x^2 }`, tighter than `self * self` because it is non-negative.
    #[must_use]
    pub fn square(self) -> Interval {
        let a = self.abs();
        Self::checked(
            if a.lo == 0.0 {
                0.0
            } else {
                down(a.lo * a.lo).max(0.0)
            },
            up(a.hi * a.hi),
        )
    }

    /// `{ sqrt(x) }` on the non-negative part (see the NaN policy).
    #[must_use]
    pub fn sqrt(self) -> Interval {
        if self.hi < 0.0 {
            return Self::ENTIRE;
        }
        let lo = if self.lo <= 0.0 {
            0.0
        } else {
            down(self.lo.sqrt()).max(0.0)
        };
        Self::checked(lo, up(self.hi.sqrt()))
    }

    /// `{ x^n }` for an integer power (`x^0 = 1`).
    #[must_use]
    pub fn powi(self, n: u32) -> Interval {
        match n {
            0 => Interval::point(1.0),
            1 => self,
            2 => self.square(),
            _ if n % 2 == 0 => self.powi(n / 2).square(),
            _ => {
                // Odd powers are monotone: bound |x|^n from above and below
                // by rounding every product of non-negative numbers the same
                // way, then restore the sign.
                let mag = |x: f64, round: fn(f64) -> f64| {
                    let m = x.abs();
                    let mut acc = m;
                    for _ in 1..n {
                        acc = round(acc * m);
                    }
                    acc.max(0.0)
                };
                let bound = |x: f64, lower: bool| match (x >= 0.0, lower) {
                    (true, true) => mag(x, down),
                    (true, false) => mag(x, up),
                    (false, true) => -mag(x, up),
                    (false, false) => -mag(x, down),
                };
                Self::checked(bound(self.lo, true), bound(self.hi, false))
            }
        }
    }

    /// `{ min(x, y) }`.
    #[must_use]
    pub fn min(self, o: Interval) -> Interval {
        Interval {
            lo: self.lo.min(o.lo),
            hi: self.hi.min(o.hi),
        }
    }

    /// `{ max(x, y) }`.
    #[must_use]
    pub fn max(self, o: Interval) -> Interval {
        Interval {
            lo: self.lo.max(o.lo),
            hi: self.hi.max(o.hi),
        }
    }

    fn from_candidates(c: [f64; 4]) -> Interval {
        if c.iter().any(|x| x.is_nan()) {
            return Self::ENTIRE;
        }
        let lo = c.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Interval {
            lo: down(lo),
            hi: up(hi),
        }
    }

    /// `{ x * s }` for a scalar `s`.
    #[must_use]
    pub fn scale(self, s: f64) -> Interval {
        self * Interval::point(s)
    }
}

impl From<f64> for Interval {
    fn from(x: f64) -> Self {
        Interval::point(x)
    }
}

impl Add for Interval {
    type Output = Interval;
    #[inline]
    fn add(self, o: Interval) -> Interval {
        Interval::checked(sum_down(self.lo, o.lo), sum_up(self.hi, o.hi))
    }
}

impl Sub for Interval {
    type Output = Interval;
    #[inline]
    fn sub(self, o: Interval) -> Interval {
        Interval::checked(sum_down(self.lo, -o.hi), sum_up(self.hi, -o.lo))
    }
}

impl Div for Interval {
    type Output = Interval;
    /// `{ x / y }`; `ENTIRE` when `y` contains zero.
    fn div(self, o: Interval) -> Interval {
        if o.contains_zero() {
            return Interval::ENTIRE;
        }
        Interval::from_candidates([
            self.lo / o.lo,
            self.lo / o.hi,
            self.hi / o.lo,
            self.hi / o.hi,
        ])
    }
}

impl Neg for Interval {
    type Output = Interval;
    #[inline]
    fn neg(self) -> Interval {
        Interval {
            lo: -self.hi,
            hi: -self.lo,
        }
    }
}

impl Mul for Interval {
    type Output = Interval;
    #[inline]
    fn mul(self, o: Interval) -> Interval {
        if (self.lo == 0.0 && self.hi == 0.0) || (o.lo == 0.0 && o.hi == 0.0) {
            return Interval::ZERO;
        }
        Interval::from_candidates([
            self.lo * o.lo,
            self.lo * o.hi,
            self.hi * o.lo,
            self.hi * o.hi,
        ])
    }
}

impl Add<f64> for Interval {
    type Output = Interval;
    fn add(self, o: f64) -> Interval {
        self + Interval::point(o)
    }
}

impl Sub<f64> for Interval {
    type Output = Interval;
    fn sub(self, o: f64) -> Interval {
        self - Interval::point(o)
    }
}

impl Mul<f64> for Interval {
    type Output = Interval;
    fn mul(self, o: f64) -> Interval {
        self.scale(o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn iv() -> impl Strategy<Value = Interval> {
        (-1e3f64..1e3, 0f64..1e3).prop_map(|(a, w)| Interval::new(a, a + w))
    }

    fn pick(i: Interval, t: f64) -> f64 {
        (i.lo() + t * (i.hi() - i.lo())).clamp(i.lo(), i.hi())
    }

    proptest! {
        #[test]
        fn operations_enclose_point_results(a in iv(), b in iv(), s in 0f64..=1.0, t in 0f64..=1.0, n in 0u32..6) {
            let (x, y) = (pick(a, s), pick(b, t));
            prop_assert!((a + b).contains(x + y));
            prop_assert!((a - b).contains(x - y));
            prop_assert!((a * b).contains(x * y));
            prop_assert!((-a).contains(-x));
            prop_assert!(a.abs().contains(x.abs()));
            prop_assert!(a.square().contains(x * x));
            prop_assert!(a.min(b).contains(x.min(y)));
            prop_assert!(a.max(b).contains(x.max(y)));
            prop_assert!(a.powi(n).contains(x.powi(n as i32)));
            if x >= 0.0 {
                prop_assert!(a.sqrt().contains(x.sqrt()));
            }
            if !b.contains_zero() {
                prop_assert!((a / b).contains(x / y));
            }
        }
    }

    #[test]
    fn rounding_is_outward() {
        // 0.1 + 0.2 rounds to 0.30000000000000004; the real sum of the two
        // doubles is slightly less, and both must be inside.
        let s = Interval::point(0.1) + Interval::point(0.2);
        assert!(s.lo() < 0.1 + 0.2 && s.hi() > 0.1 + 0.2);
        let sq = Interval::point(2.0).sqrt();
        assert!(sq.lo() < std::f64::consts::SQRT_2 && sq.hi() > std::f64::consts::SQRT_2);
        // Exact operations are not widened.
        assert_eq!(Interval::new(1.0, 2.0).abs(), Interval::new(1.0, 2.0));
    }

    #[test]
    fn nan_policy() {
        assert_eq!(Interval::new(f64::NAN, 1.0), Interval::ENTIRE);
        let inf = Interval::new(f64::INFINITY, f64::INFINITY);
        assert_eq!(inf - inf, Interval::ENTIRE);
        assert_eq!(Interval::new(0.0, 1.0) * Interval::ENTIRE, Interval::ENTIRE);
        assert_eq!(
            Interval::new(1.0, 2.0) / Interval::new(-1.0, 1.0),
            Interval::ENTIRE
        );
        assert_eq!(Interval::new(-2.0, -1.0).sqrt(), Interval::ENTIRE);
        assert_eq!(Interval::new(-1.0, 4.0).sqrt().lo(), 0.0);
        assert!(Interval::ENTIRE.contains_zero());
        assert!(!Interval::ENTIRE.is_positive() && !Interval::ENTIRE.is_negative());
        assert_eq!(Interval::ZERO * Interval::ENTIRE, Interval::ZERO);
    }

    #[test]
    fn square_is_tighter_than_product() {
        let a = Interval::new(-1.0, 2.0);
        assert_eq!(a.square().lo(), 0.0);
        assert!((a * a).lo() < 0.0);
        assert!(a.powi(3).contains(-1.0) && a.powi(3).contains(8.0));
        assert!(a.powi(4).lo() == 0.0 && a.powi(4).contains(16.0));
    }
}
