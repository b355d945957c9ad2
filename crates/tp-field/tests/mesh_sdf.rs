//! MeshSdf against brute force and independent oracles.

use tp_field::exec::{Cancel, Exec};
use tp_field::mesh_sdf::segment_crosses_triangle;
use tp_field::testing::{check, mesh_distance, triangle_distance, Conformance, Rng};
use tp_field::{
    shapes, Aabb, DVec3, Mesh, MeshSdf, ScalarField, SdfOptions, SignMethod, SignMode, Surface,
};

/// Exact winding number by summing signed solid angles (computed here with
/// the l'Huilier-free atan formula written out independently).
fn brute_winding(m: &Mesh, p: DVec3) -> f64 {
    let mut total = 0.0;
    for [a, b, c] in m.triangle_positions() {
        let (x, y, z) = (a - p, b - p, c - p);
        let num = x.dot(y.cross(z));
        let den = x.length() * y.length() * z.length()
            + x.dot(y) * z.length()
            + y.dot(z) * x.length()
            + z.dot(x) * y.length();
        total += 2.0 * num.atan2(den);
    }
    total / (4.0 * std::f64::consts::PI)
}

/// The signed distance to `m` with the sign mode `mode`.
fn sdf_with(m: &Mesh, mode: SignMode) -> MeshSdf {
    MeshSdf::with_options(
        m,
        &SdfOptions {
            sign: mode,
            ..Default::default()
        },
    )
    .unwrap()
}

fn closed_meshes() -> Vec<(&'static str, Mesh)> {
    vec![
        ("sphere", shapes::uv_sphere(1.0, 24, 12)),
        ("torus", shapes::torus(1.0, 0.3, 32, 16)),
        ("genus3", shapes::holed_plate(3, 0.5)),
        ("two-cubes", shapes::two_cubes()),
        (
            "hollow",
            shapes::voxels([3, 3, 3], 0.5, |i, j, k| (i, j, k) != (1, 1, 1)),
        ),
    ]
}

fn queries(m: &Mesh, rng: &mut Rng, n: usize) -> Vec<DVec3> {
    let b = m.bounds();
    let near = b.padded(0.05 * b.diagonal());
    let far = b.padded(3.0 * b.diagonal());
    (0..n)
        .map(|i| {
            if i % 4 == 0 {
                rng.point_in(&far)
            } else {
                rng.point_in(&near)
            }
        })
        .collect()
}

#[test]
fn distances_match_brute_force() {
    let mut rng = Rng::new(1);
    for (name, m) in closed_meshes() {
        let sdf = MeshSdf::new(&m).unwrap();
        assert_eq!(sdf.sign_method(), SignMethod::Pseudonormal, "{name}");
        assert!(sdf.warning().is_none());
        for p in queries(&m, &mut rng, 1500) {
            let (ours, brute) = (sdf.unsigned_distance(p), mesh_distance(&m, p));
            assert!(
                (ours - brute).abs() <= 1e-12 * brute.max(1e-300),
                "{name} at {p}: {ours} vs {brute}"
            );
            assert_eq!(sdf.value(p).abs(), ours);
        }
    }
}

#[test]
fn signs_match_exact_winding_number() {
    let mut rng = Rng::new(2);
    for (name, m) in closed_meshes() {
        for mode in [SignMode::Pseudonormal, SignMode::WindingNumber] {
            let sdf = sdf_with(&m, mode);
            for p in queries(&m, &mut rng, 1000) {
                let v = sdf.value(p);
                if v.abs() < 1e-9 {
                    continue;
                }
                let inside = brute_winding(&m, p) > 0.5;
                assert_eq!(v < 0.0, inside, "{name} {mode:?} at {p}: {v}");
            }
        }
    }
}

