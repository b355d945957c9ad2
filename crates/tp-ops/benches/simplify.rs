//! Certified simplification (issue 20, ADR 0014): a torus of 9,216
//! triangles to a tenth and within a tolerance, and a genus-3 plate (flat
//! faces and creases, the CAD case) to a tenth. The side-by-side
//! comparison with the peers is `bench/simplify/compare.sh`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use tp_ops::tp_field::shapes;
use tp_ops::{simplify, Options, Target};

fn bench(c: &mut Criterion) {
    let torus = shapes::torus(1.0, 0.3, 128, 36);
    let plate = shapes::named("genus3").expect("a built-in mesh");
    let cases = [
        (
            "torus/ratio-0.1",
            &torus,
            Target::Ratio(0.1),
            Options::relative(1.0 / 64.0),
        ),
        (
            "torus/eps-1-256",
            &torus,
            Target::Tolerance,
            Options::relative(1.0 / 256.0),
        ),
        (
            "genus3/ratio-0.1",
            &plate,
            Target::Ratio(0.1),
            Options::relative(1.0 / 64.0),
        ),
    ];
    let mut group = c.benchmark_group("simplify");
    group.sample_size(10);
    for (name, mesh, target, options) in cases {
        let run = || simplify(mesh, name, target, &options).unwrap();
        let out = run();
        eprintln!(
            "{name}: {} -> {} triangles, certified {}, bound {}",
            mesh.triangle_count(),
            out.mesh.triangle_count(),
            out.certificate.certified,
            out.certificate.hausdorff_bound
        );
        group.bench_function(name, |b| b.iter(|| black_box(run())));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
