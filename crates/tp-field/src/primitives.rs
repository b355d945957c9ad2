//! Primitive solids as plain data at the origin (axis z where there is one).
//!
//! Each has an exact (or, for the ellipsoid, a conservative 1-Lipschitz)
//! signed distance `value`, an enclosing `interval` and an analytic
//! `gradient`, all three from one formula (see `num.rs`), plus its
//! *algebraic patches*: polynomials whose zero sets cover its boundary,
//! handed out as [`Piece`]s for exact crossing counts. Place primitives with
//! [`crate::Transformed`].

use glam::DVec3;

use crate::field::{Piece, PieceSurface, Surface};
use crate::num::{gradient_of, interval_of, Num};
use crate::poly::Poly3;
use crate::{Aabb, Interval, ScalarField};

fn pad(b: Aabb) -> Aabb {
    // Bounds computed in floating point, widened so the solid is surely in.
    b.padded(1e-12 * (1.0 + b.min.abs().max(b.max.abs()).max_element()))
}

fn sym(h: DVec3) -> Aabb {
    pad(Aabb::new(-h, h))
}

fn push_patches(patches: Vec<Poly3>, b: &Aabb, out: &mut Vec<Piece>) {
    for poly in patches {
        if poly.interval(b).contains_zero() {
            out.push(Piece {
                surface: PieceSurface::Algebraic(poly),
                to_local: glam::DAffine3::IDENTITY,
                flipped: false,
            });
        }
    }
}

const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
const XY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]];

/// `x^2 + y^2 - r2`: the side of a cylinder around z.
fn z_cylinder(r2: f64) -> Poly3 {
    Poly3::quadric(XY, DVec3::ZERO, -r2)
}

/// `x^2 + y^2 + (z - cz)^2 - r2`: a sphere centred on the z axis.
fn z_ball(cz: f64, r2: f64) -> Poly3 {
    Poly3::quadric(IDENTITY, DVec3::new(0.0, 0.0, -2.0 * cz), cz * cz - r2)
}

fn hypot2<N: Num>(x: N, y: N) -> N {
    (x.square() + y.square()).sqrt()
}

macro_rules! primitive {
    ($t:ty, $lip:expr) => {
        primitive!($t, $lip, false);
    };
    ($t:ty, $lip:expr, $distance:expr) => {
        impl ScalarField for $t {
            fn value(&self, p: DVec3) -> f64 {
                self.eval(p.x, p.y, p.z)
            }
            fn interval(&self, b: &Aabb) -> Interval {
                interval_of(|x, y, z| self.eval(x, y, z), b)
            }
            fn gradient(&self, p: DVec3) -> DVec3 {
                gradient_of(|x, y, z| self.eval(x, y, z), p)
            }
            fn values(&self, points: &[DVec3], out: &mut [f64]) {
                assert!(out.len() >= points.len(), "output slice too short");
                for (o, p) in out.iter_mut().zip(points) {
                    *o = self.eval(p.x, p.y, p.z);
                }
            }
            fn lipschitz(&self) -> Option<f64> {
                $lip
            }
            fn is_distance_outside(&self) -> bool {
                $distance
            }
            fn bounds(&self) -> Option<Aabb> {
                self.solid_bounds()
            }
            fn surface(&self) -> Option<&dyn Surface> {
                Some(self)
            }
        }

        impl Surface for $t {
            fn pieces(&self, b: &Aabb, out: &mut Vec<Piece>) -> bool {
                push_patches(self.patches(), b, out);
                true
            }
        }
    };
}

/// The half-space `normal . p <= offset`: signed distance
/// `n . p - offset` with `n = normal / |normal|`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// Outward normal (need not be unit length; must not be zero).
    pub normal: DVec3,
    /// Distance of the plane from the origin along the unit normal.
    pub offset: f64,
}

impl Plane {
    fn unit(&self) -> DVec3 {
        self.normal / self.normal.length()
    }
    fn eval<N: Num>(&self, x: N, y: N, z: N) -> N {
        let n = self.unit();
        x * N::cst(n.x) + y * N::cst(n.y) + z * N::cst(n.z) - N::cst(self.offset)
    }
    fn solid_bounds(&self) -> Option<Aabb> {
        None
    }
    /// `n . p - offset`.
    #[must_use]
    pub fn patches(&self) -> Vec<Poly3> {
        vec![Poly3::linear(self.unit(), -self.offset)]
    }
}
primitive!(Plane, Some(1.0));