/// Brute-force self-intersection oracle: some edge of one triangle crosses
/// the other's interior strictly (segment-triangle test of the library's
/// crossing predicate is not used; this is plain floating point with a
/// margin, enough for the well-separated cases below).
fn brute_self_intersects(m: &Mesh) -> bool {
    let tris: Vec<[DVec3; 3]> = m.triangle_positions().collect();
    let pierces = |p: DVec3, q: DVec3, t: &[DVec3; 3]| {
        let n = (t[1] - t[0]).cross(t[2] - t[0]);
        let (dp, dq) = (n.dot(p - t[0]), n.dot(q - t[0]));
        if dp * dq >= 0.0 {
            return false;
        }
        let x = p + (q - p) * (dp / (dp - dq));
        (0..3).all(|i| (t[(i + 1) % 3] - t[i]).cross(x - t[i]).dot(n) > 1e-9)
    };
    tris.iter().enumerate().any(|(i, t)| {
        tris.iter()
            .enumerate()
            .any(|(j, s)| i != j && (0..3).any(|k| pierces(s[k], s[(k + 1) % 3], t)))
    })
}

#[test]
fn self_intersecting_meshes_use_the_winding_number_with_a_warning() {
    // Two closed cubes overlapping: a closed oriented manifold
    // combinatorially, but not the boundary of a solid.
    let a = shapes::cuboid(DVec3::ONE);
    let b = shapes::cuboid(DVec3::ONE)
        .transformed(&tp_field::DAffine3::from_translation(DVec3::new(
            0.5, 0.3, 0.2,
        )))
        .unwrap();
    let mut both = a.clone();
    both.append(&b).unwrap();
    assert!(both.report().is_closed_manifold());
    assert!(brute_self_intersects(&both));
    let sdf = MeshSdf::new(&both).unwrap();
    assert_eq!(sdf.sign_method(), SignMethod::WindingNumber);
    assert!(!sdf.self_intersections().is_empty());
    assert!(
        matches!(sdf.warning(), Some(tp_field::Warning::SelfIntersecting { pairs, .. }) if *pairs > 0),
        "{:?}",
        sdf.warning()
    );
    // Inside the overlap (winding number 2) and inside either cube alone.
    assert!(sdf.value(DVec3::new(0.25, 0.15, 0.1)) < 0.0);
    assert!(sdf.value(DVec3::new(-0.4, -0.4, -0.4)) < 0.0);
    assert!(sdf.value(DVec3::new(0.9, 0.7, 0.6)) < 0.0);
    assert!(sdf.value(DVec3::splat(2.0)) > 0.0);
    // Disjoint cubes, touching none: pseudonormals, no warning; and every
    // generated closed mesh agrees with the brute-force oracle.
    for (name, m) in closed_meshes() {
        let sdf = MeshSdf::new(&m).unwrap();
        assert_eq!(
            sdf.self_intersections().is_empty(),
            !brute_self_intersects(&m),
            "{name}"
        );
        assert_eq!(sdf.sign_method(), SignMethod::Pseudonormal, "{name}");
    }
    // Forcing pseudonormals keeps them (the caller's choice).
    let forced = MeshSdf::with_options(
        &both,
        &SdfOptions {
            sign: SignMode::Pseudonormal,
            ..SdfOptions::default()
        },
    )
    .unwrap();
    assert_eq!(forced.sign_method(), SignMethod::Pseudonormal);
    // Only a mesh verified to bound a solid claims that its sign is the
    // parity of its crossings.
    assert!(!sdf.sign_is_crossing_parity());
    assert!(!forced.sign_is_crossing_parity());
}

