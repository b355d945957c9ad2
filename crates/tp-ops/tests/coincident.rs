//! Booleans of solids whose faces coincide, touch along an edge or meet at
//! a corner (ADR 0011): certified, with the topology and volume Manifold
//! returns for the same cases (its own test suite), written here in closed
//! form; and random boxes snapped to a coarse grid judged by an
//! independent voxel count.

use std::sync::Arc;

use tp_ops::tp_field::{
    shapes, Cuboid, Cylinder, DAffine3, DQuat, DVec3, Difference, Field, Mesh, Similarity,
    Transformed, Union,
};
use tp_ops::tp_octree::Extraction;
use tp_ops::{certify, Op, Options, Solid};

fn placed(f: Field, translation: DVec3) -> Field {
    let s = Similarity {
        rotation: DQuat::IDENTITY,
        translation,
        scale: 1.0,
    };
    Arc::new(Transformed::new(f, s).unwrap())
}

fn cube(at: DVec3) -> Field {
    placed(Arc::new(Cuboid { size: DVec3::ONE }), at)
}

fn cube_mesh(at: DVec3) -> Mesh {
    shapes::cuboid(DVec3::ONE)
        .transformed(&DAffine3::from_translation(at))
        .unwrap()
}

/// A closed prism over a regular `n`-gon of circumradius `r`, from
/// `z = -h/2` to `h/2`, its caps fans around the axis (so the caps of two
/// such prisms of one height lie exactly in one plane).
fn prism(r: f64, h: f64, n: usize) -> Mesh {
    let mut p = vec![
        DVec3::new(0.0, 0.0, -0.5 * h),
        DVec3::new(0.0, 0.0, 0.5 * h),
    ];
    for i in 0..n {
        let a = std::f64::consts::TAU * i as f64 / n as f64;
        let (s, c) = a.sin_cos();
        p.push(DVec3::new(r * c, r * s, -0.5 * h));
        p.push(DVec3::new(r * c, r * s, 0.5 * h));
    }
    let lo = |i: usize| (2 + 2 * (i % n)) as u32;
    let mut t = Vec::new();
    for i in 0..n {
        let (a, b) = (lo(i), lo(i + 1));
        t.push([0, b, a]);
        t.push([1, a + 1, b + 1]);
        t.push([a, b, b + 1]);
        t.push([a, b + 1, a + 1]);
    }
    Mesh::new(p, t).unwrap()
}

/// A unit cube mesh centred at `at`, then turned by `turn`; every face is
/// cut along the diagonal from its corner of lower coordinates to its
/// corner of higher ones, so two such cubes sharing a face share its two
/// triangles, vertex for vertex (as exported parts sharing a face do).
fn turned_cube_mesh(at: DVec3, turn: DQuat) -> Mesh {
    let corner = |i: usize, j: usize, k: usize| {
        let local = at + DVec3::new(i as f64 - 0.5, j as f64 - 0.5, k as f64 - 0.5);
        turn * local
    };
    let mut p = Vec::new();
    for i in 0..2 {
        for j in 0..2 {
            for k in 0..2 {
                p.push(corner(i, j, k));
            }
        }
    }
    let v = |i: u32, j: u32, k: u32| 4 * i + 2 * j + k;
    // Each face counter-clockwise from outside, from its lowest corner.
    let quads = [
        [v(0, 0, 0), v(0, 0, 1), v(0, 1, 1), v(0, 1, 0)],
        [v(1, 0, 0), v(1, 1, 0), v(1, 1, 1), v(1, 0, 1)],
        [v(0, 0, 0), v(1, 0, 0), v(1, 0, 1), v(0, 0, 1)],
        [v(0, 1, 0), v(0, 1, 1), v(1, 1, 1), v(1, 1, 0)],
        [v(0, 0, 0), v(0, 1, 0), v(1, 1, 0), v(1, 0, 0)],
        [v(0, 0, 1), v(1, 0, 1), v(1, 1, 1), v(0, 1, 1)],
    ];
    let t = quads
        .iter()
        .flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]])
        .collect();
    Mesh::new(p, t).unwrap()
}

