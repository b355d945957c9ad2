//! Sharp features (issue 21, ADR 0015), judged from outside the
//! polygonizer: the exact surface sampled densely (its faces, the points
//! of its creases, its corners, in closed form) against the output with a
//! brute-force point-triangle distance, the closed-form distance of the
//! output to a box, and an exact all-pairs self-intersection test.

mod common;

use common::{cylinder, octahedron, rotated_box};
use tp_field::testing::mesh_distance;
use tp_field::tp_mesh::selfx::triangles_intersect;
use tp_field::{Aabb, DQuat, DVec3, Difference, Field, Mesh, MeshSdf, SdfOptions};
use tp_octree::{extract, Eps, Extraction, Options};

const SIZE: DVec3 = DVec3::new(1.0, 0.7, 0.5);

fn turn() -> DQuat {
    DQuat::from_axis_angle(DVec3::new(0.3, 0.5, 1.0).normalize(), 17f64.to_radians())
}

fn run(field: &dyn tp_field::ScalarField, eps: f64, features: bool) -> Extraction {
    run_with(field, eps, features, true)
}

fn run_with(field: &dyn tp_field::ScalarField, eps: f64, features: bool, flat: bool) -> Extraction {
    let out = extract(
        field,
        &Options {
            eps: Eps::Relative(eps),
            feature_angle: features.then_some(tp_octree::DEFAULT_FEATURE_ANGLE),
            flat_cells: flat,
            ..Options::default()
        },
    )
    .unwrap();
    assert!(out.certificate.certified, "{:?}", out.certificate.problems);
    out
}

/// The largest distance from `points` to the mesh, by brute force.
fn farthest(points: &[DVec3], mesh: &Mesh) -> f64 {
    points
        .iter()
        .map(|&p| mesh_distance(mesh, p))
        .fold(0.0, f64::max)
}

/// Pairs of triangles of `m` that meet other than along shared vertices
/// and edges, tested exactly (pairs whose boxes are apart skipped).
fn self_intersections(m: &Mesh) -> usize {
    let t: Vec<[DVec3; 3]> = m.triangle_positions().collect();
    let mut order: Vec<usize> = (0..t.len()).collect();
    let lo = |i: usize| t[i].iter().map(|p| p.x).fold(f64::INFINITY, f64::min);
    let hi = |i: usize| t[i].iter().map(|p| p.x).fold(f64::NEG_INFINITY, f64::max);
    order.sort_by(|&a, &b| lo(a).total_cmp(&lo(b)));
    let boxes: Vec<Aabb> = t.iter().map(|x| Aabb::from_points(x.iter())).collect();
    let mut n = 0;
    for (k, &i) in order.iter().enumerate() {
        for &j in &order[k + 1..] {
            if lo(j) > hi(i) {
                break;
            }
            if boxes[i].intersects(&boxes[j]) && triangles_intersect(&t[i], &t[j]) {
                n += 1;
            }
        }
    }
    n
}

/// Points of the box of `size` (centred at the origin) placed by `turn`:
/// a grid of spacing `step` on each face, every `step / 8` along its twelve
/// edges (where chamfers are), and its eight corners.
fn box_points(size: DVec3, turn: DQuat, step: f64) -> Vec<DVec3> {
    let h = size / 2.0;
    let mut out = Vec::new();
    let steps = |len: f64, step: f64| (len / step).ceil().max(1.0) as usize;
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        for side in [-1.0, 1.0] {
            let at = |i: usize, n: usize, k: usize| -h[k] + size[k] * i as f64 / n as f64;
            let (nu, nv) = (steps(size[u], step), steps(size[v], step));
            for i in 0..=nu {
                for j in 0..=nv {
                    let mut p = DVec3::ZERO;
                    p[axis] = side * h[axis];
                    p[u] = at(i, nu, u);
                    p[v] = at(j, nv, v);
                    out.push(turn * p);
                }
            }
            // The face's two edges along u (the other faces give the rest).
            let fine = steps(size[u], step / 8.0);
            for i in 0..=fine {
                for sv in [-1.0, 1.0] {
                    let mut p = DVec3::ZERO;
                    p[axis] = side * h[axis];
                    p[u] = at(i, fine, u);
                    p[v] = sv * h[v];
                    out.push(turn * p);
                }
            }
        }
    }
    out
}

/// The exact distance from `p` to the surface of the turned box.
fn box_distance(p: DVec3) -> f64 {
    box_distance_turned(p, turn())
}

