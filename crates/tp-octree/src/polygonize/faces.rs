//! A leaf's faces cut into the squares of its finer neighbours, and the
//! chords of each square: its crossings (on the finest sampled sub-edges)
//! joined as its star point's side dictates.

use crate::criteria::{face_chords, segment_crossings};
use crate::octree::lattice::{Corner, EdgeKey, FaceKey, VertexKey};
use crate::octree::Leaf;

use super::{Key, Leaves, Scratch};

/// One square of a face's quadtree: lower corner (3D lattice, the face
/// axis fixed) and size.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) struct Square {
    o: [u32; 3],
    s: u32,
}

impl Leaves<'_> {
    /// The chords of every finest square of `leaf`'s faces (each face
    /// descended as a quadtree where a square's centre was sampled), in
    /// `sc.chords`; `case` gives the leaf's corner signs if known.
    pub(super) fn leaf_chords(&self, leaf: &Leaf, case: Option<u8>, sc: &mut Scratch) {
        let s = self.tree.lattice_size(leaf.level);
        // The sign of a lattice point: from the leaf's corner signs where
        // it is a corner, else from the samples.
        let neg = |p: [u32; 3]| match (Corner::at(p, leaf.min, s), case) {
            (Some(c), Some(case)) => c.is_negative_in(case),
            _ => self.neg(p),
        };
        sc.chords.clear();
        sc.lone.clear();
        for f in 0..6 {
            let (axis, side) = (f / 2, f as u32 % 2);
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let mut o = leaf.min;
            o[axis] += side * s;
            sc.stack.push(Square { o, s });
            while let Some(sq) = sc.stack.pop() {
                let h = sq.s / 2;
                let mut centre = sq.o;
                centre[u] += h;
                centre[v] += h;
                if sq.s > 1 && self.tree.value_at_size(centre, h).is_some() {
                    for (du, dv) in [(0, 0), (h, 0), (0, h), (h, h)] {
                        let mut c = sq.o;
                        c[u] += du;
                        c[v] += dv;
                        sc.stack.push(Square { o: c, s: h });
                    }
                    continue;
                }
                self.square_chords(sq, axis, side == 1, &neg, sc);
            }
        }
    }

    /// The chords of one finest square of a leaf's face (normal `axis`,
    /// outward normal along `+axis` if `upper`), pushed to `sc.chords`.
    fn square_chords(
        &self,
        sq: Square,
        axis: usize,
        upper: bool,
        neg: &impl Fn([u32; 3]) -> bool,
        sc: &mut Scratch,
    ) {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let log = sq.s.trailing_zeros();
        let at = |du: u32, dv: u32| {
            let mut p = sq.o;
            p[u] += du * sq.s;
            p[v] += dv * sq.s;
            p
        };
        // Counter-clockwise seen from outside the leaf.
        let c = if upper {
            [at(0, 0), at(1, 0), at(1, 1), at(0, 1)]
        } else {
            [at(0, 0), at(0, 1), at(1, 1), at(1, 0)]
        };
        let neg = c.map(neg);
        // Side i runs from corner i to corner i + 1: its lattice edge (lower
        // end, axis) and whether the walk goes along it upwards.
        let sides: [([u32; 3], usize, bool); 4] = std::array::from_fn(|i| {
            let (p, q) = (c[i], c[(i + 1) % 4]);
            let a = if p[u] != q[u] { u } else { v };
            let forward = p[a] < q[a];
            (if forward { p } else { q }, a, forward)
        });
        sc.keys.clear();
        sc.side_of.clear();
        sc.after.clear();
        for (i, &(lo, a, forward)) in sides.iter().enumerate() {
            let count = if neg[i] != neg[(i + 1) % 4] {
                1
            } else if self.tree.hints().is_double(EdgeKey::new(lo, a, log)) {
                2
            } else {
                0
            };
            sc.side.clear();
            self.side_crossings(lo, a, log, count, &mut sc.side);
            if !forward {
                sc.side.reverse();
            }
            for (j, &k) in sc.side.iter().enumerate() {
                sc.keys.push(k);
                sc.side_of.push(i as u8);
                sc.after.push(neg[i] != (j % 2 == 0));
            }
        }
        let n = sc.keys.len();
        if n == 0 {
            return;
        }
        let star_neg = n >= 4
            && self
                .tree
                .hints()
                .face_star_neg(FaceKey::new(sq.o, axis, log))
                .unwrap_or(false);
        let (keys, side_of, after, chords) = (&sc.keys, &sc.side_of, &sc.after, &mut sc.chords);
        face_chords(
            n,
            |i| after[i],
            star_neg,
            |i, j| {
                let mid = (side_of[i] == side_of[j]).then(|| {
                    let (lo, a, _) = sides[usize::from(side_of[i])];
                    // The square lies on the upper side of this side along the
                    // third axis if the side is at the square's lower bound.
                    let w = 3 - axis - a;
                    let upper = lo[w] == sq.o[w];
                    VertexKey::middle(EdgeKey::new(lo, a, log), axis, upper)
                });
                chords.push((keys[i], keys[j], mid));
            },
        );
        if sc.record && n == 2 {
            if let Some(&(a, b, None)) = sc.chords.last() {
                sc.lone.push((a, b, sq.o, sq.s, axis));
            }
        }
    }

    /// The keys of the `count` crossings of the lattice edge from `lo`
    /// along `axis` of length `2^log`, in order from `lo`, each on the
    /// finest sampled sub-edge that holds it.
    pub(super) fn side_crossings(
        &self,
        lo: [u32; 3],
        axis: usize,
        log: u32,
        count: u8,
        out: &mut Vec<Key>,
    ) {
        if count == 0 {
            return;
        }
        if log > 0 {
            let mut mid = lo;
            mid[axis] += 1 << (log - 1);
            if let Some(vm) = self.tree.value_at_size(mid, 1 << (log - 1)) {
                let (neg_lo, neg_mid) = (self.neg(lo), vm < 0.0);
                let h = log - 1;
                if count == 1 {
                    let from = if neg_mid != neg_lo { lo } else { mid };
                    return self.side_crossings(from, axis, h, 1, out);
                }
                if neg_mid != neg_lo {
                    self.side_crossings(lo, axis, h, 1, out);
                    return self.side_crossings(mid, axis, h, 1, out);
                }
                // Both crossings in one half: which one is recorded by the
                // certified leaf that has it as an edge, or counted again.
                let lower = if self.tree.hints().is_double(EdgeKey::new(lo, axis, h)) {
                    Some(true)
                } else if self.tree.hints().is_double(EdgeKey::new(mid, axis, h)) {
                    Some(false)
                } else {
                    let (pa, pm) = (self.tree.point(lo), self.tree.point(mid));
                    segment_crossings(self.field, pa, pm, neg_lo, neg_lo).map(|x| x.count == 2)
                };
                match lower {
                    Some(true) => return self.side_crossings(lo, axis, h, 2, out),
                    Some(false) => return self.side_crossings(mid, axis, h, 2, out),
                    None => self.fail(),
                }
            }
        }
        let e = EdgeKey::new(lo, axis, log);
        out.extend((0..count).map(|j| VertexKey::crossing(e, j)));
    }
}
