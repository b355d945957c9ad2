//! Exact coincidence of planar surface pieces: whether two [`Piece`]s lie
//! in one plane, decided without rounding, so that the octree can treat
//! coincident faces of different operands (a cube on a cube, a hole as deep
//! as its plate) by the perturbation rule of `docs/adr/0011-coincident-contacts.md`.
//!
//! Only what can be proved is claimed: two triangles in one frame are
//! coplanar when exact orientation predicates say so; two algebraic planes
//! are one plane when their world equations are equal exactly (the same
//! matrix, normals equal up to sign, and constants that evaluate without
//! rounding). Anything else answers `None`: the pieces are then treated as
//! distinct, as before, and a near-coincidence stays what it is.

use glam::DVec3;

use crate::field::{Piece, PieceSurface};

/// How two pieces in one plane are oriented against each other.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coincidence {
    /// The same inside side (two faces of overlapping solids, coplanar).
    Same,
    /// Opposite inside sides (two solids on either side of a shared face).
    Opposite,
}

/// Whether `a` and `b` provably lie in one plane, and how they are oriented
/// against each other; `None` when they do not or it cannot be proved
/// exactly (a curved piece, different frames for triangles, rounding).
#[must_use]
pub fn coincidence(a: &Piece, b: &Piece) -> Option<Coincidence> {
    let same_side = match (&a.surface, &b.surface) {
        (PieceSurface::Triangle(s), PieceSurface::Triangle(t)) => {
            // Triangles are compared in their common local frame only.
            if a.to_local != b.to_local || !non_degenerate(s) || !non_degenerate(t) {
                return None;
            }
            if t.iter().any(|&p| orient(s, p) != 0.0) {
                return None;
            }
            normal(s).dot(normal(t)) > 0.0
        }
        (PieceSurface::Algebraic(p), PieceSurface::Algebraic(q)) => {
            let (n, c) = linear_parts(p)?;
            let (m, d) = linear_parts(q)?;
            if a.to_local.matrix3 != b.to_local.matrix3 {
                return None;
            }
            // Same matrix: the world normals are `M^T n` and `M^T m`,
            // parallel exactly when `n` and `m` are (for normals equal up
            // to sign, which is what primitives' faces have).
            let s = if n == m {
                1.0
            } else if n == -m {
                -1.0
            } else {
                return None;
            };
            // World constants `n . t + c` computed without rounding.
            let ka = exact_dot_plus(n, a.to_local.translation, c)?;
            let kb = exact_dot_plus(m, b.to_local.translation, d)?;
            if ka != s * kb {
                return None;
            }
            s > 0.0
        }
        _ => return None,
    };
    Some(if same_side != (a.flipped != b.flipped) {
        Coincidence::Same
    } else {
        Coincidence::Opposite
    })
}

/// At most how many planes pieces may lie in, and, for several, the cosine
/// of the angle every two of them must meet at more than (triangles'
/// planes only; `None` for any angle).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FewPlanes {
    /// The most planes.
    pub max: usize,
    /// Every two triangles' planes meet at more than the angle of this
    /// cosine.
    pub cos: Option<f64>,
}

impl FewPlanes {
    /// One plane.
    pub const ONE: FewPlanes = FewPlanes { max: 1, cos: None };

    /// Whether a new plane of the triangle `t` meets the planes of the
    /// triangles `normals` (unit) sharply enough; its unit normal is
    /// pushed when it does. A degenerate triangle has no normal to compare.
    pub fn sharp(&self, normals: &mut Vec<DVec3>, t: &[DVec3; 3]) -> bool {
        let Some(u) = normal(t).try_normalize() else {
            return true;
        };
        if !self.meets_sharply(normals, u) {
            return false;
        }
        normals.push(u);
        true
    }

    /// Whether a plane of unit normal `u` meets every plane of the unit
    /// `normals` at more than the angle (any plane does without one).
    pub fn meets_sharply(&self, normals: &[DVec3], u: DVec3) -> bool {
        // (A margin for the rounding of the normals.)
        self.cos
            .is_none_or(|c| normals.iter().all(|m| m.dot(u) < c - 1e-9))
    }
}

/// Whether every piece of `pieces` (at least one) lies exactly in one of
/// at most `planes.max` planes meeting as `planes` says, each plane's
/// pieces with the same inside side: a single triangle or linear
/// polynomial, or pieces [`coincidence`] proves coincident,
/// [`Coincidence::Same`], with the first of their plane (one plane: flat
/// cells; more: creases and corners, ADR 0017).
#[must_use]
pub fn few_planes(pieces: &[Piece], planes: FewPlanes) -> bool {
    let mut firsts: Vec<&Piece> = Vec::with_capacity(planes.max);
    let mut normals = Vec::new();
    for p in pieces {
        if let PieceSurface::Algebraic(poly) = &p.surface {
            if poly.degree() != 1 {
                return false;
            }
        }
        if firsts
            .iter()
            .any(|f| coincidence(f, p) == Some(Coincidence::Same))
        {
            continue;
        }
        if firsts.len() == planes.max {
            return false;
        }
        if let PieceSurface::Triangle(t) = &p.surface {
            if !planes.sharp(&mut normals, t) {
                return false;
            }
        }
        firsts.push(p);
    }
    !firsts.is_empty()
}