/// The exact distance from `p` to the surface of the box turned by `turn`.
fn box_distance_turned(p: DVec3, turn: DQuat) -> f64 {
    let q = turn.inverse() * p;
    let d = q.abs() - SIZE / 2.0;
    if d.max_element() <= 0.0 {
        -d.max_element()
    } else {
        d.max(DVec3::ZERO).length()
    }
}

#[test]
fn a_turned_box_keeps_its_edges_and_corners() {
    let f = rotated_box(DVec3::ZERO, SIZE, turn());
    for eps in [1.0 / 24.0, 1.0 / 40.0] {
        let sharp = run(&*f, eps, true);
        let plain = run(&*f, eps, false);
        let c = &sharp.certificate;
        let bound = c.hausdorff_bound;
        assert_eq!(c.topology.components.len(), 1);
        assert_eq!(c.topology.components[0].genus, Some(0));
        assert!(
            c.features.vertices > 0 && c.features.face_points > 0,
            "{:?}",
            c.features
        );
        assert_eq!(
            plain.certificate.features,
            tp_octree::FeatureCounts::default()
        );
        // The bound of eps cells (flat leaves can have far smaller ones).
        let of_eps = plain.certificate.hausdorff_bound;
        let exact = box_points(SIZE, turn(), of_eps / 2.0);
        let (s, p) = (farthest(&exact, &sharp.mesh), farthest(&exact, &plain.mesh));
        assert!(
            s <= bound + 1e-12,
            "eps {eps}: exact -> output {s} > {bound}"
        );
        assert!(
            s <= 0.15 * of_eps,
            "eps {eps}: exact -> output {s} > 0.15 of {of_eps}"
        );
        // The oracle sees the chamfers: the plain polygons cut the edges.
        assert!(
            p > 0.3 * of_eps,
            "eps {eps}: plain exact -> output only {p}"
        );
        // Every corner is a vertex.
        let h = SIZE / 2.0;
        for k in 0..8 {
            let corner = turn()
                * DVec3::new(
                    if k & 1 == 0 { -h.x } else { h.x },
                    if k & 2 == 0 { -h.y } else { h.y },
                    if k & 4 == 0 { -h.z } else { h.z },
                );
            let near = sharp
                .mesh
                .positions()
                .iter()
                .map(|v| v.distance(corner))
                .fold(f64::INFINITY, f64::min);
            assert!(
                near < 1e-9,
                "eps {eps}: corner {corner} is {near} from every vertex"
            );
        }
        for v in sharp.mesh.positions() {
            assert!(box_distance(*v) <= bound, "vertex {v} off the box");
        }
        for [a, b, t] in sharp.mesh.triangle_positions() {
            assert!(box_distance((a + b + t) / 3.0) <= bound);
        }
        assert_eq!(self_intersections(&sharp.mesh), 0, "eps {eps}");
    }
}

/// The box minus a cylinder of radius 0.2 through it, turned 17 degrees
/// about (1, 0.2, 0).
fn box_minus_cylinder() -> (Field, DQuat) {
    let q = DQuat::from_axis_angle(DVec3::new(1.0, 0.2, 0.0).normalize(), 17f64.to_radians());
    let cut = Difference::new(
        rotated_box(DVec3::ZERO, SIZE, DQuat::IDENTITY),
        vec![cylinder(DVec3::ZERO, 0.2, 2.0, q)],
    )
    .unwrap();
    (std::sync::Arc::new(cut), q)
}

/// Points of the boundary of the box minus the cylinder (turned by `q`):
/// the box's faces outside it, the cylinder's side inside the box, and the
/// two crease curves where the side meets the box's faces z = +-0.25.
fn cut_points(q: DQuat, step: f64) -> Vec<DVec3> {
    let (r, h) = (0.2, SIZE / 2.0);
    let inside_box = |p: DVec3| (p.abs() - h).max_element() <= 1e-12;
    let radial = |p: DVec3| {
        let l = q.inverse() * p;
        l.x.hypot(l.y)
    };
    let mut out: Vec<DVec3> = box_points(SIZE, DQuat::IDENTITY, step)
        .into_iter()
        .filter(|&p| radial(p) >= r)
        .collect();
    let turns = (std::f64::consts::TAU * r / step).ceil() as usize * 4;
    for i in 0..turns {
        let a = std::f64::consts::TAU * i as f64 / turns as f64;
        let ring = q * DVec3::new(r * a.cos(), r * a.sin(), 0.0);
        let axis = q * DVec3::Z;
        for side in [-1.0, 1.0] {
            // The crease: ring + t * axis on the face z = side * h.z.
            let t = (side * h.z - ring.z) / axis.z;
            out.push(ring + t * axis);
        }
        let (t0, t1) = ((-h.z - ring.z) / axis.z, (h.z - ring.z) / axis.z);
        let n = ((t1 - t0).abs() / step).ceil() as usize;
        for j in 1..n {
            let p = ring + (t0 + (t1 - t0) * j as f64 / n as f64) * axis;
            if inside_box(p) {
                out.push(p);
            }
        }
    }
    out
}

