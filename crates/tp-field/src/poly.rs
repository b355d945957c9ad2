//! Low-degree algebraic surfaces: trivariate polynomials of total degree at
//! most 4, their restriction to segments, and certified root counting.
//!
//! Counting is done on the Bernstein form of the restricted polynomial, with
//! interval coefficients that enclose the exact ones (the segment's
//! direction and every product are computed in outward-rounded interval
//! arithmetic). By Descartes' rule of signs in the Bernstein basis, zero sign
//! changes among the coefficients mean no root and exactly one sign change
//! means exactly one root; otherwise the segment is split (de Casteljau).
//! A coefficient whose interval contains zero has no certain sign and forces
//! a split. When splitting no longer helps (a tangency, a double root, a
//! segment lying in the surface, a root at an endpoint), the answer is
//! [`RootCount::Unresolved`], never a guess.

use glam::DVec3;

use crate::num::Num;
use crate::Interval;

mod centred;
mod roots;

pub use roots::{RootCount, UPoly};

/// Highest total degree of a [`Poly3`].
pub const MAX_DEGREE: u32 = 4;

/// Why a polynomial could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PolyError {
    /// A term of total degree above [`MAX_DEGREE`].
    #[error("term {index} has total degree {degree}, above the maximum {MAX_DEGREE}")]
    DegreeTooHigh {
        /// Index of the term.
        index: usize,
        /// Its degree.
        degree: u32,
    },
    /// A NaN or infinite coefficient.
    #[error("term {index} has a non-finite coefficient")]
    NonFinite {
        /// Index of the term.
        index: usize,
    },
}

/// A trivariate polynomial `sum c x^i y^j z^k` of total degree <= 4.
///
/// Terms are kept merged (one per monomial), without zero coefficients, and
/// sorted by exponents, so equal polynomials compare equal.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Poly3 {
    terms: Vec<(f64, [u32; 3])>,
}

impl Poly3 {
    /// Builds a polynomial from `(coefficient, [i, j, k])` terms; repeated
    /// monomials are summed.
    ///
    /// # Errors
    /// [`PolyError`] for a degree above 4 or a non-finite coefficient.
    pub fn new(terms: impl IntoIterator<Item = (f64, [u32; 3])>) -> Result<Self, PolyError> {
        let mut t: Vec<(f64, [u32; 3])> = Vec::new();
        for (index, (c, e)) in terms.into_iter().enumerate() {
            let degree = e[0] + e[1] + e[2];
            if degree > MAX_DEGREE {
                return Err(PolyError::DegreeTooHigh { index, degree });
            }
            if !c.is_finite() {
                return Err(PolyError::NonFinite { index });
            }
            t.push((c, e));
        }
        Ok(Self::normalized(t))
    }

    fn normalized(mut t: Vec<(f64, [u32; 3])>) -> Self {
        t.sort_by_key(|a| a.1);
        let mut out: Vec<(f64, [u32; 3])> = Vec::with_capacity(t.len());
        for (c, e) in t {
            match out.last_mut() {
                Some(last) if last.1 == e => last.0 += c,
                _ => out.push((c, e)),
            }
        }
        out.retain(|(c, _)| *c != 0.0);
        Poly3 { terms: out }
    }

    /// The constant polynomial `c`.
    #[must_use]
    pub fn constant(c: f64) -> Self {
        Self::normalized(vec![(c, [0, 0, 0])])
    }

    /// The linear polynomial `n . p + c`.
    #[must_use]
    pub fn linear(n: DVec3, c: f64) -> Self {
        Self::normalized(vec![
            (n.x, [1, 0, 0]),
            (n.y, [0, 1, 0]),
            (n.z, [0, 0, 1]),
            (c, [0, 0, 0]),
        ])
    }

    /// `p^T A p + b . p + c` for a symmetric matrix given by rows.
    #[must_use]
    pub fn quadric(a: [[f64; 3]; 3], b: DVec3, c: f64) -> Self {
        let mut t = vec![(c, [0, 0, 0])];
        for (i, bi) in b.to_array().into_iter().enumerate() {
            let mut e = [0; 3];
            e[i] = 1;
            t.push((bi, e));
        }
        for (i, row) in a.iter().enumerate() {
            for (j, &aij) in row.iter().enumerate() {
                let mut e = [0; 3];
                e[i] += 1;
                e[j] += 1;
                t.push((aij, e));
            }
        }
        Self::normalized(t)
    }

    /// The terms, merged and sorted.
    #[must_use]
    pub fn terms(&self) -> &[(f64, [u32; 3])] {
        &self.terms
    }

    /// Total degree (0 for constants and the zero polynomial).
    #[must_use]
    pub fn degree(&self) -> u32 {
        self.terms
            .iter()
            .map(|(_, e)| e[0] + e[1] + e[2])
            .max()
            .unwrap_or(0)
    }

    /// Sum of two polynomials.
    #[must_use]
    pub fn add(&self, o: &Poly3) -> Poly3 {
        Self::normalized(self.terms.iter().chain(&o.terms).copied().collect())
    }

    /// The polynomial times a scalar.
    #[must_use]
    pub fn scale(&self, s: f64) -> Poly3 {
        Self::normalized(self.terms.iter().map(|&(c, e)| (c * s, e)).collect())
    }

    /// Product of two polynomials.
    ///
    /// # Errors
    /// [`PolyError::DegreeTooHigh`] if the product's degree exceeds 4.
    pub fn mul(&self, o: &Poly3) -> Result<Poly3, PolyError> {
        let mut t = Vec::with_capacity(self.terms.len() * o.terms.len());
        for &(c1, e1) in &self.terms {
            for &(c2, e2) in &o.terms {
                t.push((c1 * c2, [e1[0] + e2[0], e1[1] + e2[1], e1[2] + e2[2]]));
            }
        }
        Poly3::new(t)
    }

