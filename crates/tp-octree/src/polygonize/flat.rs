//! The Hausdorff bound of a flat leaf (a cell larger than eps whose surface
//! lies in a few planes, `crate::planar`), measured from its placed
//! polygon.

use tp_field::DVec3;

use crate::octree::lattice::VertexKind;
use crate::planar::Planar;

use super::{Key, Leaves};

impl Leaves<'_> {
    /// A bound on the two-sided Hausdorff distance between the polygon of
    /// flat leaf `leaf` (its only loop `lp`, with the face points `bend(j)`
    /// after `lp[j]`, fanned from the feature `vertex` if it has one, else
    /// from one of its own vertices or their centroid) and the surface in
    /// it, or the leaf's diagonal when it cannot be shown smaller.
    ///
    /// The surface is a cone from any point `c*` where the planes it uses
    /// meet, cut off by the cell (`crate::planar`), so it is the union of
    /// the segments from `c*` to the closed curve it draws on the cell's
    /// boundary. That curve runs through the exact points the loop's
    /// vertices stand for (each crossing's point on its lattice edge, each
    /// face point's bend where two planes meet a face), straight from one
    /// to the next when each such segment lies on the surface (checked).
    /// The fan's triangles join the fan's centre `c` to the placed polygon,
    /// so mapping `c* + t (x - c*)` to `c + t (p - c)` (with `p` the
    /// placed counterpart of `x`, linear along the segments) moves no point
    /// by more than the largest of `|c - c*|` and `|p - x|` at the
    /// vertices. With one plane `c*` is the exact point matching the fan's
    /// centre (any point of the convex section will do); with more, the
    /// fan must start at a feature vertex, and `c*` is its nearest point
    /// where the planes meet, which must lie in the cell.
    pub(super) fn planar_error(
        &self,
        leaf: usize,
        planar: &Planar,
        lp: &[Key],
        position: impl Fn(Key) -> DVec3,
        bend: impl Fn(usize) -> Option<DVec3>,
        vertex: Option<DVec3>,
    ) -> f64 {
        let l = &self.tree.leaves()[leaf];
        let b = self.tree.leaf_box(l);
        let diag = b.diagonal();
        let scale = b.min.abs().max(b.max.abs()).max_element();
        let tol = 1e-9 * diag + 1e-12 * scale;
        let size = self.tree.lattice_size(l.level);
        // The exact points, in the loop's order, with the placed ones.
        let (mut exact, mut placed) = (Vec::new(), Vec::new());
        // Each crossing's exact point on its lattice edge, then each middle
        // vertex's: where the surface bends between its two crossings on
        // its square's face.
        let mut xs: Vec<Option<DVec3>> = Vec::with_capacity(lp.len());
        for &k in lp {
            let e = k.edge();
            xs.push(match k.kind() {
                VertexKind::Crossing(nth) => {
                    let (a, z) = (self.tree.point(e.lo()), self.tree.point(e.hi()));
                    let x = planar.crossing(a, z, usize::from(nth), tol);
                    if x.is_none() {
                        return diag;
                    }
                    x
                }
                VertexKind::Middle { .. } => None,
            });
        }
        let n = lp.len();
        for j in 0..n {
            let VertexKind::Middle { normal, .. } = lp[j].kind() else {
                continue;
            };
            let (before, after) = (xs[(j + n - 1) % n], xs[(j + 1) % n]);
            let at = self.tree.point(lp[j].edge().lo())[normal];
            let bent = before
                .zip(after)
                .and_then(|(x, y)| planar.bend(x, y, normal, at, tol));
            let Some(x) = bent else {
                return diag;
            };
            xs[j] = Some(x);
        }
        let xs: Vec<DVec3> = xs.into_iter().flatten().collect();
        for j in 0..n {
            exact.push(xs[j]);
            placed.push(position(lp[j]));
            let Some(f) = bend(j) else {
                continue;
            };
            // The face of the cell holding both lattice edges.
            let next = (j + 1) % n;
            let (ea, eb) = (lp[j].edge(), lp[next].edge());
            let faces: Vec<(usize, u32)> = (0..3)
                .filter(|&k| k != ea.axis() && k != eb.axis())
                .flat_map(|k| [(k, l.min[k]), (k, l.min[k] + size)])
                .filter(|&(k, at)| ea.lo()[k] == at && eb.lo()[k] == at)
                .collect();
            let [(axis, at)] = faces[..] else {
                return diag;
            };
            let mut p = l.min;
            p[axis] = at;
            let at = self.tree.point(p)[axis];
            let Some(x) = planar.bend(xs[j], xs[next], axis, at, tol) else {
                return diag;
            };
            exact.push(x);
            placed.push(f);
        }
        let m = exact.len();
        if !(0..m).all(|i| planar.segment_on_surface(exact[i], exact[(i + 1) % m], tol)) {
            return diag;
        }
        let mut worst = exact
            .iter()
            .zip(&placed)
            .fold(0.0f64, |w, (x, p)| w.max(x.distance(*p)));
        match vertex {
            Some(v) => {
                let Some(c) = planar.apex(v) else {
                    return diag;
                };
                let (lo, hi) = (b.min - DVec3::splat(tol), b.max + DVec3::splat(tol));
                if !(c.cmpge(lo).all() && c.cmple(hi).all()) {
                    return diag;
                }
                worst = worst.max(c.distance(v));
            }
            // The loop's own centre stands for the same combination of the
            // exact points, on the convex section of one plane only.
            None if planar.used().count_ones() != 1 => return diag,
            None => {}
        }
        // The stretches shorter than `tol` the checks ignore, and the
        // rounding errors of the planes' equations and the vertices (a few
        // units in the last place of the coordinates).
        worst + 2.0 * tol + 1e-12 * scale
    }
}
