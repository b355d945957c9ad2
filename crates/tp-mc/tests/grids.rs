//! Extraction from sampled grids: every single-cell case, exhaustive small
//! grids, random sign grids (proptest), thread-count determinism, the
//! cell-complex path, and malformed input.

mod common;

use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Arc;

use common::{assert_watertight, canonical, components, padded};
use proptest::prelude::*;
use tp_field::exec::{Cancel, Exec};
use tp_field::{DVec3, Mesh};
use tp_mc::{extract_grid, polygonize, FaceDecision, FaceRule, Grid, GridCells, McError, Settings};

const RULES: [FaceRule; 3] = [
    FaceRule::Fixed(FaceDecision::JoinPositive),
    FaceRule::Fixed(FaceDecision::JoinNegative),
    FaceRule::Asymptotic,
];

fn grid_of(dims: [usize; 3]) -> Grid {
    Grid::new(dims, DVec3::new(-1.0, 0.5, 2.0), DVec3::new(0.5, 0.75, 1.0))
}

/// One rayon pool per thread count, built once (building pools per call
/// would dominate the test time).
fn pool(threads: usize) -> &'static rayon::ThreadPool {
    static POOLS: [std::sync::OnceLock<rayon::ThreadPool>; 2] =
        [std::sync::OnceLock::new(), std::sync::OnceLock::new()];
    POOLS[threads - 1].get_or_init(|| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool")
    })
}

fn extract(values: &[f64], dims: [usize; 3], rule: FaceRule, threads: usize) -> Mesh {
    let s = Settings {
        face_rule: rule,
        ..Settings::default()
    };
    pool(threads)
        .install(|| extract_grid(values, &grid_of(dims), &s))
        .expect("extraction succeeds")
}

/// Full check of one padded grid: invariants for every rule, the
/// connectivity oracle for the fixed rules, 1 vs 2 threads, f32 vs f64 and
/// the cell-complex path.
fn check_grid(inner: &[f64], dims: [usize; 3], what: &str) {
    let (v, pd) = padded(inner, dims);
    let inside: Vec<bool> = v.iter().map(|&x| x < 0.0).collect();
    for rule in RULES {
        let m1 = extract(&v, pd, rule, 1);
        let m2 = extract(&v, pd, rule, 2);
        assert_eq!(m1, m2, "{what}: 1 and 2 threads differ ({rule:?})");
        let r = assert_watertight(&m1, &format!("{what} {rule:?}"));
        // Surfaces separate regions and the region adjacency is a tree: one
        // outward-facing surface (positive volume) per negative region, one
        // inward-facing surface (negative volume) per bounded positive
        // region. Negative regions are 6-connected and positive ones
        // 18-connected under JoinPositive, and the reverse under
        // JoinNegative.
        let regions = match rule {
            FaceRule::Fixed(FaceDecision::JoinPositive) => Some((
                components(&inside, pd, true, false),
                components(&inside, pd, false, true),
            )),
            FaceRule::Fixed(FaceDecision::JoinNegative) => Some((
                components(&inside, pd, true, true),
                components(&inside, pd, false, false),
            )),
            FaceRule::Asymptotic => None,
        };
        if let Some((neg, pos)) = regions {
            let outward = r.components.iter().filter(|c| c.volume > 0.0).count();
            let inward = r.components.iter().filter(|c| c.volume < 0.0).count();
            assert_eq!(outward, neg, "{what} {rule:?}: outward components");
            assert_eq!(inward, pos - 1, "{what} {rule:?}: inward components");
        }
        let cells = GridCells::new(&v, &grid_of(pd), 0.0, rule).expect("valid grid");
        let via_trait = polygonize(&cells, &Settings::default()).expect("polygonize");
        assert_eq!(
            canonical(&via_trait),
            canonical(&m1),
            "{what}: trait path differs"
        );
    }
    let v32: Vec<f32> = v.iter().map(|&x| x as f32).collect();
    let v64: Vec<f64> = v32.iter().map(|&x| f64::from(x)).collect();
    let s = Settings::default();
    assert_eq!(
        extract_grid(&v32, &grid_of(pd), &s).unwrap(),
        extract_grid(&v64, &grid_of(pd), &s).unwrap(),
        "{what}: f32 and f64 differ"
    );
}

