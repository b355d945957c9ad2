//! Tests of the maximum-margin LP against oracles that do not use it:
//! exhaustive vertex enumeration, closed-form answers, and named degenerate
//! inputs.

use proptest::prelude::*;
use tp_octree::lp::{
    max_margin_2d, max_margin_3d, star_point, star_point_2d, HalfPlane, HalfSpace, LpError,
    MarginStatus, Side,
};
use tp_octree::{DVec2, DVec3};

// ---------------------------------------------------------------------------
// Oracle: the optimum of maximize delta s.t. a_i.x + |a_i| delta <= b_i,
// lo <= x <= hi is attained at a vertex of that polyhedron (it is pointed as
// soon as one constraint has a nonzero normal, and bounded above in delta).
// Enumerate every choice of k = d + 1 rows (constraints and box sides),
// solve the k x k system, keep vertices that are feasible to 1e-9, and score
// each by the margin recomputed at the vertex: the best score is the optimum.
// ---------------------------------------------------------------------------

/// Solves the `k x k` system by Gaussian elimination with partial pivoting;
/// `None` if (numerically) singular.
fn solve_system(k: usize, mut m: [[f64; 5]; 4]) -> Option<[f64; 4]> {
    for col in 0..k {
        let piv = (col..k).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))?;
        if m[piv][col].abs() < 1e-10 {
            return None;
        }
        m.swap(col, piv);
        let pivot_row = m[col];
        for (r, row) in m.iter_mut().enumerate().take(k) {
            if r != col {
                let f = row[col] / pivot_row[col];
                for (x, &y) in row.iter_mut().zip(&pivot_row).skip(col).take(k + 1 - col) {
                    *x -= f * y;
                }
            }
        }
    }
    let mut x = [0.0; 4];
    for (r, xr) in x.iter_mut().enumerate().take(k) {
        *xr = m[r][k] / m[r][r];
    }
    Some(x)
}

/// True margin of `x` (first `d` entries) over the usable constraints.
fn margin_at(d: usize, cons: &[([f64; 3], f64)], x: &[f64; 4]) -> f64 {
    cons.iter()
        .filter(|(a, _)| a[..d].iter().any(|v| *v != 0.0))
        .map(|(a, b)| {
            let dot: f64 = (0..d).map(|q| a[q] * x[q]).sum();
            let len = (0..d).map(|q| a[q] * a[q]).sum::<f64>().sqrt();
            (b - dot) / len
        })
        .fold(f64::INFINITY, f64::min)
}

/// Brute-force optimum margin; `None` if no constraint is usable.
fn oracle(d: usize, cons: &[([f64; 3], f64)], lo: [f64; 3], hi: [f64; 3]) -> Option<f64> {
    let k = d + 1;
    let mut rows: Vec<([f64; 4], f64)> = Vec::new();
    for (a, b) in cons {
        if a[..d].iter().all(|v| *v == 0.0) {
            continue;
        }
        let len = (0..d).map(|q| a[q] * a[q]).sum::<f64>().sqrt();
        let mut g = [0.0; 4];
        g[..d].copy_from_slice(&a[..d]);
        g[d] = len;
        rows.push((g, *b));
    }
    if rows.is_empty() {
        return None;
    }
    for q in 0..d {
        let mut g = [0.0; 4];
        g[q] = 1.0;
        rows.push((g, hi[q]));
        g[q] = -1.0;
        rows.push((g, -lo[q]));
    }
    let n = rows.len();
    let mut best = f64::NEG_INFINITY;
    let mut idx = [0usize; 4];
    // Iterate over all k-subsets of 0..n.
    fn rec(
        start: usize,
        depth: usize,
        k: usize,
        n: usize,
        idx: &mut [usize; 4],
        visit: &mut dyn FnMut(&[usize]),
    ) {
        if depth == k {
            visit(&idx[..k]);
            return;
        }
        for i in start..n {
            idx[depth] = i;
            rec(i + 1, depth + 1, k, n, idx, visit);
        }
    }
    let mut visit = |sel: &[usize]| {
        let mut m = [[0.0; 5]; 4];
        for (r, &i) in sel.iter().enumerate() {
            m[r][..k].copy_from_slice(&rows[i].0[..k]);
            m[r][k] = rows[i].1;
        }
        let Some(x) = solve_system(k, m) else { return };
        let feasible = rows.iter().all(|(g, h)| {
            let s: f64 = (0..k).map(|q| g[q] * x[q]).sum();
            s <= h + 1e-9 * (1.0 + h.abs())
        });
        if feasible {
            let mut p = x;
            for q in 0..d {
                p[q] = p[q].clamp(lo[q], hi[q]);
            }
            best = best.max(margin_at(d, cons, &p));
        }
    };
    rec(0, 0, k, n, &mut idx, &mut visit);
    Some(best)
}

fn planes2(cons: &[([f64; 3], f64)]) -> Vec<HalfPlane> {
    cons.iter()
        .map(|(a, b)| HalfPlane::new(DVec2::new(a[0], a[1]), *b))
        .collect()
}

fn planes3(cons: &[([f64; 3], f64)]) -> Vec<HalfSpace> {
    cons.iter()
        .map(|(a, b)| HalfSpace::new(DVec3::from_array(*a), *b))
        .collect()
}

