//! `tp extract`: the iso surface of a scene or a mesh's distance field.
//!
//! The default path is the certified adaptive octree (`tp_octree::extract`);
//! `--uniform N` runs plain uniform-grid Marching Cubes, which certifies
//! nothing, for comparison.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{bail, Context as _, Result};
use clap::Args;
use serde_json::{json, Value};
use tp_field::scene::Scene;
use tp_field::{io, shapes, DVec3, Field, MeshSdf};
use tp_mc::{extract_field, Grid, Interpolation, Settings};
use tp_octree::{Certificate, Eps};

/// The options of every certified extraction (`extract`, `boolean`,
/// `csg`).
#[derive(Args)]
pub struct CertifyArgs {
    /// Output mesh (format by extension: obj, stl, ply, gltf, glb).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Hausdorff tolerance in world units: every surface cell is at most
    /// this large.
    #[arg(long, value_name = "E", conflicts_with = "eps_rel")]
    pub eps: Option<f64>,
    /// Hausdorff tolerance as a fraction of the diagonal of the solid's
    /// bounds, a number or a fraction such as `1/512` (default 1/64 when
    /// neither is given).
    #[arg(long, value_name = "R", value_parser = parse_fraction)]
    pub eps_rel: Option<f64>,
    /// Deepest subdivision level (default: the eps level plus 10, at most
    /// 18); cells still failing there are reported as uncertified.
    #[arg(long, value_name = "D")]
    pub max_depth: Option<u32>,
    /// Stop with an error instead of creating more cells than this.
    #[arg(long, value_name = "N", default_value_t = 40_000_000)]
    pub max_cells: usize,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print one JSON object: `certified`, `uncertified_cells`,
    /// `hausdorff_bound`, `leaf_cells`, `max_depth_reached`, `seconds`, the
    /// certificate's details, `warnings`, and `mesh` with the keys of
    /// `tp info --json`.
    #[arg(long)]
    pub json: bool,
}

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

fn is_scene(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("json") || e.eq_ignore_ascii_case("toml"))
}

/// The field of an input (a built-in mesh, a scene, a mesh file) and the
/// warnings about it (mesh operands that are not closed manifolds).
pub fn field_of(input: &str) -> Result<(Field, Vec<String>)> {
    let sdf_of = |mesh: &tp_field::Mesh| -> Result<(Field, Vec<String>)> {
        let sdf = MeshSdf::new(mesh).with_context(|| input.to_string())?;
        let warnings = sdf
            .warning()
            .map(|w| format!("{input}: {w}"))
            .into_iter()
            .collect();
        Ok((Arc::new(sdf), warnings))
    };
    if let Some(name) = input.strip_prefix('@') {
        let mesh =
            shapes::named(name).with_context(|| format!("unknown built-in mesh '@{name}'"))?;
        return sdf_of(&mesh);
    }
    let path = Path::new(input);
    if is_scene(path) {
        return Ok(Scene::from_path(path)?.build_with_warnings()?);
    }
    sdf_of(&io::read_mesh(path)?)
}

/// Exit code when the mesh was written but is not certified.
pub const EXIT_UNCERTIFIED: u8 = 3;

pub fn run(args: &ExtractArgs) -> Result<ExitCode> {
    match args.uniform {
        Some(n) => run_uniform(args, n),
        None => run_certified(args),
    }
}

/// A number (`0.002`) or a fraction of two numbers (`1/512`).
fn parse_fraction(s: &str) -> std::result::Result<f64, String> {
    let num = |t: &str| {
        t.trim()
            .parse::<f64>()
            .map_err(|e| format!("`{t}` is not a number ({e})"))
    };
    match s.split_once('/') {
        Some((a, b)) => Ok(num(a)? / num(b)?),
        None => num(s),
    }
}

fn eps_of(eps: Option<f64>, eps_rel: Option<f64>) -> Result<Eps> {
    Ok(match (eps, eps_rel) {
        (Some(e), _) => {
            if !(e.is_finite() && e > 0.0) {
                bail!("--eps must be a finite positive length, got {e}");
            }
            Eps::Absolute(e)
        }
        (None, Some(r)) => {
            if !(r.is_finite() && r > 0.0 && r <= 1.0) {
                bail!("--eps-rel must be a fraction in (0, 1], got {r}");
            }
            Eps::Relative(r)
        }
        (None, None) => Eps::Relative(1.0 / 64.0),
    })
}

