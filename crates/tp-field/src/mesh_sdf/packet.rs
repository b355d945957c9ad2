//! Packet queries for grids: eight neighbouring points (a 2 x 2 x 2 block
//! of samples) descend the hierarchy together.
//!
//! Each node's two child boxes (one cache line) are tested against all
//! eight points at once in `f32` lanes ([`lanes::Lane8`](super::lanes::Lane8): 256-bit AVX registers where the CPU has them), and the descent
//! carries a mask of the points whose current best distance the box may
//! still beat, so every point opens the nodes its own query would (up to
//! the `f32` margin) while the traversal, the stack and the loads are
//! shared. In a leaf each triangle is tested against the lanes by its box,
//! then by a vectorized `f32` lower bound on the point-triangle distance
//! (plane, then edges); only lanes that pass get the exact `f64`
//! closest-point test. The result is the same closest point, with the same
//! tie rule, as [`MeshSdf::closest`] gives each point alone.
//!
//! Pruning is conservative: the `f32` boxes are rounded outwards and a lane
//! skips a box or a triangle only when its `f32` distance exceeds the
//! lane's best by a margin far above the `f32` rounding (see
//! [`Lanes::set_best`] and [`Lanes::near_triangle`]).

use glam::DVec3;
use wide::f32x8;

use super::lanes::Lane8;

use super::{closest_on_triangle, Feature, MeshSdf};
use crate::bvh::box32;

/// Points per packet.
pub(super) const LANES: usize = 8;

/// A closest point: squared distance, triangle slot, point, feature.
pub(super) type Hit = (f64, usize, DVec3, Feature);

/// Coordinates below this magnitude keep the `f32` lanes' squared
/// distances finite (`(2 * 1e18)^2 * 3` is far below `f32::MAX`, 3.4e38);
/// at or above it the packets fall back to one `f64` query per point.
pub(super) const F32_LANES_LIMIT: f64 = 1e18;

/// A triangle in `f32` for a vectorized lower bound on the distance to it:
/// corner 0, edges `e_k = v_{k+1} - v_k`, their inverse squared lengths,
/// the in-plane inward edge normals `m_k = n x e_k` and the unit normal.
/// A triangle too thin for a reliable normal has `m` and `n` zero, which
/// makes the bound zero (no pruning).
#[derive(Clone, Copy, Debug)]
pub(super) struct TriF32 {
    v0: [f32; 3],
    e: [[f32; 3]; 3],
    inv: [f32; 3],
    m: [[f32; 3]; 3],
    n: [f32; 3],
}

impl TriF32 {
    pub(super) fn new([a, b, c]: [DVec3; 3]) -> Self {
        let f = |v: DVec3| [v.x as f32, v.y as f32, v.z as f32];
        let e = [b - a, c - b, a - c];
        let n = (b - a).cross(c - a);
        let len = n.length();
        let reliable = len > 1e-6 * (b - a).length() * (c - a).length();
        let (m, nh) = if reliable {
            (e.map(|e| f(n.cross(e))), f(n / len))
        } else {
            ([[0.0; 3]; 3], [0.0; 3])
        };
        TriF32 {
            v0: f(a),
            e: e.map(f),
            inv: e.map(|e| (1.0 / e.length_squared()) as f32),
            m,
            n: nh,
        }
    }
}

/// An inner node for packet queries: both children's boxes in one cache
/// line. `child[k]` is a node index, or for a leaf child (`count[k] > 0`)
/// its first triangle slot.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(64))]
pub(super) struct Node32 {
    boxes: [[f32; 6]; 2],
    child: [u32; 2],
    count: [u32; 2],
}

impl MeshSdf {
    /// The packet layout of the hierarchy (one entry per node; leaves'
    /// entries unused).
    pub(super) fn packet_nodes(&self) -> Vec<Node32> {
        use rayon::prelude::*;
        self.nodes
            .par_iter()
            .map(|n| {
                if n.count > 0 {
                    return Node32::default();
                }
                let side = |k: u32| {
                    let c = &self.nodes[k as usize];
                    let first = if c.count > 0 { c.a } else { k };
                    (box32(c.min, c.max), first, c.count)
                };
                let (l, r) = (side(n.a), side(n.b));
                Node32 {
                    boxes: [l.0, r.0],
                    child: [l.1, r.1],
                    count: [l.2, r.2],
                }
            })
            .collect()
    }
}