/// A verified solid's sign is the parity of its crossings: along random
/// segments, the brute-force count of crossed triangles (exact
/// predicates) is odd exactly when the ends' signs differ; meshes that are
/// not verified solids do not claim it.
#[test]
fn verified_solids_sign_by_crossing_parity() {
    let mut rng = Rng::new(23);
    for (name, m) in closed_meshes() {
        let sdf = MeshSdf::new(&m).unwrap();
        assert!(sdf.sign_is_crossing_parity(), "{name}");
        let b = m.bounds().padded(0.3);
        let (mut odd, mut checked) = (0, 0);
        for _ in 0..300 {
            let point = |rng: &mut Rng| {
                DVec3::new(
                    b.min.x + rng.f64() * b.size().x,
                    b.min.y + rng.f64() * b.size().y,
                    b.min.z + rng.f64() * b.size().z,
                )
            };
            let (a, c) = (point(&mut rng), point(&mut rng));
            let mut count = 0;
            let mut resolved = true;
            for t in m.triangles() {
                let t = t.map(|i| m.positions()[i as usize]);
                match segment_crosses_triangle(a, c, &t) {
                    Some(true) => count += 1,
                    Some(false) => {}
                    None => resolved = false,
                }
            }
            if !resolved {
                continue;
            }
            checked += 1;
            odd += count % 2;
            assert_eq!(
                count % 2 == 1,
                (sdf.value(a) < 0.0) != (sdf.value(c) < 0.0),
                "{name}: {a} -> {c}"
            );
        }
        assert!(checked > 250 && odd > 20, "{name}: {odd} of {checked}");
    }
    for sign in [SignMode::Pseudonormal, SignMode::WindingNumber] {
        let m = shapes::torus(1.0, 0.3, 32, 16);
        let sdf = MeshSdf::with_options(
            &m,
            &SdfOptions {
                sign,
                ..SdfOptions::default()
            },
        )
        .unwrap();
        assert!(!sdf.sign_is_crossing_parity(), "{sign:?}");
    }
}

#[test]
fn open_meshes_use_the_winding_number_with_a_warning() {
    // A sphere with a few triangles removed: inside is still inside.
    let (p, t) = shapes::uv_sphere(1.0, 32, 16).into_parts();
    let holed = Mesh::new(p, t[3..].to_vec()).unwrap();
    let sdf = MeshSdf::new(&holed).unwrap();
    assert_eq!(sdf.sign_method(), SignMethod::WindingNumber);
    assert!(!sdf.sign_is_crossing_parity());
    assert!(
        matches!(
            sdf.warning(),
            Some(tp_field::Warning::NotClosedManifold { boundary_edges, .. }) if *boundary_edges > 0
        ),
        "{:?}",
        sdf.warning()
    );
    assert!(sdf.value(DVec3::ZERO) < 0.0);
    assert!(sdf.value(DVec3::new(0.0, 0.5, -0.3)) < 0.0);
    assert!(sdf.value(DVec3::splat(1.0)) > 0.0);
    let mut rng = Rng::new(3);
    for q in queries(&holed, &mut rng, 500) {
        let v = sdf.value(q);
        let w = brute_winding(&holed, q);
        if v.abs() > 1e-6 && (w - 0.5).abs() > 1e-6 {
            assert_eq!(v < 0.0, w > 0.5, "at {q}: {v}, w {w}");
        }
    }
}

#[test]
fn conformance_suite() {
    let m = shapes::torus(1.0, 0.3, 48, 24);
    let sdf = MeshSdf::new(&m).unwrap();
    let mut c = Conformance::new(Aabb::new(DVec3::splat(-1.6), DVec3::splat(1.6)));
    c.inside = vec![DVec3::new(1.0, 0.0, 0.0)];
    c.outside = vec![DVec3::ZERO, DVec3::new(0.0, 0.0, 0.5)];
    c.boxes = 1000;
    let r = check(&sdf, &c).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        r.piece_crossings > 0
            && r.parity_segments > 1000
            && r.octant_crossings > 0
            && r.gradients > 100
            && r.surfaceless_boxes > 0,
        "{r:?}"
    );
    // A union of the mesh alone (a union's restriction to one operand)
    // claims parity too, and honours it.
    let alone = tp_field::Union::new(vec![std::sync::Arc::new(sdf) as tp_field::Field]).unwrap();
    assert!(alone.sign_is_crossing_parity());
    let r = check(&alone, &c).unwrap_or_else(|e| panic!("{e}"));
    assert!(r.parity_segments > 1000, "{r:?}");
}

