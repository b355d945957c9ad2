//! Minkowski sums and offsets (issue 19, ADR 0012). So far:
//!
//! - [`offset`]: a solid grown or shrunk by a signed distance, `A + ball(r)`
//!   for `r > 0` and the erosion `A - ball(-r)` for `r < 0`, certified
//!   where the solid's field is the exact distance to its surface (a mesh):
//!   the offset surface's pieces are then the planes, cylinders and spheres
//!   at that distance from its triangles (`tp_field::Offset`);
//! - [`minkowski`]: the sum `A + B` or the difference `A - B` (erosion,
//!   `{x : x + B inside A}`) with a [`Tool`] B: a ball anywhere (the offset
//!   of A moved by the ball's centre), or, for a closed mesh A
//!   ([`minkowski_mesh`]), a convex polytope (`tp_field::PolytopeSum`,
//!   ADR 0013).

use std::sync::Arc;

use tp_field::scene::{Node, Scene};
use tp_field::{DQuat, DVec3, Mesh, Offset, Similarity, Transformed};

use crate::Solid;

/// Why an offset or a Minkowski sum cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OffsetError {
    /// The distance is NaN or infinite.
    #[error("offset distance must be finite, got {0}")]
    Distance(f64),
    /// The solid must be a mesh for a polytope tool.
    #[error("{0}: a polytope tool needs a mesh as the solid (a scene or a primitive has no triangles to sum)")]
    NotAMesh(String),
    /// The mesh could not be made a distance field (no triangle of
    /// non-zero area).
    #[error("{label}: {source}")]
    Sdf {
        /// The solid.
        label: String,
        /// Why.
        source: tp_field::SdfError,
    },
    /// The polytope sum cannot be built (the solid is not closed).
    #[error("{label}: {reason}")]
    Polytope {
        /// The solid.
        label: String,
        /// Why.
        reason: String,
    },
    /// The tool is not a finite ball.
    #[error("the ball must have a finite centre and a finite positive radius, got {centre} and {radius}")]
    Ball {
        /// Its centre.
        centre: DVec3,
        /// Its radius.
        radius: f64,
    },
}

/// The solid grown by `distance` (shrunk for a negative one): the points
/// whose signed distance to `solid` is at most `distance`. For a mesh
/// (whose field is the exact distance) the result is the exact offset and
/// certifies like any extraction; for another field (a primitive, a CSG
/// tree) it is `field - distance`, which the octree reports as without
/// surface access.
///
/// # Errors
/// [`OffsetError::Distance`] for a non-finite distance.
pub fn offset(solid: &Solid, distance: f64) -> Result<Solid, OffsetError> {
    if !distance.is_finite() {
        return Err(OffsetError::Distance(distance));
    }
    let mut warnings = solid.warnings.clone();
    if !solid.field.surface().is_some_and(|s| s.is_distance()) {
        warnings.push(tp_field::Warning::NotADistance.about(solid.label.clone()));
    }
    Ok(Solid {
        field: Arc::new(Offset {
            node: solid.field.clone(),
            distance,
        }),
        label: format!("{} offset by {distance}", solid.label),
        warnings,
    })
}

/// The second operand B of [`minkowski`].
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Tool {
    /// The ball of `radius` around `centre`.
    Ball {
        /// Its centre.
        centre: DVec3,
        /// Its radius.
        radius: f64,
    },
    /// A convex polytope, as a closed outward mesh ([`Tool::convex`]
    /// checks it).
    Convex(Mesh),
    /// The union of convex polytopes, which may overlap: a tool that is not
    /// convex, given by convex parts ([`Tool::of_mesh`] checks them). The
    /// sum with a union is the union of the sums, the difference the
    /// intersection of the differences.
    Parts(Vec<Mesh>),
}

