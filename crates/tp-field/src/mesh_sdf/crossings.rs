//! Exact crossings of segments with triangles: orientation predicates and
//! a consistent symbolic perturbation for hits on shared edges and
//! vertices.

use glam::DVec3;

use super::MeshSdf;
use crate::{Aabb, RootCount};

impl MeshSdf {
    /// The exact number of crossings of the open segment `(a, b)` with the
    /// surface (see [`segment_crosses_triangle`]); `None` when an endpoint
    /// lies on the surface or the segment lies in a triangle's plane.
    #[must_use]
    pub fn count_crossings(&self, a: DVec3, b: DVec3) -> Option<usize> {
        let mut count = 0;
        self.visit_crossed(a, b, |_| {
            count += 1;
            true
        })
        .then_some(count)
    }

    /// Calls `hit` with the slot of every triangle the open segment `(a, b)`
    /// crosses ([`segment_crosses_triangle`]) until it returns `false`;
    /// returns `false` when it did or a crossing is degenerate.
    pub(super) fn visit_crossed(
        &self,
        a: DVec3,
        b: DVec3,
        mut hit: impl FnMut(usize) -> bool,
    ) -> bool {
        let (lo, hi) = (a.min(b), a.max(b));
        let mut ok = true;
        self.visit_leaves(&Aabb::new(a, b), |s| {
            let [tl, th] = self.tri_boxes[s];
            if tl.cmple(hi).all() && th.cmpge(lo).all() {
                ok = match segment_crosses_triangle(a, b, &self.tris[s]) {
                    Some(true) => hit(s),
                    Some(false) => true,
                    None => false,
                };
            }
            ok
        });
        ok
    }
}

pub(super) fn orient(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> f64 {
    let q = |v: DVec3| robust::Coord3D {
        x: v.x,
        y: v.y,
        z: v.z,
    };
    robust::orient3d(q(a), q(b), q(c), q(d))
}

/// Whether the open segment `(a, b)` crosses the triangle `t`.
///
/// Decided with exact orientation predicates. When the segment's line
/// passes exactly through an edge or a vertex of the triangle, the line is
/// perturbed symbolically by the translation `(e, e^2, e^3)`, `e -> 0`: the
/// two triangles sharing an edge (which traverse it in opposite directions)
/// then never both count a crossing, and exactly one triangle of a fan around
/// a vertex does. Returns `None` when the answer depends on more than that:
/// an endpoint in the triangle's plane, or the segment in that plane.
#[must_use]
pub fn segment_crosses_triangle(a: DVec3, b: DVec3, t: &[DVec3; 3]) -> Option<bool> {
    let tri = CrossingTriangle::new(t);
    // The endpoints' sides of the plane: in floating point where the
    // static error bound makes them certain (most segments), else exactly.
    match (tri.quick.side(a), tri.quick.side(b)) {
        (Some(x), Some(y)) if x == y => Some(false),
        (Some(x), Some(y)) => tri.crosses_with_sides(a, b, x, y),
        _ => tri.crosses_with_sides(a, b, tri.exact_side(a), tri.exact_side(b)),
    }
}

/// A triangle prepared for many [`segment_crosses_triangle`] tests: its
/// plane's floating-point filter is computed once, and the sides of the
/// segments' endpoints can be computed once per point
/// ([`CrossingTriangle::side`]) and shared by the segments that meet there.
#[derive(Clone, Copy)]
pub struct CrossingTriangle {
    t: [DVec3; 3],
    quick: crate::exact::QuickPlane,
}

impl std::fmt::Debug for CrossingTriangle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CrossingTriangle")
            .field("t", &self.t)
            .finish_non_exhaustive()
    }
}

impl CrossingTriangle {
    /// Prepares `t`.
    #[must_use]
    #[inline]
    pub fn new(t: &[DVec3; 3]) -> Self {
        CrossingTriangle {
            t: *t,
            quick: crate::exact::QuickPlane::new(t),
        }
    }

    /// The exact side of `p`: the sign (`1.0`, `-1.0` or `0.0` in the
    /// plane) of `(p - t0) . ((t1 - t0) x (t2 - t0))`.
    #[must_use]
    #[inline]
    pub fn side(&self, p: DVec3) -> f64 {
        self.quick.side(p).unwrap_or_else(|| self.exact_side(p))
    }

