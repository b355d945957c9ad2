//! Edge collapses that keep the certificate: the link condition (the
//! surface stays a manifold of the same genus), no flipped, duplicate or
//! sliver triangles, no self-intersection (exact test against the triangles
//! near each new one), and the two-sided `delta` envelope of the reference
//! surface (`envelope.rs`). Collapses go cheapest first by Garland and
//! Heckbert's error; the order is a fixed function of the input, so the
//! output does not depend on timing or threads.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::sync::Mutex;

use tp_field::exec::Exec;
use tp_field::tp_mesh::selfx::triangles_intersect;
use tp_field::{DVec3, Mesh, MeshSdf};

use super::envelope::{
    bound_farthest, piece_to_triangle, piece_within, shift, split4, to_triangle, triangle_within,
    Reference,
};
use super::grid::TriGrid;
use super::height::Walk;
use super::quadric::Quadric;

/// No owner: a reference piece replaced by its four halves.
const DEAD: u32 = u32::MAX;

/// How many times a reference piece may be halved to find an owner.
const MAX_SPLITS: u32 = 3;

/// The smallest shape quality (`4 sqrt 3 area / sum of squared edges`,
/// 1 for an equilateral triangle) a collapse may create, unless the
/// triangle was already worse.
const MIN_QUALITY: f64 = 0.05;

/// The smallest cosine between a triangle's normal before and after a
/// collapse.
const MIN_NORMAL_COS: f64 = 0.2;

/// A reference piece's new owner: `(piece, its half when it was split,
/// owning triangle, the piece's proven distance to it)`.
pub(super) type Owned = (u32, Option<[DVec3; 3]>, u32, f64);

/// A heap entry: cost bits (costs are never negative, so their bits order
/// as the numbers do), the edge, and its endpoints' stamps when pushed.
pub(super) type Entry = Reverse<(u64, u32, u32, u32, u32)>;

/// The mesh being decimated and what the checks need.
pub(super) struct Decimator<'a> {
    pub(super) reference: Reference<'a>,
    pub(super) pos: Vec<DVec3>,
    pub(super) tris: Vec<[u32; 3]>,
    pub(super) alive: Vec<bool>,
    /// Each vertex's live triangles (empty once the vertex is gone).
    pub(super) star: Vec<Vec<u32>>,
    /// Bumped when a vertex moves or its star changes: heap entries with an
    /// old stamp are stale.
    pub(super) stamp: Vec<u32>,
    pub(super) quadric: Vec<Quadric>,
    /// Each triangle's proven bound on its distance to the reference.
    pub(super) bound: Vec<f64>,
    /// Pieces of the reference surface, each owned by the output triangle
    /// it is within `delta` of.
    pub(super) pieces: Vec<[DVec3; 3]>,
    /// Each piece's proven bound on its distance to its owner (a quick
    /// accept when the owner moves a little, [`shift`]).
    pub(super) piece_far: Vec<f64>,
    pub(super) owner: Vec<u32>,
    pub(super) owned: Vec<Vec<u32>>,
    pub(super) grid: TriGrid,
    /// Live triangles when the grid was last built.
    pub(super) grid_live: usize,
    pub(super) live: usize,
    pub(super) scale: f64,
    /// Scratch space of the checks, one per worker thread.
    scratch: Vec<Mutex<Scratch>>,
    /// Per triangle, a reference triangle near it: where the heights'
    /// walk starts (a hint, so its staleness costs steps, never truth).
    pub(super) seed: Vec<u32>,
    /// Vertices that may not move or go (crease ends and corners, for
    /// remeshing).
    pub(super) locked: Vec<bool>,
    /// Vertices inside a crease (two crease edges): they may only slide
    /// into a crease neighbour.
    pub(super) on_crease: Vec<bool>,
    /// The crease edges, as sorted pairs.
    pub(super) creases: rustc_hash::FxHashSet<[u32; 2]>,
    /// Each vertex's target edge length (remeshing; empty when
    /// simplifying): no collapse may make an edge longer than 4/3 of its
    /// ends' mean.
    pub(super) size: Vec<f64>,
    /// Planes `(triangle, point, normal)` that cut the pieces a triangle
    /// owns before they look for new owners (an edge split sets them).
    pub(super) cuts: Vec<(u32, DVec3, DVec3)>,
}

/// What a passed check found: the reference pieces' new owners, and each
/// new triangle's proven bound and seed for the heights' walk.
pub(super) type Checked = (Vec<Owned>, Vec<f64>, Vec<u32>);