/// The packet's points in `f32` lanes and each lane's pruning bound.
struct Lanes<V> {
    x: V,
    y: V,
    z: V,
    /// A box is opened for a lane when its `f32` squared distance is at
    /// most this (negative for inactive lanes: never).
    b2: [f32; LANES],
    b2v: V,
    /// The same for the triangle test, with its larger slack.
    t2: [f32; LANES],
    t2v: V,
    /// Absolute slack of each lane's `f32` arithmetic.
    slack: [f64; LANES],
}

impl<V: Lane8> Lanes<V> {
    /// The mask of lanes for which box `b` may hold something closer than
    /// their best, and the lanes' squared distances to it.
    #[inline(always)]
    fn within(&self, b: &[f32; 6]) -> (u8, V) {
        let zero = V::splat(0.0);
        let dx = (V::splat(b[0]) - self.x)
            .max(self.x - V::splat(b[3]))
            .max(zero);
        let dy = (V::splat(b[1]) - self.y)
            .max(self.y - V::splat(b[4]))
            .max(zero);
        let dz = (V::splat(b[2]) - self.z)
            .max(self.z - V::splat(b[5]))
            .max(zero);
        let d = dx * dx + dy * dy + dz * dz;
        (d.le(self.b2v), d)
    }

    /// The lanes of `mask` whose `f32` distance to triangle `t` is within
    /// their triangle bound: the face's plane distance where the lane
    /// projects inside, else the nearest edge's, all in `f32`. Its error
    /// (rounded inputs, about twenty roundings, a misjudged inside test
    /// near an edge, where face and edge distances meet) stays below 2^-19
    /// of the magnitudes; the bound allows 2^-14.
    #[inline(always)]
    fn near_triangle(&self, t: &TriF32, mask: u8) -> u8 {
        let sp = |v: f32| V::splat(v);
        let (zero, one) = (V::splat(0.0), V::splat(1.0));
        let mut w = [
            self.x - sp(t.v0[0]),
            self.y - sp(t.v0[1]),
            self.z - sp(t.v0[2]),
        ];
        let plane = w[0] * sp(t.n[0]) + w[1] * sp(t.n[1]) + w[2] * sp(t.n[2]);
        // The plane's distance alone is a lower bound: most triangles stop
        // here.
        let plane2 = plane * plane;
        let plane_mask = plane2.le(self.t2v);
        if plane_mask & mask == 0 {
            return 0;
        }
        let mut inside = u8::MAX;
        let mut edge = sp(f32::INFINITY);
        for k in 0..3 {
            let [ex, ey, ez] = t.e[k].map(sp);
            let [mx, my, mz] = t.m[k].map(sp);
            inside &= zero.le(w[0] * mx + w[1] * my + w[2] * mz);
            let u = ((w[0] * ex + w[1] * ey + w[2] * ez) * sp(t.inv[k]))
                .max(zero)
                .min(one);
            let (rx, ry, rz) = (w[0] - u * ex, w[1] - u * ey, w[2] - u * ez);
            edge = edge.min(rx * rx + ry * ry + rz * rz);
            w = [w[0] - ex, w[1] - ey, w[2] - ez];
        }
        mask & ((inside & plane_mask) | (!inside & edge.le(self.t2v)))
    }

    /// Lane `i`'s best squared distance is now `e2`. The `f32` distance of
    /// a box that holds a point at distance `sqrt(e2)` is at most
    /// `sqrt(e2)` plus the lane's rounding slack (point rounded to `f32`,
    /// outward boxes, a few `f32` operations); the bound adds that slack
    /// and a relative margin of 1e-5 before rounding to `f32`.
    fn set_best(&mut self, i: usize, e2: f64) {
        let d = e2.sqrt();
        let r = (d + self.slack[i]) * (1.0 + 1e-5);
        self.b2[i] = (r * r) as f32;
        self.b2v = V::from_array(self.b2);
        let r = (d + 64.0 * self.slack[i]) * (1.0 + 1e-5);
        self.t2[i] = (r * r) as f32;
        self.t2v = V::from_array(self.t2);
    }
}

impl MeshSdf {
    /// The closest points of the surface to the active points of a packet
    /// (bit `i` of `active` for `p[i]`), each lane starting from its seed
    /// triangle slot if any. Active lanes always get a hit. Where the
    /// `f32` lanes could overflow (coordinates of the mesh or the points
    /// at or above [`F32_LANES_LIMIT`]), each point is queried alone in
    /// `f64`, with the same answer.
    pub(super) fn closest_packet(
        &self,
        p: &[DVec3; LANES],
        active: u8,
        seeds: &[Option<usize>; LANES],
        stack: &mut Vec<(u32, u32, u8)>,
    ) -> [Option<Hit>; LANES] {
        let big = |x: f64| x >= F32_LANES_LIMIT;
        if big(self.scale) || p.iter().any(|q| big(q.abs().max_element())) {
            return std::array::from_fn(|i| {
                (active >> i & 1 == 1)
                    .then(|| self.closest_seeded(p[i], f64::INFINITY, seeds[i]))
                    .flatten()
            });
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            #[allow(unsafe_code)]
            return unsafe { self.closest_packet_avx2(p, active, seeds, stack) };
        }
        self.closest_packet_in::<f32x8>(p, active, seeds, stack)
    }