/// Checks the solver against the oracle and the always-true invariants.
fn check(
    d: usize,
    cons: &[([f64; 3], f64)],
    lo: [f64; 3],
    hi: [f64; 3],
) -> Result<(), TestCaseError> {
    let (point, delta, status, ignored) = if d == 2 {
        let m = max_margin_2d(
            &planes2(cons),
            DVec2::new(lo[0], lo[1]),
            DVec2::new(hi[0], hi[1]),
        )
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
        (
            [m.point.x, m.point.y, 0.0, 0.0],
            m.delta,
            m.status,
            m.ignored,
        )
    } else {
        let m = max_margin_3d(&planes3(cons), DVec3::from_array(lo), DVec3::from_array(hi))
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        (
            [m.point.x, m.point.y, m.point.z, 0.0],
            m.delta,
            m.status,
            m.ignored,
        )
    };
    for q in 0..d {
        prop_assert!(
            point[q] >= lo[q] && point[q] <= hi[q],
            "point {point:?} outside box"
        );
    }
    prop_assert!(!delta.is_nan());
    let zero = cons
        .iter()
        .filter(|(a, _)| a[..d].iter().all(|v| *v == 0.0))
        .count();
    prop_assert_eq!(ignored, zero);
    match oracle(d, cons, lo, hi) {
        None => {
            prop_assert_eq!(status, MarginStatus::Unconstrained);
            prop_assert_eq!(delta, f64::INFINITY);
        }
        Some(best) => {
            // The reported delta is the true margin at the reported point.
            prop_assert_eq!(delta.to_bits(), margin_at(d, cons, &point).to_bits());
            let scale = 1.0 + best.abs();
            prop_assert!(
                (delta - best).abs() <= 1e-9 * scale,
                "solver {delta} oracle {best} (diff {:e})",
                delta - best
            );
            let expect = if delta >= 0.0 {
                MarginStatus::Feasible
            } else {
                MarginStatus::Infeasible
            };
            prop_assert_eq!(status, expect);
        }
    }
    Ok(())
}

fn real_constraint(d: usize) -> impl Strategy<Value = ([f64; 3], f64)> {
    (prop::array::uniform3(-1.0f64..1.0), -0.5f64..1.5).prop_map(move |(mut a, b)| {
        for v in &mut a[d..] {
            *v = 0.0;
        }
        (a, b)
    })
}

/// Small integers: many exact ties, parallel and duplicate planes, zero
/// normals, planes through box corners.
fn integer_constraint(d: usize) -> impl Strategy<Value = ([f64; 3], f64)> {
    (prop::array::uniform3(-2i32..=2), -2i32..=2).prop_map(move |(a, b)| {
        let mut v = [a[0] as f64, a[1] as f64, a[2] as f64];
        for x in &mut v[d..] {
            *x = 0.0;
        }
        (v, b as f64)
    })
}

/// Zero, or a signed power of ten anywhere in the accepted range.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        (-1.0f64..1.0),
        (any::<bool>(), -100.0f64..100.0).prop_map(|(neg, e)| {
            let v = 10f64.powf(e).min(1e100);
            if neg {
                -v
            } else {
                v
            }
        }),
    ]
}

fn real_box() -> impl Strategy<Value = ([f64; 3], [f64; 3])> {
    (
        prop::array::uniform3(-1.0f64..0.5),
        prop::array::uniform3(0.0f64..2.0),
    )
        .prop_map(|(lo, size)| (lo, [lo[0] + size[0], lo[1] + size[1], lo[2] + size[2]]))
}

fn integer_box() -> impl Strategy<Value = ([f64; 3], [f64; 3])> {
    (
        prop::array::uniform3(-2i32..=1),
        prop::array::uniform3(0i32..=2),
    )
        .prop_map(|(lo, size)| {
            let lo = [lo[0] as f64, lo[1] as f64, lo[2] as f64];
            (
                lo,
                [
                    lo[0] + size[0] as f64,
                    lo[1] + size[1] as f64,
                    lo[2] + size[2] as f64,
                ],
            )
        })
}