/// Deterministic magnitudes in [0.1, 1) so that crossings are generic.
fn magnitude(i: usize, salt: u64) -> f64 {
    let mut h = (i as u64 ^ salt).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    h ^= h >> 29;
    h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    h ^= h >> 32;
    0.1 + 0.9 * (h % 1_000_003) as f64 / 1_000_003.0
}

fn signed(case: u32, n: usize, salt: u64) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let m = magnitude(i, salt);
            if case >> i & 1 == 1 {
                -m
            } else {
                m
            }
        })
        .collect()
}

#[test]
fn all_256_single_cell_cases() {
    for case in 0..256u32 {
        check_grid(&signed(case, 8, 7), [2, 2, 2], &format!("case {case}"));
    }
}

#[test]
fn all_sign_patterns_of_two_cells_along_each_axis() {
    // 12 samples = two cells sharing a face: all 4096 patterns, each axis.
    for dims in [[3, 2, 2], [2, 3, 2], [2, 2, 3]] {
        for case in 0..4096u32 {
            check_grid(
                &signed(case, 12, 11),
                dims,
                &format!("{dims:?} pattern {case}"),
            );
        }
    }
}

#[test]
fn extreme_magnitudes_and_values_at_the_level() {
    // Samples exactly at the level are positive; tiny and huge magnitudes
    // still give vertices strictly inside their edges.
    let dims = [3, 3, 3];
    for salt in 0..40u64 {
        let v: Vec<f64> = (0..27)
            .map(|i| match (magnitude(i, salt) * 10.0) as u32 {
                0 | 1 => 0.0,
                2 | 3 => -1e-300,
                4 => 1e30,
                5 | 6 => -magnitude(i, salt + 1),
                _ => magnitude(i, salt + 2),
            })
            .collect();
        check_grid(&v, dims, &format!("extreme {salt}"));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn random_sign_grids_up_to_8_cubed(
        (dims, vals) in (2usize..=8, 2usize..=8, 2usize..=8).prop_flat_map(|(x, y, z)| {
            (Just([x, y, z]), prop::collection::vec((any::<bool>(), 0.05f64..1.0), x * y * z))
        })
    ) {
        let v: Vec<f64> = vals.iter().map(|&(n, m)| if n { -m } else { m }).collect();
        check_grid(&v, dims, &format!("random {dims:?}"));
    }
}

#[test]
fn output_is_identical_in_one_and_two_thread_pools() {
    // A larger grid with many chunks; threads chosen by the caller's pool.
    let n = 40;
    let grid = Grid::cube(n, -1.0, 1.0);
    let mut v = Vec::with_capacity(grid.len());
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let p = grid.point(x, y, z);
                v.push((p.length() - 0.8 + 0.15 * (7.0 * p.x).sin() * (5.0 * p.y).cos()) as f32);
            }
        }
    }
    let run = |threads| pool(threads).install(|| extract_grid(&v, &grid, &Settings::default()));
    let (a, b) = (run(1).unwrap(), run(2).unwrap());
    assert_eq!(a, b);
    // The same through the settings' own pool.
    let s = Settings {
        exec: Exec::with_threads(2).unwrap(),
        ..Settings::default()
    };
    assert_eq!(extract_grid(&v, &grid, &s).unwrap(), a);
    assert_watertight(&a, "wobbly sphere");
}

