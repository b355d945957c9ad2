//! `tp mc`: Marching Cubes on a sampled grid read from a `.npy` file.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context as _, Result};
use clap::{Args, ValueEnum};
use tp_field::{DVec3, Mesh};
use tp_mc::npy::{self, Data};
use tp_mc::{extract_grid, FaceDecision, FaceRule, Grid, Settings};

use crate::report::{print_json, table, MeshJson};

/// How the array's axes map to x, y, z.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Axes {
    /// Shape `(nz, ny, nx)`: the last axis is x (x fastest in memory), as
    /// `tp sdf` writes.
    Zyx,
    /// Shape `(nx, ny, nz)`: the first axis is x, as numpy's
    /// `meshgrid(..., indexing="ij")` and scikit-image use.
    Xyz,
}

/// Face rule choices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Rule {
    /// Asymptotic decider on the bilinear face interpolant.
    Asymptotic,
    /// Always join the positive corners of an ambiguous face.
    JoinPositive,
    /// Always join the negative corners of an ambiguous face.
    JoinNegative,
}

#[derive(Args)]
pub struct McArgs {
    /// A 3-D float32 or float64 `.npy` array, negative inside. Its sidecar
    /// `GRID.npy.json` (or `GRID.json`), if present, supplies `origin`,
    /// `spacing` and `level`; options given here override it.
    #[arg(value_name = "GRID")]
    input: PathBuf,
    /// Output mesh (format by extension: obj, stl, ply, gltf, glb).
    #[arg(short, long, value_name = "OUT")]
    output: PathBuf,
    /// Iso level: samples below it are inside (default 0).
    #[arg(long, allow_negative_numbers = true, value_name = "L")]
    level: Option<f64>,
    /// Sample spacing: one value for all axes, or three (x y z). Default 1.
    #[arg(long, num_args = 1..=3, value_name = "S")]
    spacing: Option<Vec<f64>>,
    /// Position of the first sample (default 0 0 0).
    #[arg(long, num_args = 3, allow_negative_numbers = true, value_names = ["X", "Y", "Z"])]
    origin: Option<Vec<f64>>,
    /// Array axis order (default: the sidecar's `axes`, else zyx).
    #[arg(long, value_enum)]
    axes: Option<Axes>,
    /// How ambiguous faces are resolved.
    #[arg(long, value_enum, default_value_t = Rule::Asymptotic)]
    face_rule: Rule,
    #[command(flatten)]
    memory: crate::budget::MemoryArgs,
    /// Worker threads (default: all cores). The output does not depend on
    /// it.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Write the output even when it is the input grid (refused otherwise).
    #[arg(long)]
    force: bool,
    /// Close a surface that reaches the grid's edge against the grid's
    /// boundary (one layer outside the level around the grid), so the mesh
    /// is watertight; without it such a mesh is open, with a warning.
    #[arg(long)]
    close: bool,
    /// No progress on stderr.
    #[arg(long, short)]
    quiet: bool,
    /// Print the output's topology report as JSON instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &McArgs) -> Result<ExitCode> {
    let input = &args.input;
    crate::certify::check_output(&args.output, &[&input.to_string_lossy()], args.force)?;
    let array = npy::read_npy(input).with_context(|| format!("reading {}", input.display()))?;
    let shape = array
        .grid_dims()
        .with_context(|| format!("reading {}", input.display()))?;
    let meta = npy::read_sidecar(input)?.unwrap_or_default();

