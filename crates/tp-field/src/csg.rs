//! Boolean combinations of fields: n-ary [`Union`], [`Intersection`] and
//! [`Difference`].
//!
//! A union over many children (Minkowski sums produce thousands of convex
//! pieces) evaluates through a bounding-volume hierarchy over the children's
//! [`ScalarField::bounds`] (obvhs), visiting children nearest first and
//! skipping every subtree whose box is farther than the best value found.
//! To make that skipping exact for any field, a bounded child `f_i` with box
//! `B_i` enters the union as `max(f_i, d_i)`, `d_i` the exact signed distance
//! to `B_i`: this has the same sign and zero set as `f_i` (the solid lies in
//! the box), stays 1-Lipschitz, is bounded below by the distance to the box
//! outside it, and *equals* `f_i` when `f_i` is an exact signed distance.

use std::sync::Arc;

use glam::{DVec3, Vec3A};
use obvhs::bvh2::Bvh2;
use obvhs::BvhBuildParams;

use crate::field::Piece;
use crate::{Aabb, Cuboid, Interval, ScalarField};

/// A field chosen at run time, as CSG nodes hold them.
pub type Field = Arc<dyn ScalarField>;

/// Why a CSG node could not be built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum CsgError {
    /// A union or intersection of nothing, or a difference without a first
    /// operand.
    #[error("a {0} needs at least one operand")]
    NoOperands(&'static str),
}

/// Children with fewer bounded members than this are scanned linearly.
const BVH_MIN_CHILDREN: usize = 16;

fn down32(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) > x {
        f.next_down()
    } else {
        f
    }
}

fn up32(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) < x {
        f.next_up()
    } else {
        f
    }
}

fn to32(b: &Aabb) -> obvhs::aabb::Aabb {
    obvhs::aabb::Aabb::new(
        Vec3A::new(down32(b.min.x), down32(b.min.y), down32(b.min.z)),
        Vec3A::new(up32(b.max.x), up32(b.max.y), up32(b.max.z)),
    )
}