/// Constraints with duplicates: a base list and repeated entries from it.
fn with_duplicates(
    base: impl Strategy<Value = Vec<([f64; 3], f64)>>,
) -> impl Strategy<Value = Vec<([f64; 3], f64)>> {
    (
        base,
        prop::collection::vec(any::<prop::sample::Index>(), 0..4),
    )
        .prop_map(|(mut v, picks)| {
            let extra: Vec<_> = picks.iter().map(|i| v[i.index(v.len())]).collect();
            v.extend(extra);
            v
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn oracle_2d_random(cons in prop::collection::vec(real_constraint(2), 1..=12), (lo, hi) in real_box()) {
        check(2, &cons, lo, hi)?;
    }

    #[test]
    fn oracle_2d_integer_degenerate(
        cons in with_duplicates(prop::collection::vec(integer_constraint(2), 1..=9)),
        (lo, hi) in integer_box(),
    ) {
        check(2, &cons, lo, hi)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn oracle_3d_random(cons in prop::collection::vec(real_constraint(3), 1..=12), (lo, hi) in real_box()) {
        check(3, &cons, lo, hi)?;
    }

    #[test]
    fn oracle_3d_integer_degenerate(
        cons in with_duplicates(prop::collection::vec(integer_constraint(3), 1..=9)),
        (lo, hi) in integer_box(),
    ) {
        check(3, &cons, lo, hi)?;
    }

    /// Integer (tie-rich) instances rotated by a random rotation: exact ties
    /// become near-ties with rounding noise. The box is large, so it rarely
    /// binds and the rotated instance is the same polytope.
    #[test]
    fn oracle_3d_rotated_degenerate(
        cons in with_duplicates(prop::collection::vec(integer_constraint(3), 1..=9)),
        angles in prop::array::uniform3(0.0f64..std::f64::consts::TAU),
    ) {
        let q = tp_octree::tp_mc::tp_field::DQuat::from_euler(
            glam::EulerRot::XYZ, angles[0], angles[1], angles[2],
        );
        let rotated: Vec<([f64; 3], f64)> =
            cons.iter().map(|(a, b)| ((q * DVec3::from_array(*a)).to_array(), *b)).collect();
        check(3, &rotated, [-4.0; 3], [4.0; 3])?;
    }

    #[test]
    fn oracle_2d_rotated_degenerate(
        cons in with_duplicates(prop::collection::vec(integer_constraint(2), 1..=9)),
        angle in 0.0f64..std::f64::consts::TAU,
    ) {
        let (s, c) = angle.sin_cos();
        let rotated: Vec<([f64; 3], f64)> =
            cons.iter().map(|(a, b)| ([c * a[0] - s * a[1], s * a[0] + c * a[1], 0.0], *b)).collect();
        check(2, &rotated, [-4.0; 3], [4.0; 3])?;
    }

    /// Moving and scaling the whole instance (x = t + s y) scales the
    /// optimal margin by s, compared with the oracle in unit coordinates.
    #[test]
    fn margin_scales_with_the_instance(
        cons in prop::collection::vec(real_constraint(3), 1..=10),
        (lo, hi) in real_box(),
        log_s in -4.0f64..4.0,
        t in prop::array::uniform3(-1e3f64..1e3),
    ) {
        let s = 10f64.powf(log_s);
        let t = DVec3::from_array(t);
        let best = oracle(3, &cons, lo, hi).unwrap();
        // a . y <= b  <=>  a . x <= s b + a . t
        let moved: Vec<HalfSpace> = cons
            .iter()
            .map(|(a, b)| {
                let a = DVec3::from_array(*a);
                HalfSpace::new(a, s * b + a.dot(t))
            })
            .collect();
        let m = max_margin_3d(&moved, t + s * DVec3::from_array(lo), t + s * DVec3::from_array(hi)).unwrap();
        // Input rounding alone is ~1e-16 * |t| / s in unit coordinates.
        let tol = 1e-9 * (1.0 + best.abs()) + 1e-13 * t.length() / s;
        prop_assert!((m.delta / s - best).abs() <= tol, "scaled {} oracle {}", m.delta / s, best);
    }

    /// Any valid input, at any scale the API accepts: never a panic, a NaN
    /// or a point outside the box, and the status matches the delta.
    #[test]
    fn wild_scales_stay_finite(
        cons in prop::collection::vec((prop::array::uniform3(wild()), wild()), 0..30),
        lo in prop::array::uniform3(wild()),
        ext in prop::array::uniform3(wild()),
    ) {
        let hi: Vec<f64> = lo.iter().zip(&ext).map(|(l, e)| (l + e.abs()).min(1e100)).collect();
        let (lo, hi) = (DVec3::from_array(lo), DVec3::new(hi[0], hi[1], hi[2]));
        let planes = planes3(&cons);
        let m = max_margin_3d(&planes, lo, hi).unwrap();
        prop_assert!(m.point.is_finite() && !m.delta.is_nan(), "{m:?}");
        prop_assert!(m.point.cmpge(lo).all() && m.point.cmple(hi).all(), "{m:?}");
        match m.status {
            MarginStatus::Feasible => prop_assert!(m.delta >= 0.0),
            MarginStatus::Infeasible => prop_assert!(m.delta < 0.0),
            MarginStatus::Unconstrained => prop_assert_eq!(m.delta, f64::INFINITY),
        }
        let lines: Vec<HalfPlane> =
            cons.iter().map(|(a, b)| HalfPlane::new(DVec2::new(a[0], a[1]), *b)).collect();
        let m = max_margin_2d(&lines, lo.truncate(), hi.truncate()).unwrap();
        prop_assert!(m.point.is_finite() && !m.delta.is_nan(), "{m:?}");
        prop_assert!(m.point.cmpge(lo.truncate()).all() && m.point.cmple(hi.truncate()).all());
    }

    /// Planes tangent to a ball of radius `r` around `c`: from inside a box
    /// containing `c` the inner margin is at least `r`, and the star point
    /// (either side) is at least as good.
    #[test]
    fn star_point_inside_circumscribed_polytope(
        dirs in prop::collection::vec(prop::array::uniform3(-1.0f64..1.0), 1..60),
        c in prop::array::uniform3(-0.2f64..0.2),
        r in 0.05f64..1.0,
    ) {
        let c = DVec3::from_array(c);
        let planes: Vec<HalfSpace> = dirs
            .iter()
            .map(|d| DVec3::from_array(*d))
            .filter(|d| d.length() > 1e-3)
            .map(|d| {
                let n = d.normalize();
                HalfSpace::through(c + r * n, n)
            })
            .collect();
        prop_assume!(!planes.is_empty());
        let (lo, hi) = (DVec3::splat(-0.5), DVec3::splat(0.5));
        let m = max_margin_3d(&planes, lo, hi).unwrap();
        prop_assert!(m.delta >= r - 1e-9, "margin {} < r {}", m.delta, r);
        let p = star_point(&planes, lo, hi, 0.0).expect("star point");
        prop_assert!(p.margin >= m.delta);
        let sign = if p.side == Side::Inside { 1.0 } else { -1.0 };
        for pl in &planes {
            prop_assert!(sign * pl.slack(p.point) >= p.margin);
        }
    }

    /// The margin does not depend on the order of the constraints (beyond
    /// rounding), although the internal shuffle does.
    #[test]
    fn order_does_not_change_the_margin(
        cons in prop::collection::vec(real_constraint(3), 1..=40),
        (lo, hi) in real_box(),
        rot in 0usize..40,
    ) {
        let a = planes3(&cons);
        let mut b = a.clone();
        b.rotate_left(rot % a.len());
        b.reverse();
        let (lo, hi) = (DVec3::from_array(lo), DVec3::from_array(hi));
        let ma = max_margin_3d(&a, lo, hi).unwrap();
        let mb = max_margin_3d(&b, lo, hi).unwrap();
        prop_assert!((ma.delta - mb.delta).abs() <= 1e-9 * (1.0 + ma.delta.abs()));
    }
}

/// A fixed-seed sweep over the same generator family as the proptests,
/// checking that the oracle comparison covers both outcomes in quantity
/// (a proptest that only ever saw feasible instances would prove little).
#[test]
fn oracle_sweep_covers_feasible_and_infeasible() {
    let mut state = 0x1234_5678_9ABC_DEF0u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for d in [2usize, 3] {
        let (mut feasible, mut infeasible) = (0, 0);
        for _ in 0..400 {
            let n = 1 + (next() * 10.0) as usize;
            let cons: Vec<([f64; 3], f64)> = (0..n)
                .map(|_| {
                    let mut a = [2.0 * next() - 1.0, 2.0 * next() - 1.0, 2.0 * next() - 1.0];
                    a[d..].iter_mut().for_each(|v| *v = 0.0);
                    (a, 2.0 * next() - 0.5)
                })
                .collect();
            let lo = [next() - 1.0, next() - 1.0, next() - 1.0];
            let hi = [
                lo[0] + 2.0 * next(),
                lo[1] + 2.0 * next(),
                lo[2] + 2.0 * next(),
            ];
            check(d, &cons, lo, hi).unwrap();
            if oracle(d, &cons, lo, hi).unwrap() >= 0.0 {
                feasible += 1;
            } else {
                infeasible += 1;
            }
        }
        assert!(
            feasible >= 100 && infeasible >= 100,
            "d {d}: {feasible} feasible, {infeasible} infeasible"
        );
    }
}

// ---------------------------------------------------------------------------
// Known answers
// ---------------------------------------------------------------------------

fn box_faces(lo: DVec3, hi: DVec3) -> Vec<HalfSpace> {
    vec![
        HalfSpace::new(DVec3::X, hi.x),
        HalfSpace::new(-DVec3::X, -lo.x),
        HalfSpace::new(DVec3::Y, hi.y),
        HalfSpace::new(-DVec3::Y, -lo.y),
        HalfSpace::new(DVec3::Z, hi.z),
        HalfSpace::new(-DVec3::Z, -lo.z),
    ]
}

#[test]
fn cube_chebyshev_centre_is_its_centre() {
    let faces = box_faces(DVec3::splat(0.0), DVec3::splat(2.0));
    let m = max_margin_3d(&faces, DVec3::splat(-1.0), DVec3::splat(3.0)).unwrap();
    assert_eq!(m.status, MarginStatus::Feasible);
    assert!((m.delta - 1.0).abs() < 1e-12);
    assert!(m.point.distance(DVec3::ONE) < 1e-9);
}

#[test]
fn box_chebyshev_margin_is_half_the_smallest_side() {
    let (lo, hi) = (DVec3::new(0.0, 0.0, 0.0), DVec3::new(2.0, 4.0, 6.0));
    for (blo, bhi) in [(lo, hi), (lo - 1.0, hi + 1.0)] {
        let m = max_margin_3d(&box_faces(lo, hi), blo, bhi).unwrap();
        assert!((m.delta - 1.0).abs() < 1e-12, "{m:?}");
        // Not unique: any point with x = 1, 1 <= y <= 3, 1 <= z <= 5.
        assert!((m.point.x - 1.0).abs() < 1e-9);
        assert!((1.0 - 1e-9..=3.0 + 1e-9).contains(&m.point.y));
        assert!((1.0 - 1e-9..=5.0 + 1e-9).contains(&m.point.z));
        // The documented tie-break (largest y, then z) picks (1, 3, 5).
        assert!(m.point.distance(DVec3::new(1.0, 3.0, 5.0)) < 1e-9, "{m:?}");
    }
}

#[test]
fn rectangle_chebyshev_margin_2d() {
    let faces = [
        HalfPlane::new(DVec2::X, 3.0),
        HalfPlane::new(-DVec2::X, 0.0),
        HalfPlane::new(DVec2::Y, 1.0),
        HalfPlane::new(-DVec2::Y, 0.0),
    ];
    let m = max_margin_2d(&faces, DVec2::splat(-10.0), DVec2::splat(10.0)).unwrap();
    assert!((m.delta - 0.5).abs() < 1e-12);
    assert!((m.point.y - 0.5).abs() < 1e-9 && (0.5 - 1e-9..=2.5 + 1e-9).contains(&m.point.x));
}

/// Outward half-planes of a counter-clockwise polygon.
fn polygon_lines(v: &[DVec2]) -> Vec<HalfPlane> {
    (0..v.len())
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % v.len()]);
            let e = b - a;
            HalfPlane::through(a, DVec2::new(e.y, -e.x))
        })
        .collect()
}

