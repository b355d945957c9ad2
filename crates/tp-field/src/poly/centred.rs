//! The centred (Taylor) form of a [`Poly3`] about a box centre, in
//! outward-rounded interval arithmetic: tight enclosures of the polynomial
//! and of its radial derivative on small boxes.

use glam::DVec3;

use super::Poly3;
use crate::Interval;

impl Poly3 {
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
