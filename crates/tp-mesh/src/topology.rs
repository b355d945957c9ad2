//! The topology report: what a mesh is, computed from its combinatorics.

use glam::DVec3;
use rayon::prelude::*;

use crate::{Aabb, Mesh, TriangleId, UnionFind};

/// Facts about one connected component (triangles connected through shared
/// vertices).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ComponentReport {
    /// The component's lowest triangle index, which also orders components.
    pub first_triangle: TriangleId,
    /// Number of triangles.
    pub triangles: usize,
    /// Number of distinct vertices used by its triangles.
    pub vertices: usize,
    /// Number of distinct undirected edges.
    pub edges: usize,
    /// Edges used by exactly one triangle.
    pub boundary_edges: usize,
    /// Edges used by more than two triangles.
    pub nonmanifold_edges: usize,
    /// Vertices whose triangles do not form one fan (or that lie on a
    /// non-manifold edge).
    pub nonmanifold_vertices: usize,
    /// Euler characteristic `V - E + F`.
    pub euler: i64,
    /// Every edge has exactly two triangles.
    pub closed: bool,
    /// No non-manifold edges or vertices.
    pub manifold: bool,
    /// Every edge is traversed consistently (see [`TopologyReport::oriented`]).
    pub oriented: bool,
    /// `(2 - euler) / 2` for a closed component whose Euler characteristic
    /// allows it; `None` otherwise.
    pub genus: Option<u32>,
    /// Signed volume (divergence theorem); meaningful only when closed.
    pub volume: f64,
    /// Surface area.
    pub area: f64,
    /// Bounding box of the component's vertices.
    pub bounds: Aabb,
}

/// Everything [`Mesh::report`] finds out about a mesh, without repairing it.
///
/// Definitions (the same as trimesh's, so figures can be compared):
/// an *edge* is an unordered pair of vertices joined by at least one triangle
/// side; it is a *boundary* edge with one triangle and *non-manifold* with
/// more than two. Components are maximal sets of triangles connected through
/// shared vertices. The Euler characteristic counts only vertices that some
/// triangle uses.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TopologyReport {
    /// All vertices, used or not.
    pub vertices: usize,
    /// Vertices no triangle uses.
    pub unreferenced_vertices: usize,
    /// Vertices at exactly the same position as a vertex with a lower index.
    pub duplicate_vertices: usize,
    /// Triangles.
    pub triangles: usize,
    /// Triangles with a repeated index or three exactly collinear corners
    /// (decided with exact predicates).
    pub degenerate_triangles: usize,
    /// Distinct undirected edges.
    pub edges: usize,
    /// Edges with one triangle.
    pub boundary_edges: usize,
    /// Edges with more than two triangles.
    pub nonmanifold_edges: usize,
    /// Vertices whose triangles do not form a single fan, or that lie on a
    /// non-manifold edge.
    pub nonmanifold_vertices: usize,
    /// Edges whose triangles do not traverse them consistently: a two-triangle
    /// edge used twice in the same direction, or an edge of more triangles
    /// whose uses in the two directions differ by more than one.
    pub misoriented_edges: usize,
    /// Euler characteristic `V - E + F` of the whole mesh.
    pub euler: i64,
    /// No boundary and no non-manifold edges: every edge has two triangles.
    pub closed: bool,
    /// No non-manifold edges and no non-manifold vertices.
    pub manifold: bool,
    /// No misoriented edges.
    pub oriented: bool,
    /// Sum of the components' genera when every component has one.
    pub genus: Option<u32>,
    /// Signed volume of the whole mesh; meaningful only when closed.
    pub volume: f64,
    /// Total surface area.
    pub area: f64,
    /// Bounding box of all vertices.
    pub bounds: Aabb,
    /// Per-component facts, ordered by lowest triangle index.
    pub components: Vec<ComponentReport>,
}

