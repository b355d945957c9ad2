//! Extraction from scalar fields: sphere, torus and genus-k solids at
//! several resolutions against closed-form topology, volume and area.

mod common;

use std::f64::consts::PI;

use common::assert_watertight;
use tp_field::{Aabb, DVec3, Interval, ScalarField};
use tp_mc::{extract_field, extract_grid, FaceRule, Grid, Interpolation, Settings};

/// Signed distance to a sphere of radius `r` at the origin.
struct Sphere(f64);

/// Signed distance to a torus around the z axis, centred at `c`.
struct Torus {
    c: DVec3,
    major: f64,
    minor: f64,
}

/// Union (min) of fields.
struct Union(Vec<Torus>);

fn lipschitz_interval(f: &dyn ScalarField, b: &Aabb) -> Interval {
    let c = (b.min + b.max) * 0.5;
    Interval::around(f.value(c), (b.max - b.min).length() * 0.5)
}

impl ScalarField for Sphere {
    fn value(&self, p: DVec3) -> f64 {
        p.length() - self.0
    }
    fn interval(&self, b: &Aabb) -> Interval {
        lipschitz_interval(self, b)
    }
    fn lipschitz(&self) -> Option<f64> {
        Some(1.0)
    }
}

impl ScalarField for Torus {
    fn value(&self, p: DVec3) -> f64 {
        let q = p - self.c;
        let ring = (q.x * q.x + q.y * q.y).sqrt() - self.major;
        (ring * ring + q.z * q.z).sqrt() - self.minor
    }
    fn interval(&self, b: &Aabb) -> Interval {
        lipschitz_interval(self, b)
    }
}

impl ScalarField for Union {
    fn value(&self, p: DVec3) -> f64 {
        self.0
            .iter()
            .map(|t| t.value(p))
            .fold(f64::INFINITY, f64::min)
    }
    fn interval(&self, b: &Aabb) -> Interval {
        lipschitz_interval(self, b)
    }
}

/// `k` coplanar tori in a row whose tubes overlap but whose core circles do
/// not meet: a solid of genus `k`.
fn genus(k: usize) -> Union {
    Union(
        (0..k)
            .map(|i| Torus {
                c: DVec3::new(2.4 * i as f64, 0.0, 0.0),
                major: 1.0,
                minor: 0.4,
            })
            .collect(),
    )
}

