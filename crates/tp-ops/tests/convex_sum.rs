//! Minkowski sums and differences with a convex polytope (ADR 0013,
//! `tp_field::PolytopeSum`), judged
//! by oracles the code did not produce: convex + convex against the hull of
//! the pairwise vertex sums computed here by brute force (its supporting
//! planes from every triple of points), both ways within the certified
//! bound; a square ring plus cubes smaller and larger than its hole
//! (genus 1, genus 0) with the exact volume of a union of boxes counted on
//! the grid the coordinates lie on; a tool away from the origin; a tool
//! of two overlapping convex parts against the union of two such hulls.

use tp_ops::tp_field::testing::{mesh_distance, random_convex, Rng};
use tp_ops::tp_field::{shapes, DAffine3, DQuat, DVec3};
use tp_ops::{certify, minkowski_mesh, MinkowskiOp, Options, Tool};

/// The supporting planes (unit normal, offset) of a point set, by brute
/// force over every triple.
fn supporting_planes(p: &[DVec3]) -> Vec<(DVec3, f64)> {
    let scale = p.iter().map(|q| q.abs().max_element()).fold(1.0, f64::max);
    let tol = 1e-12 * scale;
    let mut planes: Vec<(DVec3, f64)> = Vec::new();
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            for k in j + 1..p.len() {
                let n = (p[j] - p[i]).cross(p[k] - p[i]);
                if n.length() <= 1e-9 * scale * scale {
                    continue;
                }
                let n = n.normalize();
                let h = n.dot(p[i]);
                let above = p.iter().any(|q| n.dot(*q) - h > tol);
                let below = p.iter().any(|q| n.dot(*q) - h < -tol);
                let (n, h) = match (above, below) {
                    (false, _) => (n, h),
                    (true, false) => (-n, -h),
                    (true, true) => continue,
                };
                if !planes
                    .iter()
                    .any(|&(m, g)| m.dot(n) > 1.0 - 1e-12 && (g - h).abs() < tol)
                {
                    planes.push((n, h));
                }
            }
        }
    }
    planes
}

/// `max (n . q - h)`: the exact distance inside the polytope (negative),
/// a lower bound of it outside.
fn polytope_gap(planes: &[(DVec3, f64)], q: DVec3) -> f64 {
    planes
        .iter()
        .map(|&(n, h)| n.dot(q) - h)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// `count` random points on the facet of the hull of `points` in `plane`:
/// the points on it, mixed with random positive weights.
fn facet_points(points: &[DVec3], (n, d): (DVec3, f64), count: usize, rng: &mut Rng) -> Vec<DVec3> {
    let on: Vec<DVec3> = points
        .iter()
        .copied()
        .filter(|q| (n.dot(*q) - d).abs() < 1e-9)
        .collect();
    (0..count)
        .map(|_| {
            let w: Vec<f64> = on.iter().map(|_| rng.f64()).collect();
            let total: f64 = w.iter().sum();
            on.iter().zip(&w).map(|(&p, &x)| p * (x / total)).sum()
        })
        .collect()
}

/// Random convex A and B (B away from the origin, sometimes a turned box):
/// A + B certified as one component of genus 0, every output vertex
/// within the bound of the brute-force hull of the vertex sums (inside
/// its planes' reach), and points on that hull's facets within the bound
/// of the output.
#[test]
fn convex_plus_convex_is_the_hull_of_vertex_sums() {
    let mut rng = Rng::new(5);
    for case in 0..4 {
        let a = random_convex(&mut rng, 9, 1.0, DVec3::ZERO);
        let b = if case % 2 == 0 {
            random_convex(&mut rng, 7, 0.4, DVec3::new(2.0, -1.0, 0.5))
        } else {
            shapes::cuboid(DVec3::new(0.5, 0.3, 0.2))
                .transformed(&DAffine3::from_rotation_translation(
                    DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7),
                    DVec3::new(-1.5, 0.5, 2.0),
                ))
                .unwrap()
        };
        let tool = Tool::convex(&b).expect("convex");
        let out = certify(
            minkowski_mesh(&a, "a", &tool, MinkowskiOp::Sum).unwrap(),
            &Options::relative(1.0 / 64.0),
        )
        .unwrap();
        let cert = &out.certificate;
        assert!(cert.certified, "case {case}: {:?}", cert.problems);
        let t = &cert.topology;
        assert_eq!((t.components.len(), t.genus), (1, Some(0)), "case {case}");
        let sums: Vec<DVec3> = a
            .positions()
            .iter()
            .flat_map(|&p| b.positions().iter().map(move |&q| p + q))
            .collect();
        let planes = supporting_planes(&sums);
        let h = cert.hausdorff_bound;
        for &v in out.mesh.positions() {
            let g = polytope_gap(&planes, v);
            assert!(
                g.abs() <= h,
                "case {case}: vertex {v} off the hull by {g} > {h}"
            );
        }
        // Points on the hull's facets: the sums on each supporting plane,
        // mixed at random.
        for &plane in &planes {
            for q in facet_points(&sums, plane, 5, &mut rng) {
                let dist = mesh_distance(&out.mesh, q);
                assert!(dist <= h, "case {case}: hull point {q} at {dist} > {h}");
            }
        }
    }
}

