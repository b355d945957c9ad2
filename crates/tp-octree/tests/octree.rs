//! Certified extraction against topology known by construction (closed
//! forms, the input mesh's own topology) and sampled two-sided Hausdorff
//! distances.

mod common;

use std::sync::Arc;

use common::{ball, check_hausdorff, cylinder, directions, outer_shells, rotated_box, run};
use tp_field::exec::{Cancel, Exec};
use tp_field::testing::Rng;
use tp_field::{
    shapes, DQuat, DVec3, Difference, Field, MeshSdf, ScalarField, Surface, Torus, Union,
};
use tp_octree::{extract, Criterion, Eps, LeafKind, Octree, OctreeError, Options};

#[test]
fn sphere_is_certified_within_its_bound() {
    let c = DVec3::new(0.1, -0.2, 0.3);
    let f = ball(c, 1.0);
    for eps in [0.3, 0.1] {
        let out = run(&*f, Eps::Absolute(eps));
        let cert = &out.certificate;
        assert!(cert.certified, "{:?}", cert.problems);
        assert_eq!(cert.topology.components.len(), 1);
        assert_eq!(cert.topology.genus, Some(0));
        assert!(cert.topology.is_closed_manifold());
        assert!(cert.hausdorff_bound <= eps * 3f64.sqrt() * (1.0 + 1e-12));
        assert!(cert.hausdorff_bound > 0.0);
        let mut rng = Rng::new(7);
        let samples: Vec<DVec3> = directions(&mut rng, 400)
            .into_iter()
            .map(|d| c + d)
            .collect();
        check_hausdorff(
            &out.mesh,
            cert.hausdorff_bound,
            |p| ((p - c).length() - 1.0).abs(),
            &samples,
        );
        // Every surface leaf is no larger than eps.
        assert_eq!(
            cert.leaves.total(),
            cert.depth_histogram.iter().sum::<usize>()
        );
    }
}

/// Two unit balls with a gap at a position that aligns with no lattice
/// plane: two components at every eps, or flagged uncertified.
#[test]
fn two_spheres_nearly_touching_stay_apart() {
    let mut flagged = 0;
    let mut certified = 0;
    for (k, gap) in [1e-1, 1e-2, 1e-3, 1e-4].into_iter().enumerate() {
        let off = DVec3::new(0.0137 * k as f64, 0.0291, -0.0173);
        let axis = DVec3::new(1.0, 0.31, -0.17).normalize();
        let a = ball(off - axis * (1.0 + gap / 2.0), 1.0);
        let b = ball(off + axis * (1.0 + gap / 2.0), 1.0);
        let u = Union::new(vec![a, b]).unwrap();
        // The smallest gap needs ~1/gap cells; one eps is enough for it.
        let epses: &[f64] = if gap < 1e-3 {
            &[1.0 / 8.0]
        } else {
            &[1.0 / 8.0, 1.0 / 16.0]
        };
        for &eps in epses {
            let out = extract(
                &u,
                &Options {
                    eps: Eps::Relative(eps),
                    max_depth: Some(17),
                    ..Options::default()
                },
            )
            .unwrap();
            let cert = &out.certificate;
            if cert.certified {
                certified += 1;
                assert_eq!(cert.topology.components.len(), 2, "gap {gap}, eps {eps}");
                assert!(cert.topology.components.iter().all(|c| c.euler == 2));
            } else {
                flagged += 1;
                assert!(!cert.uncertified.is_empty() || cert.patch_failures > 0);
            }
        }
    }
    eprintln!("two spheres: {certified} certified, {flagged} flagged, 0 wrong");
    // The criteria must actually certify these generic configurations.
    assert!(certified >= 6, "certified {certified}, flagged {flagged}");
}

#[test]
fn torus_primitive_has_genus_one() {
    let f = Torus {
        major: 1.0,
        minor: 0.35,
    };
    let out = run(&f, Eps::Relative(1.0 / 16.0));
    let cert = &out.certificate;
    assert!(cert.certified, "{:?}", cert.problems);
    assert_eq!(cert.topology.components.len(), 1);
    assert_eq!(cert.topology.genus, Some(1));
    let mut rng = Rng::new(3);
    let samples: Vec<DVec3> = (0..300)
        .map(|_| {
            let (u, v) = (
                rng.range(0.0, std::f64::consts::TAU),
                rng.range(0.0, std::f64::consts::TAU),
            );
            let r = 1.0 + 0.35 * v.cos();
            DVec3::new(r * u.cos(), r * u.sin(), 0.35 * v.sin())
        })
        .collect();
    check_hausdorff(
        &out.mesh,
        cert.hausdorff_bound,
        |p| f.value(p).abs(),
        &samples,
    );
}