/// Whether the line through `a` and `b` passes through the interior of
/// the triangle `t` (not through one of its edges or vertices), exactly.
/// Where two solids share a face, a segment crossing both triangles inside
/// crosses at a flat point of the face; through an edge it may be at a rim.
#[must_use]
pub fn line_crosses_inside(a: DVec3, b: DVec3, t: &[DVec3; 3]) -> bool {
    let q = |v: DVec3| robust::Coord3D {
        x: v.x,
        y: v.y,
        z: v.z,
    };
    let o = [(0, 1), (1, 2), (2, 0)].map(|(i, j)| robust::orient3d(q(a), q(b), q(t[i]), q(t[j])));
    o.iter().all(|&x| x > 0.0) || o.iter().all(|&x| x < 0.0)
}

fn normal(t: &[DVec3; 3]) -> DVec3 {
    (t[1] - t[0]).cross(t[2] - t[0])
}

/// Whether `p` lies exactly in the plane of the triangle `t` (exact
/// orientation predicate).
#[must_use]
pub fn on_plane(t: &[DVec3; 3], p: DVec3) -> bool {
    orient(t, p) == 0.0
}

/// The exact orientation of `p` against the plane of `t`.
fn orient(t: &[DVec3; 3], p: DVec3) -> f64 {
    let q = |v: DVec3| robust::Coord3D {
        x: v.x,
        y: v.y,
        z: v.z,
    };
    robust::orient3d(q(t[0]), q(t[1]), q(t[2]), q(p))
}

/// Whether the three points are not collinear, exactly.
fn non_degenerate(t: &[DVec3; 3]) -> bool {
    !collinear(t[0], t[1], t[2])
}

/// Whether `p` lies exactly on the line through `a` and `b` (every
/// coordinate projection of the three points has zero area).
#[must_use]
pub fn collinear(a: DVec3, b: DVec3, p: DVec3) -> bool {
    (0..3).all(|axis| {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let q = |x: DVec3| robust::Coord { x: x[u], y: x[v] };
        robust::orient2d(q(a), q(b), q(p)) == 0.0
    })
}

/// The normal and constant of a polynomial of degree exactly one,
/// `n . p + c`.
#[must_use]
pub fn linear_parts(p: &crate::Poly3) -> Option<(DVec3, f64)> {
    if p.degree() != 1 {
        return None;
    }
    let (mut n, mut c) = (DVec3::ZERO, 0.0);
    for &(k, e) in p.terms() {
        match e {
            [0, 0, 0] => c = k,
            [1, 0, 0] => n.x = k,
            [0, 1, 0] => n.y = k,
            [0, 0, 1] => n.z = k,
            _ => return None,
        }
    }
    Some((n, c))
}

