//! Tests of [`Poly3`] and [`UPoly`].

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
fn zero_points(p: &Poly3, b: &crate::Aabb, rng: &mut crate::testing::Rng, n: usize) -> Vec<DVec3> {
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
