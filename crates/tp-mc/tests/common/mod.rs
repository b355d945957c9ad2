//! Shared checks and oracles for the tp-mc integration tests.
#![allow(dead_code)]

use std::collections::HashSet;

use tp_field::{Mesh, TopologyReport};

/// Asserts the invariants every padded extraction must satisfy and returns
/// the report.
pub fn assert_watertight(mesh: &Mesh, what: &str) -> TopologyReport {
    let r = mesh.report();
    assert!(
        r.closed,
        "{what}: not closed ({} boundary edges)",
        r.boundary_edges
    );
    assert!(
        r.manifold,
        "{what}: not manifold ({} edges, {} vertices)",
        r.nonmanifold_edges, r.nonmanifold_vertices
    );
    assert!(
        r.oriented,
        "{what}: {} misoriented edges",
        r.misoriented_edges
    );
    assert_eq!(r.degenerate_triangles, 0, "{what}: degenerate triangles");
    assert_eq!(r.unreferenced_vertices, 0, "{what}: unreferenced vertices");
    assert_eq!(
        r.duplicate_vertices, 0,
        "{what}: duplicate vertex positions"
    );
    let mut seen = HashSet::new();
    for t in mesh.triangles() {
        let mut k = *t;
        k.sort_unstable();
        assert!(seen.insert(k), "{what}: duplicate triangle {t:?}");
    }
    if !mesh.is_empty() {
        assert!(
            r.volume > 0.0,
            "{what}: enclosed volume {} is not positive",
            r.volume
        );
    }
    r
}

/// Connected components of the samples with `inside == want`, with
/// 6-connectivity (`diagonals == false`) or 18-connectivity (also face
/// diagonals).
pub fn components(inside: &[bool], dims: [usize; 3], want: bool, diagonals: bool) -> usize {
    let [nx, ny, nz] = dims;
    let mut seen = vec![false; inside.len()];
    let mut offsets = Vec::new();
    for dz in -1i64..=1 {
        for dy in -1i64..=1 {
            for dx in -1i64..=1 {
                let nonzero = (dx != 0) as u8 + (dy != 0) as u8 + (dz != 0) as u8;
                if nonzero == 1 || (diagonals && nonzero == 2) {
                    offsets.push((dx, dy, dz));
                }
            }
        }
    }
    let mut count = 0;
    for start in 0..inside.len() {
        if seen[start] || inside[start] != want {
            continue;
        }
        count += 1;
        seen[start] = true;
        let mut stack = vec![start];
        while let Some(i) = stack.pop() {
            let (x, y, z) = (
                (i % nx) as i64,
                ((i / nx) % ny) as i64,
                (i / (nx * ny)) as i64,
            );
            for &(dx, dy, dz) in &offsets {
                let (a, b, c) = (x + dx, y + dy, z + dz);
                if a < 0 || b < 0 || c < 0 || a >= nx as i64 || b >= ny as i64 || c >= nz as i64 {
                    continue;
                }
                let j = a as usize + nx * (b as usize + ny * c as usize);
                if !seen[j] && inside[j] == want {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
    }
    count
}

/// The triangles as position triples, rotated to a canonical start and
/// sorted: equal for two meshes that differ only in vertex numbering.
pub fn canonical(mesh: &Mesh) -> Vec<[[u64; 3]; 3]> {
    let key = |i: u32| {
        let p = mesh.positions()[i as usize];
        [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]
    };
    let mut out: Vec<[[u64; 3]; 3]> = mesh
        .triangles()
        .iter()
        .map(|t| {
            let k = t.map(key);
            let m = (0..3).min_by_key(|&i| k[i]).unwrap_or(0);
            [k[m], k[(m + 1) % 3], k[(m + 2) % 3]]
        })
        .collect();
    out.sort_unstable();
    out
}

/// A grid of `inner` samples surrounded by one layer of positive samples.
pub fn padded(inner: &[f64], dims: [usize; 3]) -> (Vec<f64>, [usize; 3]) {
    let [nx, ny, nz] = dims;
    let pd = [nx + 2, ny + 2, nz + 2];
    let mut v = vec![1.0; pd[0] * pd[1] * pd[2]];
    for z in 0..nz {
        for y in 0..ny {
            for x in 0..nx {
                v[(x + 1) + pd[0] * ((y + 1) + pd[1] * (z + 1))] = inner[x + nx * (y + ny * z)];
            }
        }
    }
    (v, pd)
}
