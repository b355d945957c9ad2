//! `tp boolean` and `tp csg`: Boolean boundary evaluation through the
//! certified octree (`tp_ops`), with the report of `tp extract`.

use std::process::ExitCode;

use anyhow::{Context as _, Result};
use clap::Args;
use tp_field::scene::Scene;
use tp_ops::{Op, Solid};

use crate::certify::{cancel_on_ctrl_c, certify, check_output, CertifyArgs};

#[derive(Args)]
pub struct BooleanArgs {
    /// First operand: a mesh file, `@NAME` for a built-in mesh, or a
    /// scene file (`.json`, `.toml`).
    a: String,
    /// Second operand, as the first.
    b: String,
    /// The operation: union, intersection or difference (A minus B).
    #[arg(long, value_name = "OP")]
    op: Op,
    #[command(flatten)]
    cert: CertifyArgs,
}

#[derive(Args)]
pub struct CsgArgs {
    /// A scene file (`.json` or `.toml`, see docs/scene-format.md): a CSG
    /// tree over meshes and primitives.
    scene: String,
    #[command(flatten)]
    cert: CertifyArgs,
}

pub fn run_boolean(args: &BooleanArgs) -> Result<ExitCode> {
    check_output(&args.cert.output, &[&args.a, &args.b], args.cert.force)?;
    // Signals are caught from here on: a TERM while reading exits 130 too.
    cancel_on_ctrl_c();
    let a = Solid::load(&args.a)?;
    let b = Solid::load(&args.b)?;
    let solid = args
        .op
        .combine(&a, &b)
        .with_context(|| format!("{} {:?} {}", a.label, args.op, b.label))?;
    certify(solid, &args.cert)
}

pub fn run_csg(args: &CsgArgs) -> Result<ExitCode> {
    check_output(&args.cert.output, &[&args.scene], args.cert.force)?;
    // Signals are caught from here on: a TERM while reading exits 130 too.
    cancel_on_ctrl_c();
    let scene = Scene::from_path(&args.scene)?;
    certify(Solid::from_scene(&scene, &args.scene)?, &args.cert)
}