fn mesh_solid(m: &Mesh, label: &str) -> Solid {
    Solid::from_mesh(m, label).unwrap()
}

fn at_128() -> Options {
    Options::relative(1.0 / 128.0)
}

/// The extraction is certified, with `components` components of genus
/// `genus` each and a volume within the Hausdorff bound times the area of
/// `volume`.
fn check(name: &str, out: &Extraction, components: usize, genus: u32, volume: f64) {
    let c = &out.certificate;
    assert!(c.certified, "{name}: {:?}", c.problems);
    let t = &c.topology;
    assert_eq!(t.components.len(), components, "{name}");
    for comp in &t.components {
        assert_eq!(comp.genus, Some(genus), "{name}");
    }
    let slack = c.hausdorff_bound * t.area;
    assert!(
        (t.volume - volume).abs() <= slack,
        "{name}: volume {} against {volume} (slack {slack})",
        t.volume
    );
}

/// A cylinder minus a narrower one of the same height: a tube.
fn tube() -> Field {
    let cylinder = |radius: f64| -> Field {
        Arc::new(Cylinder {
            radius,
            height: 1.0,
        })
    };
    Arc::new(Difference::new(cylinder(1.0), vec![cylinder(0.8)]).unwrap())
}

/// A cube minus two cubes of its height moved diagonally: two posts.
fn posts() -> Field {
    let d = DVec3::new(0.3, 0.3, 0.0);
    Arc::new(Difference::new(cube(DVec3::ZERO), vec![cube(d), cube(-d)]).unwrap())
}

/// The cube moved to touch the one at the origin along a face, an edge
/// and a corner, with the components of their union.
const CONTACTS: [(&str, DVec3, usize); 3] = [
    ("shared face", DVec3::X, 1),
    ("shared edge", DVec3::new(1.0, 1.0, 0.0), 2),
    ("shared corner", DVec3::ONE, 2),
];

fn field_of(f: Field) -> Solid {
    Solid::from_field(f, "scene")
}

/// The table of issue 23, as primitives: one certified answer each, with
/// Manifold's topology (its Boolean tests `Coplanar`, `EdgeUnion`,
/// `CornerUnion`, `Perturb`).
#[test]
fn table_rows_as_primitives() {
    let o = DVec3::ZERO;
    let union = |b: Field| -> Field { Arc::new(Union::new(vec![cube(o), b]).unwrap()) };
    for (name, moved, comps) in CONTACTS {
        let out = certify(field_of(union(cube(moved))), &at_128()).unwrap();
        check(name, &out, comps, 0, 2.0);
    }
    // A tube: the caps of the subtracted cylinder lie in the part's.
    let out = certify(field_of(tube()), &at_128()).unwrap();
    check("tube", &out, 1, 1, std::f64::consts::PI * 0.36);
    // Two cuts of the full height leave two posts.
    let out = certify(field_of(posts()), &at_128()).unwrap();
    check("two posts", &out, 2, 0, 2.0 * 0.09);
}