    fn exact_side(&self, p: DVec3) -> f64 {
        // orient3d is positive below the plane (where the triangle appears
        // clockwise), the opposite of the normal's side.
        let [v0, v1, v2] = self.t;
        let o = orient(v0, v1, v2, p);
        if o > 0.0 {
            -1.0
        } else if o < 0.0 {
            1.0
        } else {
            0.0
        }
    }

    /// [`CrossingTriangle::crosses_with_sides`] for a segment along the
    /// coordinate axis `axis` (`a` and `b` differ in that coordinate only):
    /// the same answer, from orientations in the plane across the axis
    /// (the 3D orientation of the segment with a triangle edge is the
    /// segment's signed length times the 2D orientation of the projected
    /// point and edge, exactly).
    #[must_use]
    pub fn crosses_axis_with_sides(
        &self,
        a: DVec3,
        b: DVec3,
        axis: usize,
        sa: f64,
        sb: f64,
    ) -> Option<bool> {
        if sa == 0.0 || sb == 0.0 || (sa > 0.0) == (sb > 0.0) {
            return self.crosses_with_sides(a, b, sa, sb);
        }
        let t = &self.t;
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let q = |p: DVec3| robust::Coord { x: p[u], y: p[v] };
        // orient3d(a, b, vi, vj) = -(b - a)[axis] * orient2d(a, vi, vj).
        let up = b[axis] > a[axis];
        let d = b - a;
        let mut sign = 0i8;
        for k in 0..3 {
            let (vi, vj) = (t[k], t[(k + 1) % 3]);
            let o = robust::orient2d(q(a), q(vi), q(vj));
            let s = if o == 0.0 {
                perturbed_sign(a, b, vi, vj, d)?
            } else if (o > 0.0) != up {
                1
            } else {
                -1
            };
            if sign == 0 {
                sign = s;
            } else if s != sign {
                return Some(false);
            }
        }
        Some(true)
    }

    /// [`segment_crosses_triangle`] for the segment `a -> b` whose ends
    /// have the sides `sa` and `sb` ([`CrossingTriangle::side`]).
    #[must_use]
    pub fn crosses_with_sides(&self, a: DVec3, b: DVec3, sa: f64, sb: f64) -> Option<bool> {
        let t = &self.t;
        if sa == 0.0 || sb == 0.0 {
            // An endpoint in the plane: a crossing only if it is in the
            // closed triangle, which the caller must treat as unresolved.
            if sa == 0.0 && sb == 0.0 {
                return None;
            }
            let p = if sa == 0.0 { a } else { b };
            return if point_in_triangle_coplanar(p, t) {
                None
            } else {
                Some(false)
            };
        }
        if (sa > 0.0) == (sb > 0.0) {
            return Some(false);
        }
        let d = b - a;
        let mut sign = 0i8;
        for k in 0..3 {
            let (vi, vj) = (t[k], t[(k + 1) % 3]);
            let o = orient(a, b, vi, vj);
            let s = if o > 0.0 {
                1
            } else if o < 0.0 {
                -1
            } else {
                perturbed_sign(a, b, vi, vj, d)?
            };
            if sign == 0 {
                sign = s;
            } else if s != sign {
                return Some(false);
            }
        }
        Some(true)
    }
}

/// Sign of the first non-zero component of `(b - a) x (vi - vj)`, exactly.
fn perturbed_sign(a: DVec3, b: DVec3, vi: DVec3, vj: DVec3, _d: DVec3) -> Option<i8> {
    use crate::exact::sign_cross_of_diffs as s;
    // w.x = d.y e.z - d.z e.y, w.y = d.z e.x - d.x e.z, w.z = d.x e.y - d.y e.x
    let wx = s((b.y, a.y), (vi.z, vj.z), (b.z, a.z), (vi.y, vj.y));
    if wx != 0 {
        return Some(wx);
    }
    let wy = s((b.z, a.z), (vi.x, vj.x), (b.x, a.x), (vi.z, vj.z));
    if wy != 0 {
        return Some(wy);
    }
    let wz = s((b.x, a.x), (vi.y, vj.y), (b.y, a.y), (vi.x, vj.x));
    (wz != 0).then_some(wz)
}

