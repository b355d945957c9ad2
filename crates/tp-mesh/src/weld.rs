//! Welding of coincident vertices.

use std::collections::HashMap;

use glam::DVec3;

use crate::topology::position_key;
use crate::{Mesh, MeshError, UnionFind};

/// What [`Mesh::weld`] changed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct WeldReport {
    /// Vertices merged into another vertex.
    pub merged_vertices: usize,
    /// Triangles removed because welding collapsed two of their corners.
    pub collapsed_triangles: usize,
}

/// A welded mesh and what welding changed.
#[derive(Clone, Debug)]
pub struct Welded {
    /// The welded mesh.
    pub mesh: Mesh,
    /// What changed.
    pub report: WeldReport,
    /// For every input vertex, its index in the welded mesh.
    pub remap: Vec<u32>,
}

impl Mesh {
    /// Merges vertices closer than `tolerance` (Euclidean distance `<=`
    /// tolerance; `0.0` merges only exactly equal positions, with `-0.0 ==
    /// 0.0`). Merging is transitive: a chain of close vertices becomes one.
    /// Each merged vertex keeps the position of its lowest-index member, so
    /// positions are never moved, only shared; vertex order follows first
    /// occurrence. Triangles that lose a corner are removed and counted.
    ///
    /// Deterministic, `O(n)` expected for `n` vertices.
    ///
    /// # Errors
    /// [`MeshError::InvalidTolerance`] for a negative, NaN or infinite
    /// tolerance.
    pub fn weld(&self, tolerance: f64) -> Result<Welded, MeshError> {
        if !(tolerance >= 0.0 && tolerance.is_finite()) {
            return Err(MeshError::InvalidTolerance { tolerance });
        }
        let p = self.positions();
        let n = p.len();
        // representative (lowest index) of every vertex
        let rep: Vec<u32> = if tolerance == 0.0 {
            let mut first: HashMap<[u64; 3], u32> = HashMap::with_capacity(n);
            p.iter()
                .enumerate()
                .map(|(i, &q)| *first.entry(position_key(q)).or_insert(i as u32))
                .collect()
        } else {
            cluster(p, tolerance)
        };
        let mut remap = vec![u32::MAX; n];
        let mut positions = Vec::new();
        for i in 0..n {
            let r = rep[i] as usize;
            if remap[r] == u32::MAX {
                remap[r] = positions.len() as u32;
                positions.push(p[r]);
            }
            remap[i] = remap[r];
        }
        let mut triangles = Vec::with_capacity(self.triangle_count());
        let mut collapsed = 0;
        for t in self.triangles() {
            let u = t.map(|v| remap[v as usize]);
            if u[0] == u[1] || u[1] == u[2] || u[0] == u[2] {
                collapsed += 1;
            } else {
                triangles.push(u);
            }
        }
        let report = WeldReport {
            merged_vertices: n - positions.len(),
            collapsed_triangles: collapsed,
        };
        Ok(Welded {
            mesh: Mesh::new(positions, triangles)?,
            report,
            remap,
        })
    }
}

/// Lowest-index representative of each cluster of points within `tol`.
fn cluster(p: &[DVec3], tol: f64) -> Vec<u32> {
    let cell = |q: DVec3| -> [i64; 3] {
        // `as` saturates, so huge coordinates share a cell: slower, still right.
        [
            (q.x / tol).floor() as i64,
            (q.y / tol).floor() as i64,
            (q.z / tol).floor() as i64,
        ]
    };
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    for (i, &q) in p.iter().enumerate() {
        grid.entry(cell(q)).or_default().push(i as u32);
    }
    let mut sets = UnionFind::new(p.len());
    let tol2 = tol * tol;
    for (i, &q) in p.iter().enumerate() {
        let c = cell(q);
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let key = [
                        c[0].saturating_add(dx),
                        c[1].saturating_add(dy),
                        c[2].saturating_add(dz),
                    ];
                    let Some(others) = grid.get(&key) else {
                        continue;
                    };
                    for &j in others {
                        if (j as usize) < i && q.distance_squared(p[j as usize]) <= tol2 {
                            sets.union(i as u32, j);
                        }
                    }
                }
            }
        }
    }
    (0..p.len() as u32).map(|i| sets.find(i)).collect()
}

/// An exported mesh repaired exactly ([`Mesh::repaired`]) and what changed.
#[derive(Clone, Debug)]
pub struct Repaired {
    /// The repaired mesh.
    pub mesh: Mesh,
    /// Vertices at exactly the position of an earlier one, merged into it.
    pub merged_vertices: usize,
    /// Triangles dropped: collapsed by the merge, or of zero area (exactly
    /// collinear corners).
    pub dropped_triangles: usize,
}

