//! A bound on the distance from a triangle to the reference surface by
//! heights: where the reference is a height field over the triangle's
//! plane, every point of the triangle is no farther from the reference
//! than its gap, along the normal, to the reference triangle straight above
//! or below it. The gap to one reference triangle is affine over the
//! overlap of their shadows, so its largest value over the overlap is at
//! most the smaller of its largest values at the reference triangle's
//! corners and at the triangle's corners: no clipping, and exact
//! evaluations only.
//!
//! Coverage is proven, not assumed: the reference triangles are walked
//! from a seed across every edge whose shadow meets the triangle's, all
//! must face the triangle's way (so their shadows keep their orientation),
//! and one must hold the triangle's centroid in its shadow. The walked
//! patch's boundary then casts its shadow outside the triangle's, so the
//! projection's degree over the triangle's shadow is constant, at least one
//! at the centroid: every point of the triangle has a reference triangle
//! above or below it in the patch.
//!
//! Where a Lipschitz bound needs pieces about the size of the slack, this
//! one is as tight as the surfaces are parallel, whatever the triangle's
//! size.

use tp_field::DVec3;

use super::envelope::Reference;

/// The smallest cosine between the triangle's normal and a walked
/// reference triangle's: steeper ones end the walk without a bound.
const MIN_COS: f64 = 0.1;

/// At most this many reference triangles per walk.
const MAX_WALK: usize = 1024;

/// How far the covered triangle is shrunk towards its centroid.
const SHRINK: f64 = 1e-6;

/// At most this many steps from the seed to the triangle under the
/// centroid.
const MAX_STEPS: usize = 64;

/// A proven upper bound on the distance from every point of `t` to the
/// reference surface, walking from reference triangle `seed` (any
/// triangle near `t`: the walk first steps to the one whose shadow holds
/// `t`'s centroid, and leaves it in `seed`); `None` when the walk cannot
/// prove its coverage (a steep or degenerate reference triangle, a
/// non-manifold edge, a walk too long, or `t` degenerate), or the bound
/// found exceeds `give_up`.
pub(super) fn height_bound(
    reference: &Reference<'_>,
    t: &[DVec3; 3],
    seed: &mut u32,
    give_up: f64,
    scratch: &mut Walk,
) -> Option<f64> {
    let cross = (t[1] - t[0]).cross(t[2] - t[0]);
    let area2 = cross.length();
    if area2.is_nan() || area2 <= 0.0 {
        return None;
    }
    let n = cross / area2;
    let e1 = (t[1] - t[0]).normalize();
    let e2 = n.cross(e1);
    let o = t[0];
    let flat = |p: DVec3| [(p - o).dot(e1), (p - o).dot(e2)];
    let centroid = flat((t[0] + t[1] + t[2]) / 3.0);
    // The walk covers the triangle shrunk towards its centroid by SHRINK,
    // so reference triangles that only touch its edges (the far side of a
    // crease the triangle ends on) stay out of it; every point of the
    // triangle is within SHRINK r of the shrunk one, which the bound adds.
    let r = t
        .iter()
        .map(|&x| x.distance((t[0] + t[1] + t[2]) / 3.0))
        .fold(0.0, f64::max);
    let k = t.map(|x| {
        let q = flat(x);
        [
            q[0] + SHRINK * (centroid[0] - q[0]),
            q[1] + SHRINK * (centroid[1] - q[1]),
        ]
    });
    // Shadows within this of the shrunk triangle's count as meeting it
    // (more walking, never less coverage).
    let tol = 1e-9 * (2.0 * r + o.abs().max_element());
    let mesh = reference.mesh;
    let shadow = |r: u32| mesh.triangle(r as usize).map(flat);
    *seed = locate(reference, *seed, centroid, tol, &shadow)?;
    scratch.start(*seed);
    let mut bound = 0.0f64;
    while let Some(r) = scratch.next() {
        if scratch.len() > MAX_WALK {
            return None;
        }
        let p = mesh.triangle(r as usize);
        let rc = (p[1] - p[0]).cross(p[2] - p[0]);
        let rl = rc.length();
        let c = rc.dot(n);
        if rl.is_nan() || rl <= 0.0 || c < MIN_COS * rl {
            return None;
        }
        let q = shadow(r);
        let heights = p.map(|x| (x - o).dot(n));
        bound = bound.max(overlap_max(&q, heights, &k, tol));
        if bound > give_up {
            return None;
        }
        let across = reference.across[r as usize];
        for s in 0..3 {
            if segment_meets_triangle([q[s], q[(s + 1) % 3]], &k, tol) {
                let next = across[s];
                if next == u32::MAX {
                    return None;
                }
                scratch.push(next);
            }
        }
    }
    // The candidates' rounding, and the band the shrinking left out.
    Some(bound + 4.0 * tol + SHRINK * r)
}