/// Number of points where the segment's line enters or leaves a convex
/// solid, strictly inside the segment: clip the parameter interval against
/// each face plane (the oracle for convex meshes).
fn convex_crossings(m: &Mesh, a: DVec3, b: DVec3) -> usize {
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    let d = b - a;
    for [p, q, r] in m.triangle_positions() {
        let n = (q - p).cross(r - p);
        let (num, den) = (-(a - p).dot(n), d.dot(n));
        if den == 0.0 {
            if num < 0.0 {
                return 0;
            }
        } else if den > 0.0 {
            t1 = t1.min(num / den);
        } else {
            t0 = t0.max(num / den);
        }
    }
    if t0 >= t1 {
        return 0;
    }
    [t0, t1].iter().filter(|&&t| t > 0.0 && t < 1.0).count()
}

#[test]
fn crossings_on_convex_meshes_match_clipping() {
    let cube = shapes::cuboid(DVec3::new(1.0, 1.3, 0.7));
    let sphere = shapes::uv_sphere(1.0, 12, 6);
    let mut rng = Rng::new(4);
    for m in [cube, sphere] {
        let sdf = MeshSdf::new(&m).unwrap();
        let region = m.bounds().padded(0.5);
        for _ in 0..3000 {
            let (a, b) = (rng.point_in(&region), rng.point_in(&region));
            assert_eq!(
                sdf.count_crossings(a, b),
                Some(convex_crossings(&m, a, b)),
                "{a} {b}"
            );
        }
    }
}

#[test]
fn crossings_through_vertices_and_edges_are_counted_once() {
    for m in [
        shapes::cuboid(DVec3::ONE),
        shapes::uv_sphere(1.0, 8, 4),
        shapes::torus(1.0, 0.4, 8, 6),
    ] {
        let sdf = MeshSdf::new(&m).unwrap();
        let inside = |p: DVec3| sdf.value(p) < 0.0;
        // From points near each vertex and edge midpoint, through it, far out.
        let mut targets: Vec<DVec3> = m.positions().to_vec();
        for t in m.triangles() {
            for k in 0..3 {
                targets.push(
                    0.5 * (m.positions()[t[k] as usize] + m.positions()[t[(k + 1) % 3] as usize]),
                );
            }
        }
        let center = m.bounds().center();
        let mut checked = 0;
        for v in targets {
            // A segment through v from a point just inside to one outside,
            // in a direction not in any face plane.
            let dir = (v - center + DVec3::new(1e-3, 2e-3, 3e-3)).normalize();
            let (a, b) = (v - 0.05 * dir, v + 0.05 * dir);
            if inside(a) == inside(b) {
                continue;
            }
            assert_eq!(sdf.count_crossings(a, b), Some(1), "through {v}");
            checked += 1;
        }
        assert!(checked > 0);
    }
    // A segment lying along an edge of the cube is in a face plane (exactly,
    // the coordinates being dyadic): unresolved, not guessed.
    let cube = shapes::cuboid(DVec3::ONE);
    let sdf = MeshSdf::new(&cube).unwrap();
    let (p, q) = (DVec3::new(-0.75, -0.5, -0.5), DVec3::new(0.75, -0.5, -0.5));
    assert_eq!(sdf.count_crossings(p, q), None);
    // Through the middle of a face diagonal and out the far side: generic.
    assert_eq!(
        sdf.count_crossings(
            DVec3::new(-0.25, -0.25, -2.0),
            DVec3::new(-0.25, -0.25, 2.0)
        ),
        Some(2)
    );
}

