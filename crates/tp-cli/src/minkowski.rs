//! `tp minkowski`: the Minkowski sum or difference of a solid and a tool,
//! through the certified octree, with the report of `tp extract`.

use std::path::Path;
use std::process::ExitCode;

use anyhow::{bail, Result};
use clap::Args;
use tp_field::scene::Scene;
use tp_ops::{MinkowskiOp, Solid, Tool};

use crate::certify::{
    cancel_on_ctrl_c, certify, certify_with, check_output, print_warnings, CertifyArgs,
};

#[derive(Args)]
pub struct MinkowskiArgs {
    /// The solid A: a mesh file, `@NAME` for a built-in mesh, or a scene
    /// file (`.json`, `.toml`).
    a: String,
    /// The tool B: a ball, given as a scene whose tree is one `sphere`
    /// node (placed by `transform` nodes: the ball is centred where the
    /// node is), or a polytope, given as a mesh file or `@NAME`: a convex
    /// one, or one that is not convex as its convex parts, the components
    /// of the mesh (they may overlap; B is their union; then A must be a
    /// closed mesh). A scene as A plus a ball goes through a certified
    /// mesh of it.
    b: String,
    /// `sum` (A + B, the points a + b) or `difference` (A - B, the points x
    /// with x + B inside A: the erosion).
    #[arg(long, value_name = "OP", default_value = "sum")]
    op: MinkowskiOp,
    /// Use -B (B mirrored through the origin): A + (-B) is the
    /// configuration-space obstacle of A for B.
    #[arg(long)]
    negate_b: bool,
    #[command(flatten)]
    cert: CertifyArgs,
}

pub fn run(args: &MinkowskiArgs) -> Result<ExitCode> {
    check_output(&args.cert.output, &[&args.a, &args.b], args.cert.force)?;
    // Signals are caught from here on: a TERM while reading exits 130 too.
    cancel_on_ctrl_c();
    let tool = load_tool(&args.b)?;
    let tool = if args.negate_b { tool.negated() } else { tool };
    let solid = match tool {
        Tool::Convex(_) | Tool::Parts(_) => {
            if is_scene(&args.a) {
                bail!(
                    "{}: a polytope tool needs a closed mesh as the solid, not a scene",
                    args.a
                );
            }
            let mesh = tp_ops::load_mesh(&args.a, None)?;
            tp_ops::minkowski_mesh(&mesh, &args.a, &tool, args.op)?
        }
        _ => {
            let solid = Solid::load(&args.a)?;
            if !solid.field.surface().is_some_and(|s| s.is_distance()) {
                // A scene (a primitive, a CSG tree) has no exact distance:
                // through a certified mesh of it.
                print_warnings(&solid.warnings);
                print_warnings(&[tp_field::Warning::ThroughMesh.about(solid.label.clone())]);
                return certify_with(&args.a, &args.cert, |config| {
                    tp_ops::minkowski_through_mesh(&solid, &tool, args.op, config)
                });
            }
            tp_ops::minkowski(&solid, &tool, args.op)?
        }
    };
    certify(solid, &args.cert)
}

/// A scene file by its extension.
fn is_scene(path: &str) -> bool {
    Path::new(path)
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("json") || e.eq_ignore_ascii_case("toml"))
}

/// The tool a path names: a scene file that is one placed sphere, or a
/// mesh (a file or `@NAME`) that is convex or whose components are.
fn load_tool(path: &str) -> Result<Tool> {
    if !is_scene(path) {
        let mesh = tp_ops::load_mesh(path, None)?;
        return Tool::of_mesh(&mesh).map_err(|e| anyhow::anyhow!("{path}: {e}"));
    }
    let scene = Scene::from_path(path)?;
    // Built once to check every parameter (a negative radius, a zero axis).
    Solid::from_scene(&scene, path)?;
    match Tool::of_scene(&scene) {
        Some(tool) => Ok(tool),
        None => bail!(
            "{path}: a scene as the tool B must be a ball (a scene whose tree is one sphere node, \
             placed by transform nodes); give a convex polytope as a mesh"
        ),
    }
}
