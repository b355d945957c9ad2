//! `tp simplify` end to end: the JSON report against the written file read
//! back by `tp info`, bad targets refused with the option named.

use std::process::Command;

use serde_json::Value;

mod common;

fn tp(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tp"))
        .args(args)
        .output()
        .unwrap()
}

/// The JSON report of a run that must succeed.
fn run_json(args: &[&str]) -> Value {
    let run = tp(args);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    serde_json::from_slice(&run.stdout).unwrap()
}

#[test]
fn simplify_reports_what_it_wrote() {
    let dir = std::env::temp_dir().join(format!("tp-simplify-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("torus.obj");
    let o = out.to_str().unwrap();
    let j = run_json(&[
        "simplify", "@torus", "-o", o, "--ratio", "0.2", "--json", "-q",
    ]);
    assert_eq!(j["certified"], true);
    assert_eq!(j["target_reached"], true);
    assert_eq!(j["repaired"], false);
    assert_eq!(j["input"]["genus"], 1);
    assert_eq!(j["mesh"]["genus"], 1);
    let (n, input) = (
        j["triangles"].as_u64().unwrap(),
        j["input_triangles"].as_u64().unwrap(),
    );
    assert!(n * 5 <= input, "{n} of {input}");
    assert!(j["hausdorff_bound"].as_f64().unwrap() > 0.0);
    let q = &j["quality"];
    assert!(q["min_angle"].as_f64().unwrap() > 0.0);
    let used: u64 = q["valence"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .sum();
    assert_eq!(used, j["mesh"]["vertices"].as_u64().unwrap());
    let info = tp(&["info", "--json", o]);
    let back: Value = serde_json::from_slice(&info.stdout).unwrap();
    assert_eq!(back["triangles"].as_u64(), Some(n));
    assert_eq!(back["genus"], 1);
    // A bad ratio names the option; nothing is written.
    std::fs::remove_file(&out).unwrap();
    let bad = tp(&["simplify", "@torus", "-o", o, "--ratio", "1.5", "-q"]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--ratio"));
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// SIGTERM during a simplification: exit 130, no output, no temporary
/// file beside the input.
#[test]
fn simplify_is_cancelled_by_a_signal() {
    let dir = std::env::temp_dir().join(format!("tp-simplify-signal-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let fine = dir.join("fine.obj");
    let f = fine.to_str().unwrap();
    let made = tp(&["extract", "@sphere", "--eps-rel", "1/300", "-q", "-o", f]);
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let out = dir.join("small.obj");
    let done = common::signalled(
        &[
            "simplify",
            f,
            "--ratio",
            "0.01",
            "-o",
            out.to_str().unwrap(),
        ],
        "-TERM",
        1.0,
    );
    let err = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(130), "{err}");
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(Result::ok)
        .map(|e| e.file_name())
        .collect();
    assert_eq!(left, vec![std::ffi::OsString::from("fine.obj")]);
    std::fs::remove_dir_all(&dir).ok();
}

/// `tp remesh` reports the edge length aimed at and the quality of what
/// it wrote, certified; a bad feature or smallest angle names the option.
#[test]
fn remesh_reports_its_quality() {
    let dir = std::env::temp_dir().join(format!("tp-remesh-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("cube.obj");
    let o = out.to_str().unwrap();
    let j = run_json(&[
        "remesh",
        "@cube",
        "-o",
        o,
        "--edge-length",
        "0.25",
        "--eps",
        "0.01",
        "--json",
        "-q",
    ]);
    assert_eq!(j["certified"], true);
    assert_eq!(j["edge_length"], 0.25);
    assert_eq!(j["mesh"]["genus"], 0);
    assert!(j["triangles"].as_u64().unwrap() > 12);
    let q = &j["quality"];
    assert!(q["min_angle"].as_f64().unwrap() >= 20.0, "{q}");
    let info = tp(&["info", "--json", o]);
    let back: Value = serde_json::from_slice(&info.stdout).unwrap();
    assert_eq!(back["triangles"], j["triangles"]);
    let bad = tp(&["remesh", "@cube", "-o", o, "--feature-angle", "200", "-q"]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--feature-angle"));
    let bad = tp(&["remesh", "@cube", "-o", o, "--min-angle", "70", "-q"]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--min-angle"));
    std::fs::remove_dir_all(&dir).ok();
}

/// `--adaptive` sizes the edges by curvature: the holed plate's flat faces
/// take longer edges than the uniform default, with its genus and a
/// certificate.
#[test]
fn remesh_adaptive_sizes_by_curvature() {
    let dir = std::env::temp_dir().join(format!("tp-remesh-adaptive-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("plate.obj");
    let o = out.to_str().unwrap();
    let triangles = |extra: &[&str]| {
        let mut args = vec!["remesh", "@genus3", "-o", o, "--json", "-q", "--force"];
        args.extend_from_slice(extra);
        let j = run_json(&args);
        assert_eq!(j["certified"], true);
        assert_eq!(j["mesh"]["genus"], 3);
        j["triangles"].as_u64().unwrap()
    };
    let (uniform, adaptive) = (triangles(&[]), triangles(&["--adaptive"]));
    assert!(adaptive < uniform, "{adaptive} against {uniform}");
    std::fs::remove_dir_all(&dir).ok();
}