#[test]
fn crossing_parity_matches_winding_on_curved_meshes() {
    let mut rng = Rng::new(5);
    for (name, m) in closed_meshes() {
        let sdf = MeshSdf::new(&m).unwrap();
        let region = m.bounds().padded(0.2);
        for _ in 0..1000 {
            let (a, b) = (rng.point_in(&region), rng.point_in(&region));
            let (wa, wb) = (brute_winding(&m, a) > 0.5, brute_winding(&m, b) > 0.5);
            let n = sdf
                .count_crossings(a, b)
                .expect("random segments are generic");
            assert_eq!(n % 2 == 1, wa != wb, "{name}: {a} {b}");
            // Brute force over all triangles agrees with the hierarchy.
            let brute = m
                .triangle_positions()
                .filter(|t| segment_crosses_triangle(a, b, t) == Some(true))
                .count();
            assert_eq!(n, brute);
        }
    }
}

/// `crossing_point` against brute force: a point exactly when one triangle
/// crosses the segment, on that triangle and on the segment.
#[test]
fn crossing_points_match_brute_force() {
    let mut rng = Rng::new(11);
    for (name, m) in closed_meshes() {
        let sdf = MeshSdf::new(&m).unwrap();
        let region = m.bounds().padded(0.2);
        let mut found = 0;
        for i in 0..2000 {
            let a = rng.point_in(&region);
            // Short segments too, as the octree's edges are.
            let b = if i % 2 == 0 {
                rng.point_in(&region)
            } else {
                a + 0.1 * (rng.point_in(&region) - a)
            };
            let crossed: Vec<[DVec3; 3]> = m
                .triangle_positions()
                .filter(|t| segment_crosses_triangle(a, b, t) == Some(true))
                .collect();
            match sdf.crossing_point(a, b) {
                Some(p) => {
                    found += 1;
                    assert_eq!(crossed.len(), 1, "{name}: {a} {b}");
                    let d = triangle_distance(p, crossed[0][0], crossed[0][1], crossed[0][2]);
                    assert!(d <= 1e-12 * (1.0 + a.distance(b)), "{name}: {p} is {d} off");
                    let on = (p - a).cross(b - a).length() / a.distance(b);
                    assert!(
                        on <= 1e-12 * (1.0 + a.length()),
                        "{name}: {p} is {on} off the segment"
                    );
                }
                None => assert_ne!(crossed.len(), 1, "{name}: {a} {b} crosses once"),
            }
        }
        assert!(found > 100, "{name}: only {found} single crossings");
    }
}

#[test]
fn grid_sampling_is_deterministic_and_exact() {
    let m = shapes::holed_plate(2, 0.5);
    let sdf = MeshSdf::new(&m).unwrap();
    let dims = [23, 17, 9];
    let origin = m.bounds().min - DVec3::splat(0.2);
    let h = 0.1;
    let run = |threads: usize| {
        let exec = Exec::with_threads(threads).unwrap();
        sdf.sample_grid(origin, h, dims, &exec).unwrap()
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one, two);
    for (i, &v) in one.iter().enumerate() {
        let p = origin
            + h * DVec3::new(
                (i % 23) as f64,
                ((i / 23) % 17) as f64,
                (i / (23 * 17)) as f64,
            );
        assert_eq!(v, sdf.value(p), "grid point {i}");
    }
    let cancelled = Cancel::new();
    cancelled.cancel();
    let exec = Exec::new().with_cancel(cancelled);
    assert!(
        sdf.sample_grid(origin, h, dims, &exec).is_none(),
        "cancelled"
    );
}