#[test]
fn a_box_minus_a_turned_cylinder_keeps_its_creases() {
    let (f, q) = box_minus_cylinder();
    let sharp = run(&*f, 1.0 / 32.0, true);
    let plain = run(&*f, 1.0 / 32.0, false);
    let c = &sharp.certificate;
    let bound = c.hausdorff_bound;
    assert_eq!(c.topology.components.len(), 1);
    assert_eq!(c.topology.components[0].genus, Some(1));
    let exact = cut_points(q, bound / 3.0);
    let (s, p) = (farthest(&exact, &sharp.mesh), farthest(&exact, &plain.mesh));
    assert!(s <= 0.15 * bound, "exact -> output {s} > 0.15 of {bound}");
    assert!(p > 0.3 * bound, "plain exact -> output only {p}");
    // Output -> exact: within the bound of the dense samples (which are
    // at least as far as the surface).
    for v in sharp.mesh.positions() {
        let d = exact
            .iter()
            .map(|e| e.distance(*v))
            .fold(f64::INFINITY, f64::min);
        assert!(d <= bound, "vertex {v} is {d} from the surface");
    }
    assert_eq!(self_intersections(&sharp.mesh), 0);
    // The same output on one thread and two.
    let with = |threads| {
        extract(
            &*f,
            &Options {
                eps: Eps::Relative(1.0 / 32.0),
                exec: tp_field::exec::Exec::with_threads(threads).unwrap(),
                ..Options::default()
            },
        )
        .unwrap()
    };
    let (a, b) = (with(1), with(2));
    assert_eq!(a.mesh.positions(), b.mesh.positions());
    assert_eq!(a.mesh.triangles(), b.mesh.triangles());
    assert_eq!(a.mesh.positions(), sharp.mesh.positions());
}

#[test]
fn an_octahedron_mesh_keeps_its_corners() {
    let turn = DQuat::from_axis_angle(DVec3::new(1.0, 0.4, 0.2).normalize(), 23f64.to_radians());
    let octa = octahedron(DVec3::ZERO, 1.0, turn);
    let corners = octa.positions().to_vec();
    let f = MeshSdf::with_options(&octa, &SdfOptions::default()).unwrap();
    let sharp = run(&f, 1.0 / 32.0, true);
    let plain = run(&f, 1.0 / 32.0, false);
    let bound = sharp.certificate.hausdorff_bound;
    assert_eq!(sharp.certificate.topology.components.len(), 1);
    assert_eq!(sharp.certificate.topology.components[0].genus, Some(0));
    // The input's own surface, densely: its corners, edges and faces.
    let mut exact = corners.clone();
    for [a, b, c] in octa.triangle_positions() {
        let n = 24;
        for i in 0..=n {
            for j in 0..=n - i {
                let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
                exact.push(a + u * (b - a) + v * (c - a));
            }
        }
    }
    // Cells beside a corner that three faces cross, the corner outside
    // them, keep one crease of two (ADR 0015): half the plain chamfer.
    let (s, p) = (farthest(&exact, &sharp.mesh), farthest(&exact, &plain.mesh));
    assert!(
        s <= 0.5 * p,
        "exact -> output {s} against {p} plain (bound {bound})"
    );
    for c in &corners {
        let near = sharp
            .mesh
            .positions()
            .iter()
            .map(|v| v.distance(*c))
            .fold(f64::INFINITY, f64::min);
        assert!(near < 1e-9, "corner {c} is {near} from every vertex");
    }
    for v in sharp.mesh.positions() {
        assert!(mesh_distance(&octa, *v) <= bound);
    }
    assert_eq!(self_intersections(&sharp.mesh), 0);
}

/// Points of every triangle of `m`, on a barycentric grid of `n` steps.
fn triangle_points(m: &Mesh, n: usize) -> Vec<DVec3> {
    let mut out = Vec::new();
    for [a, b, c] in m.triangle_positions() {
        for i in 0..=n {
            for j in 0..=n - i {
                let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
                out.push(a + u * (b - a) + v * (c - a));
            }
        }
    }
    out
}

