//! Meshes with known topology, generated in code: test oracles and demo
//! inputs that need no files.
//!
//! Every generator's topology is known in closed form (stated on each
//! function), so tests can check the report, the readers and later the
//! extractors against it.
//!
//! # Panics
//! Each generator panics if a size parameter is not finite, because the
//! result would have non-finite coordinates. Segment counts below the
//! minimum are raised to it.

use glam::DVec3;

use crate::Mesh;

fn build(positions: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Mesh {
    Mesh::new(positions, triangles).expect("generator parameters must be finite")
}

/// A UV sphere of `radius` centred at the origin with `segments` around the
/// z axis (at least 3) and `rings` from pole to pole (at least 2).
///
/// Closed, manifold, oriented; Euler characteristic 2, genus 0.
#[must_use]
pub fn uv_sphere(radius: f64, segments: usize, rings: usize) -> Mesh {
    let (ns, nr) = (segments.max(3), rings.max(2));
    let mut p = vec![DVec3::new(0.0, 0.0, radius)];
    for i in 1..nr {
        let theta = std::f64::consts::PI * i as f64 / nr as f64;
        for j in 0..ns {
            let phi = std::f64::consts::TAU * j as f64 / ns as f64;
            p.push(
                radius
                    * DVec3::new(
                        theta.sin() * phi.cos(),
                        theta.sin() * phi.sin(),
                        theta.cos(),
                    ),
            );
        }
    }
    p.push(DVec3::new(0.0, 0.0, -radius));
    let south = (p.len() - 1) as u32;
    let v = |i: usize, j: usize| (1 + (i - 1) * ns + j % ns) as u32;
    let mut t = Vec::new();
    for j in 0..ns {
        t.push([0, v(1, j), v(1, j + 1)]);
        for i in 1..nr - 1 {
            t.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
            t.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
        }
        t.push([south, v(nr - 1, j + 1), v(nr - 1, j)]);
    }
    build(p, t)
}

/// A torus around the z axis with tube centre radius `major` and tube radius
/// `minor`, `major_segments` around z and `minor_segments` around the tube
/// (each at least 3).
///
/// Closed, manifold, oriented; Euler characteristic 0, genus 1.
#[must_use]
pub fn torus(major: f64, minor: f64, major_segments: usize, minor_segments: usize) -> Mesh {
    let (nu, nv) = (major_segments.max(3), minor_segments.max(3));
    let mut p = Vec::with_capacity(nu * nv);
    for i in 0..nu {
        let u = std::f64::consts::TAU * i as f64 / nu as f64;
        for j in 0..nv {
            let v = std::f64::consts::TAU * j as f64 / nv as f64;
            let r = major + minor * v.cos();
            p.push(DVec3::new(r * u.cos(), r * u.sin(), minor * v.sin()));
        }
    }
    let id = |i: usize, j: usize| ((i % nu) * nv + j % nv) as u32;
    let mut t = Vec::with_capacity(2 * nu * nv);
    for i in 0..nu {
        for j in 0..nv {
            t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    build(p, t)
}

/// An open tube of `radius` along z from 0 to `height`, `segments` around
/// (at least 3), without caps.
///
/// Manifold and oriented but open: `2 * segments` boundary edges, Euler
/// characteristic 0 (an annulus), no genus.
#[must_use]
pub fn open_cylinder(radius: f64, height: f64, segments: usize) -> Mesh {
    let n = segments.max(3);
    let mut p = Vec::with_capacity(2 * n);
    for z in [0.0, height] {
        for j in 0..n {
            let phi = std::f64::consts::TAU * j as f64 / n as f64;
            p.push(DVec3::new(radius * phi.cos(), radius * phi.sin(), z));
        }
    }
    let id = |ring: usize, j: usize| (ring * n + j % n) as u32;
    let mut t = Vec::with_capacity(2 * n);
    for j in 0..n {
        t.push([id(0, j), id(0, j + 1), id(1, j + 1)]);
        t.push([id(0, j), id(1, j + 1), id(1, j)]);
    }
    build(p, t)
}

/// The boundary of a union of unit voxels scaled by `size`: voxel `(i, j, k)`
/// of the `dims` grid is solid when `solid(i, j, k)`. The grid's lower
/// corner is the origin.
///
/// Each exposed voxel face becomes two triangles, oriented outward; vertices
/// are shared through the lattice, so the result is closed and oriented.
/// It is manifold unless two solid voxels meet only along an edge or at a
/// corner, which the report then flags.
#[must_use]
pub fn voxels(dims: [usize; 3], size: f64, solid: impl Fn(usize, usize, usize) -> bool) -> Mesh {
    let filled = |c: [i64; 3]| {
        (0..3).all(|a| c[a] >= 0 && (c[a] as usize) < dims[a])
            && solid(c[0] as usize, c[1] as usize, c[2] as usize)
    };
    let lat = [dims[0] + 1, dims[1] + 1, dims[2] + 1];
    let mut index = vec![u32::MAX; lat[0] * lat[1] * lat[2]];
    let mut p = Vec::new();
    let mut vertex = |c: [usize; 3], p: &mut Vec<DVec3>| {
        let k = (c[2] * lat[1] + c[1]) * lat[0] + c[0];
        if index[k] == u32::MAX {
            index[k] = p.len() as u32;
            p.push(size * DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64));
        }
        index[k]
    };
    let mut t = Vec::new();
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                let c = [i as i64, j as i64, k as i64];
                if !filled(c) {
                    continue;
                }
                for axis in 0..3 {
                    for positive in [false, true] {
                        let mut n = c;
                        n[axis] += if positive { 1 } else { -1 };
                        if filled(n) {
                            continue;
                        }
                        // (b, c) cyclic after `axis`, so b x c = axis.
                        let (b, cc) = ((axis + 1) % 3, (axis + 2) % 3);
                        let mut quad = [(0, 0), (1, 0), (1, 1), (0, 1)];
                        if !positive {
                            quad.reverse();
                        }
                        let ids = quad.map(|(db, dc)| {
                            let mut q = [i, j, k];
                            q[axis] += usize::from(positive);
                            q[b] += db;
                            q[cc] += dc;
                            vertex(q, &mut p)
                        });
                        t.push([ids[0], ids[1], ids[2]]);
                        t.push([ids[0], ids[2], ids[3]]);
                    }
                }
            }
        }
    }
    build(p, t)
}

