//! Sampled grids: the lattice ([`Grid`]), its sample types ([`GridValue`])
//! and extraction from samples in memory ([`extract_grid`]).
//!
//! # Layout
//! Sample `(x, y, z)` of a grid with dimensions `[nx, ny, nz]` is at linear
//! index `x + nx * (y + ny * z)` (x fastest) and at position
//! `origin + spacing * (x, y, z)` (component-wise). A numpy array in C order
//! with shape `(nz, ny, nx)` has exactly this layout.

use tp_field::{DVec3, Mesh};

use crate::cube::clamp_t;
use crate::settings::Settings;
use crate::slabs::{run, Source};
use crate::McError;

/// The lattice of a uniform grid: dimensions, origin and spacing.
///
/// Sample `(x, y, z)` is at linear index `x + nx * (y + ny * z)` (x fastest;
/// numpy C order with shape `(nz, ny, nx)`) and at position
/// `origin + spacing * (x, y, z)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// Samples along x, y, z (each at least 2).
    pub dims: [usize; 3],
    /// Position of sample `(0, 0, 0)`.
    pub origin: DVec3,
    /// Distance between neighbouring samples along each axis.
    pub spacing: DVec3,
}

impl Grid {
    /// A grid with the given dimensions, origin and spacing.
    #[must_use]
    pub fn new(dims: [usize; 3], origin: DVec3, spacing: DVec3) -> Self {
        Grid {
            dims,
            origin,
            spacing,
        }
    }

    /// `n^3` samples spanning the cube `[min, max]^3` (both ends sampled).
    #[must_use]
    pub fn cube(n: usize, min: f64, max: f64) -> Self {
        let h = (max - min) / (n.max(2) - 1) as f64;
        Grid::new([n; 3], DVec3::splat(min), DVec3::splat(h))
    }

    /// Number of samples `nx * ny * nz` (saturating).
    #[must_use]
    pub fn len(&self) -> usize {
        self.dims.iter().fold(1usize, |a, &d| a.saturating_mul(d))
    }

    /// True if the grid has no sample.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.dims.contains(&0)
    }

    /// Linear index of sample `(x, y, z)`.
    #[must_use]
    #[inline]
    pub fn index(&self, x: usize, y: usize, z: usize) -> usize {
        x + self.dims[0] * (y + self.dims[1] * z)
    }

    /// Position of sample `(x, y, z)`.
    #[must_use]
    #[inline]
    pub fn point(&self, x: usize, y: usize, z: usize) -> DVec3 {
        self.origin + self.spacing * DVec3::new(x as f64, y as f64, z as f64)
    }

    /// Checks dimensions, origin and spacing.
    ///
    /// # Errors
    /// [`McError::InvalidDims`] if a dimension is below 2 or the sample
    /// count overflows; [`McError::InvalidGeometry`] for a non-finite origin
    /// or a spacing that is not finite and positive.
    pub fn validate(&self) -> Result<(), McError> {
        let [nx, ny, nz] = self.dims;
        let count = nx
            .checked_mul(ny)
            .and_then(|a| a.checked_mul(nz))
            .filter(|&c| c < isize::MAX as usize / 8);
        if nx < 2 || ny < 2 || nz < 2 || count.is_none() || nx > u32::MAX as usize / 2 {
            return Err(McError::InvalidDims { dims: self.dims });
        }
        let sp = self.spacing;
        if !self.origin.is_finite() || !sp.is_finite() || sp.min_element() <= 0.0 {
            return Err(McError::InvalidGeometry {
                origin: self.origin,
                spacing: sp,
            });
        }
        Ok(())
    }

    /// [`Grid::validate`], then that `count` samples fill the grid and that
    /// `level` is a number.
    pub(crate) fn check_samples(&self, count: usize, level: f64) -> Result<(), McError> {
        self.validate()?;
        if count != self.len() {
            return Err(McError::WrongSize {
                dims: self.dims,
                expected: self.len(),
                got: count,
            });
        }
        if level.is_nan() {
            return Err(McError::InvalidLevel);
        }
        Ok(())
    }
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

/// A sample type of a grid: `f32` or `f64`.
pub trait GridValue: Copy + Send + Sync + PartialOrd + sealed::Sealed + 'static {
    /// The value as `f64` (exact).
    fn to_f64(self) -> f64;
    /// The smallest value `t` of this type with `t >= level`, so that
    /// `v < level` exactly when `v < t`.
    fn threshold(level: f64) -> Self;
    /// Finite (not NaN, not infinite).
    fn finite(self) -> bool;
}

impl GridValue for f32 {
    #[inline]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    fn threshold(level: f64) -> Self {
        tp_field::f32_up(level)
    }
    #[inline]
    fn finite(self) -> bool {
        self.is_finite()
    }
}

impl GridValue for f64 {
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
    fn threshold(level: f64) -> Self {
        level
    }
    #[inline]
    fn finite(self) -> bool {
        self.is_finite()
    }
}

/// Extracts the iso surface of a sampled grid.
///
/// `values[x + nx * (y + ny * z)]` is the sample at
/// `grid.origin + grid.spacing * (x, y, z)`. Values below
/// `settings.level` are inside; a value equal to the level is outside.
/// Vertices are linearly interpolated and shared between cells; the output
/// is indexed, counter-clockwise seen from outside, and identical for any
/// thread count. Where the sign changes at the grid border the surface is
/// open there (pad the grid with positive values for a closed surface).
///
/// # Errors
/// [`McError::WrongSize`] if `values.len() != nx * ny * nz`,
/// [`McError::NonFinite`] naming the first NaN or infinite sample,
/// [`McError::InvalidDims`], [`McError::InvalidGeometry`],
/// [`McError::InvalidLevel`] and [`McError::Cancelled`] as documented
/// there.
pub fn extract_grid<T: GridValue>(
    values: &[T],
    grid: &Grid,
    settings: &Settings,
) -> Result<Mesh, McError> {
    grid.check_samples(values.len(), settings.level)?;
    let source = SliceSource {
        values,
        grid: *grid,
    };
    settings.exec.install(|| run(&source, grid, settings))
}

struct SliceSource<'v, T> {
    values: &'v [T],
    grid: Grid,
}

impl<T: GridValue> Source for SliceSource<'_, T> {
    type V = T;
    fn fill(&self, _z: usize, _buf: &mut Vec<T>) {}
    #[inline]
    fn plane<'s>(&'s self, z: usize, _buf: &'s [T]) -> &'s [T] {
        let n = self.grid.dims[0] * self.grid.dims[1];
        &self.values[z * n..(z + 1) * n]
    }
    #[inline]
    fn crossing(&self, _p0: DVec3, _p1: DVec3, a: f64, b: f64) -> f64 {
        clamp_t(a / (a - b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f32_threshold_is_exact() {
        for level in [0.0, 0.1, -0.1, 1e-40, 3.5, 1e39, -1e39, f64::MIN_POSITIVE] {
            let t = f32::threshold(level);
            assert!(f64::from(t) >= level);
            assert!(f64::from(t.next_down()) < level, "{level}");
        }
    }
}