#[test]
fn open_at_the_border_but_manifold() {
    // A plane through the grid: one open sheet.
    let grid = Grid::cube(6, 0.0, 1.0);
    let mut v = Vec::new();
    for z in 0..6 {
        for _y in 0..6 {
            for _x in 0..6 {
                v.push(z as f64 - 2.5);
            }
        }
    }
    let m = extract_grid(&v, &grid, &Settings::default()).unwrap();
    let r = m.report();
    assert!(r.manifold && r.oriented && !r.closed);
    assert_eq!((r.components.len(), r.euler), (1, 1));
    assert!((r.area - 1.0).abs() < 1e-12);
    // Normals point to +z (outside is z > 2.5 * h).
    for t in m.triangle_positions() {
        assert!((t[1] - t[0]).cross(t[2] - t[0]).z > 0.0);
    }
}

#[test]
fn malformed_grids_give_clear_errors() {
    let g = Grid::cube(4, 0.0, 1.0);
    let s = Settings::default();
    let e = extract_grid(&[0.0f32; 63], &g, &s).unwrap_err();
    assert!(
        matches!(
            e,
            McError::WrongSize {
                expected: 64,
                got: 63,
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(
        e.to_string(),
        "grid of [4, 4, 4] samples needs 64 values, got 63"
    );

    let mut v = vec![1.0f64; 64];
    v[g.index(1, 2, 3)] = f64::NAN;
    v[g.index(3, 3, 3)] = f64::INFINITY;
    let e = extract_grid(&v, &g, &s).unwrap_err();
    assert!(
        matches!(
            e,
            McError::NonFinite {
                x: 1,
                y: 2,
                z: 3,
                index: 57,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("[1, 2, 3]"), "{e}");
    // Same error for any thread count.
    let s2 = Settings {
        exec: Exec::with_threads(2).unwrap(),
        ..s.clone()
    };
    assert_eq!(
        extract_grid(&v, &g, &s2).unwrap_err().to_string(),
        e.to_string()
    );

    let flat = Grid::new([4, 4, 1], DVec3::ZERO, DVec3::ONE);
    assert!(matches!(
        extract_grid(&[0.0f32; 16], &flat, &s),
        Err(McError::InvalidDims { .. })
    ));
    let bad = Grid::new([2, 2, 2], DVec3::ZERO, DVec3::new(1.0, 0.0, 1.0));
    assert!(matches!(
        extract_grid(&[0.0f32; 8], &bad, &s),
        Err(McError::InvalidGeometry { .. })
    ));
    let nan_level = Settings::at_level(f64::NAN);
    assert!(matches!(
        extract_grid(&[0.0f32; 64], &g, &nan_level),
        Err(McError::InvalidLevel)
    ));
}

#[test]
fn cancellation_and_progress() {
    let g = Grid::cube(20, -1.0, 1.0);
    let v: Vec<f32> = (0..g.len())
        .map(|i| if i % 7 == 0 { -1.0 } else { 1.0 })
        .collect();
    let cancel = Cancel::new();
    cancel.cancel();
    let s = Settings {
        exec: Exec::new().with_cancel(cancel),
        ..Settings::default()
    };
    assert!(matches!(extract_grid(&v, &g, &s), Err(McError::Cancelled)));

    let last = Arc::new(AtomicU32::new(0));
    let seen = last.clone();
    let s = Settings {
        exec: Exec::new().with_progress(move |f| {
            seen.fetch_max(f.to_bits(), Ordering::Relaxed);
        }),
        ..Settings::default()
    };
    extract_grid(&v, &g, &s).unwrap();
    assert_eq!(f32::from_bits(last.load(Ordering::Relaxed)), 1.0);
}

#[test]
fn level_other_than_zero() {
    // Samples are x; level 1.5 puts a plane between x = 1 and x = 2.
    let g = Grid::new([4, 2, 2], DVec3::ZERO, DVec3::ONE);
    let v: Vec<f32> = (0..16).map(|i| (i % 4) as f32).collect();
    let m = extract_grid(&v, &g, &Settings::at_level(1.5)).unwrap();
    for p in m.positions() {
        assert!((p.x - 1.5).abs() < 1e-12);
    }
    // Normal points to +x: values above the level are outside.
    let t = m.triangle(0);
    assert!((t[1] - t[0]).cross(t[2] - t[0]).x > 0.0);
}
