//! Point and interval evaluation throughput of every primitive, a
//! 1,000-child union, and the peers' analytic torus and spheres fields on a
//! 128^3 grid (compare with ../shared/peers' numpy baseline).

use std::sync::Arc;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use tp_field::testing::Rng;
use tp_field::{
    Aabb, Capsule, Cone, Cuboid, Cylinder, DVec3, Ellipsoid, Field, Plane, Poly3, Polynomial,
    Quadric, ScalarField, Similarity, Sphere, Torus, Transformed, Union,
};

fn primitives() -> Vec<(&'static str, Field)> {
    let quartic = Poly3::new([
        (1.0, [4, 0, 0]),
        (1.0, [0, 4, 0]),
        (1.0, [0, 0, 4]),
        (-2.0, [2, 0, 0]),
        (-2.0, [0, 2, 0]),
        (-2.0, [0, 0, 2]),
        (0.8, [0, 0, 0]),
    ])
    .expect("valid quartic");
    vec![
        (
            "plane",
            Arc::new(Plane {
                normal: DVec3::new(1.0, 2.0, 2.0),
                offset: 0.1,
            }),
        ),
        ("sphere", Arc::new(Sphere { radius: 0.7 })),
        (
            "ellipsoid",
            Arc::new(Ellipsoid {
                radii: DVec3::new(0.8, 0.5, 0.3),
            }),
        ),
        (
            "box",
            Arc::new(Cuboid {
                size: DVec3::new(1.0, 0.8, 0.6),
            }),
        ),
        (
            "cylinder",
            Arc::new(Cylinder {
                radius: 0.4,
                height: 1.2,
            }),
        ),
        (
            "cone",
            Arc::new(Cone {
                radius: 0.5,
                height: 1.2,
            }),
        ),
        (
            "capsule",
            Arc::new(Capsule {
                radius: 0.3,
                height: 0.8,
            }),
        ),
        (
            "torus",
            Arc::new(Torus {
                major: 0.6,
                minor: 0.25,
            }),
        ),
        (
            "quadric",
            Arc::new(Quadric::new(
                [[1.0, 0.2, 0.0], [0.2, 2.0, 0.0], [0.0, 0.0, -1.0]],
                DVec3::ZERO,
                -0.3,
            )),
        ),
        ("quartic", Arc::new(Polynomial { poly: quartic })),
    ]
}

fn sphere_at(c: DVec3, r: f64) -> Field {
    Arc::new(Transformed::new(Sphere { radius: r }, Similarity::translation(c)).expect("finite"))
}

fn union1000() -> Union {
    let mut rng = Rng::new(1);
    let dom = Aabb::new(DVec3::splat(-1.0), DVec3::splat(1.0));
    Union::new(
        (0..1000)
            .map(|_| sphere_at(rng.point_in(&dom), 0.04))
            .collect(),
    )
    .expect("non-empty")
}

fn points(n: usize) -> Vec<DVec3> {
    let mut rng = Rng::new(2);
    let dom = Aabb::new(DVec3::splat(-1.0), DVec3::splat(1.0));
    (0..n).map(|_| rng.point_in(&dom)).collect()
}

fn boxes(n: usize) -> Vec<Aabb> {
    let mut rng = Rng::new(3);
    let dom = Aabb::new(DVec3::splat(-1.0), DVec3::splat(1.0));
    (0..n)
        .map(|_| Aabb::from_center_half_extents(rng.point_in(&dom), DVec3::splat(0.05 * rng.f64())))
        .collect()
}

fn evaluation(c: &mut Criterion) {
    let pts = points(10_000);
    let bxs = boxes(10_000);
    let mut all = primitives();
    all.push(("union1000", Arc::new(union1000())));
    let mut g = c.benchmark_group("value");
    g.throughput(Throughput::Elements(pts.len() as u64));
    for (name, f) in &all {
        let mut out = vec![0.0; pts.len()];
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| f.values(&pts, &mut out))
        });
    }
    g.finish();
    let mut g = c.benchmark_group("interval");
    g.throughput(Throughput::Elements(bxs.len() as u64));
    for (name, f) in &all {
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| bxs.iter().map(|bx| f.interval(bx).lo()).sum::<f64>())
        });
    }
    g.finish();
}

/// The peers' fields (shared/peers/common.py): torus R = 0.6, r = 0.25, and
/// a union of 8 spheres, sampled on 128^3 points of [-1, 1]^3.
fn peer_grid(c: &mut Criterion) {
    let n = 128;
    let h = 2.0 / (n - 1) as f64;
    let grid: Vec<DVec3> = (0..n * n * n)
        .map(|i| {
            DVec3::new((i % n) as f64, ((i / n) % n) as f64, (i / (n * n)) as f64) * h - DVec3::ONE
        })
        .collect();
    let spheres = [
        [-0.45, -0.40, 0.00, 0.35],
        [0.20, -0.40, 0.05, 0.35],
        [0.55, 0.25, -0.10, 0.30],
        [-0.30, 0.35, 0.20, 0.30],
        [0.05, 0.10, -0.45, 0.25],
        [0.00, 0.60, -0.40, 0.20],
        [-0.70, 0.30, -0.50, 0.15],
        [-0.70, 0.30, -0.19, 0.15],
    ];
    let fields: Vec<(&str, Field)> = vec![
        (
            "torus",
            Arc::new(Torus {
                major: 0.6,
                minor: 0.25,
            }),
        ),
        (
            "spheres",
            Arc::new(
                Union::new(
                    spheres
                        .iter()
                        .map(|s| sphere_at(DVec3::new(s[0], s[1], s[2]), s[3]))
                        .collect(),
                )
                .expect("non-empty"),
            ),
        ),
    ];
    let mut g = c.benchmark_group("grid128");
    g.sample_size(10);
    g.throughput(Throughput::Elements(grid.len() as u64));
    let mut out = vec![0.0; grid.len()];
    for (name, f) in &fields {
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| f.values(&grid, &mut out))
        });
    }
    g.finish();
}

criterion_group!(benches, evaluation, peer_grid);
criterion_main!(benches);
