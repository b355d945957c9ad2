//! Criterion benches of the margin LP, sweeping the constraint count.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;
use tp_octree::lp::{max_margin_2d, max_margin_3d, HalfPlane, HalfSpace};
use tp_octree::{DVec2, DVec3};

/// Tangent planes of the unit sphere at a Fibonacci point set: a feasible
/// instance whose optimum (near the origin) touches many constraints.
fn sphere_planes(n: usize) -> Vec<HalfSpace> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let t = golden * i as f64;
            HalfSpace::new(DVec3::new(r * t.cos(), r * t.sin(), z), 1.0)
        })
        .collect()
}

fn circle_lines(n: usize) -> Vec<HalfPlane> {
    (0..n)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / n as f64 + 0.1;
            HalfPlane::new(DVec2::new(t.cos(), t.sin()), 1.0)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("max_margin_3d");
    for n in [4usize, 16, 64, 200] {
        let planes = sphere_planes(n);
        g.bench_with_input(BenchmarkId::from_parameter(n), &planes, |b, p| {
            b.iter(|| max_margin_3d(black_box(p), DVec3::splat(-0.5), DVec3::splat(0.7)))
        });
    }
    g.finish();
    let mut g = c.benchmark_group("max_margin_2d");
    for n in [4usize, 16, 64, 200] {
        let lines = circle_lines(n);
        g.bench_with_input(BenchmarkId::from_parameter(n), &lines, |b, l| {
            b.iter(|| max_margin_2d(black_box(l), DVec2::splat(-0.5), DVec2::splat(0.7)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
