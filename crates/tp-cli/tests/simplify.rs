//! `tp simplify` end to end: the JSON report against the written file read
//! back by `tp info`, bad targets refused with the option named.

use std::process::Command;

use serde_json::Value;

fn tp(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tp"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn simplify_reports_what_it_wrote() {
    let dir = std::env::temp_dir().join(format!("tp-simplify-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("torus.obj");
    let o = out.to_str().unwrap();
    let run = tp(&[
        "simplify", "@torus", "-o", o, "--ratio", "0.2", "--json", "-q",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let j: Value = serde_json::from_slice(&run.stdout).unwrap();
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
