//! The `tp` command-line tool.
//!
//! Subcommands call into the library crates; no geometry happens here.

mod boolean;
mod budget;
mod certify;
mod demo;
mod extract;
mod info;
mod mc;
mod minkowski;
mod offset;
mod progress;
mod remesh;
mod report;
mod sdf;
mod simplify;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// What the exit code says, for every subcommand.
const EXIT_CODES: &str =
    "Exit codes: 0 done (for extract, boolean, csg, offset, minkowski, simplify and remesh: certified); \
3 mesh written but not certified; 1 error (bad input, I/O); 2 usage; \
130 cancelled by Ctrl-C or SIGTERM (nothing written, no temporary file left).";

/// Topology-preserving isosurface extraction.
#[derive(Parser)]
#[command(name = "tp", version, about, long_about = None, after_help = EXIT_CODES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the topology report of meshes: components, Euler
    /// characteristic, genus, boundary and non-manifold edges, volume, area.
    ///
    /// Each INPUT is a mesh file (OBJ, STL, PLY, glTF, GLB; format by
    /// extension) or `@NAME` for a built-in mesh (`@list` lists them).
    Info(info::InfoArgs),
    /// Marching Cubes on a sampled grid: read a 3-D float32/float64 `.npy`
    /// array (negative inside), extract the watertight iso surface, write
    /// it and print its topology report.
    Mc(mc::McArgs),
    /// Sample the signed distance of a mesh on a regular grid (cubic
    /// voxels, N samples along the longest padded axis) and write it as a
    /// NumPy `.npy` array with a JSON sidecar holding origin and spacing.
    Sdf(sdf::SdfArgs),
    /// Extract the surface of a scene or of a mesh's signed distance with
    /// the certified adaptive octree (or plain uniform-grid Marching Cubes
    /// with `--uniform N`, for comparison). Exit code 0 when certified, 3
    /// when the mesh was written but is not certified.
    Extract(extract::ExtractArgs),
    /// Boolean boundary evaluation of two solids (meshes, built-in meshes
    /// or scenes) by the certified octree: the mesh of `A op B` and the
    /// report of `tp extract` (same JSON, same exit codes).
    Boolean(boolean::BooleanArgs),
    /// Boundary evaluation of a CSG scene (meshes and primitives, see
    /// docs/scene-format.md) by the certified octree, with the report of
    /// `tp extract`.
    Csg(boolean::CsgArgs),
    /// A solid grown or shrunk by a signed distance (its Minkowski sum with
    /// a ball, or the erosion by one), by the certified octree, with the
    /// report of `tp extract` (same JSON, same exit codes). Certified for
    /// meshes.
    Offset(offset::OffsetArgs),
    /// The Minkowski sum (or, with `--op difference`, the erosion) of a
    /// solid and a tool (a ball: a scene of one sphere node; or a polytope:
    /// a convex mesh, or convex parts as the components of one mesh), by
    /// the certified octree, with the report of `tp extract` (same JSON,
    /// same exit codes). Certified for meshes.
    Minkowski(minkowski::MinkowskiArgs),
    /// Fewer triangles with a certificate: the input's genus and
    /// components, a closed embedded manifold, and a two-sided Hausdorff
    /// distance to the input within the stated bound (`--eps`/`--eps-rel`,
    /// or a target `--triangles N`/`--ratio F` reached with the smallest
    /// bound found). A mesh that bounds no solid is made watertight first.
    Simplify(simplify::SimplifyArgs),
    /// Triangles of a target edge length, well shaped, creases kept, with
    /// the certificate of `simplify` (the input's genus and components, an
    /// embedded closed manifold, the two-sided Hausdorff bound) and the
    /// triangle quality (angles, valences).
    Remesh(remesh::RemeshArgs),
    /// The certified pipeline on a built-in scene (a mesh plate minus
    /// algebraic holes, with a thin wall, next to a ball across a small
    /// gap), printed next to uniform-grid Marching Cubes of the same
    /// resolution. Writes the meshes to DIR (default `./tp-demo`). Exit 0
    /// when the certified result has the scene's known topology.
    Demo {
        /// Directory for the output meshes.
        #[arg(short, long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// Self-test on meshes the program generates: write each in every
    /// format, read it back and check its topology report against the
    /// closed-form answer.
    Selftest {
        /// Keep the written files in this directory (default: a temporary
        /// directory, removed afterwards).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// A file that outgrows the process's size limit (`ulimit -f`) makes the
/// write fail instead of killing the process (SIGXFSZ), so the temporary
/// file is removed and the old output kept, as for a full disk.
fn ignore_file_size_signal() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to SIG_IGN installs no
    // handler code and is allowed at any time.
    #[allow(unsafe_code)]
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}

fn main() -> ExitCode {
    ignore_file_size_signal();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Info(args) => info::run(&args),
        Command::Mc(args) => mc::run(&args),
        Command::Sdf(args) => sdf::run(&args),
        Command::Extract(args) => extract::run(&args),
        Command::Boolean(args) => boolean::run_boolean(&args),
        Command::Csg(args) => boolean::run_csg(&args),
        Command::Offset(args) => offset::run(&args),
        Command::Minkowski(args) => minkowski::run(&args),
        Command::Simplify(args) => simplify::run(&args),
        Command::Remesh(args) => remesh::run(&args),
        Command::Demo { out } => demo::run(out),
        Command::Selftest { out } => info::demo(out),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("tp: error: {}", error_text(&e));
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes joined by ": ", each cause left out when the
/// text so far already ends with it (errors that print their source).
fn error_text(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let c = cause.to_string();
        if text.is_empty() {
            text = c;
        } else if !text.ends_with(&c) {
            text.push_str(": ");
            text.push_str(&c);
        }
    }
    text
}