fn to64(b: &obvhs::aabb::Aabb) -> Aabb {
    let v = |v: Vec3A| DVec3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z));
    Aabb {
        min: v(b.min),
        max: v(b.max),
    }
}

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
struct BoxSdf {
    bounds: Aabb,
    cuboid: Cuboid,
    center: DVec3,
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
    fn value(&self, p: DVec3) -> f64 {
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
struct Children {
    fields: Vec<Field>,
    boxes: Vec<Option<BoxSdf>>,
    unbounded: Vec<u32>,
    bounded: Vec<u32>,
    bvh: Option<Bvh2>,
}

impl Children {
    fn new(fields: Vec<Field>) -> Self {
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
        let bvh = (bounded.len() >= BVH_MIN_CHILDREN).then(|| {
            let aabbs: Vec<obvhs::aabb::Aabb> = bounded
                .iter()
                .map(|&i| to32(&boxes[i as usize].as_ref().expect("bounded").bounds))
                .collect();
            obvhs::bvh2::builder::build_bvh2(
                &aabbs,
                BvhBuildParams::fast_build(),
                &mut Default::default(),
            )
        });
        Children {
            fields,
            boxes,
            unbounded,
            bounded,
            bvh,
        }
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
        let Some(bvh) = &self.bvh else {
            for &i in &self.bounded {
                let b = &self.boxes[i as usize].as_ref().expect("bounded").bounds;
                if lower(b) <= best {
                    best = best.min(visit(i as usize));
                }
            }
            return best;
        };
        if bvh.nodes.is_empty() {
            return best;
        }
        let mut stack: Vec<(f64, u32)> = vec![(lower(&to64(&bvh.nodes[0].aabb)), 0)];
        while let Some((lb, n)) = stack.pop() {
            if lb > best {
                continue;
            }
            let node = &bvh.nodes[n as usize];
            if node.is_leaf() {
                let first = node.first_index as usize;
                for k in first..first + node.prim_count as usize {
                    let i = self.bounded[bvh.primitive_indices[k] as usize] as usize;
                    let b = &self.boxes[i].as_ref().expect("bounded").bounds;
                    if lower(b) <= best {
                        best = best.min(visit(i));
                    }
                }
            } else {
                let (l, r) = (node.first_index, node.first_index + 1);
                let ll = lower(&to64(&bvh.nodes[l as usize].aabb));
                let lr = lower(&to64(&bvh.nodes[r as usize].aabb));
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

    fn child_value(&self, i: usize, p: DVec3) -> f64 {
        let v = self.fields[i].value(p);
        match &self.boxes[i] {
            Some(b) => v.max(b.value(p)),
            None => v,
        }
    }

    fn child_interval(&self, i: usize, b: &Aabb) -> Interval {
        let v = self.fields[i].interval(b);
        match &self.boxes[i] {
            Some(bx) => v.max(bx.interval(b)),
            None => v,
        }
    }

    /// The minimum over children at `p`, and which child attains it.
    fn min_at(&self, p: DVec3) -> (f64, Option<usize>) {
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

    fn min_interval(&self, b: &Aabb) -> Interval {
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
    fn meeting(&self, b: &Aabb) -> Vec<usize> {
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

    fn lipschitz(&self) -> Option<f64> {
        let mut l = if self.bounded.is_empty() { 0.0 } else { 1.0 };
        for f in &self.fields {
            l = f64::max(l, f.lipschitz()?);
        }
        Some(l)
    }

    fn bounds(&self) -> Option<Aabb> {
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

/// `min` over the children: the union of their solids.
pub struct Union {
    children: Children,
    /// For each child, the union of it alone (made when first needed): the
    /// child clamped by its bounds as this union clamps it, which is this
    /// union where the child alone decides it and the clamp may act.
    solo: Vec<std::sync::OnceLock<Union>>,
}

impl std::fmt::Debug for Union {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Union")
            .field("children", &self.children.fields.len())
            .field("bvh", &self.children.bvh.is_some())
            .finish()
    }
}

impl Union {
    /// The union of `children`.
    ///
    /// # Errors
    /// [`CsgError::NoOperands`] for no children.
    pub fn new(children: Vec<Field>) -> Result<Self, CsgError> {
        if children.is_empty() {
            return Err(CsgError::NoOperands("union"));
        }
        let n = children.len();
        Ok(Union {
            children: Children::new(children),
            solo: (0..n).map(|_| std::sync::OnceLock::new()).collect(),
        })
    }

    /// Number of children.
    #[must_use]
    pub fn len(&self) -> usize {
        self.children.fields.len()
    }

    /// Always false: a union has at least one child.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Whether evaluation goes through the bounding-volume hierarchy.
    #[must_use]
    pub fn uses_bvh(&self) -> bool {
        self.children.bvh.is_some()
    }
}

/// Children up to which CSG nodes evaluate batches child by child (each
/// child's own batch evaluation, coherent for meshes) instead of point by
/// point with the bounding-box pruning of [`Union::value`].
const BATCH_CHILDREN: usize = 4;

impl ScalarField for Union {
    fn value(&self, p: DVec3) -> f64 {
        self.children.min_at(p).0
    }
    /// A union of one child (an operand alone, as a restriction of a
    /// larger union is) has its sign: the clamp by the child's padded
    /// bounds is positive only outside them, where the child is too.
    fn sign_is_crossing_parity(&self) -> bool {
        self.children.fields.len() == 1 && self.children.fields[0].sign_is_crossing_parity()
    }
    fn values(&self, points: &[DVec3], out: &mut [f64]) {
        let c = &self.children;
        if c.fields.len() > BATCH_CHILDREN {
            for (o, &p) in out.iter_mut().zip(points) {
                *o = self.value(p);
            }
            return;
        }
        // The minimum over all children equals the pruned one of `value`
        // (a child is pruned only where it cannot be below the minimum).
        let n = points.len();
        if self.values_anchored(points, out) {
            return;
        }
        out[..n].fill(f64::INFINITY);
        let mut tmp = vec![0.0; n];
        for i in 0..c.fields.len() {
            c.fields[i].values(points, &mut tmp);
            if let Some(bx) = &c.boxes[i] {
                for (t, &p) in tmp.iter_mut().zip(points) {
                    *t = t.max(bx.value(p));
                }
            }
            for (o, &t) in out.iter_mut().zip(&tmp) {
                *o = o.min(t);
            }
        }
    }
    fn interval(&self, b: &Aabb) -> Interval {
        self.children.min_interval(b)
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        match self.children.min_at(p).1 {
            Some(i) => {
                let c = &self.children;
                match &c.boxes[i] {
                    Some(bx) if bx.value(p) > c.fields[i].value(p) => {
                        crate::num::gradient_of(|x, y, z| bx.cuboid.eval(x, y, z), p - bx.center)
                    }
                    _ => c.fields[i].gradient(p),
                }
            }
            None => DVec3::ZERO,
        }
    }
    fn lipschitz(&self) -> Option<f64> {
        self.children.lipschitz()
    }
    fn bounds(&self) -> Option<Aabb> {
        self.children.bounds()
    }
    fn pieces(&self, b: &Aabb, out: &mut Vec<Piece>) -> bool {
        self.pieces_and_sign(b, out, false).0
    }
    fn pieces_of_octants(
        &self,
        parent: &Aabb,
        octants: &[Aabb; 8],
        out: &mut [Vec<Piece>; 8],
    ) -> [bool; 8] {
        // `pieces` for each octant, with each child asked once for all
        // eight (a mesh child answers from one traversal): the children
        // whose bounds meet an octant, in index order, each one's pieces.
        let c = &self.children;
        let near: [Vec<usize>; 8] = std::array::from_fn(|o| c.meeting(&octants[o]));
        let start: [usize; 8] = std::array::from_fn(|o| out[o].len());
        let mut ok = [true; 8];
        let mut mine: [Vec<Piece>; 8] = Default::default();
        for i in c.meeting(parent) {
            let wanted: [bool; 8] =
                std::array::from_fn(|o| ok[o] && near[o].binary_search(&i).is_ok());
            if !wanted.contains(&true) {
                continue;
            }
            for m in &mut mine {
                m.clear();
            }
            let got = c.fields[i].pieces_of_octants(parent, octants, &mut mine);
            for o in 0..8 {
                if !wanted[o] {
                    continue;
                }
                if got[o] {
                    out[o].append(&mut mine[o]);
                } else {
                    out[o].truncate(start[o]);
                    ok[o] = false;
                }
            }
        }
        ok
    }
    fn meets_surface(&self, b: &Aabb) -> Option<bool> {
        // Children whose bounds miss `b` are positive there: they neither
        // meet nor hide anything.
        let c = &self.children;
        combined_meets(c.meeting(b).into_iter().map(|i| &c.fields[i]), b, -1.0).meets
    }
    fn meets_surface_restricted(&self, b: &Aabb) -> (Option<bool>, Option<&dyn ScalarField>) {
        let c = &self.children;
        let near = c.meeting(b);
        let m = combined_meets(near.iter().map(|&i| &c.fields[i]), b, -1.0);
        let sole = match (m.meets, m.sole) {
            (Some(true), Some(k)) => {
                let quiet: Vec<(usize, f64)> = m.quiet.iter().map(|&(q, v)| (near[q], v)).collect();
                self.sole_child(b, near[k], &quiet)
            }
            _ => None,
        };
        (m.meets, sole)
    }
}

/// [`ScalarField::meets_surface`] of a minimum (`covering = -1`, a union)
/// or maximum (`covering = 1`, an intersection) of `fields`: its surface
/// lies on theirs, so none meets `b` where no child's does; and where some
/// child's does, a child without surface on `b` whose sign there (it has
/// one) is `covering` hides all the others' (one value query at the
/// centre, which spares splitting the boxes around an operand's surface
/// inside another operand down to `eps`).
fn combined_meets<'a>(fields: impl Iterator<Item = &'a Field>, b: &Aabb, covering: f64) -> Meets {
    let mut unknown = false;
    let mut meeting = Vec::new();
    let mut quiet: Vec<(usize, f64)> = Vec::new();
    let fields: Vec<&Field> = fields.collect();
    for (k, f) in fields.iter().enumerate() {
        match f.meets_surface(b) {
            Some(true) => meeting.push(k),
            Some(false) => quiet.push((k, 0.0)),
            None => unknown = true,
        }
    }
    if meeting.is_empty() {
        return Meets {
            meets: (!unknown).then_some(false),
            sole: None,
            quiet: Vec::new(),
        };
    }
    let p = b.center();
    for (k, v) in &mut quiet {
        *v = fields[*k].value(p);
        if *v * covering > 0.0 {
            return Meets {
                meets: Some(false),
                sole: None,
                quiet: Vec::new(),
            };
        }
    }
    Meets {
        meets: Some(true),
        sole: (!unknown && meeting.len() == 1).then(|| meeting[0]),
        quiet,
    }
}

/// What [`combined_meets`] found: the answer; when it is `Some(true)` and
/// only one field's surface may meet the box (every other could tell), that
/// field; and the others' values at the box's centre. Fields by their
/// position in the iteration.
struct Meets {
    meets: Option<bool>,
    sole: Option<usize>,
    quiet: Vec<(usize, f64)>,
}

impl Union {
    /// Child `i` (the only one whose surface may meet `b`), when it alone
    /// is the union on `b`: every other child is above it across `b`
    /// (Lipschitz bounds from the values at the centre, `quiet` holding
    /// those already known, by child index; children whose bounds stay
    /// farther from `b` than child `i`'s upper bound are above it by their
    /// box clamp) and child `i`'s own box clamp is below it, so the minimum
    /// of the clamped children is child `i`'s value itself.
    fn sole_child(&self, b: &Aabb, i: usize, quiet: &[(usize, f64)]) -> Option<&dyn ScalarField> {
        let c = &self.children;
        let lipschitz = |f: &Field| f.lipschitz().filter(|l| l.is_finite() && *l >= 0.0);
        let p = b.center();
        let r = 0.5 * b.diagonal();
        // Bounds widened well beyond the rounding of the distances and
        // values (relative to the coordinates' and the box's size).
        let slack = 1e-9 * (b.min.abs().max(b.max.abs()).max_element() + r);
        let reach = |l: f64| l * r * (1.0 + 1e-9) + slack;
        let li = lipschitz(&c.fields[i])?;
        let v = c.fields[i].value(p);
        let (lo, hi) = (v - reach(li), v + reach(li));
        if !(lo.is_finite() && hi.is_finite()) {
            return None;
        }
        // Child i as this union clamps it: the child itself where its box
        // clamp stays below it, else the union of it alone (the same clamp).
        let clamped = match &c.boxes[i] {
            Some(bx) if bx.value(p).is_nan() || bx.value(p) + reach(1.0) >= lo => {
                if c.fields.len() == 1 {
                    return None;
                }
                let solo = self.solo[i].get_or_init(|| Union {
                    children: Children::new(vec![c.fields[i].clone()]),
                    solo: vec![std::sync::OnceLock::new()],
                });
                (solo as &dyn ScalarField, hi.max(bx.value(p) + reach(1.0)))
            }
            _ => (&*c.fields[i] as &dyn ScalarField, hi),
        };
        let (field, hi) = clamped;
        for j in c.meeting(&b.padded(hi.max(0.0) + slack)) {
            if j == i {
                continue;
            }
            let vj = match quiet.iter().find(|q| q.0 == j) {
                Some(&(_, vj)) => vj,
                None => c.fields[j].value(p),
            };
            let by_value = vj - reach(lipschitz(&c.fields[j])?);
            let by_box = c.boxes[j]
                .as_ref()
                .map_or(f64::NEG_INFINITY, |bx| bx.value(p) - reach(1.0));
            // (NaN bounds never rule a child out.)
            let lower = by_value.max(by_box);
            if lower.is_nan() || lower <= hi {
                return None;
            }
        }
        Some(field)
    }

    /// [`ScalarField::values`] for a batch of nearby points (an octree's
    /// corners in Morton order) of children with Lipschitz bounds: every
    /// child is evaluated at every eighth point (an anchor), which bounds
    /// it at the seven points after; a child is then evaluated only where
    /// those bounds do not rule it out of the minimum (its lower bound
    /// above another child's upper bound). The minimum is exactly the one
    /// over all children: a skipped child is above the child with the
    /// smallest upper bound, which is never skipped. Near one operand's
    /// surface and away from the other's, about one evaluation per point
    /// instead of two. `false` (nothing written) when it does not apply.
    fn values_anchored(&self, points: &[DVec3], out: &mut [f64]) -> bool {
        const STRIDE: usize = 8;
        let c = &self.children;
        let (n, k) = (points.len(), c.fields.len());
        if k < 2 || n < 2 * STRIDE {
            return false;
        }
        let Some(lips) = c
            .fields
            .iter()
            .map(|f| f.lipschitz().filter(|l| l.is_finite() && *l >= 0.0))
            .collect::<Option<Vec<f64>>>()
        else {
            return false;
        };
        let anchors: Vec<DVec3> = points.iter().step_by(STRIDE).copied().collect();
        let at: Vec<Vec<f64>> = c
            .fields
            .iter()
            .map(|f| {
                let mut v = vec![0.0; anchors.len()];
                f.values(&anchors, &mut v);
                v
            })
            .collect();
        // Each point's distance to its anchor and each child's box clamp,
        // computed once.
        let dist: Vec<f64> = (0..n)
            .map(|j| points[j].distance(anchors[j / STRIDE]))
            .collect();
        let boxed: Vec<Option<Vec<f64>>> = c
            .boxes
            .iter()
            .map(|b| {
                b.as_ref()
                    .map(|bx| points.iter().map(|&p| bx.value(p)).collect())
            })
            .collect();
        let clamp = |i: usize, j: usize, v: f64| match &boxed[i] {
            Some(bv) => v.max(bv[j]),
            None => v,
        };
        // Bounds of child i at point j (its box clamp included), widened
        // well beyond the rounding of the distances and values.
        let bounds = |i: usize, j: usize| {
            let v = at[i][j / STRIDE];
            let r = lips[i] * dist[j] * (1.0 + 1e-9) + 1e-9 * (v.abs() + 1e-300);
            if !(v.is_finite() && r.is_finite()) {
                return (f64::NEG_INFINITY, f64::INFINITY);
            }
            (clamp(i, j, v - r), clamp(i, j, v + r))
        };
        let (lower, upper): (Vec<Vec<f64>>, Vec<f64>) = {
            let mut upper = vec![f64::INFINITY; n];
            let lower = (0..k)
                .map(|i| {
                    (0..n)
                        .map(|j| {
                            let (lo, hi) = bounds(i, j);
                            upper[j] = upper[j].min(hi);
                            lo
                        })
                        .collect()
                })
                .collect();
            (lower, upper)
        };
        out[..n].fill(f64::INFINITY);
        let mut wanted = Vec::with_capacity(n);
        let mut pts = Vec::with_capacity(n);
        let mut vals = Vec::with_capacity(n);
        for (i, at_i) in at.iter().enumerate() {
            wanted.clear();
            wanted.extend((0..n).filter(|&j| {
                if j % STRIDE == 0 {
                    return false;
                }
                // NaN bounds never rule a child out.
                let ruled_out = lower[i][j] > upper[j];
                !ruled_out
            }));
            pts.clear();
            pts.extend(wanted.iter().map(|&j| points[j]));
            vals.clear();
            vals.resize(pts.len(), 0.0);
            c.fields[i].values(&pts, &mut vals);
            for (&j, &v) in wanted.iter().zip(&vals) {
                out[j] = out[j].min(clamp(i, j, v));
            }
            for (a, &v) in at_i.iter().enumerate() {
                let j = a * STRIDE;
                out[j] = out[j].min(clamp(i, j, v));
            }
        }
        true
    }

    /// [`ScalarField::pieces`], and with `need_sign` (for [`Difference`])
    /// whether the union is certainly negative on `b` (then nothing is
    /// added). Pieces are asked first: a box that no child's surface meets
    /// needs no enclosure at all (the common case far from the surface);
    /// otherwise a child without pieces there is sign-definite, and if
    /// negative it hides every other child's surface.
    fn pieces_and_sign(&self, b: &Aabb, out: &mut Vec<Piece>, need_sign: bool) -> (bool, bool) {
        let c = &self.children;
        let near = c.meeting(b);
        let start = out.len();
        let mut pieceless = Vec::new();
        for &i in &near {
            let before = out.len();
            if !c.fields[i].pieces(b, out) {
                out.truncate(start);
                return (false, false);
            }
            if out.len() == before {
                pieceless.push(i);
            }
        }
        // Without `need_sign` the pieces are returned as they are: a child
        // without pieces may hide the others' surface (if negative on `b`),
        // but deciding that costs an enclosure of that child, for a mesh a
        // distance query from deep inside or far outside it, which costs
        // more than the hidden pieces do (the criteria filter crossings by
        // the union's own sign): 7.2 s -> 5.9 s for the armadillo union at
        // 1/512, no change for unions of primitives.
        if !need_sign {
            return (true, false);
        }
        if pieceless
            .iter()
            .any(|&i| c.child_interval(i, b).is_negative())
        {
            out.truncate(start);
            return (true, true);
        }
        (true, false)
    }
}

/// `max` over the children: the intersection of their solids.
pub struct Intersection {
    fields: Vec<Field>,
}

impl std::fmt::Debug for Intersection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Intersection")
            .field("children", &self.fields.len())
            .finish()
    }
}

impl Intersection {
    /// The intersection of `children`.
    ///
    /// # Errors
    /// [`CsgError::NoOperands`] for no children.
    pub fn new(children: Vec<Field>) -> Result<Self, CsgError> {
        if children.is_empty() {
            return Err(CsgError::NoOperands("intersection"));
        }
        Ok(Intersection { fields: children })
    }

    fn argmax(&self, p: DVec3) -> (f64, usize) {
        let mut best = (f64::NEG_INFINITY, 0);
        for (i, f) in self.fields.iter().enumerate() {
            let v = f.value(p);
            if v > best.0 {
                best = (v, i);
            }
        }
        best
    }
}

fn max_lipschitz(fields: &[Field]) -> Option<f64> {
    fields
        .iter()
        .try_fold(0.0, |l: f64, f| Some(l.max(f.lipschitz()?)))
}

impl ScalarField for Intersection {
    fn value(&self, p: DVec3) -> f64 {
        self.argmax(p).0
    }
    fn values(&self, points: &[DVec3], out: &mut [f64]) {
        let n = points.len();
        self.fields[0].values(points, out);
        let mut tmp = vec![0.0; n];
        for f in &self.fields[1..] {
            f.values(points, &mut tmp);
            for (o, &t) in out.iter_mut().zip(&tmp) {
                *o = o.max(t);
            }
        }
    }
    fn interval(&self, b: &Aabb) -> Interval {
        let mut it = self.fields.iter().map(|f| f.interval(b));
        let first = it.next().expect("at least one child");
        it.fold(first, Interval::max)
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        self.fields[self.argmax(p).1].gradient(p)
    }
    fn lipschitz(&self) -> Option<f64> {
        max_lipschitz(&self.fields)
    }
    fn bounds(&self) -> Option<Aabb> {
        self.fields
            .iter()
            .filter_map(|f| f.bounds())
            .reduce(|a, b| a.intersection(&b))
    }
    fn pieces(&self, b: &Aabb, out: &mut Vec<Piece>) -> bool {
        // Pieces first (no enclosure needed where no child's surface meets
        // the box); a child without pieces is sign-definite there, and if
        // positive it hides every other child's surface.
        let start = out.len();
        let mut pieceless = Vec::new();
        for f in &self.fields {
            let before = out.len();
            if !f.pieces(b, out) {
                out.truncate(start);
                return false;
            }
            if out.len() == before {
                pieceless.push(f);
            }
        }
        if out.len() > start && pieceless.iter().any(|f| f.interval(b).is_positive()) {
            out.truncate(start);
        }
        true
    }
    fn meets_surface(&self, b: &Aabb) -> Option<bool> {
        combined_meets(self.fields.iter(), b, 1.0).meets
    }
}

/// `max(first, -min(rest))`: `first` minus the union of the others.
pub struct Difference {
    first: Field,
    minus: Union,
}

impl std::fmt::Debug for Difference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Difference")
            .field("minus", &self.minus)
            .finish()
    }
}

impl Difference {
    /// `first` minus every field of `minus` (a difference with nothing to
    /// subtract is `first` itself).
    ///
    /// # Errors
    /// Never today; kept fallible like the other CSG constructors.
    pub fn new(first: Field, minus: Vec<Field>) -> Result<Self, CsgError> {
        let minus = if minus.is_empty() {
            // max(f, -inf-like): subtract an empty solid.
            Union::new(vec![Arc::new(Nothing) as Field])?
        } else {
            Union::new(minus)?
        };
        Ok(Difference { first, minus })
    }
}

/// The empty solid: `+inf` everywhere.
#[derive(Clone, Copy, Debug)]
struct Nothing;

impl ScalarField for Nothing {
    fn value(&self, _: DVec3) -> f64 {
        f64::INFINITY
    }
    fn interval(&self, _: &Aabb) -> Interval {
        Interval::new(f64::INFINITY, f64::INFINITY)
    }
    fn gradient(&self, _: DVec3) -> DVec3 {
        DVec3::ZERO
    }
    fn lipschitz(&self) -> Option<f64> {
        Some(0.0)
    }
    fn bounds(&self) -> Option<Aabb> {
        Some(Aabb::EMPTY)
    }
    fn pieces(&self, _: &Aabb, _: &mut Vec<Piece>) -> bool {
        true
    }
    fn meets_surface(&self, _: &Aabb) -> Option<bool> {
        Some(false)
    }
}

impl ScalarField for Difference {
    fn value(&self, p: DVec3) -> f64 {
        self.first.value(p).max(-self.minus.value(p))
    }
    fn values(&self, points: &[DVec3], out: &mut [f64]) {
        let n = points.len();
        self.first.values(points, out);
        let mut tmp = vec![0.0; n];
        self.minus.values(points, &mut tmp);
        for (o, &t) in out.iter_mut().zip(&tmp) {
            *o = o.max(-t);
        }
    }
    fn interval(&self, b: &Aabb) -> Interval {
        self.first.interval(b).max(-self.minus.interval(b))
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        if self.first.value(p) >= -self.minus.value(p) {
            self.first.gradient(p)
        } else {
            -self.minus.gradient(p)
        }
    }
    fn lipschitz(&self) -> Option<f64> {
        Some(self.first.lipschitz()?.max(self.minus.lipschitz()?))
    }
    fn bounds(&self) -> Option<Aabb> {
        self.first.bounds()
    }
    fn pieces(&self, b: &Aabb, out: &mut Vec<Piece>) -> bool {
        // max(first, -minus): no surface where first is positive or minus
        // negative (the result is positive), nor where first is negative
        // and minus positive (negative). Pieces first; enclosures only for
        // operands that have none on the box and whose sign then matters.
        let start = out.len();
        if !self.first.pieces(b, out) {
            out.truncate(start);
            return false;
        }
        let first_has = out.len() > start;
        let mut minus = Vec::new();
        let (ok, minus_negative) = self.minus.pieces_and_sign(b, &mut minus, first_has);
        if !ok {
            out.truncate(start);
            return false;
        }
        if minus_negative {
            out.truncate(start);
            return true;
        }
        if !first_has && (minus.is_empty() || self.first.interval(b).is_positive()) {
            return true;
        }
        for mut piece in minus {
            piece.flipped = !piece.flipped;
            out.push(piece);
        }
        true
    }
    fn meets_surface(&self, b: &Aabb) -> Option<bool> {
        // `max(first, -minus)`: the surface lies on the operands'; an
        // operand without surface on `b` has one sign there, and `first`
        // positive or `minus` negative makes the result positive.
        let first = self.first.meets_surface(b)?;
        let Some(minus) = self.minus.meets_surface(b) else {
            return first.then_some(true);
        };
        if !first && !minus {
            return Some(false);
        }
        let p = b.center();
        let hidden = (!first && self.first.value(p) > 0.0) || (!minus && self.minus.value(p) < 0.0);
        Some(!hidden)
    }
}
