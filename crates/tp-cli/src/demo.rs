//! `tp demo`: the certified pipeline on a built-in scene that shows what tp
//! is for, next to uniform-grid Marching Cubes of the same resolution.
//!
//! The scene: a mechanical part — a plate given as a triangle mesh, turned
//! against the grid axes, minus four algebraic cylinder holes (one tilted),
//! minus a pocket that leaves a wall 0.03 thick — and a ball 0.02 away from
//! the plate's face. Its exact topology is known by construction: two
//! components, the plate of genus 4 and the ball of genus 0. The wall and
//! the gap are thinner than the grid spacing, which is where a uniform grid
//! goes wrong and where the octree refines until the criteria hold.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context as _, Result};
use tp_field::{
    shapes, Cuboid, Cylinder, DAffine3, DQuat, DVec3, Difference, Field, MeshSdf, Similarity,
    Sphere, TopologyReport, Transformed, Union,
};
use tp_mc::{extract_field, Grid, Settings};

use crate::certify::{write_atomically, EXIT_UNCERTIFIED};

/// Genus of the plate and number of components, by construction.
pub const PLATE_GENUS: u32 = 4;
/// The plate and the ball.
pub const COMPONENTS: usize = 2;

fn placed(f: Field, rotation: DQuat, translation: DVec3) -> Result<Field> {
    let s = Similarity {
        rotation,
        translation,
        scale: 1.0,
    };
    Ok(Arc::new(Transformed::new(f, s)?))
}

/// The demo scene (see the module docs).
pub fn scene() -> Result<Field> {
    // The plate: 4 x 3 x 0.8, a mesh, turned 7 degrees about z.
    let turn = DQuat::from_rotation_z(7f64.to_radians());
    let plate = shapes::cuboid(DVec3::new(4.0, 3.0, 0.8))
        .transformed(&DAffine3::from_quat(turn))
        .context("plate")?;
    let plate: Field = Arc::new(MeshSdf::new(&plate)?);
    let mut cuts: Vec<Field> = Vec::new();
    // Four holes through it, the last one tilted.
    for (i, (x, y)) in [(-1.3, -0.8), (-0.2, -0.9), (0.9, -0.8), (-0.6, 0.6)]
        .into_iter()
        .enumerate()
    {
        let tilt = if i == 3 {
            DQuat::from_rotation_x(0.35)
        } else {
            DQuat::IDENTITY
        };
        let hole: Field = Arc::new(Cylinder {
            radius: 0.22,
            height: 3.0,
        });
        cuts.push(placed(hole, turn * tilt, turn * DVec3::new(x, y, 0.0))?);
    }
    // A pocket from the top, leaving a wall 0.03 thick at the plate's +x
    // side and a floor 0.3 thick.
    let pocket: Field = Arc::new(Cuboid {
        size: DVec3::new(1.0, 1.6, 0.8),
    });
    let wall = 0.03;
    let centre = DVec3::new(2.0 - wall - 0.5, 0.3, 0.4 - 0.5 + 0.3 + 0.1);
    cuts.push(placed(pocket, turn, turn * centre)?);
    let part: Field = Arc::new(Difference::new(plate, cuts)?);
    // A ball 0.02 below the plate's bottom face.
    let gap = 0.02;
    let r = 0.5;
    let ball: Field = Arc::new(Sphere { radius: r });
    let ball = placed(ball, DQuat::IDENTITY, DVec3::new(-0.5, 0.2, -0.4 - gap - r))?;
    Ok(Arc::new(Union::new(vec![part, ball])?))
}

fn describe(r: &TopologyReport) -> String {
    let genera: Vec<String> = r
        .components
        .iter()
        .map(|c| c.genus.map_or("?".into(), |g| g.to_string()))
        .collect();
    format!(
        "{} components (genus {}), {}",
        r.components.len(),
        genera.join(", "),
        if r.is_closed_manifold() {
            "closed manifold"
        } else {
            "NOT a closed manifold"
        }
    )
}

/// True when the report matches the scene's topology.
pub fn is_right(r: &TopologyReport) -> bool {
    let mut g: Vec<Option<u32>> = r.components.iter().map(|c| c.genus).collect();
    g.sort();
    r.is_closed_manifold() && g == [Some(0), Some(PLATE_GENUS)]
}

pub fn run(out: Option<PathBuf>) -> Result<ExitCode> {
    let dir = out.unwrap_or_else(|| PathBuf::from("tp-demo"));
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    run_in(&dir)
}

fn run_in(dir: &Path) -> Result<ExitCode> {
    println!("tp demo: a plate (a triangle mesh, turned 7 degrees) minus four cylinders");
    println!("(algebraic, one tilted) and a pocket leaving a wall 0.03 thick, next to a");
    println!(
        "ball 0.02 below it. Exact topology by construction: {COMPONENTS} components, genus {PLATE_GENUS} and 0.\n"
    );
    let field = scene()?;
    let eps_rel = 1.0 / 64.0;
    let t0 = Instant::now();
    let out = tp_ops::evaluate_field(&*field, Vec::new(), &tp_ops::Options::relative(eps_rel))?;
    let seconds = t0.elapsed().as_secs_f64();
    let c = &out.certificate;
    let path = dir.join("demo-certified.obj");
    write_atomically(&path, &out.mesh)?;
    println!(
        "certified octree (eps = 1/64 of the diagonal = {:.4}):",
        c.eps
    );
    println!(
        "  {:.2} s, {} leaves, {} samples, finest cell {:.5}",
        seconds,
        c.leaves.total(),
        c.samples,
        c.domain.size().max_element() / f64::from(1u32 << c.max_depth_reached)
    );
    println!("  result: {}", describe(&c.topology));
    if c.certified {
        println!(
            "  CERTIFIED: same genus and components as the exact surface, Hausdorff distance <= {}",
            tp_field::tp_mesh::Sig(c.hausdorff_bound)
        );
    } else {
        println!("  NOT CERTIFIED: {}", c.problems.join("; "));
    }
    println!("  written to {}\n", path.display());

    // Uniform grids: at the octree's eps, and with as many samples as the
    // octree evaluated.
    let domain = c.domain;
    let mut all_wrong = true;
    for (what, n) in [
        (
            "spacing eps",
            (domain.size().max_element() / c.eps).ceil() as usize + 1,
        ),
        (
            "same number of samples",
            (c.samples as f64).cbrt().ceil() as usize,
        ),
    ] {
        let n = n.clamp(2, 1024);
        let h = domain.size().max_element() / (n - 1) as f64;
        let grid = Grid::new([n; 3], domain.min, DVec3::splat(h));
        let t0 = Instant::now();
        let mesh = extract_field(&*field, &grid, &Settings::default())?;
        let seconds = t0.elapsed().as_secs_f64();
        let report = mesh.report();
        let right = is_right(&report);
        all_wrong &= !right;
        let path = dir.join(format!("demo-uniform-{n}.obj"));
        write_atomically(&path, &mesh)?;
        println!("uniform Marching Cubes, {n}^3 grid ({what}, spacing {h:.4}):");
        println!("  {:.2} s, {} samples", seconds, n * n * n);
        println!(
            "  result: {} -> {}",
            describe(&report),
            if right { "right" } else { "WRONG topology" }
        );
        println!("  written to {}\n", path.display());
    }
    let certified_right = c.certified && is_right(&c.topology);
    if certified_right && all_wrong {
        println!(
            "The certified mesh has the exact topology; the uniform grids do not, and say nothing."
        );
    } else if certified_right {
        println!("The certified mesh has the exact topology.");
    }
    Ok(if certified_right {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_UNCERTIFIED)
    })
}
