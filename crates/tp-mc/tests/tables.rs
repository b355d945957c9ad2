//! Regenerates the case tables and checks every case and every combination
//! of face decisions against independent geometric and combinatorial
//! oracles.

use std::collections::BTreeSet;

use tp_field::DVec3;
use tp_mc::cube::{
    self, ambiguous_faces, cell_polygons, cell_triangles, generate_polygons, triangulate_cell,
    FaceDecision, CORNERS, EDGES, FACES,
};

fn neg(case: u8, c: u8) -> bool {
    case >> c & 1 == 1
}

fn corner(c: u8) -> DVec3 {
    let [x, y, z] = CORNERS[c as usize];
    DVec3::new(x as f64, y as f64, z as f64)
}

fn midpoint(e: u8) -> DVec3 {
    let [a, b] = EDGES[e as usize];
    (corner(a) + corner(b)) * 0.5
}

/// Faces containing both edges (by their corners, not the crate's tables).
fn common_faces(a: u8, b: u8) -> Vec<usize> {
    (0..6)
        .filter(|&f| {
            let on = |e: u8| EDGES[e as usize].iter().all(|c| FACES[f].contains(c));
            on(a) && on(b)
        })
        .collect()
}

/// Every decision combination over the ambiguous faces of `case`.
fn decision_sets(case: u8) -> Vec<[FaceDecision; 6]> {
    let amb = ambiguous_faces(case);
    let faces: Vec<usize> = (0..6).filter(|f| amb >> f & 1 == 1).collect();
    (0..1u32 << faces.len())
        .map(|bits| {
            let mut d = [FaceDecision::JoinPositive; 6];
            for (i, &f) in faces.iter().enumerate() {
                if bits >> i & 1 == 1 {
                    d[f] = FaceDecision::JoinNegative;
                }
            }
            d
        })
        .collect()
}

/// The directed segments of a polygon set lying on face `f`.
fn segments_on(polys: &cube::CellPolygons, f: usize) -> BTreeSet<(u8, u8)> {
    let mut s = BTreeSet::new();
    for p in polys.iter() {
        for i in 0..p.len() {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            if common_faces(a, b).contains(&f) {
                s.insert((a, b));
            }
        }
    }
    s
}

#[test]
fn every_case_gives_closed_disjoint_cycles_through_exactly_the_crossing_edges() {
    let mut entries = 0;
    for case in 0..=255u8 {
        // Ambiguity oracle: faces whose corners alternate in sign.
        for (f, q) in FACES.iter().enumerate() {
            let s: Vec<bool> = q.iter().map(|&c| neg(case, c)).collect();
            let alt = s[0] != s[1] && s[1] != s[2] && s[2] != s[3];
            assert_eq!(
                ambiguous_faces(case) >> f & 1 == 1,
                alt,
                "case {case} face {f}"
            );
        }
        let crossing: BTreeSet<u8> = (0..12u8)
            .filter(|&e| {
                let [a, b] = EDGES[e as usize];
                neg(case, a) != neg(case, b)
            })
            .collect();
        for d in decision_sets(case) {
            entries += 1;
            let polys = generate_polygons(case, d);
            assert_eq!(
                &polys,
                cell_polygons(case, &d),
                "table differs from regeneration"
            );
            let mut used = BTreeSet::new();
            for p in polys.iter() {
                assert!(p.len() >= 3, "case {case}: polygon {p:?} too short");
                for i in 0..p.len() {
                    assert!(used.insert(p[i]), "case {case}: edge {} used twice", p[i]);
                    let faces = common_faces(p[i], p[(i + 1) % p.len()]);
                    assert_eq!(
                        faces.len(),
                        1,
                        "case {case}: {p:?} step {i} not on one face"
                    );
                }
            }
            assert_eq!(used, crossing, "case {case}: polygons miss crossing edges");
            // The tabulated triangles are the regenerated triangulation.
            assert_eq!(cell_triangles(case, &d), &triangulate_cell(&polys)[..]);
        }
    }
    assert!(entries > 256);
}