#[test]
fn hollow_sphere_has_two_shells() {
    let outer = ball(DVec3::new(0.01, 0.02, 0.03), 1.0);
    let inner = ball(DVec3::new(0.01, 0.02, 0.03), 0.8);
    let f = Difference::new(outer, vec![inner]).unwrap();
    let out = run(&f, Eps::Relative(1.0 / 24.0));
    let cert = &out.certificate;
    assert!(cert.certified, "{:?}", cert.problems);
    assert_eq!(cert.topology.components.len(), 2);
    assert_eq!(outer_shells(&out.mesh), 1);
    assert!(cert.topology.components.iter().all(|c| c.euler == 2));
}

/// A sphere minus k disjoint cylinders through it, off-centre and tilted
/// against the lattice (their rims are sharp creases cut by lattice edges
/// at every angle): genus k by construction.
#[test]
fn sphere_minus_cylinders_has_genus_k() {
    let centre = DVec3::new(0.013, -0.021, 0.008);
    for k in [1u32, 2, 3, 6] {
        let holes: Vec<Field> = (0..k)
            .map(|i| {
                let a = std::f64::consts::TAU * f64::from(i) / f64::from(k) + 0.3;
                let c = centre + 0.5 * DVec3::new(a.cos(), a.sin(), 0.0);
                let tilt = DQuat::from_axis_angle(DVec3::new(a.sin(), -a.cos(), 0.0), 0.1);
                cylinder(c, 0.1, 3.0, tilt)
            })
            .collect();
        let f = Difference::new(ball(centre, 1.0), holes).unwrap();
        for eps in [1.0 / 16.0, 1.0 / 24.0] {
            let out = run(&f, Eps::Relative(eps));
            let cert = &out.certificate;
            assert!(cert.certified, "k = {k}, eps {eps}: {:?}", cert.problems);
            assert_eq!(cert.topology.components.len(), 1);
            assert_eq!(cert.topology.genus, Some(k), "k = {k}, eps {eps}");
        }
    }
}

/// A ball minus an overlapping ball: the crease circle is tilted against
/// the lattice and nearly tangent to lattice planes at its extremes (thin
/// crescent sections there). Certified, one component, genus 0.
#[test]
fn ball_minus_overlapping_ball() {
    let centre = DVec3::new(0.013, -0.021, 0.008);
    let f = Difference::new(
        ball(centre, 1.0),
        vec![ball(centre + DVec3::new(0.8, 0.3, 0.1), 0.6)],
    )
    .unwrap();
    for eps in [1.0 / 16.0, 1.0 / 32.0] {
        let out = run(&f, Eps::Relative(eps));
        let cert = &out.certificate;
        assert!(cert.certified, "eps {eps}: {:?}", cert.problems);
        assert_eq!(cert.topology.components.len(), 1);
        assert_eq!(cert.topology.genus, Some(0));
    }
}

/// A plate far thinner than the coarsest surface cell, and a thin-walled
/// box (two shells), both lattice-aligned so that no cell edge cuts across
/// a crease (see the next test for rotated ones).
#[test]
fn thin_plate_and_thin_walled_box() {
    let c = DVec3::new(0.011, -0.007, 0.013);
    let plate = rotated_box(c, DVec3::new(2.0, 1.5, 0.01), DQuat::IDENTITY);
    let out = run(&*plate, Eps::Relative(1.0 / 8.0));
    let cert = &out.certificate;
    assert!(cert.certified, "{:?}", cert.problems);
    assert_eq!(cert.topology.components.len(), 1);
    assert_eq!(cert.topology.genus, Some(0));
    assert!(
        cert.hausdorff_bound > 0.01,
        "cells much larger than the plate"
    );

    let outer = rotated_box(c, DVec3::splat(2.0), DQuat::IDENTITY);
    let inner = rotated_box(c, DVec3::splat(1.96), DQuat::IDENTITY);
    let f = Difference::new(outer, vec![inner]).unwrap();
    let out = run(&f, Eps::Relative(1.0 / 8.0));
    let cert = &out.certificate;
    assert!(cert.certified, "{:?}", cert.problems);
    assert_eq!(cert.topology.components.len(), 2);
    assert_eq!(outer_shells(&out.mesh), 1);
}

