//! `tp sdf`: a mesh's signed distance sampled on a grid, written as `.npy`.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;
use tp_field::exec::Exec;

use anyhow::{bail, Context as _, Result};
use clap::{Args, ValueEnum};
use serde_json::json;
use tp_field::{DVec3, MeshSdf, SdfOptions, SignMethod, SignMode};
use tp_mc::npy::{self, Samples};

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Sign {
    /// Pseudonormals for closed manifolds, winding number otherwise.
    Auto,
    /// Angle-weighted pseudonormals.
    Pseudonormal,
    /// Generalized winding number.
    Winding,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Dtype {
    /// 32-bit floats.
    F32,
    /// 64-bit floats.
    F64,
}

#[derive(Args)]
pub struct SdfArgs {
    /// The mesh (OBJ, STL, PLY, glTF, GLB), or `@NAME` for a built-in one.
    mesh: PathBuf,
    /// Samples along the longest axis of the padded bounding box.
    #[arg(long, default_value_t = 128)]
    res: usize,
    /// Padding on every side, as a fraction of the longest extent.
    #[arg(long, default_value_t = 0.05)]
    pad: f64,
    /// Output `.npy` file (the sidecar `<file>.json` holds origin, spacing
    /// and axis order). Written through a temporary file renamed over it.
    #[arg(short, long)]
    output: PathBuf,
    /// Array axis order: `zyx` writes shape `(nz, ny, nx)` with x fastest;
    /// `xyz` writes `(nx, ny, nz)`, as numpy's `indexing="ij"` and
    /// scikit-image index. The sidecar records it; `tp mc` reads it back.
    #[arg(long, value_enum, default_value_t = crate::mc::Axes::Zyx)]
    axes: crate::mc::Axes,
    /// How the sign is decided.
    #[arg(long, value_enum, default_value_t = Sign::Auto)]
    sign: Sign,
    /// Sample type written.
    #[arg(long, value_enum, default_value_t = Dtype::F32)]
    dtype: Dtype,
    #[command(flatten)]
    memory: crate::budget::MemoryArgs,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Write the output even when it is the input mesh (refused otherwise).
    #[arg(long)]
    force: bool,
    /// No progress on stderr.
    #[arg(long, short)]
    quiet: bool,
    /// Print a JSON summary (grid, timings, sign method) on stdout.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &SdfArgs) -> Result<ExitCode> {
    crate::certify::check_destination(&args.output, &[&args.mesh.to_string_lossy()], args.force)?;
    if args.res < 2 || args.res > 4096 {
        bail!("--res must be between 2 and 4096, got {}", args.res);
    }
    if !(args.pad.is_finite() && args.pad >= 0.0) {
        bail!(
            "--pad must be a finite, non-negative fraction, got {}",
            args.pad
        );
    }
    let mesh = tp_ops::load_mesh(&args.mesh.to_string_lossy(), None)?;
    let t0 = Instant::now();
    let sign = match args.sign {
        Sign::Auto => SignMode::Auto,
        Sign::Pseudonormal => SignMode::Pseudonormal,
        Sign::Winding => SignMode::WindingNumber,
    };
    let sdf = MeshSdf::with_options(
        &mesh,
        &SdfOptions {
            sign,
            ..Default::default()
        },
    )
    .with_context(|| format!("{}", args.mesh.display()))?;
    let build = t0.elapsed().as_secs_f64();
    if let Some(w) = sdf.warning() {
        eprintln!("tp: warning: {}: {w}", args.mesh.display());
    }

    // Cubic voxels: res samples along the longest padded axis.
    let b = mesh.bounds();
    let ext = b.size().max_element();
    if ext.is_nan() || ext <= 0.0 {
        bail!(
            "{}: the mesh is flat or a point; no grid can be laid over it",
            args.mesh.display()
        );
    }
    let lo = b.min - DVec3::splat(args.pad * ext);
    let hi = b.max + DVec3::splat(args.pad * ext);
    let h = (hi - lo).max_element() / (args.res - 1) as f64;
    // Coordinates near f64's limit make the extent, the padding or the
    // spacing overflow: no grid of finite samples exists.
    if !(ext.is_finite() && lo.is_finite() && hi.is_finite() && h.is_finite() && h > 0.0) {
        bail!(
            "{}: the mesh's extent ({:e} .. {:e}) overflows when padded and sampled; scale it down",
            args.mesh.display(),
            b.min.min_element(),
            b.max.max_element()
        );
    }
    let dims = [0, 1, 2].map(|a| (((hi[a] - lo[a]) / h).ceil() as usize + 1).min(args.res));
    let total = dims.iter().product::<usize>();

    let bar = crate::progress::Progress::new("sampling", args.quiet);
    let sink = bar.clone();
    let cancel = crate::certify::cancel_on_ctrl_c();
    let exec = Exec::with_optional_threads(args.threads)
        .context("cannot start worker threads")?
        .with_cancel(cancel.clone())
        .with_progress(move |f| sink.set(f));
    let exec = args.memory.apply(exec);
    // The f64 samples, their transpose for xyz and the f32 copy written.
    let per_sample =
        8 + if matches!(args.axes, crate::mc::Axes::Xyz) {
            8
        } else {
            0
        } + if matches!(args.dtype, Dtype::F32) {
            4
        } else {
            0
        };
    let grid_name = format!(
        "{}: a {}x{}x{} grid",
        args.mesh.display(),
        dims[0],
        dims[1],
        dims[2]
    );
    crate::budget::check(&exec, &grid_name, per_sample * total as u64)?;
    let t1 = Instant::now();
    let values = sdf.sample_grid(lo, h, dims, &exec);
    bar.finish();
    let label = args.mesh.display().to_string();
    let Some(values) = values else {
        return crate::certify::stopped(&exec, &label);
    };
    let sample = t1.elapsed().as_secs_f64();

    // x fastest as sampled; for xyz the array is transposed (z fastest).
    let (shape, values) = match args.axes {
        crate::mc::Axes::Zyx => ([dims[2], dims[1], dims[0]], values),
        crate::mc::Axes::Xyz => {
            let mut t = vec![0.0; values.len()];
            for k in 0..dims[2] {
                for j in 0..dims[1] {
                    for i in 0..dims[0] {
                        t[(i * dims[1] + j) * dims[2] + k] =
                            values[(k * dims[1] + j) * dims[0] + i];
                    }
                }
            }
            ([dims[0], dims[1], dims[2]], t)
        }
    };
    // Both files staged, then renamed: a failure or a signal leaves the
    // old pair (or none) in place, never half of a new one.
    let staged = crate::certify::Staged::new(&args.output)?;
    let written = match args.dtype {
        Dtype::F64 => npy::write_npy(staged.path(), &shape, Samples::F64(&values)),
        Dtype::F32 => {
            let v32: Vec<f32> = values.iter().map(|&v| v as f32).collect();
            npy::write_npy(staged.path(), &shape, Samples::F32(&v32))
        }
    };
    written.with_context(|| format!("writing {}", args.output.display()))?;
    let side = crate::certify::Staged::new(&npy::sidecar_path_for(&args.output))?;
    let order = match args.axes {
        crate::mc::Axes::Zyx => npy::AxisOrder::Zyx,
        crate::mc::Axes::Xyz => npy::AxisOrder::Xyz,
    };
    std::fs::write(side.path(), npy::sidecar_text(lo, DVec3::splat(h), order))
        .with_context(|| format!("writing the sidecar of {}", args.output.display()))?;
    if cancel.is_cancelled() {
        return crate::certify::stopped(&exec, &label);
    }
    staged.commit()?;
    side.commit()?;

    let method = match sdf.sign_method() {
        SignMethod::Pseudonormal => "pseudonormal",
        SignMethod::WindingNumber => "winding_number",
    };
    if args.json {
        println!(
            "{}",
            json!({
                "mesh": args.mesh,
                "output": args.output,
                "dims": dims,
                "shape": shape,
                "axes": order.name(),
                "origin": lo.to_array(),
                "spacing": h,
                "queries": total,
                "sign": method,
                "warning": sdf.warning().map(ToString::to_string),
                "build_seconds": build,
                "sample_seconds": sample,
                "queries_per_second": total as f64 / sample,
                "threads": exec.threads(),
            })
        );
    } else {
        eprintln!(
            "{}: {}x{}x{} samples, spacing {}, sign by {method}, {:.3} s ({:.0} queries/s)",
            args.output.display(),
            dims[0],
            dims[1],
            dims[2],
            tp_field::tp_mesh::Sig(h),
            sample,
            total as f64 / sample
        );
    }
    Ok(ExitCode::SUCCESS)
}
