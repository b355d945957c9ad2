//! Tests of the solver's internals (the public API is tested in
//! `tests/lp.rs`).

use super::*;

#[test]
fn shuffle_is_a_deterministic_permutation() {
    let make = || {
        (0..50)
            .map(|i| Row {
                g: [i as f64, 0.0, 0.0, 0.0],
                h: 0.0,
            })
            .collect::<Vec<_>>()
    };
    let (mut a, mut b) = (make(), make());
    shuffle(&mut a);
    shuffle(&mut b);
    let ka: Vec<f64> = a.iter().map(|r| r.g[0]).collect();
    let kb: Vec<f64> = b.iter().map(|r| r.g[0]).collect();
    assert_eq!(ka, kb);
    let mut sorted = ka.clone();
    sorted.sort_by(f64::total_cmp);
    assert_eq!(sorted, (0..50).map(|i| i as f64).collect::<Vec<_>>());
    assert_ne!(ka, sorted, "50 elements should not stay in order");
}

#[test]
fn reduce_and_lift_preserve_slack() {
    let pivot = Row {
        g: [0.3, -0.9, 0.2, 1.0],
        h: 0.4,
    };
    let row = Row {
        g: [-0.5, 0.1, 0.7, 1.0],
        h: -0.2,
    };
    let p = 3;
    let red = reduce(&row, &pivot, p, 4);
    let w = [0.25, -0.5, 0.75, 0.0];
    let v = lift(&w, &pivot, p, 4);
    assert!((dot(4, &pivot.g, &v) - pivot.h).abs() < 1e-15);
    let slack_full = dot(4, &row.g, &v) - row.h;
    let slack_red = dot(3, &red.g, &w) - red.h;
    assert!((slack_full - slack_red).abs() < 1e-15);
}

#[test]
fn cancel_snaps_noise_only() {
    assert_eq!(cancel(0.1 + 0.2, 0.3), 0.0);
    assert_eq!(cancel(1.0, 0.5), 0.5);
    assert_eq!(cancel(0.0, 0.0), 0.0);
}

#[test]
fn one_dimensional_cases() {
    let mut obj: Objectives = [[0.0; MAXV]; MAXV];
    obj[0][0] = 1.0;
    let rows = [
        Row {
            g: [2.0, 0.0, 0.0, 0.0],
            h: 1.0,
        },
        Row {
            g: [-1.0, 0.0, 0.0, 0.0],
            h: 0.25,
        },
    ];
    let t = solve_1d(&rows, -1.0, 1.0, &obj)[0];
    assert!((t - 0.5).abs() < 1e-11);
    obj[0][0] = -1.0;
    let t = solve_1d(&rows, -1.0, 1.0, &obj)[0];
    assert!((t + 0.25).abs() < 1e-11);
    // Contradictory (only possible through rounding): midpoint, in box.
    let bad = [
        Row {
            g: [1.0, 0.0, 0.0, 0.0],
            h: -0.5,
        },
        Row {
            g: [-1.0, 0.0, 0.0, 0.0],
            h: -0.5,
        },
    ];
    let t = solve_1d(&bad, -1.0, 1.0, &obj)[0];
    assert!(t.abs() < 1e-11);
    // Tiny coefficients give infinite bounds, never NaN.
    let tiny = [
        Row {
            g: [1e-320, 0.0, 0.0, 0.0],
            h: -1.0,
        },
        Row {
            g: [-1e-320, 0.0, 0.0, 0.0],
            h: -1.0,
        },
    ];
    let t = solve_1d(&tiny, -1.0, 1.0, &obj)[0];
    assert!(t.is_finite() && (-1.0..=1.0).contains(&t));
}

#[test]
fn box_vertex_follows_lexicographic_objectives() {
    let mut obj: Objectives = [[0.0; MAXV]; MAXV];
    obj[0] = [0.0, 0.0, 1.0, 0.0];
    obj[1] = [-1.0, 0.0, 5.0, 0.0];
    obj[2] = [0.0, 1.0, 0.0, 0.0];
    let v = box_vertex(3, &[-1.0, -2.0, -3.0, 0.0], &[1.0, 2.0, 3.0, 0.0], &obj);
    assert_eq!(&v[..3], &[-1.0, 2.0, 3.0]);
    // Objectives past the first k still break ties after a projection.
    let mut obj: Objectives = [[0.0; MAXV]; MAXV];
    obj[1] = [1.0, 0.0, 0.0, 0.0];
    obj[3] = [0.0, -1.0, 0.0, 0.0];
    let v = box_vertex(2, &[-1.0, -2.0, 0.0, 0.0], &[1.0, 2.0, 0.0, 0.0], &obj);
    assert_eq!(&v[..2], &[1.0, -2.0]);
}
