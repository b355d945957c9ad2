//! Scene files: every example in docs/scene-format.md parses and evaluates
//! to the values documented under it; malformed scenes give the documented
//! errors.
#![cfg(feature = "io")]

use tp_field::scene::{Scene, SceneError};
use tp_field::DVec3;

const DOC: &str = include_str!("../../../docs/scene-format.md");

/// A code block of the doc: language, code, documented values.
type Example = (String, String, Vec<(DVec3, f64)>);

/// Every code block of the doc.
fn examples() -> Vec<Example> {
    let mut out = Vec::new();
    let mut lines = DOC.lines().peekable();
    while let Some(line) = lines.next() {
        let Some(lang) = line.strip_prefix("```").filter(|l| !l.is_empty()) else {
            continue;
        };
        let mut code = String::new();
        for l in lines.by_ref() {
            if l.starts_with("```") {
                break;
            }
            code.push_str(l);
            code.push('\n');
        }
        let mut values = Vec::new();
        if let Some(v) = lines.peek().and_then(|l| l.strip_prefix("values:")) {
            for item in v.split(';') {
                let (lhs, rhs) = item.split_once('=').expect("f(x, y, z) = v");
                let args = lhs.trim().trim_start_matches("f(").trim_end_matches(')');
                let p: Vec<f64> = args.split(',').map(|a| a.trim().parse().unwrap()).collect();
                values.push((DVec3::new(p[0], p[1], p[2]), rhs.trim().parse().unwrap()));
            }
        }
        out.push((lang.to_string(), code, values));
    }
    out
}

#[test]
fn every_documented_example_parses_and_evaluates() {
    let ex = examples();
    assert!(ex.len() >= 18, "found {} examples", ex.len());
    let mut checked = 0;
    for (lang, code, values) in &ex {
        let scene = match lang.as_str() {
            "json" => Scene::from_json_str(code, None),
            "toml" => Scene::from_toml_str(code, None),
            _ => continue,
        }
        .unwrap_or_else(|e| panic!("{e}\n{code}"));
        if matches!(scene.root, tp_field::scene::Node::Mesh { .. }) {
            // No such file next to the doc: the documented mesh error.
            assert!(matches!(scene.build(), Err(SceneError::Mesh { .. })));
            continue;
        }
        let field = scene.build().unwrap_or_else(|e| panic!("{e}\n{code}"));
        assert!(!values.is_empty(), "example without values:\n{code}");
        for &(p, v) in values {
            let got = field.value(p);
            assert!(
                (got - v).abs() < 1e-9,
                "f({p}) = {got}, documented {v}\n{code}"
            );
            checked += 1;
        }
    }
    assert!(checked >= 40, "{checked} values checked");
}

#[test]
fn json_and_toml_agree() {
    let json = r#"{"union": [{"sphere": {"radius": 1}}, {"transform": {"translate": [2, 0, 0], "rotate": {"axis": [1, 0, 0], "degrees": 30}, "node": {"torus": {"major": 1, "minor": 0.2}}}}]}"#;
    let toml = r#"
[[union]]
sphere = { radius = 1 }
[[union]]
transform = { translate = [2, 0, 0], rotate = { axis = [1, 0, 0], degrees = 30 }, node = { torus = { major = 1, minor = 0.2 } } }
"#;
    let a = Scene::from_json_str(json, None).unwrap();
    let b = Scene::from_toml_str(toml, None).unwrap();
    assert_eq!(a.root, b.root);
}

fn json_error(text: &str) -> SceneError {
    match Scene::from_json_str(text, Some(std::path::Path::new("bad.json")))
        .and_then(|s| s.build().map(|_| ()))
    {
        Err(e) => e,
        Ok(()) => panic!("accepted: {text}"),
    }
}