/// A ball of `radius` centred at the origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// Radius.
    pub radius: f64,
}

impl Sphere {
    fn eval<N: Num>(&self, x: N, y: N, z: N) -> N {
        (x.square() + y.square() + z.square()).sqrt() - N::cst(self.radius)
    }
    fn solid_bounds(&self) -> Option<Aabb> {
        Some(sym(DVec3::splat(self.radius)))
    }
    /// `x^2 + y^2 + z^2 - r^2`.
    #[must_use]
    pub fn patches(&self) -> Vec<Poly3> {
        vec![z_ball(0.0, self.radius * self.radius)]
    }
}
primitive!(Sphere, Some(1.0), true);

/// An axis-aligned ellipsoid with semi-axes `radii`.
///
/// Its field `min(radii) * (|p / radii| - 1)` is not the exact distance but
/// is 1-Lipschitz, has exactly the ellipsoid as zero set and never exceeds
/// the true distance in magnitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipsoid {
    /// Semi-axes along x, y, z.
    pub radii: DVec3,
}

impl Ellipsoid {
    fn eval<N: Num>(&self, x: N, y: N, z: N) -> N {
        let r = self.radii;
        let q = (x * N::cst(1.0 / r.x)).square()
            + (y * N::cst(1.0 / r.y)).square()
            + (z * N::cst(1.0 / r.z)).square();
        (q.sqrt() - N::cst(1.0)) * N::cst(r.min_element())
    }
    fn solid_bounds(&self) -> Option<Aabb> {
        Some(sym(self.radii))
    }
    /// `(x/a)^2 + (y/b)^2 + (z/c)^2 - 1`.
    #[must_use]
    pub fn patches(&self) -> Vec<Poly3> {
        let d = DVec3::ONE / (self.radii * self.radii);
        vec![Poly3::quadric(
            [[d.x, 0.0, 0.0], [0.0, d.y, 0.0], [0.0, 0.0, d.z]],
            DVec3::ZERO,
            -1.0,
        )]
    }
}
primitive!(Ellipsoid, Some(1.0));

/// An axis-aligned box of edge lengths `size`, centred at the origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cuboid {
    /// Edge lengths along x, y, z.
    pub size: DVec3,
}

impl Cuboid {
    pub(crate) fn eval<N: Num>(&self, x: N, y: N, z: N) -> N {
        let h = 0.5 * self.size;
        let qx = x.abs() - N::cst(h.x);
        let qy = y.abs() - N::cst(h.y);
        let qz = z.abs() - N::cst(h.z);
        let zero = N::cst(0.0);
        let outside =
            (qx.max(zero).square() + qy.max(zero).square() + qz.max(zero).square()).sqrt();
        outside + qx.max(qy.max(qz)).min(zero)
    }
    fn solid_bounds(&self) -> Option<Aabb> {
        Some(sym(0.5 * self.size))
    }
    /// The six face planes `+-x - h`, `+-y - h`, `+-z - h`.
    #[must_use]
    pub fn patches(&self) -> Vec<Poly3> {
        let h = 0.5 * self.size;
        let mut v = Vec::with_capacity(6);
        for axis in 0..3 {
            for s in [1.0, -1.0] {
                let mut n = DVec3::ZERO;
                n[axis] = s;
                v.push(Poly3::linear(n, -h[axis]));
            }
        }
        v
    }
}
primitive!(Cuboid, Some(1.0), true);

/// A capped cylinder of `radius` around z, from `-height/2` to `height/2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    /// Radius.
    pub radius: f64,
    /// Length along z.
    pub height: f64,
}

impl Cylinder {
    fn eval<N: Num>(&self, x: N, y: N, z: N) -> N {
        let zero = N::cst(0.0);
        let dx = hypot2(x, y) - N::cst(self.radius);
        let dz = z.abs() - N::cst(0.5 * self.height);
        (dx.max(zero).square() + dz.max(zero).square()).sqrt() + dx.max(dz).min(zero)
    }
    fn solid_bounds(&self) -> Option<Aabb> {
        Some(sym(DVec3::new(self.radius, self.radius, 0.5 * self.height)))
    }
    /// The side `x^2 + y^2 - r^2` and the caps `+-z - h/2`.
    #[must_use]
    pub fn patches(&self) -> Vec<Poly3> {
        let c = 0.5 * self.height;
        vec![
            z_cylinder(self.radius * self.radius),
            Poly3::linear(DVec3::Z, -c),
            Poly3::linear(-DVec3::Z, -c),
        ]
    }
}
primitive!(Cylinder, Some(1.0), true);

