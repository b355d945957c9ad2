//! The topology report against closed-form answers and an independent
//! cubical-complex oracle.

use proptest::prelude::*;
use tp_mesh::{shapes, ClosedManifold, DVec3, Mesh, TopologyError, TriangleId};

#[test]
fn uv_sphere_is_a_closed_genus_0_surface() {
    for (s, r) in [(3, 2), (8, 5), (64, 32)] {
        let rep = shapes::uv_sphere(1.5, s, r).report();
        assert_eq!(rep.euler, 2, "{s}x{r}");
        assert_eq!(rep.genus, Some(0));
        assert_eq!(rep.components.len(), 1);
        assert!(rep.is_closed_manifold());
        // V = s (r - 1) + 2, F = 2 s (r - 1)
        assert_eq!(rep.vertices, s * (r - 1) + 2);
        assert_eq!(rep.triangles, 2 * s * (r - 1));
        assert!(rep.volume > 0.0);
    }
}

#[test]
fn torus_has_euler_0_and_genus_1() {
    let rep = shapes::torus(3.0, 1.0, 40, 20).report();
    assert_eq!((rep.vertices, rep.edges, rep.triangles), (800, 2400, 1600));
    assert_eq!((rep.euler, rep.genus), (0, Some(1)));
    assert!(rep.is_closed_manifold());
}

#[test]
fn genus_3_solid() {
    let rep = shapes::holed_plate(3, 0.25).report();
    assert_eq!(
        (rep.euler, rep.genus, rep.components.len()),
        (-4, Some(3), 1)
    );
    assert!(rep.is_closed_manifold());
    assert!((rep.volume - 18.0 * 0.25f64.powi(3)).abs() < 1e-12);
}

#[test]
fn two_disjoint_cubes_are_two_components() {
    let rep = shapes::two_cubes().report();
    assert_eq!(rep.components.len(), 2);
    assert_eq!((rep.euler, rep.genus), (4, Some(0)));
    for c in &rep.components {
        assert_eq!(
            (c.euler, c.genus, c.triangles, c.vertices),
            (2, Some(0), 12, 8)
        );
        assert!((c.volume - 1.0).abs() < 1e-12);
    }
    assert_eq!(rep.components[1].first_triangle, TriangleId(12));
    assert!((rep.volume - 2.0).abs() < 1e-12);
}

#[test]
fn open_cylinder_counts_its_boundary() {
    let n = 17;
    let rep = shapes::open_cylinder(1.0, 2.0, n).report();
    assert_eq!(rep.boundary_edges, 2 * n);
    assert_eq!(rep.euler, 0);
    assert!(!rep.closed && rep.manifold && rep.oriented);
    assert_eq!(rep.genus, None);
    let exact_area = std::f64::consts::TAU * 2.0;
    assert!(rep.area < exact_area && rep.area > 0.97 * exact_area);
}

#[test]
fn bowtie_vertex_is_non_manifold() {
    let rep = shapes::bowtie().report();
    assert_eq!(rep.nonmanifold_vertices, 1);
    assert_eq!(rep.nonmanifold_edges, 0);
    assert_eq!(rep.components.len(), 1);
    assert!(!rep.manifold);
    // Two cubes sharing one corner: closed edges, but a pinch vertex.
    let mut m = shapes::cuboid(DVec3::ONE);
    let other = m
        .transformed(&tp_mesh::DAffine3::from_translation(DVec3::ONE))
        .unwrap();
    m.append(&other).unwrap();
    let m = m.weld(0.0).unwrap().mesh;
    let rep = m.report();
    assert!(rep.closed && !rep.manifold);
    assert_eq!((rep.nonmanifold_vertices, rep.components.len()), (1, 1));
    assert!(ClosedManifold::new(m).is_err());
}

#[test]
fn fin_edge_is_non_manifold() {
    let rep = shapes::fin().report();
    assert_eq!(rep.nonmanifold_edges, 1);
    assert_eq!(rep.boundary_edges, 6);
    assert!(!rep.manifold && !rep.closed);
}

