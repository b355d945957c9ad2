//! Placement and modification of fields: [`Transformed`] and
//! [`Complement`] (the offset is `offset.rs`).

use glam::{DAffine3, DQuat, DVec3};

use crate::field::{Piece, Surface};
use crate::{Aabb, Interval, ScalarField};

/// Why a transform is not a similarity tp can use.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TransformError {
    /// Scale zero, negative, NaN or infinite.
    #[error("scale must be finite and positive, got {0}")]
    Scale(f64),
    /// A non-finite translation or rotation.
    #[error("translation and rotation must be finite")]
    NonFinite,
}

/// A similarity: `p -> rotation * (scale * p) + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Similarity {
    /// Rotation (normalised on use).
    pub rotation: DQuat,
    /// Translation.
    pub translation: DVec3,
    /// Uniform scale, `> 0`.
    pub scale: f64,
}

impl Default for Similarity {
    fn default() -> Self {
        Similarity {
            rotation: DQuat::IDENTITY,
            translation: DVec3::ZERO,
            scale: 1.0,
        }
    }
}

impl Similarity {
    /// A pure translation.
    #[must_use]
    pub fn translation(t: DVec3) -> Self {
        Similarity {
            translation: t,
            ..Default::default()
        }
    }

    /// The affine map.
    #[must_use]
    pub fn to_affine(&self) -> DAffine3 {
        DAffine3::from_scale_rotation_translation(
            DVec3::splat(self.scale),
            self.rotation.normalize(),
            self.translation,
        )
    }
}

/// The image of a box under an affine map: the box of its mapped corners,
/// widened by a relative `1e-14` so the floating-point map cannot lose a
/// point.
pub(crate) fn map_box(m: &DAffine3, b: &Aabb) -> Aabb {
    if b.is_empty() {
        return *b;
    }
    let mapped = Aabb::from_points(&b.corners().map(|c| m.transform_point3(c)));
    let scale =
        mapped.min.abs().max(mapped.max.abs()).max_element() + m.translation.abs().max_element();
    mapped.padded(1e-14 * (1.0 + scale) + 1e-300)
}

/// A field placed by a [`Similarity`]: `value(p) = s * f(T^-1 p)`, so
/// distance fields stay distances (and 1-Lipschitz) in world units.
#[derive(Clone, Debug)]
pub struct Transformed<F> {
    node: F,
    similarity: Similarity,
    to_world: DAffine3,
    to_local: DAffine3,
}

impl<F: ScalarField> Transformed<F> {
    /// Places `node` by `similarity`.
    ///
    /// # Errors
    /// [`TransformError`] for a non-positive or non-finite scale or a
    /// non-finite rotation or translation.
    pub fn new(node: F, similarity: Similarity) -> Result<Self, TransformError> {
        let s = similarity.scale;
        if !(s.is_finite() && s > 0.0) {
            return Err(TransformError::Scale(s));
        }
        if !similarity.translation.is_finite()
            || !similarity.rotation.is_finite()
            || similarity.rotation.length() == 0.0
        {
            return Err(TransformError::NonFinite);
        }
        let to_world = similarity.to_affine();
        Ok(Transformed {
            node,
            similarity,
            to_world,
            to_local: to_world.inverse(),
        })
    }

    /// The similarity.
    #[must_use]
    pub fn similarity(&self) -> &Similarity {
        &self.similarity
    }

    /// The placed field.
    #[must_use]
    pub fn node(&self) -> &F {
        &self.node
    }
}

impl<F: ScalarField> ScalarField for Transformed<F> {
    fn value(&self, p: DVec3) -> f64 {
        self.similarity.scale * self.node.value(self.to_local.transform_point3(p))
    }
    fn interval(&self, b: &Aabb) -> Interval {
        self.node
            .interval(&map_box(&self.to_local, b))
            .scale(self.similarity.scale)
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        let g = self.node.gradient(self.to_local.transform_point3(p));
        self.similarity.rotation.normalize() * g
    }
    fn values(&self, points: &[DVec3], out: &mut [f64]) {
        // The inner field's batch (coherent for meshes) on the mapped
        // points; the same values as one by one.
        let local: Vec<DVec3> = points
            .iter()
            .map(|&p| self.to_local.transform_point3(p))
            .collect();
        self.node.values(&local, out);
        for o in &mut out[..points.len()] {
            *o *= self.similarity.scale;
        }
    }
    fn lipschitz(&self) -> Option<f64> {
        self.node.lipschitz()
    }
    fn is_distance_outside(&self) -> bool {
        // A similarity scales distances and values alike.
        self.node.is_distance_outside()
    }
    fn bounds(&self) -> Option<Aabb> {
        self.node.bounds().map(|b| map_box(&self.to_world, &b))
    }
    fn surface(&self) -> Option<&dyn Surface> {
        self.node.surface().map(|_| self as &dyn Surface)
    }
}

impl<F: ScalarField> Surface for Transformed<F> {
    fn placed(&self) -> Option<(Similarity, &dyn ScalarField)> {
        Some((self.similarity, &self.node))
    }
    fn pieces(&self, b: &Aabb, out: &mut Vec<Piece>) -> bool {
        let Some(node) = self.node.surface() else {
            return false;
        };
        let start = out.len();
        let ok = node.pieces(&map_box(&self.to_local, b), out);
        for piece in &mut out[start..] {
            piece.to_local *= self.to_local;
        }
        ok
    }
    fn meets_surface(&self, b: &Aabb) -> Option<bool> {
        self.node
            .surface()?
            .meets_surface(&map_box(&self.to_local, b))
    }
}

/// `-f`: the closure of the outside becomes the solid.
#[derive(Clone, Debug)]
pub struct Complement<F> {
    /// The field being complemented.
    pub node: F,
}

impl<F: ScalarField> ScalarField for Complement<F> {
    fn value(&self, p: DVec3) -> f64 {
        -self.node.value(p)
    }
    fn interval(&self, b: &Aabb) -> Interval {
        -self.node.interval(b)
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        -self.node.gradient(p)
    }
    fn lipschitz(&self) -> Option<f64> {
        self.node.lipschitz()
    }
    fn surface(&self) -> Option<&dyn Surface> {
        self.node.surface().map(|_| self as &dyn Surface)
    }
}

impl<F: ScalarField> Surface for Complement<F> {
    fn pieces(&self, b: &Aabb, out: &mut Vec<Piece>) -> bool {
        let Some(node) = self.node.surface() else {
            return false;
        };
        let start = out.len();
        let ok = node.pieces(b, out);
        for piece in &mut out[start..] {
            piece.flipped = !piece.flipped;
        }
        ok
    }
    fn meets_surface(&self, b: &Aabb) -> Option<bool> {
        self.node.surface()?.meets_surface(b)
    }
}
