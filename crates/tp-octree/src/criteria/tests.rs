//! Tests of the criteria on hand-made cells.

use super::cell::boundary_is_disks;
use super::{check_cell, group_slots, prepare, prepare_group, CellInfo, CELL_SLOTS};
use crate::Criterion;
use std::sync::Arc;
use tp_field::{
    Aabb, Cylinder, DQuat, DVec3, Field, ScalarField, Similarity, Sphere, Surface, Transformed,
    Union,
};

fn ball(c: DVec3, r: f64) -> Field {
    Arc::new(Transformed::new(Sphere { radius: r }, Similarity::translation(c)).unwrap())
}

/// Runs the criteria on the cell `b` of `field`.
fn check(field: &dyn ScalarField, b: &Aabb) -> Result<(), Criterion> {
    let mut pieces = Vec::new();
    assert!(field.surface().unwrap().pieces(b, &mut pieces));
    let vals = b.corners().map(|p| field.value(p));
    let preps = prepare(&pieces, None);
    let refs: Vec<_> = preps.iter().collect();
    check_cell(field, &refs, &CELL_SLOTS, b, &vals, None).map(|_| ())
}

/// The extraction data of a certified cell.
fn info(field: &dyn ScalarField, b: &Aabb) -> Result<CellInfo, Criterion> {
    let mut pieces = Vec::new();
    assert!(field.surface().unwrap().pieces(b, &mut pieces));
    let vals = b.corners().map(|p| field.value(p));
    let preps = prepare(&pieces, None);
    let refs: Vec<_> = preps.iter().collect();
    check_cell(field, &refs, &CELL_SLOTS, b, &vals, None)
}

/// Eight siblings sharing their answers on common edges and faces get
/// exactly the answers each gets alone (mesh cells near the surface of
/// all sizes, most certified, some failing), and sharing happens; and
/// with their pieces prepared once for the group (each listed once
/// with the octants it may meet, sides of the group's lattice points)
/// the same answers again.
#[test]
fn siblings_sharing_edges_and_faces_get_their_own_answers() {
    let mesh = tp_field::shapes::torus(1.0, 0.35, 48, 24);
    let sdf = tp_field::MeshSdf::new(&mesh).unwrap();
    let mut rng = tp_field::testing::Rng::new(3);
    let (mut certified, mut failed, mut reused, mut multi) = (0, 0, 0, 0);
    let domain = Aabb::new(DVec3::new(-1.5, -1.5, -0.5), DVec3::new(1.5, 1.5, 0.5));
    while certified + failed < 800 {
        let c = rng.point_in(&domain);
        if sdf.value(c).abs() > 0.05 {
            continue;
        }
        let h = 10f64.powf(rng.range(-2.5, 0.0));
        let min = c - DVec3::splat(h);
        // The group's lattice, and its cells' boxes from it.
        let lattice: [DVec3; 27] = std::array::from_fn(|g| {
            let g = [g % 3, g / 3 % 3, g / 9].map(|x| x as f64);
            min + DVec3::from_array(g) * h
        });
        let cell = |k: usize| {
            let o = (k & 1) + 3 * (k >> 1 & 1) + 9 * (k >> 2 & 1);
            Aabb::new(lattice[o], lattice[o + 13])
        };
        let octants: [Aabb; 8] = std::array::from_fn(cell);
        let (mut all, mut masks) = (Vec::new(), Vec::new());
        let parent = Aabb::new(lattice[0], lattice[26]);
        assert_eq!(
            sdf.pieces_of_octants_masked(&parent, &octants, &mut all, &mut masks),
            [true; 8]
        );
        multi += masks.iter().filter(|m| m.count_ones() > 1).count();
        let group = prepare_group(&all, &masks, &lattice);
        let (mut shared, mut shared_group) = (super::Shared::default(), super::Shared::default());
        for k in 0..8 {
            let b = cell(k);
            let mut pieces = Vec::new();
            assert!(sdf.pieces(&b, &mut pieces));
            let preps = prepare(&pieces, Some(&b));
            let refs: Vec<_> = preps.iter().collect();
            let vals = b.corners().map(|p| sdf.value(p));
            let before = shared.edges.iter().flatten().count();
            let o = crate::octree::lattice::Corner::new(k);
            let with = check_cell(&sdf, &refs, &CELL_SLOTS, &b, &vals, Some((&mut shared, o)));
            let alone = check_cell(&sdf, &refs, &CELL_SLOTS, &b, &vals, None);
            assert_eq!(with, alone, "cell {k} of {min} size {h}");
            let mine: Vec<_> = group
                .iter()
                .zip(&masks)
                .filter(|(_, &m)| m >> k & 1 == 1)
                .map(|(p, _)| p)
                .collect();
            let slots = group_slots(k);
            let grouped = check_cell(&sdf, &mine, &slots, &b, &vals, Some((&mut shared_group, o)));
            assert_eq!(
                grouped, alone,
                "cell {k} of {min} size {h}, prepared for the group"
            );
            let computed = shared.edges.iter().flatten().count() - before;
            if with.is_ok() {
                certified += 1;
                reused += 12 - computed;
            } else {
                failed += 1;
            }
        }
    }
    assert!(
        failed > 0 && certified > 400,
        "{certified} certified, {failed} failed"
    );
    assert!(reused > certified, "{reused} edges reused");
    assert!(multi > 1000, "{multi} pieces shared by octants");
}

