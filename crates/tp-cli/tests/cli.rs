//! The `tp` binary end to end.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

mod common;

fn tp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tp"))
        .args(args)
        .output()
        .expect("tp runs")
}

fn json_lines(out: &Output) -> Vec<Value> {
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
        .collect()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tp-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn info_json_on_builtins_has_the_documented_keys() {
    let out = tp(&[
        "info",
        "--json",
        "@torus",
        "@genus3",
        "@open-cylinder",
        "@two-cubes",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let objs = json_lines(&out);
    assert_eq!(objs.len(), 4);
    for key in [
        "vertices",
        "triangles",
        "components",
        "euler",
        "genus",
        "closed",
        "manifold",
        "oriented",
        "volume",
        "area",
        "boundary_edges",
        "nonmanifold_edges",
    ] {
        assert!(objs.iter().all(|o| o.get(key).is_some()), "missing {key}");
    }
    assert_eq!(
        (objs[0]["euler"].as_i64(), objs[0]["genus"].as_u64()),
        (Some(0), Some(1))
    );
    assert_eq!(objs[1]["genus"].as_u64(), Some(3));
    assert!(objs[2]["genus"].is_null() && objs[2]["volume"].is_null());
    assert_eq!(objs[2]["boundary_edges"].as_u64(), Some(96));
    assert_eq!(objs[3]["components"].as_u64(), Some(2));
}

#[test]
fn info_table_is_readable() {
    let out = tp(&["info", "@fin"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("non-manifold 1"), "{text}");
    assert!(text.contains("closed") && text.contains("genus"));
}

#[test]
fn unreadable_files_fail_with_the_path_on_stderr() {
    let missing = temp("does-not-exist.obj");
    let bad = temp("garbage.stl");
    std::fs::write(&bad, b"this is not an stl file").unwrap();
    for path in [&missing, &bad] {
        let out = tp(&["info", path.to_str().unwrap()]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(path.file_name().unwrap().to_str().unwrap()),
            "{err}"
        );
    }
    // A good file among bad ones is still reported; the exit code still fails.
    let out = tp(&["info", "--json", "@cube", missing.to_str().unwrap()]);
    assert!(!out.status.success());
    assert_eq!(json_lines(&out).len(), 1);
    let out = tp(&["info", "@no-such-shape"]);
    assert!(!out.status.success());
    let out = tp(&["info", "--weld", "-1", "@cube"]);
    assert!(!out.status.success());
}

#[test]
fn written_files_report_like_the_builtin() {
    let path = temp("torus-for-info.ply");
    let mesh = tp_field::shapes::named("torus").unwrap();
    tp_field::io::write_mesh(&path, &mesh).unwrap();
    let out = tp(&["info", "--json", path.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let o = &json_lines(&out)[0];
    assert_eq!(o["triangles"].as_u64(), Some(mesh.triangle_count() as u64));
    assert_eq!(o["genus"].as_u64(), Some(1));
    // The format override reads a file whose extension says nothing.
    let odd = temp("torus.bin");
    std::fs::copy(&path, &odd).unwrap();
    assert!(!tp(&["info", odd.to_str().unwrap()]).status.success());
    let out = tp(&["info", "--json", "--format", "ply", odd.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn selftest_checks_every_format() {
    let out = tp(&["selftest"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("all 20 checks agree"), "{text}");
}

#[test]
fn sdf_writes_the_grid_with_its_sidecar() {
    let mesh_path = temp("sdf-torus.obj");
    let mesh = tp_field::shapes::torus(1.0, 0.3, 24, 12);
    tp_field::io::write_mesh(&mesh_path, &mesh).unwrap();
    let out = temp("sdf-torus.npy");
    let run = tp(&[
        "sdf",
        mesh_path.to_str().unwrap(),
        "--res",
        "20",
        "--dtype",
        "f64",
        "--json",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let info: Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(info["sign"], "pseudonormal");
    let arr = tp_mc::npy::read_npy(&out).unwrap();
    let dims = arr.grid_dims().unwrap();
    assert_eq!(dims[0], 20, "longest axis gets --res samples");
    let meta = tp_mc::npy::read_sidecar(&out).unwrap().expect("sidecar");
    let (origin, h) = (meta.origin.unwrap(), meta.spacing.unwrap());
    let values = match arr.data {
        tp_mc::npy::Data::F64(v) => v,
        _ => panic!("f64 requested"),
    };
    // Spot-check against the library's own field, bit for bit.
    let sdf = tp_field::MeshSdf::new(&tp_field::io::read_mesh(&mesh_path).unwrap()).unwrap();
    for i in (0..values.len()).step_by(97) {
        let (x, y, z) = (
            i % dims[0],
            (i / dims[0]) % dims[1],
            i / (dims[0] * dims[1]),
        );
        let p = origin + h * tp_field::DVec3::new(x as f64, y as f64, z as f64);
        assert_eq!(values[i], tp_field::ScalarField::value(&sdf, p));
    }
    assert!(!tp(&[
        "sdf",
        mesh_path.to_str().unwrap(),
        "--res",
        "1",
        "-o",
        out.to_str().unwrap()
    ])
    .status
    .success());
}

#[test]
fn extract_uniform_on_a_scene_and_refuses_to_pretend_certification() {
    let scene = temp("two-spheres.json");
    std::fs::write(
        &scene,
        r#"{"union": [{"transform": {"translate": [-1.5, 0, 0], "node": {"sphere": {"radius": 1}}}},
                      {"transform": {"translate": [1.5, 0, 0], "node": {"sphere": {"radius": 1}}}}]}"#,
    )
    .unwrap();
    let out = temp("two-spheres.obj");
    let run = tp(&[
        "extract",
        scene.to_str().unwrap(),
        "--uniform",
        "48",
        "--json",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let v: Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(v["certified"], false);
    assert_eq!(v["mesh"]["components"].as_u64(), Some(2));
    assert_eq!(v["mesh"]["genus"].as_u64(), Some(0));
    assert_eq!(v["mesh"]["closed"], true);
}

#[test]
fn extract_certified_reports_and_exit_codes() {
    // Two unit spheres 0.02 apart, off the lattice's symmetry planes.
    let scene = temp("close-spheres.json");
    std::fs::write(
        &scene,
        r#"{"union": [{"transform": {"translate": [-1.01, 0.013, 0], "node": {"sphere": {"radius": 1}}}},
                      {"transform": {"translate": [1.01, -0.007, 0], "node": {"sphere": {"radius": 1}}}}]}"#,
    )
    .unwrap();
    let out = temp("close-spheres.ply");
    let extract = |extra: &[&str]| {
        let mut a = vec![
            "extract",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        tp(&a)
    };
    // A fraction is accepted as written in the help (1/16 = 0.0625).
    let run = extract(&["--eps-rel", "1/16", "--json"]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(0), "{stderr}");
    let v: Value = serde_json::from_slice(&run.stdout).unwrap();
    for key in [
        "certified",
        "uncertified_cells",
        "hausdorff_bound",
        "leaf_cells",
        "max_depth_reached",
        "seconds",
        "mesh",
        "depth_histogram",
        "leaves",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["certified"], true);
    assert_eq!(v["uncertified_cells"], 0);
    assert_eq!(v["mesh"]["components"].as_u64(), Some(2));
    assert_eq!(v["mesh"]["closed"], true);
    let bound = v["hausdorff_bound"].as_f64().unwrap();
    // The bounds: x in [-2.01, 2.01], y in [-1.007, 1.013], z in [-1, 1].
    let diag = (4.02f64 * 4.02 + 2.02 * 2.02 + 2.0 * 2.0).sqrt();
    assert!(bound > 0.0 && bound <= 0.0625 * diag * 3f64.sqrt() * (1.0 + 1e-9));
    // The written file is the mesh reported.
    let info = tp(&["info", "--json", out.to_str().unwrap()]);
    let w: Value = serde_json::from_slice(&info.stdout).unwrap();
    assert_eq!(w["triangles"], v["mesh"]["triangles"]);

    // Too shallow to separate them: the mesh is written, exit code 3.
    let run = extract(&["--eps-rel", "0.25", "--max-depth", "3", "--json"]);
    assert_eq!(
        run.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let v: Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(v["certified"], false);
    assert!(v["uncertified_cells"].as_u64().unwrap() > 0);
    assert!(v["uncertified"][0]["criterion"].is_string());
    // The human summary says so.
    let run = extract(&["--eps-rel", "0.25", "--max-depth", "3"]);
    assert_eq!(run.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&run.stderr).contains("NOT CERTIFIED"));

    // Impossible parameters are errors (exit 1), naming the option.
    for (bad, needle) in [
        (vec!["--eps=-1"], "--eps"),
        (vec!["--eps-rel", "0"], "--eps-rel"),
        (vec!["--eps-rel", "nan"], "--eps-rel"),
        (vec!["--eps-rel", "1/0"], "--eps-rel"),
        (vec!["--max-depth", "40"], "depth"),
        (vec!["--eps", "1e-12"], "depth"),
    ] {
        let run = extract(&bad);
        assert_eq!(run.status.code(), Some(1), "{bad:?}");
        let e = String::from_utf8_lossy(&run.stderr);
        assert!(e.contains(needle), "{bad:?}: {e}");
    }
    // --eps and --eps-rel together is a usage error.
    let run = extract(&["--eps", "0.1", "--eps-rel", "0.1"]);
    assert_eq!(run.status.code(), Some(2));
    // So is a fraction that is not one.
    let run = extract(&["--eps-rel", "1/x"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("not a number"));
    // An unreadable input names the file; nothing is written.
    let missing = temp("no-such-mesh.obj");
    let out2 = temp("never-written.obj");
    let _ = std::fs::remove_file(&out2);
    let run = tp(&[
        "extract",
        missing.to_str().unwrap(),
        "-o",
        out2.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("no-such-mesh.obj"));
    assert!(!out2.exists());
}

#[test]
fn extract_places_feature_vertices_and_flat_cells_unless_turned_off() {
    let scene = temp("turned-box.json");
    std::fs::write(
        &scene,
        r#"{"transform": {"rotate": {"axis": [0.3, 0.5, 1], "degrees": 17}, "node": {"box": {"size": [1, 0.7, 0.5]}}}}"#,
    )
    .unwrap();
    let out = temp("turned-box.obj");
    let run = |extra: &[&str]| {
        let mut a = vec![
            "extract",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ];
        a.extend_from_slice(&["--eps-rel", "1/16", "--json", "-q"]);
        a.extend_from_slice(extra);
        let run = tp(&a);
        assert_eq!(
            run.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        serde_json::from_slice::<Value>(&run.stdout).unwrap()
    };
    let all = run(&[]);
    let sharp = &all["features"];
    assert!(sharp["vertices"].as_u64().unwrap() > 0, "{sharp}");
    assert!(sharp["face_points"].as_u64().unwrap() > 0, "{sharp}");
    let plain = &run(&["--no-features"])["features"];
    for key in ["vertices", "face_points", "fallbacks"] {
        assert_eq!(plain[key], 0, "{plain}");
    }
    // A sharper angle than the box's right angles finds no crease.
    assert_eq!(run(&["--feature-angle", "100"])["features"]["vertices"], 0);
    // Flat faces, creases and corners get cells larger than eps unless
    // turned off: fewer triangles, a bound no larger (here the box's
    // cells hold it exactly, up to rounding).
    let fine = run(&["--no-flat-cells"]);
    assert!(
        all["leaves"]["flat"].as_u64().unwrap() > 0,
        "{}",
        all["leaves"]
    );
    assert_eq!(fine["leaves"]["flat"], 0);
    let triangles = |v: &Value| v["mesh"]["triangles"].as_u64().unwrap();
    assert!(triangles(&all) < triangles(&fine));
    let bound = |v: &Value| v["hausdorff_bound"].as_f64().unwrap();
    assert!(
        bound(&all) <= bound(&fine),
        "{} > {}",
        bound(&all),
        bound(&fine)
    );
    let bad = tp(&[
        "extract",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--feature-angle",
        "0",
    ]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--feature-angle"));
}

#[test]
fn extract_remeshes_a_builtin_mesh_with_its_topology() {
    let out = temp("torus-remeshed.obj");
    let run = tp(&[
        "extract",
        "@torus",
        "--eps-rel",
        "0.03",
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
    assert_eq!(v["mesh"]["genus"].as_u64(), Some(1));
    assert_eq!(v["mesh"]["components"].as_u64(), Some(1));
}

#[test]
fn demo_certifies_what_a_uniform_grid_gets_wrong() {
    let dir = temp("demo-out");
    let run = tp(&["demo", "-o", dir.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&run.stdout);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{text}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(text.contains("CERTIFIED: same genus"), "{text}");
    assert!(text.contains("WRONG topology"), "{text}");
    // The written certified mesh has the scene's topology (by construction:
    // a plate of genus 4 and a ball), read back by `tp info`.
    let info = tp(&[
        "info",
        "--json",
        dir.join("demo-certified.obj").to_str().unwrap(),
    ]);
    let v: Value = serde_json::from_slice(&info.stdout).unwrap();
    assert_eq!(v["components"].as_u64(), Some(2));
    assert_eq!(v["euler"].as_i64(), Some(2 + (2 - 2 * 4)));
    assert_eq!(v["closed"], true);
}

#[test]
fn boolean_and_csg_end_to_end() {
    // A built-in cube mesh minus a scene's cylinder through it: genus 1, in
    // every output format.
    let hole = temp("hole.json");
    std::fs::write(
        &hole,
        r#"{"transform": {"rotate": {"axis": [1, 0.3, 0], "degrees": 12}, "node": {"cylinder": {"radius": 0.2, "height": 3}}}}"#,
    )
    .unwrap();
    for ext in ["obj", "stl", "ply", "glb"] {
        let out = temp(&format!("cube-minus-hole.{ext}"));
        let run = tp(&[
            "boolean",
            "@cube",
            hole.to_str().unwrap(),
            "--op",
            "difference",
            "--eps-rel",
            "0.05",
            "--json",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(
            run.status.code(),
            Some(0),
            "{ext}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let v: Value = serde_json::from_slice(&run.stdout).unwrap();
        for key in [
            "certified",
            "uncertified_cells",
            "hausdorff_bound",
            "leaf_cells",
            "max_depth_reached",
            "seconds",
            "warnings",
            "mesh",
        ] {
            assert!(v.get(key).is_some(), "missing {key}");
        }
        assert_eq!(v["mesh"]["genus"].as_u64(), Some(1), "{ext}");
        let info = tp(&["info", "--json", out.to_str().unwrap()]);
        let w: Value = serde_json::from_slice(&info.stdout).unwrap();
        assert_eq!(w["genus"].as_u64(), Some(1), "{ext} read back");
    }
    // Union and intersection of the cube and a ball (a TOML scene) that
    // pokes out of its +x face.
    let ball = temp("ball.toml");
    std::fs::write(
        &ball,
        "[transform]\ntranslate = [0.5, 0.013, 0.0]\nnode = { sphere = { radius = 0.4 } }\n",
    )
    .unwrap();
    for (op, genus, comps) in [("union", 0, 1), ("intersection", 0, 1)] {
        let out = temp(&format!("cube-{op}-ball.obj"));
        let run = tp(&[
            "boolean",
            "@cube",
            ball.to_str().unwrap(),
            "--op",
            op,
            "--json",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(run.status.code(), Some(0), "{op}");
        let v: Value = serde_json::from_slice(&run.stdout).unwrap();
        assert_eq!(v["mesh"]["genus"].as_u64(), Some(genus), "{op}");
        assert_eq!(v["mesh"]["components"].as_u64(), Some(comps), "{op}");
    }
    // An open mesh operand: a warning in the report and on stderr.
    let out = temp("tube-union.obj");
    let run = tp(&[
        "boolean",
        "@open-cylinder",
        ball.to_str().unwrap(),
        "--op",
        "union",
        "--eps-rel",
        "0.1",
        "--json",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(matches!(run.status.code(), Some(0 | 3)));
    let v: Value = serde_json::from_slice(&run.stdout).unwrap();
    assert!(
        v["warnings"][0]
            .as_str()
            .unwrap()
            .contains("@open-cylinder"),
        "{v}"
    );
    assert!(String::from_utf8_lossy(&run.stderr).contains("warning"));

    // tp csg: the same report for a scene.
    let scene = temp("drilled.json");
    std::fs::write(
        &scene,
        r#"{"difference": [{"box": {"size": [2, 2, 1]}},
                           {"transform": {"translate": [-0.5, 0.01, 0], "node": {"cylinder": {"radius": 0.3, "height": 3}}}},
                           {"transform": {"translate": [0.5, 0.02, 0], "node": {"cylinder": {"radius": 0.3, "height": 3}}}}]}"#,
    )
    .unwrap();
    let out = temp("drilled.stl");
    let run = tp(&[
        "csg",
        scene.to_str().unwrap(),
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
    assert_eq!(v["certified"], true);
    assert_eq!(v["mesh"]["genus"].as_u64(), Some(2));

    // Errors: exit 1 with the cause named, nothing written.
    let never = temp("never.obj");
    let _ = std::fs::remove_file(&never);
    let bad_scene = temp("bad.json");
    std::fs::write(&bad_scene, r#"{"union": [{"sphere": {"radius": -1}}]}"#).unwrap();
    let missing = temp("missing.obj");
    for (args, needle) in [
        (vec!["csg", bad_scene.to_str().unwrap()], "radius"),
        (
            vec![
                "boolean",
                missing.to_str().unwrap(),
                "@cube",
                "--op",
                "union",
            ],
            "missing.obj",
        ),
        (
            vec![
                "boolean",
                "@cube",
                "@torus",
                "--op",
                "union",
                "--eps-rel",
                "2",
            ],
            "--eps-rel",
        ),
    ] {
        let mut a = args.clone();
        a.extend_from_slice(&["-o", never.to_str().unwrap()]);
        let run = tp(&a);
        assert_eq!(run.status.code(), Some(1), "{args:?}");
        let e = String::from_utf8_lossy(&run.stderr);
        assert!(e.contains(needle), "{args:?}: {e}");
        assert!(!never.exists(), "{args:?} wrote a file");
    }
    // An unknown operation is a usage error.
    let run = tp(&[
        "boolean",
        "@cube",
        "@torus",
        "--op",
        "xor",
        "-o",
        never.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(2));
}

/// An output that is one of the inputs (also through a link) is refused
/// before any work and the input is left as it was; `--force` writes it.
#[test]
fn outputs_that_are_inputs_are_refused() {
    let mesh = temp("refuse-input.obj");
    let out = tp(&[
        "extract",
        "@torus",
        "--eps-rel",
        "1/8",
        "-o",
        mesh.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let before = std::fs::read(&mesh).unwrap();
    let link = temp("refuse-link.obj");
    let _ = std::fs::remove_file(&link);
    #[cfg(unix)]
    std::os::unix::fs::symlink(&mesh, &link).unwrap();
    #[cfg(not(unix))]
    std::fs::copy(&mesh, &link).unwrap();
    let m = mesh.to_str().unwrap();
    let npy = temp("refuse-input.npy");
    let cases: Vec<Vec<&str>> = vec![
        vec!["extract", m, "-o", m],
        vec!["extract", m, "--uniform", "16", "-o", m],
        vec!["boolean", "@sphere", m, "--op", "union", "-o", m],
        vec!["sdf", m, "--res", "8", "-o", m],
        #[cfg(unix)]
        vec!["extract", link.to_str().unwrap(), "-o", m],
    ];
    for args in &cases {
        let out = tp(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains("the output is the input"), "{args:?}: {err}");
        assert_eq!(
            std::fs::read(&mesh).unwrap(),
            before,
            "{args:?} changed the input"
        );
    }
    let sdf = tp(&["sdf", m, "--res", "8", "-o", npy.to_str().unwrap()]);
    assert!(
        sdf.status.success(),
        "{}",
        String::from_utf8_lossy(&sdf.stderr)
    );
    let n = npy.to_str().unwrap();
    let out = tp(&["mc", n, "-o", n]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let forced = tp(&["extract", m, "--eps-rel", "1/8", "-o", m, "--force"]);
    assert!(
        forced.status.success(),
        "{}",
        String::from_utf8_lossy(&forced.stderr)
    );
}

/// A bad output path (no format, an unknown one, a directory, a missing
/// directory) is an error before any work; a file name of 250 bytes is
/// written (the temporary file's name does not grow with it), and no
/// temporary file is left.
#[test]
fn output_paths_are_checked_first() {
    let dir = temp("out-dir");
    std::fs::create_dir_all(&dir).unwrap();
    let missing = dir.join("no-such-dir").join("a.obj");
    let mut cases = vec![
        (dir.join("out"), "no file extension"),
        (dir.join("o.xyz"), "unknown mesh format \"xyz\""),
        (dir.clone(), "is a directory"),
        (missing, "no such directory"),
    ];
    // A directory that takes no new files (even for root): /proc.
    let unwritable = Path::new("/proc/tp-out.obj");
    if cfg!(target_os = "linux") {
        cases.push((unwritable.to_path_buf(), "cannot write files there"));
        for args in [
            ["sdf", "@torus", "--res", "64", "-o", "/proc/tp-out.npy"],
            [
                "mc",
                "nope.npy",
                "-o",
                "/proc/tp-out.obj",
                "--quiet",
                "--json",
            ],
        ] {
            let res = tp(&args);
            let err = String::from_utf8_lossy(&res.stderr);
            assert!(
                err.contains("/proc: cannot write files there"),
                "{args:?}: {err}"
            );
        }
    }
    for (out, want) in cases {
        let t0 = std::time::Instant::now();
        let res = tp(&[
            "extract",
            "@genus3",
            "--eps-rel",
            "1/256",
            "-o",
            out.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&res.stderr);
        assert_eq!(res.status.code(), Some(1), "{out:?}: {err}");
        assert!(err.contains(want), "{out:?}: {err}");
        // 1/256 of @genus3 takes seconds; the check comes first.
        assert!(t0.elapsed().as_secs_f64() < 5.0, "{out:?} checked late");
    }
    let long = dir.join(format!("{}.obj", "n".repeat(246)));
    let res = tp(&[
        "extract",
        "@torus",
        "--eps-rel",
        "1/8",
        "-o",
        long.to_str().unwrap(),
    ]);
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    assert!(long.is_file());
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

/// SIGTERM and SIGINT stop a certified run with exit code 130 (the
/// shell's for Ctrl-C), at any moment of it: no output, and no temporary
/// file left beside it.
#[cfg(unix)]
#[test]
fn signals_cancel_with_exit_code_130_and_leave_nothing() {
    for (signal, after) in [("-TERM", 0.3), ("-INT", 1.0), ("-TERM", 2.0)] {
        let dir = temp(&format!("signal-{}-{after}", &signal[1..]));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("sphere.obj");
        let done = common::signalled(
            &[
                "extract",
                "@sphere",
                "--eps-rel",
                "1/1500",
                "-o",
                out.to_str().unwrap(),
            ],
            signal,
            after,
        );
        let err = String::from_utf8_lossy(&done.stderr);
        assert_eq!(
            done.status.code(),
            Some(130),
            "{signal} at {after} s: {err}"
        );
        assert!(err.contains("cancelled"), "{err}");
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(Result::ok)
            .collect();
        assert!(left.is_empty(), "{signal} at {after} s left {left:?}");
    }
}

#[test]
fn empty_results_are_certified_and_read_back() {
    // Two boxes apart intersected, and a box minus a larger one: both are
    // the empty solid, a certified empty mesh (exit 0) that `tp info`
    // reads back with no triangles.
    for (name, scene) in [
        (
            "apart",
            r#"{"intersection": [{"box": {"size": [1, 1, 1]}}, {"transform": {"translate": [5, 0, 0], "node": {"box": {"size": [1, 1, 1]}}}}]}"#,
        ),
        (
            "minus",
            r#"{"difference": [{"box": {"size": [1, 1, 1]}}, {"box": {"size": [2, 2, 2]}}]}"#,
        ),
    ] {
        let path = temp(&format!("empty-{name}.json"));
        std::fs::write(&path, scene).unwrap();
        let out = temp(&format!("empty-{name}.obj"));
        let run = tp(&[
            "csg",
            path.to_str().unwrap(),
            "--json",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(
            run.status.code(),
            Some(0),
            "{name}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let v: Value = serde_json::from_slice(&run.stdout).unwrap();
        assert_eq!(v["certified"], true, "{name}");
        assert_eq!(v["mesh"]["triangles"], 0, "{name}");
        let info = tp(&["info", "--json", out.to_str().unwrap()]);
        assert_eq!(
            info.status.code(),
            Some(0),
            "{name}: {}",
            String::from_utf8_lossy(&info.stderr)
        );
        let v: Value = serde_json::from_slice(&info.stdout).unwrap();
        assert_eq!(v["triangles"], 0, "{name}");
    }
}
