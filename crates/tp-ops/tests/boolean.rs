//! Booleans whose result topology is known by construction.

use std::sync::Arc;

use tp_ops::tp_field::{
    shapes, Cylinder, DQuat, DVec3, Field, Mesh, Similarity, Sphere, Torus, Transformed,
};
use tp_ops::{boolean, BooleanError, Op, Operand, Options};

fn placed(f: Field, rotation: DQuat, translation: DVec3) -> Field {
    let s = Similarity {
        rotation,
        translation,
        scale: 1.0,
    };
    Arc::new(Transformed::new(f, s).unwrap())
}

/// A coarse preset for the slow cases (quartic tori, winding numbers).
fn coarse(r: f64) -> Options {
    Options {
        eps: tp_ops::tp_octree::Eps::Relative(r),
        ..Options::fast()
    }
}

fn genera(out: &tp_ops::tp_octree::Extraction) -> Vec<Option<u32>> {
    let mut g: Vec<Option<u32>> = out
        .certificate
        .topology
        .components
        .iter()
        .map(|c| c.genus)
        .collect();
    g.sort();
    g
}

/// A cube given as a mesh minus k disjoint cylinders (primitives) through
/// it, tilted against the lattice: genus k.
#[test]
fn cube_mesh_minus_k_cylinders_has_genus_k() {
    let cube = shapes::cuboid(DVec3::splat(2.0));
    for k in 1..=4u32 {
        let holes: Vec<Field> = (0..k)
            .map(|i| {
                let x = -0.6 + 1.2 * f64::from(i) / f64::from(k.max(2) - 1);
                let tilt = DQuat::from_axis_angle(DVec3::new(1.0, 0.3, 0.0).normalize(), 0.15);
                placed(
                    Arc::new(Cylinder {
                        radius: 0.12,
                        height: 4.0,
                    }),
                    tilt,
                    DVec3::new(x, 0.05 * f64::from(i), 0.0),
                )
            })
            .collect();
        let holes: Field = Arc::new(tp_ops::tp_field::Union::new(holes).unwrap());
        let out = boolean(
            &Operand::Mesh(cube.clone()),
            &Operand::Field(holes),
            Op::Difference,
            &Options::fast(),
        )
        .unwrap();
        let c = &out.certificate;
        assert!(c.certified, "k = {k}: {:?}", c.problems);
        assert!(c.warnings.is_empty(), "{:?}", c.warnings);
        assert_eq!(c.topology.components.len(), 1, "k = {k}");
        assert_eq!(c.topology.genus, Some(k), "k = {k}");
    }
}

/// Two tori, apart and linked (interlocked without touching): two
/// components of genus 1 either way; overlapping in one place: one
/// component of genus 2.
#[test]
fn union_of_two_tori() {
    let torus = || -> Field {
        Arc::new(Torus {
            major: 1.0,
            minor: 0.25,
        })
    };
    let apart = placed(torus(), DQuat::IDENTITY, DVec3::new(2.7, 0.1, 0.05));
    let linked = placed(
        torus(),
        DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2),
        DVec3::new(1.0, 0.02, 0.01),
    );
    let overlapping = placed(torus(), DQuat::IDENTITY, DVec3::new(1.9, 0.1, 0.05));
    let first = Operand::Field(placed(
        torus(),
        DQuat::IDENTITY,
        DVec3::new(0.013, -0.02, 0.0),
    ));
    for (name, second, want) in [
        ("apart", apart, vec![Some(1), Some(1)]),
        ("linked", linked, vec![Some(1), Some(1)]),
        ("overlapping", overlapping, vec![Some(2)]),
    ] {
        let out = boolean(
            &first,
            &Operand::Field(second),
            Op::Union,
            &coarse(1.0 / 24.0),
        )
        .unwrap();
        assert!(
            out.certificate.certified,
            "{name}: {:?}",
            out.certificate.problems
        );
        assert_eq!(genera(&out), want, "{name}");
    }
}