/// The reference triangle whose shadow holds `centroid` strictly, found by
/// stepping from `seed` across the edge the centroid lies beyond.
fn locate(
    reference: &Reference<'_>,
    seed: u32,
    centroid: [f64; 2],
    tol: f64,
    shadow: &impl Fn(u32) -> [[f64; 2]; 3],
) -> Option<u32> {
    let mut r = seed;
    for _ in 0..MAX_STEPS {
        let q = shadow(r);
        // The edge the centroid lies farthest beyond (a back-facing
        // triangle's shadow is clockwise: every edge looks beyond, and the
        // step still heads to the centroid's side).
        let mut beyond: Option<(usize, f64)> = None;
        for i in 0..3 {
            let (a, b) = (q[i], q[(i + 1) % 3]);
            let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
            let side = orient(a, b, centroid) - tol * len;
            if side <= 0.0 && beyond.is_none_or(|(_, s)| side < s) {
                beyond = Some((i, side));
            }
        }
        match beyond {
            None => return Some(r),
            Some((i, _)) => {
                r = reference.across[r as usize][i];
                if r == u32::MAX {
                    return None;
                }
            }
        }
    }
    None
}

/// The breadth-first walk's state: triangles seen (by epoch) and the queue.
#[derive(Default)]
pub(super) struct Walk {
    seen: Vec<u32>,
    epoch: u32,
    queue: Vec<u32>,
    head: usize,
}

impl Walk {
    fn start(&mut self, seed: u32) {
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.seen.fill(0);
            self.epoch = 1;
        }
        self.queue.clear();
        self.head = 0;
        self.push(seed);
    }

    fn push(&mut self, t: u32) {
        let i = t as usize;
        if i >= self.seen.len() {
            self.seen.resize(i + 1, 0);
        }
        if self.seen[i] != self.epoch {
            self.seen[i] = self.epoch;
            self.queue.push(t);
        }
    }

    fn next(&mut self) -> Option<u32> {
        let t = self.queue.get(self.head).copied();
        self.head += 1;
        t
    }

    fn len(&self) -> usize {
        self.queue.len()
    }
}

/// The largest gap over the overlap of a reference triangle's shadow `q`
/// (counter-clockwise; `heights` its corners' heights above the plane)
/// and the triangle `k`: the gap is affine over the shadow, so it is
/// largest at a corner of the overlap, which is a corner of one inside the
/// other or a crossing of their edges. Near-misses count (`tol`): extra
/// points of the shadow only raise the bound.
fn overlap_max(q: &[[f64; 2]; 3], heights: [f64; 3], k: &[[f64; 2]; 3], tol: f64) -> f64 {
    let mut best = 0.0f64;
    let inside = |tri: &[[f64; 2]; 3], p: [f64; 2]| {
        (0..3).all(|i| {
            let (a, b) = (tri[i], tri[(i + 1) % 3]);
            orient(a, b, p) >= -tol * length(a, b)
        })
    };
    for i in 0..3 {
        if inside(k, q[i]) {
            best = best.max(heights[i].abs());
        }
    }
    let area = orient(q[0], q[1], q[2]);
    for &c in k {
        if inside(q, c) {
            let h: f64 = (0..3)
                .map(|i| orient(q[(i + 1) % 3], q[(i + 2) % 3], c) / area * heights[i])
                .sum();
            best = best.max(h.abs());
        }
    }
    for i in 0..3 {
        let (qi, qj, hi, hj) = (q[i], q[(i + 1) % 3], heights[i], heights[(i + 1) % 3]);
        for j in 0..3 {
            let (a, b) = (k[j], k[(j + 1) % 3]);
            let band = tol * length(a, b);
            let (oi, oj) = (orient(a, b, qi), orient(a, b, qj));
            if oi.min(oj) > band || oi.max(oj) < -band {
                continue;
            }
            if (oi - oj).abs() <= 2.0 * band {
                // Along the edge's line: its ends bound every point of it.
                best = best.max(hi.abs()).max(hj.abs());
                continue;
            }
            let s = (oi / (oi - oj)).clamp(0.0, 1.0);
            let x = [qi[0] + s * (qj[0] - qi[0]), qi[1] + s * (qj[1] - qi[1])];
            let (ab, l2) = ([b[0] - a[0], b[1] - a[1]], length(a, b).powi(2));
            let u = ((x[0] - a[0]) * ab[0] + (x[1] - a[1]) * ab[1]) / l2;
            let slack = tol / length(a, b).max(f64::MIN_POSITIVE);
            if (-slack..=1.0 + slack).contains(&u) {
                best = best.max((hi + s * (hj - hi)).abs());
            }
        }
    }
    best
}