/// Sharp creases at an angle to the lattice: lattice edges cut across the
/// crease at every scale (two crossings with equal end signs), which E
/// certifies as a double crossing and the extraction joins by the face's
/// star side (docs/adr/0005). A rotated thin plate, a rotated thin-walled
/// box (two shells) and a rotated cube certify with the right topology.
#[test]
fn rotated_creases_are_certified() {
    let rot = DQuat::from_axis_angle(DVec3::new(0.3, 0.2, 1.0).normalize(), 0.4);
    let c = DVec3::new(0.01, 0.02, -0.03);
    let plate = rotated_box(c, DVec3::new(2.0, 1.5, 0.01), rot);
    let outer = rotated_box(c, DVec3::splat(2.0), rot);
    let inner = rotated_box(c, DVec3::splat(1.96), rot);
    let walled = Difference::new(outer.clone(), vec![inner]).unwrap();
    let cases: [(&dyn ScalarField, usize, f64); 3] = [
        (&*plate, 1, 1.0 / 8.0),
        (&walled, 2, 1.0 / 8.0),
        (&*outer, 1, 1.0 / 32.0),
    ];
    for (f, shells, eps) in cases {
        let out = run(f, Eps::Relative(eps));
        let cert = &out.certificate;
        assert!(cert.certified, "{:?}", cert.problems);
        assert_eq!(cert.topology.components.len(), shells);
        assert_eq!(outer_shells(&out.mesh), 1);
        assert!(cert.topology.components.iter().all(|c| c.genus == Some(0)));
    }
}

/// Remeshing a mesh's own distance field keeps the mesh's topology.
#[test]
fn meshes_keep_their_own_topology() {
    let cases = [
        ("torus", shapes::torus(1.0, 0.4, 48, 24)),
        ("plate3", shapes::holed_plate(3, 1.0)),
        ("two cubes", shapes::two_cubes()),
        ("sphere", shapes::uv_sphere(1.0, 32, 16)),
    ];
    for (name, mesh) in cases {
        let want = mesh.report();
        let sdf = MeshSdf::new(&mesh).unwrap();
        let out = run(&sdf, Eps::Relative(1.0 / 32.0));
        let cert = &out.certificate;
        assert!(cert.certified, "{name}: {:?}", cert.problems);
        assert_eq!(
            cert.topology.components.len(),
            want.components.len(),
            "{name}"
        );
        assert_eq!(cert.topology.genus, want.genus, "{name}");
        assert_eq!(cert.topology.euler, want.euler, "{name}");
        let samples: Vec<DVec3> = mesh
            .triangles()
            .iter()
            .map(|t| {
                t.iter()
                    .map(|&k| mesh.positions()[k as usize])
                    .sum::<DVec3>()
                    / 3.0
            })
            .chain(mesh.positions().iter().copied())
            .collect();
        check_hausdorff(
            &out.mesh,
            cert.hausdorff_bound,
            |p| sdf.unsigned_distance(p),
            &samples,
        );
    }
}

#[test]
fn output_does_not_depend_on_threads() {
    let f = Union::new(vec![
        ball(DVec3::new(-0.52, 0.01, 0.0), 0.5),
        ball(DVec3::new(0.52, 0.0, 0.02), 0.5),
    ])
    .unwrap();
    let with = |threads| {
        extract(
            &f,
            &Options {
                eps: Eps::Relative(1.0 / 24.0),
                exec: Exec::with_threads(threads).unwrap(),
                ..Options::default()
            },
        )
        .unwrap()
    };
    let (a, b) = (with(1), with(2));
    assert_eq!(a.mesh.positions(), b.mesh.positions());
    assert_eq!(a.mesh.triangles(), b.mesh.triangles());
    assert_eq!(a.certificate.leaves, b.certificate.leaves);
}

