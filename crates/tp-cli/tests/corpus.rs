//! `tp info --json` on the whole corpus agrees with the corpus's own table
//! (`inventory.json`). Runs when `TP_CORPUS` is set; otherwise it skips.

use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;

#[test]
fn info_json_agrees_with_inventory() {
    let Some(dir) = tp_field::testing::corpus_dir() else {
        return;
    };
    let text = std::fs::read_to_string(dir.join("inventory.json")).expect("inventory.json");
    let inventory: serde_json::Map<String, Value> = serde_json::from_str(&text).unwrap();
    let files: Vec<PathBuf> = inventory
        .values()
        .map(|f| dir.join(f["file"].as_str().unwrap()))
        .collect();
    let out = Command::new(env!("CARGO_BIN_EXE_tp"))
        .arg("info")
        .arg("--json")
        .args(&files)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), inventory.len());
    let mut bad = Vec::new();
    for ((name, facts), got) in inventory.iter().zip(&lines) {
        for (ours, theirs) in [
            ("euler", "euler"),
            ("components", "components"),
            ("closed", "watertight"),
            ("genus", "genus"),
            ("oriented", "winding_consistent"),
            ("boundary_edges", "boundary_edges"),
            ("nonmanifold_edges", "nonmanifold_edges"),
            ("triangles", "triangles"),
            ("vertices", "vertices"),
        ] {
            if got[ours] != facts[theirs] {
                bad.push(format!("{name}: {ours} {} != {}", got[ours], facts[theirs]));
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// `tp simplify --ratio 0.1` on closed corpus meshes of several genera
/// keeps each one's genus and components as the corpus's own table gives
/// them, certified within the default tolerance.
#[test]
fn simplify_keeps_the_corpus_topology() {
    let Some(dir) = tp_field::testing::corpus_dir() else {
        return;
    };
    let text = std::fs::read_to_string(dir.join("inventory.json")).expect("inventory.json");
    let inventory: serde_json::Map<String, Value> = serde_json::from_str(&text).unwrap();
    for name in ["torus", "eight", "3holes", "tray-bottom"] {
        let facts = &inventory[name];
        let input = dir.join(facts["file"].as_str().unwrap());
        let out_path = std::env::temp_dir().join(format!("tp-simplify-{name}.obj"));
        let out = Command::new(env!("CARGO_BIN_EXE_tp"))
            .args(["simplify", "--ratio", "0.1", "--json", "-q", "-o"])
            .arg(&out_path)
            .arg(&input)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let j: Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(j["certified"], true, "{name}");
        assert_eq!(j["mesh"]["genus"], facts["genus"], "{name}");
        assert_eq!(j["mesh"]["components"], facts["components"], "{name}");
        assert!(
            j["triangles"].as_u64().unwrap() * 5 < facts["triangles"].as_u64().unwrap(),
            "{name}"
        );
        assert!(j["hausdorff_bound"].as_f64().unwrap() <= j["eps"].as_f64().unwrap());
        std::fs::remove_file(&out_path).ok();
    }
}

/// `tp remesh` on fertility (a scan of genus 4) reaches 25 degrees in every
/// triangle, the short creases' ends sliding along them; with the sliver
/// pass off (`--min-angle 0`) it does not. Both keep the genus and
/// components of the corpus's table, certified. Angles are measured here
/// from the written file.
#[test]
fn remesh_reaches_25_degrees_on_a_scan() {
    let Some(dir) = tp_field::testing::corpus_dir() else {
        return;
    };
    let text = std::fs::read_to_string(dir.join("inventory.json")).expect("inventory.json");
    let inventory: serde_json::Map<String, Value> = serde_json::from_str(&text).unwrap();
    let facts = &inventory["fertility"];
    let input = dir.join(facts["file"].as_str().unwrap());
    let smallest = |min_angle: &str| {
        let out_path = std::env::temp_dir().join(format!(
            "tp-remesh-fertility-{min_angle}-{}.obj",
            std::process::id()
        ));
        let out = Command::new(env!("CARGO_BIN_EXE_tp"))
            .args(["remesh", "--min-angle", min_angle, "--json", "-q", "-o"])
            .arg(&out_path)
            .arg(&input)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let j: Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(j["certified"], true);
        assert_eq!(j["mesh"]["genus"], facts["genus"]);
        assert_eq!(j["mesh"]["components"], facts["components"]);
        let mesh = tp_field::io::read_mesh(&out_path).unwrap();
        std::fs::remove_file(&out_path).ok();
        mesh.triangle_positions()
            .flat_map(|t| {
                (0..3).map(move |i| {
                    let (u, v) = (t[(i + 1) % 3] - t[i], t[(i + 2) % 3] - t[i]);
                    (u.dot(v) / (u.length() * v.length()))
                        .clamp(-1.0, 1.0)
                        .acos()
                })
            })
            .fold(f64::INFINITY, f64::min)
            .to_degrees()
    };
    let (mended, plain) = (smallest("30"), smallest("0"));
    assert!(mended >= 25.0, "{mended} degrees");
    assert!(plain < 25.0, "{plain} degrees");
}