/// Grid sampling (packets of eight samples, winding numbers carried from
/// sample to sample by signed crossings on closed meshes) against brute
/// force: exact distances, and signs of the exact winding number, for both
/// sign modes on closed meshes, overlapping cubes (winding number 2 in the
/// overlap) and an open mesh; each sample equals the point evaluation.
#[test]
fn grid_samples_match_brute_force_in_both_sign_modes() {
    let overlapping = {
        let mut a = shapes::cuboid(DVec3::ONE);
        let b = shapes::cuboid(DVec3::ONE)
            .transformed(&tp_field::DAffine3::from_translation(DVec3::new(
                0.5, 0.3, 0.2,
            )))
            .unwrap();
        a.append(&b).unwrap();
        a
    };
    let open = {
        let (p, t) = shapes::uv_sphere(1.0, 16, 8).into_parts();
        Mesh::new(p, t[3..].to_vec()).unwrap()
    };
    let mut cases = closed_meshes();
    cases.push(("overlapping-cubes", overlapping));
    cases.push(("open-sphere", open));
    for (name, m) in cases {
        let closed = m.report().is_closed_manifold();
        let b = m.bounds();
        // Spacing and origin off any mesh coordinate; odd dimensions leave
        // partial packets at every border.
        let h = b.diagonal() / 13.7;
        let origin = b.min - DVec3::new(0.31, 0.17, 0.23) * h;
        let dims = [
            ((b.max.x - origin.x) / h) as usize + 2,
            ((b.max.y - origin.y) / h) as usize + 2,
            ((b.max.z - origin.z) / h) as usize + 3,
        ];
        for mode in [SignMode::WindingNumber, SignMode::Pseudonormal] {
            if mode == SignMode::Pseudonormal && (!closed || name == "overlapping-cubes") {
                continue;
            }
            let sdf = sdf_with(&m, mode);
            let grid = sdf.sample_grid(origin, h, dims, &Exec::new()).unwrap();
            let [nx, ny, _] = dims;
            for (i, &v) in grid.iter().enumerate() {
                let p = origin
                    + h * DVec3::new(
                        (i % nx) as f64,
                        ((i / nx) % ny) as f64,
                        (i / (nx * ny)) as f64,
                    );
                let brute = mesh_distance(&m, p);
                assert!(
                    (v.abs() - brute).abs() <= 1e-12 * brute.max(1e-300),
                    "{name} {mode:?} sample {i}: {v} vs {brute}"
                );
                assert_eq!(v, sdf.value(p), "{name} {mode:?} sample {i}");
                let w = brute_winding(&m, p);
                if v.abs() > 1e-9 && (w - 0.5).abs() > 1e-6 {
                    assert_eq!(v < 0.0, w > 0.5, "{name} {mode:?} sample {i}: {v}, w {w}");
                }
            }
        }
    }
}

#[test]
fn csg_of_mesh_and_primitives_conforms() {
    use std::sync::Arc;
    use tp_field::{Cylinder, Difference, Field, Sphere, Union};
    let cube: Field = Arc::new(MeshSdf::new(&shapes::cuboid(DVec3::splat(1.2))).unwrap());
    let drill: Field = Arc::new(Cylinder {
        radius: 0.3,
        height: 2.0,
    });
    let ball: Field = Arc::new(Sphere { radius: 0.5 });
    let part = Union::new(vec![
        Arc::new(Difference::new(cube, vec![drill]).unwrap()),
        ball,
    ])
    .unwrap();
    let mut c = Conformance::new(Aabb::new(DVec3::splat(-1.0), DVec3::splat(1.0)));
    c.inside = vec![DVec3::new(0.5, 0.5, 0.0), DVec3::ZERO];
    c.outside = vec![DVec3::new(0.0, 0.0, 0.58), DVec3::splat(0.9)];
    c.boxes = 800;
    let r = check(&part, &c).unwrap_or_else(|e| panic!("{e}"));
    assert!(r.piece_crossings > 0, "{r:?}");
}

