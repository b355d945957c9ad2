//! Tests of the polygonizer on hand-made and built trees.

use super::*;
use crate::octree::{Leaf, LeafKind, Octree};
use tp_field::testing::Rng;
use tp_field::{Aabb, Interval};

/// A field that is zero everywhere: root refinement then stops at the
/// first secant point, i.e. linear interpolation of the samples.
struct Flat;
impl ScalarField for Flat {
    fn value(&self, _: DVec3) -> f64 {
        0.0
    }
    fn interval(&self, _: &Aabb) -> Interval {
        Interval::ZERO
    }
}

fn signed(rng: &mut Rng, neg: bool) -> f64 {
    let m = 0.25 + rng.f64();
    if neg {
        -m
    } else {
        m
    }
}

/// A coarse cell (level 2 of depth 3, lattice size 2) with case `case`
/// next to a neighbour split into eight finer cells across face `face`.
/// The finer cells' samples on the shared face interpolate the coarse
/// face bilinearly (so the coarse face passes E and F), the rest are
/// random. Returns the mesh and the number of patch failures.
fn coarse_next_to_fine(case: u8, face: u8, rng: &mut Rng) -> (tp_field::Mesh, usize) {
    let (axis, side) = (usize::from(face / 2), u32::from(face % 2));
    let a_min = [2u32; 3];
    let mut b_min = a_min;
    if side == 1 {
        b_min[axis] += 2;
    } else {
        b_min[axis] -= 2;
    }
    let mut samples: Vec<([u32; 3], f64)> = Vec::new();
    let mut value = std::collections::HashMap::new();
    for c in 0..8 {
        let p = Corner::new(c).of(a_min, 2);
        let v = signed(rng, case >> c & 1 == 1);
        value.insert(p, v);
    }
    // The shared face plane's coordinate.
    let plane = a_min[axis] + 2 * side;
    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
    let face_value = |p: [u32; 3], value: &std::collections::HashMap<[u32; 3], f64>| {
        // Bilinear interpolation of the coarse face corners.
        let su = f64::from(p[u] - a_min[u]) / 2.0;
        let sv = f64::from(p[v] - a_min[v]) / 2.0;
        let at = |du: u32, dv: u32| {
            let mut q = p;
            q[u] = a_min[u] + 2 * du;
            q[v] = a_min[v] + 2 * dv;
            value[&q]
        };
        (1.0 - su) * (1.0 - sv) * at(0, 0)
            + su * (1.0 - sv) * at(1, 0)
            + (1.0 - su) * sv * at(0, 1)
            + su * sv * at(1, 1)
    };
    for x in 0..3 {
        for y in 0..3 {
            for z in 0..3 {
                let p = [b_min[0] + x, b_min[1] + y, b_min[2] + z];
                if value.contains_key(&p) {
                    continue;
                }
                let val = if p[axis] == plane {
                    let mut f = face_value(p, &value);
                    let centre = p[u] == a_min[u] + 1 && p[v] == a_min[v] + 1;
                    let corners = [(0, 0), (2, 0), (2, 2), (0, 2)].map(|(du, dv)| {
                        let mut q = p;
                        q[u] = a_min[u] + du;
                        q[v] = a_min[v] + dv;
                        value[&q] < 0.0
                    });
                    let ambiguous = (0..4).all(|i| corners[i] != corners[(i + 1) % 4]);
                    if centre && ambiguous {
                        // The coarse face joins its positive corners.
                        f = f.abs().max(0.1);
                    }
                    if f == 0.0 {
                        f = 1e-3;
                    }
                    f
                } else {
                    let neg = rng.f64() < 0.5;
                    signed(rng, neg)
                };
                value.insert(p, val);
            }
        }
    }
    samples.extend(value.iter().map(|(&p, &v)| (p, v)));
    samples.sort_by_key(|s| s.0);
    let mut leaves = vec![Leaf {
        level: 2,
        min: a_min,
        kind: LeafKind::Surface,
    }];
    leaves.extend((0..8).map(|c| Leaf {
        level: 3,
        min: Corner::new(c).of(b_min, 1),
        kind: LeafKind::Surface,
    }));
    let tree = Octree::from_parts(3, leaves, &samples);
    let out = polygonize(&tree, &Flat, &tp_field::exec::Exec::new()).unwrap();
    (out.mesh, out.failures)
}

