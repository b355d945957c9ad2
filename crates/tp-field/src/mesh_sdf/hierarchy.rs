//! The hierarchy over the triangles (built by [`crate::bvh`]) as the
//! distance queries walk it, and the queries on it that need no distance:
//! leaves meeting a box, pairs of intersecting triangles.

use glam::DVec3;

use super::MeshSdf;
use crate::bvh::Hierarchy;
use crate::{Aabb, Mesh};

impl MeshSdf {
    /// Takes the hierarchy built over the kept triangles `keep`: the
    /// triangles (their input ids, corners and exact boxes) by slot, and
    /// the nodes with their exact `f64` boxes.
    pub(super) fn adopt(&mut self, mut tree: Hierarchy, mesh: &Mesh, keep: &[u32]) {
        use rayon::prelude::*;
        self.ids = tree.order.par_iter().map(|&k| keep[k as usize]).collect();
        self.tris = self
            .ids
            .par_iter()
            .map(|&t| mesh.triangle(t as usize))
            .collect();
        self.tri_boxes = self
            .tris
            .par_iter()
            .map(|&[a, b, c]| [a.min(b).min(c), a.max(b).max(c)])
            .collect();
        tree.refit(&self.tri_boxes);
        self.nodes = tree.nodes;
    }

    /// Visits the triangle slots of every leaf whose box meets `b`, until
    /// `visit` returns `false`.
    pub(super) fn visit_leaves(&self, b: &Aabb, mut visit: impl FnMut(usize) -> bool) {
        // A fixed stack (the tree is far shallower than 64 levels), spilling
        // to the heap only if it were not.
        let mut fixed = [0u32; 64];
        let mut top = 1;
        let mut spill: Vec<u32> = Vec::new();
        loop {
            let n = if let Some(n) = spill.pop() {
                n
            } else if top > 0 {
                top -= 1;
                fixed[top]
            } else {
                break;
            };
            let node = &self.nodes[n as usize];
            if !(Aabb {
                min: node.min,
                max: node.max,
            })
            .intersects(b)
            {
                continue;
            }
            if node.count > 0 {
                for s in node.a as usize..(node.a + node.count) as usize {
                    if !visit(s) {
                        return;
                    }
                }
            } else if top + 2 <= fixed.len() {
                fixed[top] = node.a;
                fixed[top + 1] = node.b;
                top += 2;
            } else {
                spill.push(node.a);
                spill.push(node.b);
            }
        }
    }

    /// The pairs of triangles (input ids, lower first, sorted) that
    /// intersect other than in the vertices and edge they share, by exact
    /// predicates ([`crate::selfx::triangles_intersect`]); triangles of zero
    /// area are not considered. Parallel; the result does not depend on the
    /// thread count.
    #[must_use]
    pub fn self_intersections(&self) -> Vec<(u32, u32)> {
        use rayon::prelude::*;
        // One traversal per leaf (up to 16 triangles) for the leaves
        // whose boxes overlap it, each pair of leaves once.
        let leaves: Vec<u32> = (0..self.nodes.len() as u32)
            .filter(|&n| self.nodes[n as usize].count > 0)
            .collect();
        let mut pairs: Vec<(u32, u32)> = leaves
            .par_iter()
            .flat_map_iter(|&l| {
                let leaf = &self.nodes[l as usize];
                let (lo, hi) = (leaf.min, leaf.max);
                let overlaps = |a: DVec3, b: DVec3| a.cmple(hi).all() && b.cmpge(lo).all();
                let mut out = Vec::new();
                let mut stack = vec![0u32];
                while let Some(n) = stack.pop() {
                    let node = &self.nodes[n as usize];
                    if !overlaps(node.min, node.max) {
                        continue;
                    }
                    if node.count == 0 {
                        stack.push(node.a);
                        stack.push(node.b);
                        continue;
                    }
                    if node.a < leaf.a {
                        continue;
                    }
                    for s in leaf.a as usize..(leaf.a + leaf.count) as usize {
                        let [sl, sh] = self.tri_boxes[s];
                        if !(sl.cmple(node.max).all() && sh.cmpge(node.min).all()) {
                            continue;
                        }
                        let first = if node.a == leaf.a {
                            s + 1
                        } else {
                            node.a as usize
                        };
                        for t in first..(node.a + node.count) as usize {
                            let [tl, th] = self.tri_boxes[t];
                            if tl.cmple(sh).all()
                                && th.cmpge(sl).all()
                                && crate::selfx::triangles_intersect(&self.tris[s], &self.tris[t])
                            {
                                let (a, b) = (self.ids[s], self.ids[t]);
                                out.push((a.min(b), a.max(b)));
                            }
                        }
                    }
                }
                out
            })
            .collect();
        pairs.sort_unstable();
        pairs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hierarchy (built by obvhs in parallel) is the same for any
    /// thread count, so every traversal order and every approximate
    /// winding number is too.
    #[test]
    fn hierarchy_does_not_depend_on_the_thread_count() {
        let mesh = crate::shapes::torus(1.0, 0.3, 256, 128);
        let build = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| MeshSdf::new(&mesh).unwrap())
        };
        let key = |s: &MeshSdf| {
            (
                s.ids.clone(),
                s.nodes
                    .iter()
                    .map(|n| (n.min.to_array(), n.max.to_array(), n.a, n.b, n.count))
                    .collect::<Vec<_>>(),
            )
        };
        let one = key(&build(1));
        for threads in [2, 3, 4] {
            assert!(one == key(&build(threads)), "{threads} threads");
        }
    }
}
