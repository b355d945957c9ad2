//! One formula, three evaluations: every primitive's field is written once,
//! generically over [`Num`], and evaluated as `f64` (the value), as
//! [`Interval`] (an enclosure on a box) and as [`Dual`] (the exact analytic
//! gradient by forward-mode differentiation).

use std::ops::{Add, Mul, Neg, Sub};

use glam::DVec3;

use crate::Interval;

/// The arithmetic a field formula may use.
pub(crate) trait Num:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    fn cst(x: f64) -> Self;
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    fn min(self, o: Self) -> Self;
    fn max(self, o: Self) -> Self;
    fn square(self) -> Self {
        self * self
    }
    fn powi(self, n: u32) -> Self {
        let mut acc = Self::cst(1.0);
        for _ in 0..n {
            acc = acc * self;
        }
        acc
    }
    /// `d` where `s > 0`, `-d` where `s < 0` (either at `s = 0`), for a
    /// non-negative `d`: how an unsigned distance gets its sign.
    fn signed_by(d: Self, s: Self) -> Self;
    fn clamp(self, lo: f64, hi: f64) -> Self {
        self.max(Self::cst(lo)).min(Self::cst(hi))
    }
}

impl Num for f64 {
    fn cst(x: f64) -> Self {
        x
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    fn abs(self) -> Self {
        f64::abs(self)
    }
    fn min(self, o: Self) -> Self {
        f64::min(self, o)
    }
    fn max(self, o: Self) -> Self {
        f64::max(self, o)
    }
    fn powi(self, n: u32) -> Self {
        f64::powi(self, n as i32)
    }
    fn signed_by(d: Self, s: Self) -> Self {
        if s < 0.0 {
            -d
        } else {
            d
        }
    }
}

impl Num for Interval {
    fn cst(x: f64) -> Self {
        Interval::point(x)
    }
    fn sqrt(self) -> Self {
        Interval::sqrt(self)
    }
    fn abs(self) -> Self {
        Interval::abs(self)
    }
    fn min(self, o: Self) -> Self {
        Interval::min(self, o)
    }
    fn max(self, o: Self) -> Self {
        Interval::max(self, o)
    }
    fn square(self) -> Self {
        Interval::square(self)
    }
    fn powi(self, n: u32) -> Self {
        Interval::powi(self, n)
    }
    fn signed_by(d: Self, s: Self) -> Self {
        if s.is_positive() {
            d
        } else if s.is_negative() {
            -d
        } else {
            Interval::new(-d.hi(), d.hi())
        }
    }
}

/// A value with its gradient: forward-mode automatic differentiation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Dual {
    pub v: f64,
    pub d: DVec3,
}

impl Dual {
    pub fn var(v: f64, axis: usize) -> Self {
        let mut d = DVec3::ZERO;
        d[axis] = 1.0;
        Dual { v, d }
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual {
            v: self.v + o.v,
            d: self.d + o.d,
        }
    }
}

impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual {
            v: self.v - o.v,
            d: self.d - o.d,
        }
    }
}

impl Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual {
            v: self.v * o.v,
            d: self.d * o.v + o.d * self.v,
        }
    }
}

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual {
            v: -self.v,
            d: -self.d,
        }
    }
}

impl Num for Dual {
    fn cst(x: f64) -> Self {
        Dual {
            v: x,
            d: DVec3::ZERO,
        }
    }
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        // At 0 the derivative is unbounded; a zero gradient is the honest
        // answer for a crease (callers never divide by it).
        let k = if s > 0.0 { 0.5 / s } else { 0.0 };
        Dual {
            v: s,
            d: self.d * k,
        }
    }
    fn abs(self) -> Self {
        if self.v < 0.0 {
            -self
        } else {
            self
        }
    }
    fn min(self, o: Self) -> Self {
        if o.v < self.v {
            o
        } else {
            self
        }
    }
    fn max(self, o: Self) -> Self {
        if o.v > self.v {
            o
        } else {
            self
        }
    }
    fn signed_by(d: Self, s: Self) -> Self {
        if s.v < 0.0 {
            -d
        } else {
            d
        }
    }
}

/// The gradient of a generic formula, by forward differentiation.
pub(crate) fn gradient_of<F: Fn(Dual, Dual, Dual) -> Dual>(f: F, p: DVec3) -> DVec3 {
    f(Dual::var(p.x, 0), Dual::var(p.y, 1), Dual::var(p.z, 2)).d
}

pub(crate) fn interval_of<F: Fn(Interval, Interval, Interval) -> Interval>(
    f: F,
    b: &crate::Aabb,
) -> Interval {
    if b.is_empty() {
        return Interval::ENTIRE;
    }
    f(
        Interval::new(b.min.x, b.max.x),
        Interval::new(b.min.y, b.max.y),
        Interval::new(b.min.z, b.max.z),
    )
}
