//! Topology report and welding throughput on generated tori, sizes swept.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use tp_mesh::{shapes, Mesh};

fn soup(m: &Mesh) -> Mesh {
    let mut p = Vec::new();
    let mut t = Vec::new();
    for tri in m.triangle_positions() {
        let b = p.len() as u32;
        p.extend(tri);
        t.push([b, b + 1, b + 2]);
    }
    Mesh::new(p, t).expect("valid soup")
}

fn report(c: &mut Criterion) {
    let mut g = c.benchmark_group("report");
    for n in [64usize, 256, 512] {
        let m = shapes::torus(1.0, 0.3, n, n / 2);
        g.throughput(Throughput::Elements(m.triangle_count() as u64));
        g.bench_with_input(
            BenchmarkId::from_parameter(m.triangle_count()),
            &m,
            |b, m| b.iter(|| m.report()),
        );
    }
    g.finish();
}

fn weld(c: &mut Criterion) {
    let mut g = c.benchmark_group("weld");
    for n in [64usize, 256] {
        let s = soup(&shapes::torus(1.0, 0.3, n, n / 2));
        g.throughput(Throughput::Elements(s.vertex_count() as u64));
        for tol in [0.0, 1e-9] {
            g.bench_with_input(
                BenchmarkId::new(format!("tol={tol}"), s.vertex_count()),
                &s,
                |b, s| b.iter(|| s.weld(tol).expect("valid tolerance")),
            );
        }
    }
    g.finish();
}

criterion_group!(benches, report, weld);
criterion_main!(benches);