/// Scratch space of one check: the envelope's stack, the heights' walk,
/// and the live triangles near an edit.
#[derive(Default)]
pub(super) struct Scratch {
    stack: Vec<[DVec3; 3]>,
    walk: Walk,
    candidates: Vec<u32>,
    near: Vec<([DVec3; 3], DVec3, DVec3)>,
}

/// Scratch spaces kept: one per worker thread (more threads share them
/// under their locks).
const SCRATCHES: usize = 65;

/// Why a decimation stopped early.
pub(super) enum Stop {
    Cancelled,
}

impl<'a> Decimator<'a> {
    /// Starts from `mesh` (a closed oriented manifold, embedded), which is
    /// also the reference surface, `reference` its distance: each of its
    /// triangles is a reference piece owned by itself.
    pub(super) fn new(mesh: &'a Mesh, sdf: &'a MeshSdf) -> Self {
        let pos = mesh.positions().to_vec();
        let pieces: Vec<[DVec3; 3]> = mesh.triangle_positions().collect();
        let tris = mesh.triangles().to_vec();
        let mut star = vec![Vec::new(); pos.len()];
        let mut quadric = vec![Quadric::default(); pos.len()];
        for (t, tri) in tris.iter().enumerate() {
            let q = Quadric::triangle(tri.map(|i| pos[i as usize]));
            for &i in tri {
                star[i as usize].push(t as u32);
                quadric[i as usize] = quadric[i as usize].add(&q);
            }
        }
        let bounds = mesh.bounds();
        let scale = bounds
            .min
            .abs()
            .max(bounds.max.abs())
            .max_element()
            .max(1e-300);
        let mut d = Decimator {
            reference: Reference::new(mesh, sdf),
            pos,
            alive: vec![true; tris.len()],
            star,
            stamp: vec![0; mesh.vertex_count()],
            quadric,
            bound: vec![0.0; tris.len()],
            owner: (0..pieces.len() as u32).collect(),
            piece_far: vec![0.0; pieces.len()],
            owned: (0..tris.len() as u32).map(|t| vec![t]).collect(),
            pieces,
            grid: TriGrid::new(1.0),
            grid_live: 0,
            live: tris.len(),
            scale,
            scratch: (0..SCRATCHES).map(|_| Mutex::default()).collect(),
            seed: (0..tris.len() as u32).collect(),
            locked: vec![false; mesh.vertex_count()],
            on_crease: vec![false; mesh.vertex_count()],
            creases: Default::default(),
            size: Vec::new(),
            cuts: Vec::new(),
            tris,
        };
        d.rebuild_grid();
        d
    }

    pub(super) fn live_triangles(&self) -> usize {
        self.live
    }

    pub(super) fn corners(&self, t: u32) -> [DVec3; 3] {
        self.tris[t as usize].map(|i| self.pos[i as usize])
    }

    /// The current mesh, compacted.
    pub(super) fn mesh(&self) -> Mesh {
        let mut index = vec![u32::MAX; self.pos.len()];
        let mut positions = Vec::new();
        let mut triangles = Vec::with_capacity(self.live);
        for (t, tri) in self.tris.iter().enumerate() {
            if !self.alive[t] {
                continue;
            }
            triangles.push(tri.map(|i| {
                if index[i as usize] == u32::MAX {
                    index[i as usize] = positions.len() as u32;
                    positions.push(self.pos[i as usize]);
                }
                index[i as usize]
            }));
        }
        Mesh::new(positions, triangles).expect("indices are compacted")
    }

    /// A certified bound on the two-sided Hausdorff distance between the
    /// current mesh and the reference (each collapse kept it below the
    /// `delta` it ran at; this measures how far below), within `slack` of
    /// the best this test can show.
    pub(super) fn measure(&mut self, delta: f64, slack: f64, exec: &Exec) -> Result<f64, Stop> {
        let mut bound = 0.0f64;
        for (i, piece) in self.pieces.iter().enumerate() {
            if self.owner[i] != DEAD {
                bound = bound.max(piece_to_triangle(piece, &self.corners(self.owner[i])));
            }
        }
        for t in 0..self.tris.len() {
            if t % 4096 == 0 && exec.is_cancelled() {
                return Err(Stop::Cancelled);
            }
            if !self.alive[t] {
                continue;
            }
            let c = self.corners(t as u32);
            let known = self.bound[t];
            if known > bound {
                let b = bound_farthest(&self.reference, &c, bound, slack, 4096);
                bound = bound.max(known.min(b));
            }
        }
        // Rounding: never report more precision than the checks had.
        Ok((bound * (1.0 + 1e-9) + 1e-12 * self.scale).min(delta))
    }

