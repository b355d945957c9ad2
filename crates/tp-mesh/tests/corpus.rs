//! Every corpus mesh's topology report against the facts shipped with the
//! corpus (`inventory.json`, the same figures as its README table).
//!
//! Runs when `TP_CORPUS` names the models folder; otherwise it skips.

#![cfg(feature = "io")]

use std::path::PathBuf;

use serde_json::Value;
use tp_mesh::io;

fn corpus() -> Option<PathBuf> {
    tp_mesh::testing::corpus_dir()
}

#[test]
fn reports_match_inventory() {
    let Some(dir) = corpus() else { return };
    let text =
        std::fs::read_to_string(dir.join("inventory.json")).expect("inventory.json in TP_CORPUS");
    let inventory: serde_json::Map<String, Value> =
        serde_json::from_str(&text).expect("inventory is JSON");
    assert!(
        inventory.len() >= 20,
        "inventory lists {} meshes",
        inventory.len()
    );
    let mut mismatches = Vec::new();
    for (name, facts) in &inventory {
        let file = facts["file"].as_str().expect("file name");
        let mesh = io::read_mesh(dir.join(file)).unwrap_or_else(|e| panic!("{e}"));
        let r = mesh.report();
        let closed = facts["watertight"].as_bool().unwrap();
        let got = [
            ("vertices", r.vertices as i64, facts["vertices"].as_i64()),
            ("triangles", r.triangles as i64, facts["triangles"].as_i64()),
            ("edges", r.edges as i64, facts["edges"].as_i64()),
            ("euler", r.euler, facts["euler"].as_i64()),
            (
                "components",
                r.components.len() as i64,
                facts["components"].as_i64(),
            ),
            (
                "boundary_edges",
                r.boundary_edges as i64,
                facts["boundary_edges"].as_i64(),
            ),
            (
                "nonmanifold_edges",
                r.nonmanifold_edges as i64,
                facts["nonmanifold_edges"].as_i64(),
            ),
            (
                "unreferenced",
                r.unreferenced_vertices as i64,
                facts["unreferenced_vertices"].as_i64(),
            ),
            (
                "degenerate",
                r.degenerate_triangles as i64,
                facts["degenerate_faces"].as_i64(),
            ),
        ];
        for (key, ours, theirs) in got {
            if Some(ours) != theirs {
                mismatches.push(format!("{name}: {key} {ours} != {theirs:?}"));
            }
        }
        if r.closed != closed {
            mismatches.push(format!("{name}: closed {} != {closed}", r.closed));
        }
        if r.oriented != facts["winding_consistent"].as_bool().unwrap() {
            mismatches.push(format!("{name}: oriented {}", r.oriented));
        }
        let genus = facts["genus"].as_i64().map(|g| g as u32);
        if r.genus != genus {
            mismatches.push(format!("{name}: genus {:?} != {genus:?}", r.genus));
        }
        if let Some(v) = facts["volume"].as_f64() {
            if (r.volume - v).abs() > 1e-7 * v.abs() {
                mismatches.push(format!("{name}: volume {} != {v}", r.volume));
            }
        }
    }
    assert!(mismatches.is_empty(), "{}", mismatches.join("\n"));
}
