//! `tp extract`: the iso surface of a scene or a mesh's distance field.
//!
//! The default path is the certified adaptive octree (`tp_octree::extract`);
//! `--uniform N` runs plain uniform-grid Marching Cubes, which certifies
//! nothing, for comparison.

use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Result};
use clap::Args;
use tp_field::DVec3;
use tp_mc::{extract_field, Grid, Interpolation, McError, Settings};
use tp_ops::Solid;

use crate::certify::{
    cancel_on_ctrl_c, certify, check_output, exec_with_bar, print_warnings, stopped,
    write_unless_cancelled, CertifyArgs,
};
use crate::report::{print_json, table, UniformJson};

#[derive(Args)]
pub struct ExtractArgs {
    /// A scene file (`.json`, `.toml`), a mesh file (its own signed
    /// distance), or `@NAME` for a built-in mesh.
    input: String,
    #[command(flatten)]
    cert: CertifyArgs,
    /// Plain uniform-grid Marching Cubes with N samples along the longest
    /// axis of the padded bounds (no certificate), for comparison with the
    /// certified path.
    #[arg(long, value_name = "N", conflicts_with_all = ["eps", "eps_rel", "max_depth"])]
    uniform: Option<usize>,
    /// Padding around the solid's bounds for `--uniform`, as a fraction of
    /// the longest extent.
    #[arg(long, default_value_t = 0.05)]
    pad: f64,
    /// With `--uniform`: place vertices by linear interpolation only
    /// (default: refined on the field by bisection).
    #[arg(long)]
    linear: bool,
}

pub fn run(args: &ExtractArgs) -> Result<ExitCode> {
    check_output(&args.cert.output, &[&args.input], args.cert.force)?;
    // Signals are caught from here on: a TERM while reading exits 130 too.
    cancel_on_ctrl_c();
    match args.uniform {
        Some(n) => run_uniform(args, n),
        None => certify(Solid::load(&args.input)?, &args.cert),
    }
}

fn run_uniform(args: &ExtractArgs, n: usize) -> Result<ExitCode> {
    if !(2..=2048).contains(&n) {
        bail!("--uniform must be between 2 and 2048, got {n}");
    }
    if !(args.pad.is_finite() && args.pad >= 0.0) {
        bail!(
            "--pad must be a finite, non-negative fraction, got {}",
            args.pad
        );
    }
    let Solid {
        field, warnings, ..
    } = Solid::load(&args.input)?;
    print_warnings(&warnings);
    let given = crate::certify::domain_of(args.cert.domain.as_deref())?;
    let Some(bounds) = given.or_else(|| field.bounds()).filter(|b| !b.is_empty()) else {
        bail!(
            "{}: the solid is unbounded or empty (its field gives no bounds); give a domain box \
             with --domain X0 Y0 Z0 X1 Y1 Z1, or intersect it with a box",
            args.input
        );
    };
    let ext = bounds.size().max_element();
    if !(ext > 0.0 && ext.is_finite()) {
        bail!("{}: the solid has no extent", args.input);
    }
    let lo = bounds.min - DVec3::splat(args.pad * ext);
    let hi = bounds.max + DVec3::splat(args.pad * ext);
    let h = (hi - lo).max_element() / (n - 1) as f64;
    let dims = [0, 1, 2].map(|a| (((hi[a] - lo[a]) / h).ceil() as usize + 1).clamp(2, n));
    let grid = Grid::new(dims, lo, DVec3::splat(h));

    let bar = crate::progress::Progress::new("extracting", args.cert.quiet);
    let cancel = cancel_on_ctrl_c();
    let settings = Settings {
        interpolation: if args.linear {
            Interpolation::Linear
        } else {
            Interpolation::REFINE
        },
        exec: exec_with_bar(args.cert.threads, &bar, &args.cert.memory)?
            .with_cancel(cancel.clone()),
        ..Settings::default()
    };
    let t0 = Instant::now();
    let mesh = extract_field(&*field, &grid, &settings);
    bar.finish();
    if matches!(mesh, Err(McError::Cancelled)) {
        return stopped(&settings.exec, &args.input);
    }
    let mesh = mesh?;
    let seconds = t0.elapsed().as_secs_f64();
    if !write_unless_cancelled(&args.cert.output, &mesh, &cancel)? {
        return stopped(&settings.exec, &args.input);
    }
    let report = mesh.report();
    let name = args.cert.output.display().to_string();
    if args.cert.json {
        print_json(&UniformJson::new(dims, h, seconds, &name, &report))?;
    } else {
        eprintln!(
            "tp: uniform {}x{}x{} grid (spacing {}), {:.3} s; not certified",
            dims[0],
            dims[1],
            dims[2],
            tp_field::tp_mesh::Sig(h),
            seconds
        );
        print!("{}", table(&name, &report, 12));
    }
    Ok(ExitCode::SUCCESS)
}
