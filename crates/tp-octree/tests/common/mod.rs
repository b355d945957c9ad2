//! Shared helpers for the octree tests: solids, and checks whose answers
//! come from outside the code under test.

#![allow(dead_code)]

use std::sync::Arc;

use tp_field::testing::Rng;
use tp_field::{
    Cuboid, Cylinder, DQuat, DVec3, Field, Mesh, MeshSdf, ScalarField, Similarity, Sphere,
    Transformed,
};
use tp_octree::{extract, Eps, Extraction, Options};

pub fn ball(c: DVec3, r: f64) -> Field {
    Arc::new(Transformed::new(Sphere { radius: r }, Similarity::translation(c)).unwrap())
}

pub fn rotated_box(c: DVec3, size: DVec3, rotation: DQuat) -> Field {
    let s = Similarity {
        rotation,
        translation: c,
        scale: 1.0,
    };
    Arc::new(Transformed::new(Cuboid { size }, s).unwrap())
}

/// The regular octahedron with vertices at distance `r` from `c` along
/// the axes turned by `rot` (+x, -x, +y, -y, +z, -z, in that order), its
/// triangles counter-clockwise from outside.
pub fn octahedron(c: DVec3, r: f64, rot: DQuat) -> Mesh {
    let v = [
        DVec3::X,
        -DVec3::X,
        DVec3::Y,
        -DVec3::Y,
        DVec3::Z,
        -DVec3::Z,
    ]
    .map(|d| c + rot * (r * d));
    // (+x, +y, +z) and its mirror images, flipped where an odd number of
    // axes flip.
    let mut tris = Vec::new();
    for (sx, x) in [(1.0, 0u32), (-1.0, 1)] {
        for (sy, y) in [(1.0, 2u32), (-1.0, 3)] {
            for (sz, z) in [(1.0, 4u32), (-1.0, 5)] {
                tris.push(if sx * sy * sz > 0.0 {
                    [x, y, z]
                } else {
                    [x, z, y]
                });
            }
        }
    }
    Mesh::new(v.to_vec(), tris).unwrap()
}

pub fn cylinder(c: DVec3, radius: f64, height: f64, rotation: DQuat) -> Field {
    let s = Similarity {
        rotation,
        translation: c,
        scale: 1.0,
    };
    Arc::new(Transformed::new(Cylinder { radius, height }, s).unwrap())
}

pub fn run(field: &dyn ScalarField, eps: Eps) -> Extraction {
    extract(
        field,
        &Options {
            eps,
            ..Options::default()
        },
    )
    .unwrap()
}

/// Outer shells (positive signed volume) of a closed mesh: one per
/// component of the solid.
pub fn outer_shells(mesh: &Mesh) -> usize {
    mesh.report()
        .components
        .iter()
        .filter(|c| c.volume > 0.0)
        .count()
}

/// Two-sided Hausdorff check by sampling: every output vertex and triangle
/// centroid is within `bound` of the exact surface (measured with
/// `distance_to_surface`), and every sampled surface point is within
/// `bound` of the output (measured with the output's own `MeshSdf`).
pub fn check_hausdorff(
    mesh: &Mesh,
    bound: f64,
    distance_to_surface: impl Fn(DVec3) -> f64,
    surface_samples: &[DVec3],
) {
    for (i, &p) in mesh.positions().iter().enumerate() {
        let d = distance_to_surface(p);
        assert!(
            d <= bound,
            "vertex {i} at {p} is {d} from the surface > {bound}"
        );
    }
    for (i, t) in mesh.triangles().iter().enumerate() {
        let c = t
            .iter()
            .map(|&k| mesh.positions()[k as usize])
            .sum::<DVec3>()
            / 3.0;
        let d = distance_to_surface(c);
        assert!(
            d <= bound,
            "triangle {i} centroid is {d} from the surface > {bound}"
        );
    }
    let sdf = MeshSdf::new(mesh).unwrap();
    for &p in surface_samples {
        let d = sdf.unsigned_distance(p);
        assert!(
            d <= bound,
            "surface point {p} is {d} from the output > {bound}"
        );
    }
}

/// Random unit vectors.
pub fn directions(rng: &mut Rng, n: usize) -> Vec<DVec3> {
    (0..n)
        .map(|_| loop {
            let v = DVec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            );
            let l = v.length();
            if l > 0.1 && l <= 1.0 {
                break v / l;
            }
        })
        .collect()
}
