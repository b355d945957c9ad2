//! The checked edits remeshing adds to collapses: edge splits, edge flips
//! and vertex moves, each accepted only under the checks of a collapse
//! (`Decimator::check_new`: the reference's pieces re-owned, no
//! self-intersection, every new triangle within `delta`), so the
//! certificate holds after every edit.

use tp_field::DVec3;

use super::collapse::{normal, quality, Decimator, Owned};

/// The smallest cosine between the normals of a flipped pair and the
/// pair it replaces.
const FLIP_NORMAL_COS: f64 = 0.5;

/// An edge as a sorted pair.
pub(super) fn key(u: u32, v: u32) -> [u32; 2] {
    [u.min(v), u.max(v)]
}

impl Decimator<'_> {
    pub(super) fn is_crease(&self, u: u32, v: u32) -> bool {
        self.creases.contains(&key(u, v))
    }

    /// Whether `v` may merge into `u` at `p` (or, `u == v`, move to `p`):
    /// corners never go or move; a crease vertex only slides along a
    /// crease edge (into its neighbour, or moved to a point of it, as a
    /// crease's end may too: the crease keeps its line); a vertex that
    /// stays on a crease stays where it is.
    pub(super) fn may_move(&self, u: u32, v: u32, p: DVec3) -> bool {
        let (ui, vi) = (u as usize, v as usize);
        if u == v {
            return if self.locked[vi] {
                self.crease_end(v) && self.slides(v, p)
            } else {
                !self.on_crease[vi] || self.slides(v, p)
            };
        }
        if self.locked[vi] || (self.on_crease[vi] && !(self.is_crease(u, v) && p == self.pos[ui])) {
            return false;
        }
        !((self.locked[ui] || self.on_crease[ui]) && p != self.pos[ui])
    }

    /// Whether `v` ends a crease: exactly one of its edges is one.
    pub(super) fn crease_end(&self, v: u32) -> bool {
        let ring = self.neighbours(v);
        ring.iter().filter(|&&w| self.is_crease(v, w)).count() == 1
    }

    /// Whether `p` lies on one of crease vertex `v`'s crease edges, within
    /// the rounding of its length and coordinates: moved there, the crease
    /// keeps its line.
    pub(super) fn slides(&self, v: u32, p: DVec3) -> bool {
        let a = self.pos[v as usize];
        self.neighbours(v).into_iter().any(|w| {
            let b = self.pos[w as usize];
            let (d, e) = (b - a, p - a);
            let t = e.dot(d) / d.length_squared();
            self.is_crease(v, w)
                && (0.0..=1.0).contains(&t)
                && e.distance(t * d)
                    <= 1e-12 * d.length() + 4.0 * f64::EPSILON * a.abs().max(p.abs()).max_element()
        })
    }

    /// After `v` merged into `u`: `v`'s crease edges become `u`'s.
    pub(super) fn merge_creases(&mut self, u: u32, v: u32) {
        if !self.on_crease[v as usize] {
            return;
        }
        self.creases.remove(&key(u, v));
        for w in self.neighbours(u) {
            if self.creases.remove(&key(v, w)) {
                self.creases.insert(key(u, w));
            }
        }
    }
    /// The two live triangles on edge `u v`, the first running `u -> v`.
    pub(super) fn edge_pair(&self, u: u32, v: u32) -> Option<(u32, u32)> {
        let on: Vec<u32> = self.star[u as usize]
            .iter()
            .copied()
            .filter(|&t| self.tris[t as usize].contains(&v))
            .collect();
        let [a, b] = on[..] else {
            return None;
        };
        let runs = |t: u32| {
            let x = self.tris[t as usize];
            (0..3).any(|i| x[i] == u && x[(i + 1) % 3] == v)
        };
        match (runs(a), runs(b)) {
            (true, false) => Some((a, b)),
            (false, true) => Some((b, a)),
            _ => None,
        }
    }

    /// The corner of `t` that is neither `u` nor `v`.
    pub(super) fn far(&self, t: u32, u: u32, v: u32) -> u32 {
        self.tris[t as usize]
            .into_iter()
            .find(|&w| w != u && w != v)
            .expect("a triangle on the edge")
    }

    /// Splits edge `u v` at its midpoint into four triangles (each inside
    /// an old one up to rounding, so the checks pass but for rounding).
    pub(super) fn split(&mut self, u: u32, v: u32, delta: f64) -> bool {
        let Some((t1, t2)) = self.edge_pair(u, v) else {
            return false;
        };
        let (a, b) = (self.far(t1, u, v), self.far(t2, u, v));
        let m = self.pos.len() as u32;
        let mid = (self.pos[u as usize] + self.pos[v as usize]) * 0.5;
        let at = |i: u32| if i == m { mid } else { self.pos[i as usize] };
        // t1 = u v a, t2 = v u b.
        let idx = [[u, m, a], [m, v, a], [v, m, b], [m, u, b]];
        let new: Vec<([u32; 3], [DVec3; 3])> = idx.iter().map(|&t| (t, t.map(at))).collect();
        let n = self.tris.len() as u32;
        let ids = [t1, n, t2, n + 1];
        // Each old triangle's pieces are cut where the triangle is.
        let plane = |t: u32, far: u32| {
            let c = self.corners(t);
            let along = self.pos[far as usize] - mid;
            (t, mid, normal(&c).cross(along))
        };
        self.cuts = vec![plane(t1, a), plane(t2, b)];
        let checked = self.check_new(&new, &[t1, t2], &ids, delta);
        self.cuts.clear();
        let Some((owners, bounds, seeds)) = checked else {
            return false;
        };
        self.pos.push(mid);
        self.star.push(Vec::new());
        self.stamp.push(0);
        self.quadric.push(Default::default());
        self.locked.push(false);
        if !self.size.is_empty() {
            self.size.push(self.target_length(u, v));
        }
        let crease = self.creases.remove(&key(u, v));
        self.on_crease.push(crease);
        if crease {
            self.creases.insert(key(u, m));
            self.creases.insert(key(m, v));
        }
        self.apply(&[t1, t2], &idx, &ids, owners, &bounds);
        self.note_seeds(&ids, &seeds);
        true
    }

    /// Flips edge `u v` to the edge between its far corners.
    pub(super) fn flip(&mut self, u: u32, v: u32, delta: f64) -> bool {
        if self.is_crease(u, v) {
            return false;
        }
        let Some((t1, t2)) = self.edge_pair(u, v) else {
            return false;
        };
        let (a, b) = (self.far(t1, u, v), self.far(t2, u, v));
        if a == b || self.neighbours(a).binary_search(&b).is_ok() {
            return false;
        }
        let idx = [[a, u, b], [b, v, a]];
        let new: Vec<([u32; 3], [DVec3; 3])> = idx
            .iter()
            .map(|&t| (t, t.map(|i| self.pos[i as usize])))
            .collect();
        let before = normal(&self.corners(t1)) + normal(&self.corners(t2));
        for n in &new {
            let nn = normal(&n.1);
            let l = nn.length() * before.length();
            if l == 0.0 || nn.dot(before) < FLIP_NORMAL_COS * l {
                return false;
            }
        }
        // Flips are for shape: never to a worse smallest triangle.
        let worst = |q: &[[DVec3; 3]]| q.iter().map(quality).fold(f64::INFINITY, f64::min);
        if worst(&[new[0].1, new[1].1]) < worst(&[self.corners(t1), self.corners(t2)]) {
            return false;
        }
        let ids = [t1, t2];
        let Some((owners, bounds, seeds)) = self.check_new(&new, &[t1, t2], &ids, delta) else {
            return false;
        };
        self.apply(&[t1, t2], &idx, &ids, owners, &bounds);
        self.note_seeds(&ids, &seeds);
        true
    }

    /// Moves vertex `v` to `p` (its triangles checked as a collapse's).
    pub(super) fn relocate(&mut self, v: u32, p: DVec3, delta: f64) -> bool {
        let star = self.star[v as usize].clone();
        if star.is_empty() || p == self.pos[v as usize] {
            return false;
        }
        let Some((owners, bounds, seeds)) = self.check(v, v, p, &[], &star, delta) else {
            return false;
        };
        for (&t, b) in star.iter().zip(bounds) {
            self.bound[t as usize] = b;
        }
        self.note_seeds(&star, &seeds);
        self.commit(v, v, p, &[], &star, owners);
        true
    }

    /// Replaces triangles `old` by `new` (ids `ids`: an old id is reused,
    /// a new one is the next free slot), with the owners and bounds the
    /// checks found.
    fn apply(
        &mut self,
        old: &[u32],
        new: &[[u32; 3]],
        ids: &[u32],
        owners: Vec<Owned>,
        bounds: &[f64],
    ) {
        for &t in old {
            self.owned[t as usize].clear();
            for i in self.tris[t as usize] {
                self.star[i as usize].retain(|&s| s != t);
                self.stamp[i as usize] += 1;
            }
        }
        for ((&id, &tri), &b) in ids.iter().zip(new).zip(bounds) {
            if id as usize == self.tris.len() {
                self.tris.push(tri);
                self.alive.push(true);
                self.owned.push(Vec::new());
                self.bound.push(b);
            } else {
                self.tris[id as usize] = tri;
                self.bound[id as usize] = b;
            }
            for i in tri {
                self.star[i as usize].push(id);
                self.stamp[i as usize] += 1;
            }
            let c = self.corners(id);
            self.grid.insert(id, &c);
        }
        self.live = self.live + new.len() - old.len();
        self.adopt(owners);
    }
}
