//! The Hausdorff bound of a flat leaf (a cell larger than eps whose surface
//! is a plane's section of it, `crate::octree` `flat.rs`), measured from
//! its placed polygon.

use tp_field::DVec3;

use crate::octree::lattice::VertexKind;

use super::{Key, Leaves};

impl Leaves<'_> {
    /// The largest distance between a loop vertex of flat leaf `leaf` and
    /// the point it stands for: the crossing of its lattice edge's line
    /// with the leaf's plane `n . x = d`. The plane's section of the cell
    /// is the convex polygon of those points (the crossings of the cell's
    /// edges are its corners, the others lie on its sides) and the loop is
    /// fanned from its centroid or from a vertex, so moving every point to
    /// its vertex moves each fan triangle by at most this distance: it
    /// bounds the two-sided Hausdorff distance between the leaf's polygon
    /// and its surface. A loop with any other vertex (a face point, a
    /// feature vertex, a chord's middle) gets the leaf's diagonal, as a
    /// cell of eps does.
    pub(super) fn flat_error(
        &self,
        leaf: usize,
        (n, d): (DVec3, f64),
        lp: &[Key],
        position: impl Fn(Key) -> DVec3,
        extra: bool,
    ) -> f64 {
        let b = self.tree.leaf_box(&self.tree.leaves()[leaf]);
        let scale = b.min.abs().max(b.max.abs()).max_element();
        let mut worst = 0.0f64;
        for &k in lp {
            let along = n[k.edge().axis()].abs();
            if extra || !matches!(k.kind(), VertexKind::Crossing(_)) || along < 1e-9 {
                return b.diagonal();
            }
            let p = position(k);
            worst = worst.max((n.dot(p) - d).abs() / along);
        }
        // The plane's equation and the vertices carry rounding errors of
        // a few units in the last place of the coordinates.
        worst + 1e-12 * scale
    }
}
