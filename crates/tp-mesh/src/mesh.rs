//! The indexed triangle mesh.

use std::fmt;

use glam::{DAffine3, DVec3};

use crate::Aabb;

/// Index of a vertex in a [`Mesh`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
pub struct VertexId(pub u32);

/// Index of a triangle in a [`Mesh`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
pub struct TriangleId(pub u32);

impl fmt::Display for VertexId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "vertex {}", self.0)
    }
}

impl fmt::Display for TriangleId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "triangle {}", self.0)
    }
}

/// Why a list of positions and triangles is not a [`Mesh`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// A position has a NaN or infinite coordinate.
    #[error("{vertex} has a non-finite coordinate ({position})")]
    NonFinite {
        /// The offending vertex.
        vertex: VertexId,
        /// Its position.
        position: DVec3,
    },
    /// A triangle refers to a vertex that does not exist.
    #[error("{triangle} refers to vertex {index}, but the mesh has {vertex_count} vertices")]
    IndexOutOfRange {
        /// The offending triangle.
        triangle: TriangleId,
        /// The index it holds.
        index: u32,
        /// How many vertices the mesh has.
        vertex_count: usize,
    },
    /// A weld tolerance that is negative, NaN or infinite.
    #[error("weld tolerance must be finite and non-negative, got {tolerance}")]
    InvalidTolerance {
        /// The tolerance given.
        tolerance: f64,
    },
    /// More vertices or triangles than `u32` indices can address.
    #[error("{count} {what} exceed the u32 index range")]
    TooLarge {
        /// `"vertices"` or `"triangles"`.
        what: &'static str,
        /// How many there were.
        count: usize,
    },
}