/// Whether `p`, known to lie in the triangle's plane, is in the closed
/// triangle (exact: 2D orientations in the best projection plane).
fn point_in_triangle_coplanar(p: DVec3, t: &[DVec3; 3]) -> bool {
    let n = (t[1] - t[0]).cross(t[2] - t[0]).abs();
    let (i, j) = if n.z >= n.x && n.z >= n.y {
        (0, 1)
    } else if n.y >= n.x {
        (2, 0)
    } else {
        (1, 2)
    };
    let q = |v: DVec3| robust::Coord { x: v[i], y: v[j] };
    let o: [f64; 3] = std::array::from_fn(|k| robust::orient2d(q(t[k]), q(t[(k + 1) % 3]), q(p)));
    (o.iter().all(|&x| x >= 0.0)) || (o.iter().all(|&x| x <= 0.0))
}

pub(crate) fn triangle_piece_crossings(t: &[DVec3; 3], a: DVec3, b: DVec3) -> RootCount {
    match segment_crosses_triangle(a, b, t) {
        Some(true) => RootCount::Exact(1),
        Some(false) => RootCount::Exact(0),
        None => RootCount::Unresolved,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The prepared triangle's sides are the exact orientation's (the
    /// float filter never decides a point the exact predicate puts on the
    /// other side or in the plane), and tests from shared sides give
    /// `segment_crosses_triangle`'s answers, on small integer coordinates
    /// where points in the plane and segments through edges and vertices
    /// are common.
    #[test]
    fn prepared_triangle_sides_and_crossings_are_exact() {
        let mut rng = crate::testing::Rng::new(7);
        let grid = |rng: &mut crate::testing::Rng| {
            DVec3::new(
                (rng.f64() * 5.0).floor(),
                (rng.f64() * 5.0).floor(),
                (rng.f64() * 5.0).floor(),
            )
        };
        let (mut zero, mut crossed, mut axis_crossed) = (0, 0, 0);
        for i in 0..20_000 {
            let t = [grid(&mut rng), grid(&mut rng), grid(&mut rng)];
            let n = (t[1] - t[0]).cross(t[2] - t[0]);
            if n == DVec3::ZERO {
                continue;
            }
            let tri = CrossingTriangle::new(&t);
            let (a, b) = if i % 2 == 0 {
                (grid(&mut rng), grid(&mut rng))
            } else {
                // Slightly off the grid: the float filter decides these.
                let jit = DVec3::new(1e-3, -2e-3, 3e-3);
                (grid(&mut rng) + jit * rng.f64(), grid(&mut rng) - jit)
            };
            for p in [a, b] {
                // Exact in floating point on the grid; off it, robust's.
                let exact = if i % 2 == 0 {
                    (p - t[0]).dot(n)
                } else {
                    -orient(t[0], t[1], t[2], p)
                };
                assert_eq!(
                    tri.side(p),
                    exact.signum() * f64::from(u8::from(exact != 0.0))
                );
                zero += usize::from(exact == 0.0);
            }
            let got = tri.crosses_with_sides(a, b, tri.side(a), tri.side(b));
            assert_eq!(got, segment_crosses_triangle(a, b, &t), "{t:?} {a} {b}");
            crossed += usize::from(got == Some(true));
            // The same along an axis, from the 2D orientations: the 3D
            // orientation's sign is recovered exactly.
            let axis = i % 3;
            let mut e = a;
            e[axis] = if i % 4 < 2 {
                b[axis]
            } else {
                2.0 * a[axis] - b[axis]
            };
            if e != a {
                for k in 0..3 {
                    let (vi, vj) = (t[k], t[(k + 1) % 3]);
                    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                    let q = |p: DVec3| robust::Coord { x: p[u], y: p[v] };
                    let o2 = robust::orient2d(q(a), q(vi), q(vj));
                    let o3 = orient(a, e, vi, vj);
                    assert_eq!(
                        o3.signum() * f64::from(u8::from(o3 != 0.0)),
                        -(e[axis] - a[axis]).signum()
                            * o2.signum()
                            * f64::from(u8::from(o2 != 0.0))
                    );
                }
                let got = tri.crosses_axis_with_sides(a, e, axis, tri.side(a), tri.side(e));
                assert_eq!(got, segment_crosses_triangle(a, e, &t), "{t:?} {a} {e}");
                axis_crossed += usize::from(got == Some(true));
            }
        }
        assert!(
            zero > 1000 && crossed > 1000 && axis_crossed > 200,
            "{zero} {crossed} {axis_crossed}"
        );
    }
}