impl Tool {
    /// The ball a scene is, if its tree is one `sphere` node under
    /// `transform` nodes (a sphere's rotation changes nothing; scales
    /// multiply its radius, translations move its centre).
    #[must_use]
    pub fn of_scene(scene: &Scene) -> Option<Tool> {
        // Maps from the node's frame to the scene's, outermost first.
        let mut placed = Similarity::default();
        let mut node = &scene.root;
        loop {
            match node {
                Node::Sphere { radius } => {
                    return Some(Tool::Ball {
                        centre: placed.translation,
                        radius: radius * placed.scale,
                    })
                }
                Node::Transform(t) => {
                    let scale = t.scale.unwrap_or(1.0);
                    let rotation = t.rotate.as_ref().map_or(DQuat::IDENTITY, |r| {
                        DQuat::from_axis_angle(
                            tp_field::DVec3::from_array(r.axis).normalize(),
                            r.degrees.to_radians(),
                        )
                    });
                    let translation = DVec3::from_array(t.translate.unwrap_or([0.0; 3]));
                    // placed(inner(p)) with inner(p) = scale * rotation * p +
                    // translation: only the centre and the scale matter.
                    placed.translation += placed.scale * (placed.rotation * translation);
                    placed.rotation *= rotation;
                    placed.scale *= scale;
                    node = &t.node;
                }
                _ => return None,
            }
        }
    }

    /// The convex polytope `mesh` bounds: the convex hull of its vertices,
    /// when that is the mesh's own solid up to rounding (a closed oriented
    /// manifold of one component whose vertices are all on the hull and
    /// whose volume is the hull's to 1e-9; a turned box's faces are then
    /// planar only up to rounding, its hull exactly convex). `None` for a
    /// mesh that is not convex.
    #[must_use]
    pub fn convex(mesh: &Mesh) -> Option<Tool> {
        let mesh = mesh.repaired().map_or_else(|| mesh.clone(), |r| r.mesh);
        let report = mesh.report();
        let volume = mesh.signed_volume();
        if !report.is_closed_manifold() || report.components.len() != 1 || volume <= 0.0 {
            return None;
        }
        let hull = tp_field::convex_hull(mesh.positions())?;
        let all_on_hull = hull.vertex_count() == mesh.vertex_count();
        let same = (hull.signed_volume() - volume).abs() <= 1e-9 * volume;
        (all_on_hull && same).then_some(Tool::Convex(hull))
    }

    /// The polytope tool a mesh is: [`Tool::convex`] for a mesh of one
    /// component; for several (after the exact repairs, so an STL's
    /// unshared corners are one piece), [`Tool::Parts`], the union of
    /// their solids, when each is convex.
    ///
    /// # Errors
    /// Which component is not convex (numbered from 0 in the order of the
    /// topology report's components, with its triangle count).
    pub fn of_mesh(mesh: &Mesh) -> Result<Tool, String> {
        let mesh = mesh.repaired().map_or_else(|| mesh.clone(), |r| r.mesh);
        let components = convex_part_candidates(&mesh);
        if components.len() <= 1 {
            return Tool::convex(&mesh).ok_or_else(|| {
                "the tool is not convex (a closed outward mesh whose vertices all lie on its \
                 convex hull); give a tool that is not convex as convex parts, the components \
                 of one mesh (they may overlap)"
                    .to_string()
            });
        }
        let mut parts = Vec::with_capacity(components.len());
        for (i, part) in components.iter().enumerate() {
            match Tool::convex(part) {
                Some(Tool::Convex(hull)) => parts.push(hull),
                _ => {
                    return Err(format!(
                        "component {i} of the tool ({} triangles) is not convex (each \
                         component of a tool of several must be a closed outward convex mesh)",
                        part.triangle_count()
                    ))
                }
            }
        }
        Ok(Tool::Parts(parts))
    }

    /// `-B`, the tool mirrored through the origin (for configuration-space
    /// obstacles, `A + (-B)`).
    #[must_use]
    pub fn negated(&self) -> Tool {
        match self {
            Tool::Ball { centre, radius } => Tool::Ball {
                centre: -*centre,
                radius: *radius,
            },
            Tool::Convex(m) => Tool::Convex(mirrored(m)),
            Tool::Parts(parts) => Tool::Parts(parts.iter().map(mirrored).collect()),
        }
    }
}

