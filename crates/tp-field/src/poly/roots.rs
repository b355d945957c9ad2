//! Univariate polynomials with interval coefficients and certified root
//! isolation on their Bernstein form.

use crate::Interval;

/// A univariate polynomial in power form with interval coefficients
/// (`coef[e]` multiplies `t^e`).
#[derive(Clone, Debug, PartialEq)]
pub struct UPoly {
    /// Coefficients, lowest power first.
    pub coef: Vec<Interval>,
}

/// A certified number of roots in the open unit interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RootCount {
    /// Exactly this many distinct roots.
    Exact(usize),
    /// The count could not be certified: a (near-)double root, a root at an
    /// endpoint, or a polynomial that vanishes on the segment.
    Unresolved,
}

/// Levels of bisection before giving up (intervals of width `2^-48`).
const MAX_SPLITS: u32 = 48;

impl UPoly {
    /// Bernstein coefficients on `[0, 1]`.
    #[must_use]
    pub fn bernstein(&self) -> Vec<Interval> {
        let n = self.coef.len() - 1;
        let binom = |n: usize, k: usize| -> f64 {
            (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
        };
        (0..=n)
            .map(|k| {
                (0..=k).fold(Interval::ZERO, |acc, i| {
                    // C(k, i) / C(n, i) is rational; bound it by an interval.
                    let r = Interval::point(binom(k, i)) / Interval::point(binom(n, i));
                    acc + r * self.coef[i]
                })
            })
            .collect()
    }

    /// Value at `t` (an interval enclosing the exact value).
    #[must_use]
    pub fn eval(&self, t: f64) -> Interval {
        let t = Interval::point(t);
        self.coef
            .iter()
            .rev()
            .fold(Interval::ZERO, |acc, &c| acc * t + c)
    }

    /// Isolating intervals `[t0, t1]` of the roots in `(0, 1)`, in increasing
    /// order, each holding exactly one root with a sign change between its
    /// ends; `None` when the roots cannot be certified (see [`RootCount`]).
    #[must_use]
    pub fn isolate_roots(&self) -> Option<Vec<[f64; 2]>> {
        let b = self.bernstein();
        let mut out = Vec::new();
        // Endpoint values must have a certain sign.
        if b[0].contains_zero() || b[b.len() - 1].contains_zero() {
            return None;
        }
        isolate(&b, 0.0, 1.0, 0, &mut out).then_some(out)
    }

    /// The certified number of roots in `(0, 1)`.
    #[must_use]
    pub fn count_roots(&self) -> RootCount {
        match self.isolate_roots() {
            Some(r) => RootCount::Exact(r.len()),
            None => RootCount::Unresolved,
        }
    }
}

fn sign(i: &Interval) -> Option<i8> {
    if i.is_positive() {
        Some(1)
    } else if i.is_negative() {
        Some(-1)
    } else {
        None
    }
}

/// Descartes' rule on Bernstein coefficients over `[t0, t1]`; false when it
/// cannot conclude.
fn isolate(b: &[Interval], t0: f64, t1: f64, depth: u32, out: &mut Vec<[f64; 2]>) -> bool {
    // All coefficients of one certain sign: no root (convex hull property).
    if b.iter().all(Interval::is_positive) || b.iter().all(Interval::is_negative) {
        return true;
    }
    let signs: Option<Vec<i8>> = b.iter().map(sign).collect();
    if let Some(s) = &signs {
        let changes = s.windows(2).filter(|w| w[0] != w[1]).count();
        if changes == 0 {
            return true;
        }
        if changes == 1 {
            out.push([t0, t1]);
            return true;
        }
    }
    if depth >= MAX_SPLITS {
        return false;
    }
    // Split at the midpoint, or beside it when the midpoint value has no
    // certain sign (a root at or near the midpoint).
    for r in [0.5, 0.4375, 0.5625] {
        let (left, right) = de_casteljau(b, r);
        if sign(&right[0]).is_none() {
            continue;
        }
        let tm = t0 + r * (t1 - t0);
        if !(tm > t0 && tm < t1) {
            return false;
        }
        return isolate(&left, t0, tm, depth + 1, out) && isolate(&right, tm, t1, depth + 1, out);
    }
    false
}

fn de_casteljau(b: &[Interval], r: f64) -> (Vec<Interval>, Vec<Interval>) {
    let n = b.len();
    let (ri, si) = (Interval::point(r), Interval::point(1.0 - r));
    let mut work = b.to_vec();
    let mut left = Vec::with_capacity(n);
    let mut right = Vec::with_capacity(n);
    left.push(work[0]);
    right.push(work[n - 1]);
    for level in 1..n {
        for i in 0..n - level {
            work[i] = work[i] * si + work[i + 1] * ri;
        }
        left.push(work[0]);
        right.push(work[n - 1 - level]);
    }
    right.reverse();
    (left, right)
}
