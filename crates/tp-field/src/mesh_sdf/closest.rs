//! Closest-point queries: exact point-triangle distance, nearest-first
//! descent of the hierarchy with pruning, seeded and coherent queries.

use glam::DVec3;

use super::{Closest, Feature, MeshSdf};

/// Closest point on triangle `abc` to `p` (Ericson, *Real-Time Collision
/// Detection*, 5.1.5), with the feature it lies on.
#[must_use]
#[inline(always)]
pub fn closest_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> (DVec3, Feature) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, Feature::Vertex(0));
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, Feature::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + v * ab, Feature::Edge(0));
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, Feature::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + w * ac, Feature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + w * (c - b), Feature::Edge(1));
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (a + ab * v + ac * w, Feature::Face)
}

fn box_dist2(p: DVec3, min: DVec3, max: DVec3) -> f64 {
    let d = (min - p).max(p - max).max(DVec3::ZERO);
    d.length_squared()
}

impl MeshSdf {
    /// The closest point of the surface, searching only closer than
    /// `sqrt(bound2)` (pass `f64::INFINITY` for no bound); `None` if nothing
    /// is that close.
    pub(super) fn closest_within(
        &self,
        p: DVec3,
        bound2: f64,
    ) -> Option<(f64, usize, DVec3, Feature)> {
        self.closest_seeded(p, bound2, None)
    }

    /// [`Self::closest_within`] starting from a candidate triangle slot
    /// (the previous query's closest, for coherent queries): its distance
    /// is an upper bound that prunes most of the hierarchy at once.
    pub(super) fn closest_seeded(
        &self,
        p: DVec3,
        mut bound2: f64,
        seed: Option<usize>,
    ) -> Option<(f64, usize, DVec3, Feature)> {
        let mut best: Option<(f64, usize, DVec3, Feature)> = None;
        if let Some(s) = seed {
            let [a, b, c] = self.tris[s];
            let (q, f) = closest_on_triangle(p, a, b, c);
            let e2 = p.distance_squared(q);
            if e2 <= bound2 {
                bound2 = e2;
                best = Some((e2, s, q, f));
            }
        }
        let mut stack: [(f64, u32); 64] = [(0.0, 0); 64];
        let mut top = 1;
        stack[0] = (box_dist2(p, self.nodes[0].min, self.nodes[0].max), 0);
        while top > 0 {
            top -= 1;
            let (d2, n) = stack[top];
            if d2 > bound2 {
                continue;
            }
            let node = &self.nodes[n as usize];
            if node.count > 0 {
                for s in node.a as usize..(node.a + node.count) as usize {
                    // The triangle's own box: a cheap lower bound.
                    let [lo, hi] = self.tri_boxes[s];
                    if box_dist2(p, lo, hi) > bound2 {
                        continue;
                    }
                    let [a, b, c] = self.tris[s];
                    let (q, f) = closest_on_triangle(p, a, b, c);
                    let e2 = p.distance_squared(q);
                    if e2 < bound2 || (e2 == bound2 && best.is_none()) {
                        bound2 = e2;
                        best = Some((e2, s, q, f));
                    } else if e2 == bound2 {
                        // Ties go to the lower input triangle id: determinism.
                        if let Some(bb) = best {
                            if self.ids[s] < self.ids[bb.1] {
                                best = Some((e2, s, q, f));
                            }
                        }
                    }
                }
            } else {
                let (l, r) = (&self.nodes[node.a as usize], &self.nodes[node.b as usize]);
                let dl = box_dist2(p, l.min, l.max);
                let dr = box_dist2(p, r.min, r.max);
                if top + 2 > stack.len() {
                    // Deeper than any balanced tree over 2^32 triangles;
                    // fall back to a slower but unbounded search.
                    return self.closest_within_slow(p, bound2, best);
                }
                if dl <= dr {
                    stack[top] = (dr, node.b);
                    stack[top + 1] = (dl, node.a);
                } else {
                    stack[top] = (dl, node.a);
                    stack[top + 1] = (dr, node.b);
                }
                top += 2;
            }
        }
        best
    }

    fn closest_within_slow(
        &self,
        p: DVec3,
        mut bound2: f64,
        mut best: Option<(f64, usize, DVec3, Feature)>,
    ) -> Option<(f64, usize, DVec3, Feature)> {
        for (s, &[a, b, c]) in self.tris.iter().enumerate() {
            let (q, f) = closest_on_triangle(p, a, b, c);
            let e2 = p.distance_squared(q);
            if e2 < bound2 || (e2 == bound2 && best.is_none_or(|bb| self.ids[s] < self.ids[bb.1])) {
                bound2 = e2;
                best = Some((e2, s, q, f));
            }
        }
        best
    }

    /// The closest point of the surface to `p`.
    #[must_use]
    pub fn closest(&self, p: DVec3) -> Closest {
        let (d2, s, q, f) = self
            .closest_within(p, f64::INFINITY)
            .expect("non-empty mesh");
        Closest {
            point: q,
            distance: d2.sqrt(),
            triangle: self.ids[s],
            feature: f,
        }
    }

    /// Unsigned distance to the surface.
    #[must_use]
    pub fn unsigned_distance(&self, p: DVec3) -> f64 {
        self.closest(p).distance
    }

    /// Signed distance at `p` with a known upper bound `hint` on the
    /// unsigned distance (`f64::INFINITY` for none), and the sign of a point
    /// `known` at distance `< |known_value|` of `p` if one is at hand.
    pub(super) fn signed_with(
        &self,
        p: DVec3,
        hint: f64,
        known: Option<f64>,
        seed: &mut Option<usize>,
    ) -> f64 {
        let bound = if hint.is_finite() {
            (hint * (1.0 + 1e-12)).powi(2)
        } else {
            f64::INFINITY
        };
        let (d2, s, q, f) = match self.closest_seeded(p, bound, *seed) {
            Some(x) => x,
            None => self
                .closest_within(p, f64::INFINITY)
                .expect("non-empty mesh"),
        };
        *seed = Some(s);
        let d = d2.sqrt();
        if d == 0.0 {
            return 0.0;
        }
        let sign = match known {
            Some(sign) => sign,
            None => self.sign_at(p, s, q, f),
        };
        sign * d
    }

    /// Signed distances at a sequence of points, exploiting coherence
    /// between consecutive ones: the previous distance bounds the next
    /// (1-Lipschitz), and the previous sign carries over when no surface can
    /// lie between them. Identical to evaluating each point alone.
    pub fn values_coherent(&self, points: &[DVec3], out: &mut [f64]) {
        let mut prev: Option<(DVec3, f64)> = None;
        let mut seed = None;
        for (o, &p) in out.iter_mut().zip(points) {
            let v = match prev {
                Some((q, vq)) => {
                    let step = p.distance(q);
                    let known = (step < vq.abs() * (1.0 - 1e-12)).then(|| vq.signum());
                    self.signed_with(p, vq.abs() + step, known, &mut seed)
                }
                None => self.signed_with(p, f64::INFINITY, None, &mut seed),
            };
            *o = v;
            prev = Some((p, v));
        }
    }
}
