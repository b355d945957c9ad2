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
    // A scene's min/max field is no distance: the offset goes through a
    // certified mesh of it, and the warning says so. The unit box grown by
    // 0.1 has its closed-form volume.
    let scene = temp("box.json");
    std::fs::write(&scene, r#"{"box": {"size": [1, 1, 1]}}"#).unwrap();
    let run = tp(&[
        "offset",
        scene.to_str().unwrap(),
        "--distance",
        "0.1",
        "--json",
        "-o",
        temp("box-offset.obj").to_str().unwrap(),
    ]);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let v: Value = serde_json::from_slice(&run.stdout).unwrap();
    let warnings = v["warnings"].to_string();
    assert!(
        warnings.contains("box.json") && warnings.contains("through a certified mesh"),
        "{warnings}"
    );
    let pi = std::f64::consts::PI;
    let volume = 1.0 + 6.0 * 0.1 + 3.0 * pi * 0.01 + 4.0 / 3.0 * pi * 0.001;
    let (got, bound, area) = (
        v["mesh"]["volume"].as_f64().unwrap(),
        v["hausdorff_bound"].as_f64().unwrap(),
        v["mesh"]["area"].as_f64().unwrap(),
    );
    assert!((got - volume).abs() <= bound * area, "{got} vs {volume}");
    assert_eq!(v["mesh"]["genus"], 0);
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
    cube_plus_is(&out, "@cube", ([-1.0; 3], [1.0; 3]), 8.0);
    // A tool of two convex parts, the union of its components: an L of two
    // boxes overlapping in a corner, [0, 0.6] x [0, 0.2] x [0, 0.2] and
    // [0, 0.2] x [0, 0.6] x [0, 0.2]. The cube plus it is the union of
    // two boxes, [-0.5, 1.1] x [-0.5, 0.7]^2 and its mirror in x = y:
    // volume 2 * 1.6 * 1.2 * 1.2 - 1.2^3 = 2.88.
    let l_tool = temp("l.obj");
    let mut obj = String::new();
    for (k, hi) in [[0.6, 0.2, 0.2], [0.2, 0.6, 0.2]].iter().enumerate() {
        for c in 0..8 {
            let at = |axis: usize| {
                if c >> (2 - axis) & 1 == 1 {
                    hi[axis]
                } else {
                    0.0
                }
            };
            obj += &format!("v {} {} {}\n", at(0), at(1), at(2));
        }
        // Corner c at bits (x, y, z); outward faces, 1-based with the part's offset.
        for f in [
            [0, 1, 3],
            [0, 3, 2],
            [4, 6, 7],
            [4, 7, 5],
            [0, 4, 5],
            [0, 5, 1],
            [2, 3, 7],
            [2, 7, 6],
            [0, 2, 6],
            [0, 6, 4],
            [1, 5, 7],
            [1, 7, 3],
        ] {
            let o = 8 * k + 1;
            obj += &format!("f {} {} {}\n", f[0] + o, f[1] + o, f[2] + o);
        }
    }
    std::fs::write(&l_tool, obj).unwrap();
    cube_plus_is(
        &out,
        l_tool.to_str().unwrap(),
        ([-0.5, -0.5, -0.5], [1.1, 1.1, 0.7]),
        2.88,
    );
    // Parts that do not overlap: the cube plus two cubes 2 apart is two
    // cubes of side 2 that touch face to face, one box [-1, 3] x [-1, 1]^2
    // of volume 16 (the shared face is interior, ADR 0011).
    cube_plus_is(&out, "@two-cubes", ([-1.0; 3], [3.0, 1.0, 1.0]), 16.0);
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
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("@torus: the tool is not convex") && stderr.contains("convex parts"),
        "{stderr}"
    );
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

/// `tp minkowski @cube TOOL` certified (exit 0) as one solid of genus 0
/// with the bounding box `lo..hi` and `volume`, each within the bound
/// (times the area for the volume).
fn cube_plus_is(out: &std::path::Path, tool: &str, (lo, hi): ([f64; 3], [f64; 3]), volume: f64) {
    let run = tp(&[
        "minkowski",
        "@cube",
        tool,
        "--json",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{tool}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let v: Value = serde_json::from_slice(&run.stdout).unwrap();
    let h = v["hausdorff_bound"].as_f64().unwrap();
    let mesh = &v["mesh"];
    assert_eq!(
        (mesh["components"].as_u64(), mesh["genus"].as_u64()),
        (Some(1), Some(0)),
        "{tool}"
    );
    for k in 0..3 {
        assert!(
            (mesh["bbox_min"][k].as_f64().unwrap() - lo[k]).abs() <= h,
            "{tool}"
        );
        assert!(
            (mesh["bbox_max"][k].as_f64().unwrap() - hi[k]).abs() <= h,
            "{tool}"
        );
    }
    let got = mesh["volume"].as_f64().unwrap();
    assert!(
        (got - volume).abs() <= h * mesh["area"].as_f64().unwrap(),
        "{tool}: {got} vs {volume}"
    );
}
