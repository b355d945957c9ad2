//! Offsets and Minkowski sums of solids that are not meshes (primitives,
//! CSG trees), certified through a certified mesh of the solid (ADR 0012):
//! the solid is extracted at a quarter of the tolerance, that mesh is
//! simplified within another quarter (`simplify`, which keeps its genus,
//! components and embedding), and the offset or sum of the simplified
//! mesh, whose distance is exact, is extracted at what is left.
//!
//! Offsets and sums move the boundary by at most the Hausdorff distance
//! between the operands (`d_H(A + B, A' + B) <= d_H(A, A')`, and the same
//! for the erosion's complement), so the two bounds add. The topology
//! certified is that of the mesh's sum: where the solid's own sum has
//! features closer than the mesh's bound (two parts of the result touching
//! within it), the two may differ, which a warning says.

use tp_field::{Mesh, Warning};
use tp_octree::{Eps, Extraction, Options};

use crate::{
    certify, minkowski_mesh, offset, simplify, BooleanError, MinkowskiOp, Solid, Target, Tool,
};

/// `a` grown (or shrunk) by `distance` through a certified mesh of it;
/// see the module's notes.
///
/// # Errors
/// As [`certify`], and [`BooleanError::Offset`] for a distance that is not
/// finite.
pub fn offset_through_mesh(
    a: &Solid,
    distance: f64,
    config: &Options,
) -> Result<Extraction, BooleanError> {
    through_mesh(a, config, |mesh| {
        let solid = Solid::from_mesh(mesh, &a.label)
            .map_err(|source| BooleanError::Sdf { operand: 0, source })?;
        Ok(offset(&solid, distance)?)
    })
}

/// `a + b` or `a - b` for a ball `b`, through a certified mesh of `a`;
/// see the module's notes.
///
/// Polytope tools are refused ([`crate::OffsetError::NotAMesh`]): the sum
/// of a tessellated curved solid and a tool with large faces has many
/// facets a rounding apart (the tool's faces moved by nearly equal
/// supports), which the octree cannot tell apart, so it would refine for
/// minutes and not certify.
///
/// # Errors
/// As [`certify`] and [`minkowski_mesh`].
pub fn minkowski_through_mesh(
    a: &Solid,
    b: &Tool,
    op: MinkowskiOp,
    config: &Options,
) -> Result<Extraction, BooleanError> {
    if !matches!(b, Tool::Ball { .. }) {
        return Err(crate::OffsetError::NotAMesh(a.label.clone()).into());
    }
    through_mesh(a, config, |mesh| Ok(minkowski_mesh(mesh, &a.label, b, op)?))
}

/// Extracts `a` at a quarter of the tolerance, simplifies the mesh within
/// another quarter, builds `then` of it, and extracts that at the rest;
/// the certificate carries all three.
fn through_mesh(
    a: &Solid,
    config: &Options,
    then: impl FnOnce(&Mesh) -> Result<Solid, BooleanError>,
) -> Result<Extraction, BooleanError> {
    // The tolerance as the user gave it, in the solid's units.
    let total = match config.eps {
        Eps::Absolute(e) => e,
        Eps::Relative(r) => {
            let bounds = config
                .domain
                .or_else(|| a.field.bounds())
                .ok_or(BooleanError::Octree(tp_octree::OctreeError::NoDomain))?;
            r * bounds.diagonal()
        }
    };
    let exec = &config.exec;
    let stage = |eps: f64, from: f32, to: f32| {
        Options {
            eps: Eps::Absolute(eps),
            ..config.clone()
        }
        .with_exec(exec.span(from, to))
    };
    let first = certify(a.clone(), &stage(total / 4.0, 0.0, 0.3))?;
    let mut meshed = first.certificate.hausdorff_bound;
    let fewer = match simplify(
        &first.mesh,
        &a.label,
        Target::Tolerance,
        &stage(total / 4.0, 0.3, 0.5),
    ) {
        Ok(s) if s.certificate.certified => Some(s),
        Err(e) if e.is_cancelled() => {
            return Err(BooleanError::Octree(tp_octree::OctreeError::Cancelled))
        }
        // Kept as extracted when it cannot be simplified with a certificate.
        _ => None,
    };
    let mesh = match &fewer {
        Some(s) => {
            meshed += s.certificate.hausdorff_bound;
            &s.mesh
        }
        None => &first.mesh,
    };
    let solid = then(mesh)?;
    let mut rest = stage(total - meshed, 0.5, 1.0);
    // The result's own box: a sum is larger than the solid.
    rest.domain = None;
    let mut out = certify(solid, &rest)?;
    let c = &mut out.certificate;
    c.hausdorff_bound += meshed;
    c.eps = total;
    if !first.certificate.certified {
        c.certified = false;
        c.problems.push(format!(
            "the mesh of {} it was computed through is not certified",
            a.label
        ));
    }
    let mut warnings = a.warnings.clone();
    warnings.push(Warning::ThroughMesh.about(a.label.clone()));
    warnings.append(&mut c.warnings);
    c.warnings = warnings;
    Ok(out)
}
