//! Minkowski sums and differences with a ball (issue 19), judged by closed
//! forms: where a ball away from the origin moves the result, the volume
//! of a grown cube, a hollow box eroded by more than its wall (nothing
//! left), and the ball a scene of placed spheres is.

use tp_ops::tp_field::scene::Scene;
use tp_ops::tp_field::{shapes, DVec3, ScalarField as _};
use tp_ops::{certify, minkowski, MinkowskiOp, OffsetError, Options, Solid, Tool};

fn cube() -> Solid {
    Solid::from_mesh(&shapes::cuboid(DVec3::ONE), "cube").unwrap()
}

/// The unit cube plus a ball of radius 0.15 centred at `c` is the cube
/// grown by 0.15 and moved by `c`: bounding box `c +- 0.65`, volume
/// `1 + 6 r + 3 pi r^2 + 4/3 pi r^3`. Minus the ball it is the cube shrunk
/// by 0.15 and moved by `-c`: box `-c +- 0.35`, volume `0.7^3`. With -B
/// the moves turn round.
#[test]
fn a_ball_off_the_origin_moves_the_result() {
    use std::f64::consts::PI;
    let r = 0.15;
    let c = DVec3::new(2.0, -1.0, 0.5);
    let ball = Tool::Ball {
        centre: c,
        radius: r,
    };
    for (op, tool, moved, half, volume) in [
        (
            MinkowskiOp::Sum,
            ball.clone(),
            c,
            0.5 + r,
            1.0 + 6.0 * r + 3.0 * PI * r * r + 4.0 / 3.0 * PI * r.powi(3),
        ),
        (
            MinkowskiOp::Difference,
            ball.clone(),
            -c,
            0.5 - r,
            (1.0 - 2.0 * r).powi(3),
        ),
        (
            MinkowskiOp::Sum,
            ball.negated(),
            -c,
            0.5 + r,
            1.0 + 6.0 * r + 3.0 * PI * r * r + 4.0 / 3.0 * PI * r.powi(3),
        ),
    ] {
        let out = certify(
            minkowski(&cube(), &tool, op).unwrap(),
            &Options::relative(1.0 / 96.0),
        )
        .unwrap();
        let cert = &out.certificate;
        assert!(cert.certified, "{op:?}: {:?}", cert.problems);
        let t = &cert.topology;
        assert_eq!((t.components.len(), t.genus), (1, Some(0)));
        let h = cert.hausdorff_bound;
        let b = out.mesh.bounds();
        for (got, want) in [(b.min, moved - half), (b.max, moved + half)] {
            assert!(
                (got - want).abs().max_element() <= h,
                "{op:?}: {got} vs {want}"
            );
        }
        assert!(
            (t.volume - volume).abs() <= h * t.area,
            "{op:?}: {} vs {volume}",
            t.volume
        );
    }
}

/// A hollow box (walls 0.2 thick: an outward 2-cube with an inward
/// 1.6-cube inside) minus a ball of radius r loses r from each side of
/// every wall: r = 0.05 leaves a hollow box (two shells, the outer one and
/// the cavity's). The deepest points are at the corners, on the diagonal
/// where the distance to the outer faces, 1 - s, equals the distance to
/// the cavity's corner, sqrt(3) (s - 0.8): s = (1 + 0.8 sqrt 3) / (1 +
/// sqrt 3), depth 1 - s = 0.1268. So r = 0.14 leaves nothing (certified
/// empty).
#[test]
fn a_hollow_box_eroded_past_its_wall_is_empty() {
    let mut hollow = shapes::cuboid(DVec3::splat(2.0));
    let mut cavity = shapes::cuboid(DVec3::splat(1.6));
    cavity.flip();
    hollow.append(&cavity).unwrap();
    let solid = Solid::from_mesh(&hollow, "hollow").unwrap();
    assert!(solid.warnings.is_empty(), "{:?}", solid.warnings);
    for (radius, shells) in [(0.05, 2), (0.14, 0)] {
        let ball = Tool::Ball {
            centre: DVec3::ZERO,
            radius,
        };
        let out = certify(
            minkowski(&solid, &ball, MinkowskiOp::Difference).unwrap(),
            &Options::relative(1.0 / 64.0),
        )
        .unwrap();
        let cert = &out.certificate;
        assert!(cert.certified, "r {radius}: {:?}", cert.problems);
        assert_eq!(cert.topology.components.len(), shells, "r {radius}");
        assert_eq!(out.mesh.is_empty(), shells == 0);
    }
}

/// A scene of one sphere under transforms is the ball where the node is:
/// the scales multiply the radius, each translation is taken through the
/// transforms around it. Other trees are no ball; bad balls are refused.
#[test]
fn scenes_of_one_sphere_are_balls() {
    let scene = Scene::from_json_str(
        r#"{"transform": {"translate": [1, 0, 0], "rotate": {"axis": [0, 0, 1], "degrees": 90}, "scale": 2,
            "node": {"transform": {"translate": [0.5, 0, 0], "node": {"sphere": {"radius": 0.25}}}}}}"#,
        None,
    )
    .unwrap();
    // Inner centre (0.5, 0, 0), turned a quarter about z to (0, 0.5, 0),
    // scaled by 2 to (0, 1, 0), moved to (1, 1, 0); radius 0.5.
    let Some(Tool::Ball { centre, radius }) = Tool::of_scene(&scene) else {
        panic!("not a ball");
    };
    assert!(
        (centre - DVec3::new(1.0, 1.0, 0.0)).length() < 1e-12,
        "{centre}"
    );
    assert!((radius - 0.5).abs() < 1e-15);
    // The same as the scene's own field: negative just inside, positive
    // just outside.
    let field = Solid::from_scene(&scene, "ball").unwrap().field;
    assert!(field.value(centre + DVec3::new(0.49, 0.0, 0.0)) < 0.0);
    assert!(field.value(centre + DVec3::new(0.0, 0.51, 0.0)) > 0.0);
    let not = Scene::from_json_str(r#"{"box": {"size": [1, 1, 1]}}"#, None).unwrap();
    assert_eq!(Tool::of_scene(&not), None);
    let bad = Tool::Ball {
        centre: DVec3::ZERO,
        radius: f64::NAN,
    };
    assert!(matches!(
        minkowski(&cube(), &bad, MinkowskiOp::Sum),
        Err(OffsetError::Ball { .. })
    ));
}