/// Writes `mesh` to a temporary file beside `path` and renames it, so a
/// failure never leaves a half-written output.
pub fn write_atomically(path: &Path, mesh: &tp_field::Mesh) -> Result<()> {
    let name = path
        .file_name()
        .with_context(|| format!("{}: not a file path", path.display()))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp{}", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    // Keep the extension last so the writer picks the right format.
    let tmp = match path.extension() {
        Some(ext) => {
            let mut t = tmp.into_os_string();
            t.push(".");
            t.push(ext);
            PathBuf::from(t)
        }
        None => tmp,
    };
    let result = io::write_mesh(&tmp, mesh)
        .with_context(|| format!("writing {}", path.display()))
        .and_then(|()| {
            std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))
        });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// The certificate as JSON (without `seconds` and `mesh`).
pub fn certificate_json(c: &Certificate) -> Value {
    let cells: Vec<Value> = c
        .uncertified
        .iter()
        .take(1000)
        .map(|u| {
            json!({
                "min": u.bounds.min.to_array(),
                "max": u.bounds.max.to_array(),
                "level": u.level,
                "criterion": u.criterion.name(),
            })
        })
        .collect();
    let by: serde_json::Map<String, Value> = tp_octree::Criterion::ALL
        .iter()
        .map(|&k| (k.name().to_string(), json!(c.uncertified_by(k))))
        .collect();
    json!({
        "certified": c.certified,
        "uncertified_cells": c.uncertified.len(),
        "uncertified_by_criterion": by,
        "uncertified": cells,
        "hausdorff_bound": c.hausdorff_bound,
        "eps": c.eps,
        "leaf_cells": c.leaves.total(),
        "leaves": {
            "empty": c.leaves.empty,
            "no_surface": c.leaves.no_surface,
            "surface": c.leaves.surface,
            "uncertified": c.leaves.uncertified,
        },
        "depth_histogram": c.depth_histogram,
        "max_depth": c.max_depth,
        "max_depth_reached": c.max_depth_reached,
        "domain": { "min": c.domain.min.to_array(), "max": c.domain.max.to_array() },
        "samples": c.samples,
        "patch_failures": c.patch_failures,
        "problems": c.problems,
        "warnings": c.warnings,
    })
}

/// A flag set by Ctrl-C (SIGINT/SIGTERM) for the library's cancellation,
/// so the extraction stops between cells and nothing half-written is left.
/// If the handler cannot be installed the flag simply never fires.
fn cancel_on_ctrl_c() -> &'static std::sync::atomic::AtomicBool {
    static FLAG: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
    static INSTALL: std::sync::Once = std::sync::Once::new();
    INSTALL.call_once(|| {
        let _ = ctrlc::set_handler(|| FLAG.store(true, std::sync::atomic::Ordering::Relaxed));
    });
    &FLAG
}

fn progress_bar(what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(1000);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{spinner}} {what} [{{bar:40}}] {{percent}}% {{elapsed}}"
        ))
        .expect("valid template"),
    );
    bar
}

fn run_certified(args: &ExtractArgs) -> Result<ExitCode> {
    let (field, warnings) = field_of(&args.input)?;
    certify(&*field, warnings, &args.input, &args.cert)
}