#[test]
fn equilateral_triangle_incircle() {
    let side = 3.0;
    let (c, t0) = (DVec2::new(0.4, -1.3), 0.37);
    let circum = side / 3f64.sqrt();
    let v: Vec<DVec2> = (0..3)
        .map(|i| {
            let t = t0 + std::f64::consts::TAU * i as f64 / 3.0;
            c + circum * DVec2::new(t.cos(), t.sin())
        })
        .collect();
    let m = max_margin_2d(&polygon_lines(&v), c - 5.0, c + 5.0).unwrap();
    assert!(
        (m.delta - side / (2.0 * 3f64.sqrt())).abs() < 1e-12,
        "{m:?}"
    );
    assert!(m.point.distance(c) < 1e-9);
}

#[test]
fn regular_tetrahedron_insphere() {
    let verts = [
        DVec3::new(1.0, 1.0, 1.0),
        DVec3::new(1.0, -1.0, -1.0),
        DVec3::new(-1.0, 1.0, -1.0),
        DVec3::new(-1.0, -1.0, 1.0),
    ];
    let shift = DVec3::new(0.3, -0.2, 0.1);
    // Face opposite v: v . x >= -1, i.e. -v . x <= 1 (before the shift).
    let faces: Vec<HalfSpace> = verts
        .iter()
        .map(|v| HalfSpace::new(-*v, 1.0 - v.dot(shift)))
        .collect();
    let m = max_margin_3d(&faces, DVec3::splat(-2.0), DVec3::splat(2.0)).unwrap();
    assert!((m.delta - 1.0 / 3f64.sqrt()).abs() < 1e-12, "{m:?}");
    assert!(m.point.distance(shift) < 1e-9);
}