/// The pieces of a tool mesh: its triangles grouped across the edges that
/// have exactly two (so parts that share only corners or edges, as boxes
/// overlapping in a corner do, stay apart), each piece with only its own
/// vertices, in the order of their lowest triangle.
fn convex_part_candidates(mesh: &Mesh) -> Vec<Mesh> {
    let edges = tp_field::EdgeMap::new(mesh);
    let n = mesh.triangle_count();
    let mut sets = tp_field::UnionFind::new(n);
    for e in edges.iter() {
        if let [s, t] = edges.sides(e) {
            sets.union(s.triangle, t.triangle);
        }
    }
    // Triangles by part, parts by their lowest triangle.
    let mut part_of_root = vec![usize::MAX; n];
    let mut parts: Vec<Vec<usize>> = Vec::new();
    for t in 0..n {
        let r = sets.find(t as u32) as usize;
        if part_of_root[r] == usize::MAX {
            part_of_root[r] = parts.len();
            parts.push(Vec::new());
        }
        parts[part_of_root[r]].push(t);
    }
    // Each part with its own copy of the vertices it uses.
    let mut index = vec![u32::MAX; mesh.vertex_count()];
    parts
        .iter()
        .map(|part| {
            let mut positions = Vec::new();
            let triangles = part
                .iter()
                .map(|&t| {
                    mesh.triangles()[t].map(|v| {
                        if index[v as usize] == u32::MAX {
                            index[v as usize] = positions.len() as u32;
                            positions.push(mesh.positions()[v as usize]);
                        }
                        index[v as usize]
                    })
                })
                .collect();
            for &t in part {
                for v in mesh.triangles()[t] {
                    index[v as usize] = u32::MAX;
                }
            }
            Mesh::new(positions, triangles).expect("a subset of a mesh")
        })
        .collect()
}

/// A mesh mirrored through the origin, turned round to stay outward.
fn mirrored(m: &Mesh) -> Mesh {
    let mut minus = Mesh::new(
        m.positions().iter().map(|&p| -p).collect(),
        m.triangles().to_vec(),
    )
    .expect("same size");
    minus.flip();
    minus
}

/// The two Minkowski operations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MinkowskiOp {
    /// `A + B = {a + b}`.
    Sum,
    /// `A - B = {x : x + B inside A}` (erosion).
    Difference,
}

impl std::str::FromStr for MinkowskiOp {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "sum" => Ok(MinkowskiOp::Sum),
            "difference" => Ok(MinkowskiOp::Difference),
            _ => Err(format!(
                "unknown Minkowski operation '{s}' (sum, difference)"
            )),
        }
    }
}

/// `A + B` or `A - B` for a tool B. A ball of radius `r` around `c`: the
/// sum is A grown by `r` ([`offset`]) moved by `c`, the difference A
/// shrunk by `r` moved by `-c` (a ball away from the origin moves the
/// result). Certified as [`offset`] is: for meshes.
///
/// # Errors
/// [`OffsetError::Ball`] for a ball with a non-finite centre or a radius
/// that is not finite and positive; [`OffsetError::NotAMesh`] for a
/// polytope tool (use [`minkowski_mesh`]).
pub fn minkowski(a: &Solid, b: &Tool, op: MinkowskiOp) -> Result<Solid, OffsetError> {
    let (centre, radius) = match b {
        Tool::Ball { centre, radius } => (*centre, *radius),
        Tool::Convex(_) | Tool::Parts(_) => return Err(OffsetError::NotAMesh(a.label.clone())),
    };
    if !(centre.is_finite() && radius.is_finite() && radius > 0.0) {
        return Err(OffsetError::Ball { centre, radius });
    }
    let (distance, shift, sign) = match op {
        MinkowskiOp::Sum => (radius, centre, "+"),
        MinkowskiOp::Difference => (-radius, -centre, "-"),
    };
    let grown = offset(a, distance)?;
    let label = format!("{} {sign} ball({radius} at {centre})", a.label);
    let field = if shift == DVec3::ZERO {
        grown.field
    } else {
        // A translation by a finite vector is always a valid similarity.
        let moved = Transformed::new(grown.field, Similarity::translation(shift))
            .map_err(|_| OffsetError::Ball { centre, radius })?;
        Arc::new(moved)
    };
    Ok(Solid {
        field,
        label,
        warnings: grown.warnings,
    })
}

