//! `tp offset`: a solid grown or shrunk by a distance (`A + ball(D)`,
//! `A - ball(-D)`), through the certified octree, with the report of
//! `tp extract`.

use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use tp_ops::Solid;

use crate::certify::{
    cancel_on_ctrl_c, certify, certify_with, check_output, print_warnings, CertifyArgs,
};

#[derive(Args)]
pub struct OffsetArgs {
    /// The solid: a mesh file, `@NAME` for a built-in mesh, or a scene file
    /// (`.json`, `.toml`).
    input: String,
    /// The signed offset distance: positive grows the solid (its Minkowski
    /// sum with a ball of that radius), negative shrinks it. A mesh's
    /// distance is exact; a scene is offset through a certified mesh of it.
    #[arg(long, value_name = "D", allow_hyphen_values = true)]
    distance: f64,
    #[command(flatten)]
    cert: CertifyArgs,
}

pub fn run(args: &OffsetArgs) -> Result<ExitCode> {
    check_output(&args.cert.output, &[&args.input], args.cert.force)?;
    // Signals are caught from here on: a TERM while reading exits 130 too.
    cancel_on_ctrl_c();
    let solid = Solid::load(&args.input)?;
    if solid.field.surface().is_some_and(|s| s.is_distance()) {
        return certify(tp_ops::offset(&solid, args.distance)?, &args.cert);
    }
    // Not a distance (a primitive, a CSG tree): through a mesh of it.
    print_warnings(&solid.warnings);
    print_warnings(&[tp_field::Warning::ThroughMesh.about(solid.label.clone())]);
    let label = format!("{} offset by {}", solid.label, args.distance);
    certify_with(&label, &args.cert, |config| {
        tp_ops::offset_through_mesh(&solid, args.distance, config)
    })
}
