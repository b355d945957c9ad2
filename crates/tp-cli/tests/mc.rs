//! `tp mc` end to end: grids written as `.npy` (with and without sidecar),
//! topology of the output, axis order, and clear errors for malformed files.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;
use tp_mc::npy::{self, Samples};

fn tp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tp"))
        .args(args)
        .output()
        .expect("tp runs")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tp-cli-mc-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// An ellipsoid with semi-axes (a, b, c) sampled on n^3 points of [-1, 1]^3,
/// stored with x fastest (shape (nz, ny, nx)).
fn ellipsoid(n: usize, a: f64, b: f64, c: f64) -> Vec<f32> {
    let h = 2.0 / (n - 1) as f64;
    let mut v = Vec::with_capacity(n * n * n);
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let p = [x, y, z].map(|i| -1.0 + h * i as f64);
                let r = ((p[0] / a).powi(2) + (p[1] / b).powi(2) + (p[2] / c).powi(2)).sqrt();
                v.push(((r - 1.0) * a.min(b).min(c)) as f32);
            }
        }
    }
    v
}

fn json(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(String::from_utf8_lossy(&out.stdout).trim()).expect("one JSON object")
}

#[test]
fn sphere_grid_with_sidecar_gives_a_closed_sphere() {
    let n = 40;
    let grid = temp("sphere.npy");
    npy::write_npy(
        &grid,
        &[n, n, n],
        Samples::F32(&ellipsoid(n, 0.7, 0.7, 0.7)),
    )
    .unwrap();
    let h = 2.0 / (n - 1) as f64;
    npy::write_sidecar(
        &grid,
        tp_field::DVec3::splat(-1.0),
        tp_field::DVec3::splat(h),
    )
    .unwrap();
    let out = temp("sphere.obj");
    let r = json(&tp(&["mc", s(&grid), "-o", s(&out), "--json"]));
    assert_eq!(r["closed"], true);
    assert_eq!(r["manifold"], true);
    assert_eq!(r["oriented"], true);
    assert_eq!(r["euler"], 2);
    assert_eq!(r["components"], 1);
    let v = r["volume"].as_f64().unwrap();
    let exact = 4.0 / 3.0 * std::f64::consts::PI * 0.343;
    assert!((v - exact).abs() / exact < 0.01, "volume {v}");
    let mesh = tp_field::io::read_mesh(&out).unwrap();
    assert!(mesh.report().closed);
    // The sidecar placed it around the origin.
    let b = mesh.bounds();
    assert!(
        (b.min.x + 0.7).abs() < 0.02 && (b.max.x - 0.7).abs() < 0.02,
        "{b:?}"
    );

    // Options override the sidecar; the table output names the file.
    let out2 = temp("sphere2.ply");
    let o = tp(&[
        "mc",
        s(&grid),
        "-o",
        s(&out2),
        "--spacing",
        "1",
        "--origin",
        "-5",
        "0",
        "0",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("genus") && text.contains("sphere2.ply"),
        "{text}"
    );
    let b = tp_field::io::read_mesh(&out2).unwrap().bounds();
    // Radius 0.7 / h = 13.65 cells around index 19.5.
    assert!(
        (b.min.x - 0.85).abs() < 0.1 && (b.max.x - 28.15).abs() < 0.1,
        "{b:?}"
    );
}

#[test]
fn axis_order_xyz_reads_the_first_axis_as_x() {
    let n = 32;
    // Long along the fastest array axis.
    let grid = temp("ellipsoid.npy");
    npy::write_npy(
        &grid,
        &[n, n, n],
        Samples::F32(&ellipsoid(n, 0.9, 0.4, 0.3)),
    )
    .unwrap();
    let zyx = temp("zyx.obj");
    let xyz = temp("xyz.obj");
    let a = json(&tp(&["mc", s(&grid), "-o", s(&zyx), "--json"]));
    let b = json(&tp(&[
        "mc",
        s(&grid),
        "-o",
        s(&xyz),
        "--json",
        "--axes",
        "xyz",
    ]));
    for r in [&a, &b] {
        assert_eq!(r["closed"], true);
        assert_eq!(r["oriented"], true);
        assert!(r["volume"].as_f64().unwrap() > 0.0);
    }
    let ext = |r: &Value, i: usize| {
        r["bbox_max"][i].as_f64().unwrap() - r["bbox_min"][i].as_f64().unwrap()
    };
    assert!(ext(&a, 0) > 2.0 * ext(&a, 2), "x fastest is x by default");
    assert!(
        ext(&b, 2) > 2.0 * ext(&b, 0),
        "with --axes xyz the fastest axis is z"
    );
}

fn header(descr: &str, fortran: &str, shape: &str) -> Vec<u8> {
    let mut dict =
        format!("{{'descr': '{descr}', 'fortran_order': {fortran}, 'shape': {shape}, }}");
    while (dict.len() + 11) % 64 != 0 {
        dict.push(' ');
    }
    dict.push('\n');
    let mut b = b"\x93NUMPY\x01\x00".to_vec();
    b.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    b.extend_from_slice(dict.as_bytes());
    b
}

fn fails_with(bytes: &[u8], name: &str, expect: &str) {
    let p = temp(name);
    std::fs::write(&p, bytes).unwrap();
    let o = tp(&["mc", s(&p), "-o", s(&temp("never.obj"))]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(expect), "{name}: {err}");
    assert!(!err.contains("panicked"), "{name}: {err}");
}

#[test]
fn malformed_npy_files_give_clear_errors() {
    let data = vec![0u8; 8 * 27];
    let mut int = header("<i8", "False", "(3, 3, 3)");
    int.extend_from_slice(&data);
    fails_with(&int, "int.npy", "unsupported dtype '<i8'");

    let mut big_endian = header(">f4", "False", "(3, 3, 3)");
    big_endian.extend_from_slice(&data[..4 * 27]);
    fails_with(&big_endian, "be.npy", "unsupported dtype '>f4'");

    let mut truncated = header("<f4", "False", "(3, 3, 3)");
    truncated.extend_from_slice(&data[..4 * 27 - 5]);
    fails_with(&truncated, "short.npy", "needs 108");

    let mut flat = header("<f4", "False", "(27,)");
    flat.extend_from_slice(&data[..4 * 27]);
    fails_with(&flat, "flat.npy", "not a 3-D grid");

    let mut fortran = header("<f4", "True", "(3, 3, 3)");
    fortran.extend_from_slice(&data[..4 * 27]);
    fails_with(&fortran, "fortran.npy", "fortran_order");

    fails_with(b"PK\x03\x04 not npy", "zip.npy", "not a .npy file");

    let mut nan = header("<f4", "False", "(3, 3, 3)");
    for i in 0..27 {
        let v = if i == 13 { f32::NAN } else { 1.0 };
        nan.extend_from_slice(&v.to_le_bytes());
    }
    fails_with(&nan, "nan.npy", "[1, 1, 1]");

    let mut tiny = header("<f4", "False", "(1, 3, 3)");
    tiny.extend_from_slice(&data[..4 * 9]);
    fails_with(&tiny, "tiny.npy", "at least 2");

    let mut empty = header("<f4", "False", "(3, 3, 3)");
    for _ in 0..27 {
        empty.extend_from_slice(&1.0f32.to_le_bytes());
    }
    fails_with(&empty, "positive.npy", "no surface at level 0");

    let o = tp(&["mc", s(&temp("missing.npy")), "-o", s(&temp("x.obj"))]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing.npy"));
}

/// A surface that reaches the grid's edge (an ellipsoid 1.3 long in a grid
/// of half-width 1) comes out open with a warning naming the boundary
/// edges; with `--close` it is closed against the grid's boundary: one
/// watertight component of genus 0, no farther than one spacing outside
/// the grid (issue 22, item 13).
#[test]
fn surfaces_at_the_grid_edge_are_reported_or_closed() {
    let n = 30;
    let grid = temp("long.npy");
    npy::write_npy(
        &grid,
        &[n, n, n],
        Samples::F32(&ellipsoid(n, 1.3, 0.6, 0.6)),
    )
    .unwrap();
    let h = 2.0 / (n - 1) as f64;
    npy::write_sidecar(
        &grid,
        tp_field::DVec3::splat(-1.0),
        tp_field::DVec3::splat(h),
    )
    .unwrap();
    let out = temp("long.obj");
    let open = tp(&["mc", s(&grid), "-o", s(&out), "--json"]);
    let r = json(&open);
    assert!(r["boundary_edges"].as_u64().unwrap() > 0);
    let err = String::from_utf8_lossy(&open.stderr);
    assert!(
        err.contains("reaches the grid's edge") && err.contains("--close"),
        "{err}"
    );
    let closed = tp(&["mc", s(&grid), "-o", s(&out), "--close", "--json"]);
    let r = json(&closed);
    assert_eq!(r["boundary_edges"], 0);
    assert_eq!(r["closed"], true);
    assert_eq!(
        (r["components"].as_u64(), r["genus"].as_u64()),
        (Some(1), Some(0))
    );
    assert!(r["volume"].as_f64().unwrap() > 0.0);
    let x_max = r["bbox_max"][0].as_f64().unwrap();
    assert!(x_max > 1.0 && x_max <= 1.0 + h * (1.0 + 1e-9), "{x_max}");
    assert!(!String::from_utf8_lossy(&closed.stderr).contains("warning"));
}