/// The element-level findings behind a report, shared with the validation
/// of [`crate::ClosedManifold`].
pub(crate) struct Analysis {
    /// (edge, its only triangle)
    pub boundary: Vec<([u32; 2], u32)>,
    /// (edge, all its triangles)
    pub nonmanifold: Vec<([u32; 2], Vec<u32>)>,
    /// (edge, its triangles)
    pub misoriented: Vec<([u32; 2], Vec<u32>)>,
    pub nonmanifold_vertices: Vec<u32>,
    pub degenerate: Vec<u32>,
    /// Component index of every triangle.
    pub triangle_component: Vec<u32>,
    /// Component index of every referenced vertex (`u32::MAX` when unused).
    pub vertex_component: Vec<u32>,
    pub component_count: usize,
    /// Component of each edge, in the same order as edges were counted.
    pub edge_components: Vec<u32>,
}

/// Position bits with `-0.0` folded into `0.0`, for exact equality hashing.
pub(crate) fn position_key(p: DVec3) -> [u64; 3] {
    let k = |x: f64| if x == 0.0 { 0u64 } else { x.to_bits() };
    [k(p.x), k(p.y), k(p.z)]
}

/// Whether the triangle has a repeated index or exactly collinear corners.
pub(crate) fn is_degenerate(mesh: &Mesh, t: [u32; 3]) -> bool {
    if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
        return true;
    }
    let p = mesh.positions();
    let [a, b, c] = [p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]];
    // Three points are collinear in 3D exactly when all three coordinate-plane
    // projections are collinear; orient2d is exact.
    let o = |i: usize, j: usize| {
        let q = |v: DVec3| robust::Coord { x: v[i], y: v[j] };
        robust::orient2d(q(a), q(b), q(c)) == 0.0
    };
    o(0, 1) && o(1, 2) && o(2, 0)
}

/// Sorts `items`, whose order begins with a vertex index `lo(item) < nv`,
/// in linear time: a stable counting sort by that vertex, then a sort of
/// each vertex's few items. The result is the same as `sort_unstable`'s.
pub(crate) fn sort_by_vertex<T: Ord + Copy + Default>(
    items: &mut Vec<T>,
    nv: usize,
    lo: impl Fn(&T) -> u32,
) {
    let mut start = vec![0u32; nv + 1];
    for x in items.iter() {
        start[lo(x) as usize + 1] += 1;
    }
    for v in 0..nv {
        start[v + 1] += start[v];
    }
    let mut out = vec![T::default(); items.len()];
    let mut next = start.clone();
    for &x in items.iter() {
        let v = lo(&x) as usize;
        out[next[v] as usize] = x;
        next[v] += 1;
    }
    for v in 0..nv {
        out[start[v] as usize..start[v + 1] as usize].sort_unstable();
    }
    *items = out;
}

pub(crate) fn analyse(mesh: &Mesh) -> Analysis {
    let tris = mesh.triangles();
    let nv = mesh.vertex_count();
    // Three independent parts, run side by side: the edges and fans, the
    // components, and the degenerate triangles.
    let (
        (edges, nonmanifold_vertices),
        ((component_count, triangle_component, vertex_component), degenerate),
    ) = rayon::join(
        || edges_and_fans(tris, nv),
        || {
            rayon::join(
                || components(tris, nv),
                || {
                    (0..tris.len() as u32)
                        .into_par_iter()
                        .filter(|&t| is_degenerate(mesh, tris[t as usize]))
                        .collect::<Vec<u32>>()
                },
            )
        },
    );
    let Edges {
        boundary,
        nonmanifold,
        misoriented,
        roots: edge_roots,
    } = edges;
    let edge_components = edge_roots
        .iter()
        .map(|&v| vertex_component[v as usize])
        .collect();

    Analysis {
        boundary,
        nonmanifold,
        misoriented,
        nonmanifold_vertices,
        degenerate,
        triangle_component,
        vertex_component,
        component_count: component_count as usize,
        edge_components,
    }
}

/// The undirected edges, by kind: boundary (with its triangle),
/// non-manifold and misoriented (with theirs), and every edge's lower
/// vertex, in edge order.
#[derive(Debug, Default, PartialEq)]
struct Edges {
    boundary: Vec<([u32; 2], u32)>,
    nonmanifold: Vec<([u32; 2], Vec<u32>)>,
    misoriented: Vec<([u32; 2], Vec<u32>)>,
    roots: Vec<u32>,
}