/// The same rows with the solids as meshes whose shared faces have the
/// same vertices (as exported CAD parts have).
#[test]
fn table_rows_as_meshes() {
    let a = mesh_solid(&cube_mesh(DVec3::ZERO), "a");
    for (name, moved, comps) in CONTACTS {
        let b = mesh_solid(&cube_mesh(moved), "b");
        let out = certify(Op::Union.combine(&a, &b).unwrap(), &at_128()).unwrap();
        check(name, &out, comps, 0, 2.0);
        // Touching solids meet in no volume (their bounds meet in a flat box).
        let out = certify(Op::Intersection.combine(&a, &b).unwrap(), &at_128()).unwrap();
        check(&format!("{name}, intersection"), &out, 0, 0, 0.0);
    }
    let (outer, inner) = (prism(1.0, 1.0, 12), prism(0.8, 1.0, 12));
    // A regular 12-gon of circumradius r has area 3 r^2; the height is 1.
    let area = |r: f64| 3.0 * r * r;
    let tube = Op::Difference
        .combine(&mesh_solid(&outer, "outer"), &mesh_solid(&inner, "inner"))
        .unwrap();
    let out = certify(tube, &at_128()).unwrap();
    check("tube", &out, 1, 1, area(1.0) - area(0.8));
    let d = DVec3::new(0.3, 0.3, 0.0);
    let cut = Op::Difference
        .combine(&a, &mesh_solid(&cube_mesh(d), "b"))
        .unwrap();
    let posts = Op::Difference
        .combine(&cut, &mesh_solid(&cube_mesh(-d), "c"))
        .unwrap();
    let out = certify(posts, &at_128()).unwrap();
    check("two posts", &out, 2, 0, 2.0 * 0.09);
}

/// A cube intersected with the union of a cube touching it at a corner and
/// a small cube inside it: one component, the small cube (the corner
/// contact adds no volume, and the cells about it carry neighbouring faces
/// that do not reach them).
#[test]
fn a_corner_contact_inside_an_intersection_adds_nothing() {
    let a = mesh_solid(&cube_mesh(DVec3::ZERO), "a");
    let small = shapes::cuboid(DVec3::splat(0.2))
        .transformed(&DAffine3::from_translation(DVec3::splat(-0.2)))
        .unwrap();
    let mut b = cube_mesh(DVec3::ONE);
    b.append(&small).unwrap();
    let b = mesh_solid(&b, "b");
    let out = certify(Op::Intersection.combine(&a, &b).unwrap(), &at_128()).unwrap();
    check("corner and small cube", &out, 1, 0, 0.008);
}

/// A turn off every axis.
fn turn() -> DQuat {
    DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.65)
}

/// The table's rows turned as a whole, as primitives (a scene whose root
/// is a rotation is extracted in its node's frame) and as turned meshes
/// sharing the contact's vertices (and the face's triangles): union,
/// intersection (empty) and difference. The star point of an edge contact
/// is a point of the shared edge's line, exact on the planes through it
/// though its coordinates are rounded. The turned difference across a
/// shared face is not certified: at the face's corners the two cubes' side
/// faces are coplanar only up to rounding (a near-coincidence, reported);
/// the mesh written is closed all the same.
#[test]
fn table_rows_turned_off_the_axes() {
    let turned = |f: Field| -> Field {
        let s = Similarity {
            rotation: turn(),
            translation: DVec3::new(0.1, -0.2, 0.3),
            scale: 1.0,
        };
        Arc::new(Transformed::new(f, s).unwrap())
    };
    let o = DVec3::ZERO;
    let union = |b: Field| -> Field { Arc::new(Union::new(vec![cube(o), b]).unwrap()) };
    for (name, moved, comps) in CONTACTS {
        let out = certify(field_of(turned(union(cube(moved)))), &at_128()).unwrap();
        check(name, &out, comps, 0, 2.0);
    }
    let out = certify(field_of(turned(tube())), &at_128()).unwrap();
    check("tube", &out, 1, 1, std::f64::consts::PI * 0.36);
    let out = certify(field_of(turned(posts())), &at_128()).unwrap();
    check("two posts", &out, 2, 0, 2.0 * 0.09);
    // Meshes.
    let a = mesh_solid(&turned_cube_mesh(o, turn()), "a");
    for (name, moved, comps) in CONTACTS {
        let b = mesh_solid(&turned_cube_mesh(moved, turn()), "b");
        let out = certify(Op::Union.combine(&a, &b).unwrap(), &at_128()).unwrap();
        check(name, &out, comps, 0, 2.0);
        let out = certify(Op::Intersection.combine(&a, &b).unwrap(), &at_128()).unwrap();
        check(&format!("{name}, intersection"), &out, 0, 0, 0.0);
        let out = certify(Op::Difference.combine(&a, &b).unwrap(), &at_128()).unwrap();
        if name != "shared face" || out.certificate.certified {
            check(&format!("{name}, difference"), &out, 1, 0, 1.0);
        }
        // Certified or not, the mesh written is closed (holes beside
        // uncertified cells are fanned shut).
        let t = &out.certificate.topology;
        assert!(t.closed && t.oriented, "{name}: {t:?}");
    }
}