    let level = args.level.or(meta.level).unwrap_or(0.0);
    let spacing = match args.spacing.as_deref() {
        Some([s]) => DVec3::splat(*s),
        Some([x, y, z]) => DVec3::new(*x, *y, *z),
        Some(_) => bail!("--spacing takes one value or three"),
        None => meta.spacing.unwrap_or(DVec3::ONE),
    };
    let origin = match args.origin.as_deref() {
        Some([x, y, z]) => DVec3::new(*x, *y, *z),
        Some(_) => bail!("--origin takes three values"),
        None => meta.origin.unwrap_or(DVec3::ZERO),
    };
    // In memory the last array axis is fastest; it is the lattice's first
    // axis. With `--axes xyz` that axis is world z.
    let axes = args.axes.unwrap_or(match meta.axes {
        Some(npy::AxisOrder::Xyz) => Axes::Xyz,
        _ => Axes::Zyx,
    });
    let swap = axes == Axes::Xyz;
    let flip = |v: DVec3| if swap { DVec3::new(v.z, v.y, v.x) } else { v };
    // With --close, one layer outside every face of the grid, so a surface
    // that reaches the grid's edge is closed against it.
    let (shape, lattice_origin, data) = if args.close {
        let (lo, hi) = data_range(&array.data);
        // Above the level by more than any sample's distance from it.
        let fill = level + 1.0 + (hi - level).abs().max((lo - level).abs());
        let data = match &array.data {
            Data::F32(v) => Data::F32(padded(v, shape, fill as f32)),
            Data::F64(v) => Data::F64(padded(v, shape, fill)),
        };
        (shape.map(|n| n + 2), flip(origin) - flip(spacing), data)
    } else {
        (shape, flip(origin), array.data)
    };
    let grid = Grid::new(shape, lattice_origin, flip(spacing));
    let bar = crate::progress::Progress::new("marching cubes", args.quiet);
    let cancel = crate::certify::cancel_on_ctrl_c();
    let settings = Settings {
        level,
        face_rule: match args.face_rule {
            Rule::Asymptotic => FaceRule::Asymptotic,
            Rule::JoinPositive => FaceRule::Fixed(FaceDecision::JoinPositive),
            Rule::JoinNegative => FaceRule::Fixed(FaceDecision::JoinNegative),
        },
        exec: crate::certify::exec_with_bar(args.threads, &bar, &args.memory)?
            .with_cancel(cancel.clone()),
        ..Settings::default()
    };

    let start = Instant::now();
    let mesh = match &data {
        Data::F32(v) => extract_grid(v, &grid, &settings),
        Data::F64(v) => extract_grid(v, &grid, &settings),
    };
    let label = input.display().to_string();
    if matches!(mesh, Err(tp_mc::McError::Cancelled)) {
        bar.finish();
        return crate::certify::stopped(&settings.exec, &label);
    }
    let mesh = mesh.with_context(|| format!("extracting the surface of {}", input.display()))?;
    let elapsed = start.elapsed();
    bar.finish();
    if mesh.is_empty() {
        let (lo, hi) = data_range(&data);
        bail!(
            "no surface at level {level}: samples range over [{lo}, {hi}], never crossing the level inside the grid"
        );
    }
    let mesh = if swap { mirror(mesh)? } else { mesh };
    if !crate::certify::write_unless_cancelled(&args.output, &mesh, &cancel)? {
        return crate::certify::stopped(&settings.exec, &label);
    }

    let report = mesh.report();
    let name = args.output.display().to_string();
    if report.boundary_edges > 0 && !args.close {
        eprintln!(
            "tp: warning: {}: the surface reaches the grid's edge, so the mesh is open ({} \
             boundary edges); --close closes it against the grid's boundary",
            input.display(),
            report.boundary_edges
        );
    }
    if args.json {
        print_json(&MeshJson::new(&name, &report))?;
    } else {
        println!(
            "tp mc: {} [{} x {} x {}] at level {level}: {} triangles in {:.3} s",
            input.display(),
            shape[0],
            shape[1],
            shape[2],
            mesh.triangle_count(),
            elapsed.as_secs_f64()
        );
        print!("{}", table(&name, &report, 12));
    }
    Ok(ExitCode::SUCCESS)
}

/// The smallest and largest sample.
fn data_range(data: &Data) -> (f64, f64) {
    match data {
        Data::F32(v) => min_max(v.iter().map(|&x| f64::from(x))),
        Data::F64(v) => min_max(v.iter().copied()),
    }
}

/// The samples of a lattice of `dims` (first axis fastest) inside one more
/// layer of `fill` on every side.
fn padded<T: Copy>(v: &[T], dims: [usize; 3], fill: T) -> Vec<T> {
    let [nx, ny, nz] = dims;
    let (px, py) = (nx + 2, ny + 2);
    let mut out = vec![fill; px * py * (nz + 2)];
    for k in 0..nz {
        for j in 0..ny {
            let src = (k * ny + j) * nx;
            let dst = ((k + 1) * py + j + 1) * px + 1;
            out[dst..dst + nx].copy_from_slice(&v[src..src + nx]);
        }
    }
    out
}

fn min_max(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    })
}

/// Swaps x and z (a reflection), reversing triangles to stay outward.
fn mirror(mesh: Mesh) -> Result<Mesh> {
    let (p, t) = mesh.into_parts();
    let p = p.into_iter().map(|v| DVec3::new(v.z, v.y, v.x)).collect();
    let t = t.into_iter().map(|[a, b, c]| [a, c, b]).collect();
    Ok(Mesh::new(p, t)?)
}