    /// [`MeshSdf::closest_packet`] in 256-bit lanes.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn closest_packet_avx2(
        &self,
        p: &[DVec3; LANES],
        active: u8,
        seeds: &[Option<usize>; LANES],
        stack: &mut Vec<(u32, u32, u8)>,
    ) -> [Option<Hit>; LANES] {
        self.closest_packet_in::<super::lanes::Avx>(p, active, seeds, stack)
    }

    #[inline(always)]
    fn closest_packet_in<V: Lane8>(
        &self,
        p: &[DVec3; LANES],
        active: u8,
        seeds: &[Option<usize>; LANES],
        stack: &mut Vec<(u32, u32, u8)>,
    ) -> [Option<Hit>; LANES] {
        let mut best: [Option<Hit>; LANES] = [None; LANES];
        let mut lanes = Lanes::<V> {
            x: V::from_array(p.map(|q| q.x as f32)),
            y: V::from_array(p.map(|q| q.y as f32)),
            z: V::from_array(p.map(|q| q.z as f32)),
            b2: [-1.0; LANES],
            b2v: V::splat(0.0),
            t2: [-1.0; LANES],
            t2v: V::splat(0.0),
            slack: [0.0; LANES],
        };
        for i in 0..LANES {
            if active & (1 << i) == 0 {
                continue;
            }
            // f32 has 24 bits; 2^-20 of the magnitudes involved covers the
            // point's rounding, the boxes' and the arithmetic's.
            lanes.slack[i] = (p[i].abs().max_element() + self.scale) * f64::from(2f32.powi(-20));
            lanes.b2[i] = f32::INFINITY;
            lanes.t2[i] = f32::INFINITY;
            if let Some(s) = seeds[i] {
                let [a, b, c] = self.tris[s];
                let (q, f) = closest_on_triangle(p[i], a, b, c);
                let e2 = p[i].distance_squared(q);
                best[i] = Some((e2, s, q, f));
                lanes.set_best(i, e2);
            }
        }
        lanes.b2v = V::from_array(lanes.b2);
        lanes.t2v = V::from_array(lanes.t2);
        stack.clear();
        let (m, _) = lanes.within(&self.boxes32[0]);
        if m != 0 {
            let root = &self.nodes[0];
            if root.count > 0 {
                stack.push((root.a, root.count, m));
            } else {
                stack.push((0, 0, m));
            }
        }
        while let Some((n, count, m)) = stack.pop() {
            if count > 0 {
                for s in n as usize..(n + count) as usize {
                    let (mm, _) = lanes.within(&self.tri_boxes32[s]);
                    let mut mm = mm & m;
                    if mm != 0 {
                        mm = lanes.near_triangle(&self.tris32[s], mm);
                    }
                    while mm != 0 {
                        let i = mm.trailing_zeros() as usize;
                        mm &= mm - 1;
                        let [a, b, c] = self.tris[s];
                        let (q, f) = closest_on_triangle(p[i], a, b, c);
                        let e2 = p[i].distance_squared(q);
                        let better = match best[i] {
                            None => true,
                            Some((b2, bs, _, _)) => {
                                e2 < b2 || (e2 == b2 && self.ids[s] < self.ids[bs])
                            }
                        };
                        if better {
                            best[i] = Some((e2, s, q, f));
                            lanes.set_best(i, e2);
                        }
                    }
                }
            } else {
                let node = &self.nodes32[n as usize];
                let (ml, dl) = lanes.within(&node.boxes[0]);
                let (mr, dr) = lanes.within(&node.boxes[1]);
                let (ml, mr) = (ml & m, mr & m);
                let l = (node.child[0], node.count[0], ml);
                let r = (node.child[1], node.count[1], mr);
                // Nearer on average first.
                let (near, far) = if (dl - dr).sum() <= 0.0 {
                    (l, r)
                } else {
                    (r, l)
                };
                if far.2 != 0 {
                    stack.push(far);
                }
                if near.2 != 0 {
                    stack.push(near);
                }
            }
        }
        best
    }
}

/// What a grid sample passes on to the next packet's lane.
#[derive(Clone, Copy)]
struct Prev {
    p: DVec3,
    v: f64,
    /// The winding number, when it is an integer (closed meshes) and known.
    w: Option<i32>,
    seed: usize,
}

