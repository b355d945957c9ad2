//! Settings of an extraction and the thread pool it runs in.

use std::sync::atomic::AtomicBool;

use crate::cube::FaceDecision;
use crate::McError;

/// How ambiguous faces are decided during grid extraction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FaceRule {
    /// The same decision on every ambiguous face (see [`FaceDecision`]);
    /// depends only on the signs, so it needs no values.
    Fixed(FaceDecision),
    /// The asymptotic decider on the face's bilinear interpolant
    /// ([`cube::asymptotic_decider`](crate::cube::asymptotic_decider)). The default: it follows the
    /// trilinear interpolant's topology on faces.
    #[default]
    Asymptotic,
}

/// Where a vertex is placed on a crossing edge.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Interpolation {
    /// Linear interpolation of the two end values. The default.
    #[default]
    Linear,
    /// Root refinement on the field itself (Illinois regula falsi, bracketed
    /// by the two ends) until the bracket is shorter than `tolerance` times
    /// the edge length or `max_iterations` evaluations are spent. Applies to
    /// [`extract_field`](crate::extract_field); sampled grids have nothing to refine on and use
    /// linear interpolation. (Centroid vertices, which some face-decision
    /// combinations need, are averages and not on the surface.)
    Refine {
        /// Bracket length at which to stop, relative to the edge length.
        tolerance: f64,
        /// Most field evaluations per edge.
        max_iterations: u32,
    },
}

impl Interpolation {
    /// Refinement to `1e-9` of the edge length, at most 64 evaluations.
    pub const REFINE: Interpolation = Interpolation::Refine {
        tolerance: 1e-9,
        max_iterations: 64,
    };
}

/// Settings of an extraction. `Default`: level 0, asymptotic face decider,
/// linear interpolation, rayon's global pool, no cancellation, no progress.
#[derive(Clone, Copy, Default)]
pub struct Settings<'a> {
    /// The iso level; values `< level` are inside, values `>= level`
    /// outside.
    pub level: f64,
    /// How ambiguous faces are decided.
    pub face_rule: FaceRule,
    /// Vertex placement on crossing edges.
    pub interpolation: Interpolation,
    /// Worker threads: `None` uses rayon's global pool, `Some(n)` a
    /// dedicated pool of `n` threads. The output does not depend on it.
    pub threads: Option<usize>,
    /// Checked once per slab; when set, extraction stops with
    /// [`McError::Cancelled`].
    pub cancel: Option<&'a AtomicBool>,
    /// Called after each slab with the fraction done (`0..=1`), possibly
    /// from worker threads.
    pub progress: Option<&'a (dyn Fn(f32) + Sync)>,
}

impl std::fmt::Debug for Settings<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Settings")
            .field("level", &self.level)
            .field("face_rule", &self.face_rule)
            .field("interpolation", &self.interpolation)
            .field("threads", &self.threads)
            .field("cancel", &self.cancel.is_some())
            .field("progress", &self.progress.is_some())
            .finish()
    }
}

impl Settings<'_> {
    /// The default settings at iso level `level`.
    #[must_use]
    pub fn at_level(level: f64) -> Self {
        Settings {
            level,
            ..Settings::default()
        }
    }
}

/// Runs `f` in rayon's global pool (`threads: None`) or in a dedicated pool
/// of `threads` workers (at least one); shared with the octree.
///
/// # Errors
/// [`McError::ThreadPool`] if the pool cannot be created.
pub fn run_in_pool<R: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> R + Send,
) -> Result<R, McError> {
    match threads {
        None => Ok(f()),
        Some(n) => {
            let n = n.max(1);
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|source| McError::ThreadPool { threads: n, source })?;
            Ok(pool.install(f))
        }
    }
}
