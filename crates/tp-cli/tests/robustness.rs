//! Robustness of the commands (issue 22). Outputs are never lost or
//! half-written (items 1, 9 and 15):
//! a write that fails (here: past the file-size limit, as on a full disk)
//! keeps the old file and leaves no temporary one, for `tp sdf` (the
//! `.npy` and its sidecar), `tp mc` and `tp extract`; `tp sdf` refuses
//! extents that overflow; the sidecar records the axis order and `tp mc`
//! reads it back; progress shows as plain lines without a terminal (item
//! 8); solids without bounds are named with the option that gives a domain
//! (item 14).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;
use tp_mc::npy::{self, Data};

mod common;

fn tp_path() -> &'static str {
    env!("CARGO_BIN_EXE_tp")
}

fn tp(args: &[&str]) -> Output {
    Command::new(tp_path())
        .args(args)
        .output()
        .expect("tp runs")
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tp-cli-files-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `tp ARGS` under a file-size limit of a few kilobytes.
fn tp_limited(args: &[&str]) -> Output {
    let quoted: Vec<String> = args.iter().map(|a| format!("'{a}'")).collect();
    Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -f 8 && exec '{}' {}",
            tp_path(),
            quoted.join(" ")
        ))
        .output()
        .expect("sh runs")
}

fn temporaries(d: &Path) -> Vec<String> {
    std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".tp-"))
        .collect()
}

#[test]
fn failed_writes_keep_the_old_output() {
    let d = dir("limit");
    // A mesh to sample, and a grid to march (written without the limit).
    let mesh = d.join("torus.obj");
    let made = tp(&["extract", "@torus", "--eps-rel", "0.05", "-o", s(&mesh)]);
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let grid = d.join("grid.npy");
    let made = tp(&["sdf", s(&mesh), "--res", "48", "-o", s(&grid)]);
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let old = b"old content\n";
    let cases: [(&str, Vec<&str>); 3] = [
        ("sdf.npy", vec!["sdf", s(&mesh), "--res", "64", "-o"]),
        ("mc.obj", vec!["mc", s(&grid), "-o"]),
        (
            "extract.obj",
            vec!["extract", "@torus", "--eps-rel", "0.02", "-o"],
        ),
    ];
    for (name, mut args) in cases {
        let out = d.join(name);
        std::fs::write(&out, old).unwrap();
        let side = npy::sidecar_path_for(&out);
        std::fs::write(&side, old).unwrap();
        args.push(s(&out));
        let run = tp_limited(&args);
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(1), "{name}: {err}");
        assert!(
            err.contains("File too large") || err.contains("too large"),
            "{name}: {err}"
        );
        assert_eq!(
            std::fs::read(&out).unwrap(),
            old,
            "{name}: the old output was changed"
        );
        assert_eq!(
            std::fs::read(&side).unwrap(),
            old,
            "{name}: the old sidecar was changed"
        );
        assert!(
            temporaries(&d).is_empty(),
            "{name}: {:?} left",
            temporaries(&d)
        );
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn sdf_refuses_extents_that_overflow() {
    let d = dir("huge");
    let mesh = d.join("huge.obj");
    std::fs::write(
        &mesh,
        "v 1e308 0 0\nv -1e308 0 0\nv 0 1e308 0\nv 0 0 1e308\nf 1 3 4\nf 2 4 3\nf 1 4 2\nf 1 2 3\n",
    )
    .unwrap();
    let out = d.join("huge.npy");
    let run = tp(&["sdf", s(&mesh), "-o", s(&out)]);
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("huge.obj") && err.contains("overflows"),
        "{err}"
    );
    assert!(!out.exists() && !npy::sidecar_path_for(&out).exists());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn sdf_axes_are_recorded_and_read_back() {
    let d = dir("axes");
    let mesh = d.join("torus.obj");
    assert!(
        tp(&["extract", "@torus", "--eps-rel", "0.05", "-o", s(&mesh)])
            .status
            .success()
    );
    let (zyx, xyz) = (d.join("zyx.npy"), d.join("xyz.npy"));
    for (out, axes) in [(&zyx, "zyx"), (&xyz, "xyz")] {
        let run = tp(&["sdf", s(&mesh), "--res", "24", "--axes", axes, "-o", s(out)]);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let meta = npy::read_sidecar(out).unwrap().unwrap();
        assert_eq!(meta.axes.map(npy::AxisOrder::name), Some(axes));
    }
    // The same samples, transposed: zyx[k][j][i] == xyz[i][j][k].
    let (a, b) = (npy::read_npy(&zyx).unwrap(), npy::read_npy(&xyz).unwrap());
    let (sa, sb) = (a.shape.clone(), b.shape.clone());
    assert_eq!(sa, vec![sb[2], sb[1], sb[0]]);
    let (Data::F32(va), Data::F32(vb)) = (&a.data, &b.data) else {
        panic!("f32 by default");
    };
    for k in 0..sa[0] {
        for j in 0..sa[1] {
            for i in 0..sa[2] {
                assert_eq!(
                    va[(k * sa[1] + j) * sa[2] + i],
                    vb[(i * sb[1] + j) * sb[2] + k]
                );
            }
        }
    }
    // `tp mc` takes the order from the sidecar: the same closed torus
    // (positive volume, genus 1) either way; read the wrong way round it
    // would be mirrored and inside out (negative volume). The volumes agree
    // to the cells whose ambiguous faces the two lattice orientations
    // triangulate differently.
    let mut volumes = Vec::new();
    for grid in [&zyx, &xyz] {
        let out = grid.with_extension("obj");
        let run = tp(&["mc", s(grid), "-o", s(&out), "--json"]);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let v: Value = serde_json::from_slice(&run.stdout).unwrap();
        assert_eq!(v["genus"], 1);
        volumes.push(v["volume"].as_f64().unwrap());
    }
    assert!(
        volumes[0] > 0.0 && (volumes[0] - volumes[1]).abs() < 0.01 * volumes[0],
        "{volumes:?}"
    );
    // Given the other order explicitly, the grid is read mirrored: its x
    // then spans the torus's thickness.
    let out = d.join("wrong.obj");
    let run = tp(&["mc", s(&xyz), "--axes", "zyx", "-o", s(&out), "--json"]);
    let v: Value = serde_json::from_slice(&run.stdout).unwrap();
    let span = v["bbox_max"][0].as_f64().unwrap() - v["bbox_min"][0].as_f64().unwrap();
    assert!(span < 1.0, "read as zyx: {v}");
    std::fs::remove_dir_all(&d).unwrap();
}

/// Each cause is said once (issue 22, item 16): errors that print their
/// source are not followed by it again.
#[test]
fn errors_name_each_cause_once() {
    for args in [
        &["info", "no-such-file.obj"][..],
        &["mc", "no-such-file.npy", "-o", "x.obj"][..],
    ] {
        let run = tp(args);
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(1), "{err}");
        assert_eq!(err.matches("os error 2").count(), 1, "{err}");
    }
}

