#![no_main]

//! A coarse certified extraction of small random CSG scenes (up to four
//! placed primitives under unions, intersections and differences, decoded
//! from the bytes; coarse: 1/4 of the diagonal, depth 6): no panic, and a certified result's topology is the
//! output mesh's own report (components, genus, closed).

use libfuzzer_sys::fuzz_target;
use tp_field::scene::Scene;
use tp_octree::{extract, Eps, Options};

/// A number in [lo, hi] from one byte.
fn num(b: u8, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * f64::from(b) / 255.0
}

fn primitive(b: &[u8; 5]) -> String {
    let (x, y, z) = (num(b[1], -1.0, 1.0), num(b[2], -1.0, 1.0), num(b[3], -1.0, 1.0));
    let s = num(b[4], 0.1, 1.0);
    let node = match b[0] % 5 {
        0 => format!(r#"{{"sphere": {{"radius": {s}}}}}"#),
        1 => format!(r#"{{"box": {{"size": [{s}, {}, 0.5]}}}}"#, 1.1 - s),
        2 => format!(r#"{{"cylinder": {{"radius": {s}, "height": 0.8}}}}"#),
        3 => format!(r#"{{"torus": {{"major": {}, "minor": {}}}}}"#, 0.3 + s, 0.25 * s),
        _ => format!(r#"{{"capsule": {{"radius": {}, "height": {s}}}}}"#, 0.5 * s),
    };
    format!(
        r#"{{"transform": {{"translate": [{x}, {y}, {z}], "rotate": {{"axis": [1, {}, 2], "degrees": {}}}, "node": {node}}}}}"#,
        num(b[2], -1.0, 1.0),
        num(b[3], 0.0, 90.0)
    )
}

fuzz_target!(|data: &[u8]| {
    if data.len() < 6 {
        return;
    }
    let count = 1 + usize::from(data[0] % 4);
    let parts: Vec<String> = data[1..]
        .chunks_exact(5)
        .take(count)
        .map(|c| primitive(&[c[0], c[1], c[2], c[3], c[4]]))
        .collect();
    if parts.is_empty() {
        return;
    }
    let op = ["union", "intersection", "difference"][usize::from(data[0] / 4 % 3)];
    let text = format!(r#"{{"{op}": [{}]}}"#, parts.join(", "));
    let Ok(field) = Scene::from_json_str(&text, None).and_then(|s| s.build()) else {
        return;
    };
    // Coarse and on one thread: each input must stay well inside the fuzz
    // step's timeout under the sanitizer.
    let options = Options {
        eps: Eps::Relative(1.0 / 4.0),
        max_depth: Some(6),
        max_cells: 200_000,
        exec: tp_field::exec::Exec::with_optional_threads(Some(1)).expect("one thread"),
        ..Options::default()
    };
    let Ok(out) = extract(&*field, &options) else {
        return;
    };
    let c = &out.certificate;
    if c.certified {
        let own = out.mesh.report();
        assert_eq!(c.topology.components.len(), own.components.len(), "{text}");
        assert_eq!(c.topology.genus, own.genus, "{text}");
        assert!(own.is_closed_manifold() || out.mesh.is_empty(), "{text}");
    }
});
