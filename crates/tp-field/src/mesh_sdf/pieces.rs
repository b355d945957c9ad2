//! The triangles meeting a box, as the pieces of the surface there: for
//! one box, for the eight octants of a box from one traversal, and the
//! conservative triangle-box test.

use glam::DVec3;

use super::MeshSdf;
use crate::field::{Piece, PieceSurface};
use crate::Aabb;

impl MeshSdf {
    /// The triangle in slot `s` as a piece.
    pub(super) fn piece(&self, s: usize) -> Piece {
        Piece {
            surface: PieceSurface::Triangle(self.tris[s]),
            to_local: glam::DAffine3::IDENTITY,
            flipped: false,
        }
    }

    /// The slots of the triangles that may meet some octant (input order),
    /// each with the octants it may meet (bit `i`: `octants[i]`), with the
    /// test of `slots_in`: one traversal for the parent, whose triangles
    /// are sorted among the octants. Every triangle that meets an octant
    /// meets the parent (the tests never miss one), so each octant gets all
    /// that `pieces` would give it.
    pub(super) fn octant_slots(&self, parent: &Aabb, octants: &[Aabb; 8]) -> (Vec<usize>, Vec<u8>) {
        let mut slots = self.slots_in(parent);
        let boxes = octants.map(|b| b.padded(self.margin));
        // Octants that split the parent at one point (cube numbering: bit
        // `a` of `c` set for the upper half along axis `a`) are told apart
        // by each triangle's box against the two halves along each axis:
        // exactly the box tests of the octants. A triangle that meets the
        // parent and whose box meets one octant only meets that one (the
        // padded octants cover the padded parent), without the exact test.
        let (low, high) = (octants[0], octants[7]);
        let split = low.min == parent.min
            && high.max == parent.max
            && low.max == high.min
            && octants.iter().enumerate().all(|(c, o)| {
                (0..3).all(|a| {
                    let half = if c >> a & 1 == 1 { &high } else { &low };
                    o.min[a] == half.min[a] && o.max[a] == half.max[a]
                })
            });
        const LOWER: [u8; 3] = [0x55, 0x33, 0x0f];
        let (lp, hp) = (low.padded(self.margin), high.padded(self.margin));
        let mut masks = Vec::with_capacity(slots.len());
        for &s in &slots {
            let mut mask = 0u8;
            if split {
                let [lo, hi] = self.tri_boxes[s];
                let mut boxed = 0xffu8;
                for a in 0..3 {
                    if !(lo[a] <= lp.max[a] && hi[a] >= lp.min[a]) {
                        boxed &= !LOWER[a];
                    }
                    if !(lo[a] <= hp.max[a] && hi[a] >= hp.min[a]) {
                        boxed &= LOWER[a];
                    }
                }
                if boxed.count_ones() == 1 {
                    mask = boxed;
                } else {
                    for (c, bb) in boxes.iter().enumerate() {
                        if boxed >> c & 1 == 1 && self.slot_meets_exactly(s, bb) {
                            mask |= 1 << c;
                        }
                    }
                }
            } else {
                for (c, bb) in boxes.iter().enumerate() {
                    if self.slot_meets(s, bb) {
                        mask |= 1 << c;
                    }
                }
            }
            masks.push(mask);
        }
        let mut k = 0;
        slots.retain(|_| {
            k += 1;
            masks[k - 1] != 0
        });
        masks.retain(|&m| m != 0);
        (slots, masks)
    }

    /// Slots of the triangles that may meet the box `b`, in input order.
    pub(super) fn slots_in(&self, b: &Aabb) -> Vec<usize> {
        let bb = b.padded(self.margin);
        let mut out = Vec::new();
        self.visit_leaves(&bb, |s| {
            if self.slot_meets(s, &bb) {
                out.push(s);
            }
            true
        });
        out.sort_unstable_by_key(|&s| self.ids[s]);
        out
    }

    /// Whether the triangle in slot `s` meets the (padded) box `bb`: its
    /// box first, then the exact overlap test.
    pub(super) fn slot_meets(&self, s: usize, bb: &Aabb) -> bool {
        let [lo, hi] = self.tri_boxes[s];
        if !(lo.cmple(bb.max).all() && hi.cmpge(bb.min).all()) {
            return false;
        }
        self.slot_meets_exactly(s, bb)
    }