/// The edges, and the vertices where the mesh is not a manifold (more
/// than one fan of triangles, or on a non-manifold edge).
///
/// Vertex by vertex, in parallel: every triangle side at a vertex `v`
/// belongs to one of `v`'s triangles, so `v`'s triangles tell the edges at
/// `v` (each reported by its lower vertex, in `(lo, hi)` order, with its
/// triangles ascending) and `v`'s fans (its corners joined across the
/// two-triangle edges at `v`).
fn edges_and_fans(tris: &[[u32; 3]], nv: usize) -> (Edges, Vec<u32>) {
    // Each vertex's triangles, ascending (a triangle that repeats the
    // vertex is listed once per corner, consecutively).
    let mut start = vec![0usize; nv + 1];
    for t in tris {
        for &v in t {
            start[v as usize + 1] += 1;
        }
    }
    for v in 0..nv {
        start[v + 1] += start[v];
    }
    let mut incident = vec![0u32; start[nv]];
    let mut next = start.clone();
    for (ti, t) in tris.iter().enumerate() {
        for &v in t {
            incident[next[v as usize]] = ti as u32;
            next[v as usize] += 1;
        }
    }
    drop(next);

    #[derive(Default)]
    struct Part {
        edges: Edges,
        nonmanifold_vertices: Vec<u32>,
    }
    const CHUNK: usize = 4096;
    let parts: Vec<Part> = (0..nv.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut part = Part::default();
            // (other end, triangle, whether the side runs from the lower
            // vertex to the higher): the sides at `v`, sorted as the
            // edges' runs; `v`'s corners as (triangle, slot), ascending.
            let mut sides: Vec<(u32, u32, bool)> = Vec::new();
            let mut corners: Vec<(u32, usize)> = Vec::new();
            let mut fans = UnionFind::new(0);
            for v in c * CHUNK..nv.min((c + 1) * CHUNK) {
                let v32 = v as u32;
                sides.clear();
                corners.clear();
                let mut prev = u32::MAX;
                for &t in &incident[start[v]..start[v + 1]] {
                    if t == prev {
                        continue;
                    }
                    prev = t;
                    let tri = tris[t as usize];
                    for k in 0..3 {
                        let (a, b) = (tri[k], tri[(k + 1) % 3]);
                        if a == v32 {
                            corners.push((t, k));
                        }
                        if a == b {
                            continue; // a collapsed side is no edge
                        }
                        if a == v32 {
                            sides.push((b, t, a < b));
                        } else if b == v32 {
                            sides.push((a, t, a < b));
                        }
                    }
                }
                if corners.is_empty() {
                    continue;
                }
                sides.sort_unstable();
                fans.reset(corners.len());
                // A triangle's corner at `v` that the edges join: its first.
                let first = |t: u32| corners.partition_point(|c| c.0 < t) as u32;
                let mut on_nonmanifold_edge = false;
                let mut i = 0;
                while i < sides.len() {
                    let w = sides[i].0;
                    let mut j = i;
                    while j < sides.len() && sides[j].0 == w {
                        j += 1;
                    }
                    let run = &sides[i..j];
                    i = j;
                    let lower = v32 < w;
                    let edge = [v32, w];
                    let forward = run.iter().filter(|h| h.2).count();
                    let backward = run.len() - forward;
                    if lower {
                        part.edges.roots.push(v32);
                    }
                    match run.len() {
                        1 => {
                            if lower {
                                part.edges.boundary.push((edge, run[0].1));
                            }
                        }
                        2 => {
                            if lower && forward != 1 {
                                part.edges
                                    .misoriented
                                    .push((edge, vec![run[0].1, run[1].1]));
                            }
                            fans.union(first(run[0].1), first(run[1].1));
                        }
                        _ => {
                            on_nonmanifold_edge = true;
                            if lower {
                                let ts: Vec<u32> = run.iter().map(|h| h.1).collect();
                                if forward.abs_diff(backward) > 1 {
                                    part.edges.misoriented.push((edge, ts.clone()));
                                }
                                part.edges.nonmanifold.push((edge, ts));
                            }
                        }
                    }
                }
                // Roots are the classes' lowest corners.
                let one_fan = (0..corners.len() as u32).all(|k| fans.find(k) == 0);
                if on_nonmanifold_edge || !one_fan {
                    part.nonmanifold_vertices.push(v32);
                }
            }
            part
        })
        .collect();

    let mut edges = Edges::default();
    let mut nonmanifold_vertices = Vec::new();
    for p in parts {
        edges.boundary.extend(p.edges.boundary);
        edges.nonmanifold.extend(p.edges.nonmanifold);
        edges.misoriented.extend(p.edges.misoriented);
        edges.roots.extend(p.edges.roots);
        nonmanifold_vertices.extend(p.nonmanifold_vertices);
    }
    (edges, nonmanifold_vertices)
}

