//! Certified simplification: fewer triangles, the same genus and
//! components, and a two-sided Hausdorff distance to the input's surface
//! within a stated bound (ADR 0014).
//!
//! - An input that is a closed oriented embedded manifold is decimated as
//!   it is: it is its own reference surface.
//! - Any other input (holes, non-manifold edges, self-intersections) is
//!   first extracted through the certified octree as the solid its winding
//!   number bounds (with a warning), at half the tolerance; that mesh is
//!   decimated within the other half, and the bound is the sum.
//!
//! Layout: `quadric.rs` (the collapse order), `envelope.rs` (the two-sided
//! distance test), `grid.rs` (triangles near a new one), `collapse.rs`
//! (the collapses and their checks).

mod batches;
mod collapse;
mod edits;
mod envelope;
mod grid;
mod height;
mod quadric;
mod remesh;
mod slivers;

use tp_field::tp_mesh::{Quality, TopologyReport};
use tp_field::{Mesh, MeshSdf, Warning};
use tp_octree::{Certificate, Eps, OctreeError, Options};

use crate::{certify, BooleanError, Solid};
use collapse::{Decimator, Stop};
pub use remesh::{remesh, RemeshOptions, Remeshed};

/// How far to simplify.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// The fewest triangles within the tolerance `Options::eps`.
    Tolerance,
    /// At most this many triangles, with the smallest bound found on the
    /// way, at most `Options::eps`.
    Triangles(usize),
    /// At most this fraction of the input's triangles (as `Triangles`).
    Ratio(f64),
}

/// A certified simplification.
#[derive(Clone, Debug)]
pub struct Simplified {
    /// The simplified mesh.
    pub mesh: Mesh,
    /// What is guaranteed: `certified`, `hausdorff_bound` (to the input's
    /// surface, two-sided), the output's topology, warnings about the input.
    /// Octree figures (leaves, depths, samples) are those of the repair
    /// extraction, zero when the input was decimated as it is.
    pub certificate: Certificate,
    /// The input's topology.
    pub input: TopologyReport,
    /// Whether the input was first made watertight through the octree.
    pub repaired: bool,
    /// The output's triangle shapes (angles, valences).
    pub quality: Quality,
    /// Whether a triangle-count target was reached (always `true` for
    /// [`Target::Tolerance`]); when not, the mesh is the smallest found
    /// within the bound.
    pub target_reached: bool,
}

/// What can go wrong in a simplification.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimplifyError {
    /// The input has no triangle of non-zero area.
    #[error("the input has no triangle of non-zero area")]
    Empty,
    /// A ratio outside `0..=1`, a tolerance that is not positive.
    #[error("{0}")]
    BadTarget(String),
    /// The repair extraction failed, or the work was cancelled.
    #[error(transparent)]
    Extraction(#[from] BooleanError),
}

impl SimplifyError {
    /// Whether the work was cancelled (by the cancel token or the memory
    /// budget of `Options::exec`).
    #[must_use]
    pub fn is_cancelled(&self) -> bool {
        matches!(
            self,
            SimplifyError::Extraction(BooleanError::Octree(OctreeError::Cancelled))
        )
    }
}

fn cancelled() -> SimplifyError {
    SimplifyError::Extraction(BooleanError::Octree(OctreeError::Cancelled))
}

/// How close to the truth the reported bound is measured, as a fraction
/// of the tolerance.
const MEASURE_SLACK: f64 = 0.01;

/// Failed collapses in a row that end a pass of the schedule before its
/// last.
const PATIENCE: usize = 500;

/// The tolerances tried in turn for a triangle-count target, as fractions
/// of the tolerance.
const SCHEDULE: [f64; 4] = [1.0 / 64.0, 1.0 / 16.0, 1.0 / 4.0, 1.0];

/// Simplifies `mesh` (`label` names it in warnings) to `target`, within
/// the tolerance `config.eps` of its surface, keeping its genus and
/// components; `config.exec` gives progress and cancellation, and the
/// other options serve the repair extraction of a dirty input.
///
/// # Errors
/// [`SimplifyError`]: an empty input, a bad target, a failed repair, or
/// cancellation.
pub fn simplify(
    mesh: &Mesh,
    label: &str,
    target: Target,
    config: &Options,
) -> Result<Simplified, SimplifyError> {
    let floor = match target {
        Target::Tolerance => 0,
        Target::Triangles(n) => n,
        Target::Ratio(f) if (0.0..=1.0).contains(&f) => {
            (f * mesh.triangle_count() as f64).round() as usize
        }
        Target::Ratio(f) => {
            return Err(SimplifyError::BadTarget(format!(
                "the ratio must lie between 0 and 1 (got {f})"
            )))
        }
    };
    let start = match begin(mesh, label, config)? {
        Begun::Ready(start) => start,
        Begun::Uncertified(out, input) => {
            return Ok(Simplified {
                target_reached: out.mesh.triangle_count() <= floor.max(1),
                quality: out.mesh.quality(),
                mesh: out.mesh,
                certificate: out.certificate,
                input,
                repaired: true,
            })
        }
    };
    let budget = start.eps - start.spent;
    let reference = MeshSdf::new(&start.mesh).map_err(|_| SimplifyError::Empty)?;
    let mut d = Decimator::new(&start.mesh, &reference);
    // A count is reached at the smallest tolerance of a short schedule, so
    // that the bound is not spent where it need not be.
    let passes: &[f64] = match target {
        Target::Tolerance => &[1.0],
        _ => &SCHEDULE,
    };
    for (k, &f) in passes.iter().enumerate() {
        let span = start.phase.span(
            k as f32 / passes.len() as f32,
            (k + 1) as f32 / passes.len() as f32,
        );
        let patience = if k + 1 < passes.len() {
            PATIENCE
        } else {
            usize::MAX
        };
        d.run(budget * f, floor, patience, &span)
            .map_err(|Stop::Cancelled| cancelled())?;
        if d.live_triangles() <= floor {
            break;
        }
    }
    let (out, certificate) = finish(&mut d, &start)?;
    Ok(Simplified {
        target_reached: out.triangle_count() <= floor || target == Target::Tolerance,
        quality: out.quality(),
        mesh: out,
        certificate,
        input: start.input,
        repaired: !start.clean,
    })
}

