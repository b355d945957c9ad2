//! `tp extract`: the iso surface of a scene or a mesh's distance field.
//!
//! Today only the uniform-grid path (`--uniform N`) exists: plain Marching
//! Cubes, which certifies nothing. The certified adaptive octree is the next
//! issue; until then `tp extract` without `--uniform` says so.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{bail, Context as _, Result};
use clap::Args;
use tp_field::scene::Scene;
use tp_field::{io, shapes, DVec3, Field, MeshSdf};
use tp_mc::{extract_field, Grid, Interpolation, Settings};

#[derive(Args)]
pub struct ExtractArgs {
    /// A scene file (`.json`, `.toml`), a mesh file (its own signed
    /// distance), or `@NAME` for a built-in mesh.
    input: String,
    /// Output mesh (format by extension: obj, stl, ply, gltf, glb).
    #[arg(short, long)]
    output: PathBuf,
    /// Plain uniform-grid Marching Cubes with N samples along the longest
    /// axis of the padded bounds (no certificate), for comparison with the
    /// certified path.
    #[arg(long, value_name = "N")]
    uniform: Option<usize>,
    /// Padding around the solid's bounds, as a fraction of the longest
    /// extent.
    #[arg(long, default_value_t = 0.05)]
    pad: f64,
    /// Place vertices by linear interpolation only (default: refined on the
    /// field by bisection).
    #[arg(long)]
    linear: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Print one JSON object: grid, seconds, and `mesh` with the keys of
    /// `tp info --json`.
    #[arg(long)]
    json: bool,
}

fn is_scene(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("json") || e.eq_ignore_ascii_case("toml"))
}

fn field_of(input: &str) -> Result<Field> {
    if let Some(name) = input.strip_prefix('@') {
        let mesh =
            shapes::named(name).with_context(|| format!("unknown built-in mesh '@{name}'"))?;
        return Ok(Arc::new(MeshSdf::new(&mesh)?));
    }
    let path = Path::new(input);
    if is_scene(path) {
        return Ok(Scene::from_path(path)?.build()?);
    }
    let mesh = io::read_mesh(path)?;
    let sdf = MeshSdf::new(&mesh).with_context(|| input.to_string())?;
    if let Some(w) = sdf.warning() {
        eprintln!("tp: warning: {input}: {w}");
    }
    Ok(Arc::new(sdf))
}

pub fn run(args: &ExtractArgs) -> Result<ExitCode> {
    let Some(n) = args.uniform else {
        bail!(
            "certified extraction (the adaptive octree) is not implemented yet; \
             pass --uniform N for plain uniform-grid Marching Cubes, which certifies nothing"
        );
    };
    if !(2..=2048).contains(&n) {
        bail!("--uniform must be between 2 and 2048, got {n}");
    }
    if !(args.pad.is_finite() && args.pad >= 0.0) {
        bail!(
            "--pad must be a finite, non-negative fraction, got {}",
            args.pad
        );
    }
    let field = field_of(&args.input)?;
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

    let bar = indicatif::ProgressBar::new(1000);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} extracting [{bar:40}] {percent}% {eta}")
            .expect("valid template"),
    );
    let progress = |f: f32| bar.set_position((f * 1000.0) as u64);
    let settings = Settings {
        interpolation: if args.linear {
            Interpolation::Linear
        } else {
            Interpolation::REFINE
        },
        threads: args.threads,
        progress: Some(&progress),
        ..Settings::default()
    };
    let t0 = Instant::now();
    let mesh = extract_field(&*field, &grid, &settings)?;
    let seconds = t0.elapsed().as_secs_f64();
    bar.finish_and_clear();
    io::write_mesh(&args.output, &mesh)
        .with_context(|| format!("writing {}", args.output.display()))?;
    let report = mesh.report();
    if args.json {
        let out = serde_json::json!({
            "certified": false,
            "method": "uniform",
            "grid": dims,
            "spacing": h,
            "seconds": seconds,
            "mesh": crate::info::to_json(&args.output.display().to_string(), &report),
        });
        println!("{out}");
    } else {
        eprintln!(
            "tp: uniform {}x{}x{} grid (spacing {h:.6}), {:.3} s; not certified",
            dims[0], dims[1], dims[2], seconds
        );
        print!(
            "{}",
            crate::info::table(&args.output.display().to_string(), &report, 12)
        );
    }
    Ok(ExitCode::SUCCESS)
}
