//! Certified remeshing: triangles of a target edge length, well shaped,
//! by the usual loop (split long edges, collapse short ones, flip towards
//! valence 6, move vertices to the centroid of their neighbours in their
//! tangent plane), every edit checked as a collapse is (ADR 0014), so the
//! input's genus and components and the two-sided bound hold throughout.
//! Corners and crease ends stay where they are; vertices inside a crease
//! only slide along it into a neighbour. Sharp triangles left after the
//! rounds are mended one by one (`slivers.rs`).

use tp_field::tp_mesh::{Quality, TopologyReport};
use tp_field::{DVec3, Mesh, MeshSdf};
use tp_octree::{Certificate, Options};

use super::collapse::{Decimator, Stop};
use super::edits::key;
use super::{begin, cancelled, finish, Begun, SimplifyError};

/// What `remesh` aims at.
#[derive(Clone, Debug, PartialEq)]
pub struct RemeshOptions {
    /// The target edge length (default: the input's mean edge length).
    pub edge_length: Option<f64>,
    /// Edges whose triangles' normals differ by more than this (degrees)
    /// are creases: their vertices are kept.
    pub feature_angle: f64,
    /// Rounds of split, collapse, flip and move.
    pub iterations: usize,
    /// After the rounds, triangles with a corner sharper than this
    /// (degrees) are mended where an edit passes the checks (0: none).
    pub min_angle: f64,
    /// Edge lengths follow the curvature: short where the surface bends
    /// (chords about a quarter of the tolerance off it), up to four times
    /// `edge_length` where it is flat (ADR 0014).
    pub adaptive: bool,
}

impl Default for RemeshOptions {
    fn default() -> Self {
        RemeshOptions {
            edge_length: None,
            feature_angle: 45.0,
            iterations: 5,
            min_angle: 30.0,
            adaptive: false,
        }
    }
}

/// A certified remeshing.
#[derive(Clone, Debug)]
pub struct Remeshed {
    /// The new mesh.
    pub mesh: Mesh,
    /// As [`super::Simplified::certificate`].
    pub certificate: Certificate,
    /// The input's topology.
    pub input: TopologyReport,
    /// Whether the input was first made watertight through the octree.
    pub repaired: bool,
    /// The output's triangle shapes.
    pub quality: Quality,
    /// The edge length aimed at.
    pub edge_length: f64,
}

/// Remeshes `mesh` (`label` names it in warnings) to triangles of about
/// `options.edge_length`, within the tolerance `config.eps` of its
/// surface, keeping its genus and components.
///
/// # Errors
/// As [`super::simplify`]; a target edge length that is not positive.
pub fn remesh(
    mesh: &Mesh,
    label: &str,
    options: &RemeshOptions,
    config: &Options,
) -> Result<Remeshed, SimplifyError> {
    let start = match begin(mesh, label, config)? {
        Begun::Ready(start) => start,
        Begun::Uncertified(out, input) => {
            return Ok(Remeshed {
                quality: out.mesh.quality(),
                edge_length: options.edge_length.unwrap_or(0.0),
                mesh: out.mesh,
                certificate: out.certificate,
                input,
                repaired: true,
            })
        }
    };
    let length = match options.edge_length {
        Some(l) => l,
        None => mean_edge(&start.mesh),
    };
    if !(length > 0.0 && length.is_finite()) {
        return Err(SimplifyError::BadTarget(format!(
            "the edge length must be a positive number (got {length})"
        )));
    }
    let delta = start.eps - start.spent;
    let reference = MeshSdf::new(&start.mesh).map_err(|_| SimplifyError::Empty)?;
    let mut d = Decimator::new(&start.mesh, &reference);
    let (edges, degree) = creases(&start.mesh, options.feature_angle);
    // Crease ends and corners stay; vertices inside a crease slide along it.
    d.locked = degree.iter().map(|&k| k != 0 && k != 2).collect();
    d.on_crease = degree.iter().map(|&k| k == 2).collect();
    d.creases = edges.into_iter().collect();
    d.size = if options.adaptive {
        sizes(&start.mesh, length, delta, options.feature_angle)
    } else {
        vec![length; start.mesh.vertex_count()]
    };
    let rounds = options.iterations.max(1);
    let share = |k: usize| 0.9 * k as f32 / rounds as f32;
    for k in 0..rounds {
        let exec = start.phase.span(share(k), share(k + 1));
        d.remesh_round(delta, &exec)
            .map_err(|Stop::Cancelled| cancelled())?;
    }
    if options.min_angle > 0.0 {
        d.mend_slivers(options.min_angle, delta, &start.phase.span(0.9, 1.0))
            .map_err(|Stop::Cancelled| cancelled())?;
    }
    let (out, certificate) = finish(&mut d, &start)?;
    Ok(Remeshed {
        quality: out.quality(),
        mesh: out,
        certificate,
        input: start.input,
        repaired: !start.clean,
        edge_length: length,
    })
}