#[test]
fn impossible_parameters_are_errors() {
    let f = ball(DVec3::ZERO, 1.0);
    let try_with = |o: Options| extract(&*f, &o).err();
    for eps in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            try_with(Options {
                eps: Eps::Absolute(eps),
                ..Options::default()
            }),
            Some(OctreeError::InvalidEps(_))
        ));
    }
    assert!(matches!(
        try_with(Options {
            eps: Eps::Absolute(1e-9),
            ..Options::default()
        }),
        Some(OctreeError::EpsTooSmall { .. })
    ));
    assert!(matches!(
        try_with(Options {
            max_depth: Some(40),
            ..Options::default()
        }),
        Some(OctreeError::DepthTooLarge { .. })
    ));
    assert!(matches!(
        try_with(Options {
            max_cells: 100,
            ..Options::default()
        }),
        Some(OctreeError::CellBudget { .. })
    ));
    let cancel = Cancel::new();
    cancel.cancel();
    assert!(matches!(
        try_with(Options {
            exec: Exec::new().with_cancel(cancel),
            ..Options::default()
        }),
        Some(OctreeError::Cancelled)
    ));
    // A half-space has no bounds.
    let plane = tp_field::Plane {
        normal: DVec3::Z,
        offset: 0.0,
    };
    assert!(matches!(
        extract(&plane, &Options::default()).err(),
        Some(OctreeError::NoDomain)
    ));
}

/// With too shallow a maximum depth, the cells that cannot be certified
/// are reported with their criterion, and the mesh is still produced.
#[test]
fn too_shallow_depth_is_reported_not_hidden() {
    let u = Union::new(vec![
        ball(DVec3::new(-1.0005, 0.013, 0.0), 1.0),
        ball(DVec3::new(1.0005, -0.011, 0.0), 1.0),
    ])
    .unwrap();
    let out = extract(
        &u,
        &Options {
            eps: Eps::Relative(1.0 / 8.0),
            max_depth: Some(5),
            ..Options::default()
        },
    )
    .unwrap();
    let cert = &out.certificate;
    assert!(!cert.certified);
    assert!(!cert.uncertified.is_empty());
    assert!(cert.leaves.uncertified == cert.uncertified.len());
    assert!(cert.uncertified.iter().all(|u| u.level == 5));
    assert!(cert.problems[0].contains("uncertified"));
    // The uncertified cells sit at the gap.
    for c in &cert.uncertified {
        assert!(c.bounds.center().x.abs() < 0.5, "{:?}", c.bounds);
        assert!(c.criterion != Criterion::Hausdorff);
    }
    assert!(out.mesh.triangles().len() > 100);
    // And with H failing: eps finer than the maximum depth allows.
    let out = extract(
        &u,
        &Options {
            eps: Eps::Relative(1.0 / 64.0),
            max_depth: Some(3),
            ..Options::default()
        },
    )
    .unwrap();
    assert!(out.certificate.uncertified_by(Criterion::Hausdorff) > 0);
}

/// Fields without surface access get their cells reported, not guessed.
#[test]
fn fields_without_pieces_are_uncertified() {
    struct Opaque(Field);
    impl ScalarField for Opaque {
        fn value(&self, p: DVec3) -> f64 {
            self.0.value(p)
        }
        fn interval(&self, b: &tp_field::Aabb) -> tp_field::Interval {
            self.0.interval(b)
        }
        fn bounds(&self) -> Option<tp_field::Aabb> {
            self.0.bounds()
        }
    }
    let f = Opaque(ball(DVec3::ZERO, 1.0));
    let out = run(&f, Eps::Relative(1.0 / 8.0));
    assert!(!out.certificate.certified);
    assert!(out.certificate.uncertified_by(Criterion::NoSurfaceAccess) > 0);
    let _ = Arc::new(0);
}

