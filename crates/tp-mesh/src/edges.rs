//! The undirected edges of a triangle mesh with the triangle sides on each:
//! the adjacency that pseudonormals, orientation checks and edge collapses
//! read.

use crate::topology::sort_by_vertex;
use crate::Mesh;

/// An edge's index in its [`EdgeMap`], in `(lower, higher)` vertex order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct EdgeId(pub u32);

/// One triangle's side along an edge: triangle `triangle`'s side from its
/// corner `slot` to corner `slot + 1` (mod 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Side {
    /// The triangle's index in the mesh.
    pub triangle: u32,
    /// The side's first corner, 0, 1 or 2.
    pub slot: u8,
    /// Whether the side runs from the edge's lower vertex to its higher.
    pub forward: bool,
}

/// Every undirected edge of a mesh (or of a subset of its triangles),
/// ascending by `(lower, higher)` vertex, each with its sides ascending by
/// triangle and slot. Collapsed sides (both ends one vertex) are no edge.
///
/// Built in `O(F)` plus a sort of each vertex's few sides; deterministic.
///
/// ```
/// use tp_mesh::{shapes, EdgeMap};
///
/// let cube = shapes::cuboid(glam::DVec3::ONE);
/// let edges = EdgeMap::new(&cube);
/// // 12 triangles, 18 edges (12 box edges and 6 face diagonals), each
/// // with one side in each direction: a closed, oriented surface.
/// assert_eq!(edges.len(), 18);
/// assert!(edges.is_oriented_manifold());
/// let e = edges.find(0, 1).expect("a box edge");
/// assert_eq!(edges.vertices(e), [0, 1]);
/// ```
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct EdgeMap {
    edges: Vec<[u32; 2]>,
    /// `edges.len() + 1` offsets into `sides`.
    start: Vec<u32>,
    sides: Vec<Side>,
}

impl EdgeMap {
    /// The edges of all the mesh's triangles.
    #[must_use]
    pub fn new(mesh: &Mesh) -> Self {
        Self::build(mesh, 0..mesh.triangle_count() as u32)
    }

    /// The edges of the triangles `keep` (indices into the mesh, each once).
    #[must_use]
    pub fn of_triangles(mesh: &Mesh, keep: &[u32]) -> Self {
        Self::build(mesh, keep.iter().copied())
    }

