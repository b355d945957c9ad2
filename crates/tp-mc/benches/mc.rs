//! Uniform-grid extraction throughput (extraction only; sampling is done
//! before timing), sizes and thread counts swept, plus the table lookup
//! path through the cell-complex trait and field-driven extraction.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use tp_field::{Aabb, DVec3, Interval, ScalarField};
use tp_mc::{extract_field, extract_grid, polygonize, FaceRule, Grid, GridCells, Settings};

/// The torus of `../shared/peers/common.py` (R = 0.6, r = 0.25) in [-1, 1]^3.
fn torus(p: DVec3) -> f64 {
    let q = (p.x * p.x + p.y * p.y).sqrt() - 0.6;
    (q * q + p.z * p.z).sqrt() - 0.25
}

struct Torus;

impl ScalarField for Torus {
    fn value(&self, p: DVec3) -> f64 {
        torus(p)
    }
    fn interval(&self, b: &Aabb) -> Interval {
        Interval::around(torus(b.center()), (b.max - b.min).length() * 0.5)
    }
}

fn sample(n: usize) -> (Grid, Vec<f32>) {
    let g = Grid::cube(n, -1.0, 1.0);
    let mut v = Vec::with_capacity(g.len());
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                v.push(torus(g.point(x, y, z)) as f32);
            }
        }
    }
    (g, v)
}

fn grids(c: &mut Criterion) {
    let mut group = c.benchmark_group("extract_grid_torus_f32");
    group.sample_size(10);
    for n in [64usize, 128, 256] {
        let (g, v) = sample(n);
        group.throughput(Throughput::Elements(g.len() as u64));
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            group.bench_with_input(
                BenchmarkId::new(format!("{threads}t"), n),
                &(g, &v),
                |b, (g, v)| b.iter(|| pool.install(|| extract_grid(v, g, &Settings::default()))),
            );
        }
    }
    group.finish();
}

fn complex(c: &mut Criterion) {
    let mut group = c.benchmark_group("polygonize_grid_cells");
    group.sample_size(10);
    for n in [32usize, 64] {
        let (g, v) = sample(n);
        let cells = GridCells::new(&v, &g, 0.0, FaceRule::Asymptotic).expect("grid");
        group.throughput(Throughput::Elements(g.len() as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &cells, |b, cells| {
            b.iter(|| polygonize(cells, &Settings::default()))
        });
    }
    group.finish();
}

fn fields(c: &mut Criterion) {
    let mut group = c.benchmark_group("extract_field_torus");
    group.sample_size(10);
    for n in [32usize, 64] {
        let g = Grid::cube(n, -1.0, 1.0);
        group.throughput(Throughput::Elements(g.len() as u64));
        group.bench_with_input(BenchmarkId::new("linear", n), &g, |b, g| {
            b.iter(|| extract_field(&Torus, g, &Settings::default()))
        });
        let refine = Settings {
            interpolation: tp_mc::Interpolation::REFINE,
            ..Settings::default()
        };
        group.bench_with_input(BenchmarkId::new("refine", n), &g, |b, g| {
            b.iter(|| extract_field(&Torus, g, &refine))
        });
    }
    group.finish();
}

criterion_group!(benches, grids, complex, fields);
criterion_main!(benches);
