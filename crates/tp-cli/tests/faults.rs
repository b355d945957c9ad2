//! Fault injection (issue 22): `tp extract`, `tp boolean`, `tp mc` and
//! `tp sdf` are sent SIGINT or SIGTERM at pseudo-random moments of their
//! run (from the start to past the end, so every phase is hit, writing
//! included). Whatever the moment, the output is either the old file,
//! untouched, or the complete new one (byte for byte the output of an
//! undisturbed run: output is deterministic), with the sidecar of `tp sdf`
//! always matching its array; and no temporary file is left.

#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

fn tp() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_tp"));
    c.stdout(Stdio::null()).stderr(Stdio::piped());
    c
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tp-faults-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The files of `dir` other than `keep`.
fn others(dir: &Path, keep: &[&Path]) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| !keep.contains(&p.as_path()))
        .map(|p| p.display().to_string())
        .collect()
}

/// A small deterministic generator of moments in `0..1`.
struct Moments(u64);

impl Moments {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Runs `args` (which write `outputs`) undisturbed for the reference
/// bytes, then `runs` times with the old contents in place, each time
/// interrupted by INT or TERM at a moment between the start and 1.2 times
/// the undisturbed run's length.
fn interrupt(name: &str, args: &[String], outputs: &[PathBuf], runs: usize, seed: u64) {
    let work = outputs[0].parent().unwrap();
    let t0 = Instant::now();
    let done = tp().args(args).output().unwrap();
    let length = t0.elapsed();
    assert!(
        done.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&done.stderr)
    );
    let reference: Vec<Vec<u8>> = outputs.iter().map(|p| std::fs::read(p).unwrap()).collect();
    let old: Vec<Vec<u8>> = (0..outputs.len())
        .map(|i| format!("old contents of output {i}\n").into_bytes())
        .collect();
    let keep: Vec<&Path> = outputs.iter().map(PathBuf::as_path).collect();
    let mut moments = Moments(seed);
    let mut seen = [0usize; 3];
    for run in 0..runs {
        for (p, bytes) in outputs.iter().zip(&old) {
            std::fs::write(p, bytes).unwrap();
        }
        let at = length.mul_f64(1.2 * moments.next());
        let signal = if run % 2 == 0 { "-INT" } else { "-TERM" };
        let child = tp().args(args).spawn().unwrap();
        std::thread::sleep(at);
        let _ = Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status();
        let out = child.wait_with_output().unwrap();
        let what = format!(
            "{name}: {signal} at {:.3} s of {:.3} s",
            at.as_secs_f64(),
            length.as_secs_f64()
        );
        // A lost file reads as empty, which is neither.
        let now: Vec<Vec<u8>> = outputs
            .iter()
            .map(|p| std::fs::read(p).unwrap_or_default())
            .collect();
        match out.status.code() {
            // Finished before the signal: the complete output.
            Some(0) => {
                assert!(
                    now == reference,
                    "{what}: exit 0 with an output that is not the reference"
                );
                seen[0] += 1;
            }
            // Cancelled: the old files as they were.
            Some(130) => {
                assert!(now == old, "{what}: cancelled but the old output changed");
                seen[1] += 1;
            }
            // Killed before the handler was installed: nothing touched.
            None => {
                assert!(now == old, "{what}: killed but the old output changed");
                seen[2] += 1;
            }
            Some(c) => panic!("{what}: exit {c}: {}", String::from_utf8_lossy(&out.stderr)),
        }
        let left = others(work, &keep);
        assert!(left.is_empty(), "{what}: left {left:?}");
    }
    assert!(seen[1] > 0, "{name}: no run was cancelled: {seen:?}");
    eprintln!("{name}: {runs} runs, finished/cancelled/killed early {seen:?}");
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

#[test]
fn interrupted_commands_keep_the_old_output_or_write_the_whole_new_one() {
    let d = dir("extract");
    let out = d.join("genus3.obj");
    let args = ["extract", "@genus3", "--eps-rel", "1/600", "-o", &s(&out)].map(String::from);
    interrupt("extract", &args, &[out], 8, 1);

    let d = dir("boolean");
    let out = d.join("union.ply");
    let args = [
        "boolean",
        "@sphere",
        "@torus",
        "--op",
        "union",
        "--eps-rel",
        "1/400",
        "-o",
        &s(&out),
    ]
    .map(String::from);
    interrupt("boolean", &args, &[out], 8, 2);

    let d = dir("sdf");
    let out = d.join("torus.npy");
    let side = d.join("torus.npy.json");
    let args = ["sdf", "@torus", "--res", "200", "-o", &s(&out)].map(String::from);
    interrupt("sdf", &args, &[out, side], 8, 3);

    // The grid of `tp mc` lives apart from its output directory.
    let g = dir("mc-grid");
    let grid = g.join("torus.npy");
    let made = tp()
        .args(["sdf", "@torus", "--res", "400", "-o", &s(&grid)])
        .output()
        .unwrap();
    assert!(made.status.success());
    let d = dir("mc");
    let out = d.join("torus.stl");
    let args = ["mc", &s(&grid), "-o", &s(&out)].map(String::from);
    interrupt("mc", &args, &[out], 8, 4);
}