#[test]
fn malformed_scenes_give_the_documented_errors() {
    // Syntax: line and column.
    match json_error("{\"sphere\": {\"radius\": 1}\n,,}") {
        SceneError::Syntax {
            line, column, file, ..
        } => {
            assert_eq!(line, 2);
            assert!(column >= 1);
            assert_eq!(file.unwrap().to_str(), Some("bad.json"));
        }
        e => panic!("{e:?}"),
    }
    // Unknown node kind and unknown field, with the node path.
    for (text, path_part) in [
        (
            r#"{"union": [{"sphere": {"radius": 1}}, {"blob": {}}]}"#,
            "union[1]",
        ),
        (
            r#"{"difference": [{"box": {"size": [1, 1, 1]}}, {"sphere": {"radius": 1, "centre": [0, 0, 0]}}]}"#,
            "difference[1]",
        ),
        (r#"{"sphere": {}}"#, ""),
        (r#"{"box": {"size": [1, 1]}}"#, "box"),
    ] {
        match json_error(text) {
            SceneError::Syntax { node, message, .. } => {
                assert!(node.contains(path_part), "{node} / {message} for {text}");
            }
            e => panic!("{e:?} for {text}"),
        }
    }
    // Impossible parameters name the node.
    for (text, node_path, what) in [
        (
            r#"{"difference": [{"box": {"size": [2, 2, 2]}}, {"transform": {"translate": [0, 0, 1], "node": {"cylinder": {"radius": -0.2, "height": 3}}}}]}"#,
            "difference[1].transform.node.cylinder",
            "radius",
        ),
        (
            r#"{"plane": {"normal": [0, 0, 0], "offset": 1}}"#,
            "plane",
            "normal",
        ),
        (
            r#"{"transform": {"scale": 0, "node": {"sphere": {"radius": 1}}}}"#,
            "transform",
            "scale",
        ),
        (
            r#"{"polynomial": {"terms": [[1, 5, 0, 0]]}}"#,
            "polynomial",
            "exponents",
        ),
        (
            r#"{"polynomial": {"terms": [[1, 2, 2, 1]]}}"#,
            "polynomial",
            "degree",
        ),
        (r#"{"union": []}"#, "union", "operand"),
        (r#"{"torus": {"major": 1, "minor": 0}}"#, "torus", "minor"),
    ] {
        match json_error(text) {
            SceneError::Invalid { node, message, .. } => {
                assert_eq!(node, node_path, "{text}");
                assert!(message.contains(what), "{message}");
            }
            e => panic!("{e:?} for {text}"),
        }
    }
    let msg = json_error(r#"{"union": [{"sphere": {"radius": -1}}]}"#).to_string();
    assert!(
        msg.starts_with("bad.json: union[0].sphere: radius"),
        "{msg}"
    );
}

#[test]
fn toml_errors_have_lines() {
    let e = Scene::from_toml_str(
        "[[union]]\nsphere = { radius = 1 }\n[[union]]\nsphere = { radius = }\n",
        None,
    )
    .unwrap_err();
    match e {
        SceneError::Syntax { line, .. } => assert_eq!(line, 4),
        e => panic!("{e:?}"),
    }
}

#[test]
fn mesh_paths_are_relative_to_the_scene_file() {
    let dir = std::env::temp_dir().join(format!("tp-scene-test-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("parts")).unwrap();
    let scene_path = dir.join("scene.json");
    std::fs::write(
        &scene_path,
        r#"{"union": [{"mesh": {"path": "parts/cube.obj"}}]}"#,
    )
    .unwrap();
    // Missing mesh: the reader's error, with the node path.
    match Scene::from_path(&scene_path).unwrap().build() {
        Err(SceneError::Mesh { node, source, .. }) => {
            assert_eq!(node, "union[0].mesh");
            assert!(source.to_string().contains("cube.obj"));
        }
        Err(e) => panic!("{e:?}"),
        Ok(_) => panic!("built without the mesh"),
    }
    tp_field::io::write_mesh(
        dir.join("parts/cube.obj"),
        &tp_field::shapes::cuboid(DVec3::ONE),
    )
    .unwrap();
    // Found and read: the mesh's signed distance.
    let field = Scene::from_path(&scene_path).unwrap().build().unwrap();
    assert_eq!(field.value(DVec3::ZERO), -0.5);
    assert_eq!(field.value(DVec3::new(2.0, 0.0, 0.0)), 1.5);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn capsules_too_short_to_tell_their_caps_apart_are_refused() {
    let e = json_error(r#"{"capsule": {"radius": 1, "height": 1e-12}}"#);
    let text = e.to_string();
    assert!(
        text.contains("capsule") && text.contains("below 1e-9"),
        "{text}"
    );
    // Height 0 is a ball, accepted.
    let s = Scene::from_json_str(r#"{"capsule": {"radius": 1, "height": 0}}"#, None).unwrap();
    let f = s.build().unwrap();
    assert_eq!(f.value(DVec3::new(2.0, 0.0, 0.0)), 1.0);
}

/// Scenes nest up to `MAX_NESTING` node levels (JSON, TOML); one deeper is
/// refused with the limit and the advice, not the parser's "recursion
/// limit" and a path hundreds of characters long.
#[test]
fn nesting_limits_are_stated() {
    use tp_field::scene::MAX_NESTING;
    let json = |depth: usize| {
        let mut n = r#"{"sphere": {"radius": 1}}"#.to_string();
        for _ in 0..depth {
            n = format!(r#"{{"union": [{n}, {{"sphere": {{"radius": 0.5}}}}]}}"#);
        }
        n
    };
    let toml = |depth: usize| {
        let mut n = "{sphere={radius=1}}".to_string();
        for _ in 1..depth {
            n = format!("{{union=[{n},{{sphere={{radius=0.5}}}}]}}");
        }
        format!("union=[{n},{{sphere={{radius=0.5}}}}]\n")
    };
    let deepest = (MAX_NESTING.0, MAX_NESTING.1);
    let ok = Scene::from_json_str(&json(deepest.0), None).unwrap();
    assert!(ok.build().unwrap().value(DVec3::ZERO) < 0.0);
    Scene::from_toml_str(&toml(deepest.1), None).unwrap();
    for e in [
        Scene::from_json_str(&json(deepest.0 + 1), None).unwrap_err(),
        Scene::from_toml_str(&toml(deepest.1 + 1), None).unwrap_err(),
    ] {
        let text = e.to_string();
        assert!(
            text.contains("nests operations deeper than") && text.contains("one node"),
            "{text}"
        );
        assert!(text.len() < 300, "{text}");
    }
}
