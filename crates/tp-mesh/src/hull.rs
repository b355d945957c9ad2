//! Convex hulls and convexity, decided exactly: [`convex_hull`] of a point
//! set (incremental, with `robust` orientation predicates, so every input
//! point is inside or on the hull whatever its position) and
//! [`Mesh::is_convex`].

use glam::DVec3;
use std::collections::HashMap;

use crate::selfx::o3;
use crate::Mesh;

/// Whether `p` is strictly on the outer side of the triangle `abc`
/// (counter-clockwise seen from outside).
fn outside(a: DVec3, b: DVec3, c: DVec3, p: DVec3) -> bool {
    o3(a, b, c, p) < 0.0
}

/// The faces of a hull under construction.
#[derive(Default)]
struct Faces {
    faces: Vec<[u32; 3]>,
    alive: Vec<bool>,
    /// Directed edge -> the face holding it (the latest).
    by_edge: HashMap<(u32, u32), usize>,
}

impl Faces {
    fn add(&mut self, t: [u32; 3]) {
        let k = self.faces.len();
        for e in 0..3 {
            self.by_edge.insert((t[e], t[(e + 1) % 3]), k);
        }
        self.faces.push(t);
        self.alive.push(true);
    }
}

/// The convex hull of `points` as a closed triangle mesh, outward
/// (counter-clockwise seen from outside), its vertices a subset of the
/// input: every input point is inside the hull or on it, exactly. Facets
/// of four or more coplanar points are triangulated somehow. `None` when
/// the points are all in one plane (no volume). Quadratic in the number
/// of points: meant for the small sets of a tool shape.
///
/// ```
/// use tp_mesh::{convex_hull, DVec3};
///
/// let cube: Vec<DVec3> = (0..8)
///     .map(|i| DVec3::new(f64::from(i & 1), f64::from((i >> 1) & 1), f64::from(i >> 2)))
///     .chain([DVec3::splat(0.5)]) // inside: not a vertex
///     .collect();
/// let hull = convex_hull(&cube).unwrap();
/// assert_eq!((hull.vertex_count(), hull.triangle_count()), (8, 12));
/// assert!((hull.signed_volume() - 1.0).abs() < 1e-15);
/// ```
#[must_use]
pub fn convex_hull(points: &[DVec3]) -> Option<Mesh> {
    let p = points;
    // A first tetrahedron: two distinct points, a third off their line,
    // a fourth off their plane.
    let i0 = 0;
    let i1 = (1..p.len()).find(|&i| p[i] != p[i0])?;
    let i2 = (1..p.len()).find(|&i| {
        let (a, b, c) = (p[i0], p[i1], p[i]);
        (0..3).any(|axis| {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let q = |x: DVec3| robust::Coord { x: x[u], y: x[v] };
            robust::orient2d(q(a), q(b), q(c)) != 0.0
        })
    })?;
    let i3 = (1..p.len()).find(|&i| o3(p[i0], p[i1], p[i2], p[i]) != 0.0)?;
    let mut hull = Faces::default();
    let (a, b, c, d) = (i0 as u32, i1 as u32, i2 as u32, i3 as u32);
    // Orient abc so that d is inside (not outside).
    let (b, c) = if outside(p[i0], p[i1], p[i2], p[i3]) {
        (c, b)
    } else {
        (b, c)
    };
    for t in [[a, b, c], [a, d, b], [b, d, c], [c, d, a]] {
        hull.add(t);
    }
    let pos = |v: u32| p[v as usize];
    for (k, &q) in p.iter().enumerate() {
        let k = k as u32;
        if [a, b, c, d].contains(&k) {
            continue;
        }
        let visible: Vec<usize> = (0..hull.faces.len())
            .filter(|&f| {
                hull.alive[f] && {
                    let [x, y, z] = hull.faces[f];
                    outside(pos(x), pos(y), pos(z), q)
                }
            })
            .collect();
        if visible.is_empty() {
            continue;
        }
        let seen = |f: usize| visible.binary_search(&f).is_ok();
        // The horizon: edges of visible faces whose other face is not.
        let mut horizon = Vec::new();
        for &f in &visible {
            let t = hull.faces[f];
            for e in 0..3 {
                let (u, v) = (t[e], t[(e + 1) % 3]);
                let twin = hull.by_edge[&(v, u)];
                if !seen(twin) {
                    horizon.push((u, v));
                }
            }
        }
        for &f in &visible {
            hull.alive[f] = false;
        }
        for (u, v) in horizon {
            hull.add([u, v, k]);
        }
    }
    // Compact: the vertices the live faces use, in input order.
    let mut index = vec![u32::MAX; p.len()];
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for (t, _) in hull.faces.iter().zip(&hull.alive).filter(|(_, &l)| l) {
        triangles.push(t.map(|v| {
            if index[v as usize] == u32::MAX {
                index[v as usize] = positions.len() as u32;
                positions.push(pos(v));
            }
            index[v as usize]
        }));
    }
    Mesh::new(positions, triangles).ok()
}

