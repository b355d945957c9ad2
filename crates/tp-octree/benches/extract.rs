//! Certified extraction swept over `eps`: a mesh's own distance field
//! (remeshing), a CSG of primitives (two balls 0.01 apart, so the criteria
//! must refine around the gap) and a CSG with a sharp crease tilted
//! against the lattice (a ball minus an overlapping ball: doubly crossed
//! edges and crescent sections, docs/adr/0005). Leaf counts against the
//! uniform grid of the same finest resolution are printed once per case.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion};
use tp_field::{shapes, DVec3, Field, MeshSdf, Similarity, Sphere, Transformed, Union};
use tp_octree::{extract, Eps, Options};

fn ball(c: DVec3, r: f64) -> Field {
    Arc::new(Transformed::new(Sphere { radius: r }, Similarity::translation(c)).unwrap())
}

fn bench(c: &mut Criterion) {
    let mesh = shapes::torus(1.0, 0.4, 96, 48);
    let sdf = MeshSdf::new(&mesh).unwrap();
    let csg = Union::new(vec![
        ball(DVec3::new(-1.005, 0.013, 0.0), 1.0),
        ball(DVec3::new(1.005, -0.011, 0.0), 1.0),
    ])
    .unwrap();
    let centre = DVec3::new(0.013, -0.021, 0.008);
    let crease = tp_field::Difference::new(
        ball(centre, 1.0),
        vec![ball(centre + DVec3::new(0.8, 0.3, 0.1), 0.6)],
    )
    .unwrap();
    let cases: [(&str, &dyn tp_field::ScalarField); 3] =
        [("torus-mesh", &sdf), ("csg", &csg), ("crease", &crease)];
    let mut group = c.benchmark_group("extract");
    group.sample_size(10);
    for (name, field) in cases {
        for r in [32.0, 64.0, 128.0] {
            let options = Options {
                eps: Eps::Relative(1.0 / r),
                ..Options::default()
            };
            let out = extract(field, &options).unwrap();
            let cert = &out.certificate;
            let finest = 1u64 << cert.max_depth_reached;
            eprintln!(
                "{name} 1/{r}: {} leaves ({} surface), certified {}, uniform grid at the finest \
                 level {}^3 = {} cells ({:.3}%)",
                cert.leaves.total(),
                cert.leaves.surface,
                cert.certified,
                finest,
                finest.pow(3),
                100.0 * cert.leaves.total() as f64 / finest.pow(3) as f64
            );
            group.bench_function(format!("{name}/eps-rel-1-{r}"), |b| {
                b.iter(|| black_box(extract(field, &options).unwrap().mesh.triangles().len()))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