fn mean_edge(m: &Mesh) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for t in m.triangle_positions() {
        for i in 0..3 {
            sum += t[i].distance(t[(i + 1) % 3]);
            n += 1;
        }
    }
    if n == 0 {
        0.0
    } else {
        sum / n as f64
    }
}

/// Per vertex of `m`, the edge length whose chords stray about
/// `tolerance / 4` from a surface bent as `m` is there: `sqrt(8 h /
/// kappa)` for the chord error `kappa L^2 / 8` of an arc, where `kappa` is
/// the largest turn of the normal per distance between the centroids of
/// two triangles across one of its edges (creases, which the remeshing
/// keeps, left out); between `length / 4` and `4 length`, and graded so
/// that neighbours' sizes differ by at most half their distance.
fn sizes(m: &Mesh, length: f64, tolerance: f64, feature_angle: f64) -> Vec<f64> {
    let cos = feature_angle.to_radians().cos();
    let tris: Vec<[DVec3; 3]> = m.triangle_positions().collect();
    let normals = unit_normals(m);
    let centroid = |t: usize| (tris[t][0] + tris[t][1] + tris[t][2]) / 3.0;
    let edges = edge_sides(m);
    let mut kappa = vec![0.0f64; m.vertex_count()];
    for pair in edges.windows(2) {
        let ((e, a), (f, b)) = (pair[0], pair[1]);
        let cos_turn = normals[a as usize].dot(normals[b as usize]);
        if e != f || cos_turn < cos {
            continue;
        }
        let apart = centroid(a as usize).distance(centroid(b as usize));
        if apart > 0.0 {
            let k = cos_turn.clamp(-1.0, 1.0).acos() / apart;
            for v in e {
                kappa[v as usize] = kappa[v as usize].max(k);
            }
        }
    }
    let h = tolerance / 4.0;
    let mut size: Vec<f64> = kappa
        .iter()
        .map(|&k| {
            let l = if k > 0.0 {
                (8.0 * h / k).sqrt()
            } else {
                f64::INFINITY
            };
            l.clamp(length / 4.0, 4.0 * length)
        })
        .collect();
    let p = m.positions();
    for _ in 0..4 {
        for &([a, b], _) in &edges {
            let (ai, bi) = (a as usize, b as usize);
            let gap = 0.5 * p[ai].distance(p[bi]);
            size[ai] = size[ai].min(size[bi] + gap);
            size[bi] = size[bi].min(size[ai] + gap);
        }
    }
    size
}

/// Every triangle side of `m` as `(edge, triangle)`, sorted: an edge's
/// sides come together.
fn edge_sides(m: &Mesh) -> Vec<([u32; 2], u32)> {
    let mut edges = Vec::with_capacity(3 * m.triangle_count());
    for (t, tri) in m.triangles().iter().enumerate() {
        for i in 0..3 {
            edges.push((key(tri[i], tri[(i + 1) % 3]), t as u32));
        }
    }
    edges.sort_unstable();
    edges
}