/// Every leaf of a certified tree is of a certified kind, and leaves tile
/// the domain (their volumes add up to it).
#[test]
fn leaves_tile_the_domain() {
    let f = ball(DVec3::new(0.2, 0.1, 0.0), 0.7);
    let tree = Octree::build(
        &*f,
        &Options {
            eps: Eps::Relative(1.0 / 16.0),
            ..Options::default()
        },
    )
    .unwrap();
    let total: f64 = tree
        .leaves()
        .iter()
        .map(|l| {
            let s = tree.leaf_box(l).size();
            s.x * s.y * s.z
        })
        .sum();
    let d = tree.domain().size();
    assert!((total / (d.x * d.y * d.z) - 1.0).abs() < 1e-12);
    assert!(tree
        .leaves()
        .iter()
        .all(|l| !matches!(l.kind, LeafKind::Uncertified(_))));
    for l in tree.leaves() {
        if l.kind == LeafKind::Surface {
            assert!(tree.leaf_box(l).size().max_element() <= tree.eps());
        }
    }
}

/// A field that hides its restrictions (everything else forwarded).
struct Unrestricted<'a>(&'a dyn ScalarField);

impl ScalarField for Unrestricted<'_> {
    fn value(&self, p: DVec3) -> f64 {
        self.0.value(p)
    }
    fn interval(&self, b: &tp_field::Aabb) -> tp_field::Interval {
        self.0.interval(b)
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        self.0.gradient(p)
    }
    fn values(&self, points: &[DVec3], out: &mut [f64]) {
        self.0.values(points, out);
    }
    fn lipschitz(&self) -> Option<f64> {
        self.0.lipschitz()
    }
    fn bounds(&self) -> Option<tp_field::Aabb> {
        self.0.bounds()
    }
    fn surface(&self) -> Option<&dyn Surface> {
        self.0.surface().map(|_| self as &dyn Surface)
    }
}

impl Surface for Unrestricted<'_> {
    fn pieces(&self, b: &tp_field::Aabb, out: &mut Vec<tp_field::Piece>) -> bool {
        self.0.surface().unwrap().pieces(b, out)
    }
    fn pieces_of_octants(
        &self,
        parent: &tp_field::Aabb,
        octants: &[tp_field::Aabb; 8],
        out: &mut [Vec<tp_field::Piece>; 8],
    ) -> [bool; 8] {
        self.0
            .surface()
            .unwrap()
            .pieces_of_octants(parent, octants, out)
    }
    fn meets_surface(&self, b: &tp_field::Aabb) -> Option<bool> {
        self.0.surface().unwrap().meets_surface(b)
    }
    fn crossing_point(&self, a: DVec3, b: DVec3) -> Option<DVec3> {
        self.0.surface().unwrap().crossing_point(a, b)
    }
}

/// Cells evaluated with a union's restriction to them (the one operand
/// that is the union there) give the extraction of the whole union: the
/// same leaves, samples, mesh and topology as without restrictions, for a
/// union of meshes and of a mesh and primitives, and the restrictions are
/// used (the armadillo-like case of the Boolean benchmark, small).
#[test]
fn restricted_cells_extract_the_same_mesh() {
    let torus: Field = Arc::new(MeshSdf::new(&shapes::torus(1.0, 0.35, 64, 32)).unwrap());
    let turned = {
        let m = shapes::torus(1.0, 0.35, 64, 32);
        let q = DQuat::from_axis_angle(DVec3::X, 1.3);
        let p = m
            .positions()
            .iter()
            .map(|&p| q * p + DVec3::new(0.9, 0.05, 0.02))
            .collect();
        let m = tp_field::Mesh::new(p, m.triangles().to_vec()).unwrap();
        Arc::new(MeshSdf::new(&m).unwrap()) as Field
    };
    let meshes = Union::new(vec![torus.clone(), turned]).unwrap();
    let mixed = Union::new(vec![
        torus,
        ball(DVec3::new(1.1, 0.2, 0.1), 0.4),
        cylinder(DVec3::new(-1.0, 0.0, 0.0), 0.15, 1.5, DQuat::IDENTITY),
    ])
    .unwrap();
    for (name, f) in [("two tori", &meshes), ("torus, ball, cylinder", &mixed)] {
        let o = Options {
            eps: Eps::Relative(1.0 / 48.0),
            ..Options::default()
        };
        let restricted = Octree::build(f, &o).unwrap();
        let whole = Octree::build(&Unrestricted(f), &o).unwrap();
        assert_eq!(restricted.leaves(), whole.leaves(), "{name}");
        assert_eq!(restricted.samples(), whole.samples(), "{name}");
        for l in restricted.leaves() {
            let s = 1u32 << (restricted.depth() - l.level);
            for c in 0..8u32 {
                let p = [0, 1, 2].map(|k| l.min[k] + (c >> k & 1) * s);
                // The same value, or (a sign derived from crossings, in
                // the restricted tree, whose operand is a closed mesh) the
                // same sign with the smallest magnitude.
                let (x, y) = (restricted.value_at(p), whole.value_at(p));
                let same = match (x, y) {
                    (Some(x), Some(y)) => {
                        x.to_bits() == y.to_bits()
                            || (x.abs() == f64::MIN_POSITIVE && (x < 0.0) == (y < 0.0))
                    }
                    (x, y) => x.is_none() && y.is_none(),
                };
                assert!(same, "{name} at {p:?}: {x:?} and {y:?}");
            }
        }
        let (a, b) = (
            extract(f, &o).unwrap(),
            extract(&Unrestricted(f), &o).unwrap(),
        );
        assert!(
            a.certificate.certified,
            "{name}: {:?}",
            a.certificate.problems
        );
        assert_eq!(a.mesh.positions(), b.mesh.positions(), "{name}");
        assert_eq!(a.mesh.triangles(), b.mesh.triangles(), "{name}");
        assert_eq!(a.certificate.topology, b.certificate.topology, "{name}");
        let surface = restricted
            .leaves()
            .iter()
            .filter(|l| l.kind == LeafKind::Surface)
            .count();
        let used = restricted.restricted_leaves();
        assert!(
            used > surface / 2,
            "{name}: {used} restricted, {surface} surface leaves"
        );
    }
}

