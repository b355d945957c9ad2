//! Triangle shape figures of a mesh: the smallest and largest angle, the
//! shares of angles under 20 and 10 degrees, and the valence histogram, as
//! remeshers report them.

use crate::Mesh;
use glam::DVec3;

/// Shape figures of a mesh's triangles ([`Mesh::quality`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Quality {
    /// The smallest interior angle of any triangle, in degrees (0 for a
    /// mesh without triangles).
    pub min_angle: f64,
    /// The largest, in degrees.
    pub max_angle: f64,
    /// The share of all angles under 20 degrees.
    pub under_20: f64,
    /// The share of all angles under 10 degrees.
    pub under_10: f64,
    /// `valence[k]`: how many used vertices have `k` distinct neighbours
    /// (the last entry counts `k` and more, `k = 12`).
    pub valence: Vec<usize>,
}

/// Valences of this and more share the histogram's last entry.
const TOP_VALENCE: usize = 12;

/// The interior angles of the triangle `t` at its corners, in degrees
/// (`atan2` of the corner's cross and dot products: 0 at a zero-length
/// side).
#[must_use]
pub fn corner_angles(t: &[DVec3; 3]) -> [f64; 3] {
    std::array::from_fn(|i| {
        let (a, b, c) = (t[i], t[(i + 1) % 3], t[(i + 2) % 3]);
        let (u, v) = (b - a, c - a);
        u.cross(v).length().atan2(u.dot(v)).to_degrees()
    })
}

impl Mesh {
    /// The shape figures of the triangles (degenerate ones count with the
    /// angles `atan2` gives them, zero-length sides as 0).
    #[must_use]
    pub fn quality(&self) -> Quality {
        let (mut min, mut max, mut under_20, mut under_10, mut n) =
            (f64::INFINITY, 0.0f64, 0usize, 0usize, 0usize);
        for t in self.triangle_positions() {
            for angle in corner_angles(&t) {
                min = min.min(angle);
                max = max.max(angle);
                under_20 += usize::from(angle < 20.0);
                under_10 += usize::from(angle < 10.0);
                n += 1;
            }
        }
        let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); self.vertex_count()];
        for t in self.triangles() {
            for i in 0..3 {
                let (a, b) = (t[i], t[(i + 1) % 3]);
                neighbours[a as usize].push(b);
                neighbours[b as usize].push(a);
            }
        }
        let mut valence = vec![0; TOP_VALENCE + 1];
        for list in &mut neighbours {
            if list.is_empty() {
                continue;
            }
            list.sort_unstable();
            list.dedup();
            valence[list.len().min(TOP_VALENCE)] += 1;
        }
        let share = |k: usize| if n == 0 { 0.0 } else { k as f64 / n as f64 };
        Quality {
            min_angle: if n == 0 { 0.0 } else { min },
            max_angle: max,
            under_20: share(under_20),
            under_10: share(under_10),
            valence,
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::{shapes, DVec3, Mesh};

    /// A cube's triangles are right isosceles: angles 45 and 90; its
    /// corners have valences 3 to 6 by the diagonals' directions, summing
    /// to twice its 18 edges.
    #[test]
    fn a_cube_has_the_angles_of_its_halved_squares() {
        let q = shapes::cuboid(DVec3::ONE).quality();
        assert!((q.min_angle - 45.0).abs() < 1e-9, "{q:?}");
        assert!((q.max_angle - 90.0).abs() < 1e-9, "{q:?}");
        assert_eq!((q.under_20, q.under_10), (0.0, 0.0));
        let degrees: usize = q.valence.iter().enumerate().map(|(k, n)| k * n).sum();
        assert_eq!(degrees, 2 * 18);
        assert_eq!(q.valence.iter().sum::<usize>(), 8);
    }

    /// One triangle with angles 5, 15 and 160 degrees (built from them by
    /// the law of sines): one angle of three under 10, two under 20.
    #[test]
    fn angles_and_shares_come_from_the_corners() {
        let (a, b) = (5f64.to_radians(), 15f64.to_radians());
        // Side AB = 1 along x; C from the angles at A and B.
        let ac = b.sin() / (a + b).sin();
        let c = DVec3::new(ac * a.cos(), ac * a.sin(), 0.0);
        let m = Mesh::new(vec![DVec3::ZERO, DVec3::X, c], vec![[0, 1, 2]]).unwrap();
        let q = m.quality();
        assert!((q.min_angle - 5.0).abs() < 1e-9, "{q:?}");
        assert!((q.max_angle - 160.0).abs() < 1e-9, "{q:?}");
        assert!((q.under_10 - 1.0 / 3.0).abs() < 1e-12);
        assert!((q.under_20 - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(q.valence[2], 3);
        assert_eq!(Mesh::empty().quality().min_angle, 0.0);
    }
}