impl MeshSdf {
    /// Samples the signed distance on a regular grid, `x` fastest
    /// (`index = x + nx * (y + ny * z)`), in parallel over pairs of `z`
    /// slices with rayon, in packets of 2 x 2 x 2 samples that share one
    /// descent of the hierarchy (see `mesh_sdf/packet.rs`); each sample is
    /// identical to [`crate::ScalarField::value`] at its point, for any thread
    /// count. It runs in `exec`'s pool and reports its progress there; when
    /// `exec`'s token is cancelled the result is `None`.
    pub fn sample_grid(
        &self,
        origin: DVec3,
        spacing: f64,
        dims: [usize; 3],
        exec: &crate::exec::Exec,
    ) -> Option<Vec<f64>> {
        use rayon::prelude::*;
        let [nx, ny, nz] = dims;
        let mut out = vec![0.0; nx * ny * nz];
        if out.is_empty() {
            return Some(out);
        }
        let done = std::sync::atomic::AtomicUsize::new(0);
        let slabs = nz.div_ceil(2);
        exec.install(|| {
            out.par_chunks_mut(2 * nx * ny)
                .enumerate()
                .for_each(|(k, slab)| {
                    if exec.is_cancelled() {
                        return;
                    }
                    self.sample_slab(origin, spacing, [nx, ny], 2 * k, slab);
                    let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                    exec.progress(d as f32 / slabs as f32);
                });
        });
        (!exec.is_cancelled()).then_some(out)
    }

    /// Samples the z-slices `z0..z0 + nzs` (`nzs` 1 or 2) of the grid into
    /// `out` (`x` fastest), in 2 x 2 x 2 packets along `x` rows; each lane
    /// is seeded by the same lane of the previous packet (of the previous
    /// row at a row's start).
    fn sample_slab(
        &self,
        origin: DVec3,
        spacing: f64,
        [nx, ny]: [usize; 2],
        z0: usize,
        out: &mut [f64],
    ) {
        let nzs = out.len() / (nx * ny);
        let mut stack = Vec::with_capacity(64);
        let mut row_start: [Option<Prev>; LANES] = [None; LANES];
        for y0 in (0..ny).step_by(2) {
            let mut prev = row_start;
            for x0 in (0..nx).step_by(2) {
                let mut p = [DVec3::ZERO; LANES];
                let mut idx = [0usize; LANES];
                let mut active = 0u8;
                for i in 0..LANES {
                    let (x, y, z) = (x0 + (i & 1), y0 + ((i >> 1) & 1), i >> 2);
                    if x < nx && y < ny && z < nzs {
                        active |= 1 << i;
                        idx[i] = x + nx * (y + ny * z);
                    }
                    p[i] = origin + spacing * DVec3::new(x as f64, y as f64, (z0 + z) as f64);
                }
                let seeds = prev.map(|q| q.map(|q| q.seed));
                let hits = self.closest_packet(&p, active, &seeds, &mut stack);
                let mut cur: [Option<Prev>; LANES] = [None; LANES];
                for i in 0..LANES {
                    let Some((e2, s, q, f)) = hits[i] else {
                        continue;
                    };
                    // Earlier samples near this one: the lane's previous
                    // one, and the packet's lanes done so far.
                    let mut near = [None; LANES];
                    near[0] = prev[i];
                    near[1..=i].copy_from_slice(&cur[..i]);
                    let (v, w) = self.grid_value(p[i], e2.sqrt(), (s, q, f), &near[..=i]);
                    out[idx[i]] = v;
                    cur[i] = Some(Prev {
                        p: p[i],
                        v,
                        w,
                        seed: s,
                    });
                }
                if x0 == 0 {
                    row_start = cur;
                }
                prev = cur;
            }
        }
    }