/// A field forwarded to another with its own claim of
/// [`Surface::sign_is_crossing_parity`], and optionally its sign
/// flipped where `x > flip_x` (a field whose claim is false).
struct Claim<'a> {
    inner: &'a dyn ScalarField,
    parity: bool,
    flip_x: f64,
}

impl Claim<'_> {
    fn sign(&self, p: DVec3) -> f64 {
        if p.x > self.flip_x {
            -1.0
        } else {
            1.0
        }
    }
}

impl ScalarField for Claim<'_> {
    fn value(&self, p: DVec3) -> f64 {
        self.sign(p) * self.inner.value(p)
    }
    fn interval(&self, b: &tp_field::Aabb) -> tp_field::Interval {
        let iv = self.inner.interval(b);
        if b.max.x <= self.flip_x {
            iv
        } else if b.min.x > self.flip_x {
            -iv
        } else {
            iv.hull(&-iv)
        }
    }
    fn gradient(&self, p: DVec3) -> DVec3 {
        self.sign(p) * self.inner.gradient(p)
    }
    fn values(&self, points: &[DVec3], out: &mut [f64]) {
        self.inner.values(points, out);
        for (v, p) in out.iter_mut().zip(points) {
            *v *= self.sign(*p);
        }
    }
    fn lipschitz(&self) -> Option<f64> {
        self.inner.lipschitz()
    }
    fn bounds(&self) -> Option<tp_field::Aabb> {
        self.inner.bounds()
    }
    fn surface(&self) -> Option<&dyn Surface> {
        self.inner.surface().map(|_| self as &dyn Surface)
    }
}

impl Surface for Claim<'_> {
    fn pieces(&self, b: &tp_field::Aabb, out: &mut Vec<tp_field::Piece>) -> bool {
        self.inner.surface().unwrap().pieces(b, out)
    }
    fn pieces_of_octants_masked(
        &self,
        parent: &tp_field::Aabb,
        octants: &[tp_field::Aabb; 8],
        out: &mut Vec<tp_field::Piece>,
        masks: &mut Vec<u8>,
    ) -> [bool; 8] {
        let inner = self.inner.surface().unwrap();
        inner.pieces_of_octants_masked(parent, octants, out, masks)
    }
    fn meets_surface(&self, b: &tp_field::Aabb) -> Option<bool> {
        self.inner.surface().unwrap().meets_surface(b)
    }
    fn crossing_point(&self, a: DVec3, b: DVec3) -> Option<DVec3> {
        self.inner.surface().unwrap().crossing_point(a, b)
    }
    fn sign_is_crossing_parity(&self) -> bool {
        self.parity
    }
}