/// A sphere minus a smaller concentric sphere: two shells (the outer one
/// oriented outwards, the inner one inwards); intersected with a mesh box
/// that cuts both, one component of genus 0 (a bowl).
#[test]
fn hollow_sphere_and_a_bowl() {
    let outer: Field = Arc::new(Sphere { radius: 1.0 });
    let inner = placed(
        Arc::new(Sphere { radius: 0.7 }),
        DQuat::IDENTITY,
        DVec3::ZERO,
    );
    let shell = boolean(
        &Operand::Field(outer.clone()),
        &Operand::Field(inner.clone()),
        Op::Difference,
        &Options::fast(),
    )
    .unwrap();
    let c = &shell.certificate;
    assert!(c.certified, "{:?}", c.problems);
    assert_eq!(c.topology.components.len(), 2);
    let volumes: Vec<f64> = c.topology.components.iter().map(|k| k.volume).collect();
    assert_eq!(
        volumes.iter().filter(|&&v| v > 0.0).count(),
        1,
        "{volumes:?}"
    );

    let hollow: Field = Arc::new(tp_ops::tp_field::Difference::new(outer, vec![inner]).unwrap());
    let lower = shapes::cuboid(DVec3::new(3.0, 3.0, 1.5))
        .transformed(&tp_ops::tp_field::DAffine3::from_translation(DVec3::new(
            0.0,
            0.0,
            -0.75 + 0.31,
        )))
        .unwrap();
    let bowl = boolean(
        &Operand::Field(hollow),
        &Operand::Mesh(lower),
        Op::Intersection,
        &Options::fast(),
    )
    .unwrap();
    let c = &bowl.certificate;
    assert!(c.certified, "{:?}", c.problems);
    assert_eq!(c.topology.components.len(), 1);
    assert_eq!(c.topology.genus, Some(0));
}

/// An open mesh operand still works (winding-number sign), with a warning
/// in the certificate; an empty one is an error naming the operand.
#[test]
fn open_and_empty_operands() {
    let (p, t) = shapes::uv_sphere(1.0, 24, 12).into_parts();
    let open = Mesh::new(p, t[2..].to_vec()).unwrap();
    let ball: Field = Arc::new(Sphere { radius: 0.5 });
    let out = boolean(
        &Operand::Mesh(open),
        &Operand::Field(placed(ball, DQuat::IDENTITY, DVec3::new(0.9, 0.0, 0.0))),
        Op::Union,
        &coarse(1.0 / 12.0),
    )
    .unwrap();
    let c = &out.certificate;
    assert_eq!(c.warnings.len(), 1, "{:?}", c.warnings);
    assert!(
        c.warnings[0].to_string().starts_with("operand 0:"),
        "{:?}",
        c.warnings
    );
    assert!(c.topology.components.len() == 1 || !c.certified);

    let err = boolean(
        &Operand::Mesh(Mesh::empty()),
        &Operand::Field(Arc::new(Sphere { radius: 1.0 })),
        Op::Union,
        &Options::fast(),
    )
    .unwrap_err();
    assert!(matches!(err, BooleanError::Sdf { operand: 0, .. }), "{err}");
    assert!(err.to_string().starts_with("operand 0"), "{err}");
}

#[test]
fn operations_parse_and_presets_order() {
    assert_eq!("union".parse::<Op>(), Ok(Op::Union));
    assert_eq!("Intersection".parse::<Op>(), Ok(Op::Intersection));
    assert_eq!("minus".parse::<Op>(), Ok(Op::Difference));
    assert!("xor".parse::<Op>().is_err());
    let e = |c: Options| match c.eps {
        tp_ops::tp_octree::Eps::Relative(r) => r,
        tp_ops::tp_octree::Eps::Absolute(_) => unreachable!(),
    };
    assert!(e(Options::fast()) > e(Options::balanced()));
    assert!(e(Options::balanced()) > e(Options::precise()));
}