/// The mesh an edit starts from, which is also its reference, and what
/// is already spent of the tolerance.
struct Start {
    mesh: Mesh,
    certificate: Certificate,
    spent: f64,
    eps: f64,
    /// Decimated as it is (no repair through the octree).
    clean: bool,
    input: TopologyReport,
    /// Progress and cancellation of the edits (after any repair).
    phase: tp_field::exec::Exec,
}

/// A start, or a repair extraction that could not be certified.
enum Begun {
    Ready(Start),
    Uncertified(tp_octree::Extraction, TopologyReport),
}

/// The tolerance of `config` for `mesh`, and the mesh to edit: the input
/// itself when it is a closed oriented embedded manifold, else its
/// certified repair at half the tolerance.
fn begin(mesh: &Mesh, label: &str, config: &Options) -> Result<Begun, SimplifyError> {
    let input = mesh.report();
    let diagonal = mesh.bounds().diagonal();
    let eps = match config.eps {
        Eps::Absolute(e) => e,
        Eps::Relative(r) => r * diagonal,
    };
    if !(eps > 0.0 && eps.is_finite()) {
        return Err(SimplifyError::BadTarget(format!(
            "the tolerance must be a positive number (got {eps})"
        )));
    }
    let solid = Solid::from_mesh(mesh, label).map_err(|_| SimplifyError::Empty)?;
    let clean = solid.warnings.iter().all(|w| match w {
        Warning::About { warning, .. } => {
            matches!(**warning, Warning::Repaired { .. } | Warning::InsideOut)
        }
        _ => false,
    });
    let exec = &config.exec;
    if clean {
        let start = clean_start(mesh);
        let certificate = plain_certificate(&start, eps, solid.warnings.clone());
        return Ok(Begun::Ready(Start {
            mesh: start,
            certificate,
            spent: 0.0,
            eps,
            clean,
            input,
            phase: exec.clone(),
        }));
    }
    let half = Options {
        eps: Eps::Absolute(eps / 2.0),
        ..config.clone()
    };
    let out = certify(solid, &half.with_exec(exec.span(0.0, 0.3)))?;
    if !out.certificate.certified {
        return Ok(Begun::Uncertified(out, input));
    }
    Ok(Begun::Ready(Start {
        spent: out.certificate.hausdorff_bound,
        mesh: out.mesh,
        certificate: out.certificate,
        eps,
        clean,
        input,
        phase: exec.span(0.3, 1.0),
    }))
}

/// The edited mesh with its certificate: the bound measured, the outside
/// guard run.
fn finish(d: &mut Decimator<'_>, start: &Start) -> Result<(Mesh, Certificate), SimplifyError> {
    let budget = start.eps - start.spent;
    let delta = d
        .measure(budget, MEASURE_SLACK * budget, &start.phase)
        .map_err(|Stop::Cancelled| cancelled())?;
    let out = d.mesh();
    let mut certificate = start.certificate.clone();
    certificate.hausdorff_bound = start.spent + delta;
    certificate.eps = start.eps;
    guard(&out, &start.mesh.report(), &mut certificate);
    Ok((out, certificate))
}

/// The input as its solid reads it: exact repairs (merged duplicates,
/// zero-area slivers dropped) and turned outward.
fn clean_start(mesh: &Mesh) -> Mesh {
    let mut m = match mesh.repaired() {
        Some(r) => r.mesh,
        None => mesh.clone(),
    };
    if m.signed_volume() < 0.0 {
        m.flip();
    }
    m
}

/// The certificate of a decimation without an octree.
fn plain_certificate(start: &Mesh, eps: f64, warnings: Vec<tp_field::Warning>) -> Certificate {
    Certificate {
        domain: start.bounds(),
        topology: start.report(),
        warnings,
        ..Certificate::empty(eps)
    }
}

/// Checks the output from outside the collapses: a closed oriented
/// manifold without self-intersections, with the reference's genus and
/// components. Any failure voids the certificate and says why.
fn guard(out: &Mesh, reference: &TopologyReport, c: &mut Certificate) {
    let r = out.report();
    if !r.is_closed_manifold() && r.triangles > 0 {
        c.problems
            .push("the simplified mesh is not a closed oriented manifold".into());
    }
    if r.components.len() != reference.components.len() || r.genus != reference.genus {
        c.problems.push(format!(
            "the simplified mesh has {} components of genus {:?}, the input {} of genus {:?}",
            r.components.len(),
            r.genus,
            reference.components.len(),
            reference.genus
        ));
    }
    if r.triangles > 0 {
        if let Ok(sdf) = MeshSdf::new(out) {
            if let Some(w) = sdf.warning() {
                c.problems.push(format!("the simplified mesh: {w}"));
            }
        }
    }
    c.certified = c.certified && c.problems.is_empty();
    c.topology = r;
}