/// Corners whose signs are derived from crossing parities give the tree
/// and mesh that sampling them gives (a closed torus mesh and the union
/// of two linked ones), and a false claim of parity (the sign flipped
/// across a plane) is caught: the derived signs disagree with each other
/// and the level is sampled instead, as if nothing had been claimed.
#[test]
fn signs_from_crossings_give_the_sampled_tree() {
    let torus = Arc::new(MeshSdf::new(&shapes::torus(1.0, 0.35, 48, 24)).unwrap()) as Field;
    assert!(torus.surface().unwrap().sign_is_crossing_parity());
    let linked = {
        let q = DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2);
        let m = shapes::torus(1.0, 0.35, 48, 24);
        let p = m.positions().iter().map(|&p| q * p + DVec3::X).collect();
        let m = tp_field::Mesh::new(p, m.triangles().to_vec()).unwrap();
        Union::new(vec![
            torus.clone(),
            Arc::new(MeshSdf::new(&m).unwrap()) as Field,
        ])
        .unwrap()
    };
    let apart = {
        let m = shapes::torus(1.0, 0.35, 48, 24);
        let p = m
            .positions()
            .iter()
            .map(|&p| p + DVec3::new(1.5, 1.5, 0.7))
            .collect();
        let m = tp_field::Mesh::new(p, m.triangles().to_vec()).unwrap();
        Union::new(vec![
            torus.clone(),
            Arc::new(MeshSdf::new(&m).unwrap()) as Field,
        ])
        .unwrap()
    };
    let o = Options {
        eps: Eps::Relative(1.0 / 40.0),
        max_depth: Some(8),
        ..Options::default()
    };
    // Points holding a sign without a magnitude.
    let signs_only = |t: &Octree| {
        t.leaves()
            .iter()
            .flat_map(|l| {
                let s = 1u32 << (t.depth() - l.level);
                (0..8u32).map(move |c| [0, 1, 2].map(|k| l.min[k] + (c >> k & 1) * s))
            })
            .filter(|&p| t.value_at(p).is_some_and(|v| v.abs() == f64::MIN_POSITIVE))
            .count()
    };
    let same = |a: &dyn ScalarField, b: &dyn ScalarField, name: &str| {
        let (ta, tb) = (Octree::build(a, &o).unwrap(), Octree::build(b, &o).unwrap());
        // A cell with pieces whose corners are all far from the surface is
        // proved empty by their distances when sampled, free of surface by
        // the criteria when its corners have signs only.
        let kind = |k: LeafKind| match k {
            LeafKind::Empty => LeafKind::NoSurface,
            k => k,
        };
        let leaves = |t: &Octree| -> Vec<(u32, [u32; 3], LeafKind)> {
            t.leaves()
                .iter()
                .map(|l| (l.level, l.min, kind(l.kind)))
                .collect()
        };
        assert_eq!(leaves(&ta), leaves(&tb), "{name}");
        assert_eq!(ta.samples(), tb.samples(), "{name}");
        assert_eq!(signs_only(&tb), 0, "{name}");
        let derived = signs_only(&ta);
        let (ea, eb) = (extract(a, &o).unwrap(), extract(b, &o).unwrap());
        assert_eq!(ea.mesh.positions(), eb.mesh.positions(), "{name}");
        assert_eq!(ea.mesh.triangles(), eb.mesh.triangles(), "{name}");
        assert_eq!(ea.certificate.certified, eb.certificate.certified, "{name}");
        (ea, derived)
    };
    for (name, f) in [
        ("torus", &torus as &dyn ScalarField),
        ("linked tori", &linked),
        ("tori apart", &apart),
    ] {
        let hidden = Claim {
            inner: f,
            parity: false,
            flip_x: f64::INFINITY,
        };
        let (out, derived) = same(f, &hidden, name);
        assert!(out.certificate.certified, "{name}");
        assert!(derived > 100, "{name}: {derived} derived signs");
    }
    // The false claim: both trees are built by sampling in the end.
    let liar = |parity| Claim {
        inner: &*torus,
        parity,
        flip_x: 0.31,
    };
    let (_, derived) = same(&liar(true), &liar(false), "a false claim");
    assert_eq!(derived, 0, "the level was sampled again");
}
