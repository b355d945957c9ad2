//! Memory and cell budgets (issue 22, item 6): a too-fine extraction stops
//! with an error naming the budget before the process grows past it. The
//! peak resident size of each run is the child's own (`wait4`'s
//! `ru_maxrss`), so tests running beside it do not count.

#![cfg(target_os = "linux")]

use std::process::{Command, Stdio};

/// Runs `tp ARGS`; returns its exit code, stderr and peak resident bytes.
/// The child is reaped by `wait4`, not `Child::wait`.
#[allow(clippy::zombie_processes)]
fn tp_measured(args: &[&str]) -> (i32, String, u64) {
    let out = std::env::temp_dir().join(format!("tp-memory-{}.obj", std::process::id()));
    let child = Command::new(env!("CARGO_BIN_EXE_tp"))
        .args(args)
        .arg("-o")
        .arg(&out)
        .arg("--quiet")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("tp runs");
    let pid = child.id() as libc::pid_t;
    let mut stderr = child.stderr.expect("piped");
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        std::io::Read::read_to_string(&mut stderr, &mut text).unwrap();
        text
    });
    let mut status = 0;
    // SAFETY: `rusage` is plain integers (all zero is valid); wait4 fills
    // the two out-parameters for our own child, not yet reaped (its
    // `Child` handle was consumed above without waiting).
    #[allow(unsafe_code)]
    let (r, usage) = unsafe {
        let mut usage: libc::rusage = std::mem::zeroed();
        (libc::wait4(pid, &mut status, 0, &mut usage), usage)
    };
    assert_eq!(r, pid, "wait4");
    let text = reader.join().unwrap();
    let _ = std::fs::remove_file(&out);
    let code = if libc::WIFEXITED(status) {
        libc::WEXITSTATUS(status)
    } else {
        -1
    };
    (code, text, usage.ru_maxrss as u64 * 1024)
}

const MIB: u64 = 1 << 20;

/// A ball at 1/100000 of its diagonal needs about 140 million cells at
/// level 13 and several gigabytes: under a budget of 300 MiB it must stop
/// with an error naming memory, having stayed below the budget.
#[test]
fn too_fine_an_eps_stops_within_the_memory_budget() {
    let (code, err, peak) = tp_measured(&[
        "extract",
        "@sphere",
        "--eps-rel",
        "1/100000",
        "--max-memory",
        "300M",
        "--max-cells",
        "1000000000",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("memory budget") && err.contains("--max-memory"),
        "{err}"
    );
    assert!(peak < 300 * MIB, "peak {} MiB over the budget", peak / MIB);
}

/// The cell budget is checked before a level is allocated: at 4 million
/// cells the ball stops at level 11 (8.9 million cells there would be)
/// without taking the level's memory: about 200 MiB at the peak (the
/// classification of level 10). Taking it, as before the check moved,
/// peaks at about 330 MiB.
#[test]
fn the_cell_budget_is_checked_before_allocating() {
    let (code, err, peak) = tp_measured(&[
        "extract",
        "@sphere",
        "--eps-rel",
        "1/100000",
        "--max-cells",
        "4000000",
        "--max-memory",
        "none",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("cell budget") && err.contains("--max-cells"),
        "{err}"
    );
    assert!(peak < 270 * MIB, "peak {} MiB", peak / MIB);
}

/// A grid too large for the budget is refused before it is sampled.
#[test]
fn a_grid_past_the_budget_is_refused_before_sampling() {
    let (code, err, peak) =
        tp_measured(&["sdf", "@torus", "--res", "2048", "--max-memory", "500M"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("memory budget") && err.contains("2048x"),
        "{err}"
    );
    assert!(peak < 100 * MIB, "peak {} MiB", peak / MIB);
}

/// A budget that does not parse is a usage error naming the text.
#[test]
fn bad_sizes_are_usage_errors() {
    let (code, err, _) = tp_measured(&["extract", "@sphere", "--max-memory", "lots"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("`lots` is not a size"), "{err}");
}
