//! The conformance suite on every primitive, transform and CSG node, and on
//! random CSG trees.

use std::sync::Arc;

use proptest::prelude::*;
use tp_field::testing::{check, Conformance};
use tp_field::{
    Aabb, Capsule, Complement, Cone, Cuboid, Cylinder, DQuat, DVec3, Difference, Ellipsoid, Field,
    Intersection, Offset, Plane, Poly3, Polynomial, Quadric, ScalarField, Similarity, Sphere,
    Surface, Torus, Transformed, Union,
};

fn domain(h: f64) -> Aabb {
    Aabb::new(DVec3::splat(-h), DVec3::splat(h))
}

fn conform(name: &str, f: &dyn ScalarField, c: Conformance) {
    match check(f, &c) {
        Ok(r) => {
            assert!(r.boxes >= 1000 && r.points >= 10_000, "{name}: {r:?}");
            assert!(r.gradients > 0, "{name}: no gradient compared");
        }
        Err(e) => panic!("{name}: {e}"),
    }
}

fn with_points(h: f64, inside: &[DVec3], outside: &[DVec3]) -> Conformance {
    let mut c = Conformance::new(domain(h));
    c.inside = inside.to_vec();
    c.outside = outside.to_vec();
    c
}

#[test]
fn primitives_conform() {
    let o = DVec3::ZERO;
    let far = DVec3::new(5.0, 4.0, 3.0);
    conform(
        "sphere",
        &Sphere { radius: 1.0 },
        with_points(
            2.0,
            &[o, DVec3::new(0.0, 0.99, 0.0)],
            &[far, DVec3::X * 1.01],
        ),
    );
    conform(
        "ellipsoid",
        &Ellipsoid {
            radii: DVec3::new(1.0, 0.5, 0.25),
        },
        with_points(2.0, &[o, DVec3::X * 0.99], &[DVec3::Y * 0.51, far]),
    );
    conform(
        "box",
        &Cuboid {
            size: DVec3::new(1.0, 2.0, 3.0),
        },
        with_points(
            3.0,
            &[o, DVec3::new(0.49, 0.99, 1.49)],
            &[DVec3::new(0.51, 0.0, 0.0), far],
        ),
    );
    conform(
        "cylinder",
        &Cylinder {
            radius: 0.5,
            height: 2.0,
        },
        with_points(
            2.0,
            &[o, DVec3::new(0.0, 0.49, 0.99)],
            &[DVec3::new(0.0, 0.0, 1.01), DVec3::new(0.36, 0.36, 0.0)],
        ),
    );
    conform(
        "cone",
        &Cone {
            radius: 1.0,
            height: 2.0,
        },
        with_points(
            2.0,
            &[o, DVec3::new(0.0, 0.0, 0.99), DVec3::new(0.98, 0.0, -0.99)],
            &[DVec3::new(0.0, 0.0, 1.01), DVec3::new(0.6, 0.0, 0.5)],
        ),
    );
    conform(
        "capsule",
        &Capsule {
            radius: 0.5,
            height: 2.0,
        },
        with_points(
            2.5,
            &[o, DVec3::new(0.0, 0.0, 1.49)],
            &[DVec3::new(0.0, 0.0, 1.51), DVec3::new(0.51, 0.0, 0.0)],
        ),
    );
    conform(
        "torus",
        &Torus {
            major: 1.0,
            minor: 0.25,
        },
        with_points(
            2.0,
            &[DVec3::X, DVec3::new(0.0, -1.2, 0.0)],
            &[o, DVec3::new(1.0, 0.0, 0.3)],
        ),
    );
    conform(
        "plane",
        &Plane {
            normal: DVec3::new(1.0, 2.0, 2.0),
            offset: 0.3,
        },
        with_points(2.0, &[o], &[DVec3::new(1.0, 1.0, 1.0)]),
    );
    let q = Quadric::new(
        [[1.0, 0.5, 0.0], [0.5, 2.0, 0.0], [0.0, 0.0, -1.0]],
        DVec3::new(0.1, 0.0, 0.0),
        -0.5,
    );
    conform(
        "quadric (hyperboloid)",
        &q,
        with_points(2.0, &[o], &[DVec3::new(1.5, 0.0, 0.0)]),
    );
    // Goursat-like quartic: x^4 + y^4 + z^4 - 2 (x^2 + y^2 + z^2) + 0.8.
    let poly = Poly3::new([
        (1.0, [4, 0, 0]),
        (1.0, [0, 4, 0]),
        (1.0, [0, 0, 4]),
        (-2.0, [2, 0, 0]),
        (-2.0, [0, 2, 0]),
        (-2.0, [0, 0, 2]),
        (0.8, [0, 0, 0]),
    ])
    .unwrap();
    conform(
        "quartic",
        &Polynomial { poly },
        with_points(2.0, &[DVec3::new(1.0, 0.0, 0.0)], &[o, DVec3::splat(1.5)]),
    );
}