    /// The signed value of a grid sample at distance `d` with closest
    /// feature `hit`, given samples evaluated before it nearby. The
    /// pseudonormal sign is the feature's, as for a point alone. The
    /// winding-number sign carries over from an earlier sample when no
    /// surface lies between them; when the triangles form a cycle the
    /// winding number is an integer that changes only by the signed
    /// crossings of the segment from the nearest earlier sample, counted
    /// exactly; otherwise (and when a crossing is degenerate) it is
    /// evaluated at the point.
    fn grid_value(
        &self,
        p: DVec3,
        d: f64,
        (s, q, f): (usize, DVec3, Feature),
        near: &[Option<Prev>],
    ) -> (f64, Option<i32>) {
        if d == 0.0 {
            return (0.0, None);
        }
        if self.method == super::SignMethod::Pseudonormal {
            return (self.sign_at(p, s, q, f) * d, None);
        }
        let mut from: Option<(f64, Prev)> = None;
        for pr in near.iter().flatten() {
            let step = p.distance(pr.p);
            if step < pr.v.abs() * (1.0 - 1e-12) {
                return (pr.v.signum() * d, pr.w);
            }
            if pr.w.is_some() && from.is_none_or(|(st, _)| step < st) {
                from = Some((step, *pr));
            }
        }
        if let (true, Some((_, pr))) = (self.closed, from) {
            if let (Some(w0), Some(dw)) = (pr.w, self.signed_crossings(pr.p, p)) {
                let w = w0 + dw;
                return (if w > 0 { -d } else { d }, Some(w));
            }
        }
        let w = self.winding_number(p);
        let wi = self.closed.then(|| w.round() as i32);
        (if w > 0.5 { -d } else { d }, wi)
    }
}

impl MeshSdf {
    /// Signed distances at a sequence of points, eight consecutive points
    /// to a packet, each lane seeded by the same lane of the previous
    /// packet; signs as in [`MeshSdf::values_coherent`] (the winding-number
    /// sign carried from the previous point when no surface can lie
    /// between them). Identical to evaluating each point alone; fast when
    /// runs of eight consecutive points are near each other (points in
    /// Morton order).
    pub fn values_packets(&self, points: &[DVec3], out: &mut [f64]) {
        let mut stack = Vec::with_capacity(64);
        let mut seeds: [Option<usize>; LANES] = [None; LANES];
        let mut last: Option<(DVec3, f64)> = None;
        for (ps, os) in points.chunks(LANES).zip(out.chunks_mut(LANES)) {
            let mut p = [ps[0]; LANES];
            p[..ps.len()].copy_from_slice(ps);
            let active = ((1u32 << ps.len()) - 1) as u8;
            let hits = self.closest_packet(&p, active, &seeds, &mut stack);
            for (i, o) in os.iter_mut().enumerate() {
                let (e2, s, q, f) = hits[i].expect("active lanes get a hit");
                seeds[i] = Some(s);
                let d = e2.sqrt();
                let v = if d == 0.0 {
                    0.0
                } else if self.method == super::SignMethod::Pseudonormal {
                    self.sign_at(p[i], s, q, f) * d
                } else {
                    match last {
                        Some((lp, lv)) if p[i].distance(lp) < lv.abs() * (1.0 - 1e-12) => {
                            lv.signum() * d
                        }
                        _ => self.sign_at(p[i], s, q, f) * d,
                    }
                };
                *o = v;
                last = Some((p[i], v));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both lane representations find, for every lane, the closest point
    /// a point query finds alone (same triangle, same squared distance),
    /// from any seeds; on this machine the dispatched one is usually AVX,
    /// so the portable one is checked here explicitly.
    #[test]
    fn both_lane_types_match_point_queries() {
        let mesh = crate::shapes::torus(1.0, 0.3, 48, 24);
        let sdf = MeshSdf::new(&mesh).unwrap();
        let mut rng = crate::testing::Rng::new(7);
        let mut stack = Vec::new();
        for round in 0..300 {
            let centre = rng.point_in(&crate::Aabb::new(DVec3::splat(-1.6), DVec3::splat(1.6)));
            let step = [1e-3, 0.05, 0.4][round % 3];
            let p: [DVec3; LANES] = std::array::from_fn(|_| {
                centre + step * rng.point_in(&crate::Aabb::new(DVec3::splat(-1.0), DVec3::ONE))
            });
            let active = (round * 37 % 255 + 1) as u8;
            let seeds: [Option<usize>; LANES] = std::array::from_fn(|i| {
                (round % 2 == 0).then_some((round * 13 + i * 101) % sdf.tris.len())
            });
            let portable = sdf.closest_packet_in::<f32x8>(&p, active, &seeds, &mut stack);
            let dispatched = sdf.closest_packet(&p, active, &seeds, &mut stack);
            for i in 0..LANES {
                if active & (1 << i) == 0 {
                    assert!(portable[i].is_none() && dispatched[i].is_none());
                    continue;
                }
                let alone = sdf.closest(p[i]);
                for hit in [portable[i], dispatched[i]] {
                    let (e2, s, _, _) = hit.expect("active lanes get a hit");
                    assert_eq!(sdf.ids[s], alone.triangle, "round {round} lane {i}");
                    assert_eq!(
                        e2,
                        p[i].distance_squared(alone.point),
                        "round {round} lane {i}"
                    );
                }
            }
        }
    }
}