/// Without a terminal, progress comes as plain lines (issue 22, item 8;
/// `TP_PROGRESS_SECONDS=0` prints one at every update), and `--quiet`
/// silences them, in extract, sdf and mc.
#[test]
fn progress_shows_without_a_terminal_unless_quiet() {
    let d = dir("progress");
    let grid = d.join("g.npy");
    let mesh = d.join("m.obj");
    let runs: [(&str, Vec<&str>); 3] = [
        (
            "extracting",
            vec!["extract", "@torus", "--eps-rel", "0.05", "-o", s(&mesh)],
        ),
        (
            "sampling",
            vec!["sdf", "@torus", "--res", "32", "-o", s(&grid)],
        ),
        ("marching cubes", vec!["mc", s(&grid), "-o", s(&mesh)]),
    ];
    for (what, args) in runs {
        for quiet in [false, true] {
            let mut args = args.clone();
            if quiet {
                args.push("--quiet");
            }
            let run = Command::new(tp_path())
                .args(&args)
                .env("TP_PROGRESS_SECONDS", "0")
                .output()
                .unwrap();
            assert!(
                run.status.success(),
                "{}",
                String::from_utf8_lossy(&run.stderr)
            );
            let err = String::from_utf8_lossy(&run.stderr);
            let lines = err
                .lines()
                .filter(|l| l.starts_with(&format!("tp: {what}: ")))
                .count();
            assert_eq!(lines > 0, !quiet, "{what} quiet {quiet}: {err}");
        }
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// A definite quadric and an offset sphere have bounds and extract without
/// a domain; an indefinite quadric (a hyperboloid) is refused with an error
/// naming `--domain`, and extracts with it (issue 22, item 14).
#[test]
fn solids_without_bounds_name_the_domain_option() {
    let d = dir("domain");
    let scene = |name: &str, text: &str| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let ellipsoid = scene(
        "ellipsoid.json",
        r#"{"quadric": {"a": [[1, 0, 0], [0, 4, 0], [0, 0, 1]], "b": [0, 0, 0], "c": -1}}"#,
    );
    let grown = scene(
        "grown.json",
        r#"{"offset": {"distance": 0.2, "node": {"sphere": {"radius": 1}}}}"#,
    );
    let hyperboloid = scene(
        "hyperboloid.json",
        r#"{"quadric": {"a": [[1, 0, 0], [0, 1, 0], [0, 0, -1]], "b": [0, 0, 0], "c": -1}}"#,
    );
    let out = d.join("out.obj");
    for (input, want) in [(&ellipsoid, Some(0)), (&grown, Some(3))] {
        let run = tp(&["extract", s(input), "--eps-rel", "0.05", "-o", s(&out)]);
        assert_eq!(
            run.status.code(),
            want,
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
    }
    let run = tp(&["extract", s(&hyperboloid), "-o", s(&out)]);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("--domain"));
    let run = tp(&[
        "extract",
        s(&hyperboloid),
        "--domain",
        "-2",
        "-2",
        "-1",
        "2",
        "2",
        "1",
        "--eps-rel",
        "0.05",
        "-o",
        s(&out),
    ]);
    assert!(
        matches!(run.status.code(), Some(0 | 3)),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let run = tp(&[
        "extract",
        s(&hyperboloid),
        "--domain",
        "1",
        "0",
        "0",
        "0",
        "1",
        "1",
        "-o",
        s(&out),
    ]);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("X0 < X1"));
    std::fs::remove_dir_all(&d).unwrap();
}

/// Item 16: numbers keep seven significant digits at any scale; a part
/// at 1e-9 used to read `0.000000` and one at 1e308 printed 300 digits.
#[test]
fn numbers_are_readable_at_any_scale() {
    let d = dir("scales");
    for (scale, want) in [("1e-9", "1.000000e-9"), ("1e308", "1.000000e308")] {
        let path = d.join(format!("tet-{scale}.obj"));
        std::fs::write(
            &path,
            format!("v 0 0 0\nv {scale} 0 0\nv 0 {scale} 0\nv 0 0 {scale}\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"),
        )
        .unwrap();
        let out = tp(&["info", s(&path)]);
        let text = String::from_utf8_lossy(&out.stdout);
        let bounds = text.lines().find(|l| l.contains("bounds")).unwrap();
        assert!(bounds.contains(want) && bounds.len() < 120, "{bounds}");
        assert!(!text.contains("0.000000,"), "{text}");
    }
}

/// A TERM that arrives while a certified command still reads its input
/// exits 130 like one during the work (the handler is installed before
/// the read), with nothing written: extract, boolean and offset on a
/// 45 MB OBJ (two million unreferenced vertices and a tetrahedron, so the
/// reading is long and the rest is short) signalled 0.3 s in.
#[cfg(unix)]
#[test]
fn signals_while_reading_the_input_exit_130() {
    use std::fmt::Write as _;
    let d = dir("signal-read");
    let input = d.join("slow.obj");
    let mut text = String::with_capacity(48 << 20);
    for k in 0..2_000_000 {
        writeln!(text, "v {}.5 {}.25 7.125", k % 1000 + 10, k / 1000).unwrap();
    }
    text.push_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n");
    let b = 2_000_001;
    for [i, j, l] in [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] {
        writeln!(text, "f {} {} {}", b + i, b + j, b + l).unwrap();
    }
    std::fs::write(&input, text).unwrap();
    let out = d.join("out.obj");
    let (i, o) = (s(&input), s(&out));
    for args in [
        vec!["extract", i, "-o", o],
        vec!["boolean", i, "@sphere", "--op", "union", "-o", o],
        vec!["offset", i, "--distance", "0.1", "-o", o],
    ] {
        let done = common::signalled(&args, "-TERM", 0.3);
        let err = String::from_utf8_lossy(&done.stderr);
        assert_eq!(done.status.code(), Some(130), "{}: {err}", args[0]);
        assert!(!out.exists(), "{}: wrote {o}", args[0]);
        assert!(
            temporaries(&d).is_empty(),
            "{}: {:?}",
            args[0],
            temporaries(&d)
        );
    }
    std::fs::remove_dir_all(&d).ok();
}
