//! A hash grid of triangles by their bounding boxes, for the triangles near
//! a new one (the self-intersection test of a collapse). Entries go stale
//! when a triangle moves or dies; queries skip them, and the grid is
//! rebuilt when stale entries pile up or triangles outgrow its cells.

use rustc_hash::FxHashMap;
use tp_field::DVec3;

pub(super) struct TriGrid {
    cell: f64,
    cells: FxHashMap<[i32; 3], Vec<u32>>,
    entries: usize,
}

impl TriGrid {
    /// An empty grid of cubic cells of edge `cell`.
    pub(super) fn new(cell: f64) -> TriGrid {
        TriGrid {
            cell,
            cells: FxHashMap::default(),
            entries: 0,
        }
    }

    pub(super) fn entries(&self) -> usize {
        self.entries
    }

    fn range(&self, lo: DVec3, hi: DVec3) -> ([i32; 3], [i32; 3]) {
        let k = |x: f64| (x / self.cell).floor().clamp(-1e9, 1e9) as i32;
        ([k(lo.x), k(lo.y), k(lo.z)], [k(hi.x), k(hi.y), k(hi.z)])
    }

    /// Files triangle `t` with corners `p` under every cell its box meets.
    pub(super) fn insert(&mut self, t: u32, p: &[DVec3; 3]) {
        let (lo, hi) = self.range(p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]));
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    self.cells.entry([x, y, z]).or_default().push(t);
                    self.entries += 1;
                }
            }
        }
    }

    /// Calls `visit` with every triangle filed under a cell that the box
    /// `lo..hi` meets (a triangle may come more than once, and stale).
    pub(super) fn near(&self, lo: DVec3, hi: DVec3, mut visit: impl FnMut(u32)) {
        let (a, b) = self.range(lo, hi);
        for x in a[0]..=b[0] {
            for y in a[1]..=b[1] {
                for z in a[2]..=b[2] {
                    if let Some(list) = self.cells.get(&[x, y, z]) {
                        list.iter().for_each(|&t| visit(t));
                    }
                }
            }
        }
    }
}
