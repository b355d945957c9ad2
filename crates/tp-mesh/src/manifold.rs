//! The validated closed-manifold mesh type.

use crate::topology::analyse;
use crate::{Mesh, TopologyReport, TriangleId, VertexId};

/// One reason a mesh is not a closed, oriented 2-manifold.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TopologyError {
    /// The mesh has no triangles.
    #[error("the mesh has no triangles")]
    Empty,
    /// An edge with only one triangle: the surface has a hole.
    #[error("boundary edge ({}, {}) of {triangle}", edge[0].0, edge[1].0)]
    BoundaryEdge {
        /// The edge's vertices.
        edge: [VertexId; 2],
        /// Its only triangle.
        triangle: TriangleId,
    },
    /// An edge with more than two triangles.
    #[error("edge ({}, {}) has {} triangles", edge[0].0, edge[1].0, triangles.len())]
    NonManifoldEdge {
        /// The edge's vertices.
        edge: [VertexId; 2],
        /// All its triangles.
        triangles: Vec<TriangleId>,
    },
    /// A vertex whose triangles form more than one fan (e.g. two cones
    /// touching at their tips).
    #[error("{vertex} is non-manifold")]
    NonManifoldVertex {
        /// The vertex.
        vertex: VertexId,
    },
    /// Two triangles traverse their shared edge in the same direction.
    #[error("{} and {} disagree in orientation across edge ({}, {})", triangles[0], triangles[1], edge[0].0, edge[1].0)]
    Misoriented {
        /// The edge's vertices.
        edge: [VertexId; 2],
        /// The two triangles.
        triangles: [TriangleId; 2],
    },
    /// A triangle with a repeated vertex or three collinear corners.
    #[error("{triangle} is degenerate (zero area)")]
    DegenerateTriangle {
        /// The triangle.
        triangle: TriangleId,
    },
    /// Consistently oriented, but with normals pointing inward.
    #[error("the mesh is inside out (signed volume {volume})")]
    InsideOut {
        /// The (negative) signed volume.
        volume: f64,
    },
}

/// Every reason [`ClosedManifold::new`] refused a mesh, with the mesh given
/// back.
#[derive(Clone, thiserror::Error)]
#[error("not a closed manifold: {} problem(s), first: {}", errors.len(), errors[0])]
pub struct ManifoldError {
    /// The problems found, in a deterministic order: emptiness, then edges,
    /// vertices and triangles by index, then orientation of the whole.
    pub errors: Vec<TopologyError>,
    /// The mesh that was refused.
    pub mesh: Mesh,
}

impl std::fmt::Debug for ManifoldError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // The mesh can be huge; show its size only.
        f.debug_struct("ManifoldError")
            .field("errors", &self.errors)
            .field("vertices", &self.mesh.vertex_count())
            .field("triangles", &self.mesh.triangle_count())
            .finish()
    }
}

/// A mesh known to bound a solid: non-empty, closed, manifold, consistently
/// and outwardly oriented, without degenerate triangles.
///
/// The only way to get one is [`ClosedManifold::new`], which checks all of
/// that, so operations that need a solid take this type.
#[derive(Clone, Debug)]
pub struct ClosedManifold {
    mesh: Mesh,
    report: TopologyReport,
}

impl Mesh {
    /// Every reason this mesh is not a closed, oriented 2-manifold; empty if
    /// it is one (see [`ClosedManifold`]).
    #[must_use]
    pub fn closed_manifold_errors(&self) -> Vec<TopologyError> {
        let mut errors = Vec::new();
        if self.is_empty() {
            errors.push(TopologyError::Empty);
            return errors;
        }
        let a = analyse(self);
        let vid = |e: [u32; 2]| [VertexId(e[0]), VertexId(e[1])];
        for (e, t) in &a.boundary {
            errors.push(TopologyError::BoundaryEdge {
                edge: vid(*e),
                triangle: TriangleId(*t),
            });
        }
        for (e, ts) in &a.nonmanifold {
            errors.push(TopologyError::NonManifoldEdge {
                edge: vid(*e),
                triangles: ts.iter().map(|&t| TriangleId(t)).collect(),
            });
        }
        for (e, ts) in &a.misoriented {
            if let [t1, t2] = ts[..] {
                errors.push(TopologyError::Misoriented {
                    edge: vid(*e),
                    triangles: [TriangleId(t1), TriangleId(t2)],
                });
            }
        }
        for &v in &a.nonmanifold_vertices {
            errors.push(TopologyError::NonManifoldVertex {
                vertex: VertexId(v),
            });
        }
        for &t in &a.degenerate {
            errors.push(TopologyError::DegenerateTriangle {
                triangle: TriangleId(t),
            });
        }
        if errors.is_empty() {
            let volume = self.signed_volume();
            if volume.is_nan() || volume <= 0.0 {
                errors.push(TopologyError::InsideOut { volume });
            }
        }
        errors
    }
}

