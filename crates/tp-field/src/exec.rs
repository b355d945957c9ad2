//! Where long work runs and how it is watched: one thread pool (built once),
//! a cancel token, a progress sink and a memory budget, shared by every
//! phase of a job.

use std::fmt;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Weak};
use std::time::Duration;

use crate::memory::{format_size, resident_bytes};

/// A flag that asks running work to stop; clones share it (hand one to a
/// signal handler, keep one for the job).
///
/// ```
/// use tp_field::exec::Cancel;
///
/// let token = Cancel::new();
/// let handler = token.clone();
/// handler.cancel();
/// assert!(token.is_cancelled());
/// ```
#[derive(Clone, Debug, Default)]
pub struct Cancel(Arc<AtomicBool>);

impl Cancel {
    /// A token not cancelled yet.
    #[must_use]
    pub fn new() -> Self {
        Cancel::default()
    }

    /// Asks the work to stop.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether [`Cancel::cancel`] was called on this token or a clone.
    #[must_use]
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// A job stopped (or would have grown) past its memory budget.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MemoryExceeded {
    /// Bytes the process held, or would have held with the next step.
    pub used: u64,
    /// The budget.
    pub budget: u64,
}

impl fmt::Display for MemoryExceeded {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "memory budget exceeded: {} needed, budget {}",
            format_size(self.used),
            format_size(self.budget)
        )
    }
}

impl std::error::Error for MemoryExceeded {}

/// The budget of a job and what a watcher thread saw: every few
/// milliseconds it reads the resident size and raises `exceeded` above the
/// budget, which work sees through [`Exec::is_cancelled`].
#[derive(Debug)]
struct Watch {
    budget: u64,
    exceeded: AtomicBool,
    peak: AtomicU64,
}

/// How often the watcher reads the resident size.
const WATCH_PERIOD: Duration = Duration::from_millis(5);

impl Watch {
    /// A watch of `budget` bytes; its thread runs while the watch lives.
    fn start(budget: u64) -> Arc<Watch> {
        let watch = Arc::new(Watch {
            budget,
            exceeded: AtomicBool::new(false),
            peak: AtomicU64::new(0),
        });
        if resident_bytes().is_some() {
            let weak: Weak<Watch> = Arc::downgrade(&watch);
            let spawned = std::thread::Builder::new()
                .name("tp-memory".into())
                .spawn(move || {
                    while let Some(w) = weak.upgrade() {
                        if let Some(r) = resident_bytes() {
                            w.see(r);
                        }
                        drop(w);
                        std::thread::sleep(WATCH_PERIOD);
                    }
                });
            // Without the thread the budget is kept by estimates alone.
            drop(spawned);
        }
        watch
    }

    fn see(&self, resident: u64) {
        self.peak.fetch_max(resident, Ordering::Relaxed);
        if resident > self.budget {
            self.exceeded.store(true, Ordering::Relaxed);
        }
    }
}

/// The sink of a job's progress: called with the fraction done, `0..=1`,
/// possibly from worker threads.
pub type ProgressFn = dyn Fn(f32) + Send + Sync;

/// The execution context of a job: the worker pool, the cancel token, the
/// progress sink and the memory budget. `Default`: rayon's global pool,
/// never cancelled, no progress, no budget. Cloning is cheap (the pool is shared, not rebuilt).
///
/// Work that takes an `Exec` runs in its pool ([`Exec::install`]), checks
/// [`Exec::is_cancelled`] between bounded pieces of work and reports
/// through [`Exec::progress`]; a phase that is one part of a longer job
/// reports through [`Exec::span`], which maps its `0..=1` into the job's.
/// Output never depends on the number of threads.
///
/// ```
/// use std::sync::atomic::{AtomicU32, Ordering};
/// use std::sync::Arc;
/// use tp_field::exec::Exec;
///
/// let last = Arc::new(AtomicU32::new(0));
/// let seen = last.clone();
/// let exec = Exec::with_threads(2)?
///     .with_progress(move |f| seen.store(f.to_bits(), Ordering::Relaxed));
/// let sum: u64 = exec.install(|| {
///     use rayon::prelude::*;
///     (0..1000u64).into_par_iter().sum()
/// });
/// assert_eq!(sum, 499_500);
/// exec.span(0.5, 1.0).progress(0.5); // halfway through the second half
/// assert_eq!(f32::from_bits(last.load(Ordering::Relaxed)), 0.75);
/// # Ok::<(), rayon::ThreadPoolBuildError>(())
/// ```
#[derive(Clone, Default)]
pub struct Exec {
    pool: Option<Arc<rayon::ThreadPool>>,
    cancel: Cancel,
    progress: Option<Arc<ProgressFn>>,
    memory: Option<Arc<Watch>>,
    /// The part of the job's progress this context reports: `(start, width)`.
    span: Option<(f32, f32)>,
}

