//! Minkowski sums and offsets (issue 19, ADR 0012). So far:
//!
//! - [`offset`]: a solid grown or shrunk by a signed distance, `A + ball(r)`
//!   for `r > 0` and the erosion `A - ball(-r)` for `r < 0`, certified
//!   where the solid's field is the exact distance to its surface (a mesh):
//!   the offset surface's pieces are then the planes, cylinders and spheres
//!   at that distance from its triangles (`tp_field::Offset`);
//! - [`minkowski`]: the sum `A + B` or the difference `A - B` (erosion,
//!   `{x : x + B inside A}`) with a [`Tool`] B, so far a ball anywhere: the
//!   offset of A moved by the ball's centre.

use std::sync::Arc;

use tp_field::scene::{Node, Scene};
use tp_field::{DQuat, DVec3, Offset, Similarity, Transformed};

use crate::Solid;

/// Why an offset or a Minkowski sum cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OffsetError {
    /// The distance is NaN or infinite.
    #[error("offset distance must be finite, got {0}")]
    Distance(f64),
    /// The tool is not a finite ball.
    #[error("the ball must have a finite centre and a finite positive radius, got {centre} and {radius}")]
    Ball {
        /// Its centre.
        centre: DVec3,
        /// Its radius.
        radius: f64,
    },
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

/// The second operand B of [`minkowski`].
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Tool {
    /// The ball of `radius` around `centre`.
    Ball {
        /// Its centre.
        centre: DVec3,
        /// Its radius.
        radius: f64,
    },
}

impl Tool {
    /// The ball a scene is, if its tree is one `sphere` node under
    /// `transform` nodes (a sphere's rotation changes nothing; scales
    /// multiply its radius, translations move its centre).
    #[must_use]
    pub fn of_scene(scene: &Scene) -> Option<Tool> {
        // Maps from the node's frame to the scene's, outermost first.
        let mut placed = Similarity::default();
        let mut node = &scene.root;
        loop {
            match node {
                Node::Sphere { radius } => {
                    return Some(Tool::Ball {
                        centre: placed.translation,
                        radius: radius * placed.scale,
                    })
                }
                Node::Transform(t) => {
                    let scale = t.scale.unwrap_or(1.0);
                    let rotation = t.rotate.as_ref().map_or(DQuat::IDENTITY, |r| {
                        DQuat::from_axis_angle(
                            tp_field::DVec3::from_array(r.axis).normalize(),
                            r.degrees.to_radians(),
                        )
                    });
                    let translation = DVec3::from_array(t.translate.unwrap_or([0.0; 3]));
                    // placed(inner(p)) with inner(p) = scale * rotation * p +
                    // translation: only the centre and the scale matter.
                    placed.translation += placed.scale * (placed.rotation * translation);
                    placed.rotation *= rotation;
                    placed.scale *= scale;
                    node = &t.node;
                }
                _ => return None,
            }
        }
    }

    /// `-B`, the tool mirrored through the origin (for configuration-space
    /// obstacles, `A + (-B)`).
    #[must_use]
    pub fn negated(&self) -> Tool {
        match *self {
            Tool::Ball { centre, radius } => Tool::Ball {
                centre: -centre,
                radius,
            },
        }
    }
}

/// The two Minkowski operations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MinkowskiOp {
    /// `A + B = {a + b}`.
    Sum,
    /// `A - B = {x : x + B inside A}` (erosion).
    Difference,
}

impl std::str::FromStr for MinkowskiOp {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "sum" => Ok(MinkowskiOp::Sum),
            "difference" => Ok(MinkowskiOp::Difference),
            _ => Err(format!(
                "unknown Minkowski operation '{s}' (sum, difference)"
            )),
        }
    }
}

/// `A + B` or `A - B` for a tool B. A ball of radius `r` around `c`: the
/// sum is A grown by `r` ([`offset`]) moved by `c`, the difference A
/// shrunk by `r` moved by `-c` (a ball away from the origin moves the
/// result). Certified as [`offset`] is: for meshes.
///
/// # Errors
/// [`OffsetError::Ball`] for a ball with a non-finite centre or a radius
/// that is not finite and positive.
pub fn minkowski(a: &Solid, b: &Tool, op: MinkowskiOp) -> Result<Solid, OffsetError> {
    let Tool::Ball { centre, radius } = *b;
    if !(centre.is_finite() && radius.is_finite() && radius > 0.0) {
        return Err(OffsetError::Ball { centre, radius });
    }
    let (distance, shift, sign) = match op {
        MinkowskiOp::Sum => (radius, centre, "+"),
        MinkowskiOp::Difference => (-radius, -centre, "-"),
    };
    let grown = offset(a, distance)?;
    let label = format!("{} {sign} ball({radius} at {centre})", a.label);
    let field = if shift == DVec3::ZERO {
        grown.field
    } else {
        // A translation by a finite vector is always a valid similarity.
        let moved = Transformed::new(grown.field, Similarity::translation(shift))
            .map_err(|_| OffsetError::Ball { centre, radius })?;
        Arc::new(moved)
    };
    Ok(Solid {
        field,
        label,
        warnings: grown.warnings,
    })
}