#[test]
fn box_limits_the_point_not_the_margin() {
    // Strip |x| <= 1 but the box only allows x in [0.5, 4]: best x = 0.5.
    let strip = [
        HalfPlane::new(DVec2::X, 1.0),
        HalfPlane::new(-DVec2::X, 1.0),
    ];
    let m = max_margin_2d(&strip, DVec2::new(0.5, 0.0), DVec2::new(4.0, 1.0)).unwrap();
    assert!((m.point.x - 0.5).abs() < 1e-12);
    assert!((m.delta - 0.5).abs() < 1e-12);
}

/// Icosahedron with outward counter-clockwise triangles.
fn icosahedron() -> (Vec<DVec3>, Vec<[usize; 3]>) {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let v = vec![
        DVec3::new(-1.0, t, 0.0),
        DVec3::new(1.0, t, 0.0),
        DVec3::new(-1.0, -t, 0.0),
        DVec3::new(1.0, -t, 0.0),
        DVec3::new(0.0, -1.0, t),
        DVec3::new(0.0, 1.0, t),
        DVec3::new(0.0, -1.0, -t),
        DVec3::new(0.0, 1.0, -t),
        DVec3::new(t, 0.0, -1.0),
        DVec3::new(t, 0.0, 1.0),
        DVec3::new(-t, 0.0, -1.0),
        DVec3::new(-t, 0.0, 1.0),
    ];
    let f = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    (v, f)
}

fn triangle_planes(v: &[DVec3], f: &[[usize; 3]]) -> Vec<HalfSpace> {
    f.iter()
        .map(|t| {
            let n = (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]);
            HalfSpace::through(v[t[0]], n)
        })
        .collect()
}

#[test]
fn star_point_of_convex_polytope_from_inside() {
    let (v, f) = icosahedron();
    let planes = triangle_planes(&v, &f);
    // Outward orientation check of the fixture: the centre is inside.
    assert!(planes.iter().all(|p| p.slack(DVec3::ZERO) > 0.0));
    let inradius = planes[0].slack(DVec3::ZERO);
    // A cell containing the centre: margin is the inradius.
    let p = star_point(&planes, DVec3::splat(-0.3), DVec3::splat(0.4), 1e-9).unwrap();
    assert_eq!(p.side, Side::Inside);
    assert!((p.margin - inradius).abs() < 1e-12);
    assert!(p.point.length() < 1e-9);
    // A cell inside the polytope away from the centre still succeeds.
    let p = star_point(
        &planes,
        DVec3::new(0.5, 0.5, 0.5),
        DVec3::new(0.7, 0.7, 0.7),
        1e-9,
    )
    .unwrap();
    assert_eq!(p.side, Side::Inside);
    assert!(planes.iter().all(|pl| pl.slack(p.point) > 1e-9));
    // With tau above the inradius nothing qualifies.
    assert!(star_point(
        &planes,
        DVec3::splat(-2.0),
        DVec3::splat(2.0),
        inradius + 1e-6
    )
    .is_none());
}

#[test]
fn star_point_outside_one_plane() {
    // A single triangle's plane seen from a cell on its outer side.
    let planes = [HalfSpace::through(DVec3::ZERO, DVec3::Z)];
    let p = star_point(
        &planes,
        DVec3::new(-1.0, -1.0, 0.5),
        DVec3::new(1.0, 1.0, 2.0),
        0.1,
    )
    .unwrap();
    assert_eq!(p.side, Side::Outside);
    assert!((p.margin - 2.0).abs() < 1e-12);
    assert!((p.point.z - 2.0).abs() < 1e-12);
}

/// Outward lines of the L-shaped polygon [0,2]x[0,1] union [0,1]x[0,2].
fn l_shape() -> Vec<DVec2> {
    vec![
        DVec2::new(0.0, 0.0),
        DVec2::new(2.0, 0.0),
        DVec2::new(2.0, 1.0),
        DVec2::new(1.0, 1.0),
        DVec2::new(1.0, 2.0),
        DVec2::new(0.0, 2.0),
    ]
}

/// The L extruded along z over [0, 1], two triangles per side face and
/// two per cap (so every plane appears twice), outward normals.
fn l_prism_planes() -> Vec<HalfSpace> {
    let lines = polygon_lines(&l_shape());
    let mut planes = Vec::new();
    for l in &lines {
        let n = DVec3::new(l.normal.x, l.normal.y, 0.0);
        planes.push(HalfSpace::new(n, l.offset));
        planes.push(HalfSpace::new(n, l.offset));
    }
    for _ in 0..4 {
        planes.push(HalfSpace::new(DVec3::Z, 1.0));
        planes.push(HalfSpace::new(-DVec3::Z, 0.0));
    }
    planes
}