fn length(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
}

fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Whether segment `s` and triangle `k` come within `tol` of each other,
/// by separating axes (two convex sets in the plane are disjoint exactly
/// when some edge direction of one of them separates them): `true` unless
/// an axis separates them by more than `tol`.
fn segment_meets_triangle(s: [[f64; 2]; 2], k: &[[f64; 2]; 3], tol: f64) -> bool {
    let separates = |a: [f64; 2], b: [f64; 2]| {
        let axis = [a[1] - b[1], b[0] - a[0]];
        let len = (axis[0] * axis[0] + axis[1] * axis[1]).sqrt();
        if len == 0.0 {
            return false;
        }
        let proj = |p: [f64; 2]| (p[0] * axis[0] + p[1] * axis[1]) / len;
        let (s0, s1) = (proj(s[0]), proj(s[1]));
        let (lo_s, hi_s) = (s0.min(s1), s0.max(s1));
        let kp = k.map(proj);
        let lo_k = kp[0].min(kp[1]).min(kp[2]);
        let hi_k = kp[0].max(kp[1]).max(kp[2]);
        hi_s < lo_k - tol || hi_k < lo_s - tol
    };
    !(separates(s[0], s[1]) || (0..3).any(|i| separates(k[i], k[(i + 1) % 3])))
}

#[cfg(test)]
mod tests {
    use super::*;
    use tp_field::testing::{mesh_distance, Rng};
    use tp_field::{shapes, Mesh, MeshSdf};

    #[test]
    fn separating_axes_see_crossings_and_gaps() {
        let k = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        assert!(segment_meets_triangle([[-1.0, 0.2], [2.0, 0.2]], &k, 0.0));
        assert!(segment_meets_triangle([[0.1, 0.1], [0.2, 0.2]], &k, 0.0));
        assert!(!segment_meets_triangle([[0.6, 0.6], [2.0, 0.6]], &k, 0.0));
        assert!(!segment_meets_triangle(
            [[-1.0, -0.1], [2.0, -0.1]],
            &k,
            0.0
        ));
        assert!(segment_meets_triangle([[-1.0, -0.1], [2.0, -0.1]], &k, 0.2));
    }

    /// The largest distance to `mesh`, by brute force, over a barycentric
    /// grid of `t` and its corners.
    fn sampled_max(mesh: &Mesh, t: &[DVec3; 3]) -> f64 {
        let n = 16;
        let mut far = 0.0f64;
        for i in 0..=n {
            for j in 0..=n - i {
                let (a, b) = (i as f64 / n as f64, j as f64 / n as f64);
                let p = t[0] * (1.0 - a - b) + t[1] * a + t[2] * b;
                far = far.max(mesh_distance(mesh, p));
            }
        }
        far
    }