/// Every Marching Cubes case of a coarse cell, with finer neighbours on
/// each of its faces in turn: the coarse polygons pass through the finer
/// crossings, so no mesh edge inside the shared face is a boundary edge
/// (a crack), and every walk succeeds.
#[test]
fn every_case_with_finer_neighbours_on_every_face_is_crack_free() {
    let mut rng = Rng::new(2026);
    let mut patched = 0usize;
    for face in 0..6u8 {
        let (axis, side) = (usize::from(face / 2), face % 2);
        let plane = 2.0 + 2.0 * f64::from(side);
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        for case in 1..255u8 {
            for _ in 0..3 {
                let (mesh, failures) = coarse_next_to_fine(case, face, &mut rng);
                assert_eq!(failures, 0, "case {case:#010b}, face {face}");
                let mut count = std::collections::HashMap::new();
                for t in mesh.triangles() {
                    for k in 0..3 {
                        let (a, b) = (t[k], t[(k + 1) % 3]);
                        *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
                    }
                }
                let pos = mesh.positions();
                for (&(a, b), &n) in &count {
                    assert!(n <= 2, "non-manifold edge, case {case:#010b}, face {face}");
                    if n == 2 {
                        continue;
                    }
                    let m = 0.5 * (pos[a as usize] + pos[b as usize]);
                    let inside_face = (m[axis] - plane).abs() < 1e-12
                        && m[u] > 2.0 + 1e-9
                        && m[u] < 4.0 - 1e-9
                        && m[v] > 2.0 + 1e-9
                        && m[v] < 4.0 - 1e-9;
                    assert!(
                        !inside_face,
                        "crack on the shared face: case {case:#010b}, face {face}, edge {m}"
                    );
                }
                patched += usize::from(mesh.positions().iter().any(|p| {
                    (p[axis] - plane).abs() < 1e-12
                        && p[u] > 2.0
                        && p[u] < 4.0
                        && p[v] > 2.0
                        && p[v] < 4.0
                }));
            }
        }
    }
    // Most configurations put finer crossings inside the shared face.
    assert!(patched > 1000, "{patched}");
}

/// Whether leaf `i` of `tree` is a certified surface leaf that is not
/// plain only because a neighbour at its level was split.
fn next_to_refined(tree: &Octree, i: usize) -> bool {
    let leaf = &tree.leaves()[i];
    let s = tree.lattice_size(leaf.level);
    tree.plain_leaf(i).is_none()
        && leaf.kind == LeafKind::Surface
        && (0..27u32).any(|d| {
            let off = [d % 3, d / 3 % 3, d / 9];
            let moved = off.iter().filter(|&&o| o != 1).count();
            let m: Option<Vec<u32>> = (0..3)
                .map(|k| (leaf.min[k] + off[k] * s).checked_sub(s))
                .collect();
            (1..=2).contains(&moved)
                && m.is_some_and(|m| {
                    tree.leaves().iter().any(|l| {
                        l.level > leaf.level
                            && (0..3).all(|k| l.min[k] >= m[k] && l.min[k] < m[k] + s)
                    })
                })
        })
}

