//! The chords of a leaf closed into loops, one polygon each, and the
//! vertex each is fanned from.

use crate::octree::lattice::VertexKind;
use crate::octree::Leaf;

use super::{Key, Leaves, Scratch};

/// The polygons of a run of cells: their vertices, one polygon after the
/// other, and per polygon its length and the position in it of the vertex
/// to fan it from, or `None` to fan it from a new vertex at its centroid.
#[derive(Default)]
pub(super) struct Loops {
    pub(super) keys: Vec<Key>,
    pub(super) loops: Vec<(u32, Option<u32>)>,
    /// Runs of `keys` by the field of the leaf they came from: (index in
    /// [`Leaves::fields`], number of keys).
    pub(super) owners: Vec<(u32, u32)>,
    /// The leaf of each polygon (index in [`crate::Octree::leaves`]).
    pub(super) leaf: Vec<u32>,
}

impl Loops {
    /// The polygons with their first vertex's position in `keys`.
    pub(super) fn iter(&self) -> impl Iterator<Item = (&[Key], Option<usize>)> {
        self.loops.iter().scan(0usize, |at, &(n, apex)| {
            let start = *at;
            *at += n as usize;
            Some((&self.keys[start..*at], apex.map(|a| a as usize)))
        })
    }
}

/// The faces (bit `2 * axis + side`) of the cell at `min` of size `s` that
/// hold the vertex `key`.
fn faces_of(key: Key, min: [u32; 3], s: u32) -> u8 {
    let edge = key.edge();
    let lo = edge.lo();
    let on = |k: usize| {
        u8::from(lo[k] == min[k]) << (2 * k) | u8::from(lo[k] == min[k] + s) << (2 * k + 1)
    };
    match key.kind() {
        VertexKind::Middle { normal, .. } => on(normal),
        VertexKind::Crossing(_) => (0..3)
            .filter(|&k| k != edge.axis())
            .map(on)
            .fold(0, |a, b| a | b),
    }
}

/// A vertex of the loop from which every diagonal leaves the cell's
/// faces (no two of its vertices that are not neighbours on the loop share
/// a face with it), so fanning from it creates no mesh edge that another
/// cell could also create; `None` if there is none.
fn apex_of(keys: &[Key], min: [u32; 3], s: u32) -> Option<usize> {
    let n = keys.len();
    if n == 3 {
        return Some(0);
    }
    let find =
        |faces: &[u8]| (0..n).find(|&a| (2..n - 1).all(|d| faces[a] & faces[(a + d) % n] == 0));
    if n <= 16 {
        let mut faces = [0u8; 16];
        for (f, &k) in faces.iter_mut().zip(keys) {
            *f = faces_of(k, min, s);
        }
        find(&faces[..n])
    } else {
        find(
            &keys
                .iter()
                .map(|&k| faces_of(k, min, s))
                .collect::<Vec<u8>>(),
        )
    }
}

impl Leaves<'_> {
    /// Appends the loops of `leaf` to `out`; `false` if its chords do not
    /// close into loops (nothing is appended then). Each loop is fanned
    /// from a vertex whose diagonals all cross the cell's interior, or else
    /// from its centroid, so no triangulation edge can coincide with one of
    /// a neighbour's.
    pub(super) fn cell_loops(
        &self,
        leaf: &Leaf,
        case: Option<u8>,
        sc: &mut Scratch,
        out: &mut Loops,
    ) -> bool {
        self.leaf_chords(leaf, case, sc);
        let s = self.tree.lattice_size(leaf.level);
        // Close the chords into loops: each crossing starts one chord and
        // ends one.
        let chords = &mut sc.chords;
        chords.sort_unstable_by_key(|c| c.0);
        if chords.windows(2).any(|w| w[0].0 == w[1].0) {
            return false;
        }
        sc.used.clear();
        sc.used.resize(chords.len(), false);
        let (keys_start, loops_start) = (out.keys.len(), out.loops.len());
        let undo = |out: &mut Loops| {
            out.keys.truncate(keys_start);
            out.loops.truncate(loops_start);
            false
        };
        for first in 0..chords.len() {
            if sc.used[first] {
                continue;
            }
            let start = out.keys.len();
            let mut i = first;
            loop {
                sc.used[i] = true;
                let (from, to, mid) = chords[i];
                out.keys.push(from);
                out.keys.extend(mid);
                match chords.binary_search_by_key(&to, |c| c.0) {
                    Ok(j) if j == first => break,
                    Ok(j) if !sc.used[j] => i = j,
                    _ => return undo(out),
                }
            }
            let lp = &out.keys[start..];
            if lp.len() < 3 {
                return undo(out);
            }
            let apex = apex_of(lp, leaf.min, s).map(|a| a as u32);
            out.loops.push((lp.len() as u32, apex));
        }
        true
    }
}