/// The number of connected components (by shared vertices), each
/// triangle's and each vertex's (`u32::MAX` if unreferenced), numbered by
/// lowest triangle index.
fn components(tris: &[[u32; 3]], nv: usize) -> (u32, Vec<u32>, Vec<u32>) {
    let mut vertex_uf = UnionFind::new(nv);
    for t in tris {
        vertex_uf.union(t[0], t[1]);
        vertex_uf.union(t[0], t[2]);
    }
    // Components numbered by lowest triangle index.
    let mut root_component = vec![u32::MAX; nv];
    let mut component_count = 0u32;
    let mut triangle_component = Vec::with_capacity(tris.len());
    for t in tris {
        let r = vertex_uf.find(t[0]) as usize;
        if root_component[r] == u32::MAX {
            root_component[r] = component_count;
            component_count += 1;
        }
        triangle_component.push(root_component[r]);
    }
    let mut vertex_component = vec![u32::MAX; nv];
    for (t, &c) in tris.iter().zip(&triangle_component) {
        for &v in t {
            vertex_component[v as usize] = c;
        }
    }
    (component_count, triangle_component, vertex_component)
}

fn genus_of(closed: bool, euler: i64) -> Option<u32> {
    (closed && euler <= 2 && euler % 2 == 0).then(|| ((2 - euler) / 2) as u32)
}

impl Mesh {
    /// Each triangle's connected component (by shared vertices), numbered
    /// by lowest triangle index as in [`TopologyReport::components`].
    #[must_use]
    pub fn shell_ids(&self) -> Vec<u32> {
        components(self.triangles(), self.vertex_count()).1
    }