/// Cells sized by error (issue 21): the flat faces of a turned box and of
/// a box minus a turned cylinder get cells larger than eps, with far fewer
/// triangles, the same bound, and an output still on the exact surface:
/// the box's output triangles sampled densely against its closed-form
/// distance, the exact surfaces sampled against the outputs, an all-pairs
/// exact self-intersection test.
#[test]
fn flat_faces_get_cells_larger_than_eps() {
    let turned = rotated_box(DVec3::ZERO, SIZE, turn());
    let (cut, q) = box_minus_cylinder();
    let eps = 1.0 / 64.0;
    // The box is all flat faces; the cut has a curved hole.
    for (field, exact, on_box, gain) in [
        (&*turned, box_points(SIZE, turn(), 0.02), true, 2.0),
        (&*cut, cut_points(q, 0.02), false, 1.5),
    ] {
        let flat = run_with(field, eps, true, true);
        let fine = run_with(field, eps, true, false);
        let (c, f) = (&flat.certificate, &fine.certificate);
        assert!(c.leaves.flat > 0 && f.leaves.flat == 0, "{:?}", c.leaves);
        let genera = |e: &Extraction| -> Vec<Option<u32>> {
            e.certificate
                .topology
                .components
                .iter()
                .map(|k| k.genus)
                .collect()
        };
        assert_eq!(genera(&flat), genera(&fine));
        assert!(c.hausdorff_bound <= f.hausdorff_bound * (1.0 + 1e-12));
        let (nf, ne) = (flat.mesh.triangles().len(), fine.mesh.triangles().len());
        assert!(
            gain * (nf as f64) < (ne as f64),
            "{nf} triangles with flat cells, {ne} without"
        );
        if on_box {
            // Output -> exact, densely: no worse than with every cell of eps.
            let off = |m: &Mesh| {
                triangle_points(m, 6)
                    .into_iter()
                    .map(box_distance)
                    .fold(0.0, f64::max)
            };
            let (df, de) = (off(&flat.mesh), off(&fine.mesh));
            assert!(
                df <= de + 1e-9,
                "output -> exact {df}, {de} without flat cells"
            );
        }
        // Exact -> output: within the bound, and near the surface at the
        // scale of eps cells.
        let (sf, bound, of_eps) = (
            farthest(&exact, &flat.mesh),
            c.hausdorff_bound,
            f.hausdorff_bound,
        );
        assert!(sf <= bound + 1e-12, "exact -> output {sf} > {bound}");
        assert!(
            sf <= 0.15 * of_eps,
            "exact -> output {sf} > 0.15 of {of_eps}"
        );
        assert_eq!(self_intersections(&flat.mesh), 0);
    }
}

/// The box as a mesh turned 17 degrees about its vertical axis (its
/// planes turned in the extraction's frame, unlike the primitive's, and
/// each face's triangles exactly coplanar, as a turn about `z` keeps
/// them): at 1/128, cells holding a crease (two planes) or a corner
/// (three) are as large as the error allows, so the output has a few
/// hundred triangles instead of thousands, and it is still within its
/// bound of the closed-form box both ways, densely (its corners, along its
/// edges, on its faces).
#[test]
fn creases_and_corners_get_cells_larger_than_eps() {
    let q = DQuat::from_rotation_z(17f64.to_radians());
    let cube = tp_field::tp_mesh::shapes::cuboid(SIZE);
    let turned: Vec<DVec3> = cube.positions().iter().map(|&p| q * p).collect();
    let mesh = Mesh::new(turned, cube.triangles().to_vec()).unwrap();
    let f = MeshSdf::with_options(&mesh, &SdfOptions::default()).unwrap();
    let eps = 1.0 / 128.0;
    let sharp = run_with(&f, eps, true, true);
    let cells = run_with(&f, eps, true, false);
    let (c, of_eps) = (&sharp.certificate, cells.certificate.hausdorff_bound);
    assert_eq!(c.topology.components.len(), 1);
    assert_eq!(c.topology.components[0].genus, Some(0));
    let (n, m) = (sharp.mesh.triangles().len(), cells.mesh.triangles().len());
    assert!(
        n <= 500,
        "{n} triangles ({m} with every surface cell of eps)"
    );
    let bound = c.hausdorff_bound;
    assert!(bound <= of_eps * (1.0 + 1e-12), "bound {bound} > {of_eps}");
    let exact = box_points(SIZE, q, of_eps / 4.0);
    let back = farthest(&exact, &sharp.mesh);
    assert!(back <= bound + 1e-12, "exact -> output {back} > {bound}");
    let off = triangle_points(&sharp.mesh, 8)
        .into_iter()
        .map(|p| box_distance_turned(p, q))
        .fold(0.0, f64::max);
    assert!(off <= bound + 1e-12, "output -> exact {off} > {bound}");
    assert_eq!(self_intersections(&sharp.mesh), 0);
}