/// Random convex A and a tool of two overlapping random convex parts away
/// from the origin: A + B is the union of the two brute-force hulls of the
/// vertex sums. Every output vertex is within the bound of that union's
/// boundary (inside no hull deeper than the bound, within every plane's
/// reach of one), and points on each hull's facets outside the other hull
/// (so on the union's boundary) are within the bound of the output.
#[test]
fn convex_plus_two_parts_is_the_union_of_two_hulls() {
    let mut rng = Rng::new(11);
    for case in 0..3 {
        let a = random_convex(&mut rng, 9, 1.0, DVec3::ZERO);
        let at = DVec3::new(1.5, -0.5, 0.8);
        let parts = [
            random_convex(&mut rng, 7, 0.4, at),
            random_convex(&mut rng, 7, 0.4, at + DVec3::new(0.5, 0.3, -0.2)),
        ];
        let mut b = parts[0].clone();
        b.append(&parts[1]).unwrap();
        let tool = Tool::of_mesh(&b).expect("two convex parts");
        let out = certify(
            minkowski_mesh(&a, "a", &tool, MinkowskiOp::Sum).unwrap(),
            &Options::relative(1.0 / 64.0),
        )
        .unwrap();
        let cert = &out.certificate;
        assert!(cert.certified, "case {case}: {:?}", cert.problems);
        let sums: Vec<Vec<DVec3>> = parts
            .iter()
            .map(|part| {
                a.positions()
                    .iter()
                    .flat_map(|&p| part.positions().iter().map(move |&q| p + q))
                    .collect()
            })
            .collect();
        let hulls: Vec<_> = sums.iter().map(|s| supporting_planes(s)).collect();
        let h = cert.hausdorff_bound;
        for &v in out.mesh.positions() {
            let g = hulls
                .iter()
                .map(|planes| polytope_gap(planes, v))
                .fold(f64::INFINITY, f64::min);
            assert!(
                g.abs() <= h,
                "case {case}: vertex {v} off the union by {g} > {h}"
            );
        }
        for (i, planes) in hulls.iter().enumerate() {
            let other = &hulls[1 - i];
            for &plane in planes {
                for q in facet_points(&sums[i], plane, 5, &mut rng) {
                    if polytope_gap(other, q) <= 0.0 {
                        continue;
                    }
                    let dist = mesh_distance(&out.mesh, q);
                    assert!(dist <= h, "case {case}: point {q} at {dist} > {h}");
                }
            }
        }
    }
}

/// The exact volume of the square ring (a 3 x 3 block of unit voxels
/// without its middle) plus the axis-aligned cube of side `s` centred at
/// the origin: the union of the voxels grown by s/2, counted on the grid of
/// every box coordinate.
fn ring_sum_volume(s: f64) -> f64 {
    let mut xs: Vec<f64> = (0..=3)
        .flat_map(|i| [f64::from(i) - s / 2.0, f64::from(i) + s / 2.0])
        .collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let boxes: Vec<(f64, f64, f64, f64)> = (0..3)
        .flat_map(|x| (0..3).map(move |y| (x, y)))
        .filter(|&(x, y)| !(x == 1 && y == 1))
        .map(|(x, y)| {
            (
                f64::from(x) - s / 2.0,
                f64::from(x) + 1.0 + s / 2.0,
                f64::from(y) - s / 2.0,
                f64::from(y) + 1.0 + s / 2.0,
            )
        })
        .collect();
    let mut area = 0.0;
    for i in 0..xs.len() - 1 {
        for j in 0..xs.len() - 1 {
            let (cx, cy) = (0.5 * (xs[i] + xs[i + 1]), 0.5 * (xs[j] + xs[j + 1]));
            if boxes
                .iter()
                .any(|&(x0, x1, y0, y1)| x0 < cx && cx < x1 && y0 < cy && cy < y1)
            {
                area += (xs[i + 1] - xs[i]) * (xs[j + 1] - xs[j]);
            }
        }
    }
    area * (1.0 + s)
}

