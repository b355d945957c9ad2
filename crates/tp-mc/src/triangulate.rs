//! Triangulation of a 3-D polygon loop by planar projection and ear
//! clipping with exact orientation predicates.

use tp_field::DVec3;

/// Triangulates a closed polygon loop given by its vertices in order.
///
/// The loop is projected onto the coordinate plane most nearly
/// perpendicular to its Newell normal, keeping its orientation, and the
/// projection is ear-clipped with exact (`robust`) orientation tests; among
/// the valid ears the one with the largest smallest angle is clipped first.
/// Every returned triangle `[a, b, c]` indexes `points` and is ordered like
/// the loop, so the triangles are consistently oriented with it (their
/// normals agree with the loop's right-hand normal). A loop of `n >= 3`
/// vertices gives `n - 2` triangles and uses every loop edge once.
///
/// This is the triangulation for the non-convex loops an adaptive complex
/// produces when a coarse face's segment is replaced by the polyline
/// through its finer neighbours' crossings; the convex table polygons are
/// fanned instead.
///
/// # Limits
/// If the projection is not a simple polygon (the loop folds over itself in
/// projection, or is degenerate) no ear may exist; the remaining vertices
/// are then fanned from the first remaining vertex, which keeps the
/// combinatorics (`n - 2` triangles, loop edges used once, consistent
/// orientation) but may produce overlapping or degenerate triangles.
#[must_use]
pub fn triangulate_loop(points: &[DVec3]) -> Vec<[u32; 3]> {
    let n = points.len();
    if n < 3 {
        return Vec::new();
    }
    if n == 3 {
        return vec![[0, 1, 2]];
    }
    // Newell normal.
    let mut normal = DVec3::ZERO;
    for i in 0..n {
        let a = points[i];
        let b = points[(i + 1) % n];
        normal += DVec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    let abs = normal.abs();
    let d = if abs.x >= abs.y && abs.x >= abs.z {
        0
    } else if abs.y >= abs.z {
        1
    } else {
        2
    };
    let (mut u, mut v) = ((d + 1) % 3, (d + 2) % 3);
    if normal[d] < 0.0 {
        std::mem::swap(&mut u, &mut v);
    }
    let p2: Vec<robust::Coord<f64>> = points
        .iter()
        .map(|p| robust::Coord { x: p[u], y: p[v] })
        .collect();
    let orient = |a: usize, b: usize, c: usize| robust::orient2d(p2[a], p2[b], p2[c]);

    let mut idx: Vec<usize> = (0..n).collect();
    let mut tris = Vec::with_capacity(n - 2);
    while idx.len() > 3 {
        let m = idx.len();
        let mut best: Option<(usize, f64)> = None;
        for k in 0..m {
            let (a, b, c) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
            if orient(a, b, c) <= 0.0 {
                continue;
            }
            let blocked = idx.iter().any(|&q| {
                if q == a || q == b || q == c || p2[q] == p2[a] || p2[q] == p2[b] || p2[q] == p2[c]
                {
                    return false;
                }
                orient(a, b, q) >= 0.0 && orient(b, c, q) >= 0.0 && orient(c, a, q) >= 0.0
            });
            if blocked {
                continue;
            }
            let q = min_angle_cos(points[a], points[b], points[c]);
            if best.is_none_or(|(_, bq)| q < bq) {
                best = Some((k, q));
            }
        }
        match best {
            Some((k, _)) => {
                let (a, b, c) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
                tris.push([a as u32, b as u32, c as u32]);
                idx.remove(k);
            }
            None => {
                // Not a simple polygon in projection: fan the rest.
                for s in 1..idx.len() - 1 {
                    tris.push([idx[0] as u32, idx[s] as u32, idx[s + 1] as u32]);
                }
                return tris;
            }
        }
    }
    tris.push([idx[0] as u32, idx[1] as u32, idx[2] as u32]);
    tris
}

/// The largest cosine of the triangle's angles (smaller is better shaped).
fn min_angle_cos(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let cos = |p: DVec3, q: DVec3, r: DVec3| {
        let (e1, e2) = (q - p, r - p);
        let l = e1.length() * e2.length();
        if l > 0.0 {
            e1.dot(e2) / l
        } else {
            1.0
        }
    };
    cos(a, b, c).max(cos(b, c, a)).max(cos(c, a, b))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area_normal(points: &[DVec3], tris: &[[u32; 3]]) -> DVec3 {
        tris.iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| points[i as usize]);
                (b - a).cross(c - a)
            })
            .sum()
    }

    #[test]
    fn non_convex_loop_keeps_orientation_and_area() {
        // An L-shaped loop in the plane z = 1, counter-clockwise from +z.
        let pts: Vec<DVec3> = [(0., 0.), (2., 0.), (2., 1.), (1., 1.), (1., 2.), (0., 2.)]
            .iter()
            .map(|&(x, y)| DVec3::new(x, y, 1.0))
            .collect();
        let t = triangulate_loop(&pts);
        assert_eq!(t.len(), 4);
        let n = area_normal(&pts, &t);
        assert!((n - DVec3::new(0.0, 0.0, 6.0)).length() < 1e-12, "{n}");
        // Reversed loop: reversed normal.
        let rev: Vec<DVec3> = pts.iter().rev().copied().collect();
        let n = area_normal(&rev, &triangulate_loop(&rev));
        assert!((n + DVec3::new(0.0, 0.0, 6.0)).length() < 1e-12);
        // Every triangle has positive area along the normal.
        for tri in triangulate_loop(&pts) {
            let [a, b, c] = tri.map(|i| pts[i as usize]);
            assert!((b - a).cross(c - a).z > 0.0);
        }
    }

    #[test]
    fn collinear_points_on_a_patched_edge() {
        // A square whose bottom edge carries two extra (collinear) vertices,
        // as a patched coarse face segment does; tilted out of plane.
        let pts: Vec<DVec3> = [(0., 0.), (1., 0.), (2., 0.), (3., 0.), (3., 3.), (0., 3.)]
            .iter()
            .map(|&(x, y)| DVec3::new(x, y, 0.1 * x))
            .collect();
        let t = triangulate_loop(&pts);
        assert_eq!(t.len(), 4);
        for tri in &t {
            let [a, b, c] = tri.map(|i| pts[i as usize]);
            assert!((b - a).cross(c - a).length() > 1e-9, "degenerate {tri:?}");
        }
    }
}