#[test]
fn l_shape_is_star_shaped_only_from_its_corner_square() {
    let lines = polygon_lines(&l_shape());
    // Kernel = [0,1]^2: from the whole bounding box the best point is its
    // centre (0.5, 0.5) with margin 0.5.
    let p = star_point_2d(&lines, DVec2::ZERO, DVec2::splat(2.0), 1e-9).unwrap();
    assert_eq!(p.side, Side::Inside);
    assert!((p.margin - 0.5).abs() < 1e-12 && p.point.distance(DVec2::splat(0.5)) < 1e-9);
    // A face region at the tip of an arm, outside the kernel: no point.
    assert!(star_point_2d(&lines, DVec2::new(1.5, 0.0), DVec2::new(2.0, 1.0), 0.0).is_none());
    let m = max_margin_2d(&lines, DVec2::new(1.5, 0.0), DVec2::new(2.0, 1.0)).unwrap();
    assert_eq!(m.status, MarginStatus::Infeasible);
    assert!((m.delta + 0.5).abs() < 1e-12, "{m:?}");

    let planes = l_prism_planes();
    let p = star_point(&planes, DVec3::ZERO, DVec3::new(2.0, 2.0, 1.0), 1e-9).unwrap();
    assert_eq!(p.side, Side::Inside);
    assert!((p.margin - 0.5).abs() < 1e-12);
    assert!(star_point(
        &planes,
        DVec3::new(0.0, 1.2, 0.0),
        DVec3::new(1.0, 2.0, 1.0),
        0.0
    )
    .is_none());
}

#[test]
fn u_shape_is_not_star_shaped_anywhere() {
    let u = [
        DVec2::new(0.0, 0.0),
        DVec2::new(3.0, 0.0),
        DVec2::new(3.0, 3.0),
        DVec2::new(2.0, 3.0),
        DVec2::new(2.0, 1.0),
        DVec2::new(1.0, 1.0),
        DVec2::new(1.0, 3.0),
        DVec2::new(0.0, 3.0),
    ];
    let lines = polygon_lines(&u);
    assert!(star_point_2d(&lines, DVec2::splat(-1.0), DVec2::splat(4.0), 0.0).is_none());
    // Best compromise: between the inner walls x = 1 and x = 2.
    let m = max_margin_2d(&lines, DVec2::splat(-1.0), DVec2::splat(4.0)).unwrap();
    assert_eq!(m.status, MarginStatus::Infeasible);
    assert!((m.delta + 0.5).abs() < 1e-12, "{m:?}");
}

// ---------------------------------------------------------------------------
// Degenerate inputs
// ---------------------------------------------------------------------------

#[test]
fn parallel_constraints_strip() {
    let strip = [
        HalfPlane::new(DVec2::X, 1.0),
        HalfPlane::new(-DVec2::X, 1.0),
    ];
    let m = max_margin_2d(&strip, DVec2::splat(-5.0), DVec2::splat(5.0)).unwrap();
    assert!((m.delta - 1.0).abs() < 1e-12 && m.point.x.abs() < 1e-12);
    // Documented tie-break: largest y among the optimal points.
    assert_eq!(m.point.y, 5.0);
    let slab = [
        HalfSpace::new(DVec3::Z, 1.0),
        HalfSpace::new(-DVec3::Z, 1.0),
    ];
    let m = max_margin_3d(&slab, DVec3::splat(-5.0), DVec3::splat(5.0)).unwrap();
    assert!((m.delta - 1.0).abs() < 1e-12 && m.point.z.abs() < 1e-12);
    assert_eq!((m.point.x, m.point.y), (5.0, 5.0));
}

#[test]
fn parallel_constraints_same_direction() {
    // x <= 1 is redundant next to 2x <= 0.5.
    let c = [
        HalfPlane::new(DVec2::X, 1.0),
        HalfPlane::new(2.0 * DVec2::X, 0.5),
        HalfPlane::new(-DVec2::X, 1.0),
    ];
    let m = max_margin_2d(&c, DVec2::splat(-5.0), DVec2::splat(5.0)).unwrap();
    assert!((m.delta - 0.625).abs() < 1e-12);
    assert!((m.point.x + 0.375).abs() < 1e-12);
}

#[test]
fn nearly_parallel_constraints() {
    for eps in [1e-6, 1e-10, 1e-13, 1e-15, 1e-17] {
        let c = [
            HalfSpace::new(DVec3::X, 1.0),
            HalfSpace::new(DVec3::new(1.0, eps, 0.0), 1.0),
            HalfSpace::new(DVec3::new(1.0, -eps, eps), 1.0 + eps),
            HalfSpace::new(-DVec3::X, 1.0),
        ];
        let m = max_margin_3d(&c, DVec3::splat(-1.0), DVec3::splat(1.0)).unwrap();
        assert!(
            m.point.is_finite() && (m.delta - 1.0).abs() < 1e-9,
            "eps {eps}: {m:?}"
        );
    }
}

#[test]
fn zero_normals_are_ignored_and_counted() {
    let c = [
        HalfPlane::new(DVec2::ZERO, -1.0),
        HalfPlane::new(DVec2::X, 1.0),
        HalfPlane::new(DVec2::new(1e-120, 0.0), 5.0),
        HalfPlane::new(-DVec2::X, 1.0),
    ];
    let m = max_margin_2d(&c, DVec2::splat(-5.0), DVec2::splat(5.0)).unwrap();
    assert_eq!(m.ignored, 2);
    assert!((m.delta - 1.0).abs() < 1e-12);
    assert_eq!(m.status, MarginStatus::Feasible);
}

#[test]
fn only_zero_normals_is_unconstrained() {
    let c = [
        HalfSpace::new(DVec3::ZERO, -1.0),
        HalfSpace::new(DVec3::ZERO, 1.0),
    ];
    let m = max_margin_3d(&c, DVec3::ZERO, DVec3::new(2.0, 4.0, 6.0)).unwrap();
    assert_eq!(m.status, MarginStatus::Unconstrained);
    assert_eq!(m.ignored, 2);
    assert_eq!(m.delta, f64::INFINITY);
    assert_eq!(m.point, DVec3::new(1.0, 2.0, 3.0));
    assert!(m.accepts(1e300));
}