fn cube(min: DVec3, size: f64) -> Aabb {
    Aabb::new(min, min + DVec3::splat(size))
}

/// A triangle lying flat in a face makes the face test fail even when
/// it comes after a piece without a tangent plane at the face's centre
/// (a quadric centred there), which drops out of the constraint list.
#[test]
fn face_test_sees_a_flat_triangle_after_a_piece_without_tangent() {
    use tp_field::{DAffine3, Piece, PieceSurface, Poly3};
    let face = Aabb::new(DVec3::ZERO, DVec3::new(1.0, 1.0, 0.0));
    let quadric = Poly3::quadric(
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        DVec3::new(-1.0, -1.0, 0.0),
        0.5 - 0.01,
    );
    let c = face.center();
    assert!(quadric.gradient(c).length() < 1e-12);
    let piece = |surface| Piece {
        surface,
        to_local: DAffine3::IDENTITY,
        flipped: false,
    };
    let flat = [
        DVec3::new(0.2, 0.2, 0.0),
        DVec3::new(0.8, 0.2, 0.0),
        DVec3::new(0.2, 0.8, 0.0),
    ];
    let pieces = [
        piece(PieceSurface::Algebraic(quadric)),
        piece(PieceSurface::Triangle(flat)),
    ];
    let preps = prepare(&pieces, None);
    let refs: Vec<_> = preps.iter().collect();
    assert_eq!(super::star_ok(&refs, &face, Some(2), None, 1e-9), None);
    // The triangle alone fails too.
    assert_eq!(super::star_ok(&refs[1..], &face, Some(2), None, 1e-9), None);
}

#[test]
fn a_sphere_cap_through_a_small_cell_passes() {
    let f = ball(DVec3::ZERO, 1.0);
    let b = cube(DVec3::new(0.93, 0.11, -0.07), 0.1);
    assert_eq!(check(&*f, &b), Ok(()));
}

/// A long box (a mesh) rotated 45 degrees about z so that one of its
/// edges is a ridge along z at `(x, y)`, pointing to +y.
fn ridge(x: f64, y: f64) -> tp_field::MeshSdf {
    let bar = tp_field::shapes::cuboid(DVec3::new(1.0, 1.0, 4.0));
    let rot = DQuat::from_rotation_z(std::f64::consts::FRAC_PI_4);
    let c = DVec3::new(x, y - 0.5 * 2f64.sqrt(), 0.5);
    let positions = bar.positions().iter().map(|&p| rot * p + c).collect();
    let mesh = tp_field::Mesh::new(positions, bar.triangles().to_vec()).unwrap();
    tp_field::MeshSdf::new(&mesh).unwrap()
}

