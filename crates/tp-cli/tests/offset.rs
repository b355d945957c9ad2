//! `tp offset` and `tp minkowski` end to end: closed-form volumes and
//! bounding boxes from the JSON report, and clear errors.

use std::path::PathBuf;
use std::process::{Command, Output};

use serde_json::Value;

fn tp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tp"))
        .args(args)
        .output()
        .expect("tp runs")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tp-cli-offset-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn offset_grows_and_shrinks_a_mesh() {
    // The built-in cube (side 1) grown by 0.1 and shrunk by 0.1: certified,
    // one component of genus 0 each, the volumes of the closed forms within
    // the bound times the area; a non-finite distance is a clear error.
    use std::f64::consts::PI;
    for (d, volume) in [
        (0.1, 1.0 + 0.6 + 3.0 * PI * 0.01 + 4.0 / 3.0 * PI * 0.001),
        (-0.1, 0.8f64.powi(3)),
    ] {
        let out = temp(&format!("cube-offset-{d}.obj"));
        let run = tp(&[
            "offset",
            "@cube",
            "--distance",
            &d.to_string(),
            "--eps-rel",
            "0.02",
            "--json",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(
            run.status.code(),
            Some(0),
            "{d}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let v: Value = serde_json::from_slice(&run.stdout).unwrap();
        let mesh = &v["mesh"];
        assert_eq!(mesh["components"], 1);
        assert_eq!(mesh["genus"], 0);
        let slack = v["hausdorff_bound"].as_f64().unwrap() * mesh["area"].as_f64().unwrap();
        let got = mesh["volume"].as_f64().unwrap();
        assert!((got - volume).abs() <= slack, "{d}: {got} vs {volume}");
    }
    let run = tp(&[
        "offset",
        "@cube",
        "--distance",
        "nan",
        "-o",
        temp("x.obj").to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("finite"));
}

#[test]
fn minkowski_with_a_ball_or_a_polytope() {
    // The built-in cube plus a ball of radius 0.1 centred at (3, 0, 0): the
    // cube grown by 0.1 around (3, 0, 0). Minus the ball with -B (a ball at
    // (-3, 0, 0)): the cube shrunk by 0.1 around (3, 0, 0) too.
    let ball = temp("ball.json");
    std::fs::write(
        &ball,
        r#"{"transform": {"translate": [3, 0, 0], "node": {"sphere": {"radius": 0.1}}}}"#,
    )
    .unwrap();
    let ball = ball.to_str().unwrap();
    for (extra, half) in [
        (&[][..], 0.6),
        (&["--op", "difference", "--negate-b"][..], 0.4),
    ] {
        let out = temp("sum.obj");
        let mut args = vec!["minkowski", "@cube", ball, "--eps-rel", "0.02", "--json"];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["-o", out.to_str().unwrap()]);
        let run = tp(&args);
        assert_eq!(
            run.status.code(),
            Some(0),
            "{extra:?}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let v: Value = serde_json::from_slice(&run.stdout).unwrap();
        let h = v["hausdorff_bound"].as_f64().unwrap();
        let mesh = &v["mesh"];
        assert_eq!(mesh["components"], 1);
        for (key, want) in [
            ("bbox_min", [3.0 - half, -half, -half]),
            ("bbox_max", [3.0 + half, half, half]),
        ] {
            for (k, w) in want.iter().enumerate() {
                let got = mesh[key][k].as_f64().unwrap();
                assert!((got - w).abs() <= h, "{extra:?} {key}[{k}]: {got} vs {w}");
            }
        }
    }
    // A convex mesh as the tool: the cube plus itself is the cube of side
    // 2 (the box +-1, volume 8 within the bound times the area).
    let out = temp("cc.obj");
    let run = tp(&[
        "minkowski",
        "@cube",
        "@cube",
        "--json",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let v: Value = serde_json::from_slice(&run.stdout).unwrap();
    let h = v["hausdorff_bound"].as_f64().unwrap();
    let mesh = &v["mesh"];
    for k in 0..3 {
        assert!((mesh["bbox_min"][k].as_f64().unwrap() + 1.0).abs() <= h);
        assert!((mesh["bbox_max"][k].as_f64().unwrap() - 1.0).abs() <= h);
    }
    let volume = mesh["volume"].as_f64().unwrap();
    assert!(
        (volume - 8.0).abs() <= h * mesh["area"].as_f64().unwrap(),
        "{volume}"
    );
    // A tool that is not convex, a scene as the solid of a polytope sum, an
    // unknown operation: clear errors.
    let run = tp(&[
        "minkowski",
        "@cube",
        "@torus",
        "-o",
        temp("x.obj").to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("must be convex"));
    let run = tp(&[
        "minkowski",
        ball,
        "@cube",
        "-o",
        temp("x.obj").to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("needs a closed mesh"));
    let run = tp(&[
        "minkowski",
        "@cube",
        ball,
        "--op",
        "union",
        "-o",
        temp("x.obj").to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("sum, difference"));
}