/// `A + B` or `A - B` for a mesh A (repaired and turned as
/// [`Solid::from_mesh`] does) and any tool. A ball as in [`minkowski`]; a
/// convex polytope B through its gauge distance to A, whose surface is
/// the convolution's facets (`tp_field::PolytopeSum`, ADR 0013). Exact up
/// to the rounding of the vertex sums; certified like any extraction. The
/// mesh must be closed for a polytope.
///
/// # Errors
/// As [`minkowski`], and [`OffsetError::Sdf`] for a mesh without a
/// triangle of non-zero area.
pub fn minkowski_mesh(
    a: &Mesh,
    label: &str,
    b: &Tool,
    op: MinkowskiOp,
) -> Result<Solid, OffsetError> {
    let solid = Solid::from_mesh(a, label).map_err(|source| OffsetError::Sdf {
        label: label.to_string(),
        source,
    })?;
    let parts: Vec<&Mesh> = match b {
        Tool::Convex(tool) => vec![tool],
        Tool::Parts(parts) => parts.iter().collect(),
        Tool::Ball { .. } => return minkowski(&solid, b, op),
    };
    // The mesh the solid was built from: repaired and turned the same way.
    let mut mesh = a.repaired().map_or_else(|| a.clone(), |r| r.mesh);
    if mesh.report().is_closed_manifold() && mesh.signed_volume() < 0.0 {
        mesh.flip();
    }
    let polytope_error = |reason: String| OffsetError::Polytope {
        label: label.to_string(),
        reason,
    };
    let erode = op == MinkowskiOp::Difference;
    let mut fields = Vec::with_capacity(parts.len());
    for tool in &parts {
        let field = tp_field::PolytopeSum::new(&mesh, tool, erode)
            .map_err(|e| polytope_error(e.to_string()))?;
        fields.push(Arc::new(field) as tp_field::Field);
    }
    // A + (B1 u B2) = (A + B1) u (A + B2); A - (B1 u B2) = (A - B1) n (A - B2).
    let field: tp_field::Field = match (fields.len(), erode) {
        (1, _) => fields.pop().expect("one"),
        (_, false) => {
            Arc::new(tp_field::Union::new(fields).map_err(|e| polytope_error(e.to_string()))?)
        }
        (_, true) => Arc::new(
            tp_field::Intersection::new(fields).map_err(|e| polytope_error(e.to_string()))?,
        ),
    };
    let sign = match op {
        MinkowskiOp::Sum => "+",
        MinkowskiOp::Difference => "-",
    };
    let mut warnings = solid.warnings;
    if let Some(pair) = nearly_coplanar_parts(&parts) {
        warnings.push(tp_field::Warning::NearlyCoplanarParts { parts: pair }.about("the tool"));
    }
    let vertices: usize = parts.iter().map(|t| t.vertex_count()).sum();
    let what = match parts.len() {
        1 => format!("polytope of {vertices} vertices"),
        n => format!("union of {n} convex polytopes of {vertices} vertices"),
    };
    Ok(Solid {
        field,
        label: format!("{label} {sign} {what}"),
        warnings,
    })
}

/// The first two parts with faces in one plane (facing the same way) up to
/// rounding but not exactly: every vertex of a face of one within 1e-9 of
/// the parts' size of the other's face plane, not all exactly on it.
fn nearly_coplanar_parts(parts: &[&Mesh]) -> Option<[usize; 2]> {
    for i in 0..parts.len() {
        for j in i + 1..parts.len() {
            let size = parts[i]
                .bounds()
                .diagonal()
                .max(parts[j].bounds().diagonal());
            for t in parts[i].triangle_positions() {
                let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
                for s in parts[j].triangle_positions() {
                    let m = (s[1] - s[0]).cross(s[2] - s[0]).normalize();
                    if n.dot(m) < 1.0 - 1e-9
                        || s.iter().any(|&p| n.dot(p - t[0]).abs() > 1e-9 * size)
                    {
                        continue;
                    }
                    if !s.iter().all(|&p| tp_field::coplanar::on_plane(&t, p)) {
                        return Some([i, j]);
                    }
                }
            }
        }
    }
    None
}
