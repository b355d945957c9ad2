//! Certified simplification (issue 20, first part), judged from outside
//! the collapses: the input's own topology report, a brute-force two-sided
//! Hausdorff distance sampled on both surfaces, and an all-pairs exact
//! self-intersection test of the output.

use tp_ops::tp_field::testing::{mesh_distance, Rng};
use tp_ops::tp_field::tp_mesh::selfx::triangles_intersect;
use tp_ops::tp_field::{shapes, DAffine3, DVec3, Mesh};
use tp_ops::{simplify, Options, Simplified, Target};

/// Points on every triangle of `m`: its corners, edge midpoints, centroid
/// and `extra` random points.
fn samples(m: &Mesh, extra: usize, rng: &mut Rng) -> Vec<DVec3> {
    let mut out = Vec::new();
    for [a, b, c] in m.triangle_positions() {
        out.extend([a, b, c, (a + b) / 2.0, (b + c) / 2.0, (c + a) / 2.0]);
        out.push((a + b + c) / 3.0);
        for _ in 0..extra {
            let (mut u, mut v) = (rng.f64(), rng.f64());
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            out.push(a + u * (b - a) + v * (c - a));
        }
    }
    out
}

/// The largest distance, by brute force, from sampled points of `a` to
/// `b`, and back.
fn sampled_hausdorff(a: &Mesh, b: &Mesh) -> (f64, f64) {
    let mut rng = Rng::new(7);
    let one = |x: &Mesh, y: &Mesh, rng: &mut Rng| {
        samples(x, 3, rng)
            .iter()
            .map(|&p| mesh_distance(y, p))
            .fold(0.0, f64::max)
    };
    (one(a, b, &mut rng), one(b, a, &mut rng))
}

/// Every pair of triangles of `m` tested exactly: the count that meet
/// other than along shared vertices and edges.
fn self_intersections(m: &Mesh) -> usize {
    let t: Vec<[DVec3; 3]> = m.triangle_positions().collect();
    let mut n = 0;
    for i in 0..t.len() {
        for j in i + 1..t.len() {
            if triangles_intersect(&t[i], &t[j]) {
                n += 1;
            }
        }
    }
    n
}

/// A remeshing as a simplification, for [`check`].
fn as_simplified(r: &tp_ops::Remeshed) -> Simplified {
    Simplified {
        mesh: r.mesh.clone(),
        certificate: r.certificate.clone(),
        input: r.input.clone(),
        repaired: r.repaired,
        quality: r.quality.clone(),
        target_reached: true,
    }
}

/// The claims of a certified result, checked from outside.
fn check(input: &Mesh, s: &Simplified) {
    let c = &s.certificate;
    assert!(c.certified, "{:?}", c.problems);
    let (r, i) = (s.mesh.report(), input.report());
    assert!(r.is_closed_manifold(), "{r:?}");
    assert_eq!(r.components.len(), i.components.len());
    assert_eq!(r.genus, i.genus);
    assert_eq!(self_intersections(&s.mesh), 0);
    let (out_in, in_out) = sampled_hausdorff(&s.mesh, input);
    assert!(
        out_in <= c.hausdorff_bound && in_out <= c.hausdorff_bound,
        "sampled {out_in} and {in_out} against the bound {}",
        c.hausdorff_bound
    );
    assert!(
        c.hausdorff_bound <= c.eps,
        "{} > {}",
        c.hausdorff_bound,
        c.eps
    );
}

#[test]
fn a_torus_simplified_within_a_tolerance_keeps_its_genus_and_bound() {
    let torus = shapes::torus(1.0, 0.3, 64, 24);
    let s = simplify(&torus, "torus", Target::Tolerance, &Options::absolute(0.01)).unwrap();
    check(&torus, &s);
    assert!(!s.repaired);
    let n = s.mesh.triangle_count();
    assert!(
        n * 3 < torus.triangle_count(),
        "{n} of {}",
        torus.triangle_count()
    );
}

#[test]
fn a_ratio_target_is_reached_with_the_smallest_bound_on_the_way() {
    let sphere = shapes::uv_sphere(1.0, 48, 24);
    let s = simplify(
        &sphere,
        "sphere",
        Target::Ratio(0.25),
        &Options::relative(1.0 / 64.0),
    )
    .unwrap();
    check(&sphere, &s);
    assert!(s.target_reached);
    assert!(s.mesh.triangle_count() * 4 <= sphere.triangle_count());
    // A loose tolerance is not used up when the count comes first.
    assert!(s.certificate.hausdorff_bound < s.certificate.eps / 2.0);
}

/// Two tori linked through each other's hole, a hair apart where they
/// pass: the collapses must not let them touch, nor close either hole.
#[test]
fn linked_tori_stay_apart_and_keep_their_holes() {
    let a = shapes::torus(1.0, 0.25, 48, 16);
    let b = a
        .transformed(
            &(DAffine3::from_translation(DVec3::new(1.0, 0.0, 0.0))
                * DAffine3::from_rotation_x(std::f64::consts::FRAC_PI_2)),
        )
        .unwrap();
    let mut m = a.clone();
    m.append(&b).unwrap();
    let s = simplify(&m, "tori", Target::Ratio(0.02), &Options::absolute(0.2)).unwrap();
    check(&m, &s);
    assert_eq!(s.mesh.report().components.len(), 2);
    assert_eq!(s.mesh.report().genus, Some(2));
}

