//! The `tp` command-line tool.
//!
//! Subcommands call into the library crates; no geometry happens here.

mod info;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Topology-preserving isosurface extraction.
#[derive(Parser)]
#[command(name = "tp", version, about, long_about = None)]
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
    /// Run the built-in default job on meshes the program generates: write
    /// each in every format, read it back and check its topology report
    /// against the closed-form answer.
    Demo {
        /// Keep the written files in this directory (default: a temporary
        /// directory, removed afterwards).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Info(args) => info::run(&args),
        Command::Demo { out } => info::demo(out),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("tp: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