/// A "cut-away" box of an exported CAD part, corners at +-3.4e38, minus a
/// unit torus (a pair that made the mesh distance's f32 packets panic):
/// an answer, with the box's topology where it is certified, never a
/// panic.
#[test]
fn operands_near_the_f32_limit_give_an_answer() {
    let big = Operand::Mesh(shapes::cuboid(DVec3::splat(6.8e38)));
    let torus = Operand::Field(Arc::new(Torus {
        major: 1.0,
        minor: 0.25,
    }) as Field);
    for op in [Op::Difference, Op::Union] {
        let out = boolean(&big, &torus, op, &coarse(1.0 / 16.0)).unwrap();
        let c = &out.certificate;
        assert!(c.topology.closed, "{op:?}: {:?}", c.problems);
        assert!(c.certified || !c.uncertified.is_empty(), "{op:?}");
    }
}

/// A closed mesh wound inside out is turned round with a warning, so every
/// command treats it as the solid it encloses: extracted alone its volume
/// is positive, and its union with a ball far away is two components.
#[test]
fn inside_out_meshes_are_turned_round() {
    let mut cube = shapes::cuboid(DVec3::ONE);
    cube.flip();
    assert!(cube.signed_volume() < 0.0);
    let solid = tp_ops::Solid::from_mesh(&cube, "cube").unwrap();
    assert!(
        solid
            .warnings
            .iter()
            .any(|w| w.to_string().contains("inside out")),
        "{:?}",
        solid.warnings
    );
    let out = tp_ops::certify(solid, &Options::fast()).unwrap();
    let c = &out.certificate;
    assert!(c.certified, "{:?}", c.problems);
    assert!((c.topology.volume - 1.0).abs() < c.hausdorff_bound * c.topology.area);
    let ball = placed(
        Arc::new(Sphere { radius: 0.5 }),
        DQuat::IDENTITY,
        DVec3::new(3.0, 0.1, 0.2),
    );
    let out = boolean(
        &Operand::Mesh(cube),
        &Operand::Field(ball),
        Op::Union,
        &Options::fast(),
    )
    .unwrap();
    let c = &out.certificate;
    assert!(c.certified, "{:?}", c.problems);
    assert_eq!(c.topology.components.len(), 2);
    assert!(c.topology.volume > 0.0);
}

/// A part meshed inside another part (two outward shells, one in the
/// other) is the outer part: certified as one component of the outer
/// cube's volume, with a warning naming the nesting.
#[test]
fn nested_outward_shells_are_their_union() {
    let mut mesh = shapes::cuboid(DVec3::splat(2.0));
    mesh.append(&shapes::cuboid(DVec3::ONE)).unwrap();
    let solid = tp_ops::Solid::from_mesh(&mesh, "nested").unwrap();
    assert!(
        solid
            .warnings
            .iter()
            .any(|w| w.to_string().contains("winding number 2")),
        "{:?}",
        solid.warnings
    );
    let out = tp_ops::certify(solid, &Options::fast()).unwrap();
    let c = &out.certificate;
    assert!(c.certified, "{:?}", c.problems);
    assert_eq!(c.topology.components.len(), 1);
    assert!((c.topology.volume - 8.0).abs() < c.hausdorff_bound * c.topology.area);
}

/// A capsule of height 0 is a ball: certified, one component of genus 0,
/// the ball's volume (its pieces are the ball alone, not two coincident
/// caps and a tangent side).
#[test]
fn a_capsule_of_height_zero_is_a_ball() {
    let capsule: Field = Arc::new(tp_ops::tp_field::Capsule {
        radius: 0.5,
        height: 0.0,
    });
    let out = tp_ops::certify(
        tp_ops::Solid::from_field(capsule, "capsule"),
        &Options::fast(),
    )
    .unwrap();
    let c = &out.certificate;
    assert!(c.certified, "{:?}", c.problems);
    assert_eq!(
        (c.topology.components.len(), c.topology.genus),
        (1, Some(0))
    );
    let volume = 4.0 / 3.0 * std::f64::consts::PI * 0.125;
    assert!((c.topology.volume - volume).abs() < c.hausdorff_bound * c.topology.area);
}
