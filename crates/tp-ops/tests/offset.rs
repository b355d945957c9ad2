//! Offsets of meshes by a signed distance (issue 19, first part), judged
//! by closed forms: the volume of a cube grown by a ball or shrunk, the
//! distance of every output vertex to the cube, the components of two
//! cubes grown across their gap and the genus of a square ring whose hole
//! closes.

use tp_ops::tp_field::testing::mesh_distance;
use tp_ops::tp_field::{shapes, DAffine3, DVec3, Mesh};
use tp_ops::tp_octree::Extraction;
use tp_ops::{certify, offset, Options, Solid};

fn unit_cube_at(at: DVec3) -> Mesh {
    shapes::cuboid(DVec3::ONE)
        .transformed(&DAffine3::from_translation(at))
        .unwrap()
}

fn grown(m: &Mesh, r: f64, eps: f64) -> Extraction {
    let s = Solid::from_mesh(m, "mesh").unwrap();
    certify(offset(&s, r).unwrap(), &Options::relative(eps)).unwrap()
}

/// The exact distance from `p` to the unit cube centred at `c` (outside
/// positive, inside negative), in closed form.
fn cube_distance(p: DVec3, c: DVec3) -> f64 {
    let q = (p - c).abs() - DVec3::splat(0.5);
    q.max(DVec3::ZERO).length() + q.max_element().min(0.0)
}

/// A unit cube grown by r has volume 1 + 6 r + 3 pi r^2 + 4/3 pi r^3 and
/// shrunk by r the volume (1 - 2 r)^3; every vertex of the output is within
/// the certified bound of the offset surface, so its distance to the cube
/// is within the bound of r. Off the origin too.
#[test]
fn cube_offsets_have_their_closed_form() {
    use std::f64::consts::PI;
    for (at, r) in [
        (DVec3::ZERO, 0.1),
        (DVec3::ZERO, 0.35),
        (DVec3::ZERO, -0.2),
        (DVec3::new(5.0, -3.0, 2.0), 0.2),
    ] {
        let out = grown(&unit_cube_at(at), r, 1.0 / 96.0);
        let c = &out.certificate;
        assert!(c.certified, "r {r}: {:?}", c.problems);
        let t = &c.topology;
        assert_eq!((t.components.len(), t.genus), (1, Some(0)), "r {r}");
        let volume = if r > 0.0 {
            1.0 + 6.0 * r + 3.0 * PI * r * r + 4.0 / 3.0 * PI * r.powi(3)
        } else {
            (1.0 + 2.0 * r).powi(3)
        };
        let slack = c.hausdorff_bound * t.area;
        assert!(
            (t.volume - volume).abs() <= slack,
            "r {r}: {} vs {volume}",
            t.volume
        );
        let worst = out
            .mesh
            .positions()
            .iter()
            .map(|&p| (cube_distance(p, at) - r).abs())
            .fold(0.0, f64::max);
        assert!(
            worst <= c.hausdorff_bound,
            "r {r}: {worst} > {}",
            c.hausdorff_bound
        );
    }
}

/// Two unit cubes 0.2 apart, grown by a little less and a little more than
/// half the gap: two components, then one.
#[test]
fn growing_across_a_gap_joins() {
    let a = unit_cube_at(DVec3::ZERO);
    let b = unit_cube_at(DVec3::new(1.2, 0.0, 0.0));
    let (p, mut t) = a.clone().into_parts();
    let (q, u) = b.into_parts();
    let n = p.len() as u32;
    t.extend(u.into_iter().map(|x| x.map(|i| i + n)));
    let pair = Mesh::new([p, q].concat(), t).unwrap();
    for (r, want) in [(0.085, 2), (0.115, 1)] {
        let out = grown(&pair, r, 1.0 / 96.0);
        let c = &out.certificate;
        assert!(c.certified, "r {r}: {:?}", c.problems);
        assert_eq!(c.topology.components.len(), want, "r {r}");
    }
}

/// A square ring (a 3 x 3 block of voxels without its middle) grown by 0.4
/// of the hole's width keeps its hole (genus 1); by 0.6 the hole closes
/// (genus 0).
#[test]
fn a_ring_grown_past_its_hole_loses_it() {
    let ring = shapes::voxels([3, 3, 1], 1.0, |x, y, _| !(x == 1 && y == 1));
    for (r, genus) in [(0.4, 1), (0.6, 0)] {
        let out = grown(&ring, r, 1.0 / 96.0);
        let c = &out.certificate;
        assert!(c.certified, "r {r}: {:?}", c.problems);
        assert_eq!(c.topology.components.len(), 1, "r {r}");
        assert_eq!(c.topology.genus, Some(genus), "r {r}");
    }
}

/// A smooth tessellation (a torus of 2,304 triangles, stretched 1.15 in x so
/// that no point is equidistant from a whole ring of vertices): the two
/// triangles of each quad lie in one plane only up to rounding, so the
/// moved planes of neighbours cross a lattice edge at one point as far as
/// the cell's pieces tell; the pieces of that point's own box settle it.
/// Grown by 0.3 the hole (about 0.65 across to the nearest point) stays
/// (genus 1), by 0.9 it closes (genus 0), shrunk by 0.2 the tube stays a
/// torus; sampled output vertices are at the offset distance from the
/// mesh within the bound, by brute force over every triangle.
#[test]
fn smooth_tessellations_offset_certified() {
    let torus = shapes::torus(1.0, 0.35, 48, 24)
        .transformed(&DAffine3::from_scale(DVec3::new(1.15, 1.0, 1.0)))
        .unwrap();
    for (r, genus) in [(0.3, 1), (0.9, 0), (-0.2, 1)] {
        let out = grown(&torus, r, 1.0 / 48.0);
        let c = &out.certificate;
        assert!(c.certified, "r {r}: {:?}", c.problems);
        assert_eq!(c.topology.components.len(), 1, "r {r}");
        assert_eq!(c.topology.genus, Some(genus), "r {r}");
        let vertices = out.mesh.positions();
        let step = (vertices.len() / 150).max(1);
        for &p in vertices.iter().step_by(step) {
            let d = mesh_distance(&torus, p);
            // Shrunk, the vertices are inside: their depth is the distance.
            assert!(
                (d - r.abs()).abs() <= c.hausdorff_bound,
                "r {r}: {p} at {d}, bound {}",
                c.hausdorff_bound
            );
        }
    }
}

/// A non-finite distance is an error, not a mesh.
#[test]
fn bad_distances_are_refused() {
    let s = Solid::from_mesh(&unit_cube_at(DVec3::ZERO), "cube").unwrap();
    for d in [f64::NAN, f64::INFINITY] {
        let e = offset(&s, d).unwrap_err();
        assert!(e.to_string().contains("finite"), "{e}");
    }
}