/// Contacts that are not exact coincidences are not perturbed: a gap or an
/// overlap of 1e-14 or 1e-9 between two cubes is resolved or reported, never
/// merged or split by the rule; 1e-3 is certified as it is.
#[test]
fn near_coincidences_stay_what_they_are() {
    for (delta, apart) in [
        (1e-14, true),
        (-1e-14, false),
        (1e-9, true),
        (-1e-9, false),
        (1e-3, true),
        (-1e-3, false),
    ] {
        let moved = cube(DVec3::new(1.0 + delta, 0.0, 0.0));
        let f: Field = Arc::new(Union::new(vec![cube(DVec3::ZERO), moved]).unwrap());
        let out = certify(field_of(f), &at_128()).unwrap();
        let c = &out.certificate;
        let want = if apart { 2 } else { 1 };
        if c.certified {
            assert_eq!(c.topology.components.len(), want, "delta {delta}");
        } else {
            assert!(delta.abs() < 1e-6, "delta {delta}: {:?}", c.problems);
        }
    }
    // Along an edge: overlapping by 1e-11 (a thin prism joins them) and
    // apart by as much. Below the star tests' margin, so only an exact
    // contact may be taken as touching.
    for (delta, want) in [(-1e-11, 1), (1e-11, 2)] {
        let moved = cube(DVec3::new(1.0 + delta, 1.0 + delta, 0.0));
        let f: Field = Arc::new(Union::new(vec![cube(DVec3::ZERO), moved]).unwrap());
        let out = certify(field_of(f), &at_128()).unwrap();
        let c = &out.certificate;
        if c.certified {
            assert_eq!(c.topology.components.len(), want, "edge, delta {delta}");
        }
    }
}

/// A tiny deterministic generator (SplitMix64).
struct Rng(u64);

impl Rng {
    fn below(&mut self, n: u64) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        (z ^ (z >> 31)) % n
    }
}

/// Grid cells per axis and their size: boxes are unions of these voxels.
const N: usize = 6;
const STEP: f64 = 0.25;

type Voxels = Vec<bool>;

fn vidx(x: usize, y: usize, z: usize) -> usize {
    x + N * (y + N * z)
}