/// `n . t + c` if every product and sum is exact in `f64` (error-free
/// transformations leave no residual), else `None`: the world constant of
/// the plane `n . q + c = 0` in a frame translated by `t` (`q = p + t`).
#[must_use]
pub fn exact_dot_plus(n: DVec3, t: DVec3, c: f64) -> Option<f64> {
    let mut acc = c;
    for i in 0..3 {
        let p = n[i] * t[i];
        if !p.is_finite() || n[i].mul_add(t[i], -p) != 0.0 {
            return None;
        }
        // Products too small for the residual to be representable are
        // not trusted.
        if p != 0.0 && p.abs() < 1e-280 {
            return None;
        }
        let s = acc + p;
        // Two-sum residual.
        let bb = s - acc;
        let err = (acc - (s - bb)) + (p - bb);
        if !s.is_finite() || err != 0.0 {
            return None;
        }
        acc = s;
    }
    Some(acc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Poly3;
    use glam::DAffine3;

    fn plane(n: DVec3, c: f64, to_local: DAffine3, flipped: bool) -> Piece {
        Piece {
            surface: PieceSurface::Algebraic(Poly3::linear(n, c)),
            to_local,
            flipped,
        }
    }

    /// The unit sphere: a curved piece.
    fn ball() -> Piece {
        Piece {
            surface: PieceSurface::Algebraic(Poly3::quadric(
                [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                DVec3::ZERO,
                -1.0,
            )),
            to_local: DAffine3::IDENTITY,
            flipped: false,
        }
    }

    fn tri(t: [DVec3; 3], flipped: bool) -> Piece {
        Piece {
            surface: PieceSurface::Triangle(t),
            to_local: DAffine3::IDENTITY,
            flipped,
        }
    }

    #[test]
    fn faces_of_cubes_side_by_side_are_one_plane() {
        // x = 0.5 of a unit cube at the origin, and x' = -0.5 of one moved
        // by 1 along x (its frame maps x to x - 1).
        let a = plane(DVec3::X, -0.5, DAffine3::IDENTITY, false);
        let moved = DAffine3::from_translation(DVec3::new(-1.0, 0.0, 0.0));
        let b = plane(-DVec3::X, -0.5, moved, false);
        assert_eq!(coincidence(&a, &b), Some(Coincidence::Opposite));
        // Subtracted (flipped), the same face points the same way.
        let b_flipped = plane(-DVec3::X, -0.5, moved, true);
        assert_eq!(coincidence(&a, &b_flipped), Some(Coincidence::Same));
        // Moved by 1 + 1e-12: not one plane.
        let near = DAffine3::from_translation(DVec3::new(-1.0 - 1e-12, 0.0, 0.0));
        assert_eq!(coincidence(&a, &plane(-DVec3::X, -0.5, near, false)), None);
        // A curved piece never is.
        assert_eq!(coincidence(&a, &ball()), None);
    }

    #[test]
    fn few_planes_need_every_piece_in_one_facing_one_way() {
        let p = |x: f64, y: f64, z: f64| DVec3::new(x, y, z);
        let any = |max| FewPlanes { max, cos: None };
        let t = [p(0.1, 0.2, 0.3), p(1.7, 0.2, 0.3), p(0.1, 2.9, 0.3)];
        // The face's other triangle, wound the same way.
        let s = [p(1.7, 0.2, 0.3), p(1.7, 2.9, 0.3), p(0.1, 2.9, 0.3)];
        assert!(few_planes(&[tri(t, false)], FewPlanes::ONE));
        assert!(few_planes(&[tri(t, false), tri(s, false)], FewPlanes::ONE));
        assert!(!few_planes(&[], FewPlanes::ONE));
        // Wound the other way: the inside is on the other side.
        let back = [s[1], s[0], s[2]];
        assert!(!few_planes(
            &[tri(t, false), tri(back, false)],
            FewPlanes::ONE
        ));
        // A third triangle one ulp off the plane.
        let mut off = s;
        off[1].z = f64::from_bits(0.3f64.to_bits() + 1);
        let three = [tri(t, false), tri(s, false), tri(off, false)];
        assert!(!few_planes(&three, FewPlanes::ONE));
        // Two planes (or one facing both ways) are two, but they meet at a
        // hair's angle, not a crease's.
        assert!(few_planes(&three, any(2)));
        let sharp = FewPlanes {
            max: 2,
            cos: Some(0.5),
        };
        assert!(!few_planes(&three, sharp));
        assert!(few_planes(&[tri(t, false), tri(back, false)], any(2)));
        // A fourth plane is one too many for three.
        let side = [p(0.1, 0.2, 0.3), p(0.1, 2.9, 0.3), p(0.1, 0.2, 1.3)];
        let end = [p(0.1, 0.2, 0.3), p(0.1, 0.2, 1.3), p(1.7, 0.2, 0.3)];
        let four = [
            tri(t, false),
            tri(off, false),
            tri(side, false),
            tri(end, false),
        ];
        assert!(few_planes(&four[..3], any(3)));
        // Square corners are sharper than 60 degrees.
        let corner = FewPlanes {
            max: 3,
            cos: Some(0.5),
        };
        assert!(few_planes(
            &[tri(t, false), tri(side, false), tri(end, false)],
            corner
        ));
        assert!(!few_planes(&four, any(3)));
        assert!(few_planes(&four, any(4)));
        // A linear polynomial alone is a plane; a quadric is not.
        assert!(few_planes(
            &[plane(DVec3::X, -0.5, DAffine3::IDENTITY, false)],
            FewPlanes::ONE
        ));
        assert!(!few_planes(&[ball()], FewPlanes::ONE));
    }

    #[test]
    fn coplanar_triangles_are_found_exactly() {
        let p = |x: f64, y: f64, z: f64| DVec3::new(x, y, z);
        let t = [p(0.1, 0.2, 0.3), p(1.7, 0.2, 0.3), p(0.1, 2.9, 0.3)];
        // The other diagonal's triangle of the same face, wound the other way.
        let s = [p(1.7, 2.9, 0.3), p(1.7, 0.2, 0.3), p(0.1, 2.9, 0.3)];
        assert_eq!(
            coincidence(&tri(t, false), &tri(s, false)),
            Some(Coincidence::Opposite)
        );
        assert_eq!(
            coincidence(&tri(t, false), &tri(t, false)),
            Some(Coincidence::Same)
        );
        // One ulp off the plane.
        let mut off = s;
        off[0].z = f64::from_bits(0.3f64.to_bits() + 1);
        assert_eq!(coincidence(&tri(t, false), &tri(off, false)), None);
        // A degenerate triangle is coplanar with nothing.
        let line = [p(0.0, 0.0, 0.3), p(1.0, 0.0, 0.3), p(2.0, 0.0, 0.3)];
        assert_eq!(coincidence(&tri(t, false), &tri(line, false)), None);
        // Through the inside, and through an edge.
        let (lo, hi) = (p(0.5, 0.5, -1.0), p(0.5, 0.5, 1.0));
        assert!(line_crosses_inside(lo, hi, &t));
        assert!(!line_crosses_inside(
            p(0.9, 0.2, -1.0),
            p(0.9, 0.2, 1.0),
            &t
        ));
        assert!(!line_crosses_inside(
            p(3.0, 3.0, -1.0),
            p(3.0, 3.0, 1.0),
            &t
        ));
    }
}
