//! Offsets and Minkowski sums of primitives, certified through a
//! certified mesh of them, against closed forms: a box plus a ball is the
//! box rounded by the ball's radius, a torus grown by `d` is the torus of
//! minor radius `r + d`. Every output vertex lies within the certificate's
//! bound of the closed-form surface, the volume within the bound times the
//! area, and the genus is the closed form's.

use tp_ops::tp_field::scene::Scene;
use tp_ops::tp_field::{shapes, DVec3, Warning};
use tp_ops::tp_octree::Extraction;
use tp_ops::{minkowski_through_mesh, offset_through_mesh, MinkowskiOp, Options, Solid, Tool};

fn primitive(json: &str) -> Solid {
    Solid::from_scene(&Scene::from_json_str(json, None).unwrap(), "primitive").unwrap()
}

/// The closed form's signed distance at every output vertex is within the
/// bound, and the output's volume within the bound times its area of
/// `volume`; the certificate says it went through a mesh.
fn matches(out: &Extraction, distance: impl Fn(DVec3) -> f64, volume: f64, genus: u32) {
    let c = &out.certificate;
    assert!(c.certified, "{:?}", c.problems);
    // As a direct extraction's: at most an eps cell's diagonal.
    assert!(
        c.hausdorff_bound <= 3f64.sqrt() * c.eps,
        "{} against eps {}",
        c.hausdorff_bound,
        c.eps
    );
    let far = out
        .mesh
        .positions()
        .iter()
        .map(|&p| distance(p).abs())
        .fold(0.0, f64::max);
    assert!(
        far <= c.hausdorff_bound,
        "a vertex {far} off, bound {}",
        c.hausdorff_bound
    );
    let r = out.mesh.report();
    assert_eq!(r.components.len(), 1);
    assert_eq!(r.genus, Some(genus));
    let v = out.mesh.signed_volume();
    assert!(
        (v - volume).abs() <= c.hausdorff_bound * r.area,
        "volume {v} against {volume}"
    );
    assert!(c
        .warnings
        .iter()
        .any(|w| matches!(w, Warning::About { warning, .. } if **warning == Warning::ThroughMesh)));
}

#[test]
fn a_box_plus_a_ball_is_the_rounded_box() {
    let (radius, half) = (0.3, DVec3::new(0.5, 0.35, 0.2));
    let block = primitive(r#"{"box": {"size": [1.0, 0.7, 0.4]}}"#);
    let ball = Tool::Ball {
        centre: DVec3::ZERO,
        radius,
    };
    let out = minkowski_through_mesh(
        &block,
        &ball,
        MinkowskiOp::Sum,
        &Options::relative(1.0 / 32.0),
    )
    .unwrap();
    let outside_box = |p: DVec3| (p.abs() - half).max(DVec3::ZERO).length();
    let (s, pi) = (2.0 * half, std::f64::consts::PI);
    let volume = s.x * s.y * s.z
        + 2.0 * (s.x * s.y + s.y * s.z + s.z * s.x) * radius
        + pi * radius * radius * (s.x + s.y + s.z)
        + 4.0 / 3.0 * pi * radius.powi(3);
    matches(&out, |p| outside_box(p) - radius, volume, 0);
    // A polytope tool is refused, not left to refine.
    let cube = Tool::convex(&shapes::cuboid(DVec3::ONE)).unwrap();
    assert!(minkowski_through_mesh(
        &block,
        &cube,
        MinkowskiOp::Sum,
        &Options::relative(1.0 / 32.0)
    )
    .is_err());
}

#[test]
fn a_torus_grown_through_its_mesh_is_the_thicker_torus() {
    let torus = primitive(r#"{"torus": {"major": 1.0, "minor": 0.25}}"#);
    let out = offset_through_mesh(&torus, 0.1, &Options::relative(1.0 / 16.0)).unwrap();
    let minor = 0.35;
    let distance = |p: DVec3| (DVec3::new(p.x, p.y, 0.0).length() - 1.0).hypot(p.z) - minor;
    let volume = 2.0 * std::f64::consts::PI.powi(2) * minor * minor;
    matches(&out, distance, volume, 1);
}