    pub(super) fn rebuild_grid(&mut self) {
        let (mut sum, mut n) = (0.0, 0usize);
        for t in 0..self.tris.len() {
            if self.alive[t] {
                let c = self.corners(t as u32);
                sum += c[0].distance(c[1]) + c[1].distance(c[2]) + c[2].distance(c[0]);
                n += 3;
            }
        }
        let cell = if n == 0 { 1.0 } else { 2.0 * sum / n as f64 };
        self.grid = TriGrid::new(cell.max(1e-300));
        self.grid_live = self.live;
        for t in 0..self.tris.len() {
            if self.alive[t] {
                let c = self.corners(t as u32);
                self.grid.insert(t as u32, &c);
            }
        }
    }

    /// Pushes the edges of `v` (only to higher neighbours when `once`, so
    /// each edge comes once from a full sweep).
    pub(super) fn push_edges(&self, v: u32, heap: &mut BinaryHeap<Entry>, once: bool) {
        for w in self.neighbours(v) {
            if once && w < v {
                continue;
            }
            let p = self.target(v, w);
            let cost = self.quadric[v as usize]
                .add(&self.quadric[w as usize])
                .error(p);
            heap.push(Reverse((
                cost.to_bits(),
                v,
                w,
                self.stamp[v as usize],
                self.stamp[w as usize],
            )));
        }
    }

    /// The edge length aimed at between vertices `u` and `v` (remeshing):
    /// the mean of their sizes.
    pub(super) fn target_length(&self, u: u32, v: u32) -> f64 {
        0.5 * (self.size[u as usize] + self.size[v as usize])
    }

    /// The vertices sharing an edge with `v`, sorted.
    pub(super) fn neighbours(&self, v: u32) -> Vec<u32> {
        let mut n: Vec<u32> = self.star[v as usize]
            .iter()
            .flat_map(|&t| self.tris[t as usize])
            .filter(|&w| w != v)
            .collect();
        n.sort_unstable();
        n.dedup();
        n
    }

    /// The quadric's best point for edge `u v` (its midpoint when the
    /// best point runs off more than the edge's length).
    pub(super) fn target(&self, u: u32, v: u32) -> DVec3 {
        let (a, b) = (self.pos[u as usize], self.pos[v as usize]);
        let mid = (a + b) * 0.5;
        let q = self.quadric[u as usize].add(&self.quadric[v as usize]);
        let p = q.minimizer_near(mid);
        if p.distance(mid) > a.distance(b) {
            mid
        } else {
            p
        }
    }

    /// The triangles a collapse of edge `u v` removes and those it changes,
    /// if the edge has two triangles and the link condition holds.
    pub(super) fn collapse_sets(&self, u: u32, v: u32) -> Option<(Vec<u32>, Vec<u32>)> {
        let (ui, vi) = (u as usize, v as usize);
        let removed: Vec<u32> = self.star[ui]
            .iter()
            .copied()
            .filter(|&t| self.tris[t as usize].contains(&v))
            .collect();
        if removed.len() != 2 || !self.link_condition(u, v, &removed) {
            return None;
        }
        let changed: Vec<u32> = self.star[ui]
            .iter()
            .chain(&self.star[vi])
            .copied()
            .filter(|t| !removed.contains(t))
            .collect();
        Some((removed, changed))
    }

    /// Collapses `v` into `u` at the first of `at` that passes every check;
    /// `false` (and nothing changed) when none does.
    pub(super) fn collapse_at(&mut self, u: u32, v: u32, at: &[DVec3], delta: f64) -> bool {
        let Some((removed, changed)) = self.collapse_sets(u, v) else {
            return false;
        };
        for &p in at {
            if let Some((owners, bounds, seeds)) = self.check(u, v, p, &removed, &changed, delta) {
                for (&t, b) in changed.iter().zip(bounds) {
                    self.bound[t as usize] = b;
                }
                self.note_seeds(&changed, &seeds);
                self.commit(u, v, p, &removed, &changed, owners);
                self.merge_creases(u, v);
                return true;
            }
        }
        false
    }

