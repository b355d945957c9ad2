//! Collapses in parallel batches, deterministically: the cheapest edges
//! that share no triangle are checked at once against the same mesh (the
//! checks only read it), then committed in cost order where no earlier
//! commit of the batch changed their triangles or put a new triangle in
//! their box, so each check still holds when it is applied (ADR 0014).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use tp_field::exec::Exec;
use tp_field::DVec3;

use super::collapse::{Checked, Decimator, Entry, Stop};
use super::envelope::trusted;

/// How many of the cheapest edges are checked at once.
const BATCH: usize = 16;

/// A collapse that passed its checks, not yet applied: `v` into `u` at
/// `p`, the triangles it removes and changes, what the checks found, and
/// the box of its new triangles.
struct Plan {
    u: u32,
    v: u32,
    p: DVec3,
    removed: Vec<u32>,
    changed: Vec<u32>,
    checked: Checked,
    bbox: (DVec3, DVec3),
}

impl Decimator<'_> {
    /// Collapses edges cheapest first while each keeps every point of the
    /// output within `delta` of the reference and back, until no collapse
    /// passes or `floor` triangles are left.
    /// `patience`: stop after this many failed collapses in a row (the
    /// costliest edges come last and mostly fail; a later pass at a larger
    /// `delta` takes them up).
    ///
    /// The cheapest `BATCH` edges are checked at once, in parallel, against
    /// the same mesh, then committed in cost order, each only if no earlier
    /// one of the batch changed a triangle it replaces or put a new
    /// triangle in its box (so its check still holds); the others go back
    /// on the heap. The batches and the order do not depend on the threads.
    pub(super) fn run(
        &mut self,
        delta: f64,
        floor: usize,
        patience: usize,
        exec: &Exec,
    ) -> Result<(), Stop> {
        let delta = trusted(delta, self.scale);
        let mut heap: BinaryHeap<Entry> = BinaryHeap::new();
        for v in 0..self.pos.len() as u32 {
            self.push_edges(v, &mut heap, true);
        }
        let total = heap.len().max(1);
        let (mut pops, mut failures) = (0usize, 0usize);
        let mut batch: Vec<Entry> = Vec::with_capacity(BATCH);
        let mut touched = rustc_hash::FxHashSet::default();
        let mut boxes: Vec<(DVec3, DVec3)> = Vec::new();
        let mut deferred: Vec<Entry> = Vec::new();
        while self.live > floor && failures < patience {
            batch.clear();
            touched.clear();
            // The cheapest edges whose triangles no cheaper one of the
            // batch shares (those wait for the next batch).
            while batch.len() < BATCH && deferred.len() < 4 * BATCH {
                let Some(entry) = heap.pop() else {
                    break;
                };
                pops += 1;
                if pops % 1024 == 0 {
                    if exec.is_cancelled() {
                        return Err(Stop::Cancelled);
                    }
                    exec.progress(pops as f32 / (pops + heap.len()).max(total) as f32);
                }
                if !self.fresh(&entry) {
                    continue;
                }
                let Reverse((_, u, v, _, _)) = entry;
                let region = || self.star[u as usize].iter().chain(&self.star[v as usize]);
                if region().any(|t| touched.contains(t)) {
                    deferred.push(entry);
                    continue;
                }
                touched.extend(region().copied());
                batch.push(entry);
            }
            if batch.is_empty() {
                break;
            }
            let plans: Vec<Option<Plan>> = {
                use rayon::prelude::*;
                let this = &*self;
                exec.install(|| {
                    batch
                        .par_iter()
                        .map(|Reverse((_, u, v, _, _))| this.plan(*u, *v, delta))
                        .collect()
                })
            };
            touched.clear();
            boxes.clear();
            for (entry, plan) in batch.iter().zip(plans) {
                if self.live <= floor || failures >= patience {
                    break;
                }
                let Some(plan) = plan else {
                    failures += 1;
                    continue;
                };
                let (lo, hi) = plan.bbox;
                let clash = plan
                    .removed
                    .iter()
                    .chain(&plan.changed)
                    .any(|t| touched.contains(t))
                    || boxes
                        .iter()
                        .any(|(l, h)| l.cmple(hi).all() && h.cmpge(lo).all());
                if clash {
                    if self.fresh(entry) {
                        heap.push(*entry);
                    }
                    continue;
                }
                failures = 0;
                touched.extend(plan.removed.iter().chain(&plan.changed).copied());
                boxes.push(plan.bbox);
                let u = plan.u;
                self.apply_plan(plan);
                self.push_edges(u, &mut heap, false);
                // Triangles grow as they get fewer: new cells for them when
                // half are gone, or when stale entries pile up.
                if self.grid.entries() > 8 * self.live.max(64) || 2 * self.live < self.grid_live {
                    self.rebuild_grid();
                }
            }
            for entry in deferred.drain(..) {
                if self.fresh(&entry) {
                    heap.push(entry);
                }
            }
        }
        Ok(())
    }

    /// Whether a heap entry's edge still exists as it was pushed.
    fn fresh(&self, entry: &Entry) -> bool {
        let Reverse((_, u, v, su, sv)) = *entry;
        let (ui, vi) = (u as usize, v as usize);
        !self.star[ui].is_empty()
            && !self.star[vi].is_empty()
            && self.stamp[ui] == su
            && self.stamp[vi] == sv
    }

    /// The collapse of `v` into `u` at the first position that passes every
    /// check (the quadric's best point, else the better end), unapplied;
    /// `None` when none does.
    fn plan(&self, u: u32, v: u32, delta: f64) -> Option<Plan> {
        let (ui, vi) = (u as usize, v as usize);
        let best = self.target(u, v);
        let q = self.quadric[ui].add(&self.quadric[vi]);
        let (a, b) = (self.pos[ui], self.pos[vi]);
        let end = if q.error(a) <= q.error(b) { a } else { b };
        let (removed, changed) = self.collapse_sets(u, v)?;
        for p in [best, end] {
            if let Some(checked) = self.check(u, v, p, &removed, &changed, delta) {
                let (mut lo, mut hi) = (p, p);
                for &t in &changed {
                    for c in self.moved(t, u, v, p).1 {
                        (lo, hi) = (lo.min(c), hi.max(c));
                    }
                }
                return Some(Plan {
                    u,
                    v,
                    p,
                    removed,
                    changed,
                    checked,
                    bbox: (lo, hi),
                });
            }
        }
        None
    }

    /// Collapses `v` into `u` as [`Self::plan`] finds; `false` (and
    /// nothing changed) when no position passes.
    pub(super) fn try_collapse(&mut self, u: u32, v: u32, delta: f64) -> bool {
        match self.plan(u, v, delta) {
            Some(plan) => {
                self.apply_plan(plan);
                true
            }
            None => false,
        }
    }

    /// Commits a planned collapse.
    fn apply_plan(&mut self, plan: Plan) {
        let Plan {
            u,
            v,
            p,
            removed,
            changed,
            checked: (owners, bounds, seeds),
            ..
        } = plan;
        for (&t, b) in changed.iter().zip(bounds) {
            self.bound[t as usize] = b;
        }
        self.note_seeds(&changed, &seeds);
        self.commit(u, v, p, &removed, &changed, owners);
        self.merge_creases(u, v);
    }
}