impl fmt::Debug for Exec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Exec")
            .field("threads", &self.threads())
            .field("cancelled", &self.is_cancelled())
            .field("progress", &self.progress.is_some())
            .field("span", &self.span)
            .field("memory_budget", &self.memory.as_ref().map(|w| w.budget))
            .finish()
    }
}

impl Exec {
    /// Rayon's global pool, never cancelled, no progress.
    #[must_use]
    pub fn new() -> Self {
        Exec::default()
    }

    /// A dedicated pool of `n` worker threads (at least one), built now.
    ///
    /// # Errors
    /// When the operating system refuses the threads.
    pub fn with_threads(n: usize) -> Result<Self, rayon::ThreadPoolBuildError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build()?;
        Ok(Exec {
            pool: Some(Arc::new(pool)),
            ..Exec::default()
        })
    }

    /// [`Exec::with_threads`] for `Some(n)`, the global pool for `None`.
    ///
    /// # Errors
    /// As [`Exec::with_threads`].
    pub fn with_optional_threads(n: Option<usize>) -> Result<Self, rayon::ThreadPoolBuildError> {
        n.map_or_else(|| Ok(Exec::new()), Exec::with_threads)
    }

    /// The same context, stopped by `cancel`.
    #[must_use]
    pub fn with_cancel(mut self, cancel: Cancel) -> Self {
        self.cancel = cancel;
        self
    }

    /// The same context, reporting to `progress`.
    #[must_use]
    pub fn with_progress(mut self, progress: impl Fn(f32) + Send + Sync + 'static) -> Self {
        self.progress = Some(Arc::new(progress));
        self.span = None;
        self
    }

    /// The same context with a memory budget of `bytes`: a watcher thread
    /// reads the process's resident size every few milliseconds (on Linux)
    /// and, above the budget, makes [`Exec::is_cancelled`] true, so work
    /// stops as if cancelled and [`Exec::memory_exceeded`] says why. Work
    /// that is about to allocate much asks [`Exec::check_memory`] first.
    #[must_use]
    pub fn with_memory_budget(mut self, bytes: u64) -> Self {
        self.memory = Some(Watch::start(bytes));
        self
    }

    /// The memory budget, if any.
    #[must_use]
    pub fn memory_budget(&self) -> Option<u64> {
        self.memory.as_ref().map(|w| w.budget)
    }

    /// Whether the job went past its memory budget (and so was stopped),
    /// with the largest resident size seen.
    #[must_use]
    pub fn memory_exceeded(&self) -> Option<MemoryExceeded> {
        let w = self.memory.as_ref()?;
        w.exceeded.load(Ordering::Relaxed).then(|| MemoryExceeded {
            used: w.peak.load(Ordering::Relaxed),
            budget: w.budget,
        })
    }

    /// Checks, before allocating about `extra` bytes, that the process
    /// would stay within the budget (always `Ok` without one).
    ///
    /// # Errors
    /// What the process would hold and the budget, when it would not. The
    /// job is then stopped as by [`Exec::with_memory_budget`]'s watcher.
    pub fn check_memory(&self, extra: u64) -> Result<(), MemoryExceeded> {
        let Some(w) = &self.memory else { return Ok(()) };
        let used = resident_bytes().unwrap_or(0).saturating_add(extra);
        if used > w.budget {
            w.see(used);
            return Err(MemoryExceeded {
                used,
                budget: w.budget,
            });
        }
        Ok(())
    }

    /// Runs `f` in this context's pool.
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match &self.pool {
            Some(pool) => pool.install(f),
            None => f(),
        }
    }

    /// The number of worker threads `install` runs on.
    #[must_use]
    pub fn threads(&self) -> usize {
        self.pool
            .as_ref()
            .map_or_else(rayon::current_num_threads, |p| p.current_num_threads())
    }

    /// The cancel token (clone it to cancel from elsewhere).
    #[must_use]
    pub fn cancel_token(&self) -> &Cancel {
        &self.cancel
    }

    /// Whether the job was asked to stop: its token was cancelled or it
    /// went past its memory budget.
    #[must_use]
    pub fn is_cancelled(&self) -> bool {
        self.cancel.is_cancelled()
            || self
                .memory
                .as_ref()
                .is_some_and(|w| w.exceeded.load(Ordering::Relaxed))
    }

    /// Reports that the fraction `f` (clamped to `0..=1`) of this
    /// context's part of the job is done.
    pub fn progress(&self, f: f32) {
        if let Some(p) = &self.progress {
            let f = f.clamp(0.0, 1.0);
            p(match self.span {
                Some((start, width)) => start + width * f,
                None => f,
            });
        }
    }

    /// The context for one phase that covers `start..end` of this
    /// context's progress (same pool, same token).
    #[must_use]
    pub fn span(&self, start: f32, end: f32) -> Exec {
        let (s0, w0) = self.span.unwrap_or((0.0, 1.0));
        Exec {
            span: Some((s0 + w0 * start, w0 * (end - start))),
            ..self.clone()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    #[test]
    fn spans_nest_and_tokens_are_shared() {
        let seen = Arc::new(Mutex::new(Vec::new()));
        let s = seen.clone();
        let exec = Exec::new().with_progress(move |f| s.lock().unwrap().push(f));
        let inner = exec.span(0.2, 0.6).span(0.5, 1.0);
        inner.progress(0.0);
        inner.progress(1.0);
        inner.progress(7.0);
        exec.progress(0.25);
        let got = seen.lock().unwrap().clone();
        let want = [0.4, 0.6, 0.6, 0.25];
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-6, "{got:?}");
        }
        assert!(!inner.is_cancelled());
        exec.cancel_token().cancel();
        assert!(inner.is_cancelled(), "a phase shares its job's token");
    }

    #[test]
    fn a_memory_budget_stops_work() {
        let exec = Exec::new();
        assert!(exec.check_memory(u64::MAX).is_ok(), "no budget, no limit");
        let exec = exec.with_memory_budget(1 << 40);
        assert!(exec.check_memory(1 << 20).is_ok());
        assert!(!exec.is_cancelled());
        let over = exec.check_memory(2 << 40).unwrap_err();
        assert_eq!(over.budget, 1 << 40);
        assert!(over.used >= 2 << 40);
        assert!(exec.is_cancelled(), "a refused step stops the job");
        assert!(exec.memory_exceeded().is_some());
        assert!(!exec.cancel_token().is_cancelled(), "not a user's cancel");
        if crate::memory::resident_bytes().is_some() {
            let tight = Exec::new().with_memory_budget(1 << 10);
            let t0 = std::time::Instant::now();
            while !tight.is_cancelled() && t0.elapsed() < Duration::from_secs(10) {
                std::thread::sleep(WATCH_PERIOD);
            }
            let seen = tight
                .memory_exceeded()
                .expect("the watcher reads the resident size");
            assert!(seen.used > seen.budget);
        }
    }

    #[test]
    fn a_dedicated_pool_is_built_once_and_used() {
        let exec = Exec::with_threads(3).unwrap();
        let clone = exec.clone();
        assert_eq!(clone.install(rayon::current_num_threads), 3);
        assert_eq!(exec.threads(), 3);
        assert!(Arc::ptr_eq(
            exec.pool.as_ref().unwrap(),
            clone.pool.as_ref().unwrap()
        ));
        let global = Exec::with_optional_threads(None).unwrap();
        assert_eq!(global.threads(), rayon::current_num_threads());
    }
}