fn sphere_at(c: DVec3, r: f64) -> Field {
    Arc::new(Transformed::new(Sphere { radius: r }, Similarity::translation(c)).unwrap())
}

#[test]
fn transforms_conform() {
    let sim = Similarity {
        rotation: DQuat::from_axis_angle(DVec3::new(1.0, 1.0, 0.0).normalize(), 0.7),
        translation: DVec3::new(0.3, -0.2, 0.1),
        scale: 1.7,
    };
    let t = Transformed::new(
        Cuboid {
            size: DVec3::new(1.0, 0.5, 0.25),
        },
        sim,
    )
    .unwrap();
    conform(
        "transformed box",
        &t,
        with_points(2.0, &[sim.translation], &[DVec3::splat(1.9)]),
    );
    // A similarity keeps a distance a distance, in world units.
    let s = Transformed::new(
        Sphere { radius: 1.0 },
        Similarity {
            scale: 2.0,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(s.value(DVec3::new(3.0, 0.0, 0.0)), 1.0);
    assert!(Transformed::new(
        Sphere { radius: 1.0 },
        Similarity {
            scale: 0.0,
            ..Default::default()
        }
    )
    .is_err());
    let off = Offset {
        node: Torus {
            major: 1.0,
            minor: 0.2,
        },
        distance: 0.1,
    };
    conform(
        "offset torus",
        &off,
        with_points(
            2.0,
            &[DVec3::new(1.25, 0.0, 0.0)],
            &[DVec3::new(1.35, 0.0, 0.0)],
        ),
    );
    let comp = Complement {
        node: Sphere { radius: 1.0 },
    };
    conform(
        "complement",
        &comp,
        with_points(2.0, &[DVec3::splat(1.0)], &[DVec3::ZERO]),
    );
}

#[test]
fn csg_nodes_conform() {
    let a = sphere_at(DVec3::new(-0.4, 0.0, 0.0), 0.6);
    let b = sphere_at(DVec3::new(0.4, 0.0, 0.0), 0.6);
    let cyl: Field = Arc::new(Cylinder {
        radius: 0.2,
        height: 3.0,
    });
    let u = Union::new(vec![a.clone(), b.clone()]).unwrap();
    conform(
        "union",
        &u,
        with_points(
            2.0,
            &[DVec3::new(-0.9, 0.0, 0.0), DVec3::new(0.9, 0.0, 0.0)],
            &[DVec3::new(0.0, 0.6, 0.0)],
        ),
    );
    let i = Intersection::new(vec![a.clone(), b.clone()]).unwrap();
    conform(
        "intersection",
        &i,
        with_points(2.0, &[DVec3::ZERO], &[DVec3::new(-0.9, 0.0, 0.0)]),
    );
    let d = Difference::new(Arc::new(u), vec![cyl]).unwrap();
    conform(
        "difference",
        &d,
        with_points(
            2.0,
            &[DVec3::new(0.5, 0.0, 0.0)],
            &[DVec3::ZERO, DVec3::new(0.0, 0.0, 0.5)],
        ),
    );
}

/// A union of many small spheres: evaluated through the BVH, it must agree
/// exactly with the brute-force minimum (exact SDF children are unchanged by
/// the box bound) and pass the suite.
#[test]
fn big_union_uses_the_bvh_and_agrees_with_brute_force() {
    let mut rng = tp_field::testing::Rng::new(7);
    let centers: Vec<DVec3> = (0..400).map(|_| rng.point_in(&domain(1.0))).collect();
    let children: Vec<Field> = centers.iter().map(|&c| sphere_at(c, 0.03)).collect();
    let u = Union::new(children.clone()).unwrap();
    assert!(u.uses_bvh());
    for _ in 0..2000 {
        let p = rng.point_in(&domain(1.5));
        let brute = children
            .iter()
            .map(|f| f.value(p))
            .fold(f64::INFINITY, f64::min);
        assert_eq!(u.value(p), brute, "at {p}");
    }
    let mut c = with_points(1.2, &[centers[0], centers[17]], &[DVec3::splat(1.19)]);
    c.boxes = 1000;
    conform("union of 400 spheres", &u, c);
}

/// A random CSG tree of depth <= 4, as data (so proptest can print it).
#[derive(Clone, Debug)]
enum Spec {
    Leaf {
        kind: usize,
        at: [f64; 3],
        size: f64,
        angle: f64,
    },
    Union(Vec<Spec>),
    Intersection(Vec<Spec>),
    Difference(Box<Spec>, Vec<Spec>),
    Complement(Box<Spec>),
}

fn build(s: &Spec) -> Field {
    match s {
        &Spec::Leaf {
            kind,
            at: [x, y, z],
            size: s,
            angle,
        } => {
            let prim: Field = match kind {
                0 => Arc::new(Sphere { radius: s }),
                1 => Arc::new(Cuboid {
                    size: DVec3::new(s, 0.7 * s + 0.1, 1.3 * s),
                }),
                2 => Arc::new(Cylinder {
                    radius: 0.4 * s,
                    height: 2.0 * s,
                }),
                3 => Arc::new(Cone {
                    radius: 0.6 * s,
                    height: 1.5 * s,
                }),
                4 => Arc::new(Capsule {
                    radius: 0.3 * s,
                    height: s,
                }),
                5 => Arc::new(Torus {
                    major: s,
                    minor: 0.3 * s,
                }),
                6 => Arc::new(Ellipsoid {
                    radii: DVec3::new(s, 0.5 * s, 0.8 * s),
                }),
                _ => Arc::new(Plane {
                    normal: DVec3::new(x, y, 1.0),
                    offset: z,
                }),
            };
            let sim = Similarity {
                rotation: DQuat::from_axis_angle(DVec3::new(y, 1.0, x).normalize(), angle),
                translation: DVec3::new(x, y, z),
                scale: 1.0,
            };
            Arc::new(Transformed::new(prim, sim).unwrap())
        }
        Spec::Union(c) => Arc::new(Union::new(c.iter().map(build).collect()).unwrap()),
        Spec::Intersection(c) => {
            Arc::new(Intersection::new(c.iter().map(build).collect()).unwrap())
        }
        Spec::Difference(a, m) => {
            Arc::new(Difference::new(build(a), m.iter().map(build).collect()).unwrap())
        }
        Spec::Complement(c) => Arc::new(Complement { node: build(c) }),
    }
}

fn tree(depth: u32) -> BoxedStrategy<Spec> {
    let leaf = (
        0usize..8,
        [-0.5f64..0.5, -0.5f64..0.5, -0.5f64..0.5],
        0.2f64..0.8,
        0.0f64..3.0,
    )
        .prop_map(|(kind, at, size, angle)| Spec::Leaf {
            kind,
            at,
            size,
            angle,
        });
    if depth == 0 {
        return leaf.boxed();
    }
    let sub = tree(depth - 1);
    prop_oneof![
        2 => leaf,
        1 => proptest::collection::vec(sub.clone(), 1..4).prop_map(Spec::Union),
        1 => proptest::collection::vec(sub.clone(), 1..4).prop_map(Spec::Intersection),
        1 => (sub.clone(), proptest::collection::vec(sub.clone(), 1..3))
            .prop_map(|(a, m)| Spec::Difference(Box::new(a), m)),
        1 => sub.prop_map(|c| Spec::Complement(Box::new(c))),
    ]
    .boxed()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]
    #[test]
    fn random_csg_trees_conform(spec in tree(4)) {
        let f = build(&spec);
        let mut c = Conformance::new(domain(1.5));
        c.boxes = 300;
        c.gradient_points = 100;
        c.piece_boxes = 20;
        if let Err(e) = check(&*f, &c) {
            prop_assert!(false, "{}", e);
        }
    }
}

/// Batched evaluation of CSG nodes and transforms (child by child, each
/// child's own batch, coherent for meshes) gives exactly the values of
/// point-by-point evaluation.
#[test]
fn batched_values_equal_pointwise_values() {
    use tp_field::{shapes, MeshSdf};
    let mesh: Field = Arc::new(MeshSdf::new(&shapes::torus(1.0, 0.35, 32, 16)).unwrap());
    let moved = |f: Field, t: DVec3| -> Field {
        Arc::new(
            Transformed::new(
                f,
                Similarity {
                    rotation: tp_field::DQuat::from_rotation_y(0.7),
                    translation: t,
                    scale: 1.3,
                },
            )
            .unwrap(),
        )
    };
    let ball: Field = Arc::new(tp_field::Sphere { radius: 0.6 });
    let fields: Vec<(&str, Field)> = vec![
        (
            "transformed mesh",
            moved(mesh.clone(), DVec3::new(0.3, 0.0, 0.1)),
        ),
        (
            "union",
            Arc::new(Union::new(vec![mesh.clone(), moved(ball.clone(), DVec3::X)]).unwrap()),
        ),
        (
            "intersection",
            Arc::new(
                Intersection::new(vec![mesh.clone(), moved(mesh.clone(), DVec3::Y * 0.4)]).unwrap(),
            ),
        ),
        (
            "difference",
            Arc::new(
                Difference::new(
                    mesh.clone(),
                    vec![ball.clone(), moved(ball.clone(), DVec3::Z)],
                )
                .unwrap(),
            ),
        ),
        ("complement", Arc::new(Complement { node: mesh.clone() })),
    ];
    let mut rng = tp_field::testing::Rng::new(17);
    // Rows of lattice points (coherent) and random points.
    let mut pts: Vec<DVec3> = (0..400)
        .map(|i| DVec3::new(-2.0 + 0.01 * f64::from(i), 0.13, 0.05))
        .collect();
    pts.extend((0..400).map(|_| {
        DVec3::new(
            rng.range(-2.5, 2.5),
            rng.range(-2.5, 2.5),
            rng.range(-1.5, 1.5),
        )
    }));
    for (name, f) in fields {
        let mut batch = vec![0.0; pts.len()];
        f.values(&pts, &mut batch);
        for (p, b) in pts.iter().zip(&batch) {
            assert_eq!(b.to_bits(), f.value(*p).to_bits(), "{name} at {p}");
        }
    }
}

/// `meets_surface` of CSG nodes sees an operand's surface hidden inside
/// another operand (union), outside one (intersection) or inside a
/// subtracted one (difference): small boxes on such a surface get
/// `Some(false)`, and the node has one sign on them (checked at sample
/// points); boxes on the result's surface get `Some(true)`.
#[test]
fn csg_meets_surface_sees_hidden_surfaces() {
    let a = sphere_at(DVec3::new(-0.4, 0.0, 0.0), 0.6);
    let b = sphere_at(DVec3::new(0.4, 0.0, 0.0), 0.6);
    let u = Union::new(vec![a.clone(), b.clone()]).unwrap();
    let i = Intersection::new(vec![a.clone(), b.clone()]).unwrap();
    let d = Difference::new(a.clone(), vec![b.clone()]).unwrap();
    // Points of sphere a's surface: x = 0.2 is inside b (the part of a's
    // surface with x > 0.15 lies in b), x = -0.9 is outside b.
    let on_a = |x: f64| {
        let r = (0.36 - (x + 0.4) * (x + 0.4)).sqrt();
        DVec3::new(x, r * 0.6, r * 0.8)
    };
    let hidden_in_b = on_a(0.15);
    let outside_b = on_a(-0.9);
    let cases: [(&str, &dyn ScalarField, DVec3, bool); 7] = [
        ("union", &u, hidden_in_b, false),
        ("union", &u, outside_b, true),
        ("intersection", &i, outside_b, false),
        ("intersection", &i, hidden_in_b, true),
        ("difference", &d, outside_b, true),
        ("difference", &d, hidden_in_b, false),
        ("difference", &d, on_a(-0.6), true),
    ];
    let mut rng = tp_field::testing::Rng::new(11);
    for (name, f, p, meets) in cases {
        let bx = Aabb::from_center_half_extents(p, DVec3::splat(0.02));
        let found = f.surface().and_then(|sf| sf.meets_surface(&bx));
        assert_eq!(found, Some(meets), "{name} at {p}");
        if !meets {
            let inside = f.value(p) < 0.0;
            for _ in 0..200 {
                let q = rng.point_in(&bx);
                assert_eq!(f.value(q) < 0.0, inside, "{name}: sign changes at {q}");
            }
        }
    }
    // Sphere b's surface inside a is the difference's surface.
    let r = (0.36f64 - 0.55 * 0.55).sqrt();
    let on_b_in_a = DVec3::new(-0.15, r * 0.6, r * 0.8);
    let bx = Aabb::from_center_half_extents(on_b_in_a, DVec3::splat(0.02));
    assert_eq!(d.meets_surface(&bx), Some(true));
}

/// A union restricted to a box near one operand's surface and far from the
/// other's is that operand (the same object where its bounding-box clamp
/// cannot act, else the union of it alone) with the union's values bit for
/// bit; near where the surfaces meet, or in a box whose two operands'
/// surfaces both pass, there is none.
#[test]
fn union_restrictions_are_the_union_on_their_boxes() {
    let a = sphere_at(DVec3::new(-0.4, 0.0, 0.0), 0.6);
    let b = sphere_at(DVec3::new(0.4, 0.0, 0.0), 0.6);
    let u = Union::new(vec![a.clone(), b.clone()]).unwrap();
    let on_a = |x: f64| {
        let r = (0.36 - (x + 0.4) * (x + 0.4)).sqrt();
        DVec3::new(x, r * 0.6, r * 0.8)
    };
    let addr = |f: &dyn ScalarField| std::ptr::from_ref(f).cast::<()>();
    // Far from b: restricted to a.
    let bx = Aabb::from_center_half_extents(on_a(-0.9), DVec3::splat(0.02));
    let (meets, sub) = u.meets_surface_restricted(&bx);
    assert_eq!(meets, Some(true));
    assert_eq!(sub.map(addr), Some(addr(&*a)), "restricted to a");
    // Where a's surface enters b (x = 0, the circle where they meet):
    // both surfaces pass, no restriction.
    let bx = Aabb::from_center_half_extents(on_a(0.0), DVec3::splat(0.02));
    let (meets, sub) = u.meets_surface_restricted(&bx);
    assert_eq!(meets, Some(true));
    assert!(sub.is_none(), "no restriction where the surfaces meet");
    // A box as large as both: no restriction either.
    let bx = Aabb::from_center_half_extents(DVec3::ZERO, DVec3::splat(1.2));
    assert!(u.meets_surface_restricted(&bx).1.is_none());
    // Boxes of many sizes around points of either surface: every
    // restriction offered is one operand and has the union's values (bit
    // for bit) at random points of the box, and most boxes away from the
    // circle where the surfaces meet get one.
    let mut rng = tp_field::testing::Rng::new(5);
    let (mut offered, mut far) = (0, 0);
    for k in 0..2000 {
        let (c, r) = if k % 2 == 0 { (-0.4, 0.6) } else { (0.4, 0.6) };
        let d = loop {
            let d = rng.point_in(&Aabb::new(DVec3::splat(-1.0), DVec3::ONE));
            if d.length() > 0.1 && d.length() < 1.0 {
                break d.normalize();
            }
        };
        let p = DVec3::new(c, 0.0, 0.0) + r * d;
        let h = 10f64.powf(rng.range(-3.0, -1.0));
        let bx = Aabb::from_center_half_extents(p, DVec3::splat(h));
        let (meets, sub) = u.meets_surface_restricted(&bx);
        assert_eq!(meets, u.meets_surface(&bx));
        // Points of one sphere at least 0.1 from the other's surface.
        let other = DVec3::new(-c, 0.0, 0.0);
        if ((p - other).length() - 0.6).abs() > 0.1 && h < 0.02 {
            far += 1;
        }
        let Some(sub) = sub else { continue };
        offered += 1;
        for _ in 0..30 {
            let q = rng.point_in(&bx);
            assert_eq!(
                sub.value(q).to_bits(),
                u.value(q).to_bits(),
                "at {q} in {bx:?}"
            );
        }
    }
    assert!(
        offered >= far / 2 && offered > 200,
        "{offered} restricted, {far} far"
    );
}

/// A field whose pieces are turned inside out: the conformance suite must
/// refuse it (and accept the same field with its pieces as they are).
struct Pieces<F> {
    field: F,
    flip: bool,
}

impl<F: ScalarField> ScalarField for Pieces<F> {
    fn value(&self, p: DVec3) -> f64 {
        self.field.value(p)
    }
    fn interval(&self, b: &Aabb) -> tp_field::Interval {
        self.field.interval(b)
    }
    fn bounds(&self) -> Option<Aabb> {
        self.field.bounds()
    }
    fn surface(&self) -> Option<&dyn tp_field::Surface> {
        Some(self)
    }
}

impl<F: ScalarField> tp_field::Surface for Pieces<F> {
    fn pieces(&self, b: &Aabb, out: &mut Vec<tp_field::Piece>) -> bool {
        let start = out.len();
        let ok = self.field.surface().is_some_and(|s| s.pieces(b, out));
        for p in &mut out[start..] {
            p.flipped ^= self.flip;
        }
        ok
    }
}

#[test]
fn misoriented_pieces_are_caught() {
    let c = with_points(1.5, &[DVec3::new(0.8, 0.0, 0.0)], &[DVec3::ZERO]);
    let torus = || Torus {
        major: 0.8,
        minor: 0.3,
    };
    let right = check(
        &Pieces {
            field: torus(),
            flip: false,
        },
        &c,
    )
    .unwrap();
    assert!(right.oriented_crossings > 20, "{right:?}");
    let mesh = tp_field::MeshSdf::new(&tp_field::shapes::torus(0.8, 0.3, 24, 12)).unwrap();
    let wrong = [
        check(
            &Pieces {
                field: torus(),
                flip: true,
            },
            &c,
        ),
        check(
            &Pieces {
                field: mesh,
                flip: true,
            },
            &c,
        ),
    ];
    for w in wrong {
        assert!(
            matches!(
                w,
                Err(tp_field::testing::ConformanceError::MisorientedPiece { .. })
            ),
            "{w:?}"
        );
    }
}

/// Bounds of definite quadrics and of offsets of distances (issue 22, item
/// 14): an ellipsoid-shaped quadric, turned and moved, and a sphere as a
/// polynomial get boxes that hold every sampled inside point and whose
/// faces the solid touches (to 1e-4); an indefinite quadric and a negative
/// definite one are unbounded, one with no inside point is empty; a sphere
/// or a union of boxes grown by r are bounded by their bounds plus r, an
/// intersection is not (its field is not a distance outside).
#[test]
fn definite_quadrics_and_distance_offsets_are_bounded() {
    use tp_field::{Aabb, Cuboid, Intersection, Offset, Poly3, Polynomial, Quadric, Sphere, Union};
    // (x - 1)^2 / 4 + (y + 0.5)^2 + (z - 2)^2 / 9 <= 1, expanded.
    let q = Quadric::new(
        [[0.25, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0 / 9.0]],
        DVec3::new(-0.5, 1.0, -4.0 / 9.0),
        0.25 + 0.25 + 4.0 / 9.0 - 1.0,
    );
    let b = q.bounds().expect("an ellipsoid is bounded");
    let want = Aabb::new(DVec3::new(-1.0, -1.5, -1.0), DVec3::new(3.0, 0.5, 5.0));
    assert!((b.min - want.min).abs().max_element() < 1e-4, "{b:?}");
    assert!((b.max - want.max).abs().max_element() < 1e-4, "{b:?}");
    // A turned one (mixed terms): every inside sample in the box.
    let t = Quadric::new(
        [[2.0, 0.6, 0.0], [0.6, 1.0, 0.3], [0.0, 0.3, 1.5]],
        DVec3::new(0.2, -0.1, 0.4),
        -1.0,
    );
    let tb = t.bounds().expect("positive definite");
    let mut rng = tp_field::testing::Rng::new(3);
    let big = Aabb::new(DVec3::splat(-2.0), DVec3::splat(2.0));
    let mut inside = 0;
    let mut reach = Aabb::EMPTY;
    for _ in 0..200_000 {
        let p = rng.point_in(&big);
        if t.value(p) <= 0.0 {
            inside += 1;
            assert!(tb.contains(p), "{p} outside {tb:?}");
            reach = Aabb::new(reach.min.min(p), reach.max.max(p));
        }
    }
    assert!(inside > 1000);
    // Tight: the sampled inside reaches within 5% of the box's size.
    assert!(
        ((tb.size() - reach.size()) / tb.size()).max_element() < 0.05,
        "{tb:?} vs {reach:?}"
    );
    let sphere = Polynomial {
        poly: Poly3::quadric(
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            DVec3::ZERO,
            -0.49,
        ),
    };
    let sb = sphere.bounds().unwrap();
    assert!(
        (sb.max - DVec3::splat(0.7)).abs().max_element() < 1e-6,
        "{sb:?}"
    );
    let saddle = Quadric::new(
        [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]],
        DVec3::ZERO,
        -1.0,
    );
    assert!(saddle.bounds().is_none());
    let outside_ball = Quadric::new(
        [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]],
        DVec3::ZERO,
        1.0,
    );
    assert!(outside_ball.bounds().is_none());
    let nothing = Quadric::new(
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        DVec3::ZERO,
        1.0,
    );
    assert!(nothing.bounds().unwrap().is_empty());
    // Offsets of distances.
    let grown = Offset {
        node: Sphere { radius: 1.0 },
        distance: 0.25,
    };
    let gb = grown.bounds().expect("a sphere is a distance");
    assert!(
        (gb.max - DVec3::splat(1.25)).abs().max_element() < 1e-9,
        "{gb:?}"
    );
    let boxes: tp_field::Field = Arc::new(
        Union::new(vec![
            Arc::new(Cuboid { size: DVec3::ONE }) as tp_field::Field,
            Arc::new(Sphere { radius: 0.2 }),
        ])
        .unwrap(),
    );
    let ub = Offset {
        node: boxes.clone(),
        distance: 0.5,
    }
    .bounds()
    .expect("a union of distances");
    assert!(
        (ub.max - DVec3::splat(1.0)).abs().max_element() < 1e-9,
        "{ub:?}"
    );
    let cut: tp_field::Field =
        Arc::new(Intersection::new(vec![boxes, Arc::new(Sphere { radius: 0.6 })]).unwrap());
    assert!(Offset {
        node: cut,
        distance: 0.5
    }
    .bounds()
    .is_none());
}
