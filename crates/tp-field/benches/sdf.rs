//! MeshSdf queries per second on generated meshes, sizes swept: random
//! points (incoherent), grid rows (coherent, point after point) and a
//! 32^3 grid (`sample_grid`, packets of eight samples), both sign modes.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use tp_field::testing::Rng;
use tp_field::{shapes, DVec3, MeshSdf, SdfOptions, SignMode};

fn sdf(c: &mut Criterion) {
    let mut g = c.benchmark_group("mesh_sdf");
    for n in [32usize, 128, 256] {
        let mesh = shapes::torus(1.0, 0.35, 2 * n, n);
        let b = mesh.bounds().padded(0.1);
        let mut rng = Rng::new(9);
        let points: Vec<DVec3> = (0..4096).map(|_| rng.point_in(&b)).collect();
        let row: Vec<DVec3> = (0..4096)
            .map(|i| {
                DVec3::new(
                    b.min.x + (b.max.x - b.min.x) * (i as f64 / 4095.0),
                    0.1,
                    0.05,
                )
            })
            .collect();
        let mut out = vec![0.0; 4096];
        g.throughput(Throughput::Elements(4096));
        for (mode, name) in [
            (SignMode::Pseudonormal, "pseudonormal"),
            (SignMode::WindingNumber, "winding"),
        ] {
            let f = MeshSdf::with_options(
                &mesh,
                &SdfOptions {
                    sign: mode,
                    ..Default::default()
                },
            )
            .expect("valid mesh");
            let tris = mesh.triangle_count();
            g.bench_function(BenchmarkId::new(format!("random/{name}"), tris), |bch| {
                bch.iter(|| {
                    for (o, &p) in out.iter_mut().zip(&points) {
                        *o = tp_field::ScalarField::value(&f, p);
                    }
                })
            });
            g.bench_function(BenchmarkId::new(format!("row/{name}"), tris), |bch| {
                bch.iter(|| f.values_coherent(&row, &mut out))
            });
            let h = b.size().max_element() / 31.0;
            g.throughput(Throughput::Elements(32 * 32 * 32));
            g.bench_function(BenchmarkId::new(format!("grid/{name}"), tris), |bch| {
                bch.iter(|| f.sample_grid(b.min, h, [32, 32, 32], &Default::default()))
            });
            g.throughput(Throughput::Elements(4096));
        }
    }
    g.finish();
}

criterion_group!(benches, sdf);
criterion_main!(benches);