/// What the voxel oracle says of a set of voxels, read as the regularized
/// solid shrunk infinitesimally (voxels sharing a face are connected,
/// sharing only an edge or a corner they are not; empty voxels touching in
/// any way are connected): the number of boundary shells, the Euler
/// characteristic of the boundary and the volume.
fn oracle(v: &Voxels) -> (usize, i64, f64) {
    let filled = |x: i64, y: i64, z: i64| {
        let n = N as i64;
        (0..n).contains(&x)
            && (0..n).contains(&y)
            && (0..n).contains(&z)
            && v[vidx(x as usize, y as usize, z as usize)]
    };
    // chi(boundary) = 2 chi(open interior) = -2 chi_c(interior), the
    // interior being the open cells (voxels, faces, edges, vertices) all of
    // whose surrounding voxels are filled.
    let n = N as i64;
    let mut chi_c = 0i64;
    for x in -1..=n {
        for y in -1..=n {
            for z in -1..=n {
                // The voxel with lowest corner (x, y, z) and the cells at
                // its lowest corner: vertex, 3 edges, 3 faces.
                let all = |dx: &[i64], dy: &[i64], dz: &[i64]| {
                    dx.iter().all(|&i| {
                        dy.iter()
                            .all(|&j| dz.iter().all(|&k| filled(x + i, y + j, z + k)))
                    })
                };
                let (both, one) = (&[-1, 0][..], &[0][..]);
                chi_c -= i64::from(all(one, one, one));
                chi_c += i64::from(all(both, one, one))
                    + i64::from(all(one, both, one))
                    + i64::from(all(one, one, both));
                chi_c -= i64::from(all(both, both, one))
                    + i64::from(all(both, one, both))
                    + i64::from(all(one, both, both));
                chi_c += i64::from(all(both, both, both));
            }
        }
    }
    let chi = -2 * chi_c;
    // Shells: pairs (solid component, empty component) that touch, solid
    // voxels 6-connected, empty ones 26-connected (with the outside).
    let m = N + 2;
    let id = |x: usize, y: usize, z: usize| x + m * (y + m * z);
    let full = |x: usize, y: usize, z: usize| filled(x as i64 - 1, y as i64 - 1, z as i64 - 1);
    let mut label = vec![usize::MAX; m * m * m];
    let mut count = 0;
    for start in 0..m * m * m {
        if label[start] != usize::MAX {
            continue;
        }
        let (sx, sy, sz) = (start % m, start / m % m, start / (m * m));
        let solid = full(sx, sy, sz);
        let mut stack = vec![(sx, sy, sz)];
        label[start] = count;
        while let Some((x, y, z)) = stack.pop() {
            for dx in -1i64..=1 {
                for dy in -1i64..=1 {
                    for dz in -1i64..=1 {
                        let k = dx.abs() + dy.abs() + dz.abs();
                        if k == 0 || (solid && k > 1) {
                            continue;
                        }
                        let (a, b, c) = (x as i64 + dx, y as i64 + dy, z as i64 + dz);
                        if [a, b, c].iter().any(|&q| q < 0 || q >= m as i64) {
                            continue;
                        }
                        let (a, b, c) = (a as usize, b as usize, c as usize);
                        if full(a, b, c) == solid && label[id(a, b, c)] == usize::MAX {
                            label[id(a, b, c)] = count;
                            stack.push((a, b, c));
                        }
                    }
                }
            }
        }
        count += 1;
    }
    let mut pairs = std::collections::BTreeSet::new();
    for z in 0..m {
        for y in 0..m {
            for x in 0..m {
                for (a, b, c) in [(x + 1, y, z), (x, y + 1, z), (x, y, z + 1)] {
                    if a < m && b < m && c < m && full(x, y, z) != full(a, b, c) {
                        let (p, q) = (label[id(x, y, z)], label[id(a, b, c)]);
                        pairs.insert((p.min(q), p.max(q)));
                    }
                }
            }
        }
    }
    let volume = v.iter().filter(|&&b| b).count() as f64 * STEP.powi(3);
    (pairs.len(), chi, volume)
}