#[test]
fn a_crease_across_two_edges_is_certified_with_doubles() {
    // The ridge pokes across the cell's x edges at y = 0 (z = 0 and
    // z = 1): each crosses the surface twice with both ends outside.
    // The face y = 0 has four crossings, its negative part is a band:
    // its star point must be inside.
    let f = ridge(0.5, 0.05);
    let b = cube(DVec3::ZERO, 1.0);
    assert!(b.corners().iter().all(|&p| f.value(p) > 0.0));
    let i = info(&f, &b).unwrap();
    assert_eq!(i.doubles, 0b101, "edges 0 and 2");
    assert_eq!(i.multi, 1 << 2, "face y = 0");
    assert_eq!(i.face_neg, 1 << 2);
    assert!(i.surface);
    // Two ridges through the same edge: four crossings, E fails.
    let two = Union::new(vec![Arc::new(ridge(0.3, 0.05)), Arc::new(ridge(0.7, 0.05))]).unwrap();
    assert_eq!(check(&two, &b), Err(Criterion::Edge));
}

#[test]
fn two_crossings_outside_the_result_are_not_a_double() {
    // Union of two unit balls, centres 1.2 apart on x: the x edge at
    // y = 0.79 passes just inside the crease circle (radius 0.8), so
    // both spheres cross it close together, but the union contains the
    // whole edge: no crossing, whatever the brackets say.
    let u = Union::new(vec![
        ball(DVec3::new(0.0, 0.0, 0.0), 1.0),
        ball(DVec3::new(1.2, 0.0, 0.0), 1.0),
    ])
    .unwrap();
    let (p, q) = (DVec3::new(0.5, 0.79, 0.0), DVec3::new(0.7, 0.79, 0.0));
    let mut pieces = Vec::new();
    assert!(u.pieces(&Aabb::new(p, q), &mut pieces));
    let preps = prepare(&pieces, None);
    let refs: Vec<_> = preps.iter().collect();
    let x = super::edge_crossings(&u, &refs, p, q, true, true, None);
    assert!(
        matches!(x, None | Some(super::EdgeCrossings { count: 0, .. })),
        "{x:?}"
    );
    // The intersection of the same balls has a crease there instead:
    // the edge leaves the lens and comes back... it is outside at both
    // ends and inside in the middle.
    let i = tp_field::Intersection::new(vec![
        ball(DVec3::new(0.0, 0.0, 0.0), 1.0),
        ball(DVec3::new(1.2, 0.0, 0.0), 1.0),
    ])
    .unwrap();
    let (p, q) = (DVec3::new(0.5, 0.79, 0.0), DVec3::new(0.7, 0.79, 0.0));
    assert!(i.value(p) > 0.0 && i.value(q) > 0.0 && i.value(DVec3::new(0.6, 0.79, 0.0)) < 0.0);
    let mut pieces = Vec::new();
    assert!(i.pieces(&Aabb::new(p, q), &mut pieces));
    let preps = prepare(&pieces, None);
    let refs: Vec<_> = preps.iter().collect();
    let x = super::edge_crossings(&i, &refs, p, q, false, false, None).unwrap();
    assert_eq!(x.count, 2);
    let w = p.lerp(q, x.split);
    assert!(i.value(w) < 0.0);
}

#[test]
fn crossings_inside_another_operand_are_filtered() {
    // Two overlapping unit balls, centres 1.2 apart on x. At y = 0.7 the
    // x-edge from 0.45 to 0.75 crosses B's sphere at x = 0.486 (inside
    // A) and A's sphere at x = 0.714 (inside B): two piece crossings,
    // none on the union's boundary, both ends inside. The cell reaches
    // up to the crease circle (x = 0.6, radius 0.8).
    let u = Union::new(vec![
        ball(DVec3::new(0.0, 0.0, 0.0), 1.0),
        ball(DVec3::new(1.2, 0.0, 0.0), 1.0),
    ])
    .unwrap();
    let b = Aabb::new(DVec3::new(0.45, 0.7, 0.013), DVec3::new(0.75, 0.76, 0.073));
    let (p, q) = (b.min, DVec3::new(b.max.x, b.min.y, b.min.z));
    assert!(u.value(p) < 0.0 && u.value(q) < 0.0);
    let mut pieces = Vec::new();
    assert!(u.pieces(&b, &mut pieces));
    let preps = prepare(&pieces, None);
    let refs: Vec<_> = preps.iter().collect();
    assert_eq!(raw_crossings(&refs, p, q), 2, "both spheres cross the edge");
    assert_eq!(
        super::edge_crossings(&u, &refs, p, q, true, true, None).map(|x| x.count),
        Some(0)
    );
    assert_eq!(check(&u, &b), Ok(()));
}