/// An indexed triangle mesh: `f64` positions and `[u32; 3]` triangles.
///
/// Triangles are counter-clockwise seen from outside, so their normals
/// `(b - a) x (c - a)` point out of the solid. Every `Mesh` upholds two
/// invariants, checked by [`Mesh::new`]: every coordinate is finite and every
/// index is in range. Nothing else is assumed: a mesh may be open,
/// non-manifold, inconsistently oriented or empty; [`Mesh::report`] tells
/// which, and [`crate::ClosedManifold`] is the validated type for operations
/// that need a closed manifold.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    positions: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// Builds a mesh, checking that every coordinate is finite and every
    /// index refers to an existing vertex.
    ///
    /// # Errors
    /// [`MeshError`] naming the first offending vertex or triangle.
    pub fn new(positions: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        if positions.len() > u32::MAX as usize {
            return Err(MeshError::TooLarge {
                what: "vertices",
                count: positions.len(),
            });
        }
        if triangles.len() > u32::MAX as usize {
            return Err(MeshError::TooLarge {
                what: "triangles",
                count: triangles.len(),
            });
        }
        if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
            return Err(MeshError::NonFinite {
                vertex: VertexId(i as u32),
                position: positions[i],
            });
        }
        let n = positions.len();
        for (t, tri) in triangles.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i as usize >= n) {
                return Err(MeshError::IndexOutOfRange {
                    triangle: TriangleId(t as u32),
                    index,
                    vertex_count: n,
                });
            }
        }
        Ok(Mesh {
            positions,
            triangles,
        })
    }

    /// The mesh with no vertices and no triangles.
    #[must_use]
    pub fn empty() -> Self {
        Mesh::default()
    }

    /// Vertex positions.
    #[must_use]
    pub fn positions(&self) -> &[DVec3] {
        &self.positions
    }

    /// Triangles as vertex indices, counter-clockwise seen from outside.
    #[must_use]
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Number of vertices.
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Whether the mesh has no triangles.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The corner positions of triangle `t`.
    ///
    /// # Panics
    /// If `t` is not a triangle index of this mesh.
    #[must_use]
    pub fn triangle(&self, t: usize) -> [DVec3; 3] {
        let [a, b, c] = self.triangles[t];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// Iterator over the corner positions of every triangle.
    pub fn triangle_positions(&self) -> impl ExactSizeIterator<Item = [DVec3; 3]> + '_ {
        (0..self.triangles.len()).map(|t| self.triangle(t))
    }

    /// Bounding box of the vertices (empty for a mesh without vertices).
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(&self.positions)
    }

    /// Gives back positions and triangles.
    #[must_use]
    pub fn into_parts(self) -> (Vec<DVec3>, Vec<[u32; 3]>) {
        (self.positions, self.triangles)
    }

    /// Adds `other` as further, disjoint vertices and triangles.
    ///
    /// # Errors
    /// [`MeshError::TooLarge`] when the result would exceed `u32` indices.
    pub fn append(&mut self, other: &Mesh) -> Result<(), MeshError> {
        let offset = self.positions.len();
        let total = offset + other.positions.len();
        if total > u32::MAX as usize {
            return Err(MeshError::TooLarge {
                what: "vertices",
                count: total,
            });
        }
        let offset = offset as u32;
        self.positions.extend_from_slice(&other.positions);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + offset, t[1] + offset, t[2] + offset]),
        );
        Ok(())
    }

    /// The mesh mapped through `transform`. A transform that mirrors
    /// (negative determinant) also reverses every triangle, so outward
    /// normals stay outward.
    ///
    /// # Errors
    /// [`MeshError::NonFinite`] if the transform sends a vertex to infinity or
    /// NaN.
    pub fn transformed(&self, transform: &DAffine3) -> Result<Mesh, MeshError> {
        let positions = self
            .positions
            .iter()
            .map(|&p| transform.transform_point3(p))
            .collect();
        let mut triangles = self.triangles.clone();
        if transform.matrix3.determinant() < 0.0 {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        Mesh::new(positions, triangles)
    }

    /// Reverses the orientation of every triangle (inside becomes outside).
    pub fn flip(&mut self) {
        for t in &mut self.triangles {
            t.swap(1, 2);
        }
    }

    /// Signed volume enclosed by the triangles (divergence theorem), positive
    /// for a closed, outward-oriented mesh. Meaningless for an open mesh.
    #[must_use]
    pub fn signed_volume(&self) -> f64 {
        // Relative to the bounding-box centre, which keeps the sum well
        // conditioned for meshes far from the origin.
        let o = self.bounds().center();
        let o = if o.is_finite() { o } else { DVec3::ZERO };
        self.triangle_positions()
            .map(|[a, b, c]| (a - o).dot((b - o).cross(c - o)))
            .sum::<f64>()
            / 6.0
    }

    /// Total surface area.
    #[must_use]
    pub fn area(&self) -> f64 {
        self.triangle_positions()
            .map(|[a, b, c]| 0.5 * (b - a).cross(c - a).length())
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> Mesh {
        Mesh::new(
            vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        )
        .unwrap()
    }

    #[test]
    fn new_rejects_bad_input() {
        let err = Mesh::new(vec![DVec3::ZERO, DVec3::new(f64::NAN, 0.0, 0.0)], vec![]);
        assert!(matches!(
            err,
            Err(MeshError::NonFinite {
                vertex: VertexId(1),
                ..
            })
        ));
        let err = Mesh::new(vec![DVec3::ZERO; 3], vec![[0, 1, 2], [0, 1, 3]]);
        assert!(matches!(
            err,
            Err(MeshError::IndexOutOfRange {
                triangle: TriangleId(1),
                index: 3,
                ..
            })
        ));
        let msg = err.unwrap_err().to_string();
        assert!(msg.contains("triangle 1"), "{msg}");
    }

    #[test]
    fn volume_and_area_of_unit_tetrahedron() {
        let m = tetra();
        assert!((m.signed_volume() - 1.0 / 6.0).abs() < 1e-15);
        let area = 1.5 + 0.5 * 3f64.sqrt();
        assert!((m.area() - area).abs() < 1e-14);
        let mut f = m.clone();
        f.flip();
        assert!((f.signed_volume() + 1.0 / 6.0).abs() < 1e-15);
    }

    #[test]
    fn mirroring_keeps_orientation_outward() {
        let m = tetra();
        let mirror = DAffine3::from_scale(DVec3::new(-1.0, 1.0, 1.0));
        let t = m.transformed(&mirror).unwrap();
        assert!((t.signed_volume() - 1.0 / 6.0).abs() < 1e-15);
        let inf = DAffine3::from_scale(DVec3::splat(f64::INFINITY));
        assert!(t.transformed(&inf).is_err());
    }

    #[test]
    fn append_offsets_indices() {
        let mut m = tetra();
        m.append(&tetra()).unwrap();
        assert_eq!(m.vertex_count(), 8);
        assert_eq!(m.triangles()[4], [4, 6, 5]);
        assert!((m.signed_volume() - 2.0 / 6.0).abs() < 1e-15);
    }
}
