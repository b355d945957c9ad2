//! Certified re-extraction of the corpus (runs when `TP_CORPUS` names the
//! models folder): every closed, consistently oriented, manifold model's own
//! signed distance, at `eps-rel` 1/64, 1/128 and 1/256 of its diagonal,
//! must give the model's genus and components (from inventory.json, the
//! README table) or report uncertified cells; never a wrong certified
//! answer. Certified results are checked for the two-sided Hausdorff bound
//! by sampling both surfaces.

mod common;

use serde_json::Value;
use tp_field::testing::Rng;
use tp_field::{io, DVec3, MeshSdf};
use tp_octree::{extract, Eps, Options};

#[test]
fn corpus_remeshing_keeps_topology() {
    let Some(dir) = tp_field::testing::corpus_dir() else {
        return;
    };
    let inventory: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("inventory.json")).unwrap())
            .unwrap();
    let mut names: Vec<&String> = inventory.as_object().unwrap().keys().collect();
    names.sort();
    let (mut certified, mut flagged, mut runs) = (0, 0, 0);
    for name in names {
        let facts = &inventory[name.as_str()];
        let closed = facts["watertight"] == true
            && facts["winding_consistent"] == true
            && facts["nonmanifold_edges"] == 0;
        if !closed {
            continue;
        }
        let (genus, comps) = (
            facts["genus"].as_u64().unwrap(),
            facts["components"].as_u64().unwrap() as usize,
        );
        let mesh = io::read_mesh(dir.join(facts["file"].as_str().unwrap())).unwrap();
        let sdf = MeshSdf::new(&mesh).unwrap();
        for r in [64.0, 128.0, 256.0] {
            runs += 1;
            let out = extract(
                &sdf,
                &Options {
                    eps: Eps::Relative(1.0 / r),
                    ..Options::default()
                },
            )
            .unwrap();
            let cert = &out.certificate;
            let t = &cert.topology;
            eprintln!(
                "{name} 1/{r}: certified {} ({} uncertified cells), genus {:?} (want {genus}), \
                 components {} (want {comps}), {} leaves",
                cert.certified,
                cert.uncertified.len(),
                t.genus,
                t.components.len(),
                cert.leaves.total()
            );
            if !cert.certified {
                flagged += 1;
                assert!(
                    !cert.uncertified.is_empty() || cert.patch_failures > 0,
                    "{name}: not certified without a reason: {:?}",
                    cert.problems
                );
                continue;
            }
            certified += 1;
            assert!(t.is_closed_manifold() || (t.closed && t.manifold && t.oriented));
            assert_eq!(t.genus, Some(genus as u32), "{name} 1/{r}");
            assert_eq!(t.components.len(), comps, "{name} 1/{r}");
            // Two-sided Hausdorff by sampling: output vertices against the
            // input's distance, input surface points against the output's.
            let bound = cert.hausdorff_bound;
            let mut rng = Rng::new(11);
            let pos = out.mesh.positions();
            for _ in 0..2000 {
                let p = pos[(rng.next_u64() % pos.len() as u64) as usize];
                let d = sdf.unsigned_distance(p);
                assert!(d <= bound, "{name} 1/{r}: output vertex {d} > {bound}");
            }
            let back = MeshSdf::new(&out.mesh).unwrap();
            for _ in 0..2000 {
                let t = mesh.triangles()[(rng.next_u64() % mesh.triangles().len() as u64) as usize];
                let [a, b, c] = t.map(|k| mesh.positions()[k as usize]);
                let (mut u, mut v) = (rng.f64(), rng.f64());
                if u + v > 1.0 {
                    (u, v) = (1.0 - u, 1.0 - v);
                }
                let p: DVec3 = a + u * (b - a) + v * (c - a);
                let d = back.unsigned_distance(p);
                assert!(d <= bound, "{name} 1/{r}: input point {d} > {bound}");
            }
        }
    }
    eprintln!("corpus: {certified} certified, {flagged} flagged, 0 wrong, of {runs} runs");
    assert!(runs > 0);
}

/// A CAD part of flat faces (tray-bottom, 4,520 triangles, genus 23) at
/// 1/256 comes out with at most three times its triangles (its faces,
/// creases and corners in cells sized by error, ADR 0016), certified with
/// its own topology, and within the bound both ways: every output vertex
/// by brute force against the input, and the input's vertices and points
/// along its sharp edges (where chamfers would be) against the output.
#[test]
fn a_cad_part_comes_out_compact() {
    let Some(dir) = tp_field::testing::corpus_dir() else {
        return;
    };
    let mesh = io::read_mesh(dir.join("tray-bottom.obj")).unwrap();
    let sdf = MeshSdf::new(&mesh).unwrap();
    let out = extract(
        &sdf,
        &Options {
            eps: Eps::Relative(1.0 / 256.0),
            ..Options::default()
        },
    )
    .unwrap();
    let cert = &out.certificate;
    assert!(cert.certified, "{:?}", cert.problems);
    assert_eq!(cert.topology.genus, Some(23));
    assert_eq!(cert.topology.components.len(), 1);
    let (n, input) = (out.mesh.triangles().len(), mesh.triangles().len());
    assert!(n <= 3 * input, "{n} triangles for {input}");
    let bound = cert.hausdorff_bound;
    for &p in out.mesh.positions() {
        let d = tp_field::testing::mesh_distance(&mesh, p);
        assert!(
            d <= bound,
            "output vertex {p} is {d} > {bound} from the input"
        );
    }
    // The input's vertices, and its edges between faces turning by more
    // than 30 degrees every tenth of the bound.
    let pos = mesh.positions();
    let normal = |t: [u32; 3]| {
        let [a, b, c] = t.map(|k| pos[k as usize]);
        (b - a).cross(c - a).normalize()
    };
    let mut by_edge = std::collections::HashMap::new();
    for &t in mesh.triangles() {
        for j in 0..3 {
            let (a, b) = (t[j], t[(j + 1) % 3]);
            by_edge
                .entry((a.min(b), a.max(b)))
                .or_insert_with(Vec::new)
                .push(normal(t));
        }
    }
    let mut points: Vec<DVec3> = pos.to_vec();
    for ((a, b), ns) in by_edge {
        if ns.len() == 2 && ns[0].dot(ns[1]) < 30f64.to_radians().cos() {
            let (p, q) = (pos[a as usize], pos[b as usize]);
            let k = (p.distance(q) / (0.1 * bound)).ceil().max(1.0) as usize;
            points.extend((0..=k).map(|i| p.lerp(q, i as f64 / k as f64)));
        }
    }
    let back = MeshSdf::new(&out.mesh).unwrap();
    for p in points {
        let d = back.unsigned_distance(p);
        assert!(
            d <= bound,
            "input point {p} is {d} > {bound} from the output"
        );
    }
}