/// The loops of plain leaves, taken from the table of lone cells, are
/// the general polygonizer's: on trees with cells split below the eps
/// level next to certified leaves (nearly touching balls), edges
/// crossed twice (a bar's crease) and faces with four crossings, the
/// meshes with and without the table are the same, and the trees hold
/// plain leaves of each kind and leaves that are not plain for each
/// reason.
#[test]
fn plain_leaves_polygonize_as_the_general_path() {
    use std::sync::Arc;
    use tp_field::{shapes, DQuat, Field, MeshSdf, Similarity, Sphere, Torus, Transformed};
    use tp_field::{Mesh, Union};
    let moved = |m: &Mesh, rot: DQuat, c: DVec3| -> Field {
        let p = m.positions().iter().map(|&p| rot * p + c).collect();
        let m = Mesh::new(p, m.triangles().to_vec()).unwrap();
        Arc::new(MeshSdf::new(&m).unwrap())
    };
    let ball = |c: DVec3| -> Field {
        Arc::new(Transformed::new(Sphere { radius: 1.0 }, Similarity::translation(c)).unwrap())
    };
    let axis = DVec3::new(1.0, 0.31, -0.17).normalize();
    let sphere = shapes::uv_sphere(1.0, 48, 24);
    let bar = shapes::cuboid(DVec3::new(0.6, 0.5, 2.0));
    let tilt = DQuat::from_axis_angle(DVec3::new(0.3, 1.0, 0.2).normalize(), 0.7);
    // Two unit balls at -a and b.
    let pair =
        |a: DVec3, b: DVec3| -> Field { Arc::new(Union::new(vec![ball(-a), ball(b)]).unwrap()) };
    let fields: Vec<(Field, f64)> = vec![
        (
            pair(axis * 1.003, axis * 1.003 + DVec3::Y * 0.01),
            1.0 / 16.0,
        ),
        (
            Arc::new(
                Union::new(vec![
                    moved(&sphere, DQuat::IDENTITY, -axis * 1.004),
                    moved(&bar, tilt, axis * 0.9),
                ])
                .unwrap(),
            ),
            1.0 / 24.0,
        ),
        (
            Arc::new(Torus {
                major: 1.0,
                minor: 0.3,
            }),
            1.0 / 20.0,
        ),
        // Overlapping a little: a thin neck, which crosses some faces
        // four times with the inside connected across them.
        (
            pair(axis * 0.995, axis * 0.995 + DVec3::Z * 0.013),
            1.0 / 16.0,
        ),
        // A plate 0.8 cells thick at 45 degrees to x and y: on most
        // faces normal to z that it crosses, the two corners on one
        // diagonal are inside it and the other two outside.
        (
            moved(
                &shapes::cuboid(DVec3::new(0.08, 2.0, 2.0)),
                DQuat::from_rotation_z(std::f64::consts::FRAC_PI_4),
                DVec3::new(0.013, 0.021, 0.0),
            ),
            -0.1,
        ),
        // The same with a gap of the plate's width between two slabs:
        // the outside is connected across those faces.
        (
            Arc::new(
                Union::new(
                    [-1.0, 1.0]
                        .map(|side| {
                            let n = DVec3::new(1.0, 1.0, 0.0).normalize();
                            moved(
                                &shapes::cuboid(DVec3::new(0.5, 2.0, 2.0)),
                                DQuat::from_rotation_z(std::f64::consts::FRAC_PI_4),
                                DVec3::new(0.013, 0.021, 0.0) + n * side * 0.29,
                            )
                        })
                        .to_vec(),
                )
                .unwrap(),
            ),
            -0.1,
        ),
    ];
    let (mut plain, mut multi, mut inside, mut doubled, mut beside) = (0, 0, 0, 0, 0);
    for (f, eps) in &fields {
        let options = crate::Options {
            // A negative eps stands for an absolute one.
            eps: if *eps > 0.0 {
                crate::Eps::Relative(*eps)
            } else {
                crate::Eps::Absolute(-eps)
            },
            ..crate::Options::default()
        };
        let tree = Octree::build(&**f, &options).unwrap();
        let exec = tp_field::exec::Exec::new();
        let fast = polygonize_with(&tree, &**f, &exec, Knobs::default()).unwrap();
        let slow = polygonize_with(
            &tree,
            &**f,
            &exec,
            Knobs {
                use_plain: false,
                ..Knobs::default()
            },
        )
        .unwrap();
        // (Compared whole, without printing the meshes.)
        let same = fast.failures == slow.failures
            && fast.features == slow.features
            && fast.mesh.triangles() == slow.mesh.triangles()
            && fast.mesh.positions() == slow.mesh.positions();
        assert!(
            same,
            "eps {eps}: the table's loops differ from the general path's"
        );
        for i in 0..tree.leaves().len() {
            match tree.plain_leaf(i) {
                Some((case, face_neg)) => {
                    plain += 1;
                    // A face whose corners alternate in sign.
                    let checker = tp_mc::cube::FACES.iter().any(|f| {
                        let n = f.map(|c| case >> c & 1);
                        n[0] == n[2] && n[1] == n[3] && n[0] != n[1]
                    });
                    multi += usize::from(checker);
                    inside += usize::from(checker && face_neg != 0);
                }
                None if tree.leaf_case(i).is_some() => {
                    doubled += usize::from(tree.hints().plain[i] == crate::octree::NOT_PLAIN);
                    beside += usize::from(next_to_refined(&tree, i));
                }
                None => {}
            }
        }
    }
    eprintln!(
        "plain {plain}, with faces of four crossings {multi} (inside star {inside}), \
         crossed twice {doubled}, next to split cells {beside}"
    );
    assert!(plain > 1000 && inside > 0 && multi > inside && doubled > 0 && beside > 0);
}

