//! The settings of every application, with presets.

use std::sync::atomic::AtomicBool;

use tp_octree::{Eps, Options};

/// Settings of [`boolean`](crate::boolean), [`evaluate`](crate::evaluate)
/// and [`certify`](crate::certify); start from a preset.
#[derive(Clone, Copy)]
pub struct BooleanConfig<'a> {
    /// Hausdorff tolerance (the largest surface cell).
    pub eps: Eps,
    /// Deepest level the criteria may refine to (default: the `eps` level
    /// plus [`tp_octree::DEFAULT_EXTRA_DEPTH`]).
    pub max_depth: Option<u32>,
    /// Cell budget (an error instead of exhausting memory).
    pub max_cells: usize,
    /// Worker threads (`None`: rayon's global pool); the output does not
    /// depend on it.
    pub threads: Option<usize>,
    /// Cancellation flag, checked between levels and cells.
    pub cancel: Option<&'a AtomicBool>,
    /// Progress callback (fraction done).
    pub progress: Option<&'a (dyn Fn(f32) + Sync)>,
}

impl std::fmt::Debug for BooleanConfig<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BooleanConfig")
            .field("eps", &self.eps)
            .field("max_depth", &self.max_depth)
            .field("max_cells", &self.max_cells)
            .field("threads", &self.threads)
            .finish_non_exhaustive()
    }
}

impl<'a> BooleanConfig<'a> {
    fn with_eps(r: f64) -> Self {
        BooleanConfig {
            eps: Eps::Relative(r),
            max_depth: None,
            max_cells: Options::default().max_cells,
            threads: None,
            cancel: None,
            progress: None,
        }
    }

    /// A quick look: `eps` 1/64 of the diagonal.
    #[must_use]
    pub fn fast() -> Self {
        Self::with_eps(1.0 / 64.0)
    }

    /// The default: `eps` 1/256 of the diagonal.
    #[must_use]
    pub fn balanced() -> Self {
        Self::with_eps(1.0 / 256.0)
    }

    /// Fine output: `eps` 1/1024 of the diagonal.
    #[must_use]
    pub fn precise() -> Self {
        Self::with_eps(1.0 / 1024.0)
    }

    /// The octree's options for these settings.
    pub(crate) fn options(&self) -> Options<'a> {
        Options {
            eps: self.eps,
            max_depth: self.max_depth,
            max_cells: self.max_cells,
            threads: self.threads,
            cancel: self.cancel,
            progress: self.progress,
            ..Options::default()
        }
    }
}

impl Default for BooleanConfig<'_> {
    fn default() -> Self {
        Self::balanced()
    }
}