    fn build(mesh: &Mesh, keep: impl ExactSizeIterator<Item = u32>) -> Self {
        let tris = mesh.triangles();
        // `(edge key, side code)`: key `lo << 32 | hi`, code `(3 t + k) << 1
        // | forward`, so sorting orders sides by triangle and slot.
        let mut half: Vec<(u64, u32)> = Vec::with_capacity(3 * keep.len());
        for t in keep {
            let tri = tris[t as usize];
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                if a != b {
                    let key = (u64::from(a.min(b)) << 32) | u64::from(a.max(b));
                    half.push((key, ((3 * t + k as u32) << 1) | u32::from(a < b)));
                }
            }
        }
        sort_by_vertex(&mut half, mesh.vertex_count(), |h| (h.0 >> 32) as u32);
        let mut map = EdgeMap {
            edges: Vec::new(),
            start: Vec::new(),
            sides: Vec::with_capacity(half.len()),
        };
        for (i, &(key, code)) in half.iter().enumerate() {
            if i == 0 || half[i - 1].0 != key {
                map.edges.push([(key >> 32) as u32, key as u32]);
                map.start.push(i as u32);
            }
            let c = code >> 1;
            map.sides.push(Side {
                triangle: c / 3,
                slot: (c % 3) as u8,
                forward: code & 1 == 1,
            });
        }
        map.start.push(half.len() as u32);
        map
    }

    /// The number of edges.
    #[must_use]
    pub fn len(&self) -> usize {
        self.edges.len()
    }

    /// Whether there are no edges.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }

    /// Every edge, ascending.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = EdgeId> + '_ {
        (0..self.edges.len() as u32).map(EdgeId)
    }

    /// The edge's vertices, lower first.
    #[must_use]
    pub fn vertices(&self, e: EdgeId) -> [u32; 2] {
        self.edges[e.0 as usize]
    }

    /// The triangle sides along the edge, ascending by triangle and slot.
    #[must_use]
    pub fn sides(&self, e: EdgeId) -> &[Side] {
        let i = e.0 as usize;
        &self.sides[self.start[i] as usize..self.start[i + 1] as usize]
    }

    /// The edge between vertices `a` and `b` (either order), if any.
    #[must_use]
    pub fn find(&self, a: u32, b: u32) -> Option<EdgeId> {
        let key = [a.min(b), a.max(b)];
        self.edges
            .binary_search(&key)
            .ok()
            .map(|i| EdgeId(i as u32))
    }

    /// Whether every edge is traversed as often from each end (as on any
    /// closed oriented surface, manifold or not).
    #[must_use]
    pub fn is_balanced(&self) -> bool {
        self.iter().all(|e| {
            let s = self.sides(e);
            2 * s.iter().filter(|h| h.forward).count() == s.len()
        })
    }

    /// Whether every edge has exactly two sides, one in each direction.
    #[must_use]
    pub fn is_oriented_manifold(&self) -> bool {
        self.iter().all(|e| {
            let s = self.sides(e);
            s.len() == 2 && s[0].forward != s[1].forward
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    /// An edge and its sides as `(triangle, slot, forward)`.
    type Listed = ([u32; 2], Vec<(u32, u8, bool)>);

    /// Brute force: every pair of triangle sides compared.
    fn brute(mesh: &Mesh) -> Vec<Listed> {
        let mut all: Vec<([u32; 2], (u32, u8, bool))> = Vec::new();
        for (t, tri) in mesh.triangles().iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                if a != b {
                    all.push(([a.min(b), a.max(b)], (t as u32, k as u8, a < b)));
                }
            }
        }
        let mut keys: Vec<[u32; 2]> = all.iter().map(|x| x.0).collect();
        keys.sort_unstable();
        keys.dedup();
        keys.into_iter()
            .map(|k| {
                let mut s: Vec<_> = all.iter().filter(|x| x.0 == k).map(|x| x.1).collect();
                s.sort_unstable();
                (k, s)
            })
            .collect()
    }

    #[test]
    fn edges_and_sides_match_brute_force() {
        let mut cases = vec![
            shapes::torus(2.0, 0.5, 12, 8),
            shapes::bowtie(),
            shapes::fin(),
            shapes::two_cubes(),
        ];
        // Collapsed and repeated triangles, an unused vertex.
        let p = vec![
            glam::DVec3::ZERO,
            glam::DVec3::X,
            glam::DVec3::Y,
            glam::DVec3::Z,
        ];
        cases.push(Mesh::new(p, vec![[0, 1, 2], [0, 0, 1], [2, 1, 0], [0, 1, 2]]).unwrap());
        for mesh in &cases {
            let map = EdgeMap::new(mesh);
            let got: Vec<_> = map
                .iter()
                .map(|e| {
                    let s = map.sides(e).iter().map(|s| (s.triangle, s.slot, s.forward));
                    (map.vertices(e), s.collect::<Vec<_>>())
                })
                .collect();
            assert_eq!(got, brute(mesh));
            for e in map.iter() {
                let [a, b] = map.vertices(e);
                assert_eq!((map.find(a, b), map.find(b, a)), (Some(e), Some(e)));
            }
        }
        let torus = EdgeMap::new(&cases[0]);
        assert!(torus.is_oriented_manifold() && torus.is_balanced());
        assert!(
            !EdgeMap::new(&cases[2]).is_balanced(),
            "a fin has a boundary"
        );
        let some = EdgeMap::of_triangles(&cases[0], &[0, 1]);
        assert_eq!(some.sides.len(), 6);
    }
}
