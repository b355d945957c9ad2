//! `tp remesh`: triangles of a target edge length, well shaped, creases
//! kept, with the certificate of `tp simplify` (ADR 0014).

use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Result};
use clap::Args;
use tp_ops::RemeshOptions;

use crate::certify::{check_output, options_of, CertifyArgs};
use crate::simplify::{outcome, write_and_report, Edited};

#[derive(Args)]
pub struct RemeshArgs {
    /// The mesh: a file or `@NAME` for a built-in mesh (one that bounds no
    /// solid is made watertight first, as `tp simplify` does).
    input: String,
    /// The target edge length (default: the input's mean edge length).
    #[arg(long, value_name = "L")]
    edge_length: Option<f64>,
    /// Rounds of split, collapse, flip and smooth.
    #[arg(long, value_name = "N", default_value_t = 5)]
    iterations: usize,
    /// After the rounds, triangles with a corner sharper than this
    /// (degrees) are mended where an edit keeps the certificate; 0 turns
    /// it off.
    #[arg(long, value_name = "DEG", default_value_t = 30.0)]
    min_angle: f64,
    /// Edge lengths follow the curvature: short where the surface bends
    /// (chords about a quarter of the tolerance off it), up to four times
    /// the edge length where it is flat.
    #[arg(long)]
    adaptive: bool,
    #[command(flatten)]
    cert: CertifyArgs,
}

/// The default crease angle of remeshing, in degrees: edges whose
/// triangles turn by more are creases, their vertices kept.
const REMESH_FEATURE_ANGLE: f64 = 45.0;

pub fn run(args: &RemeshArgs) -> Result<ExitCode> {
    let a = &args.cert;
    check_output(&a.output, &[&args.input], a.force)?;
    if !(0.0..60.0).contains(&args.min_angle) {
        bail!(
            "--min-angle must be at least 0 and under 60 degrees, got {}",
            args.min_angle
        );
    }
    if let Some(l) = args.edge_length {
        if !(l.is_finite() && l > 0.0) {
            bail!("--edge-length must be a finite positive length, got {l}");
        }
    }
    // Signals are caught from here on: a TERM while reading exits 130 too.
    let (config, bar, cancel) = options_of(a, "remeshing")?;
    let mesh = tp_ops::load_mesh(&args.input, None)?;
    let options = RemeshOptions {
        edge_length: args.edge_length,
        feature_angle: a.feature_angle.unwrap_or(REMESH_FEATURE_ANGLE),
        iterations: args.iterations,
        min_angle: args.min_angle,
        adaptive: args.adaptive,
    };
    let t0 = Instant::now();
    let out = tp_ops::remesh(&mesh, &args.input, &options, &config);
    bar.finish();
    let out = match outcome(out, &config.exec, &args.input)? {
        Ok(out) => out,
        Err(code) => return Ok(code),
    };
    let edited = Edited {
        mesh: &out.mesh,
        certificate: &out.certificate,
        input: &out.input,
        repaired: out.repaired,
        quality: &out.quality,
        target_reached: true,
        edge_length: Some(out.edge_length),
    };
    write_and_report(
        a,
        &args.input,
        &edited,
        t0.elapsed().as_secs_f64(),
        &config,
        &cancel,
    )
}
