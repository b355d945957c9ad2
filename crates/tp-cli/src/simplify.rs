//! `tp simplify`: fewer triangles with a certificate: the input's genus
//! and components, a closed embedded manifold, and a two-sided Hausdorff
//! distance to the input within the bound (ADR 0014).

use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context as _, Result};
use clap::Args;
use serde::Serialize;
use tp_field::exec::{Cancel, Exec};
use tp_field::tp_mesh::{Quality, Sig, TopologyReport};
use tp_octree::Certificate;
use tp_ops::{Options, SimplifyError, Target};

use crate::certify::{
    check_output, options_of, print_warnings, stopped, write_unless_cancelled, CertifyArgs,
    EXIT_UNCERTIFIED,
};
use crate::report::{print_json, table, CertificateJson, MeshJson};

#[derive(Args)]
pub struct SimplifyArgs {
    /// The mesh: a file or `@NAME` for a built-in mesh. One that is not a
    /// closed oriented embedded manifold is first made watertight (the
    /// solid its winding number bounds) through the certified octree.
    input: String,
    /// Stop at this many triangles (or fewer), with the smallest bound
    /// found on the way; `--eps`/`--eps-rel` cap the bound.
    #[arg(long, value_name = "N", conflicts_with = "ratio")]
    triangles: Option<usize>,
    /// Stop at this fraction of the input's triangles (as `--triangles`).
    #[arg(long, value_name = "F")]
    ratio: Option<f64>,
    #[command(flatten)]
    cert: CertifyArgs,
}

/// The JSON of `tp simplify` and `tp remesh`: the keys of `tp extract`
/// and the input's.
#[derive(Serialize)]
struct EditJson<'a> {
    #[serde(flatten)]
    certificate: CertificateJson<'a>,
    /// The input's report (keys of `tp info --json`).
    input: MeshJson<'a>,
    input_triangles: usize,
    triangles: usize,
    target_reached: bool,
    repaired: bool,
    /// Angles (min, max, shares under 20 and 10 degrees) and valences.
    quality: &'a Quality,
    #[serde(skip_serializing_if = "Option::is_none")]
    edge_length: Option<f64>,
}

/// What an edit (`simplify`, `remesh`) gives back to be written and told.
pub struct Edited<'a> {
    pub mesh: &'a tp_field::Mesh,
    pub certificate: &'a Certificate,
    pub input: &'a TopologyReport,
    pub repaired: bool,
    pub quality: &'a Quality,
    pub target_reached: bool,
    pub edge_length: Option<f64>,
}

/// The result of an edit, or how the command ends without one: the exit
/// of a cancelled run, an error naming the input.
pub fn outcome<T>(
    out: Result<T, SimplifyError>,
    exec: &Exec,
    label: &str,
) -> Result<Result<T, ExitCode>> {
    match out {
        Err(e) if e.is_cancelled() => stopped(exec, label).map(Err),
        Err(SimplifyError::Empty) => bail!("{label}: no triangle of non-zero area"),
        other => Ok(Ok(other.with_context(|| label.to_string())?)),
    }
}

pub fn run(args: &SimplifyArgs) -> Result<ExitCode> {
    let a = &args.cert;
    check_output(&a.output, &[&args.input], a.force)?;
    let target = match (args.triangles, args.ratio) {
        (Some(n), _) => Target::Triangles(n),
        (None, Some(f)) if (0.0..=1.0).contains(&f) => Target::Ratio(f),
        (None, Some(f)) => bail!("--ratio must be a fraction between 0 and 1, got {f}"),
        (None, None) => Target::Tolerance,
    };
    // Signals are caught from here on: a TERM while reading exits 130 too.
    let (config, bar, cancel) = options_of(a, "simplifying")?;
    let mesh = tp_ops::load_mesh(&args.input, None)?;
    let t0 = Instant::now();
    let out = tp_ops::simplify(&mesh, &args.input, target, &config);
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
        target_reached: out.target_reached,
        edge_length: None,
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

/// Writes an edit's mesh atomically (unless cancelled) and tells what it
/// is: JSON or a summary and the table; the exit code by the certificate.
pub fn write_and_report(
    a: &CertifyArgs,
    label: &str,
    out: &Edited<'_>,
    seconds: f64,
    config: &Options,
    cancel: &Cancel,
) -> Result<ExitCode> {
    if !write_unless_cancelled(&a.output, out.mesh, cancel)? {
        return stopped(&config.exec, label);
    }
    let c = out.certificate;
    let name = a.output.display().to_string();
    if a.json {
        print_json(&EditJson {
            certificate: CertificateJson::new(c, seconds, &name),
            input: MeshJson::new(label, out.input),
            input_triangles: out.input.triangles,
            triangles: out.mesh.triangle_count(),
            target_reached: out.target_reached,
            repaired: out.repaired,
            quality: out.quality,
            edge_length: out.edge_length,
        })?;
    } else {
        print_warnings(&c.warnings);
        let how = if out.repaired {
            " (made watertight through the certified octree first)"
        } else {
            ""
        };
        eprintln!(
            "tp: {} -> {} triangles{how}, {seconds:.3} s",
            out.input.triangles,
            out.mesh.triangle_count()
        );
        if c.certified {
            eprintln!(
                "tp: CERTIFIED: genus and components as the input, Hausdorff distance to it <= {}",
                Sig(c.hausdorff_bound)
            );
        } else {
            eprintln!("tp: NOT CERTIFIED:");
            for p in &c.problems {
                eprintln!("tp:   {p}");
            }
        }
        let q = out.quality;
        eprintln!(
            "tp: angles {:.1} to {:.1} degrees, {:.1}% under 20, {:.1}% under 10",
            q.min_angle,
            q.max_angle,
            100.0 * q.under_20,
            100.0 * q.under_10
        );
        if !out.target_reached {
            eprintln!(
                "tp: the triangle target was not reached within the tolerance {} without \
                 changing the topology: this is the smallest certified mesh found",
                Sig(c.eps)
            );
        }
        print!("{}", table(&name, &c.topology, 12));
    }
    Ok(if c.certified {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_UNCERTIFIED)
    })
}