#[test]
fn segments_keep_positive_corners_on_their_left_seen_from_outside() {
    for case in 0..=255u8 {
        for d in decision_sets(case) {
            let polys = generate_polygons(case, d);
            for f in 0..6 {
                let axis = f / 2;
                let mut outward = DVec3::ZERO;
                outward[axis] = if f % 2 == 1 { 1.0 } else { -1.0 };
                let segs = segments_on(&polys, f);
                let ncross = FACES[f]
                    .iter()
                    .enumerate()
                    .filter(|&(i, &c)| neg(case, c) != neg(case, FACES[f][(i + 1) % 4]))
                    .count();
                assert_eq!(segs.len(), ncross / 2, "case {case} face {f}");
                for &(a, b) in &segs {
                    let (pa, pb) = (midpoint(a), midpoint(b));
                    let side = |c: u8| (pb - pa).cross(corner(c) - pa).dot(outward);
                    let left: Vec<u8> = FACES[f]
                        .iter()
                        .copied()
                        .filter(|&c| side(c) > 0.0)
                        .collect();
                    let right: Vec<u8> = FACES[f]
                        .iter()
                        .copied()
                        .filter(|&c| side(c) < 0.0)
                        .collect();
                    if ncross == 2 {
                        assert!(left.iter().all(|&c| !neg(case, c)), "case {case} face {f}");
                        assert!(right.iter().all(|&c| neg(case, c)), "case {case} face {f}");
                    } else {
                        // The segment cuts off one corner; its sign follows
                        // the face decision.
                        let (lone, on_left) = if left.len() == 1 {
                            (left[0], true)
                        } else {
                            (right[0], false)
                        };
                        assert_eq!(on_left, !neg(case, lone), "case {case} face {f}");
                        let cut_negative = d[f] == FaceDecision::JoinPositive;
                        assert_eq!(neg(case, lone), cut_negative, "case {case} face {f}");
                    }
                }
            }
        }
    }
}

#[test]
fn neighbours_sharing_a_face_have_opposite_segments() {
    for axis in 0..3 {
        let hi = 2 * axis + 1; // face of cell A at coordinate 1
        let lo = 2 * axis; // the same face seen from cell B at coordinate 0
        let bit = 1u8 << axis;
        let map_edge = |e: u8| {
            let [a, b] = EDGES[e as usize];
            let (a, b) = (a ^ bit, b ^ bit);
            EDGES
                .iter()
                .position(|&[x, y]| (x, y) == (a.min(b), a.max(b)))
                .unwrap() as u8
        };
        for ca in 0..=255u8 {
            for cb in 0..=255u8 {
                if FACES[hi].iter().any(|&c| neg(ca, c) != neg(cb, c ^ bit)) {
                    continue;
                }
                for d in [FaceDecision::JoinPositive, FaceDecision::JoinNegative] {
                    let (mut da, mut db) = (
                        [FaceDecision::JoinPositive; 6],
                        [FaceDecision::JoinPositive; 6],
                    );
                    da[hi] = d;
                    db[lo] = d;
                    let sa: BTreeSet<(u8, u8)> = segments_on(&generate_polygons(ca, da), hi)
                        .into_iter()
                        .map(|(a, b)| (map_edge(b), map_edge(a)))
                        .collect();
                    let sb = segments_on(&generate_polygons(cb, db), lo);
                    assert_eq!(sa, sb, "cases {ca} / {cb} across axis {axis}");
                }
            }
        }
    }
}

#[test]
fn polygons_face_outward_from_the_negative_corners() {
    // Geometric oracle: with vertices at edge midpoints, the Newell normal of
    // each polygon points away from the negative corners it encloses, i.e.
    // towards the side of its plane where the positive corners are. Tube-like
    // polygons (eight or more vertices, from joining decisions on opposite
    // faces) have no meaningful mean plane; their orientation is checked by
    // the signed volumes in `grids.rs`.
    for case in 1..=254u8 {
        for d in decision_sets(case) {
            for p in generate_polygons(case, d).iter().filter(|p| p.len() < 8) {
                let pts: Vec<DVec3> = p.iter().map(|&e| midpoint(e)).collect();
                let mut n = DVec3::ZERO;
                for i in 0..pts.len() {
                    n += pts[i].cross(pts[(i + 1) % pts.len()]);
                }
                // Summed over the polygon's edges, the step from the
                // negative end to the positive end goes along the normal
                // (each single edge need not: polygons are not planar).
                let flux: f64 = p
                    .iter()
                    .map(|&e| {
                        let [a, b] = EDGES[e as usize];
                        let (inside, outside) = if neg(case, a) { (a, b) } else { (b, a) };
                        (corner(outside) - corner(inside)).dot(n)
                    })
                    .sum();
                assert!(flux > 0.0, "case {case} polygon {p:?}");
            }
        }
    }
}

#[test]
fn asymptotic_decider_follows_the_bilinear_saddle() {
    // Saddle of a - b - c + d form: negatives at (0,0) and (1,1).
    assert_eq!(
        cube::asymptotic_decider([-1.0, 0.5, 0.5, -1.0]),
        FaceDecision::JoinNegative
    );
    assert_eq!(
        cube::asymptotic_decider([-0.1, 1.0, 1.0, -0.1]),
        FaceDecision::JoinPositive
    );
    // Saddle exactly zero counts as positive.
    assert_eq!(
        cube::asymptotic_decider([-1.0, 1.0, 1.0, -1.0]),
        FaceDecision::JoinPositive
    );
    // Not ambiguous.
    assert_eq!(
        cube::asymptotic_decider([-1.0, -1.0, 1.0, 1.0]),
        FaceDecision::JoinPositive
    );
}