/// A capped cone around z: base disk of `radius` at `z = -height/2`, apex
/// at `z = height/2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    /// Base radius.
    pub radius: f64,
    /// Distance from base to apex.
    pub height: f64,
}

impl Cone {
    fn eval<N: Num>(&self, x: N, y: N, z: N) -> N {
        // In the meridian half-plane (rho, z) the cone is the triangle
        // apex (0, c), corner (r, -c), base centre (0, -c); its mirror image
        // makes the axis no boundary, so the distance is the 2D one.
        let (r, c) = (self.radius, 0.5 * self.height);
        let rho = hypot2(x, y);
        // Slanted edge from A = (0, c) to B = (r, -c).
        let (bx, bz) = (r, -2.0 * c);
        let inv = 1.0 / (bx * bx + bz * bz);
        let (px, pz) = (rho, z - N::cst(c));
        let t = ((px * N::cst(bx) + pz * N::cst(bz)) * N::cst(inv)).clamp(0.0, 1.0);
        let d_slant = (px - t * N::cst(bx)).square() + (pz - t * N::cst(bz)).square();
        // Base edge from (0, -c) to (r, -c).
        let d_base = (rho - rho.clamp(0.0, r)).square() + (z + N::cst(c)).square();
        let d = d_slant.min(d_base).sqrt();
        let len = (self.height * self.height + r * r).sqrt();
        let slant = (rho * N::cst(self.height) + (z - N::cst(c)) * N::cst(r)) * N::cst(1.0 / len);
        let base = -(z + N::cst(c));
        N::signed_by(d, slant.max(base))
    }
    fn solid_bounds(&self) -> Option<Aabb> {
        Some(sym(DVec3::new(self.radius, self.radius, 0.5 * self.height)))
    }
    /// The side `x^2 + y^2 - (r/h)^2 (h/2 - z)^2` (a double cone: the upper
    /// nappe is no boundary, which the whole field's sign tells) and the base
    /// plane `-z - h/2`.
    #[must_use]
    pub fn patches(&self) -> Vec<Poly3> {
        let k2 = (self.radius / self.height).powi(2);
        let c = 0.5 * self.height;
        vec![
            Poly3::quadric(
                [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -k2]],
                DVec3::new(0.0, 0.0, 2.0 * k2 * c),
                -k2 * c * c,
            ),
            Poly3::linear(-DVec3::Z, -c),
        ]
    }
}
primitive!(Cone, Some(1.0), true);

/// A capsule: the points within `radius` of the segment from
/// `(0, 0, -height/2)` to `(0, 0, height/2)` (so its total length is
/// `height + 2 radius`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capsule {
    /// Radius.
    pub radius: f64,
    /// Length of the axis segment (between the two cap centres).
    pub height: f64,
}

impl Capsule {
    fn eval<N: Num>(&self, x: N, y: N, z: N) -> N {
        let c = 0.5 * self.height;
        let dz = z - z.clamp(-c, c);
        (x.square() + y.square() + dz.square()).sqrt() - N::cst(self.radius)
    }
    fn solid_bounds(&self) -> Option<Aabb> {
        Some(sym(DVec3::new(
            self.radius,
            self.radius,
            0.5 * self.height + self.radius,
        )))
    }
    /// The side `x^2 + y^2 - r^2` and the two cap spheres; of height 0
    /// (a ball), the ball alone.
    #[must_use]
    pub fn patches(&self) -> Vec<Poly3> {
        let (r2, c) = (self.radius * self.radius, 0.5 * self.height);
        if c == 0.0 {
            return vec![z_ball(0.0, r2)];
        }
        vec![z_cylinder(r2), z_ball(c, r2), z_ball(-c, r2)]
    }
}
primitive!(Capsule, Some(1.0), true);