    /// Evaluates with any [`Num`] (value, interval or dual).
    pub(crate) fn eval<N: Num>(&self, x: N, y: N, z: N) -> N {
        let mut acc = N::cst(0.0);
        for &(c, [i, j, k]) in &self.terms {
            acc = acc + N::cst(c) * x.powi(i) * y.powi(j) * z.powi(k);
        }
        acc
    }

    /// The value at `p`.
    #[must_use]
    pub fn value(&self, p: DVec3) -> f64 {
        self.eval(p.x, p.y, p.z)
    }

    /// The gradient at `p`.
    #[must_use]
    pub fn gradient(&self, p: DVec3) -> DVec3 {
        crate::num::gradient_of(|x, y, z| self.eval(x, y, z), p)
    }

    /// The univariate polynomial `t -> p(a + t (b - a))`, with interval
    /// coefficients that enclose the exact ones.
    #[must_use]
    pub fn restrict(&self, a: DVec3, b: DVec3) -> UPoly {
        let n = self.degree() as usize;
        if n < SMALL {
            return self.restrict_small(a, b, n);
        }
        let axis = |k: usize| {
            let (ak, bk) = (Interval::point(a[k]), Interval::point(b[k]));
            [ak, bk - ak]
        };
        let lines = [axis(0), axis(1), axis(2)];
        // powers[k][e] = (a_k + t d_k)^e as coefficient vectors
        let mut powers: [Vec<Vec<Interval>>; 3] = Default::default();
        for k in 0..3 {
            let mut cur = vec![Interval::point(1.0)];
            powers[k].push(cur.clone());
            for _ in 0..n {
                cur = upoly_mul(&cur, &lines[k]);
                powers[k].push(cur.clone());
            }
        }
        let mut coef = vec![Interval::ZERO; n + 1];
        for &(c, [i, j, k]) in &self.terms {
            let m = upoly_mul(
                &upoly_mul(&powers[0][i as usize], &powers[1][j as usize]),
                &powers[2][k as usize],
            );
            for (e, v) in m.iter().enumerate() {
                coef[e] = coef[e] + *v * c;
            }
        }
        UPoly { coef }
    }

    /// [`Poly3::restrict`] for degree `n < SMALL`, on the stack: the same
    /// operations in the same order, so the same enclosures.
    fn restrict_small(&self, a: DVec3, b: DVec3, n: usize) -> UPoly {
        type Small = [Interval; SMALL];
        // `p * q` for coefficient counts `lp` and `lq`, as `upoly_mul`.
        let mul = |p: &Small, lp: usize, q: &Small, lq: usize| -> Small {
            let mut out = [Interval::ZERO; SMALL];
            for (i, &x) in p.iter().enumerate().take(lp) {
                for (j, &y) in q.iter().enumerate().take(lq) {
                    out[i + j] = out[i + j] + x * y;
                }
            }
            out
        };
        let mut powers = [[[Interval::ZERO; SMALL]; SMALL]; 3];
        for k in 0..3 {
            let (ak, bk) = (Interval::point(a[k]), Interval::point(b[k]));
            let mut line = [Interval::ZERO; SMALL];
            line[0] = ak;
            line[1] = bk - ak;
            powers[k][0][0] = Interval::point(1.0);
            for e in 1..=n {
                powers[k][e] = mul(&powers[k][e - 1], e, &line, 2);
            }
        }
        let mut coef = vec![Interval::ZERO; n + 1];
        for &(c, [i, j, k]) in &self.terms {
            let (i, j, k) = (i as usize, j as usize, k as usize);
            let xy = mul(&powers[0][i], i + 1, &powers[1][j], j + 1);
            let m = mul(&xy, i + j + 1, &powers[2][k], k + 1);
            for (e, v) in m.iter().enumerate().take(i + j + k + 1) {
                coef[e] = coef[e] + *v * c;
            }
        }
        UPoly { coef }
    }

    /// The crossings of the open segment `(a, b)`, as parameters `t` in
    /// `(0, 1)`: each certified root is bracketed (see
    /// [`UPoly::isolate_roots`]) and then refined by bisection to within
    /// `tolerance` in `t`. `None` when the roots cannot be certified.
    #[must_use]
    pub fn crossings(&self, a: DVec3, b: DVec3, tolerance: f64) -> Option<Vec<f64>> {
        let brackets = self.restrict(a, b).isolate_roots()?;
        let f = |t: f64| self.value(a + t * (b - a));
        Some(
            brackets
                .into_iter()
                .map(|[mut t0, mut t1]| {
                    let s0 = f(t0) < 0.0;
                    while t1 - t0 > tolerance.max(f64::EPSILON) {
                        let m = 0.5 * (t0 + t1);
                        if (f(m) < 0.0) == s0 {
                            t0 = m;
                        } else {
                            t1 = m;
                        }
                    }
                    0.5 * (t0 + t1)
                })
                .collect(),
        )
    }

    /// Certified count of the zeros of the polynomial on the open segment
    /// `(a, b)` (see the module docs).
    #[must_use]
    pub fn count_crossings(&self, a: DVec3, b: DVec3) -> RootCount {
        self.restrict(a, b).count_roots()
    }
}

/// Degrees below this restrict on the stack ([`Poly3::restrict`]).
const SMALL: usize = 5;

fn upoly_mul(p: &[Interval], q: &[Interval]) -> Vec<Interval> {
    let mut out = vec![Interval::ZERO; p.len() + q.len() - 1];
    for (i, &a) in p.iter().enumerate() {
        for (j, &b) in q.iter().enumerate() {
            out[i + j] = out[i + j] + a * b;
        }
    }
    out
}

#[cfg(test)]
mod tests;
