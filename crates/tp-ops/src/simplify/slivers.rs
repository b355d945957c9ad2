//! Remeshing's last step: the triangles with a corner sharper than the
//! target angle, mended one at a time, worst first, by the edit that
//! helps: the edge facing an obtuse corner flipped, the shortest edge
//! collapsed, or a corner moved in its tangent plane (a crease vertex or a
//! crease's end along its crease) to where its triangles' smallest angle
//! is largest. An edit is taken only when it raises the smallest angle of
//! the triangles it replaces, and through the checks of a collapse (ADR
//! 0014), so the certificate holds after each. Corners (three creases or
//! more) stay, so an angle the creases make between them stays too.

use tp_field::tp_mesh::corner_angles;
use tp_field::DVec3;

use super::collapse::{Decimator, Stop};

/// Passes over the remaining sharp triangles (an edit can leave a
/// neighbour sharp, which the next pass sees).
const PASSES: usize = 4;

/// The smallest corner angle of the triangles `t`, in degrees.
fn sharpest(t: impl IntoIterator<Item = [DVec3; 3]>) -> f64 {
    t.into_iter()
        .flat_map(|t| corner_angles(&t))
        .fold(f64::INFINITY, f64::min)
}

impl Decimator<'_> {
    /// The smallest corner angle of live triangle `t`.
    fn sharpest_of(&self, t: u32) -> f64 {
        sharpest([self.corners(t)])
    }

    /// Mends the triangles with a corner under `min_angle` degrees, up to
    /// [`PASSES`] times over those left.
    pub(super) fn mend_slivers(
        &mut self,
        min_angle: f64,
        delta: f64,
        exec: &tp_field::exec::Exec,
    ) -> Result<(), Stop> {
        let delta = super::envelope::trusted(delta, self.scale);
        let sharp = |d: &Self| -> Vec<(f64, u32)> {
            let mut s: Vec<(f64, u32)> = (0..d.tris.len() as u32)
                .filter(|&t| d.alive[t as usize])
                .map(|t| (d.sharpest_of(t), t))
                .filter(|x| x.0 < min_angle)
                .collect();
            s.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            s
        };
        for pass in 0..PASSES {
            let todo = sharp(self);
            if todo.is_empty() {
                break;
            }
            let mut mended = false;
            for (k, &(_, t)) in todo.iter().enumerate() {
                if k % 64 == 0 && exec.is_cancelled() {
                    return Err(Stop::Cancelled);
                }
                if self.alive[t as usize] && self.sharpest_of(t) < min_angle && self.mend(t, delta)
                {
                    mended = true;
                }
            }
            exec.progress((pass + 1) as f32 / PASSES as f32);
            if !mended {
                break;
            }
        }
        Ok(())
    }

    /// One edit that raises the smallest angle around triangle `t`, if any
    /// passes the checks.
    fn mend(&mut self, t: u32, delta: f64) -> bool {
        let idx = self.tris[t as usize];
        let angles = corner_angles(&self.corners(t));
        // Corner i faces the edge from i + 1 to i + 2.
        let edge = |i: usize| (idx[(i + 1) % 3], idx[(i + 2) % 3]);
        let widest = (0..3)
            .max_by(|&a, &b| angles[a].total_cmp(&angles[b]))
            .unwrap_or(0);
        let narrowest = (0..3)
            .min_by(|&a, &b| angles[a].total_cmp(&angles[b]))
            .unwrap_or(0);
        if angles[widest] > 90.0 {
            let (u, v) = edge(widest);
            if self.flip_helps(u, v) && self.flip(u, v, delta) {
                return true;
            }
        }
        let (u, v) = edge(narrowest);
        if self.collapse_helps(u, v, delta) || self.collapse_helps(v, u, delta) {
            return true;
        }
        // Each free corner to where its star's smallest angle is largest; a
        // crease corner along its crease edges.
        for w in idx {
            if self.locked[w as usize] && !self.crease_end(w) {
                continue;
            }
            let spot = if self.on_crease[w as usize] || self.locked[w as usize] {
                self.best_slide(w)
            } else {
                self.best_spot(w)
            };
            if spot.is_some_and(|p| self.relocate(w, p, delta)) {
                return true;
            }
        }
        false
    }

    /// The smallest angle of `w`'s star with `w` moved to `p`.
    fn star_at(&self, w: u32, p: DVec3) -> f64 {
        sharpest(
            self.star[w as usize]
                .iter()
                .map(|&t| self.moved(t, w, w, p).1),
        )
    }

    /// A point of one of crease vertex `w`'s crease edges (up to half way
    /// along it) where its star's smallest angle is largest, if larger
    /// than where `w` is.
    fn best_slide(&self, w: u32) -> Option<DVec3> {
        let p0 = self.pos[w as usize];
        let before = self.star_at(w, p0);
        self.neighbours(w)
            .into_iter()
            .filter(|&v| self.is_crease(w, v))
            .flat_map(|v| {
                let q = self.pos[v as usize];
                [0.5, 0.25, 0.125, 0.0625].map(|t| p0 + t * (q - p0))
            })
            .filter(|&p| self.slides(w, p))
            .map(|p| (self.star_at(w, p), p))
            .filter(|x| x.0 > before)
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|x| x.1)
    }

    /// A point of `w`'s tangent plane where the smallest angle of its star
    /// is larger than where `w` is: a hill climb from there and from its
    /// neighbours' centroid, in eight directions, by steps from a quarter
    /// of the star's mean edge down to 1/32 of it.
    fn best_spot(&self, w: u32) -> Option<DVec3> {
        let at = |p: DVec3| self.star_at(w, p);
        let p0 = self.pos[w as usize];
        let ring = self.neighbours(w);
        let mean = ring
            .iter()
            .map(|&v| self.pos[v as usize].distance(p0))
            .sum::<f64>()
            / ring.len().max(1) as f64;
        let n = self.star_normal(w);
        if n == DVec3::ZERO || mean.is_nan() || mean <= 0.0 {
            return None;
        }
        let e1 = n.any_orthonormal_vector();
        let e2 = n.cross(e1);
        let before = at(p0);
        let (mut best, mut score) = (p0, before);
        let c = self.tangential_centroid(w);
        let at_c = at(c);
        if at_c > score {
            (best, score) = (c, at_c);
        }
        let mut step = 0.25 * mean;
        while step > mean / 32.0 {
            let around = (0..8).map(|k| {
                let a = std::f64::consts::FRAC_PI_4 * f64::from(k);
                best + step * (a.cos() * e1 + a.sin() * e2)
            });
            match around
                .map(|p| (at(p), p))
                .filter(|x| x.0 > score)
                .max_by(|a, b| a.0.total_cmp(&b.0))
            {
                Some((s, p)) => (best, score) = (p, s),
                None => step *= 0.5,
            }
        }
        (score > before).then_some(best)
    }

    /// Whether flipping edge `u v` raises the smallest angle of its pair.
    fn flip_helps(&self, u: u32, v: u32) -> bool {
        let Some((t1, t2)) = self.edge_pair(u, v) else {
            return false;
        };
        let (a, b) = (self.far(t1, u, v), self.far(t2, u, v));
        let at = |i: u32| self.pos[i as usize];
        let after = sharpest([[at(a), at(u), at(b)], [at(b), at(v), at(a)]]);
        after > sharpest([self.corners(t1), self.corners(t2)])
    }

    /// Collapses `v` into `u` (at `u`, or at the edge's midpoint) where
    /// that raises the smallest angle of the triangles it replaces.
    fn collapse_helps(&mut self, u: u32, v: u32, delta: f64) -> bool {
        let Some((removed, changed)) = self.collapse_sets(u, v) else {
            return false;
        };
        let before = sharpest(removed.iter().chain(&changed).map(|&t| self.corners(t)));
        let (a, b) = (self.pos[u as usize], self.pos[v as usize]);
        let helps: Vec<DVec3> = [a, 0.5 * (a + b)]
            .into_iter()
            .filter(|&p| sharpest(changed.iter().map(|&t| self.moved(t, u, v, p).1)) > before)
            .collect();
        !helps.is_empty() && self.collapse_at(u, v, &helps, delta)
    }
}