/// A torus around z: tube centre circle of radius `major` in the xy plane,
/// tube radius `minor`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Torus {
    /// Radius of the tube's centre circle.
    pub major: f64,
    /// Radius of the tube.
    pub minor: f64,
}

impl Torus {
    fn eval<N: Num>(&self, x: N, y: N, z: N) -> N {
        hypot2(hypot2(x, y) - N::cst(self.major), z) - N::cst(self.minor)
    }
    fn solid_bounds(&self) -> Option<Aabb> {
        let o = self.major + self.minor;
        Some(sym(DVec3::new(o, o, self.minor)))
    }
    /// The quartic `(|p|^2 + R^2 - r^2)^2 - 4 R^2 (x^2 + y^2)`.
    #[must_use]
    pub fn patches(&self) -> Vec<Poly3> {
        let (r2, s2) = (self.major * self.major, self.minor * self.minor);
        // |p|^2 + R^2 - r^2, squared, minus 4 R^2 (x^2 + y^2).
        let inner = z_ball(0.0, s2 - r2);
        let sq = inner.mul(&inner).expect("degree 4");
        vec![sq.add(&z_cylinder(0.0).scale(-4.0 * r2))]
    }
}
primitive!(Torus, Some(1.0), true);

/// The general quadric `p^T A p + b . p + c <= 0`. Not a distance; no
/// Lipschitz constant and no bounds are claimed.
#[derive(Clone, Debug, PartialEq)]
pub struct Quadric {
    poly: Poly3,
}

impl Quadric {
    /// The quadric with matrix `a` (rows; only its symmetric part matters),
    /// linear part `b` and constant `c`.
    #[must_use]
    pub fn new(a: [[f64; 3]; 3], b: DVec3, c: f64) -> Self {
        Quadric {
            poly: Poly3::quadric(a, b, c),
        }
    }
    /// Its polynomial.
    #[must_use]
    pub fn poly(&self) -> &Poly3 {
        &self.poly
    }
    fn eval<N: Num>(&self, x: N, y: N, z: N) -> N {
        self.poly.eval(x, y, z)
    }
    fn solid_bounds(&self) -> Option<Aabb> {
        quadric_bounds(&self.poly)
    }
    /// The quadric itself.
    #[must_use]
    pub fn patches(&self) -> Vec<Poly3> {
        vec![self.poly.clone()]
    }
}
primitive!(Quadric, None);

/// A trivariate polynomial of total degree <= 4, `<= 0` inside: the
/// low-degree algebraic primitive. Not a distance.
#[derive(Clone, Debug, PartialEq)]
pub struct Polynomial {
    /// The polynomial.
    pub poly: Poly3,
}

impl Polynomial {
    fn eval<N: Num>(&self, x: N, y: N, z: N) -> N {
        self.poly.eval(x, y, z)
    }
    fn solid_bounds(&self) -> Option<Aabb> {
        quadric_bounds(&self.poly)
    }
    /// The polynomial itself.
    #[must_use]
    pub fn patches(&self) -> Vec<Poly3> {
        vec![self.poly.clone()]
    }
}
primitive!(Polynomial, None);

