//! Progress on stderr: a bar on a terminal; otherwise (a pipe, a log file,
//! a job scheduler) a plain line `tp: WHAT: N%` every few seconds, so a
//! long run shows it is alive; nothing with `--quiet`.

use std::io::IsTerminal as _;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Seconds between plain progress lines (`TP_PROGRESS_SECONDS` overrides
/// the default of 5).
fn interval() -> Duration {
    let s = std::env::var("TP_PROGRESS_SECONDS")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s >= 0.0)
        .unwrap_or(5.0);
    Duration::from_secs_f64(s)
}

/// The progress of one phase of a command.
#[derive(Clone)]
pub struct Progress {
    bar: indicatif::ProgressBar,
    plain: Option<Arc<Plain>>,
}

struct Plain {
    what: String,
    every: Duration,
    last: Mutex<Instant>,
}

impl Progress {
    /// Progress for `what` (a bar on a terminal, plain lines otherwise;
    /// none when `quiet`).
    pub fn new(what: &str, quiet: bool) -> Progress {
        let terminal = std::io::stderr().is_terminal();
        let bar = if quiet || !terminal {
            indicatif::ProgressBar::hidden()
        } else {
            let bar = indicatif::ProgressBar::new(1000);
            bar.set_style(
                indicatif::ProgressStyle::with_template(&format!(
                    "{{spinner}} {what} [{{bar:40}}] {{percent}}% {{elapsed}}"
                ))
                .expect("valid template"),
            );
            bar
        };
        let plain = (!quiet && !terminal).then(|| {
            Arc::new(Plain {
                what: what.to_string(),
                every: interval(),
                last: Mutex::new(Instant::now()),
            })
        });
        Progress { bar, plain }
    }

    /// Records the fraction done (0 to 1).
    pub fn set(&self, fraction: f32) {
        self.bar
            .set_position((f64::from(fraction.clamp(0.0, 1.0)) * 1000.0) as u64);
        if let Some(p) = &self.plain {
            let mut last = p
                .last
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            if last.elapsed() >= p.every {
                *last = Instant::now();
                eprintln!("tp: {}: {:.0}%", p.what, f64::from(fraction) * 100.0);
            }
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
