//! The children of a [`Union`](super::Union): each bounded child's box and
//! the exact signed distance to it (the clamp), and the hierarchy over the
//! boxes that finds the children near a point or a box.

use glam::DVec3;

use super::Field;
use crate::bvh::Hierarchy;
use crate::{Aabb, Cuboid, Interval, ScalarField};

/// Children with fewer bounded members than this are scanned linearly.
const BVH_MIN_CHILDREN: usize = 16;

/// Most children in a leaf of the hierarchy.
const LEAF_CHILDREN: u32 = 8;

/// A lower bound of the signed distance to the box `b` over the region `a`
/// (negative where `a` reaches into `b`). Since a child's box lies in every
/// box of the hierarchy above it, and the signed distance to a smaller box
/// is larger, this bounds every child below a node from below.
fn box_lower(a: &Aabb, b: &Aabb) -> f64 {
    BoxSdf::new(*b).interval(a).lo()
}

/// [`box_lower`] for a single point, in plain floating point with a margin
/// for its rounding (a few ulps of the coordinates involved).
fn point_box_lower(p: DVec3, b: &Aabb) -> f64 {
    let c = 0.5 * (b.min + b.max);
    let h = 0.5 * (b.max - b.min);
    let q = (p - c).abs() - h;
    let outside = q.max(DVec3::ZERO).length();
    let inside = q.max_element().min(0.0);
    let scale = p.abs().max_element() + b.min.abs().max(b.max.abs()).max_element();
    outside + inside - 8.0 * f64::EPSILON * scale
}

/// A bounded child's box and the exact signed distance to it.
#[derive(Clone, Debug)]
pub(super) struct BoxSdf {
    pub(super) bounds: Aabb,
    pub(super) cuboid: Cuboid,
    pub(super) center: DVec3,
}

impl BoxSdf {
    fn new(bounds: Aabb) -> Self {
        BoxSdf {
            bounds,
            cuboid: Cuboid {
                size: bounds.size(),
            },
            center: bounds.center(),
        }
    }
    pub(super) fn value(&self, p: DVec3) -> f64 {
        self.cuboid.value(p - self.center)
    }
    fn interval(&self, b: &Aabb) -> Interval {
        // Shift in interval arithmetic so rounding cannot lose a point.
        let c = self.center;
        let iv = |lo: f64, hi: f64, c: f64| Interval::new(lo, hi) - c;
        self.cuboid.eval(
            iv(b.min.x, b.max.x, c.x),
            iv(b.min.y, b.max.y, c.y),
            iv(b.min.z, b.max.z, c.z),
        )
    }
}

/// The children of a union, with their boxes and the hierarchy over them.
pub(super) struct Children {
    pub(super) fields: Vec<Field>,
    /// The box clamp of each bounded child.
    pub(super) boxes: Vec<Option<BoxSdf>>,
    unbounded: Vec<u32>,
    bounded: Vec<u32>,
    /// Over the bounded children (slots index `bounded`), with each node's
    /// box rounded outwards to `f32`: a margin that keeps a node's computed
    /// lower bound below those of the children's own boxes.
    tree: Option<(Hierarchy, Vec<Aabb>)>,
}

impl Children {
    pub(super) fn new(fields: Vec<Field>) -> Self {
        let boxes: Vec<Option<BoxSdf>> = fields
            .iter()
            .map(|f| {
                f.bounds()
                    .filter(|b| !b.is_empty() && b.min.is_finite() && b.max.is_finite())
                    .map(BoxSdf::new)
            })
            .collect();
        let (bounded, unbounded): (Vec<u32>, Vec<u32>) =
            (0..fields.len() as u32).partition(|&i| boxes[i as usize].is_some());
        let tree = (bounded.len() >= BVH_MIN_CHILDREN).then(|| {
            let bounds = |k: usize| boxes[bounded[k] as usize].as_ref().expect("bounded").bounds;
            let mut tree = Hierarchy::new(bounded.len(), bounds, LEAF_CHILDREN);
            let slots: Vec<[DVec3; 2]> = tree
                .order
                .iter()
                .map(|&k| {
                    let b = bounds(k as usize);
                    [b.min, b.max]
                })
                .collect();
            tree.refit(&slots);
            let rounded = (0..tree.nodes.len() as u32)
                .map(|n| crate::bvh::rounded_out(&tree.bounds(n)))
                .collect();
            (tree, rounded)
        });
        Children {
            fields,
            boxes,
            unbounded,
            bounded,
            tree,
        }
    }

    /// Whether the bounded children are found through the hierarchy.
    pub(super) fn has_tree(&self) -> bool {
        self.tree.is_some()
    }