#[test]
fn flipped_triangle_is_flagged() {
    let (p, mut t) = shapes::torus(2.0, 0.5, 12, 6).into_parts();
    t[7].swap(0, 1);
    let m = Mesh::new(p, t).unwrap();
    let rep = m.report();
    assert!(!rep.oriented);
    assert_eq!(rep.misoriented_edges, 3);
    assert!(rep.closed && rep.manifold, "orientation is not topology");
    assert_eq!(rep.genus, Some(1));
    let errors = m.closed_manifold_errors();
    assert_eq!(errors.len(), 3);
    assert!(errors.iter().all(|e| matches!(e, TopologyError::Misoriented { triangles, .. } if triangles.contains(&TriangleId(7)))));
}

#[test]
fn duplicate_and_unreferenced_vertices_are_counted() {
    let (mut p, t) = shapes::cuboid(DVec3::ONE).into_parts();
    p.push(p[3]);
    p.push(DVec3::new(9.0, 9.0, 9.0));
    let rep = Mesh::new(p, t).unwrap().report();
    assert_eq!((rep.duplicate_vertices, rep.unreferenced_vertices), (1, 2));
    assert_eq!(rep.euler, 2, "unused vertices are not part of the surface");
}

/// Euler characteristic of the closed union of the solid voxels, counted as a
/// cubical complex: V - E + F - C over the cells touching a solid voxel.
fn cubical_euler(dims: [usize; 3], solid: &dyn Fn(usize, usize, usize) -> bool) -> i64 {
    let is = |i: i64, j: i64, k: i64| {
        i >= 0
            && j >= 0
            && k >= 0
            && (i as usize) < dims[0]
            && (j as usize) < dims[1]
            && (k as usize) < dims[2]
            && solid(i as usize, j as usize, k as usize)
    };
    let mut chi = 0i64;
    // A lattice cell is given by its lower corner and, per axis, whether it
    // spans that axis. It belongs to the complex when one of the voxels
    // containing it is solid.
    for k in 0..=dims[2] as i64 {
        for j in 0..=dims[1] as i64 {
            for i in 0..=dims[0] as i64 {
                for span in 0..8u32 {
                    let s = [span & 1 != 0, span & 2 != 0, span & 4 != 0];
                    let mut touched = false;
                    for d in 0..8u32 {
                        let off = [d & 1 != 0, d & 2 != 0, d & 4 != 0];
                        // Spanned axes fix the voxel; others may go either side.
                        if (0..3).any(|a| s[a] && off[a]) {
                            continue;
                        }
                        let v = [
                            i - i64::from(off[0]),
                            j - i64::from(off[1]),
                            k - i64::from(off[2]),
                        ];
                        touched |= is(v[0], v[1], v[2]);
                    }
                    if touched {
                        let dim = span.count_ones();
                        chi += if dim % 2 == 0 { 1 } else { -1 };
                    }
                }
            }
        }
    }
    chi
}

/// Number of (solid component, empty component) pairs that touch through a
/// face, with 6-connectivity and the outside of the grid empty. For a
/// manifold boundary, each such pair is bounded by exactly one connected
/// surface (Mayer-Vietoris on S^3), so this counts boundary components.
fn interface_pairs(dims: [usize; 3], solid: &dyn Fn(usize, usize, usize) -> bool) -> usize {
    // Pad by one empty layer so the outside is one empty component.
    let d = [dims[0] + 2, dims[1] + 2, dims[2] + 2];
    let idx = |i: usize, j: usize, k: usize| (k * d[1] + j) * d[0] + i;
    let filled = |i: usize, j: usize, k: usize| {
        i >= 1
            && j >= 1
            && k >= 1
            && i <= dims[0]
            && j <= dims[1]
            && k <= dims[2]
            && solid(i - 1, j - 1, k - 1)
    };
    let n = d[0] * d[1] * d[2];
    let mut label = vec![usize::MAX; n];
    let mut next = 0;
    for start in 0..n {
        if label[start] != usize::MAX {
            continue;
        }
        let (si, sj, sk) = (start % d[0], (start / d[0]) % d[1], start / (d[0] * d[1]));
        let kind = filled(si, sj, sk);
        let mut stack = vec![(si, sj, sk)];
        label[start] = next;
        while let Some((i, j, k)) = stack.pop() {
            let nbrs = [
                (i.wrapping_sub(1), j, k),
                (i + 1, j, k),
                (i, j.wrapping_sub(1), k),
                (i, j + 1, k),
                (i, j, k.wrapping_sub(1)),
                (i, j, k + 1),
            ];
            for (a, b, c) in nbrs {
                if a < d[0]
                    && b < d[1]
                    && c < d[2]
                    && filled(a, b, c) == kind
                    && label[idx(a, b, c)] == usize::MAX
                {
                    label[idx(a, b, c)] = next;
                    stack.push((a, b, c));
                }
            }
        }
        next += 1;
    }
    let mut pairs = std::collections::BTreeSet::new();
    for k in 0..d[2] {
        for j in 0..d[1] {
            for i in 0..d[0] {
                for (a, b, c) in [(i + 1, j, k), (i, j + 1, k), (i, j, k + 1)] {
                    if a < d[0] && b < d[1] && c < d[2] && filled(i, j, k) != filled(a, b, c) {
                        let (x, y) = (label[idx(i, j, k)], label[idx(a, b, c)]);
                        let (s, e) = if filled(i, j, k) { (x, y) } else { (y, x) };
                        pairs.insert((s, e));
                    }
                }
            }
        }
    }
    pairs.len()
}

