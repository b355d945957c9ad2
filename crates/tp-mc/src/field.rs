//! Extraction from a [`ScalarField`] sampled slab by slab
//! ([`extract_field`]), with vertices refined on the field
//! ([`refine_root`]).

use tp_field::{DVec3, Mesh, ScalarField};

use crate::cube::clamp_t;
use crate::settings::{Interpolation, Settings};
use crate::slabs::{run, Source};
use crate::{Grid, McError};

/// Extracts the iso surface of `field` sampled on `grid`, slab by slab:
/// memory is `O(nx * ny)` per worker plus the output, never `O(grid)`.
///
/// Sampling uses [`ScalarField::values`] one plane at a time; vertices are
/// placed by `settings.interpolation` (refined on the field with
/// [`Interpolation::Refine`]). Otherwise as [`extract_grid`](crate::extract_grid).
///
/// # Errors
/// As [`extract_grid`](crate::extract_grid); [`McError::NonFinite`] if the field returns NaN or
/// infinity at a sample; [`McError::InvalidTolerance`] for a bad refinement
/// tolerance.
pub fn extract_field<F: ScalarField + ?Sized>(
    field: &F,
    grid: &Grid,
    settings: &Settings,
) -> Result<Mesh, McError> {
    grid.validate()?;
    if settings.level.is_nan() {
        return Err(McError::InvalidLevel);
    }
    if let Interpolation::Refine { tolerance, .. } = settings.interpolation {
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(McError::InvalidTolerance { tolerance });
        }
    }
    let source = FieldSource {
        field,
        grid: *grid,
        interpolation: settings.interpolation,
        level: settings.level,
    };
    settings.exec.install(|| run(&source, grid, settings))
}

struct FieldSource<'f, F: ?Sized> {
    field: &'f F,
    grid: Grid,
    interpolation: Interpolation,
    level: f64,
}

impl<F: ScalarField + ?Sized> Source for FieldSource<'_, F> {
    type V = f64;
    fn plane<'s>(&'s self, _z: usize, buf: &'s [f64]) -> &'s [f64] {
        buf
    }
    fn fill(&self, z: usize, buf: &mut Vec<f64>) {
        let [nx, ny, _] = self.grid.dims;
        let mut points = Vec::with_capacity(nx * ny);
        for y in 0..ny {
            for x in 0..nx {
                points.push(self.grid.point(x, y, z));
            }
        }
        buf.clear();
        buf.resize(nx * ny, 0.0);
        self.field.values(&points, buf);
    }
    fn crossing(&self, p0: DVec3, p1: DVec3, a: f64, b: f64) -> f64 {
        match self.interpolation {
            Interpolation::Linear => clamp_t(a / (a - b)),
            Interpolation::Refine {
                tolerance,
                max_iterations,
            } => {
                let g = |s: f64| self.field.value(p0 + (p1 - p0) * s) - self.level;
                clamp_t(refine_root(g, a, b, tolerance, max_iterations))
            }
        }
    }
}

/// Illinois regula falsi for a root of `g` on `[0, 1]` with `g(0) = a` and
/// `g(1) = b` of opposite signs (negative: `< 0`): the parameter of a sign
/// change, to within `tolerance` (or after `max_iterations` evaluations, or
/// at an exact zero). Used for vertex placement on crossing edges, here and
/// by the octree.
#[must_use]
pub fn refine_root(
    g: impl Fn(f64) -> f64,
    a: f64,
    b: f64,
    tolerance: f64,
    max_iterations: u32,
) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let (mut glo, mut ghi) = (a, b);
    let neg_lo = glo < 0.0;
    let mut side = 0i8;
    for _ in 0..max_iterations {
        if hi - lo <= tolerance {
            break;
        }
        let mut s = (lo * ghi - hi * glo) / (ghi - glo);
        if !(s > lo && s < hi) {
            s = 0.5 * (lo + hi);
        }
        let gs = g(s);
        if !gs.is_finite() {
            break;
        }
        if gs == 0.0 {
            return s;
        }
        if (gs < 0.0) == neg_lo {
            lo = s;
            glo = gs;
            if side == -1 {
                ghi *= 0.5;
            }
            side = -1;
        } else {
            hi = s;
            ghi = gs;
            if side == 1 {
                glo *= 0.5;
            }
            side = 1;
        }
    }
    let s = (lo * ghi - hi * glo) / (ghi - glo);
    if s > lo && s < hi {
        s
    } else {
        0.5 * (lo + hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refinement_finds_the_root() {
        let g = |s: f64| (s - 0.3) * (s + 2.0);
        let s = refine_root(g, g(0.0), g(1.0), 1e-12, 100);
        assert!((s - 0.3).abs() < 1e-9, "{s}");
    }
}
