//! Minkowski sums and differences with a tool that is not convex, given as
//! convex parts that overlap (`Tool::Parts`: the union of the parts' sums,
//! the intersection of their differences), judged by oracles the code did
//! not produce: a square ring (a union of unit voxels) and an L-shaped tool
//! (two boxes overlapping in a corner, sharing its planes) with every
//! coordinate a multiple of 0.2, so the exact sum is a union of boxes and
//! the exact difference a set of 0.2-cells, whose volumes are counted here
//! cell by cell from the definitions (`a + b` with `a` in a voxel and `b`
//! in a box; `x + L` inside the ring); the hole kept or closed by the
//! tool's arm length (genus 1 or 0).

use tp_ops::tp_field::{shapes, DAffine3, DVec3, Mesh};
use tp_ops::{certify, minkowski_mesh, MinkowskiOp, Options, Tool};

/// The grid step every coordinate is a multiple of.
const STEP: f64 = 0.2;

/// The square ring: 3 x 3 x 1 unit voxels without the middle one.
fn ring() -> Mesh {
    shapes::voxels([3, 3, 1], 1.0, |x, y, _| !(x == 1 && y == 1))
}

/// The ring's voxels as boxes (lowest corner, highest corner).
fn ring_boxes() -> Vec<(DVec3, DVec3)> {
    let mut boxes = Vec::new();
    for x in 0..3 {
        for y in 0..3 {
            if (x, y) != (1, 1) {
                let lo = DVec3::new(f64::from(x), f64::from(y), 0.0);
                boxes.push((lo, lo + DVec3::ONE));
            }
        }
    }
    boxes
}

/// The L of arm length `arm` and thickness 0.2: a box along x and one
/// along y, overlapping in the corner at the origin.
fn l_boxes(arm: f64) -> [(DVec3, DVec3); 2] {
    [
        (DVec3::ZERO, DVec3::new(arm, STEP, STEP)),
        (DVec3::ZERO, DVec3::new(STEP, arm, STEP)),
    ]
}

/// The L as one mesh of two overlapping box components.
fn l_tool(arm: f64) -> Mesh {
    let mut mesh = Mesh::empty();
    for (lo, hi) in l_boxes(arm) {
        let size = hi - lo;
        let b = shapes::cuboid(size)
            .transformed(&DAffine3::from_translation(lo + size / 2.0))
            .expect("finite");
        mesh.append(&b).expect("small");
    }
    mesh
}

/// The 0.2-cells between `lo` and `hi` whose centres satisfy `inside`: their
/// volume and the Euler characteristic of their closed union (the
/// alternating count of the distinct corners, edges, squares and cubes).
fn cells(lo: DVec3, hi: DVec3, inside: impl Fn(DVec3) -> bool) -> (f64, i64) {
    let n = ((hi - lo) / STEP).round();
    let mut count = 0u64;
    // Elements at doubled coordinates: odd ones along a cell's extent.
    let mut elements = std::collections::HashSet::new();
    for i in 0..n.x as i64 {
        for j in 0..n.y as i64 {
            for k in 0..n.z as i64 {
                let c = lo + (DVec3::new(i as f64, j as f64, k as f64) + 0.5) * STEP;
                if inside(c) {
                    count += 1;
                    for a in 0..27 {
                        elements.insert((2 * i + a % 3, 2 * j + a / 3 % 3, 2 * k + a / 9));
                    }
                }
            }
        }
    }
    let euler = elements
        .iter()
        .map(|&(x, y, z)| {
            if (x % 2 + y % 2 + z % 2) % 2 == 0 {
                1
            } else {
                -1
            }
        })
        .sum();
    (count as f64 * STEP.powi(3), euler)
}

fn in_box(p: DVec3, (lo, hi): (DVec3, DVec3)) -> bool {
    p.cmpgt(lo).all() && p.cmplt(hi).all()
}

/// Ring plus L: a point is in the sum when it is in some voxel plus some
/// box of the L (box plus box is the box of the summed corners). Arm 0.6
/// leaves a corner of the hole open (genus 1), arm 1.2 closes it (genus 0).
#[test]
fn a_ring_plus_an_l_keeps_or_closes_its_hole() {
    for (arm, genus) in [(0.6, 1), (1.2, 0)] {
        let tool = Tool::of_mesh(&l_tool(arm)).expect("two convex parts");
        assert!(matches!(&tool, Tool::Parts(p) if p.len() == 2));
        let out = certify(
            minkowski_mesh(&ring(), "ring", &tool, MinkowskiOp::Sum).unwrap(),
            &Options::relative(1.0 / 64.0),
        )
        .unwrap();
        let cert = &out.certificate;
        assert!(cert.certified, "arm {arm}: {:?}", cert.problems);
        let t = &cert.topology;
        assert_eq!((t.components.len(), t.genus), (1, Some(genus)), "arm {arm}");
        let sums: Vec<_> = ring_boxes()
            .into_iter()
            .flat_map(|(a0, a1)| l_boxes(arm).map(|(b0, b1)| (a0 + b0, a1 + b1)))
            .collect();
        let (want, euler) = cells(DVec3::ZERO, DVec3::new(4.4, 4.4, 1.2), |c| {
            sums.iter().any(|&b| in_box(c, b))
        });
        // One solid without cavities: its boundary's genus is 1 - euler.
        assert_eq!(1 - euler, i64::from(genus), "arm {arm}");
        assert!(
            (t.volume - want).abs() <= cert.hausdorff_bound * t.area,
            "arm {arm}: {} vs {want}",
            t.volume
        );
    }
}

