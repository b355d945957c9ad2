//! `tp boolean` and `tp csg`: Boolean boundary evaluation through the
//! certified octree (`tp_ops`), with the report of `tp extract`.

use std::process::ExitCode;

use anyhow::{Context as _, Result};
use clap::Args;
use tp_ops::Op;

use crate::extract::{certify, field_of, CertifyArgs};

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
    let (fa, mut warnings) = field_of(&args.a)?;
    let (fb, wb) = field_of(&args.b)?;
    warnings.extend(wb);
    let label = format!("{} {:?} {}", args.a, args.op, args.b);
    let field = args.op.apply(fa, fb).context(label.clone())?;
    certify(&*field, warnings, &label, &args.cert)
}

pub fn run_csg(args: &CsgArgs) -> Result<ExitCode> {
    let path = std::path::Path::new(&args.scene);
    let scene = tp_field::scene::Scene::from_path(path)?;
    let (field, warnings) = scene.build_with_warnings()?;
    certify(&*field, warnings, &args.scene, &args.cert)
}