impl Mesh {
    /// The exact repairs a mesh exported by another program usually needs
    /// before it bounds a solid: vertices at exactly equal positions
    /// merged ([`Mesh::weld`] with tolerance 0; nothing moves) and
    /// triangles of zero area dropped (they bound nothing). `None` when
    /// nothing needed repair.
    #[must_use]
    pub fn repaired(&self) -> Option<Repaired> {
        let welded = self.weld(0.0).ok()?;
        let m = welded.mesh;
        let keep: Vec<[u32; 3]> = m
            .triangles()
            .iter()
            .copied()
            .filter(|&t| !crate::topology::is_degenerate(&m, t))
            .collect();
        let dropped = welded.report.collapsed_triangles + (m.triangles().len() - keep.len());
        let merged = welded.report.merged_vertices;
        if merged == 0 && dropped == 0 {
            return None;
        }
        let mesh = Mesh::new(m.positions().to_vec(), keep).ok()?;
        Some(Repaired {
            mesh,
            merged_vertices: merged,
            dropped_triangles: dropped,
        })
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn repair_welds_exact_duplicates_and_drops_flat_triangles() {
        use glam::DVec3;
        // A triangle soup of a cube (every triangle its own corners) and a
        // zero-area triangle along an edge.
        let cube = crate::shapes::cuboid(DVec3::ONE);
        let mut p = Vec::new();
        let mut t = Vec::new();
        for tri in cube.triangles() {
            let k = p.len() as u32;
            p.extend(tri.iter().map(|&i| cube.positions()[i as usize]));
            t.push([k, k + 1, k + 2]);
        }
        let k = p.len() as u32;
        p.extend([
            DVec3::splat(-0.5),
            DVec3::new(0.0, -0.5, -0.5),
            DVec3::new(0.5, -0.5, -0.5),
        ]);
        t.push([k, k + 1, k + 2]);
        let soup = crate::Mesh::new(p, t).unwrap();
        assert!(!soup.report().closed);
        let r = soup.repaired().unwrap();
        assert_eq!(r.dropped_triangles, 1);
        assert_eq!(r.merged_vertices, 36 + 3 - 8 - 1);
        let rep = r.mesh.report();
        assert!(rep.closed && rep.manifold && rep.oriented, "{rep:?}");
        assert_eq!(rep.triangles, 12);
        assert!(cube.repaired().is_none());
    }

    use super::*;
    use crate::shapes;

    /// A closed mesh with every triangle given its own three vertices.
    fn soup(m: &Mesh) -> Mesh {
        let mut p = Vec::new();
        let mut t = Vec::new();
        for tri in m.triangle_positions() {
            let b = p.len() as u32;
            p.extend(tri);
            t.push([b, b + 1, b + 2]);
        }
        Mesh::new(p, t).unwrap()
    }

    #[test]
    fn exact_weld_restores_a_soup() {
        let torus = shapes::torus(2.0, 0.5, 16, 8);
        let s = soup(&torus);
        assert!(!s.report().closed);
        assert_eq!(
            s.report().duplicate_vertices,
            s.vertex_count() - torus.vertex_count()
        );
        let w = s.weld(0.0).unwrap();
        assert_eq!(w.mesh.vertex_count(), torus.vertex_count());
        assert_eq!(
            w.report.merged_vertices,
            s.vertex_count() - torus.vertex_count()
        );
        let r = w.mesh.report();
        assert!(r.is_closed_manifold());
        assert_eq!(r.genus, Some(1));
    }

    #[test]
    fn tolerant_weld_merges_jittered_copies_and_collapses() {
        let cube = shapes::cuboid(DVec3::ONE);
        let s = soup(&cube);
        let (mut p, t) = s.into_parts();
        for (i, q) in p.iter_mut().enumerate() {
            *q += DVec3::splat(1e-7 * ((i % 5) as f64 - 2.0));
        }
        let jittered = Mesh::new(p, t).unwrap();
        assert!(jittered.weld(0.0).unwrap().mesh.vertex_count() > 8);
        let w = jittered.weld(1e-5).unwrap();
        assert_eq!(w.mesh.vertex_count(), 8);
        assert!(w.mesh.report().is_closed_manifold());
        // A tolerance as large as the cube collapses everything.
        let all = jittered.weld(10.0).unwrap();
        assert_eq!(all.mesh.vertex_count(), 1);
        assert_eq!(all.report.collapsed_triangles, 12);
        assert!(all.mesh.is_empty());
    }

    #[test]
    fn bad_tolerance_is_an_error() {
        let cube = shapes::cuboid(DVec3::ONE);
        for tol in [-1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                cube.weld(tol),
                Err(MeshError::InvalidTolerance { .. })
            ));
        }
    }
}
