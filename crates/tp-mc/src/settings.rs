//! Settings of an extraction.

use tp_field::exec::Exec;

use crate::cube::FaceDecision;
#[cfg(doc)]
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
/// linear interpolation, the default [`Exec`] (rayon's global pool, no
/// cancellation, no progress).
#[derive(Clone, Debug, Default)]
pub struct Settings {
    /// The iso level; values `< level` are inside, values `>= level`
    /// outside.
    pub level: f64,
    /// How ambiguous faces are decided.
    pub face_rule: FaceRule,
    /// Vertex placement on crossing edges.
    pub interpolation: Interpolation,
    /// Where it runs and how it is watched: the worker pool (the output
    /// does not depend on it), the cancel token (checked once per slab or
    /// block of cells; extraction then stops with [`McError::Cancelled`])
    /// and the progress sink (called after each slab with the fraction
    /// done).
    pub exec: Exec,
}

impl Settings {
    /// The default settings at iso level `level`.
    #[must_use]
    pub fn at_level(level: f64) -> Self {
        Settings {
            level,
            ..Settings::default()
        }
    }
}