/// The square ring plus a cube smaller than its hole keeps the hole
/// (genus 1), plus a larger one closes it (genus 0); the volumes are the
/// union of boxes. The cube centred off the origin moves the result.
#[test]
fn a_ring_plus_cubes_keeps_or_closes_its_hole() {
    let ring = shapes::voxels([3, 3, 1], 1.0, |x, y, _| !(x == 1 && y == 1));
    for (s, genus) in [(0.6, 1), (1.4, 0)] {
        let at = DVec3::new(0.25, -0.5, 3.0);
        let cube = shapes::cuboid(DVec3::splat(s))
            .transformed(&DAffine3::from_translation(at))
            .unwrap();
        let tool = Tool::convex(&cube).expect("convex");
        let out = certify(
            minkowski_mesh(&ring, "ring", &tool, MinkowskiOp::Sum).unwrap(),
            &Options::relative(1.0 / 64.0),
        )
        .unwrap();
        let cert = &out.certificate;
        assert!(cert.certified, "s {s}: {:?}", cert.problems);
        let t = &cert.topology;
        assert_eq!((t.components.len(), t.genus), (1, Some(genus)), "s {s}");
        let want = ring_sum_volume(s);
        assert!(
            (t.volume - want).abs() <= cert.hausdorff_bound * t.area,
            "s {s}: {} vs {want}",
            t.volume
        );
        let lo = out.mesh.bounds().min;
        let want_lo = ring.bounds().min + at - DVec3::splat(s / 2.0);
        assert!(
            (lo - want_lo).abs().max_element() <= cert.hausdorff_bound,
            "s {s}: {lo} vs {want_lo}"
        );
    }
}

/// Eroded by a cube: the ring (1 thick) minus a cube of side 0.4 is a ring
/// of walls 0.6 thick and height 0.6 (genus 1, volume by boxes), minus a
/// cube of side 1.2 nothing.
#[test]
fn a_ring_minus_cubes_thins_or_vanishes() {
    let ring = shapes::voxels([3, 3, 1], 1.0, |x, y, _| !(x == 1 && y == 1));
    for (s, comps) in [(0.4, 1), (1.2, 0)] {
        let tool = Tool::convex(&shapes::cuboid(DVec3::splat(s))).expect("convex");
        let out = certify(
            minkowski_mesh(&ring, "ring", &tool, MinkowskiOp::Difference).unwrap(),
            &Options::relative(1.0 / 64.0),
        )
        .unwrap();
        let cert = &out.certificate;
        assert!(cert.certified, "s {s}: {:?}", cert.problems);
        let t = &cert.topology;
        assert_eq!(t.components.len(), comps, "s {s}");
        if comps == 1 {
            assert_eq!(t.genus, Some(1));
            // Outer square 3 - s, hole 1 + s, height 1 - s.
            let want = ((3.0 - s).powi(2) - (1.0 + s).powi(2)) * (1.0 - s);
            assert!(
                (t.volume - want).abs() <= cert.hausdorff_bound * t.area,
                "s {s}: {} vs {want}",
                t.volume
            );
        }
    }
}

/// Meshes that are not convex are no polytope tools.
#[test]
fn only_convex_meshes_are_tools() {
    assert!(Tool::convex(&shapes::torus(1.0, 0.3, 12, 8)).is_none());
    assert!(Tool::convex(&shapes::voxels([2, 1, 1], 1.0, |_, _, _| true)).is_some());
    let mut inside_out = shapes::cuboid(DVec3::ONE);
    inside_out.flip();
    assert!(Tool::convex(&inside_out).is_none());
}

/// Turned off the axes, a cube tool keeps or closes the ring's hole by
/// its widths: side 0.4 (at most 0.7 across, less than the hole's 1) keeps
/// it, added or subtracted (genus 1); side 1.4 (at least 1.4 across) closes
/// it when added (genus 0) and fits in no wall when subtracted (nothing).
#[test]
fn turned_tools_keep_or_close_the_hole() {
    let ring = shapes::voxels([3, 3, 1], 1.0, |x, y, _| !(x == 1 && y == 1));
    let turn = DAffine3::from_rotation_translation(
        DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7),
        DVec3::new(-1.5, 0.5, 2.0),
    );
    for (s, op, want) in [
        (0.4, MinkowskiOp::Sum, Some(1)),
        (0.4, MinkowskiOp::Difference, Some(1)),
        (1.4, MinkowskiOp::Sum, Some(0)),
        (1.4, MinkowskiOp::Difference, None),
    ] {
        let cube = shapes::cuboid(DVec3::splat(s)).transformed(&turn).unwrap();
        let tool = Tool::convex(&cube).expect("convex up to rounding");
        let out = certify(
            minkowski_mesh(&ring, "ring", &tool, op).unwrap(),
            &Options::relative(1.0 / 64.0),
        )
        .unwrap();
        let cert = &out.certificate;
        assert!(cert.certified, "{s} {op:?}: {:?}", cert.problems);
        let t = &cert.topology;
        match want {
            Some(genus) => assert_eq!(
                (t.components.len(), t.genus),
                (1, Some(genus)),
                "{s} {op:?}"
            ),
            None => assert!(out.mesh.is_empty(), "{s} {op:?}"),
        }
    }
}