    /// The link condition: the only vertices adjacent to both `u` and `v`
    /// are the far corners of the edge's two triangles.
    pub(super) fn link_condition(&self, u: u32, v: u32, removed: &[u32]) -> bool {
        let nu = self.neighbours(u);
        let nv = self.neighbours(v);
        let common = nu.iter().filter(|w| nv.binary_search(w).is_ok()).count();
        let far: Vec<u32> = removed
            .iter()
            .flat_map(|&t| self.tris[t as usize])
            .filter(|&w| w != u && w != v)
            .collect();
        common == 2 && far.len() == 2 && far[0] != far[1]
    }

    /// The corners of `t` after `v` is merged into `u` at `p`.
    pub(super) fn moved(&self, t: u32, u: u32, v: u32, p: DVec3) -> ([u32; 3], [DVec3; 3]) {
        let idx = self.tris[t as usize].map(|i| if i == v { u } else { i });
        let pts = idx.map(|i| if i == u { p } else { self.pos[i as usize] });
        (idx, pts)
    }

    /// Every check of collapsing `v` into `u` at `p`; on success, the new
    /// owners of the reference pieces the collapse touches (a piece may be
    /// replaced by its halves: `(piece, halves..)`, `(piece, owner)`).
    pub(super) fn check(
        &self,
        u: u32,
        v: u32,
        p: DVec3,
        removed: &[u32],
        changed: &[u32],
        delta: f64,
    ) -> Option<Checked> {
        if !self.may_move(u, v, p) {
            return None;
        }
        let new: Vec<([u32; 3], [DVec3; 3])> =
            changed.iter().map(|&t| self.moved(t, u, v, p)).collect();
        if u != v && !self.size.is_empty() {
            let long = |(idx, t): &([u32; 3], [DVec3; 3])| {
                (0..3).any(|i| {
                    let j = (i + 1) % 3;
                    t[i].distance(t[j]) > 4.0 / 3.0 * self.target_length(idx[i], idx[j])
                })
            };
            if new.iter().any(long) {
                return None;
            }
        }
        // Shape: no flip, no sliver, no duplicate.
        for (k, &t) in changed.iter().enumerate() {
            let old = self.corners(t);
            let (n0, n1) = (normal(&old), normal(&new[k].1));
            let (l0, l1) = (n0.length(), n1.length());
            if l1 == 0.0 || n0.dot(n1) < MIN_NORMAL_COS * l0 * l1 {
                return None;
            }
            let q = quality(&new[k].1);
            if q < MIN_QUALITY && q < quality(&old) {
                return None;
            }
            let mut key = new[k].0;
            key.sort_unstable();
            for other in &new[..k] {
                let mut o = other.0;
                o.sort_unstable();
                if o == key {
                    return None;
                }
            }
        }
        let old: Vec<u32> = removed.iter().chain(changed).copied().collect();
        self.check_new(&new, &old, changed, delta)
    }