/// Meshes and points with coordinates up to `f32::MAX` (a "cut-away" box
/// of an exported CAD part at +-3.4e38): the packet paths (`values`,
/// `sample_grid`) give what one point at a time gives, with the right
/// sign, instead of overflowing their `f32` lanes.
#[test]
fn coordinates_near_the_f32_limit_are_answered_exactly() {
    for half in [3.4e38, 1e30, 1e19, 1.0] {
        let sdf = MeshSdf::new(&shapes::cuboid(DVec3::splat(2.0 * half))).unwrap();
        let mut rng = Rng::new(3);
        let points: Vec<DVec3> = (0..64)
            .map(|_| half * rng.point_in(&Aabb::new(DVec3::splat(-1.5), DVec3::splat(1.5))))
            .chain([
                DVec3::splat(0.25 * half),
                DVec3::splat(1e30),
                DVec3::splat(-3e38),
            ])
            .collect();
        let mut batch = vec![0.0; points.len()];
        sdf.values(&points, &mut batch);
        for (p, v) in points.iter().zip(&batch) {
            assert_eq!(*v, sdf.value(*p), "half {half} at {p}");
            let inside = p.abs().max_element() < half;
            assert_eq!(*v < 0.0, inside, "half {half} at {p}: {v}");
        }
        let (origin, h) = (DVec3::splat(-1.25 * half), 0.5 * half);
        let grid = sdf.sample_grid(origin, h, [6, 5, 4], &Exec::new()).unwrap();
        for (i, v) in grid.iter().enumerate() {
            let p = origin + h * DVec3::new((i % 6) as f64, ((i / 6) % 5) as f64, (i / 30) as f64);
            assert_eq!(*v, sdf.value(p), "half {half}, grid point {i}");
        }
    }
}

/// Shells that do not nest as a solid's (a winding number other than 0 or
/// 1 somewhere) take the winding-number sign with a warning; cavities and
/// parts inside cavities keep the pseudonormals. The windings are known by
/// construction: each case lists its cubes (centre, half size, outward).
#[test]
fn nested_shells_take_the_winding_number() {
    let cube = |c: DVec3, h: f64, outward: bool| {
        let mut m = shapes::cuboid(DVec3::splat(2.0 * h))
            .transformed(&tp_field::DAffine3::from_translation(c))
            .unwrap();
        if !outward {
            m.flip();
        }
        m
    };
    let o = DVec3::ZERO;
    let far = DVec3::new(5.0, 0.0, 0.0);
    // (name, cubes, the winding number expected in the warning (None: no
    // warning), points with their expected sign as a solid of winding >= 1).
    type Case = (&'static str, Vec<(DVec3, f64, bool)>, Option<i64>);
    let cases: [Case; 5] = [
        (
            "part in part",
            vec![(o, 1.0, true), (o, 0.5, true)],
            Some(2),
        ),
        ("cavity", vec![(o, 1.0, true), (o, 0.5, false)], None),
        (
            "part in cavity",
            vec![(o, 1.0, true), (o, 0.6, false), (o, 0.3, true)],
            None,
        ),
        ("apart", vec![(o, 1.0, true), (far, 0.5, true)], None),
        (
            "one turned",
            vec![(o, 1.0, true), (far, 0.5, false)],
            Some(-1),
        ),
    ];
    for (name, cubes, expected) in cases {
        let mut mesh = Mesh::empty();
        for &(c, h, outward) in &cubes {
            mesh.append(&cube(c, h, outward)).unwrap();
        }
        assert!(mesh.report().is_closed_manifold(), "{name}");
        let sdf = MeshSdf::new(&mesh).unwrap();
        match expected {
            Some(w) => {
                assert_eq!(sdf.sign_method(), SignMethod::WindingNumber, "{name}");
                assert!(
                    matches!(sdf.warning(), Some(tp_field::Warning::NestedShells { winding, .. }) if *winding == w),
                    "{name}: {:?}",
                    sdf.warning()
                );
            }
            None => {
                assert_eq!(sdf.sign_method(), SignMethod::Pseudonormal, "{name}");
                assert!(sdf.warning().is_none(), "{name}: {:?}", sdf.warning());
            }
        }
        // The sign at points off every shell is the winding number's,
        // counted here from the cubes (inside a cube: +1 if outward, -1 if
        // not).
        for p in [o, DVec3::splat(0.45), DVec3::splat(0.75), far, far + 0.7] {
            let w: i32 = cubes
                .iter()
                .filter(|(c, h, _)| ((p - *c).abs() - DVec3::splat(*h)).max_element() < 0.0)
                .map(|&(_, _, outward)| if outward { 1 } else { -1 })
                .sum();
            assert_eq!(sdf.value(p) < 0.0, w >= 1, "{name} at {p}");
        }
    }
}