/// The pieces' crossings of the segment `p -> q`, each counted on its
/// own (99 for one that cannot be counted).
fn raw_crossings(preps: &[&super::Prep<'_>], p: DVec3, q: DVec3) -> usize {
    preps
        .iter()
        .map(|pr| match pr.piece().count_crossings(p, q) {
            tp_field::RootCount::Exact(n) => n,
            _ => 99,
        })
        .sum()
}

/// An edge crossing two mesh operands of a union, one crossing inside
/// the other operand: the kept crossing's parameter is the triangle's,
/// a point of the union's surface, as for a single operand.
#[test]
fn one_kept_crossing_of_a_union_gets_its_triangles_parameter() {
    let ball = |c: DVec3| -> Field {
        let m = tp_field::shapes::uv_sphere(1.0, 48, 24);
        let p = m.positions().iter().map(|&p| p + c).collect();
        let m = tp_field::Mesh::new(p, m.triangles().to_vec()).unwrap();
        Arc::new(tp_field::MeshSdf::new(&m).unwrap())
    };
    let u = Union::new(vec![ball(DVec3::ZERO), ball(DVec3::new(1.2, 0.0, 0.0))]).unwrap();
    let (p, q) = (DVec3::new(0.6, 0.3, 0.1), DVec3::new(2.5, 0.3, 0.1));
    assert!(u.value(p) < 0.0 && u.value(q) > 0.0);
    let mut pieces = Vec::new();
    assert!(u.pieces(&Aabb::new(p, q), &mut pieces));
    let preps = prepare(&pieces, None);
    let refs: Vec<_> = preps.iter().collect();
    assert_eq!(raw_crossings(&refs, p, q), 2, "both spheres cross the edge");
    let edge = super::CellEdge {
        ends: [0, 1],
        slots: [0, 1],
        want_at: true,
    };
    // Without the cell's sides (prepared alone), the general path.
    let x = super::edge_crossings(&u, &refs, p, q, true, false, Some(edge)).unwrap();
    assert_eq!(x.count, 1);
    let t = x.at.expect("the kept crossing's parameter");
    let on = p.lerp(q, t);
    assert!(on.x > 2.0, "the second sphere's crossing, at {on}");
    assert!(
        u.value(on).abs() < 1e-12,
        "on the union's surface: {}",
        u.value(on)
    );
}

#[test]
fn an_ambiguous_face_fails_f() {
    // Two parallel cylinders along z through diagonally opposite
    // vertical edges of the cell: every horizontal face is ambiguous.
    let rot = DQuat::IDENTITY;
    let cyl = |x: f64, y: f64| -> Field {
        let s = Similarity {
            rotation: rot,
            translation: DVec3::new(x, y, 0.5),
            scale: 1.0,
        };
        Arc::new(
            Transformed::new(
                Cylinder {
                    radius: 0.3,
                    height: 4.0,
                },
                s,
            )
            .unwrap(),
        )
    };
    let u = Union::new(vec![cyl(0.0, 0.0), cyl(1.0, 1.0)]).unwrap();
    let b = cube(DVec3::new(0.0, 0.0, 0.013), 1.0);
    assert_eq!(check(&u, &b), Err(Criterion::Face));
}

#[test]
fn a_bubble_inside_a_cell_fails_c() {
    // A small ball strictly inside the cell: no corner or edge sees it.
    let f = ball(DVec3::new(0.51, 0.49, 0.5), 0.2);
    let b = cube(DVec3::ZERO, 1.0);
    assert!(b.corners().iter().all(|&p| f.value(p) > 0.0));
    assert_eq!(check(&*f, &b), Err(Criterion::Cell));
}

#[test]
fn a_tube_along_the_body_diagonal_fails_c() {
    // Corners 0 and 7 inside, joined by a thin square tube (a mesh):
    // MC would output two disks, the surface is an annulus. A star point
    // would have to be inside the tube (the minority sign): rejected.
    let d = DVec3::ONE.normalize();
    let rot = DQuat::from_rotation_arc(DVec3::Z, d);
    let bar = tp_field::shapes::cuboid(DVec3::new(0.2, 0.2, 4.0));
    let positions = bar
        .positions()
        .iter()
        .map(|&p| rot * p + DVec3::splat(0.5))
        .collect();
    let mesh = tp_field::Mesh::new(positions, bar.triangles().to_vec()).unwrap();
    let tube = tp_field::MeshSdf::new(&mesh).unwrap();
    let b = cube(DVec3::ZERO, 1.0);
    let vals = b.corners().map(|p| tube.value(p));
    assert!(vals[0] < 0.0 && vals[7] < 0.0);
    assert!((1..7).all(|c| vals[c] > 0.0));
    assert_eq!(check(&tube, &b), Err(Criterion::Cell));
    // The same cell with only corner 0's end of the tube (a single
    // disk) passes C: the sign rule, not the geometry, rejected it.
    let stub = tp_field::shapes::cuboid(DVec3::new(0.2, 0.2, 1.0));
    let positions = stub.positions().iter().map(|&p| rot * p).collect();
    let mesh = tp_field::Mesh::new(positions, stub.triangles().to_vec()).unwrap();
    let stub = tp_field::MeshSdf::new(&mesh).unwrap();
    assert_eq!(check(&stub, &b), Ok(()));
}

/// The face test never misses an overlap the separating-axis test finds
/// (it may only answer `true` more often).
#[test]
fn rectangle_test_is_a_superset_of_the_box_test() {
    let mut rng = tp_field::testing::Rng::new(5);
    let (mut hits, mut n) = (0, 0);
    for _ in 0..20_000 {
        let axis = (rng.next_u64() % 3) as usize;
        let mut min = DVec3::new(
            rng.range(-1.0, 0.0),
            rng.range(-1.0, 0.0),
            rng.range(-1.0, 0.0),
        );
        let mut max = min
            + DVec3::new(
                rng.range(0.1, 1.0),
                rng.range(0.1, 1.0),
                rng.range(0.1, 1.0),
            );
        let c = rng.range(-1.0, 1.0);
        min[axis] = c;
        max[axis] = c;
        let face = Aabb::new(min, max);
        let t: [DVec3; 3] = std::array::from_fn(|_| {
            DVec3::new(
                rng.range(-1.5, 1.5),
                rng.range(-1.5, 1.5),
                rng.range(-1.5, 1.5),
            )
        });
        let pad = 1e-9 * face.diagonal();
        let sat = tp_field::mesh_sdf::triangle_box_overlap(&t, &face.padded(pad));
        let rect = super::prep::triangle_meets_rect(&t, axis, &face, pad);
        assert!(!sat || rect, "missed: {t:?} {face:?}");
        hits += usize::from(sat);
        n += usize::from(rect);
    }
    assert!(hits > 2000, "{hits}");
    // And it is not much looser.
    assert!(n < hits + hits / 20, "{n} vs {hits}");
}

#[test]
fn boundary_topology_rule() {
    let none = [0u8; 12];
    let pos = [false; 8];
    let no_faces = [false; 6];
    // No crossings: the star point must have the corners' sign.
    assert!(boundary_is_disks(&pos, &none, &no_faces, false));
    assert!(!boundary_is_disks(&pos, &none, &no_faces, true));
    // One negative corner: a disk whichever the side.
    let mut one = pos;
    one[0] = true;
    let counts_of = |neg: &[bool; 8]| {
        tp_mc::cube::EDGES.map(|[a, b]| u8::from(neg[usize::from(a)] != neg[usize::from(b)]))
    };
    let counts = counts_of(&one);
    assert!(boundary_is_disks(&one, &counts, &no_faces, false));
    assert!(boundary_is_disks(&one, &counts, &no_faces, true));
    // Body diagonal: only the majority (positive) side.
    let mut diag = one;
    diag[7] = true;
    let counts = counts_of(&diag);
    assert!(boundary_is_disks(&diag, &counts, &no_faces, false));
    assert!(!boundary_is_disks(&diag, &counts, &no_faces, true));
    // A crease through one edge (two crossings, all corners positive):
    // a lens, a disk on both sides.
    let mut lens = none;
    lens[0] = 2;
    assert!(boundary_is_disks(&pos, &lens, &no_faces, false));
    assert!(boundary_is_disks(&pos, &lens, &no_faces, true));
    // A crease through two opposite edges of the face z = 0, the
    // face's star point inside (its negative part a band joining the
    // two edges): one loop around lens, band, lens; both parts disks.
    let mut strip = none;
    strip[0] = 2; // x edge at y = 0, z = 0
    strip[1] = 2; // x edge at y = 1, z = 0
    let mut faces = no_faces;
    faces[4] = true; // z = 0: the negative band is connected
    assert!(boundary_is_disks(&pos, &strip, &faces, false));
    assert!(boundary_is_disks(&pos, &strip, &faces, true));
    // The same crossings paired the other way on that face (a lens at
    // each edge): two loops; the negative part is two disks, the
    // positive part an annulus.
    assert!(boundary_is_disks(&pos, &strip, &no_faces, false));
    assert!(!boundary_is_disks(&pos, &strip, &no_faces, true));
}

fn unit_cube(at: DVec3) -> Field {
    Arc::new(
        Transformed::new(
            tp_field::Cuboid { size: DVec3::ONE },
            Similarity::translation(at),
        )
        .unwrap(),
    )
}

/// The signed crossings of the segment `p -> q` of a union of two cubes,
/// the second moved by `at`.
fn cube_pair_crossings(at: DVec3, p: DVec3, q: DVec3) -> Option<u8> {
    let u = Union::new(vec![unit_cube(DVec3::ZERO), unit_cube(at)]).unwrap();
    let mut pieces = Vec::new();
    assert!(u.pieces(&Aabb::new(p, q), &mut pieces));
    let preps = prepare(&pieces, None);
    let refs: Vec<_> = preps.iter().collect();
    let (na, nb) = (u.value(p) < 0.0, u.value(q) < 0.0);
    super::edge_crossings(&u, &refs, p, q, na, nb, None).map(|x| x.count)
}

/// ADR 0011: crossings of faces of two operands that lie exactly in one
/// plane are one point, crossed where the field's sign changes there: a
/// shared face (inside on both sides) is not crossed, coplanar tops of
/// overlapping cubes are crossed once; faces 1e-14 apart are two
/// crossings closer than their brackets, which is not certified.
#[test]
fn coincident_faces_cross_at_one_point() {
    let through = |x: f64| (DVec3::new(x - 0.1, 0.1, 0.2), DVec3::new(x + 0.1, 0.1, 0.2));
    let (p, q) = through(0.5);
    assert_eq!(cube_pair_crossings(DVec3::X, p, q), Some(0));
    // Overlapping by half, tops at z = 0.5 in one plane: one crossing.
    let (p, q) = (DVec3::new(0.3, 0.1, 0.4), DVec3::new(0.3, 0.1, 0.6));
    assert_eq!(
        cube_pair_crossings(DVec3::new(0.5, 0.0, 0.0), p, q),
        Some(1)
    );
    for gap in [1e-14, -1e-14] {
        let (p, q) = through(0.5);
        assert_eq!(
            cube_pair_crossings(DVec3::new(1.0 + gap, 0.0, 0.0), p, q),
            None
        );
    }
}

/// ADR 0011: a cell across a shared face certifies (the face carries none
/// of the regularized surface), a cell across the shared edge of two cubes
/// touching along it certifies with its star point on the edge (the
/// result shrunk), and the same cells with the cubes overlapping or apart
/// by less than the star tests' margin do not.
#[test]
fn cells_across_contacts() {
    let pair = |at: DVec3| Union::new(vec![unit_cube(DVec3::ZERO), unit_cube(at)]).unwrap();
    let cell = |c: DVec3| Aabb::new(c - DVec3::splat(0.013), c + DVec3::splat(0.011));
    assert_eq!(
        check(&pair(DVec3::X), &cell(DVec3::new(0.5, 0.1, 0.2))),
        Ok(())
    );
    let edge = DVec3::new(0.5, 0.5, 0.1);
    let i = info(&pair(DVec3::new(1.0, 1.0, 0.0)), &cell(edge)).unwrap();
    // The faces pierced by the edge separate the two cubes' corners.
    assert_eq!(i.multi, 0b11_0000);
    assert_eq!(i.face_neg & i.multi, 0);
    for d in [1e-13, -1e-13] {
        let at = DVec3::new(1.0 + d, 1.0 + d, 0.0);
        assert!(check(&pair(at), &cell(edge)).is_err(), "{d}");
    }
}
