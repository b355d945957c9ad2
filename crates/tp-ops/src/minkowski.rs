//! Minkowski sums and offsets (issue 19). So far: the offset of a solid by
//! a signed distance, `A + ball(r)` for `r > 0` and `A - ball(-r)` (the
//! erosion) for `r < 0`, certified where the solid's field is the exact
//! distance to its surface (a mesh): the offset surface's pieces are then
//! the planes, cylinders and spheres at that distance from its triangles
//! (`tp_field::Offset`).

use std::sync::Arc;

use tp_field::Offset;

use crate::Solid;

/// Why an offset cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OffsetError {
    /// The distance is NaN or infinite.
    #[error("offset distance must be finite, got {0}")]
    Distance(f64),
}

/// The solid grown by `distance` (shrunk for a negative one): the points
/// whose signed distance to `solid` is at most `distance`. For a mesh
/// (whose field is the exact distance) the result is the exact offset and
/// certifies like any extraction; for another field (a primitive, a CSG
/// tree) it is `field - distance`, which the octree reports as without
/// surface access.
///
/// # Errors
/// [`OffsetError::Distance`] for a non-finite distance.
pub fn offset(solid: &Solid, distance: f64) -> Result<Solid, OffsetError> {
    if !distance.is_finite() {
        return Err(OffsetError::Distance(distance));
    }
    Ok(Solid {
        field: Arc::new(Offset {
            node: solid.field.clone(),
            distance,
        }),
        label: format!("{} offset by {distance}", solid.label),
        warnings: solid.warnings.clone(),
    })
}
