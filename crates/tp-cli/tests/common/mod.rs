//! Helpers shared by the CLI's integration tests.

use std::process::{Command, Output, Stdio};

/// Runs `tp ARGS`, sends it `signal` (`-TERM`, `-INT`) after `after`
/// seconds, and returns what it printed and how it ended.
#[cfg(unix)]
pub fn signalled(args: &[&str], signal: &str, after: f64) -> Output {
    let child = Command::new(env!("CARGO_BIN_EXE_tp"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("tp starts");
    std::thread::sleep(std::time::Duration::from_secs_f64(after));
    let sent = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(sent.success(), "kill {signal} failed");
    child.wait_with_output().expect("tp ends")
}
