//! Certified root counts against independent oracles: products of planes
//! (roots known in closed form), dense sampling with bisection, and the
//! closed-form line-sphere intersection.

use proptest::prelude::*;
use tp_field::testing::Rng;
use tp_field::{DVec3, Poly3, RootCount};

fn v3() -> impl Strategy<Value = DVec3> {
    [-2.0f64..2.0, -2.0f64..2.0, -2.0f64..2.0].prop_map(DVec3::from_array)
}

/// The product of the planes `n_k . p - d_k`.
fn product(planes: &[(DVec3, f64)]) -> Poly3 {
    planes.iter().fold(Poly3::constant(1.0), |acc, &(n, d)| {
        acc.mul(&Poly3::linear(n, -d)).unwrap()
    })
}

/// Where the plane meets the line `a + t (b - a)`.
fn plane_root(n: DVec3, d: f64, a: DVec3, b: DVec3) -> Option<f64> {
    let den = n.dot(b - a);
    (den != 0.0).then(|| (d - n.dot(a)) / den)
}

/// Whether the product of planes is far from zero (relative to the size of
/// its factors, 1e-12) at both ends of the segment and midway between every
/// two consecutive roots in (0, 1): then nothing but rounding far below
/// that can make its roots hard to certify.
fn well_conditioned(planes: &[(DVec3, f64)], a: DVec3, b: DVec3, roots: &[f64]) -> bool {
    let d = b - a;
    let value = |t: f64| {
        planes
            .iter()
            .map(|&(n, off)| (n.dot(a + t * d) - off).abs())
            .product::<f64>()
    };
    let scale: f64 = planes
        .iter()
        .map(|&(n, off)| n.length() * (a.length() + d.length()) + off.abs())
        .product();
    let mut inside: Vec<f64> = roots
        .iter()
        .copied()
        .filter(|&t| t > 0.0 && t < 1.0)
        .collect();
    inside.sort_by(f64::total_cmp);
    let mut probes = vec![0.0, 1.0];
    probes.extend(inside.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    probes.iter().all(|&t| value(t) > 1e-12 * scale)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Up to four planes: the count is the number of plane roots in (0, 1),
    /// whenever the polynomial stays well away from zero between its roots
    /// and at the ends, relative to the size of its terms (otherwise the
    /// answer may honestly be Unresolved, but never wrong).
    #[test]
    fn products_of_planes(a in v3(), b in v3(), planes in proptest::collection::vec((v3(), -1.0f64..1.0), 1..5)) {
        let poly = product(&planes);
        let mut roots: Vec<f64> = planes.iter().filter_map(|&(n, d)| plane_root(n, d, a, b)).collect();
        roots.sort_by(f64::total_cmp);
        let inside = roots.iter().filter(|&&t| t > 0.0 && t < 1.0).count();
        let separated = well_conditioned(&planes, a, b, &roots);
        match poly.count_crossings(a, b) {
            RootCount::Exact(n) => prop_assert_eq!(n, inside, "roots {:?}", roots),
            RootCount::Unresolved => prop_assert!(!separated, "well-separated roots {:?} unresolved", roots),
        }
    }

    /// A squared plane touches the segment without crossing: a double root
    /// is never counted as one or two crossings.
    #[test]
    fn tangency_is_unresolved(a in v3(), b in v3(), n in v3(), t in 0.05f64..0.95) {
        prop_assume!(n.dot(b - a).abs() > 1e-3);
        let d = n.dot(a + t * (b - a));
        let poly = product(&[(n, d), (n, d)]);
        prop_assert_eq!(poly.count_crossings(a, b), RootCount::Unresolved);
    }

    /// Two planes crossing the segment `delta` apart: two crossings, or
    /// Unresolved when they are too close to tell from a double root.
    #[test]
    fn near_double_roots(a in v3(), b in v3(), n in v3(), t in 0.1f64..0.9, e in 2.0f64..14.0) {
        prop_assume!(n.dot(b - a).abs() > 1e-2);
        let delta = 10f64.powf(-e);
        let d1 = n.dot(a + t * (b - a));
        let d2 = n.dot(a + (t + delta) * (b - a));
        prop_assume!(d1 != d2);
        let poly = product(&[(n, d1), (n, d2)]);
        let planes = [(n, d1), (n, d2)];
        let roots = [t, t + delta];
        match poly.count_crossings(a, b) {
            RootCount::Exact(k) => prop_assert_eq!(k, 2),
            RootCount::Unresolved => prop_assert!(
                !well_conditioned(&planes, a, b, &roots),
                "delta {} unresolved", delta
            ),
        }
    }
}

/// Sign changes of the float polynomial on a dense sampling, each refined
/// by bisection: a lower bound with the right parity for simple roots.
fn brute_force(poly: &Poly3, a: DVec3, b: DVec3, n: usize) -> usize {
    let f = |t: f64| poly.value(a + t * (b - a));
    let mut count = 0;
    let mut prev = f(0.0);
    for i in 1..=n {
        let t = i as f64 / n as f64;
        let v = f(t);
        if (prev < 0.0) != (v < 0.0) {
            count += 1;
        }
        prev = v;
    }
    count
}

#[test]
fn random_quartics_against_dense_sampling() {
    let mut rng = Rng::new(11);
    let (mut exact, mut unresolved) = (0, 0);
    for _ in 0..3000 {
        let terms: Vec<(f64, [u32; 3])> = (0..8)
            .map(|_| {
                let e = [(rng.next_u64() % 3) as u32, (rng.next_u64() % 3) as u32, 0];
                let k = (rng.next_u64() % (5 - (e[0] + e[1]).min(4) as u64)) as u32;
                (rng.range(-1.0, 1.0), [e[0], e[1], k.min(4 - e[0] - e[1])])
            })
            .collect();
        let poly = Poly3::new(terms).unwrap();
        let a = DVec3::new(
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
        );
        let b = DVec3::new(
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
        );
        let seen = brute_force(&poly, a, b, 4096);
        match poly.count_crossings(a, b) {
            RootCount::Exact(n) => {
                exact += 1;
                assert!(
                    n >= seen && (n - seen) % 2 == 0,
                    "count {n}, sampling saw {seen}"
                );
                // Each isolating interval brackets a sign change.
                let iso = poly.restrict(a, b).isolate_roots().unwrap();
                assert_eq!(iso.len(), n);
                for [t0, t1] in iso {
                    let (v0, v1) = (poly.value(a + t0 * (b - a)), poly.value(a + t1 * (b - a)));
                    assert!(
                        v0 * v1 <= 0.0 || v0.abs() < 1e-12 || v1.abs() < 1e-12,
                        "[{t0}, {t1}]: {v0} {v1}"
                    );
                }
            }
            RootCount::Unresolved => unresolved += 1,
        }
    }
    assert!(
        exact > 2900,
        "only {exact} certified, {unresolved} unresolved"
    );
}

#[test]
fn sphere_crossings_match_closed_form() {
    let mut rng = Rng::new(3);
    let s = tp_field::Sphere { radius: 1.0 };
    let patch = &s.patches()[0];
    for _ in 0..5000 {
        let a = DVec3::new(
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
        );
        let b = DVec3::new(
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
        );
        // |a + t d|^2 = 1: a quadratic in t.
        let d = b - a;
        let (qa, qb, qc) = (d.dot(d), 2.0 * a.dot(d), a.dot(a) - 1.0);
        let disc = qb * qb - 4.0 * qa * qc;
        let expected = if disc <= 0.0 {
            0
        } else {
            let s = disc.sqrt();
            [(-qb - s) / (2.0 * qa), (-qb + s) / (2.0 * qa)]
                .iter()
                .filter(|&&t| t > 0.0 && t < 1.0)
                .count()
        };
        match patch.count_crossings(a, b) {
            RootCount::Exact(n) => assert_eq!(n, expected, "{a} {b}"),
            RootCount::Unresolved => {
                assert!(disc.abs() < 1e-9 || qc.abs() < 1e-9 || (qa + qb + qc).abs() < 1e-9)
            }
        }
    }
}