    /// Visits bounded children nearest first: `lower(box)` bounds from below
    /// every child value inside `box`; `visit(i)` evaluates child `i` and
    /// returns the new best (smallest upper) value; subtrees whose lower
    /// bound exceeds the best are skipped.
    fn scan(
        &self,
        lower: &dyn Fn(&Aabb) -> f64,
        visit: &mut dyn FnMut(usize) -> f64,
        mut best: f64,
    ) -> f64 {
        let Some((tree, rounded)) = &self.tree else {
            for &i in &self.bounded {
                let b = &self.boxes[i as usize].as_ref().expect("bounded").bounds;
                if lower(b) <= best {
                    best = best.min(visit(i as usize));
                }
            }
            return best;
        };
        let mut stack: Vec<(f64, u32)> = vec![(lower(&rounded[0]), 0)];
        while let Some((lb, n)) = stack.pop() {
            if lb > best {
                continue;
            }
            let node = &tree.nodes[n as usize];
            if node.count > 0 {
                for k in node.a as usize..(node.a + node.count) as usize {
                    let i = self.bounded[tree.order[k] as usize] as usize;
                    let b = &self.boxes[i].as_ref().expect("bounded").bounds;
                    if lower(b) <= best {
                        best = best.min(visit(i));
                    }
                }
            } else {
                let (l, r) = (node.a, node.b);
                let ll = lower(&rounded[l as usize]);
                let lr = lower(&rounded[r as usize]);
                // Push the farther first so the nearer is visited first.
                if ll <= lr {
                    stack.push((lr, r));
                    stack.push((ll, l));
                } else {
                    stack.push((ll, l));
                    stack.push((lr, r));
                }
            }
        }
        best
    }

    pub(super) fn child_value(&self, i: usize, p: DVec3) -> f64 {
        let v = self.fields[i].value(p);
        match &self.boxes[i] {
            Some(b) => v.max(b.value(p)),
            None => v,
        }
    }

    pub(super) fn child_interval(&self, i: usize, b: &Aabb) -> Interval {
        let v = self.fields[i].interval(b);
        match &self.boxes[i] {
            Some(bx) => v.max(bx.interval(b)),
            None => v,
        }
    }

    /// The minimum over children at `p`, and which child attains it.
    pub(super) fn min_at(&self, p: DVec3) -> (f64, Option<usize>) {
        let mut best = f64::INFINITY;
        let mut arg = None;
        for &i in &self.unbounded {
            let v = self.child_value(i as usize, p);
            if v < best || arg.is_none() {
                best = v;
                arg = Some(i as usize);
            }
        }
        let start = best;
        let mut visit = |i: usize| {
            let v = self.child_value(i, p);
            if v < best || arg.is_none() || (v == best && Some(i) < arg) {
                best = v;
                arg = Some(i);
            }
            best
        };
        self.scan(&|b| point_box_lower(p, b), &mut visit, start);
        (best, arg)
    }

    pub(super) fn min_interval(&self, b: &Aabb) -> Interval {
        let mut lo = f64::INFINITY;
        let mut hi = f64::INFINITY;
        for &i in &self.unbounded {
            let v = self.child_interval(i as usize, b);
            lo = lo.min(v.lo());
            hi = hi.min(v.hi());
        }
        let start = hi;
        let mut visit = |i: usize| {
            let v = self.child_interval(i, b);
            lo = lo.min(v.lo());
            hi = hi.min(v.hi());
            hi
        };
        self.scan(&|c| box_lower(b, c), &mut visit, start);
        Interval::new(lo, hi)
    }

    /// Children whose solid may reach the box `b`.
    pub(super) fn meeting(&self, b: &Aabb) -> Vec<usize> {
        let mut out: Vec<usize> = self.unbounded.iter().map(|&i| i as usize).collect();
        let mut visit = |i: usize| {
            out.push(i);
            0.0
        };
        self.scan(
            &|c| if c.intersects(b) { 0.0 } else { f64::INFINITY },
            &mut visit,
            0.0,
        );
        out.sort_unstable();
        out
    }

    pub(super) fn lipschitz(&self) -> Option<f64> {
        let mut l = if self.bounded.is_empty() { 0.0 } else { 1.0 };
        for f in &self.fields {
            l = f64::max(l, f.lipschitz()?);
        }
        Some(l)
    }

    pub(super) fn bounds(&self) -> Option<Aabb> {
        if !self.unbounded.is_empty() {
            return None;
        }
        Some(
            self.boxes
                .iter()
                .flatten()
                .fold(Aabb::EMPTY, |acc, b| acc.union(&b.bounds)),
        )
    }
}
