//! MeshSdf on the corpus (runs when `TP_CORPUS` names the models folder):
//! distances against brute force over all triangles, signs against an exact
//! winding-number sum, and the winding-number sign with a warning on the
//! open and non-manifold meshes.
#![cfg(feature = "io")]

use serde_json::Value;
use tp_field::testing::Rng;
use tp_field::{io, DVec3, Mesh, MeshSdf, ScalarField, SignMethod};

fn seg_dist(p: DVec3, u: DVec3, v: DVec3) -> f64 {
    let d = v - u;
    let t = if d.length_squared() > 0.0 {
        ((p - u).dot(d) / d.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(u + t * d)
}

/// Point-triangle distance written independently of the library.
fn tri_dist(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let n = (b - a).cross(c - a);
    let nn = n.length_squared();
    if nn > 0.0 {
        let q = p - n * ((p - a).dot(n) / nn);
        if [(a, b), (b, c), (c, a)]
            .iter()
            .all(|&(u, v)| (v - u).cross(q - u).dot(n) >= 0.0)
        {
            return p.distance(q);
        }
    }
    seg_dist(p, a, b)
        .min(seg_dist(p, b, c))
        .min(seg_dist(p, c, a))
}

fn winding(m: &Mesh, p: DVec3) -> f64 {
    m.triangle_positions()
        .map(|[a, b, c]| {
            let (x, y, z) = (a - p, b - p, c - p);
            let den = x.length() * y.length() * z.length()
                + x.dot(y) * z.length()
                + y.dot(z) * x.length()
                + z.dot(x) * y.length();
            2.0 * x.dot(y.cross(z)).atan2(den)
        })
        .sum::<f64>()
        / (4.0 * std::f64::consts::PI)
}

#[test]
fn corpus_distances_and_signs() {
    let Some(dir) = tp_field::testing::corpus_dir() else {
        return;
    };
    let inv: serde_json::Map<String, Value> =
        serde_json::from_str(&std::fs::read_to_string(dir.join("inventory.json")).unwrap())
            .unwrap();
    let mut rng = Rng::new(42);
    for (name, facts) in &inv {
        let mesh = io::read_mesh(dir.join(facts["file"].as_str().unwrap())).unwrap();
        let sdf = MeshSdf::new(&mesh).unwrap();
        let closed = facts["watertight"].as_bool().unwrap();
        // Closed models whose triangles intersect each other, according to
        // MeshLab's per-face self-intersection selection (pymeshlab
        // 2025.7, run on the corpus: counter 1539 faces, wingnut 4, every
        // other closed model 0).
        let self_intersecting = ["counter", "wingnut"].contains(&name.as_str());
        if closed {
            assert_eq!(
                !sdf.self_intersections().is_empty(),
                self_intersecting,
                "{name}"
            );
            if self_intersecting {
                assert_eq!(sdf.sign_method(), SignMethod::WindingNumber, "{name}");
                assert!(
                    matches!(
                        sdf.warning(),
                        Some(tp_field::Warning::SelfIntersecting { .. })
                    ),
                    "{name}"
                );
            } else {
                assert_eq!(sdf.sign_method(), SignMethod::Pseudonormal, "{name}");
            }
        } else {
            assert_eq!(sdf.sign_method(), SignMethod::WindingNumber, "{name}");
            assert!(sdf.warning().is_some(), "{name}: no warning");
        }
        let b = mesh.bounds().padded(0.05 * mesh.bounds().diagonal());
        let n = if mesh.triangle_count() > 100_000 {
            12
        } else {
            40
        };
        for _ in 0..n {
            let p = rng.point_in(&b);
            let brute = mesh
                .triangle_positions()
                .map(|[a, b, c]| tri_dist(p, a, b, c))
                .fold(f64::INFINITY, f64::min);
            let v = sdf.value(p);
            assert!(
                (v.abs() - brute).abs() <= 1e-12 * brute,
                "{name} at {p}: {v} vs {brute}"
            );
            if brute > 1e-6 * b.diagonal() {
                let w = winding(&mesh, p);
                if (w - 0.5).abs() > 0.01 {
                    assert_eq!(v < 0.0, w > 0.5, "{name} at {p}: value {v}, winding {w}");
                }
            }
        }
    }
}
