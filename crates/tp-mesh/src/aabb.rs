//! Axis-aligned bounding boxes.

use glam::DVec3;

/// An axis-aligned box `[min, max]` in `f64`.
///
/// The empty box has `min = +inf`, `max = -inf`, so that [`Aabb::union`] and
/// [`Aabb::include`] work without special cases.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Aabb {
    /// Lower corner.
    pub min: DVec3,
    /// Upper corner.
    pub max: DVec3,
}

impl Default for Aabb {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl Aabb {
    /// The empty box (contains nothing; the identity of [`Aabb::union`]).
    pub const EMPTY: Aabb = Aabb {
        min: DVec3::INFINITY,
        max: DVec3::NEG_INFINITY,
    };

    /// The box with the given corners. The corners are sorted per axis, so
    /// `Aabb::new(a, b) == Aabb::new(b, a)`.
    #[must_use]
    #[inline]
    pub fn new(a: DVec3, b: DVec3) -> Self {
        Aabb {
            min: a.min(b),
            max: a.max(b),
        }
    }

    /// The box centred at `center` with half extents `half`.
    #[must_use]
    #[inline]
    pub fn from_center_half_extents(center: DVec3, half: DVec3) -> Self {
        Aabb::new(center - half, center + half)
    }

    /// The smallest box containing all `points`; empty for no points.
    #[must_use]
    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a DVec3>) -> Self {
        points.into_iter().fold(Aabb::EMPTY, |b, p| b.include(*p))
    }

    /// Whether the box contains no point.
    #[must_use]
    #[inline]
    pub fn is_empty(&self) -> bool {
        !(self.min.x <= self.max.x && self.min.y <= self.max.y && self.min.z <= self.max.z)
    }

    /// The box grown to contain `p`.
    #[must_use]
    #[inline]
    pub fn include(&self, p: DVec3) -> Self {
        Aabb {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    /// The smallest box containing both boxes.
    #[must_use]
    #[inline]
    pub fn union(&self, other: &Aabb) -> Self {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// The intersection of both boxes (possibly empty).
    #[must_use]
    #[inline]
    pub fn intersection(&self, other: &Aabb) -> Self {
        Aabb {
            min: self.min.max(other.min),
            max: self.max.min(other.max),
        }
    }

    /// Whether the closed boxes share at least one point.
    #[must_use]
    #[inline]
    pub fn intersects(&self, other: &Aabb) -> bool {
        !self.intersection(other).is_empty()
    }

    /// Whether `p` lies in the closed box.
    #[must_use]
    #[inline]
    pub fn contains(&self, p: DVec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// Centre of the box.
    #[must_use]
    #[inline]
    pub fn center(&self) -> DVec3 {
        0.5 * (self.min + self.max)
    }

    /// Edge lengths `max - min` (zero for the empty box).
    #[must_use]
    #[inline]
    pub fn size(&self) -> DVec3 {
        if self.is_empty() {
            DVec3::ZERO
        } else {
            self.max - self.min
        }
    }

    /// Length of the diagonal.
    #[must_use]
    #[inline]
    pub fn diagonal(&self) -> f64 {
        self.size().length()
    }

    /// The longest edge length.
    #[must_use]
    #[inline]
    pub fn max_extent(&self) -> f64 {
        self.size().max_element()
    }

    /// The box grown by `margin` on every side (shrunk for a negative margin).
    #[must_use]
    #[inline]
    pub fn padded(&self, margin: f64) -> Self {
        Aabb {
            min: self.min - DVec3::splat(margin),
            max: self.max + DVec3::splat(margin),
        }
    }

    /// The eight corners, indexed by bits `x | y << 1 | z << 2`.
    #[must_use]
    #[inline]
    pub fn corners(&self) -> [DVec3; 8] {
        std::array::from_fn(|i| {
            DVec3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn union_and_emptiness() {
        let a = Aabb::new(DVec3::ZERO, DVec3::ONE);
        let b = Aabb::new(DVec3::splat(2.0), DVec3::splat(3.0));
        assert!(Aabb::EMPTY.is_empty());
        assert!(!a.is_empty());
        assert_eq!(Aabb::EMPTY.union(&a), a);
        assert!(!a.intersects(&b));
        assert!(a.intersection(&b).is_empty());
        let u = a.union(&b);
        assert_eq!(u.min, DVec3::ZERO);
        assert_eq!(u.max, DVec3::splat(3.0));
        assert!((u.diagonal() - 27f64.sqrt()).abs() < 1e-15);
        assert_eq!(Aabb::EMPTY.size(), DVec3::ZERO);
    }

    #[test]
    fn corners_follow_bit_order() {
        let a = Aabb::new(DVec3::ZERO, DVec3::new(1.0, 2.0, 3.0));
        let c = a.corners();
        assert_eq!(c[0], DVec3::ZERO);
        assert_eq!(c[1], DVec3::new(1.0, 0.0, 0.0));
        assert_eq!(c[6], DVec3::new(0.0, 2.0, 3.0));
        assert!(c.iter().all(|p| a.contains(*p)));
        assert!(!a.contains(DVec3::new(1.0, 2.0, 3.1)));
    }

    #[test]
    fn nan_point_is_not_contained() {
        let a = Aabb::new(DVec3::ZERO, DVec3::ONE);
        assert!(!a.contains(DVec3::new(f64::NAN, 0.5, 0.5)));
    }
}