/// Each triangle's unit normal (zero for a degenerate one).
fn unit_normals(m: &Mesh) -> Vec<DVec3> {
    m.triangle_positions()
        .map(|t| (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero())
        .collect()
}

/// The crease edges of `m` (their two triangles' normals differ by more
/// than `angle` degrees), and each vertex's number of them.
fn creases(m: &Mesh, angle: f64) -> (Vec<[u32; 2]>, Vec<u32>) {
    let cos = angle.to_radians().cos();
    let normals = unit_normals(m);
    let edges = edge_sides(m);
    let mut degree = vec![0; m.vertex_count()];
    let mut out = Vec::new();
    for pair in edges.windows(2) {
        if pair[0].0 == pair[1].0
            && normals[pair[0].1 as usize].dot(normals[pair[1].1 as usize]) < cos
        {
            out.push(pair[0].0);
            for v in pair[0].0 {
                degree[v as usize] += 1;
            }
        }
    }
    (out, degree)
}

impl Decimator<'_> {
    /// The live edges as `(u, v)` with `u < v`, sorted.
    fn edges(&self) -> Vec<(u32, u32)> {
        let mut e: Vec<(u32, u32)> = Vec::new();
        for (t, tri) in self.tris.iter().enumerate() {
            if self.alive[t] {
                for i in 0..3 {
                    let (a, b) = (tri[i], tri[(i + 1) % 3]);
                    e.push((a.min(b), a.max(b)));
                }
            }
        }
        e.sort_unstable();
        e.dedup();
        e
    }

    fn length(&self, (u, v): (u32, u32)) -> f64 {
        self.pos[u as usize].distance(self.pos[v as usize])
    }

    fn has_edge(&self, u: u32, v: u32) -> bool {
        !self.star[u as usize].is_empty()
            && self.star[u as usize]
                .iter()
                .any(|&t| self.tris[t as usize].contains(&v))
    }

    /// One round of splits, collapses, flips and moves, in a fixed order.
    fn remesh_round(&mut self, delta: f64, exec: &tp_field::exec::Exec) -> Result<(), Stop> {
        let delta = super::envelope::trusted(delta, self.scale);
        let check = |k: usize| -> Result<(), Stop> {
            if k % 256 == 0 && exec.is_cancelled() {
                return Err(Stop::Cancelled);
            }
            Ok(())
        };
        // Long edges split, longest first.
        let mut long: Vec<(u32, u32)> = self
            .edges()
            .into_iter()
            .filter(|&(u, v)| self.length((u, v)) > 4.0 / 3.0 * self.target_length(u, v))
            .collect();
        long.sort_by(|&a, &b| self.length(b).total_cmp(&self.length(a)).then(a.cmp(&b)));
        for (k, (u, v)) in long.into_iter().enumerate() {
            check(k)?;
            if self.has_edge(u, v) {
                self.split(u, v, delta);
            }
        }
        exec.progress(0.25);
        // Short edges collapsed, shortest first.
        let mut short: Vec<(u32, u32)> = self
            .edges()
            .into_iter()
            .filter(|&(u, v)| self.length((u, v)) < 0.8 * self.target_length(u, v))
            .collect();
        short.sort_by(|&a, &b| self.length(a).total_cmp(&self.length(b)).then(a.cmp(&b)));
        for (k, (u, v)) in short.into_iter().enumerate() {
            check(k)?;
            if self.has_edge(u, v)
                && self.length((u, v)) < 0.8 * self.target_length(u, v)
                && !self.try_collapse(u, v, delta)
            {
                self.try_collapse(v, u, delta);
            }
        }
        exec.progress(0.5);
        // Flips towards valence 6.
        for (k, (u, v)) in self.edges().into_iter().enumerate() {
            check(k)?;
            if !self.has_edge(u, v) {
                continue;
            }
            let Some((t1, t2)) = self.edge_pair(u, v) else {
                continue;
            };
            let (a, b) = (self.far(t1, u, v), self.far(t2, u, v));
            let val = |w: u32| self.neighbours(w).len() as i64;
            let dev = |x: i64| (x - 6).abs();
            let (vu, vv, va, vb) = (val(u), val(v), val(a), val(b));
            let before = dev(vu) + dev(vv) + dev(va) + dev(vb);
            let after = dev(vu - 1) + dev(vv - 1) + dev(va + 1) + dev(vb + 1);
            if after < before {
                self.flip(u, v, delta);
            }
        }
        exec.progress(0.75);
        // Moves to the neighbours' centroid in the tangent plane.
        for v in 0..self.pos.len() as u32 {
            check(v as usize)?;
            if self.locked[v as usize]
                || self.on_crease[v as usize]
                || self.star[v as usize].is_empty()
            {
                continue;
            }
            self.relocate(v, self.tangential_centroid(v), delta);
        }
        Ok(())
    }

    /// The area-weighted unit normal of `v`'s triangles (zero if they
    /// cancel out).
    pub(super) fn star_normal(&self, v: u32) -> DVec3 {
        self.star[v as usize]
            .iter()
            .map(|&t| super::collapse::normal(&self.corners(t)))
            .sum::<DVec3>()
            .normalize_or_zero()
    }

    /// The centroid of `v`'s neighbours moved into `v`'s tangent plane
    /// (through `v`, normal to [`Decimator::star_normal`]).
    pub(super) fn tangential_centroid(&self, v: u32) -> DVec3 {
        let ring = self.neighbours(v);
        let c = ring.iter().map(|&w| self.pos[w as usize]).sum::<DVec3>() / ring.len() as f64;
        let n = self.star_normal(v);
        let p = self.pos[v as usize];
        c + n * n.dot(p - c)
    }
}
