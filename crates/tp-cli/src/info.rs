//! `tp info` and `tp demo`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context as _, Result};
use clap::Args;
use serde_json::{json, Value};
use tp_field::io::{self, Format};
use tp_field::{shapes, Mesh, TopologyReport};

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

/// A mesh from a file or a built-in `@name`.
fn load(input: &str, format: Option<Format>) -> Result<Mesh> {
    if let Some(name) = input.strip_prefix('@') {
        return shapes::named(name).with_context(|| {
            format!(
                "unknown built-in mesh '@{name}'; known: {}",
                shapes::NAMES
                    .iter()
                    .map(|n| format!("@{n}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        });
    }
    let mesh = match format {
        Some(f) => io::read_mesh_as(input, f)?,
        None => io::read_mesh(input)?,
    };
    Ok(mesh)
}

pub fn run(args: &InfoArgs) -> Result<ExitCode> {
    if args.inputs.iter().any(|i| i == "@list") {
        for n in shapes::NAMES {
            println!("@{n}");
        }
        return Ok(ExitCode::SUCCESS);
    }
    let format = match &args.format {
        Some(f) => Some(
            f.parse::<Format>()
                .map_err(|e| anyhow::anyhow!("--format: {e}"))?,
        ),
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
                    println!("{}", to_json(input, &report));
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

/// The report as one JSON object; `genus` and `volume` are null unless every
/// component is closed.
pub fn to_json(input: &str, r: &TopologyReport) -> Value {
    let closed_volume = |closed: bool, v: f64| if closed { json!(v) } else { Value::Null };
    let components: Vec<Value> = r
        .components
        .iter()
        .map(|c| {
            json!({
                "first_triangle": c.first_triangle.0,
                "triangles": c.triangles,
                "vertices": c.vertices,
                "edges": c.edges,
                "boundary_edges": c.boundary_edges,
                "nonmanifold_edges": c.nonmanifold_edges,
                "nonmanifold_vertices": c.nonmanifold_vertices,
                "euler": c.euler,
                "genus": c.genus,
                "closed": c.closed,
                "manifold": c.manifold,
                "oriented": c.oriented,
                "volume": closed_volume(c.closed, c.volume),
                "area": c.area,
                "bbox_min": c.bounds.min.to_array(),
                "bbox_max": c.bounds.max.to_array(),
            })
        })
        .collect();
    let bounds = |v: [f64; 3]| {
        if r.bounds.is_empty() {
            Value::Null
        } else {
            json!(v)
        }
    };
    json!({
        "file": input,
        "vertices": r.vertices,
        "triangles": r.triangles,
        "edges": r.edges,
        "components": r.components.len(),
        "euler": r.euler,
        "genus": r.genus,
        "closed": r.closed,
        "manifold": r.manifold,
        "oriented": r.oriented,
        "volume": closed_volume(r.closed, r.volume),
        "signed_volume": r.volume,
        "area": r.area,
        "boundary_edges": r.boundary_edges,
        "nonmanifold_edges": r.nonmanifold_edges,
        "nonmanifold_vertices": r.nonmanifold_vertices,
        "misoriented_edges": r.misoriented_edges,
        "degenerate_triangles": r.degenerate_triangles,
        "duplicate_vertices": r.duplicate_vertices,
        "unreferenced_vertices": r.unreferenced_vertices,
        "bbox_min": bounds(r.bounds.min.to_array()),
        "bbox_max": bounds(r.bounds.max.to_array()),
        "component_reports": components,
    })
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

/// The report as a readable table.
pub fn table(input: &str, r: &TopologyReport, max_components: usize) -> String {
    let mut s = String::new();
    let genus = r.genus.map_or_else(|| "-".to_string(), |g| g.to_string());
    let _ = writeln!(s, "{input}");
    let row = |s: &mut String, k: &str, v: String| {
        let _ = writeln!(s, "  {k:<22}{v}");
    };
    row(
        &mut s,
        "vertices",
        format!(
            "{} (unreferenced {}, duplicate {})",
            r.vertices, r.unreferenced_vertices, r.duplicate_vertices
        ),
    );
    row(
        &mut s,
        "triangles",
        format!("{} (degenerate {})", r.triangles, r.degenerate_triangles),
    );
    row(
        &mut s,
        "edges",
        format!(
            "{} (boundary {}, non-manifold {}, misoriented {})",
            r.edges, r.boundary_edges, r.nonmanifold_edges, r.misoriented_edges
        ),
    );
    row(
        &mut s,
        "non-manifold vertices",
        r.nonmanifold_vertices.to_string(),
    );
    row(&mut s, "components", r.components.len().to_string());
    row(&mut s, "euler characteristic", r.euler.to_string());
    row(&mut s, "genus", genus);
    row(&mut s, "closed", yes(r.closed).into());
    row(&mut s, "manifold", yes(r.manifold).into());
    row(&mut s, "oriented", yes(r.oriented).into());
    row(
        &mut s,
        "volume",
        if r.closed {
            format!("{:.6e}", r.volume)
        } else {
            format!("- (open; signed sum {:.6e})", r.volume)
        },
    );
    row(&mut s, "area", format!("{:.6e}", r.area));
    if !r.bounds.is_empty() {
        let (a, b) = (r.bounds.min, r.bounds.max);
        row(
            &mut s,
            "bounds",
            format!(
                "[{:.6}, {:.6}, {:.6}] .. [{:.6}, {:.6}, {:.6}]",
                a.x, a.y, a.z, b.x, b.y, b.z
            ),
        );
    }
    if r.components.len() > 1 {
        let _ = writeln!(
            s,
            "  {:>9} {:>10} {:>9} {:>7} {:>6} {:>7} {:>9} {:>14}",
            "component", "triangles", "vertices", "euler", "genus", "closed", "manifold", "volume"
        );
        for (i, c) in r.components.iter().enumerate().take(max_components) {
            let g = c.genus.map_or_else(|| "-".to_string(), |g| g.to_string());
            let v = if c.closed {
                format!("{:.6e}", c.volume)
            } else {
                "-".into()
            };
            let _ = writeln!(
                s,
                "  {i:>9} {:>10} {:>9} {:>7} {g:>6} {:>7} {:>9} {v:>14}",
                c.triangles,
                c.vertices,
                c.euler,
                yes(c.closed),
                yes(c.manifold)
            );
        }
        if r.components.len() > max_components {
            let _ = writeln!(
                s,
                "  ... {} more components (--max-components N)",
                r.components.len() - max_components
            );
        }
    }
    s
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
