//! Unions of 2 to 10 convex sets (balls, boxes turned at random angles to
//! the lattice, and octahedra given as triangle meshes) against the nerve theorem (docs/design.md section 7):
//! the union is homotopy equivalent to the nerve of the cover, so
//! `chi(union) = sum over subsets I with a common point of (-1)^(|I|+1)`,
//! its components are those of the overlap graph, and the boundary of the
//! solid has `chi = 2 chi(union)`. Intersections are decided by an
//! independent convex minimization (not by tp), and configurations whose
//! answer is within a margin of changing are discarded.

mod common;

use std::sync::atomic::{AtomicUsize, Ordering};

use common::{ball, octahedron, outer_shells, rotated_box};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use tp_field::{DQuat, DVec3, Field, Union};
use tp_octree::{extract, Eps, Options};

#[derive(Clone, Debug)]
enum Convex {
    Ball {
        c: DVec3,
        r: f64,
    },
    /// A box of half-sizes `h`, turned by `rot` (an algebraic primitive:
    /// its edges are sharp creases at an angle to the lattice).
    Box {
        c: DVec3,
        h: DVec3,
        rot: DQuat,
    },
    /// A regular octahedron `|x| + |y| + |z| <= r` (after rotation),
    /// handed to tp as a triangle mesh: a convex polytope.
    Octahedron {
        c: DVec3,
        r: f64,
        rot: DQuat,
    },
}

impl Convex {
    /// Signed distance (convex), written here independently of tp-field.
    fn sd(&self, p: DVec3) -> f64 {
        match *self {
            Convex::Ball { c, r } => (p - c).length() - r,
            Convex::Box { c, h, rot } => {
                let q = (rot.inverse() * (p - c)).abs() - h;
                q.max(DVec3::ZERO).length() + q.max_element().min(0.0)
            }
            // Not a distance, but convex with the polytope as its
            // sublevel set (max of the face planes' signed distances).
            Convex::Octahedron { c, r, rot } => {
                let q = rot.inverse() * (p - c);
                (q.x.abs() + q.y.abs() + q.z.abs() - r) / 3f64.sqrt()
            }
        }
    }

    fn grad(&self, p: DVec3) -> DVec3 {
        let e = 1e-7;
        let d = |v: DVec3| (self.sd(p + e * v) - self.sd(p - e * v)) / (2.0 * e);
        DVec3::new(d(DVec3::X), d(DVec3::Y), d(DVec3::Z))
    }

    fn field(&self) -> Field {
        match *self {
            Convex::Ball { c, r } => ball(c, r),
            Convex::Box { c, h, rot } => rotated_box(c, 2.0 * h, rot),
            Convex::Octahedron { c, r, rot } => {
                std::sync::Arc::new(tp_field::MeshSdf::new(&octahedron(c, r, rot)).unwrap())
            }
        }
    }
}

/// `min_x max_i sd_i(x)` by a subgradient method with decreasing steps:
/// negative means the sets share a point (the value is attained there).
fn min_max(sets: &[&Convex]) -> f64 {
    let mut x = sets.iter().map(|s| match s {
        Convex::Ball { c, .. } | Convex::Box { c, .. } | Convex::Octahedron { c, .. } => *c,
    });
    let n = sets.len() as f64;
    let mut p = x.by_ref().fold(DVec3::ZERO, |a, c| a + c) / n;
    let phi = |p: DVec3| sets.iter().map(|s| s.sd(p)).fold(f64::MIN, f64::max);
    let mut best = phi(p);
    let mut step = 0.3;
    for _ in 0..3000 {
        let (i, _) = sets
            .iter()
            .enumerate()
            .map(|(i, s)| (i, s.sd(p)))
            .fold((0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
        let g = sets[i].grad(p);
        if g.length() < 1e-12 {
            break;
        }
        p -= step * g.normalize();
        step *= 0.997;
        best = best.min(phi(p));
    }
    best
}

/// Components of the union and its Euler characteristic from the nerve,
/// or `None` when some intersection is too close to call.
fn nerve(sets: &[Convex], margin: f64) -> Option<(usize, i64)> {
    let n = sets.len();
    let mut chi = 0i64;
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], i: usize) -> usize {
        if p[i] != i {
            let r = find(p, p[i]);
            p[i] = r;
        }
        p[i]
    }
    for mask in 1u32..(1 << n) {
        let members: Vec<&Convex> = (0..n)
            .filter(|&i| mask >> i & 1 == 1)
            .map(|i| &sets[i])
            .collect();
        let v = if members.len() == 1 {
            -1.0
        } else {
            min_max(&members)
        };
        if v.abs() < margin {
            return None;
        }
        if v < 0.0 {
            chi += if members.len() % 2 == 1 { 1 } else { -1 };
            if members.len() == 2 {
                let idx: Vec<usize> = (0..n).filter(|&i| mask >> i & 1 == 1).collect();
                let (a, b) = (find(&mut parent, idx[0]), find(&mut parent, idx[1]));
                parent[a] = b;
            }
        }
    }
    let comps = (0..n).filter(|&i| find(&mut parent, i) == i).count();
    Some((comps, chi))
}