    /// Computes the [`TopologyReport`]: counts, components, Euler
    /// characteristic, genus, orientation, volume and area.
    ///
    /// Runs in `O(n log n)` for `n` triangles and changes nothing.
    #[must_use]
    pub fn report(&self) -> TopologyReport {
        let (a, distinct) = rayon::join(
            || analyse(self),
            || {
                let mut keys: Vec<[u64; 3]> = self
                    .positions()
                    .par_iter()
                    .map(|&p| position_key(p))
                    .collect();
                keys.par_sort_unstable();
                keys.dedup();
                keys.len()
            },
        );
        let tris = self.triangles();
        let nc = a.component_count;
        let origin = {
            let c = self.bounds().center();
            if c.is_finite() {
                c
            } else {
                DVec3::ZERO
            }
        };

        let mut comps: Vec<ComponentReport> = (0..nc)
            .map(|_| ComponentReport {
                first_triangle: TriangleId(u32::MAX),
                triangles: 0,
                vertices: 0,
                edges: 0,
                boundary_edges: 0,
                nonmanifold_edges: 0,
                nonmanifold_vertices: 0,
                euler: 0,
                closed: true,
                manifold: true,
                oriented: true,
                genus: None,
                volume: 0.0,
                area: 0.0,
                bounds: Aabb::EMPTY,
            })
            .collect();
        let mut volume = 0.0;
        let mut area = 0.0;
        for (t, &c) in a.triangle_component.iter().enumerate() {
            let comp = &mut comps[c as usize];
            if comp.first_triangle.0 == u32::MAX {
                comp.first_triangle = TriangleId(t as u32);
            }
            comp.triangles += 1;
            let [p, q, r] = self.triangle(t);
            let v = (p - origin).dot((q - origin).cross(r - origin)) / 6.0;
            let s = 0.5 * (q - p).cross(r - p).length();
            comp.volume += v;
            comp.area += s;
            volume += v;
            area += s;
        }
        for (v, &c) in a.vertex_component.iter().enumerate() {
            if c != u32::MAX {
                let comp = &mut comps[c as usize];
                comp.vertices += 1;
                comp.bounds = comp.bounds.include(self.positions()[v]);
            }
        }
        for &c in &a.edge_components {
            comps[c as usize].edges += 1;
        }
        for (e, _) in &a.boundary {
            comps[a.vertex_component[e[0] as usize] as usize].boundary_edges += 1;
        }
        for (e, _) in &a.nonmanifold {
            comps[a.vertex_component[e[0] as usize] as usize].nonmanifold_edges += 1;
        }
        for (e, _) in &a.misoriented {
            comps[a.vertex_component[e[0] as usize] as usize].oriented = false;
        }
        for &v in &a.nonmanifold_vertices {
            let c = a.vertex_component[v as usize];
            if c != u32::MAX {
                comps[c as usize].nonmanifold_vertices += 1;
            }
        }
        for comp in &mut comps {
            comp.euler = comp.vertices as i64 - comp.edges as i64 + comp.triangles as i64;
            comp.closed = comp.boundary_edges == 0 && comp.nonmanifold_edges == 0;
            comp.manifold = comp.nonmanifold_edges == 0 && comp.nonmanifold_vertices == 0;
            comp.genus = genus_of(comp.closed, comp.euler);
        }

        let referenced = a
            .vertex_component
            .iter()
            .filter(|&&c| c != u32::MAX)
            .count();
        let genus = comps
            .iter()
            .map(|c| c.genus)
            .sum::<Option<u32>>()
            .filter(|_| !comps.is_empty());

        TopologyReport {
            vertices: self.vertex_count(),
            unreferenced_vertices: self.vertex_count() - referenced,
            duplicate_vertices: self.vertex_count() - distinct,
            triangles: tris.len(),
            degenerate_triangles: a.degenerate.len(),
            edges: a.edge_components.len(),
            boundary_edges: a.boundary.len(),
            nonmanifold_edges: a.nonmanifold.len(),
            nonmanifold_vertices: a.nonmanifold_vertices.len(),
            misoriented_edges: a.misoriented.len(),
            euler: referenced as i64 - a.edge_components.len() as i64 + tris.len() as i64,
            closed: a.boundary.is_empty() && a.nonmanifold.is_empty(),
            manifold: a.nonmanifold.is_empty() && a.nonmanifold_vertices.is_empty(),
            oriented: a.misoriented.is_empty(),
            genus,
            volume,
            area,
            bounds: self.bounds(),
            components: comps,
        }
    }
}