#[test]
fn no_constraints_is_unconstrained() {
    let m = max_margin_2d(&[], DVec2::ZERO, DVec2::ONE).unwrap();
    assert_eq!(m.status, MarginStatus::Unconstrained);
    assert_eq!(m.point, DVec2::splat(0.5));
    let p = star_point(&[], DVec3::ZERO, DVec3::ONE, 0.0).unwrap();
    assert_eq!(p.margin, f64::INFINITY);
}

#[test]
fn duplicated_constraints() {
    let tri = polygon_lines(&[
        DVec2::new(0.0, 0.0),
        DVec2::new(1.0, 0.0),
        DVec2::new(0.0, 1.0),
    ]);
    let one = max_margin_2d(&tri, DVec2::splat(-1.0), DVec2::splat(2.0)).unwrap();
    let many: Vec<HalfPlane> = (0..200).flat_map(|_| tri.iter().copied()).collect();
    let m = max_margin_2d(&many, DVec2::splat(-1.0), DVec2::splat(2.0)).unwrap();
    let r = 1.0 - 1.0 / 2f64.sqrt(); // (a + b - c) / 2 for the unit right triangle
    assert!((one.delta - r).abs() < 1e-12 && (m.delta - r).abs() < 1e-12);
    assert!(m.point.distance(DVec2::splat(r)) < 1e-9);

    let (v, f) = icosahedron();
    let planes: Vec<HalfSpace> = (0..10).flat_map(|_| triangle_planes(&v, &f)).collect();
    let m = max_margin_3d(&planes, DVec3::splat(-3.0), DVec3::splat(3.0)).unwrap();
    assert!((m.delta - planes[0].slack(DVec3::ZERO)).abs() < 1e-12);
}

#[test]
fn constraints_exactly_touching() {
    let c = [
        HalfPlane::new(DVec2::X, 0.0),
        HalfPlane::new(-DVec2::X, 0.0),
    ];
    let m = max_margin_2d(&c, DVec2::splat(-1.0), DVec2::splat(1.0)).unwrap();
    assert_eq!(m.point.x, 0.0);
    assert_eq!(m.delta, 0.0);
    assert_eq!(m.status, MarginStatus::Feasible);
}

#[test]
fn empty_region_between_parallel_planes() {
    let c = [
        HalfSpace::new(DVec3::X, -1.0),
        HalfSpace::new(-DVec3::X, -1.0),
    ];
    let m = max_margin_3d(&c, DVec3::splat(-3.0), DVec3::splat(3.0)).unwrap();
    assert_eq!(m.status, MarginStatus::Infeasible);
    assert!((m.delta + 1.0).abs() < 1e-12 && m.point.x.abs() < 1e-12);
}

#[test]
fn empty_triangle_region() {
    // x >= 1, y >= 1, x + y <= 1: best x = y = 1/sqrt 2, delta = 1/sqrt 2 - 1.
    let c = [
        HalfPlane::new(-DVec2::X, -1.0),
        HalfPlane::new(-DVec2::Y, -1.0),
        HalfPlane::new(DVec2::ONE, 1.0),
    ];
    let m = max_margin_2d(&c, DVec2::splat(-3.0), DVec2::splat(3.0)).unwrap();
    let h = 1.0 / 2f64.sqrt();
    assert_eq!(m.status, MarginStatus::Infeasible);
    assert!((m.delta - (h - 1.0)).abs() < 1e-12, "{m:?}");
    assert!(m.point.distance(DVec2::splat(h)) < 1e-9);
    assert!(
        star_point_2d(&c, DVec2::splat(-3.0), DVec2::splat(3.0), 0.0)
            .is_some_and(|p| p.side == Side::Outside)
    );
}

#[test]
fn region_reduced_to_a_point() {
    let c = [
        HalfPlane::new(DVec2::X, 0.0),
        HalfPlane::new(DVec2::Y, 0.0),
        HalfPlane::new(-DVec2::ONE, 0.0),
    ];
    let m = max_margin_2d(&c, DVec2::splat(-1.0), DVec2::splat(1.0)).unwrap();
    assert!(m.delta.abs() < 1e-12 && m.point.length() < 1e-9, "{m:?}");
    let c = [
        HalfSpace::new(DVec3::X, 0.0),
        HalfSpace::new(DVec3::Y, 0.0),
        HalfSpace::new(DVec3::Z, 0.0),
        HalfSpace::new(-DVec3::ONE, 0.0),
    ];
    let m = max_margin_3d(&c, DVec3::splat(-1.0), DVec3::splat(1.0)).unwrap();
    assert!(m.delta.abs() < 1e-12 && m.point.length() < 1e-9, "{m:?}");
}

#[test]
fn region_reduced_to_a_segment() {
    let c = [
        HalfSpace::new(DVec3::X, 0.0),
        HalfSpace::new(-DVec3::X, 0.0),
        HalfSpace::new(DVec3::Y, 0.0),
        HalfSpace::new(-DVec3::Y, 0.0),
        HalfSpace::new(DVec3::Z, 1.0),
        HalfSpace::new(-DVec3::Z, 0.0),
    ];
    let m = max_margin_3d(&c, DVec3::splat(-2.0), DVec3::splat(2.0)).unwrap();
    assert_eq!(m.delta, 0.0);
    assert_eq!((m.point.x, m.point.y), (0.0, 0.0));
    assert!((0.0..=1.0).contains(&m.point.z));
}

#[test]
fn degenerate_boxes() {
    let c = [
        HalfSpace::new(DVec3::X, 1.0),
        HalfSpace::new(-DVec3::ONE, 2.0),
    ];
    // A point box: the answer is that point and its own margin.
    let p = DVec3::new(0.25, -0.5, 0.75);
    let m = max_margin_3d(&c, p, p).unwrap();
    assert_eq!(m.point, p);
    assert_eq!(
        m.delta,
        c.iter().map(|h| h.slack(p)).fold(f64::INFINITY, f64::min)
    );
    // A flat box (z fixed) behaves like the 2D problem at that z.
    let m = max_margin_3d(
        &box_faces(DVec3::ZERO, DVec3::splat(2.0)),
        DVec3::new(-1.0, -1.0, 0.5),
        DVec3::new(3.0, 3.0, 0.5),
    )
    .unwrap();
    assert!((m.delta - 0.5).abs() < 1e-12 && m.point.z == 0.5);
}