impl ClosedManifold {
    /// Checks `mesh` and wraps it.
    ///
    /// # Errors
    /// [`ManifoldError`] listing every [`TopologyError`] found, with the mesh
    /// given back.
    pub fn new(mesh: Mesh) -> Result<Self, ManifoldError> {
        let errors = mesh.closed_manifold_errors();
        if errors.is_empty() {
            let report = mesh.report();
            Ok(ClosedManifold { mesh, report })
        } else {
            Err(ManifoldError { errors, mesh })
        }
    }

    /// The mesh.
    #[must_use]
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// Its topology report (computed once, by the constructor).
    #[must_use]
    pub fn report(&self) -> &TopologyReport {
        &self.report
    }

    /// Total genus over all components.
    #[must_use]
    pub fn genus(&self) -> u32 {
        self.report.genus.unwrap_or(0)
    }

    /// Gives the mesh back.
    #[must_use]
    pub fn into_mesh(self) -> Mesh {
        self.mesh
    }
}

impl AsRef<Mesh> for ClosedManifold {
    fn as_ref(&self) -> &Mesh {
        &self.mesh
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    #[test]
    fn closed_shapes_are_accepted() {
        let m = ClosedManifold::new(shapes::holed_plate(2, 1.0)).unwrap();
        assert_eq!(m.genus(), 2);
        assert!(ClosedManifold::new(shapes::two_cubes()).is_ok());
    }

    #[test]
    fn each_defect_is_named() {
        let err = ClosedManifold::new(Mesh::empty()).unwrap_err();
        assert_eq!(err.errors, vec![TopologyError::Empty]);

        let err = ClosedManifold::new(shapes::open_cylinder(1.0, 1.0, 8)).unwrap_err();
        assert_eq!(err.errors.len(), 16);
        assert!(err
            .errors
            .iter()
            .all(|e| matches!(e, TopologyError::BoundaryEdge { .. })));

        let err = ClosedManifold::new(shapes::fin()).unwrap_err();
        let fin = err
            .errors
            .iter()
            .find_map(|e| match e {
                TopologyError::NonManifoldEdge { edge, triangles } => {
                    Some((*edge, triangles.len()))
                }
                _ => None,
            })
            .unwrap();
        assert_eq!(fin, ([VertexId(0), VertexId(1)], 3));

        let err = ClosedManifold::new(shapes::bowtie()).unwrap_err();
        assert!(err.errors.contains(&TopologyError::NonManifoldVertex {
            vertex: VertexId(0)
        }));

        let mut inside_out = shapes::cuboid(glam::DVec3::ONE);
        inside_out.flip();
        let err = ClosedManifold::new(inside_out).unwrap_err();
        assert!(matches!(err.errors[..], [TopologyError::InsideOut { volume }] if volume < 0.0));
        assert!(err.to_string().contains("inside out"), "{err}");
    }

    #[test]
    fn flipped_triangle_is_misoriented() {
        let (p, mut t) = shapes::cuboid(glam::DVec3::ONE).into_parts();
        t[5].swap(1, 2);
        let err = ClosedManifold::new(Mesh::new(p, t).unwrap()).unwrap_err();
        let mis: Vec<_> = err
            .errors
            .iter()
            .filter_map(|e| match e {
                TopologyError::Misoriented { triangles, .. } => Some(*triangles),
                _ => None,
            })
            .collect();
        assert_eq!(mis.len(), 3, "{:?}", err.errors);
        assert!(mis.iter().all(|ts| ts.contains(&TriangleId(5))));
    }
}