/// A mesh that bounds no solid by itself (two boxes through each other)
/// is made watertight through the octree first, with a warning, and the
/// bound covers both steps.
#[test]
fn a_self_intersecting_mesh_is_repaired_then_simplified() {
    let mut open = shapes::cuboid(DVec3::new(1.0, 0.6, 0.6));
    let b = shapes::cuboid(DVec3::new(0.6, 0.6, 1.0))
        .transformed(&DAffine3::from_translation(DVec3::new(0.2, 0.1, 0.1)))
        .unwrap();
    open.append(&b).unwrap();
    let s = simplify(
        &open,
        "boxes",
        Target::Tolerance,
        &Options::relative(1.0 / 16.0),
    )
    .unwrap();
    assert!(s.repaired);
    assert!(s.certificate.certified, "{:?}", s.certificate.problems);
    assert!(!s.certificate.warnings.is_empty());
    let r = s.mesh.report();
    assert!(r.is_closed_manifold(), "{r:?}");
    assert_eq!(self_intersections(&s.mesh), 0);
    assert!(s.certificate.hausdorff_bound <= s.certificate.eps);
    assert_eq!(r.components.len(), 1);
    assert_eq!(r.genus, Some(0));
}

#[test]
fn bad_targets_are_refused() {
    let cube = shapes::cuboid(DVec3::ONE);
    assert!(simplify(&cube, "cube", Target::Ratio(1.5), &Options::default()).is_err());
    assert!(simplify(&cube, "cube", Target::Tolerance, &Options::absolute(-1.0)).is_err());
    assert!(simplify(
        &Mesh::empty(),
        "nothing",
        Target::Tolerance,
        &Options::default()
    )
    .is_err());
}

/// A cube is twelve triangles already: nothing to collapse without
/// leaving it, at any tolerance below its size.
#[test]
fn a_cube_stays_a_cube() {
    let cube = shapes::cuboid(DVec3::ONE);
    let s = simplify(&cube, "cube", Target::Tolerance, &Options::absolute(0.05)).unwrap();
    check(&cube, &s);
    assert_eq!(s.mesh.triangle_count(), 12);
}

/// A sphere with one vertex pulled out into a spike five tolerances long:
/// the output may not cut the spike off (the input must stay within the
/// bound of the output, not only the other way round).
#[test]
fn a_spike_longer_than_the_tolerance_is_kept() {
    let (positions, triangles) = shapes::uv_sphere(1.0, 32, 16).into_parts();
    let mut positions = positions;
    let tip = (0..positions.len())
        .min_by(|&a, &b| positions[a].z.abs().total_cmp(&positions[b].z.abs()))
        .unwrap();
    positions[tip] *= 1.1;
    let spiky = Mesh::new(positions.clone(), triangles).unwrap();
    let s = simplify(
        &spiky,
        "spike",
        Target::Ratio(0.05),
        &Options::absolute(0.02),
    )
    .unwrap();
    check(&spiky, &s);
    let gap = mesh_distance(&s.mesh, positions[tip]);
    assert!(
        gap <= s.certificate.hausdorff_bound,
        "the tip is {gap} from the output"
    );
}

/// The same mesh, bit for bit, on one thread and on two, for a clean
/// input and for one repaired through the octree.
#[test]
fn output_does_not_depend_on_threads() {
    use tp_ops::tp_field::exec::Exec;
    let torus = shapes::torus(1.0, 0.3, 48, 16);
    let mut boxes = shapes::cuboid(DVec3::ONE);
    boxes
        .append(
            &shapes::cuboid(DVec3::ONE)
                .transformed(&DAffine3::from_translation(DVec3::splat(0.4)))
                .unwrap(),
        )
        .unwrap();
    for (mesh, rel) in [(&torus, 64.0), (&boxes, 16.0)] {
        let run = |threads| {
            let options =
                Options::relative(1.0 / rel).with_exec(Exec::with_threads(threads).unwrap());
            simplify(mesh, "mesh", Target::Ratio(0.2), &options)
                .unwrap()
                .mesh
        };
        let (one, two) = (run(1), run(2));
        assert_eq!(one.triangles(), two.triangles());
        assert_eq!(one.positions(), two.positions());
    }
}

/// Remeshing a UV sphere (slivers at its poles) to its mean edge length:
/// certified as a simplification is, and its worst angles get better.
#[test]
fn remeshing_a_uv_sphere_improves_its_angles_and_keeps_the_certificate() {
    let sphere = shapes::uv_sphere(1.0, 48, 24);
    let before = sphere.quality();
    let r = tp_ops::remesh(
        &sphere,
        "sphere",
        &tp_ops::RemeshOptions::default(),
        &Options::relative(1.0 / 128.0),
    )
    .unwrap();
    let s = as_simplified(&r);
    check(&sphere, &s);
    assert_eq!(r.quality, r.mesh.quality());
    assert!(
        r.quality.min_angle > 2.0 * before.min_angle,
        "{:?} vs {before:?}",
        r.quality
    );
    assert!(
        r.quality.under_20 < before.under_20 / 2.0,
        "{:?} vs {before:?}",
        r.quality
    );
}