    /// [`MeshSdf::slot_meets`] after its box test.
    pub(super) fn slot_meets_exactly(&self, s: usize, bb: &Aabb) -> bool {
        // A vertex in the box settles it (the exact test, which never
        // misses an overlap, would say so too, at a higher cost).
        let t = &self.tris[s];
        t.iter()
            .any(|&p| p.cmpge(bb.min).all() && p.cmple(bb.max).all())
            || triangle_box_overlap(t, bb)
    }

    /// Triangles (input ids, ascending) whose closed triangle may meet the
    /// box `b`.
    #[must_use]
    pub fn triangles_in(&self, b: &Aabb) -> Vec<u32> {
        self.slots_in(b).into_iter().map(|s| self.ids[s]).collect()
    }
}

/// Conservative triangle-box overlap by separating axes (may report an
/// overlap for a triangle that only nearly touches the box, never misses
/// one beyond rounding of the padded box).
#[must_use]
pub fn triangle_box_overlap(t: &[DVec3; 3], b: &Aabb) -> bool {
    let c = b.center();
    let h = 0.5 * b.size();
    let v = t.map(|p| p - c);
    let e = [v[1] - v[0], v[2] - v[1], v[0] - v[2]];
    // Box face normals.
    for a in 0..3 {
        let (lo, hi) = (
            v[0][a].min(v[1][a]).min(v[2][a]),
            v[0][a].max(v[1][a]).max(v[2][a]),
        );
        if lo > h[a] || hi < -h[a] {
            return false;
        }
    }
    // Triangle normal.
    let n = e[0].cross(e[1]);
    let r = h.dot(n.abs());
    let s = n.dot(v[0]);
    if s.abs() > r * (1.0 + 1e-12) + 1e-300 {
        return false;
    }
    // Edge cross products.
    for ei in e {
        for a in 0..3 {
            let mut u = DVec3::ZERO;
            u[a] = 1.0;
            let axis = u.cross(ei);
            let p = v.map(|x| axis.dot(x));
            let (lo, hi) = (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]));
            let r = h.dot(axis.abs());
            let slack = 1e-12 * (r + lo.abs().max(hi.abs()));
            if lo > r + slack || hi < -r - slack {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Surface;

    /// Each octant's list from one query for the parent holds every
    /// triangle that a query for the octant alone returns, in input order,
    /// both for octants that split the parent at a point (told apart by
    /// the triangles' boxes) and for others (each tested).
    #[test]
    fn octant_lists_hold_the_octants_own_pieces() {
        let mesh = crate::shapes::torus(1.0, 0.3, 96, 48);
        let sdf = MeshSdf::new(&mesh).unwrap();
        let mut rng = crate::testing::Rng::new(11);
        let ids = |list: &[Piece]| -> Vec<[DVec3; 3]> {
            list.iter()
                .map(|p| match p.surface {
                    PieceSurface::Triangle(t) => t,
                    _ => unreachable!(),
                })
                .collect()
        };
        let (mut split, mut checked) = (0, 0);
        for k in 0..400 {
            let c = DVec3::new(
                rng.range(-1.3, 1.3),
                rng.range(-1.3, 1.3),
                rng.range(-0.4, 0.4),
            );
            let h = rng.range(0.005, 0.3);
            let parent = Aabb::new(c - DVec3::splat(h), c + DVec3::splat(h));
            // Every other parent is split off centre, or into overlapping
            // boxes that do not split it.
            let mid = if k % 2 == 0 {
                c
            } else {
                c + DVec3::new(rng.range(-h, h), rng.range(-h, h), rng.range(-h, h))
            };
            let octants: [Aabb; 8] = std::array::from_fn(|i| {
                let corner = parent.corners()[i];
                if k % 4 == 3 {
                    Aabb::new(mid.lerp(corner, -0.1).clamp(parent.min, parent.max), corner)
                } else {
                    Aabb::new(mid, corner)
                }
            });
            split += usize::from(k % 4 != 3);
            let mut lists: [Vec<Piece>; 8] = Default::default();
            assert_eq!(
                sdf.pieces_of_octants(&parent, &octants, &mut lists),
                [true; 8]
            );
            for (o, list) in octants.iter().zip(&lists) {
                let mut own = Vec::new();
                assert!(sdf.pieces(o, &mut own));
                let (got, want) = (ids(list), ids(&own));
                // `want` in order within `got` (a superset is allowed).
                let mut it = got.iter();
                assert!(want.iter().all(|t| it.any(|g| g == t)), "box {k}");
                checked += want.len();
            }
        }
        assert!(
            split > 200 && checked > 2000,
            "{split} split, {checked} checked"
        );
    }
}