/// Ring minus L: the points `x` with `x + L` inside the ring (every box of
/// the L inside the outer square and missing the hole), one solid whose
/// genus is counted on the cells: arm 0.6 leaves a ring (genus 1), arm 1.2
/// only a block in one corner (genus 0).
#[test]
fn a_ring_minus_an_l_is_where_the_l_fits() {
    let outer = (DVec3::ZERO, DVec3::new(3.0, 3.0, 1.0));
    let hole = (DVec3::new(1.0, 1.0, 0.0), DVec3::new(2.0, 2.0, 1.0));
    let fits = |x: DVec3, (b0, b1): (DVec3, DVec3)| {
        let (lo, hi) = (x + b0, x + b1);
        let in_outer = lo.cmpge(outer.0).all() && hi.cmple(outer.1).all();
        let misses_hole = (0..2).any(|i| hi[i] <= hole.0[i] || lo[i] >= hole.1[i]);
        in_outer && misses_hole
    };
    for (arm, genus) in [(0.6, 1), (1.2, 0)] {
        let tool = Tool::of_mesh(&l_tool(arm)).expect("two convex parts");
        let out = certify(
            minkowski_mesh(&ring(), "ring", &tool, MinkowskiOp::Difference).unwrap(),
            &Options::relative(1.0 / 64.0),
        )
        .unwrap();
        let cert = &out.certificate;
        assert!(cert.certified, "arm {arm}: {:?}", cert.problems);
        let t = &cert.topology;
        let (want, euler) = cells(DVec3::ZERO, DVec3::new(3.0, 3.0, 1.0), |c| {
            l_boxes(arm).iter().all(|&b| fits(c, b))
        });
        assert!(want > 0.0, "arm {arm}");
        assert_eq!(
            (t.components.len() as i64, t.genus.map(i64::from)),
            (1, Some(1 - euler)),
            "arm {arm}"
        );
        assert_eq!(t.genus, Some(genus), "arm {arm}");
        assert!(
            (t.volume - want).abs() <= cert.hausdorff_bound * t.area,
            "arm {arm}: {} vs {want}",
            t.volume
        );
    }
}

/// A tool of several components is the union of its parts only when each
/// is convex; the error names the one that is not.
#[test]
fn every_part_of_a_tool_must_be_convex() {
    let mut tool = l_tool(0.6);
    tool.append(&shapes::torus(1.0, 0.3, 12, 8)).unwrap();
    let e = Tool::of_mesh(&tool).unwrap_err();
    assert!(e.contains("component 2") && e.contains("not convex"), "{e}");
    let e = Tool::of_mesh(&shapes::torus(1.0, 0.3, 12, 8)).unwrap_err();
    assert!(e.contains("convex parts"), "{e}");
    assert!(matches!(
        Tool::of_mesh(&shapes::cuboid(DVec3::ONE)),
        Ok(Tool::Convex(_))
    ));
}

/// Parts that share planes exactly (the axis-aligned L) give no warning;
/// turned, their shared planes are planes only up to rounding and the sum
/// warns that it is unlikely to certify.
#[test]
fn parts_sharing_planes_up_to_rounding_are_reported() {
    let warned = |tool: &Mesh| {
        let tool = Tool::of_mesh(tool).expect("two convex parts");
        let solid = minkowski_mesh(&ring(), "ring", &tool, MinkowskiOp::Sum).unwrap();
        solid
            .warnings
            .iter()
            .any(|w| w.to_string().contains("only up to rounding"))
    };
    assert!(!warned(&l_tool(0.6)));
    let turn = DAffine3::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
    assert!(warned(&l_tool(0.6).transformed(&turn).unwrap()));
}

/// With `-B` (each part mirrored through the origin, the
/// configuration-space obstacle), the sum is the ring plus the mirrored
/// boxes: counted on the cells as above.
#[test]
fn a_ring_plus_a_mirrored_l() {
    let arm = 0.6;
    let tool = Tool::of_mesh(&l_tool(arm))
        .expect("two convex parts")
        .negated();
    let out = certify(
        minkowski_mesh(&ring(), "ring", &tool, MinkowskiOp::Sum).unwrap(),
        &Options::relative(1.0 / 64.0),
    )
    .unwrap();
    let cert = &out.certificate;
    assert!(cert.certified, "{:?}", cert.problems);
    let sums: Vec<_> = ring_boxes()
        .into_iter()
        .flat_map(|(a0, a1)| l_boxes(arm).map(|(b0, b1)| (a0 - b1, a1 - b0)))
        .collect();
    let (want, euler) = cells(
        DVec3::new(-0.6, -0.6, -0.2),
        DVec3::new(3.0, 3.0, 1.0),
        |c| sums.iter().any(|&b| in_box(c, b)),
    );
    let t = &cert.topology;
    assert_eq!(
        (t.components.len() as i64, t.genus.map(i64::from)),
        (1, Some(1 - euler))
    );
    assert!(
        (t.volume - want).abs() <= cert.hausdorff_bound * t.area,
        "{} vs {want}",
        t.volume
    );
    // The ring is symmetric, so the volume alone cannot tell -L from L:
    // the bounds can.
    let b = out.mesh.bounds();
    let (lo, hi) = (DVec3::new(-0.6, -0.6, -0.2), DVec3::new(3.0, 3.0, 1.0));
    assert!(
        (b.min - lo).abs().max_element() <= cert.hausdorff_bound
            && (b.max - hi).abs().max_element() <= cert.hausdorff_bound,
        "{b:?}"
    );
}