/// A cube's creases and corners are kept: every corner is still a vertex.
#[test]
fn remeshing_keeps_creases() {
    let cube = shapes::cuboid(DVec3::ONE);
    let options = tp_ops::RemeshOptions {
        edge_length: Some(0.2),
        ..Default::default()
    };
    let r = tp_ops::remesh(&cube, "cube", &options, &Options::absolute(0.1)).unwrap();
    assert!(r.certificate.certified, "{:?}", r.certificate.problems);
    assert!(r.mesh.triangle_count() > 100, "{}", r.mesh.triangle_count());
    for corner in cube.positions() {
        assert!(r.mesh.positions().contains(corner), "{corner} lost");
    }
    // The output passes through every point of the cube's twelve edges:
    // no crease is cut off (a chamfer would miss them).
    for a in cube.positions() {
        for b in cube.positions() {
            if (*a - *b).abs().element_sum() == 1.0 {
                for k in 1..10 {
                    let p = a.lerp(*b, f64::from(k) / 10.0);
                    assert!(mesh_distance(&r.mesh, p) < 1e-12, "{p} is off the output");
                }
            }
        }
    }
    assert_eq!(self_intersections(&r.mesh), 0);
    let (a, b) = sampled_hausdorff(&r.mesh, &cube);
    assert!(a <= r.certificate.hausdorff_bound && b <= r.certificate.hausdorff_bound);
}

/// The sharp triangles the rounds leave are mended: a long thin torus
/// (five rounds) and a UV sphere (one round) reach 25 degrees everywhere,
/// which they do not without the mending pass, and the outside checks of a
/// simplification hold.
#[test]
fn remeshing_mends_the_sharp_triangles_left() {
    let cases = [
        (shapes::torus(1.0, 0.4, 96, 8), 5),
        (shapes::uv_sphere(1.0, 48, 24), 1),
    ];
    let worst = |m: &Mesh| {
        m.triangle_positions()
            .flat_map(|t| tp_ops::tp_field::tp_mesh::corner_angles(&t))
            .fold(f64::INFINITY, f64::min)
    };
    for (mesh, iterations) in cases {
        let run = |min_angle: f64| {
            let options = tp_ops::RemeshOptions {
                min_angle,
                iterations,
                ..Default::default()
            };
            tp_ops::remesh(&mesh, "mesh", &options, &Options::relative(1.0 / 64.0)).unwrap()
        };
        let (plain, mended) = (run(0.0), run(30.0));
        check(&mesh, &as_simplified(&mended));
        assert!(worst(&mended.mesh) >= 25.0, "{:?}", mended.quality);
        assert!(worst(&plain.mesh) < 25.0, "{:?}", plain.quality);
    }
}

/// The mean length of the edges of `m` whose midpoints satisfy `at`.
fn mean_edge_where(m: &Mesh, at: impl Fn(DVec3) -> bool) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for t in m.triangle_positions() {
        for i in 0..3 {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            if at((a + b) * 0.5) {
                sum += a.distance(b);
                n += 1;
            }
        }
    }
    assert!(n > 0);
    sum / n as f64
}

/// An ellipsoid 4 x 1 x 1 bends four times as sharply at its tips as
/// around its middle: remeshed by curvature, the tips get the shorter
/// edges (half as long for chords of one error), with the certificate's
/// claims; remeshed uniformly, they do not.
#[test]
fn adaptive_remeshing_follows_the_curvature() {
    let ellipsoid = shapes::uv_sphere(1.0, 48, 24)
        .transformed(&DAffine3::from_scale(DVec3::new(2.0, 0.5, 0.5)))
        .unwrap();
    let ratio = |adaptive: bool| {
        let options = tp_ops::RemeshOptions {
            adaptive,
            edge_length: Some(0.2),
            ..Default::default()
        };
        let r = tp_ops::remesh(
            &ellipsoid,
            "ellipsoid",
            &options,
            &Options::relative(1.0 / 128.0),
        )
        .unwrap();
        let s = as_simplified(&r);
        check(&ellipsoid, &s);
        let tips = mean_edge_where(&r.mesh, |p| p.x.abs() > 1.8);
        let middle = mean_edge_where(&r.mesh, |p| p.x.abs() < 0.5);
        (tips / middle, r.mesh.triangle_count())
    };
    let (adaptive, n_adaptive) = ratio(true);
    let (uniform, n_uniform) = ratio(false);
    assert!(adaptive < 0.75, "tips' edges {adaptive} of the middle's");
    assert!(
        uniform > 0.85,
        "uniform: tips' edges {uniform} of the middle's"
    );
    eprintln!("adaptive {adaptive} ({n_adaptive} triangles), uniform {uniform} ({n_uniform})");
}
