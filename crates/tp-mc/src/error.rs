//! Errors of extraction.

use tp_field::{DVec3, MeshError};

/// Why an extraction failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum McError {
    /// The sample slice does not hold `nx * ny * nz` values.
    #[error("grid of {dims:?} samples needs {expected} values, got {got}")]
    WrongSize {
        /// Grid dimensions `[nx, ny, nz]`.
        dims: [usize; 3],
        /// `nx * ny * nz` (saturating).
        expected: usize,
        /// The slice length.
        got: usize,
    },
    /// A grid dimension is below 2 (no cell) or the grid is too large to
    /// index.
    #[error("grid dimensions {dims:?} are invalid: every dimension must be at least 2 and the sample count must fit in memory")]
    InvalidDims {
        /// Grid dimensions `[nx, ny, nz]`.
        dims: [usize; 3],
    },
    /// Origin or spacing is not finite, or a spacing is not positive.
    #[error("grid origin {origin} and spacing {spacing} must be finite with positive spacing")]
    InvalidGeometry {
        /// The origin given.
        origin: DVec3,
        /// The spacing given.
        spacing: DVec3,
    },
    /// The iso level is NaN.
    #[error("iso level must not be NaN")]
    InvalidLevel,
    /// A refinement tolerance that is not finite and positive.
    #[error("refinement tolerance must be finite and positive, got {tolerance}")]
    InvalidTolerance {
        /// The tolerance given.
        tolerance: f64,
    },
    /// A sample is NaN or infinite.
    #[error(
        "sample at index [{x}, {y}, {z}] (linear index {index}) is {value}, not a finite number"
    )]
    NonFinite {
        /// x index.
        x: usize,
        /// y index.
        y: usize,
        /// z index.
        z: usize,
        /// Linear index `x + nx * (y + ny * z)`.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// The cancel flag was raised.
    #[error("extraction cancelled")]
    Cancelled,
    /// The output exceeds what a [`tp_field::Mesh`] can index.
    #[error("output mesh is invalid")]
    Mesh(#[from] MeshError),
}
