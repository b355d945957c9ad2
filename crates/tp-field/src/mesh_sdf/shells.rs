//! Nested shells. A closed oriented manifold made of several shells bounds
//! a solid through its pseudonormals only where its winding number is 0 or
//! 1 (or 0 and -1 everywhere: wound inside out as a whole): a cavity in a
//! part, a part in a cavity. A shell inside another of the same orientation
//! (winding number 2 inside it) is not; such a mesh takes the winding-number
//! sign, which makes the solid the set of points inside any shell.

use rayon::prelude::*;

use super::sign::solid_angle;
use crate::{Mesh, TopologyReport};

/// A shell where the winding number leaves {0, 1} (or {0, -1} when the
/// mesh's volume is negative): its first triangle, the first triangle of a
/// shell that contains it (if any), and the winding number found (inside
/// or just outside the shell). `None` when the shells nest as a solid's do.
/// Expects a closed oriented manifold whose shells do not intersect.
pub(super) fn nested(mesh: &Mesh, report: &TopologyReport) -> Option<(u32, Option<u32>, i64)> {
    let shells = &report.components;
    if shells.len() < 2 {
        return None;
    }
    let ids = mesh.shell_ids();
    let mut members: Vec<Vec<u32>> = vec![Vec::new(); shells.len()];
    for (t, &s) in ids.iter().enumerate() {
        members[s as usize].push(t as u32);
    }
    let total: f64 = shells.iter().map(|s| s.volume).sum();
    let allowed = if total < 0.0 { [-1, 0] } else { [0, 1] };
    // The winding number of shell `j` at `p` (not on it): its solid angle
    // over the whole sphere, an integer up to rounding.
    let winding = |j: usize, p| -> i64 {
        let sum: f64 = members[j]
            .iter()
            .map(|&t| {
                let [a, b, c] = mesh.triangle(t as usize);
                solid_angle(p, a, b, c)
            })
            .sum();
        (sum / (4.0 * std::f64::consts::PI)).round() as i64
    };
    (0..shells.len())
        .into_par_iter()
        .filter_map(|i| {
            let first = shells[i].first_triangle.0;
            let p = mesh.positions()[mesh.triangles()[first as usize][0] as usize];
            let mut outside = 0;
            let mut container = None;
            for (j, s) in shells.iter().enumerate() {
                if j == i || !s.bounds.contains(p) {
                    continue;
                }
                let w = winding(j, p);
                if w != 0 {
                    outside += w;
                    container.get_or_insert(s.first_triangle.0);
                }
            }
            let inside = outside + if shells[i].volume < 0.0 { -1 } else { 1 };
            let bad = [outside, inside]
                .into_iter()
                .find(|w| !allowed.contains(w))?;
            Some((first, container, bad))
        })
        .min_by_key(|&(first, ..)| first)
}
