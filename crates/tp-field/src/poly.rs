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

    /// An interval enclosing the polynomial on a box: the natural interval
    /// extension, and where that contains 0, its intersection with the
    /// centred (Taylor) form about the box centre, whose overestimation
    /// shrinks quadratically with the box.
    #[must_use]
    pub fn interval(&self, b: &crate::Aabb) -> Interval {
        let natural = crate::num::interval_of(|x, y, z| self.eval(x, y, z), b);
        if !natural.contains_zero()
            || self.degree() < 2
            || b.is_empty()
            || !b.min.is_finite()
            || !b.max.is_finite()
        {
            return natural;
        }
        let c = b.center();
        let centred = eval_terms(self.taylor(c).as_slice(), offsets(b, c));
        intersect(natural, centred)
    }

    /// The coefficients of `X -> p(c + X)`, as intervals enclosing the
    /// exact ones, indexed by `[i, j, k]` in a dense 5x5x5 table.
    fn taylor(&self, c: DVec3) -> Terms {
        let mut table = [[[Interval::ZERO; 5]; 5]; 5];
        let mut used = [[[false; 5]; 5]; 5];
        for &(coef, e) in &self.terms {
            // x^i = sum_a C(i, a) c^(i - a) X^a, per axis.
            let axis = |k: usize| -> [Interval; 5] {
                let n = e[k] as usize;
                std::array::from_fn(|a| {
                    if a > n {
                        Interval::ZERO
                    } else {
                        Interval::point(BINOM[n][a]) * Interval::point(c[k]).powi((n - a) as u32)
                    }
                })
            };
            let (ex, ey, ez) = (axis(0), axis(1), axis(2));
            let co = Interval::point(coef);
            for (a, &ca) in ex.iter().enumerate().take(e[0] as usize + 1) {
                for (b, &cb) in ey.iter().enumerate().take(e[1] as usize + 1) {
                    let cab = co * ca * cb;
                    for (d, &cd) in ez.iter().enumerate().take(e[2] as usize + 1) {
                        table[a][b][d] = table[a][b][d] + cab * cd;
                        used[a][b][d] = true;
                    }
                }
            }
        }
        let mut out = Terms::default();
        for (a, plane) in table.iter().enumerate() {
            for (b, row) in plane.iter().enumerate() {
                for (d, &v) in row.iter().enumerate() {
                    if used[a][b][d] {
                        out.push(v, [a as u32, b as u32, d as u32]);
                    }
                }
            }
        }
        out
    }

    /// An interval enclosing the radial derivative `(x - q) . grad p(x)` over
    /// the box `b`, in outward-rounded interval arithmetic on the centred
    /// (Taylor) form about the box centre, so the enclosure is rigorous and
    /// tightens quadratically with the box. Its sign tells from which side a
    /// ray from `q` crosses the zero set inside `b`: the star-shape test of
    /// the octree.
    #[must_use]
    pub fn radial_interval(&self, q: DVec3, b: &crate::Aabb) -> Interval {
        if b.is_empty() || !b.min.is_finite() || !b.max.is_finite() {
            return Interval::ENTIRE;
        }
        let c = b.center();
        eval_terms(&radial_terms(&self.taylor(c), c, q), offsets(b, c))
    }

    /// An interval enclosing the radial derivative `(x - q) . grad p(x)` at
    /// the points of the box `b` where `p(x) = 0` (the surface), usually far
    /// tighter than [`Poly3::radial_interval`]: on the zero set the
    /// derivative equals `(x - q) . grad p(x) + lambda p(x)` for any
    /// `lambda`, and `lambda` is chosen to cancel the part of its gradient
    /// normal to the surface at the box centre, so the enclosure's width
    /// comes only from the variation along the surface. Rigorous for any
    /// `lambda` (outward-rounded interval arithmetic on the merged centred
    /// form); empty or non-finite boxes give the entire line.
    #[must_use]
    pub fn radial_interval_on_zero_set(&self, q: DVec3, b: &crate::Aabb) -> Interval {
        if b.is_empty() || !b.min.is_finite() || !b.max.is_finite() {
            return Interval::ENTIRE;
        }
        let c = b.center();
        let g = self.taylor(c);
        // Dense table of h(c + X) + lambda p(c + X) by exponent.
        let mut table = [[[Interval::ZERO; 5]; 5]; 5];
        let mut used = [[[false; 5]; 5]; 5];
        type Table = [[[Interval; 5]; 5]; 5];
        fn add(t: &mut Table, used: &mut [[[bool; 5]; 5]; 5], coef: Interval, e: [u32; 3]) {
            let [i, j, k] = e.map(|x| x as usize);
            t[i][j][k] = t[i][j][k] + coef;
            used[i][j][k] = true;
        }
        let mut grad_h = DVec3::ZERO;
        let mut grad_p = DVec3::ZERO;
        for (coef, e) in radial_terms(&g, c, q) {
            add(&mut table, &mut used, coef, e);
        }
        for &(coef, e) in g.as_slice() {
            if e.iter().sum::<u32>() == 1 {
                let a = e.iter().position(|&x| x == 1).unwrap_or(0);
                grad_p[a] = coef.mid();
            }
        }
        for (i, plane) in table.iter().enumerate() {
            for (j, row) in plane.iter().enumerate() {
                for (k, v) in row.iter().enumerate() {
                    if i + j + k == 1 {
                        grad_h[if i == 1 {
                            0
                        } else if j == 1 {
                            1
                        } else {
                            2
                        }] = v.mid();
                    }
                }
            }
        }
        let n2 = grad_p.length_squared();
        let lambda = if n2 > 0.0 && n2.is_finite() {
            -grad_h.dot(grad_p) / n2
        } else {
            0.0
        };
        if lambda.is_finite() && lambda != 0.0 {
            let l = Interval::point(lambda);
            for &(coef, e) in g.as_slice() {
                add(&mut table, &mut used, coef * l, e);
            }
        }
        let mut terms = Vec::with_capacity(35);
        for (i, plane) in table.iter().enumerate() {
            for (j, row) in plane.iter().enumerate() {
                for (k, &v) in row.iter().enumerate() {
                    if used[i][j][k] {
                        terms.push((v, [i as u32, j as u32, k as u32]));
                    }
                }
            }
        }
        eval_terms(&terms, offsets(b, c))
    }

    /// The univariate polynomial `t -> p(a + t (b - a))`, with interval
    /// coefficients that enclose the exact ones.
    #[must_use]
    pub fn restrict(&self, a: DVec3, b: DVec3) -> UPoly {
        let n = self.degree() as usize;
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

/// At most 35 monomials of degree <= 4, without allocation.
struct Terms {
    items: [(Interval, [u32; 3]); 35],
    len: usize,
}

impl Default for Terms {
    fn default() -> Self {
        Terms {
            items: [(Interval::ZERO, [0; 3]); 35],
            len: 0,
        }
    }
}

impl Terms {
    fn push(&mut self, c: Interval, e: [u32; 3]) {
        if self.len < self.items.len() {
            self.items[self.len] = (c, e);
            self.len += 1;
        }
    }
    fn as_slice(&self) -> &[(Interval, [u32; 3])] {
        &self.items[..self.len]
    }
}

/// The terms of `h(c + X) = (c + X - q) . grad p(c + X)` from the centred
/// form `g` of `p` about `c` (unmerged: an exponent may repeat):
/// `h = sum_a ((c_a - q_a) + X_a) dg/dX_a`.
fn radial_terms(g: &Terms, c: DVec3, q: DVec3) -> Vec<(Interval, [u32; 3])> {
    let mut terms = Vec::with_capacity(6 * g.len);
    for axis in 0..3 {
        let shift = Interval::point(c[axis]) - Interval::point(q[axis]);
        for &(coef, e) in g.as_slice() {
            if e[axis] == 0 {
                continue;
            }
            let d = coef * Interval::point(f64::from(e[axis]));
            let mut lower = e;
            lower[axis] -= 1;
            terms.push((d * shift, lower));
            terms.push((d, e));
        }
    }
    terms
}

/// Binomial coefficients up to degree 4.
const BINOM: [[f64; 5]; 5] = [
    [1.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 1.0, 0.0, 0.0, 0.0],
    [1.0, 2.0, 1.0, 0.0, 0.0],
    [1.0, 3.0, 3.0, 1.0, 0.0],
    [1.0, 4.0, 6.0, 4.0, 1.0],
];

/// The box `b` relative to `c`, as intervals (outward rounded).
fn offsets(b: &crate::Aabb, c: DVec3) -> [Interval; 3] {
    std::array::from_fn(|k| Interval::new(b.min[k], b.max[k]) - Interval::point(c[k]))
}

fn eval_terms(terms: &[(Interval, [u32; 3])], x: [Interval; 3]) -> Interval {
    let mut acc = Interval::ZERO;
    for &(c, e) in terms {
        acc = acc + c * x[0].powi(e[0]) * x[1].powi(e[1]) * x[2].powi(e[2]);
    }
    acc
}

fn intersect(a: Interval, b: Interval) -> Interval {
    let (lo, hi) = (a.lo().max(b.lo()), a.hi().min(b.hi()));
    if lo <= hi {
        Interval::new(lo, hi)
    } else {
        // Both enclose the same range, so this only happens through NaN
        // inputs; keep the natural extension.
        a
    }
}

fn upoly_mul(p: &[Interval], q: &[Interval]) -> Vec<Interval> {
    let mut out = vec![Interval::ZERO; p.len() + q.len() - 1];
    for (i, &a) in p.iter().enumerate() {
        for (j, &b) in q.iter().enumerate() {
            out[i + j] = out[i + j] + a * b;
        }
    }
    out
}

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

#[cfg(test)]
mod tests {
    use super::*;

    fn upoly(c: &[f64]) -> UPoly {
        UPoly {
            coef: c.iter().map(|&x| Interval::point(x)).collect(),
        }
    }

    /// (t - r1)(t - r2)... expanded in floating point.
    fn from_roots(roots: &[f64]) -> UPoly {
        let mut c = vec![1.0];
        for &r in roots {
            let mut n = vec![0.0; c.len() + 1];
            for (i, &a) in c.iter().enumerate() {
                n[i] -= r * a;
                n[i + 1] += a;
            }
            c = n;
        }
        upoly(&c)
    }

    /// Points of the zero set of `p` inside `b`: roots on random segments
    /// across the box, by bisection.
    fn zero_points(
        p: &Poly3,
        b: &crate::Aabb,
        rng: &mut crate::testing::Rng,
        n: usize,
    ) -> Vec<DVec3> {
        let mut out = Vec::new();
        let pick = |rng: &mut crate::testing::Rng| {
            DVec3::new(
                rng.range(b.min.x, b.max.x),
                rng.range(b.min.y, b.max.y),
                rng.range(b.min.z, b.max.z),
            )
        };
        for _ in 0..50 * n {
            if out.len() == n {
                break;
            }
            let (mut a, mut c) = (pick(rng), pick(rng));
            let (fa, fc) = (p.value(a), p.value(c));
            if (fa < 0.0) == (fc < 0.0) {
                continue;
            }
            for _ in 0..200 {
                let m = 0.5 * (a + c);
                if (p.value(m) < 0.0) == (fa < 0.0) {
                    a = m;
                } else {
                    c = m;
                }
            }
            out.push(0.5 * (a + c));
        }
        out
    }

    #[test]
    fn radial_enclosure_on_the_zero_set_is_rigorous_and_tight() {
        let mut rng = crate::testing::Rng::new(11);
        let sphere = Poly3::new([
            (1.0, [2, 0, 0]),
            (1.0, [0, 2, 0]),
            (1.0, [0, 0, 2]),
            (-1.0, [0, 0, 0]),
        ])
        .unwrap();
        // A torus (R = 1, r = 0.4) and a cubic surface.
        let r2 = Poly3::new([(1.0, [2, 0, 0]), (1.0, [0, 2, 0]), (1.0, [0, 0, 2])]).unwrap();
        let k = Poly3::constant(1.0 - 0.16);
        let s = r2.add(&k);
        let torus = s
            .mul(&s)
            .unwrap()
            .add(&Poly3::new([(-4.0, [2, 0, 0]), (-4.0, [0, 2, 0])]).unwrap());
        let cubic = Poly3::new([
            (1.0, [3, 0, 0]),
            (-0.5, [1, 2, 0]),
            (0.7, [0, 1, 2]),
            (0.3, [0, 0, 1]),
            (-0.2, [0, 0, 0]),
        ])
        .unwrap();
        let (mut tighter, mut checked, mut boxes) = (0, 0, 0);
        for p in [&sphere, &torus, &cubic] {
            for _ in 0..300 {
                let c = DVec3::new(
                    rng.range(-1.5, 1.5),
                    rng.range(-1.5, 1.5),
                    rng.range(-1.0, 1.0),
                );
                let h = 10f64.powf(rng.range(-4.0, -0.5));
                let b = crate::Aabb::new(c - DVec3::splat(h), c + DVec3::splat(h));
                if !p.interval(&b).contains_zero() {
                    continue;
                }
                let q = c + DVec3::new(
                    rng.range(-3.0, 3.0),
                    rng.range(-3.0, 3.0),
                    rng.range(-3.0, 3.0),
                ) * h;
                boxes += 1;
                let on = p.radial_interval_on_zero_set(q, &b);
                let all = p.radial_interval(q, &b);
                for x in zero_points(p, &b, &mut rng, 20) {
                    let r = (x - q).dot(p.gradient(x));
                    let slack = 1e-12 * (1.0 + r.abs()) + 1e-9 * h * p.gradient(x).length();
                    assert!(
                        on.lo() - slack <= r && r <= on.hi() + slack,
                        "{r} outside {on:?} at {x} (box {b:?}, q {q})"
                    );
                    checked += 1;
                }
                tighter += usize::from(on.hi() - on.lo() < 0.5 * (all.hi() - all.lo()));
            }
        }
        assert!(checked > 800, "{checked}");
        // Much tighter on most boxes (all but the largest ones).
        assert!(2 * tighter > boxes, "{tighter} of {boxes}");
    }

    #[test]
    fn simple_roots_are_counted_and_isolated() {
        let p = from_roots(&[0.25, 0.5, 0.75, 2.0]);
        let iso = p.isolate_roots().unwrap();
        assert_eq!(iso.len(), 3);
        for (&r, [a, b]) in [0.25, 0.5, 0.75].iter().zip(&iso) {
            assert!(*a < r && r < *b, "{r} in [{a}, {b}]");
        }
        assert_eq!(from_roots(&[-1.0, 3.0]).count_roots(), RootCount::Exact(0));
        // A sphere crossed twice along x: refined crossings at the surface.
        let s = Poly3::quadric(
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            DVec3::ZERO,
            -1.0,
        );
        let t = s
            .crossings(DVec3::new(-2.0, 0.0, 0.0), DVec3::new(2.0, 0.0, 0.0), 1e-12)
            .unwrap();
        assert_eq!(t.len(), 2);
        assert!(
            (t[0] - 0.25).abs() < 1e-11 && (t[1] - 0.75).abs() < 1e-11,
            "{t:?}"
        );
        assert_eq!(
            from_roots(&[0.5 - 1e-7, 0.5 + 1e-7]).count_roots(),
            RootCount::Exact(2)
        );
        // 0.25 - 1e-18 rounds to 0.25: in floating point this is a double root.
        assert_eq!(
            from_roots(&[0.5 - 1e-9, 0.5 + 1e-9]).count_roots(),
            RootCount::Unresolved
        );
    }

    #[test]
    fn tangency_and_endpoint_roots_are_unresolved() {
        assert_eq!(from_roots(&[0.3, 0.3]).count_roots(), RootCount::Unresolved);
        assert_eq!(from_roots(&[0.0, 0.6]).count_roots(), RootCount::Unresolved);
        assert_eq!(upoly(&[0.0]).count_roots(), RootCount::Unresolved);
        assert_eq!(upoly(&[1.0]).count_roots(), RootCount::Exact(0));
    }

    #[test]
    fn restriction_matches_evaluation() {
        let p = Poly3::new([
            (1.0, [2, 0, 0]),
            (-2.0, [1, 1, 1]),
            (0.5, [0, 0, 4]),
            (-0.3, [0, 0, 0]),
        ])
        .unwrap();
        let (a, b) = (DVec3::new(-0.4, 0.3, 0.9), DVec3::new(1.1, -0.7, 0.2));
        let u = p.restrict(a, b);
        for t in [0.0, 0.1, 0.5, 0.77, 1.0] {
            let exact = p.value(a + t * (b - a));
            let enc = u.eval(t);
            assert!(
                (enc.mid() - exact).abs() < 1e-12,
                "t {t}: {enc:?} vs {exact}"
            );
        }
        assert!(Poly3::new([(1.0, [5, 0, 0])]).is_err());
        assert!(Poly3::new([(f64::NAN, [1, 0, 0])]).is_err());
        assert_eq!(
            Poly3::new([(1.0, [1, 0, 0]), (-1.0, [1, 0, 0])]).unwrap(),
            Poly3::default()
        );
    }
}