/// A flat leaf's bound is measured on its polygon: on a box turned about
/// its vertical axis, the crease and corner leaves (several planes) hold
/// their surface exactly with the feature pass's face points, and without
/// them (the fans then cut across the creases on the cells' faces) those
/// leaves report bounds of their diagonals, larger than an eps cell's,
/// and are listed to be split; a feature vertex moved off its crease or
/// corner raises the bound by as much.
#[test]
fn flat_leaf_bounds_see_missing_face_points_and_misplaced_vertices() {
    let q = tp_field::DQuat::from_rotation_z(17f64.to_radians());
    let cube = tp_field::tp_mesh::shapes::cuboid(DVec3::new(1.0, 0.7, 0.5));
    let turned: Vec<DVec3> = cube.positions().iter().map(|&p| q * p).collect();
    let mesh = tp_field::Mesh::new(turned, cube.triangles().to_vec()).unwrap();
    let f = tp_field::MeshSdf::new(&mesh).unwrap();
    let o = crate::Options {
        eps: crate::Eps::Relative(1.0 / 64.0),
        ..crate::Options::default()
    };
    let tree = Octree::build(&f, &o).unwrap();
    let several = (0..tree.leaves().len())
        .filter(|&i| tree.planar(i).is_some_and(|p| p.planes().len() > 1))
        .count();
    assert!(several > 0);
    let exec = Exec::new();
    let with = polygonize_with(&tree, &f, &exec, Knobs::default()).unwrap();
    assert!(with.coarse.is_empty());
    assert!(
        with.flat_bound < 1e-6 * tree.eps_diagonal(),
        "{}",
        with.flat_bound
    );
    let without = polygonize_with(
        &tree,
        &f,
        &exec,
        Knobs {
            face_points: false,
            ..Knobs::default()
        },
    )
    .unwrap();
    assert!(!without.coarse.is_empty());
    assert!(without.flat_bound > tree.eps_diagonal());
    // A feature vertex moved off its crease or corner (by 1/1000 of an eps
    // cell's diagonal, a direction off every face and crease) is seen by
    // the bound: it holds the distance from the vertex to the point where
    // the planes meet.
    let d = 1e-3 * tree.eps_diagonal() * DVec3::new(1.0, 2.0, 3.0).normalize();
    let nudged = polygonize_with(
        &tree,
        &f,
        &exec,
        Knobs {
            nudge: d,
            ..Knobs::default()
        },
    )
    .unwrap();
    assert!(
        nudged.flat_bound >= d.length(),
        "{} < {}",
        nudged.flat_bound,
        d.length()
    );
    assert!(
        nudged.flat_bound < 2.0 * d.length(),
        "{}",
        nudged.flat_bound
    );
}