/// Random boxes on a coarse grid (faces, edges and corners coincide
/// often), combined by union and difference: whenever the octree
/// certifies, the boundary has the voxel count's shells, Euler
/// characteristic and volume; and nearly every case certifies.
#[test]
fn snapped_boxes_match_the_voxel_count() {
    let mut rng = Rng(23);
    let (mut certified, mut runs_total, cases) = (0, 0, 40);
    for case in 0..cases {
        let mut field: Option<Field> = None;
        let mut voxels: Voxels = vec![false; N * N * N];
        for k in 0..3 + rng.below(2) {
            let mut lo = [0usize; 3];
            let mut hi = [0usize; 3];
            for a in 0..3 {
                let p = rng.below(N as u64) as usize;
                let q = rng.below(N as u64) as usize;
                lo[a] = p.min(q);
                hi[a] = p.max(q) + 1;
            }
            let centre =
                DVec3::from_array(std::array::from_fn(|a| 0.5 * (lo[a] + hi[a]) as f64 * STEP));
            let size = DVec3::from_array(std::array::from_fn(|a| (hi[a] - lo[a]) as f64 * STEP));
            let b = placed(Arc::new(Cuboid { size }), centre);
            let inside = |x: usize, y: usize, z: usize| {
                (0..3).all(|a| (lo[a]..hi[a]).contains(&[x, y, z][a]))
            };
            let subtract = k > 0 && rng.below(3) == 0;
            field = Some(match field {
                None => b,
                Some(f) if subtract => Arc::new(Difference::new(f, vec![b]).unwrap()),
                Some(f) => Arc::new(Union::new(vec![f, b]).unwrap()),
            });
            for z in 0..N {
                for y in 0..N {
                    for x in 0..N {
                        if inside(x, y, z) {
                            voxels[vidx(x, y, z)] = !subtract;
                        }
                    }
                }
            }
        }
        let (shells, chi, volume) = oracle(&voxels);
        if shells == 0 {
            continue;
        }
        // As built, and every fourth case turned as a whole (extracted in
        // its node's frame).
        let field = field.unwrap();
        let turned: Field = Arc::new(
            Transformed::new(
                field.clone(),
                Similarity {
                    rotation: turn(),
                    translation: DVec3::new(0.3, -0.1, 0.2),
                    scale: 1.0,
                },
            )
            .unwrap(),
        );
        let runs = if case % 4 == 0 {
            vec![field, turned]
        } else {
            vec![field]
        };
        for f in runs {
            runs_total += 1;
            let out = certify(field_of(f), &Options::relative(1.0 / 64.0)).unwrap();
            let c = &out.certificate;
            if !c.certified {
                continue;
            }
            certified += 1;
            let t = &c.topology;
            assert_eq!(t.components.len(), shells, "case {case}");
            assert_eq!(t.euler, chi, "case {case}");
            let slack = c.hausdorff_bound * t.area;
            assert!((t.volume - volume).abs() <= slack, "case {case}");
        }
    }
    eprintln!("{certified} of {runs_total} snapped runs certified");
    assert!(
        certified >= runs_total * 3 / 4,
        "{certified} of {runs_total} certified"
    );
}

/// The voxel oracle itself, on solids whose answer is known: a box, two
/// boxes sharing an edge, a box with a cavity, a ring (genus 1).
#[test]
fn voxel_oracle_knows_closed_forms() {
    let set = |cells: &[(usize, usize, usize)]| {
        let mut v = vec![false; N * N * N];
        for &(x, y, z) in cells {
            v[vidx(x, y, z)] = true;
        }
        v
    };
    let block = |lo: usize, hi: usize| {
        let mut c = Vec::new();
        for z in lo..hi {
            for y in lo..hi {
                for x in lo..hi {
                    c.push((x, y, z));
                }
            }
        }
        c
    };
    let one = oracle(&set(&[(1, 1, 1)]));
    assert_eq!((one.0, one.1), (1, 2));
    let edge = oracle(&set(&[(1, 1, 1), (2, 2, 1)]));
    assert_eq!((edge.0, edge.1), (2, 4));
    let corner = oracle(&set(&[(1, 1, 1), (2, 2, 2)]));
    assert_eq!((corner.0, corner.1), (2, 4));
    let face = oracle(&set(&[(1, 1, 1), (2, 1, 1)]));
    assert_eq!((face.0, face.1), (1, 2));
    let mut hollow = block(1, 4);
    hollow.retain(|&c| c != (2, 2, 2));
    let h = oracle(&set(&hollow));
    assert_eq!((h.0, h.1), (2, 4));
    let mut ring = block(1, 4);
    ring.retain(|&(x, y, _)| (x, y) != (2, 2));
    let r = oracle(&set(&ring));
    assert_eq!((r.0, r.1), (1, 0));
    assert_eq!(r.2, 24.0 * STEP.powi(3));
}