/// A box of voxels `[lo, hi)` per axis in a 6^3 grid.
fn voxel_box() -> impl Strategy<Value = [(usize, usize); 3]> {
    let axis = (0usize..6, 1usize..5).prop_map(|(lo, len)| (lo, (lo + len).min(6)));
    [axis.clone(), axis.clone(), axis]
}

static MANIFOLD_CASES: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Random voxel solids (unions of boxes minus boxes): whenever the
    /// boundary is manifold, its Euler characteristic is twice the solid's
    /// (counted independently on the cubical complex) and its components are
    /// the solid/empty interfaces.
    #[test]
    fn voxel_boundaries_match_cubical_oracle(
        add in proptest::collection::vec(voxel_box(), 1..4),
        sub in proptest::collection::vec(voxel_box(), 0..3),
    ) {
        let dims = [6, 6, 6];
        let inside = |b: &[(usize, usize); 3], c: [usize; 3]| (0..3).all(|a| b[a].0 <= c[a] && c[a] < b[a].1);
        let solid = |i: usize, j: usize, k: usize| {
            add.iter().any(|b| inside(b, [i, j, k])) && !sub.iter().any(|b| inside(b, [i, j, k]))
        };
        let mesh = shapes::voxels(dims, 0.5, solid);
        let rep = mesh.report();
        prop_assert!(rep.oriented && rep.boundary_edges == 0);
        let count = (0..216).filter(|&v| solid(v % 6, (v / 6) % 6, v / 36)).count();
        prop_assert!((rep.volume - count as f64 * 0.125).abs() < 1e-9);
        if rep.manifold {
            MANIFOLD_CASES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            prop_assert!(rep.closed);
            prop_assert_eq!(rep.euler, 2 * cubical_euler(dims, &solid));
            prop_assert_eq!(rep.components.len(), interface_pairs(dims, &solid));
            prop_assert!(rep.triangles == 0 || ClosedManifold::new(mesh).is_ok());
        } else {
            prop_assert!(ClosedManifold::new(mesh).is_err());
        }
    }
}

#[test]
fn voxel_oracle_exercises_manifold_cases() {
    // Run the property directly and make sure a good share of its cases
    // reached the oracle branch (otherwise the property proves little).
    voxel_boundaries_match_cubical_oracle();
    let hits = MANIFOLD_CASES.load(std::sync::atomic::Ordering::Relaxed);
    assert!(hits >= 100, "only {hits} manifold cases");
}

#[test]
fn hollow_cube_has_two_shells() {
    // A 3x3x3 block with its centre removed: outer and inner shell.
    let mesh = shapes::voxels([3, 3, 3], 1.0, |i, j, k| (i, j, k) != (1, 1, 1));
    let rep = mesh.report();
    assert_eq!(rep.components.len(), 2);
    assert_eq!((rep.euler, rep.genus), (4, Some(0)));
    assert!((rep.volume - 26.0).abs() < 1e-12);
    let vols: Vec<f64> = rep.components.iter().map(|c| c.volume).collect();
    assert!(
        vols.iter().any(|&v| (v + 1.0).abs() < 1e-12),
        "inner shell faces inward: {vols:?}"
    );
    assert!(ClosedManifold::new(mesh).is_ok());
}
