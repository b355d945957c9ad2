//! Where long work runs and how it is watched: one thread pool (built once),
//! a cancel token and a progress sink, shared by every phase of a job.

use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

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

/// The sink of a job's progress: called with the fraction done, `0..=1`,
/// possibly from worker threads.
pub type ProgressFn = dyn Fn(f32) + Send + Sync;

/// The execution context of a job: the worker pool, the cancel token and
/// the progress sink. `Default`: rayon's global pool, never cancelled, no
/// progress. Cloning is cheap (the pool is shared, not rebuilt).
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

    /// Whether the job was asked to stop.
    #[must_use]
    pub fn is_cancelled(&self) -> bool {
        self.cancel.is_cancelled()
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