/// An axis-aligned box of the given `size`, centred at the origin: 8
/// vertices, 12 triangles, genus 0.
#[must_use]
pub fn cuboid(size: DVec3) -> Mesh {
    let unit = voxels([1, 1, 1], 1.0, |_, _, _| true);
    let (p, t) = unit.into_parts();
    let p = p
        .into_iter()
        .map(|q| (q - DVec3::splat(0.5)) * size)
        .collect();
    build(p, t)
}

/// A plate of `(2k + 1) x 3 x 1` voxels of edge `size` with `k` square holes
/// through it: a closed, manifold, oriented solid of genus `k` and Euler
/// characteristic `2 - 2k`.
#[must_use]
pub fn holed_plate(holes: usize, size: f64) -> Mesh {
    voxels([2 * holes + 1, 3, 1], size, |i, j, _| {
        !(j == 1 && i % 2 == 1)
    })
}

/// Two unit cubes 1 apart along x: two closed components, Euler
/// characteristic 4, genus 0.
#[must_use]
pub fn two_cubes() -> Mesh {
    let mut a = cuboid(DVec3::ONE);
    let b = cuboid(DVec3::ONE)
        .transformed(&glam::DAffine3::from_translation(DVec3::new(2.0, 0.0, 0.0)))
        .expect("finite translation");
    a.append(&b).expect("small mesh");
    a
}

/// Two triangles that share one vertex and nothing else: the shared vertex is
/// non-manifold.
#[must_use]
pub fn bowtie() -> Mesh {
    build(
        vec![
            DVec3::ZERO,
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(1.0, -1.0, 0.0),
            DVec3::new(-1.0, 1.0, 0.0),
            DVec3::new(-1.0, -1.0, 0.0),
        ],
        vec![[0, 2, 1], [0, 3, 4]],
    )
}

/// Three triangles sharing the edge from the origin to `(0, 0, 1)`: that edge
/// is non-manifold.
#[must_use]
pub fn fin() -> Mesh {
    build(
        vec![
            DVec3::ZERO,
            DVec3::Z,
            DVec3::X,
            DVec3::Y,
            DVec3::new(-1.0, -1.0, 0.0),
        ],
        vec![[0, 2, 1], [0, 1, 3], [0, 4, 1]],
    )
}

/// Names of the built-in meshes that [`named`] knows.
pub const NAMES: &[&str] = &[
    "sphere",
    "torus",
    "genus3",
    "two-cubes",
    "open-cylinder",
    "bowtie",
    "fin",
    "cube",
];

/// A built-in mesh by name (see [`NAMES`]), for the CLI's `@name` inputs.
#[must_use]
pub fn named(name: &str) -> Option<Mesh> {
    Some(match name {
        "sphere" => uv_sphere(1.0, 64, 32),
        "torus" => torus(1.0, 0.35, 96, 48),
        "genus3" => holed_plate(3, 1.0),
        "two-cubes" => two_cubes(),
        "open-cylinder" => open_cylinder(0.5, 2.0, 48),
        "bowtie" => bowtie(),
        "fin" => fin(),
        "cube" => cuboid(DVec3::ONE),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_named_shape_exists() {
        for name in NAMES {
            assert!(named(name).is_some_and(|m| !m.is_empty()), "{name}");
        }
        assert!(named("nope").is_none());
    }

    #[test]
    fn volumes_match_closed_form() {
        // Inscribed polyhedra converge to the smooth volumes from below.
        let s = uv_sphere(1.0, 256, 128).signed_volume();
        let exact = 4.0 / 3.0 * std::f64::consts::PI;
        assert!(s < exact && s > 0.999 * exact, "{s}");
        let t = torus(2.0, 0.5, 256, 128).signed_volume();
        let exact = 2.0 * std::f64::consts::PI.powi(2) * 2.0 * 0.25;
        assert!((t - exact).abs() < 1e-3 * exact, "{t}");
        assert!((cuboid(DVec3::new(1.0, 2.0, 3.0)).signed_volume() - 6.0).abs() < 1e-12);
        let plate = holed_plate(3, 0.5).signed_volume();
        assert!((plate - (7.0 * 3.0 - 3.0) * 0.125).abs() < 1e-12);
    }
}