    /// The checks every edit shares, for triangles `new` (ids `ids`, in
    /// order) replacing the triangles `old`: the pieces `old` own find
    /// owners among `new`, no new triangle meets another or a live one
    /// near it (besides `old`), and every new triangle is within `delta`
    /// of the reference. On success, the new owners and each new
    /// triangle's proven bound and seed ([`Checked`]).
    pub(super) fn check_new(
        &self,
        new: &[([u32; 3], [DVec3; 3])],
        old: &[u32],
        ids: &[u32],
        delta: f64,
    ) -> Option<Checked> {
        // Scratch slot 0 for the calling thread, the others for workers.
        let slot = rayon::current_thread_index().map_or(0, |i| 1 + i % (SCRATCHES - 1));
        let mut scratch = self.scratch[slot].lock().unwrap_or_else(|e| e.into_inner());
        let scratch = &mut *scratch;
        // Reference within delta of the output: every piece the collapse
        // touches finds a new owner among the new triangles.
        let mut owners = Vec::new();
        for &t in old {
            // An old owner's new self first, else the first new triangle.
            let first = ids.iter().position(|&c| c == t).unwrap_or(0);
            let cut = self.cuts.iter().find(|c| c.0 == t).map(|c| (c.1, c.2));
            // Every point of `t` is within this of `new[first]`.
            let moved = shift(&self.corners(t), &new[first].1);
            for &piece in &self.owned[t as usize] {
                let tri = self.pieces[piece as usize];
                // A half of the piece is no farther from `t` than it.
                let known = self.piece_far[piece as usize] + moved;
                let parts = match cut {
                    Some((at, normal)) => cut_by_plane(&tri, at, normal),
                    None => vec![tri],
                };
                let whole = parts.len() == 1;
                for part in parts {
                    let half = (!whole).then_some(part);
                    if !own(
                        &part,
                        new,
                        (first, known),
                        delta,
                        MAX_SPLITS,
                        piece,
                        half,
                        ids,
                        &mut owners,
                    ) {
                        return None;
                    }
                }
            }
        }
        // No self-intersection: the new triangles among themselves and
        // against every live triangle near them (gathered once, for the
        // box around them all).
        let bbox = |t: &[DVec3; 3]| (t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2]));
        let (mut lo, mut hi) = bbox(&new[0].1);
        for n in &new[1..] {
            let (l, h) = bbox(&n.1);
            (lo, hi) = (lo.min(l), hi.max(h));
        }
        let candidates = &mut scratch.candidates;
        candidates.clear();
        self.grid.near(lo, hi, |s| candidates.push(s));
        candidates.sort_unstable();
        candidates.dedup();
        let near = &mut scratch.near;
        near.clear();
        for &s in candidates.iter() {
            let si = s as usize;
            if !self.alive[si] || old.contains(&s) {
                continue;
            }
            let sp = self.corners(s);
            let (slo, shi) = bbox(&sp);
            if slo.cmple(hi).all() && shi.cmpge(lo).all() {
                near.push((sp, slo, shi));
            }
        }
        let hit = new.iter().enumerate().any(|(k, n)| {
            let (lo, hi) = bbox(&n.1);
            new[..k].iter().any(|m| triangles_intersect(&n.1, &m.1))
                || near.iter().any(|(sp, slo, shi)| {
                    slo.cmple(hi).all() && shi.cmpge(lo).all() && triangles_intersect(&n.1, sp)
                })
        });
        if hit {
            return None;
        }
        // Output within delta of the reference: the dearest test, last.
        let local: Vec<([DVec3; 3], f64)> = old
            .iter()
            .map(|&t| (self.corners(t), self.bound[t as usize]))
            .collect();
        let mut bounds = Vec::with_capacity(new.len());
        let mut seeds = Vec::with_capacity(new.len());
        for (n, &id) in new.iter().zip(ids) {
            let hint = |t: u32| self.seed.get(t as usize).copied();
            let mut seed = hint(id).or_else(|| hint(old[0])).unwrap_or(0);
            bounds.push(triangle_within(
                &self.reference,
                &n.1,
                &local,
                delta,
                &mut scratch.stack,
                &mut scratch.walk,
                &mut seed,
            )?);
            seeds.push(seed);
        }
        Some((owners, bounds, seeds))
    }

    /// Records the heights' walk seeds a passed check found for triangles
    /// `ids` (new ids get their slots).
    pub(super) fn note_seeds(&mut self, ids: &[u32], seeds: &[u32]) {
        for (&id, &seed) in ids.iter().zip(seeds) {
            let id = id as usize;
            if id >= self.seed.len() {
                self.seed.resize(id + 1, seed);
            }
            self.seed[id] = seed;
        }
    }

    pub(super) fn commit(
        &mut self,
        u: u32,
        v: u32,
        p: DVec3,
        removed: &[u32],
        changed: &[u32],
        owners: Vec<Owned>,
    ) {
        let (ui, vi) = (u as usize, v as usize);
        for &t in removed {
            self.alive[t as usize] = false;
            self.owned[t as usize].clear();
            for i in self.tris[t as usize] {
                self.star[i as usize].retain(|&s| s != t);
            }
        }
        for &t in changed {
            let (idx, _) = self.moved(t, u, v, p);
            self.tris[t as usize] = idx;
            self.owned[t as usize].clear();
        }
        let moved_star = std::mem::take(&mut self.star[vi]);
        self.star[ui].extend(moved_star);
        self.star[ui].sort_unstable();
        self.star[ui].dedup();
        self.pos[ui] = p;
        if u != v {
            self.quadric[ui] = self.quadric[ui].add(&self.quadric[vi]);
            if !self.size.is_empty() {
                self.size[ui] = self.size[ui].min(self.size[vi]);
            }
        }
        self.stamp[ui] += 1;
        self.stamp[vi] += 1;
        self.live -= removed.len();
        for &t in changed {
            let c = self.corners(t);
            self.grid.insert(t, &c);
        }
        self.adopt(owners);
    }

    /// Records the new owners of reference pieces (a piece replaced by its
    /// halves dies).
    pub(super) fn adopt(&mut self, owners: Vec<Owned>) {
        for (piece, half, owner, far) in owners {
            let id = match half {
                None => piece,
                Some(tri) => {
                    self.owner[piece as usize] = DEAD;
                    self.pieces.push(tri);
                    self.piece_far.push(0.0);
                    self.owner.push(DEAD);
                    (self.pieces.len() - 1) as u32
                }
            };
            self.owner[id as usize] = owner;
            self.piece_far[id as usize] = far;
            self.owned[owner as usize].push(id);
        }
    }
}

