//! Minkowski sums through the certified octree (issue 19): a smooth mesh
//! grown by a ball (the offset's pieces on a tessellated torus, stretched
//! off its symmetry) and a non-convex part plus a turned convex polytope
//! (a square ring plus a cube: the gauge field and the convolution's
//! facets, ADR 0013) or an L of two convex parts (the union of two such
//! sums), each at two tolerances. The side-by-side comparison
//! with manifold3d is `bench/minkowski/compare.py`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use tp_ops::tp_field::{shapes, DAffine3, DQuat, DVec3};
use tp_ops::{certify, minkowski_mesh, MinkowskiOp, Options, Tool};

fn bench(c: &mut Criterion) {
    let torus = shapes::torus(1.0, 0.35, 48, 24)
        .transformed(&DAffine3::from_scale(DVec3::new(1.15, 1.0, 1.0)))
        .unwrap();
    let ring = shapes::voxels([3, 3, 1], 1.0, |x, y, _| !(x == 1 && y == 1));
    let turn = DAffine3::from_rotation_translation(
        DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7),
        DVec3::ZERO,
    );
    let cube = Tool::convex(
        &shapes::cuboid(DVec3::splat(0.4))
            .transformed(&turn)
            .unwrap(),
    )
    .expect("a turned cube is convex");
    let ball = Tool::Ball {
        centre: DVec3::ZERO,
        radius: 0.3,
    };
    // A tool that is not convex, as two convex parts: an L of two boxes
    // overlapping in a corner (not turned: turned, the parts' shared
    // planes are planes only up to rounding, ADR 0013).
    let mut l_shape = shapes::cuboid(DVec3::new(0.6, 0.2, 0.2))
        .transformed(&DAffine3::from_translation(DVec3::new(0.3, 0.1, 0.1)))
        .unwrap();
    l_shape
        .append(
            &shapes::cuboid(DVec3::new(0.2, 0.6, 0.2))
                .transformed(&DAffine3::from_translation(DVec3::new(0.1, 0.3, 0.1)))
                .unwrap(),
        )
        .unwrap();
    let l_tool = Tool::of_mesh(&l_shape).expect("two convex parts");
    let cases = [
        ("torus+ball", &torus, &ball),
        ("ring+cube", &ring, &cube),
        ("ring+L", &ring, &l_tool),
    ];
    let mut group = c.benchmark_group("minkowski");
    group.sample_size(10);
    for (name, mesh, tool) in cases {
        for r in [16.0, 32.0] {
            let options = Options::relative(1.0 / r);
            let run = || {
                let solid = minkowski_mesh(mesh, name, tool, MinkowskiOp::Sum).unwrap();
                certify(solid, &options).unwrap()
            };
            let out = run();
            eprintln!(
                "{name} 1/{r}: certified {}, {} leaves, {} triangles",
                out.certificate.certified,
                out.certificate.leaves.total(),
                out.mesh.triangle_count()
            );
            group.bench_function(format!("{name}/1-{r}"), |b| b.iter(|| black_box(run())));
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
