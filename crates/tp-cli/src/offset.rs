//! `tp offset`: a solid grown or shrunk by a distance (`A + ball(D)`,
//! `A - ball(-D)`), through the certified octree, with the report of
//! `tp extract`.

use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use tp_ops::Solid;

use crate::certify::{cancel_on_ctrl_c, certify, check_output, CertifyArgs};

#[derive(Args)]
pub struct OffsetArgs {
    /// The solid: a mesh file, `@NAME` for a built-in mesh, or a scene file
    /// (`.json`, `.toml`).
    input: String,
    /// The signed offset distance: positive grows the solid (its Minkowski
    /// sum with a ball of that radius), negative shrinks it. Certified for
    /// meshes, whose distance is exact.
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
    certify(tp_ops::offset(&solid, args.distance)?, &args.cert)
}