fn grid_around(lo: DVec3, hi: DVec3, n: usize) -> Grid {
    // Cubic cells, n samples on the longest side.
    let h = (hi - lo).max_element() / (n - 1) as f64;
    let dims = ((hi - lo) / h)
        .ceil()
        .as_uvec3()
        .to_array()
        .map(|d| d as usize + 1);
    Grid::new(dims, lo, DVec3::splat(h))
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn sphere_topology_volume_and_area_converge() {
    let r = 0.7;
    let f = Sphere(r);
    let (v_exact, a_exact) = (4.0 / 3.0 * PI * r.powi(3), 4.0 * PI * r * r);
    let mut last = (f64::INFINITY, f64::INFINITY);
    for n in [12, 24, 48, 96] {
        let g = Grid::cube(n, -1.0, 1.0);
        let m = extract_field(&f, &g, &Settings::default()).unwrap();
        let rep = assert_watertight(&m, &format!("sphere n={n}"));
        assert_eq!((rep.components.len(), rep.euler), (1, 2), "n={n}");
        let err = (relative(rep.volume, v_exact), relative(rep.area, a_exact));
        assert!(
            err.0 < last.0 && err.1 < last.1,
            "n={n}: errors {err:?} after {last:?}"
        );
        last = err;
    }
    assert!(last.0 < 2e-3 && last.1 < 2e-3, "errors at n=96: {last:?}");
}

#[test]
fn torus_topology_volume_and_area_converge() {
    let t = Torus {
        c: DVec3::new(0.03, -0.02, 0.01),
        major: 0.6,
        minor: 0.25,
    };
    let v_exact = 2.0 * PI * PI * t.major * t.minor * t.minor;
    let a_exact = 4.0 * PI * PI * t.major * t.minor;
    let mut last = (f64::INFINITY, f64::INFINITY);
    for n in [16, 32, 64, 128] {
        let g = Grid::cube(n, -1.0, 1.0);
        let m = extract_field(&t, &g, &Settings::default()).unwrap();
        let rep = assert_watertight(&m, &format!("torus n={n}"));
        assert_eq!(
            (rep.components.len(), rep.euler, rep.genus),
            (1, 0, Some(1)),
            "n={n}"
        );
        let err = (relative(rep.volume, v_exact), relative(rep.area, a_exact));
        assert!(
            err.0 < last.0 && err.1 < last.1,
            "n={n}: errors {err:?} after {last:?}"
        );
        last = err;
    }
    assert!(last.0 < 2e-3 && last.1 < 2e-3, "errors at n=128: {last:?}");
}

#[test]
fn genus_k_solids_once_resolved() {
    for k in 1..=3 {
        let f = genus(k);
        let lo = DVec3::new(-1.6, -1.6, -0.6);
        let hi = DVec3::new(2.4 * (k - 1) as f64 + 1.6, 1.6, 0.6);
        for n in [48, 96] {
            let g = grid_around(lo, hi, n * k);
            for rule in [
                FaceRule::Asymptotic,
                FaceRule::Fixed(tp_mc::FaceDecision::JoinPositive),
            ] {
                let s = Settings {
                    face_rule: rule,
                    ..Settings::default()
                };
                let m = extract_field(&f, &g, &s).unwrap();
                let rep = assert_watertight(&m, &format!("genus {k} n={n}"));
                assert_eq!(rep.components.len(), 1, "genus {k} n={n}");
                assert_eq!(rep.euler, 2 - 2 * k as i64, "genus {k} n={n}");
            }
        }
    }
}

#[test]
fn coarse_grids_lose_the_shape_but_stay_watertight() {
    // Far too coarse to resolve the torus: topology may be wrong, the
    // output must still be a closed oriented manifold (or empty).
    let t = Torus {
        c: DVec3::ZERO,
        major: 0.6,
        minor: 0.25,
    };
    for n in 3..10 {
        let m = extract_field(&t, &Grid::cube(n, -1.0, 1.0), &Settings::default()).unwrap();
        assert_watertight(&m, &format!("coarse torus n={n}"));
    }
}

#[test]
fn field_and_sampled_grid_agree_and_refinement_lands_on_the_surface() {
    let f = Sphere(0.55);
    let g = Grid::new(
        [21, 17, 19],
        DVec3::new(-0.8, -0.7, -0.75),
        DVec3::new(0.08, 0.09, 0.085),
    );
    let mut v = Vec::with_capacity(g.len());
    for z in 0..g.dims[2] {
        for y in 0..g.dims[1] {
            for x in 0..g.dims[0] {
                v.push(f.value(g.point(x, y, z)));
            }
        }
    }
    let s = Settings::default();
    let from_grid = extract_grid(&v, &g, &s).unwrap();
    let from_field = extract_field(&f, &g, &s).unwrap();
    assert_eq!(from_grid, from_field);

    let refined = extract_field(
        &f,
        &g,
        &Settings {
            interpolation: Interpolation::REFINE,
            exec: tp_mc::tp_field::exec::Exec::with_threads(2).unwrap(),
            // The default rule never adds centroid vertices, so every
            // vertex is an edge crossing.
            face_rule: FaceRule::Fixed(tp_mc::FaceDecision::JoinPositive),
            ..s
        },
    )
    .unwrap();
    let fixed = Settings {
        face_rule: FaceRule::Fixed(tp_mc::FaceDecision::JoinPositive),
        ..s
    };
    assert_eq!(
        refined.triangles(),
        extract_grid(&v, &g, &fixed).unwrap().triangles()
    );
    let worst = refined
        .positions()
        .iter()
        .map(|p| f.value(*p).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "refined vertices off the surface by {worst}");
    let linear_worst = from_grid
        .positions()
        .iter()
        .map(|p| f.value(*p).abs())
        .fold(0.0, f64::max);
    assert!(
        linear_worst > 1e-4,
        "linear interpolation is not exact here"
    );
    assert_watertight(&refined, "refined sphere");
}
