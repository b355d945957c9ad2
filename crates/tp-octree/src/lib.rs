//! The certified adaptive octree of **tp**.
//!
//! [`extract`] subdivides a cubic domain over any [`ScalarField`] that
//! exposes its surface pieces until every leaf is certified **empty** (the
//! field's interval excludes 0), proved free of surface, or a **surface
//! cell** that passes the sampling criteria of docs/design.md section 4:
//!
//! - **E**: every edge meets the surface at most twice, the number known
//!   exactly (exact crossing counts of the pieces, filtered by where the
//!   whole field can vanish; two only with a witness of the other sign
//!   between them: a sharp crease cut by the edge);
//! - **F**: no surface on a face without crossings, and a star-shaped face
//!   section (2D max-margin LP, [`lp`]) whose star point's side fixes how
//!   the crossings pair up;
//! - **C**: a star point in the cell on a side whose opposite part of the
//!   cell boundary is one disk per boundary loop (3D LP; algebraic pieces
//!   verified by an interval bound on `(x - p) . grad f` on the surface);
//! - **H**: surface cells no larger than `eps`.
//!
//! Cells still failing at the maximum depth are kept, polygonized and
//! **reported** in the [`Certificate`] with their box and criterion; the
//! build never loops and never hides them. The leaves are then
//! polygonized from the curves the surface draws on their boundaries
//! ([`polygonize()`]: Marching Cubes generalized to edges with two crossings
//! and to faces next to finer cells): crossings keyed by the finest lattice
//! edge holding them, one polygon per boundary loop, vertices refined on
//! the field.
//!
//! ```
//! use tp_octree::{extract, Eps, Options};
//! use tp_octree::tp_field::{DVec3, Field, Similarity, Sphere, Transformed, Union};
//! use std::sync::Arc;
//!
//! // Two unit spheres 0.01 apart: a uniform grid of the same finest
//! // resolution would merge them; the certificate guarantees two.
//! let ball = |x: f64| -> Result<Field, Box<dyn std::error::Error>> {
//!     let t = Similarity::translation(DVec3::new(x, 0.0, 0.0));
//!     Ok(Arc::new(Transformed::new(Sphere { radius: 1.0 }, t)?))
//! };
//! let field = Union::new(vec![ball(-1.005)?, ball(1.005)?])?;
//! let out = extract(&field, &Options { eps: Eps::Absolute(0.25), ..Options::default() })?;
//! assert!(out.certificate.certified);
//! assert_eq!(out.certificate.topology.components.len(), 2);
//! assert!(out.certificate.hausdorff_bound <= 0.25 * 3f64.sqrt());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The building block of the star tests is [`lp`], a maximum-margin linear
//! program in two and three variables (Seidel's randomized algorithm):
//!
//! ```
//! use tp_octree::lp::{star_point, HalfSpace, Side};
//! use tp_octree::DVec3;
//!
//! // The eight faces of an octahedron |x| + |y| + |z| <= 1, outward normals.
//! let mut planes = Vec::new();
//! for sx in [-1.0, 1.0] {
//!     for sy in [-1.0, 1.0] {
//!         for sz in [-1.0, 1.0] {
//!             planes.push(HalfSpace::new(DVec3::new(sx, sy, sz), 1.0));
//!         }
//!     }
//! }
//! // From inside the cell [-0.5, 0.5]^3, the best point is the centre,
//! // 1 / sqrt 3 away from every face: the surface is star-shaped from it.
//! let p = star_point(&planes, DVec3::splat(-0.5), DVec3::splat(0.5), 1e-9).unwrap();
//! assert_eq!(p.side, Side::Inside);
//! assert!(p.point.length() < 1e-9);
//! assert!((p.margin - 1.0 / 3f64.sqrt()).abs() < 1e-12);
//! ```
//!
//! # Guarantees and limits
//! See [`lp`]: returned points lie in the box, margins are recomputed in
//! `f64` from the caller's constraints, invalid input is an error rather
//! than a panic, and output is bit-identical for identical input. Optimality
//! is up to the tolerances documented there.

mod certificate;
mod criteria;
mod error;
mod frame;
pub mod lp;
mod octree;
mod planar;
mod polygonize;

pub use certificate::{Certificate, FeatureCounts, LeafCounts, UncertifiedCell};
pub use error::OctreeError;
pub use octree::{
    Criterion, Eps, Leaf, LeafKind, Octree, Options, DEFAULT_EXTRA_DEPTH, DEFAULT_FEATURE_ANGLE,
    FLAT_LEVELS, MAX_DEPTH,
};
pub use polygonize::{polygonize, Polygonized};

pub use glam::DVec2;
pub use tp_mc::tp_field::DVec3;

pub use tp_mc;
pub use tp_mc::tp_field;

use tp_field::{Aabb, Mesh, ScalarField};

/// A mesh and the certificate that comes with it.
#[derive(Debug)]
pub struct Extraction {
    /// The welded, indexed output mesh.
    pub mesh: Mesh,
    /// What is guaranteed about it.
    pub certificate: Certificate,
}

/// Builds the certified octree of `field` and polygonizes its leaves.
///
/// The mesh is produced even when some cells are uncertified; check
/// [`Certificate::certified`]. Output is identical for any thread count.
/// A field placed by a similarity (a scene turned as a whole) is extracted
/// in its node's frame and the mesh mapped back, unless `options` fix a
/// world domain (ADR 0011).
///
/// # Errors
/// As [`Octree::build`], and [`OctreeError::Mc`] if polygonization fails.
pub fn extract(field: &dyn ScalarField, options: &Options) -> Result<Extraction, OctreeError> {
    // A solid whose bounds are empty (an intersection of solids apart, a
    // part minus a larger one) is empty: a certified empty result. So is
    // one whose bounds are flat (solids touching at a face, an edge or a
    // corner, intersected): the regularized set has no interior there
    // (ADR 0011).
    let no_interior = |b: Aabb| !(0..3).all(|k| b.min[k] < b.max[k]);
    if options.domain.is_none() && field.bounds().is_some_and(no_interior) {
        let eps = match options.eps {
            Eps::Absolute(e) => e,
            Eps::Relative(_) => 0.0,
        };
        return Ok(Extraction {
            mesh: tp_field::Mesh::empty(),
            certificate: Certificate::empty(eps),
        });
    }
    // A placed node is extracted in its own frame (ADR 0011).
    if let Some((sim, node, local)) = frame::node_frame(field, options) {
        return frame::to_world(&sim, extract(node, &local)?);
    }
    // Where a flat leaf's polygon misses the bound (a crease whose vertex
    // could not be placed), a new build has flat leaves of one plane only,
    // until none misses it (one more build, as a rule).
    let mut forced = octree::Forced::default();
    let mut round = 0;
    let (tree, out) = loop {
        let tree = Octree::build_splitting(
            field,
            &Options {
                exec: options.exec.span(0.0, 0.8),
                ..options.clone()
            },
            &forced,
        )?;
        let out = polygonize(&tree, field, &options.exec.span(0.8, 1.0))?;
        round += 1;
        if out.coarse.is_empty() || round > FLAT_LEVELS {
            break (tree, out);
        }
        forced.extend(out.coarse.iter().map(|&i| {
            let l = &tree.leaves()[i as usize];
            (l.level, l.min)
        }));
    };
    let certificate = Certificate::new(
        &tree,
        out.mesh.report(),
        out.failures,
        out.features,
        out.flat_bound,
    );
    Ok(Extraction {
        mesh: out.mesh,
        certificate,
    })
}