#[test]
fn invalid_input_is_an_error() {
    let ok = [HalfPlane::new(DVec2::X, 1.0)];
    assert_eq!(
        max_margin_2d(&ok, DVec2::new(0.0, 1.0), DVec2::new(1.0, 0.0)),
        Err(LpError::InvertedBox {
            axis: 1,
            lo: 1.0,
            hi: 0.0
        })
    );
    assert_eq!(
        max_margin_2d(&ok, DVec2::new(f64::NAN, 0.0), DVec2::ONE),
        Err(LpError::BoxOutOfRange { axis: 0 })
    );
    assert_eq!(
        max_margin_3d(&[], DVec3::ZERO, DVec3::new(1.0, 1.0, f64::INFINITY)),
        Err(LpError::BoxOutOfRange { axis: 2 })
    );
    let bad = [
        HalfSpace::new(DVec3::X, 1.0),
        HalfSpace::new(DVec3::new(0.0, f64::NAN, 1.0), 0.0),
    ];
    assert_eq!(
        max_margin_3d(&bad, DVec3::ZERO, DVec3::ONE),
        Err(LpError::ConstraintOutOfRange { index: 1 })
    );
    let huge = [HalfSpace::new(DVec3::X, 1e200)];
    assert_eq!(
        max_margin_3d(&huge, DVec3::ZERO, DVec3::ONE),
        Err(LpError::ConstraintOutOfRange { index: 0 })
    );
    assert!(star_point(&bad, DVec3::ZERO, DVec3::ONE, 0.0).is_none());
    assert!(star_point(&[], DVec3::ZERO, DVec3::ONE, f64::NAN).is_none());
    assert_eq!(
        LpError::InvertedBox {
            axis: 1,
            lo: 1.0,
            hi: 0.0
        }
        .to_string(),
        "box is inverted on axis 1: lo 1 > hi 0"
    );
}

#[test]
fn extreme_but_valid_scales() {
    // A tiny triangle far from the origin, in a tiny box around it.
    let s = 1e-3;
    let o = DVec2::new(1e3, -2e3);
    let tri = polygon_lines(&[o, o + DVec2::new(s, 0.0), o + DVec2::new(0.0, s)]);
    let m = max_margin_2d(&tri, o - s, o + 2.0 * s).unwrap();
    let r = s * (1.0 - 1.0 / 2f64.sqrt());
    assert!((m.delta - r).abs() < 1e-9 * s, "{m:?}");
    // Planes far away from a small box: margin ~ their distance.
    let far = box_faces(DVec3::splat(-1e6), DVec3::splat(1e6));
    let m = max_margin_3d(&far, DVec3::splat(-1.0), DVec3::splat(2.0)).unwrap();
    assert!((m.delta - 1e6).abs() < 1e-6, "{m:?}");
    // Values at the edge of the accepted range never produce NaN.
    for (lo, hi, b) in [
        (-1e100, 1e100, 1e100),
        (-1e-300, 1e-300, -1e100),
        (5e99, 1e100, 1e-100),
    ] {
        let c = [
            HalfSpace::new(DVec3::new(1e-100, 1e100, 0.0), b),
            HalfSpace::new(DVec3::new(-1.0, 1e-100, 1e100), -b),
            HalfSpace::new(DVec3::splat(1e-99), 0.0),
        ];
        let m = max_margin_3d(&c, DVec3::splat(lo), DVec3::splat(hi)).unwrap();
        assert!(m.point.is_finite() && !m.delta.is_nan(), "{m:?}");
        assert!(m.point.cmpge(DVec3::splat(lo)).all() && m.point.cmple(DVec3::splat(hi)).all());
    }
}

#[test]
fn identical_input_gives_bit_identical_output() {
    let (v, f) = icosahedron();
    let mut planes = triangle_planes(&v, &f);
    planes.extend(l_prism_planes());
    let lo = DVec3::new(-0.3, 0.1, -0.2);
    let hi = DVec3::new(0.9, 0.7, 0.4);
    let a = max_margin_3d(&planes, lo, hi).unwrap();
    let b = max_margin_3d(&planes, lo, hi).unwrap();
    assert_eq!(
        a.point.to_array().map(f64::to_bits),
        b.point.to_array().map(f64::to_bits)
    );
    assert_eq!(a.delta.to_bits(), b.delta.to_bits());
    let lines = polygon_lines(&l_shape());
    let a = max_margin_2d(&lines, DVec2::splat(-1.0), DVec2::splat(3.0)).unwrap();
    let b = max_margin_2d(&lines, DVec2::splat(-1.0), DVec2::splat(3.0)).unwrap();
    assert_eq!(
        a.point.to_array().map(f64::to_bits),
        b.point.to_array().map(f64::to_bits)
    );
    assert_eq!(a.delta.to_bits(), b.delta.to_bits());
}

#[test]
fn many_constraints_tangent_to_a_sphere() {
    // 200 tangent planes of the unit sphere: inscribed ball radius 1.
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let planes: Vec<HalfSpace> = (0..200)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / 200.0;
            let r = (1.0 - z * z).sqrt();
            let t = golden * i as f64;
            HalfSpace::new(DVec3::new(r * t.cos(), r * t.sin(), z), 1.0)
        })
        .collect();
    let m = max_margin_3d(&planes, DVec3::splat(-0.5), DVec3::splat(0.7)).unwrap();
    assert!(m.delta >= 1.0 - 1e-12, "{m:?}");
}