/// The bounds of `{p <= 0}` for a polynomial of degree at most 2 whose
/// quadratic part is positive definite (an ellipsoid, or nothing), with a
/// relative margin for rounding; `None` otherwise (unbounded, or not
/// known). With `x0` the centre (where the gradient vanishes) and `k =
/// -p(x0)`, the solid is `(x - x0)^T S (x - x0) <= k`, whose half-width
/// along axis `i` is `sqrt(k (S^-1)_ii)`.
fn quadric_bounds(p: &Poly3) -> Option<Aabb> {
    if p.degree() > 2 {
        return None;
    }
    let mut s = nalgebra::Matrix3::<f64>::zeros();
    let mut b = nalgebra::Vector3::<f64>::zeros();
    let mut c = 0.0;
    for &(k, e) in p.terms() {
        let e = e.map(|x| x as usize);
        match e[0] + e[1] + e[2] {
            0 => c += k,
            1 => b[e.iter().position(|&x| x == 1)?] += k,
            _ => {
                // x_i x_j (i != j) is split over S_ij and S_ji; x_i^2 is S_ii.
                let axes: Vec<usize> = (0..3).flat_map(|i| std::iter::repeat_n(i, e[i])).collect();
                let (i, j) = (axes[0], axes[1]);
                if i == j {
                    s[(i, i)] += k;
                } else {
                    s[(i, j)] += 0.5 * k;
                    s[(j, i)] += 0.5 * k;
                }
            }
        }
    }
    let eig = nalgebra::SymmetricEigen::new(s);
    let (lo, hi) = (eig.eigenvalues.min(), eig.eigenvalues.max());
    if !(lo > 1e-9 * hi && lo.is_finite() && hi.is_finite()) {
        return None;
    }
    let inv = s.try_inverse()?;
    let x0 = -0.5 * inv * b;
    let k = -((x0.transpose() * s * x0)[0] + b.dot(&x0) + c);
    if !k.is_finite() {
        return None;
    }
    if k < 0.0 {
        return Some(Aabb::EMPTY);
    }
    let centre = DVec3::new(x0[0], x0[1], x0[2]);
    let half = DVec3::new(
        (k * inv[(0, 0)]).max(0.0).sqrt(),
        (k * inv[(1, 1)]).max(0.0).sqrt(),
        (k * inv[(2, 2)]).max(0.0).sqrt(),
    );
    // Rounding of the eigen-decomposition and the inverse: a margin of
    // 1e-6 of the size (and of the centre's magnitude).
    let margin = 1e-6 * (half.max_element() + centre.abs().max_element()) + 1e-300;
    let b = Aabb::new(centre - half, centre + half).padded(margin);
    (b.min.is_finite() && b.max.is_finite()).then_some(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_distances_at_known_points() {
        let s = Sphere { radius: 2.0 };
        assert_eq!(s.value(DVec3::new(0.0, 3.0, 0.0)), 1.0);
        let b = Cuboid {
            size: DVec3::new(2.0, 4.0, 6.0),
        };
        assert_eq!(b.value(DVec3::ZERO), -1.0);
        assert!((b.value(DVec3::new(2.0, 3.0, 0.0)) - 2f64.sqrt()).abs() < 1e-15);
        let c = Cylinder {
            radius: 1.0,
            height: 2.0,
        };
        assert_eq!(c.value(DVec3::new(0.0, 0.0, 3.0)), 2.0);
        assert_eq!(c.value(DVec3::new(3.0, 0.0, 0.0)), 2.0);
        let t = Torus {
            major: 2.0,
            minor: 0.5,
        };
        assert_eq!(t.value(DVec3::new(2.0, 0.0, 0.0)), -0.5);
        assert_eq!(t.value(DVec3::ZERO), 1.5);
        let k = Capsule {
            radius: 0.5,
            height: 2.0,
        };
        assert_eq!(k.value(DVec3::new(0.0, 0.0, 2.5)), 1.0);
        let cone = Cone {
            radius: 1.0,
            height: 2.0,
        };
        assert!(
            (cone.value(DVec3::new(0.0, 0.0, 2.0)) - 1.0).abs() < 1e-15,
            "above the apex"
        );
        assert!(
            (cone.value(DVec3::new(0.0, 0.0, -2.0)) - 1.0).abs() < 1e-15,
            "below the base"
        );
        assert!(cone.value(DVec3::new(0.0, 0.0, 0.0)) < 0.0);
        let p = Plane {
            normal: DVec3::new(0.0, 0.0, 2.0),
            offset: 1.0,
        };
        assert_eq!(p.value(DVec3::new(5.0, 5.0, 3.0)), 2.0);
    }

    #[test]
    fn patches_vanish_on_the_surface() {
        let t = Torus {
            major: 2.0,
            minor: 0.5,
        };
        let q = t.patches();
        for p in [
            DVec3::new(2.5, 0.0, 0.0),
            DVec3::new(0.0, -1.5, 0.0),
            DVec3::new(2.0, 0.0, 0.5),
        ] {
            assert!(t.value(p).abs() < 1e-15);
            assert!(q[0].value(p).abs() < 1e-12, "{p}");
        }
        let cone = Cone {
            radius: 1.0,
            height: 2.0,
        };
        let side = &cone.patches()[0];
        assert!(side.value(DVec3::new(0.5, 0.0, 0.0)).abs() < 1e-15);
        assert!(side.value(DVec3::new(0.0, 0.0, 0.0)) < 0.0);
    }
}