impl TopologyReport {
    /// Whether the mesh bounds a solid: closed, manifold, oriented, with no
    /// degenerate triangles.
    #[must_use]
    pub fn is_closed_manifold(&self) -> bool {
        self.triangles > 0
            && self.closed
            && self.manifold
            && self.oriented
            && self.degenerate_triangles == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;
    use proptest::prelude::*;

    fn slot(t: [u32; 3], v: u32) -> u32 {
        t.iter().position(|&x| x == v).unwrap_or(0) as u32
    }

    /// [`edges_and_fans`] the other way: the [`crate::EdgeMap`]'s edges,
    /// and one union-find over all corners.
    fn edges_and_fans_by_sort(tris: &[[u32; 3]], nv: usize) -> (Edges, Vec<u32>) {
        // Any positions do: the edges depend on the indices alone.
        let mesh = Mesh::new(vec![DVec3::ZERO; nv], tris.to_vec()).unwrap();
        let map = crate::EdgeMap::new(&mesh);

        let mut corner_uf = UnionFind::new(tris.len() * 3);

        let mut boundary = Vec::new();
        let mut nonmanifold = Vec::new();
        let mut misoriented = Vec::new();
        let mut on_nonmanifold_edge = vec![false; nv];
        let mut edge_roots = Vec::new();
        for e in map.iter() {
            let run: Vec<(u32, bool)> = map
                .sides(e)
                .iter()
                .map(|h| (h.triangle, h.forward))
                .collect();
            let edge = map.vertices(e);
            edge_roots.push(edge[0]);
            let forward = run.iter().filter(|h| h.1).count();
            let backward = run.len() - forward;
            match run.len() {
                1 => boundary.push((edge, run[0].0)),
                2 => {
                    if forward != 1 {
                        misoriented.push((edge, vec![run[0].0, run[1].0]));
                    }
                    let (t1, t2) = (run[0].0, run[1].0);
                    for v in edge {
                        let c1 = 3 * t1 + slot(tris[t1 as usize], v);
                        let c2 = 3 * t2 + slot(tris[t2 as usize], v);
                        corner_uf.union(c1, c2);
                    }
                }
                _ => {
                    let ts: Vec<u32> = run.iter().map(|h| h.0).collect();
                    if forward.abs_diff(backward) > 1 {
                        misoriented.push((edge, ts.clone()));
                    }
                    on_nonmanifold_edge[edge[0] as usize] = true;
                    on_nonmanifold_edge[edge[1] as usize] = true;
                    nonmanifold.push((edge, ts));
                }
            }
        }

        // Fans around each vertex: a vertex has more than one when two of its
        // corners are in different classes (the first class seen is kept).
        let mut first = vec![u32::MAX; nv];
        let mut fans_differ = vec![false; nv];
        for (ti, t) in tris.iter().enumerate() {
            for (k, &v) in t.iter().enumerate() {
                let class = corner_uf.find(3 * ti as u32 + k as u32);
                let f = &mut first[v as usize];
                if *f == u32::MAX {
                    *f = class;
                } else if *f != class {
                    fans_differ[v as usize] = true;
                }
            }
        }
        let nonmanifold_vertices = (0..nv as u32)
            .filter(|&v| fans_differ[v as usize] || on_nonmanifold_edge[v as usize])
            .collect();

        (
            Edges {
                boundary,
                nonmanifold,
                misoriented,
                roots: edge_roots,
            },
            nonmanifold_vertices,
        )
    }

    proptest! {
        /// Vertex by vertex, the edges and fans are those of one sort of
        /// all half-edges and one union-find of all corners, on meshes
        /// with boundaries, non-manifold edges and vertices, misoriented
        /// and collapsed triangles and unused vertices.
        #[test]
        fn edges_and_fans_by_vertex_are_those_by_sort(
            nv in 1usize..40,
            raw in proptest::collection::vec((0u32..40, 0u32..40, 0u32..40), 0..120),
        ) {
            let tris: Vec<[u32; 3]> = raw
                .iter()
                .map(|&(a, b, c)| [a % nv as u32, b % nv as u32, c % nv as u32])
                .collect();
            prop_assert_eq!(edges_and_fans(&tris, nv), edges_and_fans_by_sort(&tris, nv));
        }
    }

    #[test]
    fn edges_and_fans_of_closed_meshes_are_those_by_sort() {
        for m in [shapes::torus(2.0, 0.5, 24, 12), shapes::holed_plate(3, 1.0)] {
            let got = edges_and_fans(m.triangles(), m.vertex_count());
            assert_eq!(got, edges_and_fans_by_sort(m.triangles(), m.vertex_count()));
            assert!(got.0.boundary.is_empty() && got.1.is_empty());
        }
    }

    #[test]
    fn sphere_torus_and_plates_match_closed_form() {
        let s = shapes::uv_sphere(1.0, 24, 12).report();
        assert_eq!((s.euler, s.genus, s.components.len()), (2, Some(0), 1));
        assert!(s.is_closed_manifold());
        let t = shapes::torus(2.0, 0.5, 24, 12).report();
        assert_eq!((t.euler, t.genus), (0, Some(1)));
        for k in 0..5 {
            let r = shapes::holed_plate(k, 1.0).report();
            assert!(r.is_closed_manifold(), "plate {k}: {r:?}");
            assert_eq!(r.genus, Some(k as u32));
            assert_eq!(r.euler, 2 - 2 * k as i64);
            assert!(r.volume > 0.0);
        }
    }

    #[test]
    fn collinear_triangle_is_degenerate() {
        let m = Mesh::new(
            vec![
                DVec3::ZERO,
                DVec3::new(1.0, 2.0, 3.0),
                DVec3::new(2.0, 4.0, 6.0),
                DVec3::new(2.0, 4.0, 6.000_000_000_000_001),
            ],
            vec![[0, 1, 2], [0, 0, 1], [0, 1, 3]],
        )
        .unwrap();
        // The third triangle is off the line by one ulp: not degenerate.
        assert_eq!(m.report().degenerate_triangles, 2);
    }
}