/// `tri` cut by the plane through `at` with normal `normal`: itself when
/// the plane misses its inside, else the triangles of its two sides (fans
/// of the clipped polygons; they cover it up to rounding).
fn cut_by_plane(tri: &[DVec3; 3], at: DVec3, normal: DVec3) -> Vec<[DVec3; 3]> {
    let side: [f64; 3] = std::array::from_fn(|i| normal.dot(tri[i] - at));
    if side.iter().all(|&x| x >= 0.0) || side.iter().all(|&x| x <= 0.0) {
        return vec![*tri];
    }
    let (mut above, mut below) = (Vec::with_capacity(4), Vec::with_capacity(4));
    for i in 0..3 {
        let j = (i + 1) % 3;
        let (p, q, sp, sq) = (tri[i], tri[j], side[i], side[j]);
        if sp >= 0.0 {
            above.push(p);
        }
        if sp <= 0.0 {
            below.push(p);
        }
        if (sp > 0.0 && sq < 0.0) || (sp < 0.0 && sq > 0.0) {
            let x = p + (q - p) * (sp / (sp - sq));
            above.push(x);
            below.push(x);
        }
    }
    let mut out = Vec::with_capacity(3);
    for poly in [above, below] {
        for k in 1..poly.len().saturating_sub(1) {
            out.push([poly[0], poly[k], poly[k + 1]]);
        }
    }
    out
}

/// Finds a new triangle (of `new`, ids `ids`) that `tri` is within
/// `delta` of, trying first the one at position `first.0` (what its old
/// owner became; `first.1` bounds `tri`'s distance to it without a
/// query), halving `tri` up to `splits` times; records `(piece, half,
/// owner, distance)` in `owners`; `false` when some part of it has no
/// owner.
#[allow(clippy::too_many_arguments)]
pub(super) fn own(
    tri: &[DVec3; 3],
    new: &[([u32; 3], [DVec3; 3])],
    (first, known): (usize, f64),
    delta: f64,
    splits: u32,
    piece: u32,
    half: Option<[DVec3; 3]>,
    ids: &[u32],
    owners: &mut Vec<Owned>,
) -> bool {
    if known <= delta {
        owners.push((piece, half, ids[first], known));
        return true;
    }
    let order = std::iter::once(first).chain((0..new.len()).filter(|&k| k != first));
    for k in order {
        if let Some(far) = piece_within(tri, &new[k].1, delta) {
            owners.push((piece, half, ids[k], far));
            return true;
        }
    }
    if splits == 0 {
        return false;
    }
    // A corner farther than `delta` from every new triangle stays so in
    // each half that holds it: no split can find it an owner.
    let reached = |p: DVec3| new.iter().any(|n| to_triangle(p, &n.1) <= delta);
    if !tri.iter().all(|&p| reached(p)) {
        return false;
    }
    split4(tri).iter().all(|h| {
        own(
            h,
            new,
            (first, f64::INFINITY),
            delta,
            splits - 1,
            piece,
            Some(*h),
            ids,
            owners,
        )
    })
}

/// Twice the area times the unit normal.
pub(super) fn normal(t: &[DVec3; 3]) -> DVec3 {
    (t[1] - t[0]).cross(t[2] - t[0])
}

/// `4 sqrt 3 area / sum of squared edges`: 1 for an equilateral triangle,
/// 0 for a degenerate one.
pub(super) fn quality(t: &[DVec3; 3]) -> f64 {
    let l = t[0].distance_squared(t[1]) + t[1].distance_squared(t[2]) + t[2].distance_squared(t[0]);
    if l == 0.0 {
        return 0.0;
    }
    2.0 * 3f64.sqrt() * normal(t).length() / l
}
