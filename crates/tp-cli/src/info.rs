//! `tp info` and `tp demo`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{anyhow, bail, Context as _, Result};
use clap::Args;
use tp_field::io::{self, Format};
use tp_field::{shapes, Mesh};
use tp_ops::LoadError;

use crate::report::{print_json, table, yes, MeshJson};

#[derive(Args)]
pub struct InfoArgs {
    /// Mesh files, or `@NAME` for a built-in mesh.
    #[arg(required = true, value_name = "INPUT")]
    inputs: Vec<String>,
    /// Print one JSON object per input (one per line) instead of a table.
    #[arg(long)]
    json: bool,
    /// Read every file as this format instead of guessing from the
    /// extension (obj, stl, ply, gltf, glb).
    #[arg(long, value_name = "FORMAT")]
    format: Option<String>,
    /// Weld vertices closer than this distance before reporting (0 welds
    /// exactly coincident vertices only).
    #[arg(long, value_name = "TOL")]
    weld: Option<f64>,
    /// How many components to list in the table (all with --json).
    #[arg(long, default_value_t = 12, value_name = "N")]
    max_components: usize,
}

/// A mesh from a file or a built-in `@name`; an unknown name is answered
/// with the known ones.
fn load(input: &str, format: Option<Format>) -> Result<Mesh> {
    tp_ops::load_mesh(input, format).map_err(|e| match e {
        LoadError::UnknownMesh { .. } => {
            let known: Vec<String> = shapes::NAMES.iter().map(|n| format!("@{n}")).collect();
            anyhow!("{e}; known: {}", known.join(", "))
        }
        e => e.into(),
    })
}

pub fn run(args: &InfoArgs) -> Result<ExitCode> {
    if args.inputs.iter().any(|i| i == "@list") {
        for n in shapes::NAMES {
            println!("@{n}");
        }
        return Ok(ExitCode::SUCCESS);
    }
    let format = match &args.format {
        Some(f) => Some(f.parse::<Format>().context("--format")?),
        None => None,
    };
    if let Some(tol) = args.weld {
        if !(tol >= 0.0 && tol.is_finite()) {
            bail!("--weld must be a finite, non-negative distance, got {tol}");
        }
    }
    let mut failed = false;
    for input in &args.inputs {
        let result = load(input, format).and_then(|mesh| match args.weld {
            Some(tol) => Ok(mesh.weld(tol)?.mesh),
            None => Ok(mesh),
        });
        match result {
            Ok(mesh) => {
                let report = mesh.report();
                if args.json {
                    print_json(&MeshJson::new(input, &report))?;
                } else {
                    print!("{}", table(input, &report, args.max_components));
                }
            }
            Err(e) => {
                eprintln!("tp: error: {e:#}");
                failed = true;
            }
        }
    }
    Ok(if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

/// One built-in shape with its closed-form topology.
struct Case {
    name: &'static str,
    components: usize,
    euler: i64,
    genus: Option<u32>,
    closed: bool,
}

const CASES: &[Case] = &[
    Case {
        name: "sphere",
        components: 1,
        euler: 2,
        genus: Some(0),
        closed: true,
    },
    Case {
        name: "torus",
        components: 1,
        euler: 0,
        genus: Some(1),
        closed: true,
    },
    Case {
        name: "genus3",
        components: 1,
        euler: -4,
        genus: Some(3),
        closed: true,
    },
    Case {
        name: "two-cubes",
        components: 2,
        euler: 4,
        genus: Some(0),
        closed: true,
    },
    Case {
        name: "open-cylinder",
        components: 1,
        euler: 0,
        genus: None,
        closed: false,
    },
];

const FORMATS: &[&str] = &["obj", "stl", "ply", "glb"];

pub fn demo(out: Option<PathBuf>) -> Result<ExitCode> {
    let (dir, temporary) = match out {
        Some(d) => (d, false),
        None => (
            std::env::temp_dir().join(format!("tp-demo-{}", std::process::id())),
            true,
        ),
    };
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let result = demo_in(&dir);
    if temporary {
        let _ = std::fs::remove_dir_all(&dir);
    } else {
        println!("files kept in {}", dir.display());
    }
    result
}

fn demo_in(dir: &Path) -> Result<ExitCode> {
    println!("tp demo: built-in meshes written in every format, read back and checked against closed-form topology\n");
    println!(
        "{:<14} {:<6} {:>9} {:>10} {:>6} {:>6} {:>6} {:>7}  result",
        "mesh", "format", "vertices", "triangles", "comps", "euler", "genus", "closed"
    );
    let mut failures = 0;
    for case in CASES {
        let mesh = shapes::named(case.name).context("built-in mesh")?;
        for &ext in FORMATS {
            let path = dir.join(format!("{}.{ext}", case.name));
            io::write_mesh(&path, &mesh).with_context(|| format!("writing {}", path.display()))?;
            let back = io::read_mesh(&path)?;
            let r = back.report();
            let ok = r.components.len() == case.components
                && r.euler == case.euler
                && r.genus == case.genus
                && r.closed == case.closed
                && r.triangles == mesh.triangle_count();
            if !ok {
                failures += 1;
            }
            let genus = r.genus.map_or_else(|| "-".to_string(), |g| g.to_string());
            println!(
                "{:<14} {:<6} {:>9} {:>10} {:>6} {:>6} {:>6} {:>7}  {}",
                case.name,
                ext,
                r.vertices,
                r.triangles,
                r.components.len(),
                r.euler,
                genus,
                yes(r.closed),
                if ok { "ok" } else { "MISMATCH" }
            );
        }
    }
    println!();
    if failures == 0 {
        println!(
            "all {} checks agree with the closed-form topology",
            CASES.len() * FORMATS.len()
        );
        Ok(ExitCode::SUCCESS)
    } else {
        println!("{failures} check(s) disagree with the closed-form topology");
        Ok(ExitCode::FAILURE)
    }
}