    /// Random triangles of up to `size` across near the surface of `mesh`
    /// (corners moved off it by up to `lift`): the bound, when there is
    /// one, is at least every sampled distance; returns how many had one
    /// and the largest ratio of bound to sampled distance.
    fn bound_triangles_near(mesh: &Mesh, size: f64, lift: f64, seed: u64) -> (usize, f64) {
        let sdf = MeshSdf::new(mesh).expect("a closed mesh");
        let reference = Reference::new(mesh, &sdf);
        let mut rng = Rng::new(seed);
        let mut walk = Walk::default();
        let (mut bounded, mut ratio) = (0, 0.0f64);
        for _ in 0..60 {
            let at = mesh.triangle(rng.range(0.0, mesh.triangle_count() as f64) as usize);
            let centre = (at[0] + at[1] + at[2]) / 3.0;
            let n = (at[1] - at[0]).cross(at[2] - at[0]).normalize();
            let e1 = n.any_orthonormal_vector();
            let e2 = n.cross(e1);
            let t: [DVec3; 3] = std::array::from_fn(|i| {
                let angle = rng.range(0.0, 0.6) + i as f64 * 2.1;
                let off =
                    centre + size * rng.range(0.4, 1.0) * (angle.cos() * e1 + angle.sin() * e2);
                let on = sdf.closest(off);
                let tri = mesh.triangle(on.triangle as usize);
                let normal = (tri[1] - tri[0]).cross(tri[2] - tri[0]).normalize();
                on.point + normal * rng.range(-lift, lift)
            });
            let mut seed = sdf.closest((t[0] + t[1] + t[2]) / 3.0).triangle;
            let Some(b) = height_bound(&reference, &t, &mut seed, f64::INFINITY, &mut walk) else {
                continue;
            };
            let far = sampled_max(mesh, &t);
            assert!(
                far <= b + 1e-12,
                "sampled {far} beyond the bound {b} for {t:?}"
            );
            bounded += 1;
            ratio = ratio.max(b / far.max(1e-300));
        }
        (bounded, ratio)
    }

    #[test]
    fn heights_bound_every_point_of_triangles_near_a_sphere_and_a_torus() {
        let sphere = shapes::uv_sphere(1.0, 40, 20);
        let torus = shapes::torus(1.0, 0.35, 48, 24);
        for (mesh, size, lift, seed) in [
            (&sphere, 0.3, 0.02, 1),
            (&sphere, 0.08, 0.002, 2),
            (&torus, 0.25, 0.01, 3),
            (&torus, 0.05, 0.001, 4),
        ] {
            let (bounded, ratio) = bound_triangles_near(mesh, size, lift, seed);
            // Useful, not only safe: most triangles get a bound, and none
            // far above the truth.
            assert!(bounded >= 40, "{bounded} of 60 bounded");
            assert!(ratio < 3.0, "a bound {ratio} times the sampled distance");
        }
    }

    #[test]
    fn a_triangle_hanging_over_an_edge_gets_no_bound_from_the_face_under_it() {
        // 0.01 above the unit box's top face and 0.3 past its edge: the
        // overhang is about 0.3 from the box, the face under the rest 0.01.
        let cube = shapes::cuboid(DVec3::ONE);
        let sdf = MeshSdf::new(&cube).expect("closed");
        let reference = Reference::new(&cube, &sdf);
        let t = [
            DVec3::new(0.0, -0.2, 0.51),
            DVec3::new(0.8, -0.2, 0.51),
            DVec3::new(0.0, 0.2, 0.51),
        ];
        let far = sampled_max(&cube, &t);
        assert!(far > 0.29);
        let bound = |t: &[DVec3; 3]| {
            let mut seed = sdf.closest(DVec3::new(0.1, 0.0, 0.5)).triangle;
            height_bound(
                &reference,
                t,
                &mut seed,
                f64::INFINITY,
                &mut Walk::default(),
            )
        };
        let b = bound(&t);
        assert!(b.is_none_or(|b| b >= far), "bound {b:?} below {far}");
        // Inside the face, the bound is the height.
        let t = t.map(|p| DVec3::new(p.x * 0.5, p.y, p.z));
        let b = bound(&t).expect("a triangle over a face has a bound");
        assert!((b - 0.01).abs() < 1e-6, "bound {b}");
    }
}