impl Mesh {
    /// Whether the mesh bounds a convex solid, decided exactly: a closed
    /// oriented manifold of one component with positive volume whose every
    /// vertex lies inside or on every triangle's plane.
    #[must_use]
    pub fn is_convex(&self) -> bool {
        let report = self.report();
        if !report.is_closed_manifold()
            || report.components.len() != 1
            || self.signed_volume() <= 0.0
        {
            return false;
        }
        self.triangle_positions().all(|[a, b, c]| {
            (b - a).cross(c - a) != DVec3::ZERO
                && self.positions().iter().all(|&v| !outside(a, b, c, v))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::Rng;

    /// A hull is conv(P) when it is a closed manifold of genus 0 whose
    /// vertices are points of P and whose every triangle's plane has all
    /// of P inside or on it (a locally convex closed surface bounds a
    /// convex polytope, which then holds P and is spanned by points of P):
    /// checked with the exact predicate, against sets with many coplanar
    /// and collinear points.
    fn check_hull(p: &[DVec3]) {
        let hull = convex_hull(p).expect("not flat");
        let r = hull.report();
        assert!(r.is_closed_manifold(), "{r:?}");
        assert_eq!((r.components.len(), r.genus), (1, Some(0)));
        assert!(hull.positions().iter().all(|v| p.contains(v)));
        for [a, b, c] in hull.triangle_positions() {
            assert!(p.iter().all(|&q| !outside(a, b, c, q)));
        }
        assert!(hull.is_convex());
    }

    #[test]
    fn hulls_hold_every_point_on_supporting_planes() {
        let mut rng = Rng::new(11);
        for n in [4, 5, 12, 60] {
            for _ in 0..20 {
                let p: Vec<DVec3> = (0..n)
                    .map(|_| DVec3::new(rng.f64(), rng.f64(), rng.f64()))
                    .collect();
                if convex_hull(&p).is_some() {
                    check_hull(&p);
                }
            }
        }
        // A 3 x 3 x 3 grid (faces of nine coplanar points, edges of three
        // collinear ones, a centre inside), shuffled and with repeats.
        let mut grid: Vec<DVec3> = (0..27)
            .map(|i| DVec3::new(f64::from(i % 3), f64::from((i / 3) % 3), f64::from(i / 9)) * 0.1)
            .collect();
        grid.extend_from_slice(&grid.clone()[..5]);
        for k in 0..grid.len() {
            let j = (rng.next_u64() % grid.len() as u64) as usize;
            grid.swap(k, j);
        }
        check_hull(&grid);
        let cube = convex_hull(&grid).unwrap();
        assert!((cube.signed_volume() - 0.008).abs() < 1e-15);
        // Points on a sphere: every one a vertex.
        let sphere: Vec<DVec3> = (0..200)
            .map(|_| {
                let d = DVec3::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                );
                d.normalize()
            })
            .collect();
        check_hull(&sphere);
        assert_eq!(convex_hull(&sphere).unwrap().vertex_count(), 200);
    }

    #[test]
    fn flat_sets_have_no_hull_and_non_convex_meshes_are_not_convex() {
        let flat: Vec<DVec3> = (0..10)
            .map(|i| DVec3::new(f64::from(i), f64::from(i * i), 0.0))
            .collect();
        assert!(convex_hull(&flat).is_none());
        assert!(convex_hull(&[DVec3::ONE; 5]).is_none());
        let line: Vec<DVec3> = (0..5).map(|i| DVec3::splat(f64::from(i))).collect();
        assert!(convex_hull(&line).is_none());
        assert!(crate::shapes::cuboid(DVec3::ONE).is_convex());
        assert!(!crate::shapes::torus(1.0, 0.3, 12, 8).is_convex());
        let mut flipped = crate::shapes::cuboid(DVec3::ONE);
        flipped.flip();
        assert!(!flipped.is_convex());
        // An L of two boxes: closed, one component, but not convex.
        let l = crate::shapes::voxels([2, 2, 1], 1.0, |x, y, _| !(x == 1 && y == 1));
        assert!(!l.is_convex());
    }
}
