//! Extraction of a placed field in its own frame (ADR 0011).
//!
//! A scene turned as a whole (`transform { rotate, node }`) is the same
//! solid as its node, moved. In the node's frame its faces are aligned
//! with the lattice and the faces its operands share lie exactly in one
//! plane, so the perturbation rule of ADR 0011 can decide them; in world
//! coordinates the turned planes are rounded apart. [`crate::extract`]
//! therefore extracts the node in its frame and maps the mesh by the
//! similarity: the components and genus are those of the node's surface,
//! and the Hausdorff bound scales with the similarity (plus the rounding
//! of the map).

use tp_field::{Aabb, DAffine3, DVec3, ScalarField, Similarity};

use crate::{Certificate, Eps, Extraction, OctreeError, Options};

/// The node a placed `field` holds with its similarity, and the options
/// for extracting the node in its frame, when the frame is worth using:
/// the field is placed ([`tp_field::Surface::placed`]) and the options do
/// not fix a world domain (whose lattice the caller chose).
pub(crate) fn node_frame<'f>(
    field: &'f dyn ScalarField,
    options: &Options,
) -> Option<(Similarity, &'f dyn ScalarField, Options)> {
    if options.domain.is_some() {
        return None;
    }
    let (sim, node) = field.surface()?.placed()?;
    // The tolerance in world units, from the world bounds as the caller
    // asked, then in the node's units.
    let eps = match options.eps {
        Eps::Absolute(e) => e,
        Eps::Relative(r) => r * field.bounds()?.diagonal(),
    };
    let local = Options {
        eps: Eps::Absolute(eps / sim.scale),
        ..options.clone()
    };
    Some((sim, node, local))
}

/// The extraction of the node in its frame, mapped to the world by `sim`.
pub(crate) fn to_world(sim: &Similarity, local: Extraction) -> Result<Extraction, OctreeError> {
    let m = sim.to_affine();
    let mesh = local
        .mesh
        .transformed(&m)
        .map_err(|e| OctreeError::Mc(tp_mc::McError::Mesh(e)))?;
    let c = local.certificate;
    let extent = mesh
        .positions()
        .iter()
        .fold(0.0f64, |a, p| a.max(p.abs().max_element()));
    // The map rounds each coordinate by a few ulps.
    let rounding = 8.0 * f64::EPSILON * extent;
    let mut problems = c.problems;
    let topology = mesh.report();
    if topology.triangles > 0
        && !(topology.closed && topology.manifold && topology.oriented)
        && problems.is_empty()
    {
        problems.push("the output is not a closed oriented manifold after mapping".into());
    }
    let certificate = Certificate {
        certified: problems.is_empty(),
        eps: c.eps * sim.scale,
        hausdorff_bound: if c.hausdorff_bound > 0.0 {
            c.hausdorff_bound * sim.scale * (1.0 + 1e-12) + rounding
        } else {
            0.0
        },
        domain: map_box(&m, &c.domain),
        uncertified: c
            .uncertified
            .into_iter()
            .map(|mut u| {
                u.bounds = map_box(&m, &u.bounds);
                u
            })
            .collect(),
        topology,
        problems,
        ..c
    };
    Ok(Extraction { mesh, certificate })
}

/// The box of the mapped corners of `b`.
fn map_box(m: &DAffine3, b: &Aabb) -> Aabb {
    let c: [DVec3; 8] = b.corners().map(|p| m.transform_point3(p));
    Aabb::from_points(&c)
}
