//! Bounding-volume hierarchies over `f64` boxes, as the mesh distance
//! ([`crate::MeshSdf`]) and large unions ([`crate::Union`]) use them: the
//! boxes rounded outwards to `f32`, a binary tree built over them by obvhs,
//! flattened into [`Hierarchy`] with the exact `f64` boxes refitted.

use glam::{DVec3, Vec3A};
use rayon::prelude::*;

use crate::Aabb;

/// The largest `f32` at most `x` (`-inf` for `x` below `-f32::MAX`'s
/// range, `f32::MAX` above it; NaN for NaN).
#[must_use]
#[inline]
pub fn f32_down(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) > x {
        f.next_down()
    } else {
        f
    }
}

/// The smallest `f32` at least `x` (so that `v < x` exactly when
/// `v < f32_up(x)` for any `f32` `v`).
#[must_use]
#[inline]
pub fn f32_up(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) < x {
        f.next_up()
    } else {
        f
    }
}

/// The box `[min, max]` rounded outwards to `f32`:
/// `[min x, y, z, max x, y, z]`.
pub(crate) fn box32(min: DVec3, max: DVec3) -> [f32; 6] {
    [
        f32_down(min.x),
        f32_down(min.y),
        f32_down(min.z),
        f32_up(max.x),
        f32_up(max.y),
        f32_up(max.z),
    ]
}

/// The box `b` rounded outwards to `f32` (as an `f64` box).
pub(crate) fn rounded_out(b: &Aabb) -> Aabb {
    let [x0, y0, z0, x1, y1, z1] = box32(b.min, b.max);
    let v = |x: f32, y: f32, z: f32| DVec3::new(f64::from(x), f64::from(y), f64::from(z));
    Aabb {
        min: v(x0, y0, z0),
        max: v(x1, y1, z1),
    }
}

/// A node of a [`Hierarchy`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Node {
    pub(crate) min: DVec3,
    pub(crate) max: DVec3,
    /// Leaves: first slot; inner nodes: left child.
    pub(crate) a: u32,
    /// Leaves: primitive count; inner nodes: 0.
    pub(crate) count: u32,
    /// Inner nodes: right child.
    pub(crate) b: u32,
}

const EMPTY: Node = Node {
    min: DVec3::ZERO,
    max: DVec3::ZERO,
    a: 0,
    count: 0,
    b: 0,
};

/// A binary hierarchy over primitives: node 0 is the root, the two
/// children of an inner node lie side by side after it, and the leaves'
/// primitives are numbered by slot in traversal order (left subtree
/// first).
#[derive(Clone, Debug)]
pub(crate) struct Hierarchy {
    pub(crate) nodes: Vec<Node>,
    /// The primitive (index into the boxes it was built over) in each slot.
    pub(crate) order: Vec<u32>,
}

impl Hierarchy {
    /// Builds the hierarchy over the `count` boxes `box_of(0..count)`
    /// (obvhs, its fast build, with at most `max_per_leaf` primitives per
    /// leaf). The result does not depend on the thread count. The nodes'
    /// boxes are left zero: fill them with [`Hierarchy::refit`].
    pub(crate) fn new(
        count: usize,
        box_of: impl Fn(usize) -> Aabb + Sync,
        max_per_leaf: u32,
    ) -> Self {
        let boxes: Vec<obvhs::aabb::Aabb> = (0..count)
            .into_par_iter()
            .map(|k| {
                let b = box_of(k);
                let [x0, y0, z0, x1, y1, z1] = box32(b.min, b.max);
                obvhs::aabb::Aabb::new(Vec3A::new(x0, y0, z0), Vec3A::new(x1, y1, z1))
            })
            .collect();
        let params = obvhs::BvhBuildParams {
            max_prims_per_leaf: max_per_leaf,
            ..obvhs::BvhBuildParams::fast_build()
        };
        let bvh = obvhs::bvh2::builder::build_bvh2(&boxes, params, &mut Default::default());
        // The node structure, in one sequential pass: (obvhs node, ours).
        let mut nodes = Vec::with_capacity(bvh.nodes.len());
        let mut order: Vec<u32> = Vec::with_capacity(boxes.len());
        nodes.push(EMPTY);
        let mut stack = vec![(0usize, 0u32)];
        while let Some((n, me)) = stack.pop() {
            let node = &bvh.nodes[n];
            if node.is_leaf() {
                let range =
                    node.first_index as usize..(node.first_index + node.prim_count) as usize;
                nodes[me as usize].a = order.len() as u32;
                nodes[me as usize].count = node.prim_count;
                order.extend_from_slice(&bvh.primitive_indices[range]);
            } else {
                let l = nodes.len() as u32;
                nodes.push(EMPTY);
                nodes.push(EMPTY);
                nodes[me as usize].a = l;
                nodes[me as usize].b = l + 1;
                // Left subtree first.
                stack.push((node.first_index as usize + 1, l + 1));
                stack.push((node.first_index as usize, l));
            }
        }
        Hierarchy { nodes, order }
    }

    /// Sets every node's box to the exact union of its primitives' boxes,
    /// `slots[s]` (`[min, max]`) being the box of the primitive in slot
    /// `s`: the leaves in parallel, then the inner nodes bottom-up.
    pub(crate) fn refit(&mut self, slots: &[[DVec3; 2]]) {
        self.nodes.par_iter_mut().for_each(|n| {
            if n.count > 0 {
                let slots = &slots[n.a as usize..(n.a + n.count) as usize];
                n.min = slots.iter().fold(DVec3::INFINITY, |m, b| m.min(b[0]));
                n.max = slots.iter().fold(DVec3::NEG_INFINITY, |m, b| m.max(b[1]));
            }
        });
        // Children come after their parent.
        for n in (0..self.nodes.len()).rev() {
            let node = self.nodes[n];
            if node.count == 0 {
                let (l, r) = (self.nodes[node.a as usize], self.nodes[node.b as usize]);
                self.nodes[n].min = l.min.min(r.min);
                self.nodes[n].max = l.max.max(r.max);
            }
        }
    }

    /// Node `n`'s box.
    pub(crate) fn bounds(&self, n: u32) -> Aabb {
        let node = &self.nodes[n as usize];
        Aabb {
            min: node.min,
            max: node.max,
        }
    }
}