fn convex(polytopes: bool) -> impl Strategy<Value = Convex> {
    let centre = (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y, z)| {
        // Keep the lattice from seeing round numbers.
        DVec3::new(x, y, z) + DVec3::new(0.0123, -0.0071, 0.0037)
    });
    let axis = (-1.0..1.0f64, -1.0..1.0f64, 0.2..1.0f64, 0.0..3.0f64);
    prop_oneof![
        3 => (centre.clone(), 0.2..0.6f64).prop_map(|(c, r)| Convex::Ball { c, r }),
        3 => (centre.clone(), (0.15..0.5f64, 0.15..0.5f64, 0.15..0.5f64), axis.clone()).prop_map(
            |(c, (a, b, d), (x, y, z, angle))| Convex::Box {
                c,
                h: DVec3::new(a, b, d),
                rot: DQuat::from_axis_angle(DVec3::new(x, y, z).normalize(), angle),
            }
        ),
        u32::from(polytopes) => (centre, 0.3..0.7f64, axis).prop_map(|(c, r, (x, y, z, angle))| Convex::Octahedron {
            c,
            r,
            rot: DQuat::from_axis_angle(DVec3::new(x, y, z).normalize(), angle),
        }),
    ]
}

/// Runs `cases` random unions of `sizes` sets; returns (certified, decided).
///
/// The generator is seeded (`seed`) so that the certification rate the
/// tests assert is reproducible; the property itself holds for every case.
fn run_nerve(
    polytopes: bool,
    sizes: std::ops::RangeInclusive<usize>,
    cases: u32,
    seed: u8,
) -> (usize, usize) {
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let certified = AtomicUsize::new(0);
    let decided = AtomicUsize::new(0);
    runner
        .run(&prop::collection::vec(convex(polytopes), sizes), |sets| {
            let Some((comps, chi)) = nerve(&sets, 0.02) else {
                return Ok(());
            };
            decided.fetch_add(1, Ordering::Relaxed);
            let field = Union::new(sets.iter().map(Convex::field).collect()).unwrap();
            let out = extract(
                &field,
                &Options {
                    eps: Eps::Relative(1.0 / 16.0),
                    max_depth: Some(10),
                    ..Options::default()
                },
            )
            .unwrap();
            let cert = &out.certificate;
            if cert.certified {
                certified.fetch_add(1, Ordering::Relaxed);
                let t = &cert.topology;
                prop_assert!(t.closed && t.manifold && t.oriented);
                prop_assert_eq!(t.euler, 2 * chi, "{:?}", sets);
                prop_assert_eq!(outer_shells(&out.mesh), comps, "{:?}", sets);
            } else {
                prop_assert!(!cert.uncertified.is_empty() || cert.patch_failures > 0);
            }
            Ok(())
        })
        .unwrap();
    (certified.into_inner(), decided.into_inner())
}

/// Balls and turned boxes: most unions certify, and every certified one has
/// the nerve's components and Euler characteristic.
#[test]
fn unions_of_balls_and_boxes_match_the_nerve() {
    let (c, d) = run_nerve(false, 2..=10, 72, 1);
    eprintln!("nerve (balls, turned boxes): {c} of {d} decided cases certified");
    // The test must not pass by flagging everything: all 39 decided cases
    // certify, turned boxes included, since creases at an angle to the
    // lattice do.
    assert!(d >= 10 && 10 * c >= 9 * d, "certified {c} of {d}");
}

/// With octahedra (triangle meshes at an angle to the lattice: sharp
/// creases and vertices cut by lattice edges, docs/adr/0005): most unions
/// certify (18 of 18 decided cases), and every certified one matches the
/// nerve.
#[test]
fn unions_with_polytopes_match_the_nerve() {
    let (c, d) = run_nerve(true, 2..=6, 24, 2);
    eprintln!("nerve (with octahedra): {c} of {d} decided cases certified");
    assert!(d >= 8 && 10 * c >= 8 * d, "certified {c} of {d}");
}
