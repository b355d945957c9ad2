//! Closing the holes of a mesh: each loop of boundary edges fanned from a
//! new vertex at its centroid.

use std::collections::{BTreeMap, HashMap};

use glam::DVec3;

use crate::Mesh;

impl Mesh {
    /// Closes every hole whose boundary is a loop: the edges used by one
    /// triangle (and not by a triangle in the other direction), walked
    /// against their direction, are chained into loops, and each loop of
    /// three or more edges is fanned from a new vertex at the centroid of
    /// its vertices, oriented like the rest. Returns the number of loops
    /// closed. Edges used by more than two triangles, or twice in one
    /// direction, are left as they are; so is a chain that does not close.
    /// Deterministic: loops are walked from their smallest edge, and at a
    /// vertex with several boundary edges the smallest is taken first.
    pub fn fill_holes(&mut self) -> usize {
        let mut count: HashMap<(u32, u32), u32> = HashMap::new();
        for t in self.triangles() {
            for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                *count.entry((a, b)).or_insert(0) += 1;
            }
        }
        // The edges the missing triangles would use: reversed boundary edges.
        let mut out: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
        for (&(a, b), &n) in &count {
            if n == 1 && !count.contains_key(&(b, a)) {
                out.entry(b).or_default().push(a);
            }
        }
        for ends in out.values_mut() {
            ends.sort_unstable();
            ends.reverse(); // popped smallest first
        }
        let (mut positions, mut triangles) = (self.positions().to_vec(), self.triangles().to_vec());
        let mut closed = 0;
        let starts: Vec<u32> = out.keys().copied().collect();
        for start in starts {
            while out.get(&start).is_some_and(|e| !e.is_empty()) {
                if close_loop_from(start, &mut out, &mut positions, &mut triangles) {
                    closed += 1;
                }
            }
        }
        if closed > 0 {
            // Centroids of finite positions are finite; indices are in range.
            if let Ok(m) = Mesh::new(positions, triangles) {
                *self = m;
            }
        }
        closed
    }
}

/// Walks the boundary loop from `start` along `out` (consuming its edges)
/// and fans it from its centroid; `false` if it does not close or is
/// shorter than three edges.
fn close_loop_from(
    start: u32,
    out: &mut BTreeMap<u32, Vec<u32>>,
    positions: &mut Vec<DVec3>,
    triangles: &mut Vec<[u32; 3]>,
) -> bool {
    {
        let mut lp = vec![start];
        let mut at = start;
        let complete = loop {
            let Some(next) = out.get_mut(&at).and_then(Vec::pop) else {
                break false;
            };
            if next == start {
                break true;
            }
            lp.push(next);
            at = next;
        };
        if !complete || lp.len() < 3 {
            return false;
        }
        let c = positions.len() as u32;
        let centroid = lp.iter().map(|&i| positions[i as usize]).sum::<DVec3>() / lp.len() as f64;
        positions.push(centroid);
        for i in 0..lp.len() {
            triangles.push([c, lp[i], lp[(i + 1) % lp.len()]]);
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    #[test]
    fn a_cube_without_two_faces_is_closed_again() {
        let cube = crate::shapes::cuboid(DVec3::ONE);
        let full = cube.report();
        // Drop the two triangles of the face at x = 0.5 and one of the
        // face at x = -0.5: two holes apart.
        let p = cube.positions();
        let normal = |t: &[u32; 3]| {
            let [a, b, c] = t.map(|i| p[i as usize]);
            (b - a).cross(c - a).normalize()
        };
        let mut t: Vec<[u32; 3]> = cube
            .triangles()
            .iter()
            .copied()
            .filter(|t| normal(t).x < 0.5)
            .collect();
        let back = t.iter().position(|t| normal(t).x < -0.5).unwrap();
        t.remove(back);
        let mut open = crate::Mesh::new(cube.positions().to_vec(), t).unwrap();
        let before = open.report();
        assert!(!before.closed);
        assert_eq!(open.fill_holes(), 2);
        let after = open.report();
        assert!(
            after.closed && after.manifold && after.oriented,
            "{after:?}"
        );
        assert_eq!(after.euler, full.euler);
        assert!((after.volume - full.volume).abs() < 1e-12);
        // Nothing to do on a closed mesh.
        let mut again = open.clone();
        assert_eq!(again.fill_holes(), 0);
        assert_eq!(again.triangles().len(), open.triangles().len());
    }
}