/// Runs the certified extraction of `field` (named `label` in errors) with
/// the command-line options, writes the mesh atomically, prints the
/// certificate (JSON or a summary) and returns the exit code: 0 certified,
/// [`EXIT_UNCERTIFIED`] written but not certified.
pub fn certify(
    field: &dyn tp_field::ScalarField,
    warnings: Vec<String>,
    label: &str,
    args: &CertifyArgs,
) -> Result<ExitCode> {
    let eps = eps_of(args.eps, args.eps_rel)?;
    for w in &warnings {
        eprintln!("tp: warning: {w}");
    }
    let bar = progress_bar("extracting");
    let progress = |f: f32| bar.set_position((f * 1000.0) as u64);
    let cancel = cancel_on_ctrl_c();
    let config = tp_ops::BooleanConfig {
        eps,
        max_depth: args.max_depth,
        max_cells: args.max_cells,
        threads: args.threads,
        progress: Some(&progress),
        cancel: Some(cancel),
    };
    let t0 = Instant::now();
    let out = tp_ops::evaluate_field(field, warnings, &config);
    bar.finish_and_clear();
    if let Err(tp_ops::BooleanError::Octree(tp_octree::OctreeError::Cancelled)) = out {
        bail!("cancelled (Ctrl-C); nothing was written");
    }
    let out = out.with_context(|| label.to_string())?;
    let seconds = t0.elapsed().as_secs_f64();
    write_atomically(&args.output, &out.mesh)?;
    let c = &out.certificate;
    let name = args.output.display().to_string();
    if args.json {
        let mut v = certificate_json(c);
        v["seconds"] = json!(seconds);
        v["mesh"] = crate::info::to_json(&name, &c.topology);
        println!("{v}");
    } else {
        print_certificate(c, seconds);
        print!("{}", crate::info::table(&name, &c.topology, 12));
    }
    Ok(if c.certified {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_UNCERTIFIED)
    })
}

/// The human-readable certificate summary on stderr.
pub fn print_certificate(c: &Certificate, seconds: f64) {
    let l = &c.leaves;
    eprintln!(
        "tp: {} leaves ({} surface, {} empty, {} without surface, {} uncertified), \
         depth {} of {}, {:.3} s",
        l.total(),
        l.surface,
        l.empty,
        l.no_surface,
        l.uncertified,
        c.max_depth_reached,
        c.max_depth,
        seconds
    );
    if c.certified {
        eprintln!(
            "tp: CERTIFIED: genus and components as the exact surface, Hausdorff distance <= {:.6}",
            c.hausdorff_bound
        );
    } else {
        eprintln!("tp: NOT CERTIFIED:");
        for p in &c.problems {
            eprintln!("tp:   {p}");
        }
        for u in c.uncertified.iter().take(5) {
            eprintln!(
                "tp:   cell [{:.6}, {:.6}, {:.6}]..[{:.6}, {:.6}, {:.6}] fails {}",
                u.bounds.min.x,
                u.bounds.min.y,
                u.bounds.min.z,
                u.bounds.max.x,
                u.bounds.max.y,
                u.bounds.max.z,
                u.criterion.name()
            );
        }
        if c.uncertified.len() > 5 {
            eprintln!("tp:   ... ({} more; see --json)", c.uncertified.len() - 5);
        }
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
    let (field, warnings) = field_of(&args.input)?;
    for w in &warnings {
        eprintln!("tp: warning: {w}");
    }
    let Some(bounds) = field.bounds().filter(|b| !b.is_empty()) else {
        bail!(
            "{}: the solid is unbounded or empty; intersect it with a box",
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

    let bar = progress_bar("extracting");
    let progress = |f: f32| bar.set_position((f * 1000.0) as u64);
    let settings = Settings {
        interpolation: if args.linear {
            Interpolation::Linear
        } else {
            Interpolation::REFINE
        },
        threads: args.cert.threads,
        progress: Some(&progress),
        ..Settings::default()
    };
    let t0 = Instant::now();
    let mesh = extract_field(&*field, &grid, &settings)?;
    let seconds = t0.elapsed().as_secs_f64();
    bar.finish_and_clear();
    write_atomically(&args.cert.output, &mesh)?;
    let report = mesh.report();
    if args.cert.json {
        let out = json!({
            "certified": false,
            "method": "uniform",
            "grid": dims,
            "spacing": h,
            "seconds": seconds,
            "mesh": crate::info::to_json(&args.cert.output.display().to_string(), &report),
        });
        println!("{out}");
    } else {
        eprintln!(
            "tp: uniform {}x{}x{} grid (spacing {h:.6}), {:.3} s; not certified",
            dims[0], dims[1], dims[2], seconds
        );
        print!(
            "{}",
            crate::info::table(&args.cert.output.display().to_string(), &report, 12)
        );
    }
    Ok(ExitCode::SUCCESS)
}
