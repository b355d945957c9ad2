//! The slab walker shared by [`extract_grid`](crate::extract_grid) and
//! [`extract_field`](crate::extract_field).
//!
//! The `nz - 1` slabs of cells are split into fixed chunks (the split depends
//! on the grid only, never on the thread count). Each chunk walks its slabs
//! in order, keeps two planes of sign bits (64 cells per word, so empty space
//! costs a few word operations per 64 cells), creates one vertex per crossing
//! lattice edge in scan order and looks up each mixed cell's triangles in the
//! generated table. Chunks run in parallel with rayon; the plane two chunks
//! share is enumerated identically by both, so stitching is an index remap
//! and the output is the same for any number of threads.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use tp_field::{DVec3, Mesh};

use crate::cube::{self, asymptotic_bits, FaceDecision, VertexCode};
use crate::settings::{FaceRule, Settings};
use crate::{Grid, GridValue, McError};

/// Where plane samples come from.
pub(crate) trait Source: Sync {
    type V: GridValue;
    /// Samples plane `z` into `buf` if the source needs a buffer.
    fn fill(&self, z: usize, buf: &mut Vec<Self::V>);
    /// Plane `z` (`nx * ny` values): `buf` as filled by `fill`, or the
    /// source's own storage.
    fn plane<'s>(&'s self, z: usize, buf: &'s [Self::V]) -> &'s [Self::V];
    /// Edge parameter of the crossing between `p0` (value `a`, relative to
    /// the level) and `p1` (value `b`), in `(0, 1)`.
    fn crossing(&self, p0: DVec3, p1: DVec3, a: f64, b: f64) -> f64;
}

/// Output of one chunk of slabs.
struct ChunkOut {
    positions: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    /// Vertices of the chunk's first plane: `0..first_len`.
    first_len: u32,
    /// Vertices of the chunk's last plane: `last_start..last_start + last_len`.
    last_start: u32,
    last_len: u32,
}

/// Per-plane working state: sign bits and the vertex index of every
/// crossing x- and y-edge.
struct Plane {
    signs: Vec<u64>,
    xidx: Vec<u32>,
    yidx: Vec<u32>,
}

impl Plane {
    fn new(words: usize, ny: usize, n: usize) -> Self {
        Plane {
            signs: vec![0; words * ny],
            xidx: vec![0; n],
            yidx: vec![0; n],
        }
    }
}

/// Chunk length in slabs: depends on the grid only.
fn chunk_slabs(cells_z: usize) -> usize {
    cells_z.div_ceil(24).max(2)
}

pub(crate) fn run<S: Source>(
    source: &S,
    grid: &Grid,
    settings: &Settings,
) -> Result<Mesh, McError> {
    let cells_z = grid.dims[2] - 1;
    let per = chunk_slabs(cells_z);
    let chunks: Vec<(usize, usize)> = (0..cells_z)
        .step_by(per)
        .map(|z0| (z0, (z0 + per).min(cells_z)))
        .collect();
    let done = AtomicUsize::new(0);
    let ctx = Ctx {
        source,
        grid,
        settings,
        done: &done,
        total: cells_z,
    };
    let outs: Vec<Result<ChunkOut, McError>> = chunks
        .par_iter()
        .map(|&(z0, z1)| ctx.chunk(z0, z1))
        .collect();
    // The first error in grid order wins (deterministic).
    let mut parts = Vec::with_capacity(outs.len());
    for o in outs {
        parts.push(o?);
    }
    merge(parts)
}

fn merge(parts: Vec<ChunkOut>) -> Result<Mesh, McError> {
    // Global layout: chunk 0 keeps all its vertices; every later chunk drops
    // its first plane (the previous chunk's last plane) and maps it there.
    let mut layout = Vec::with_capacity(parts.len());
    let (mut nv, mut nt, mut prev_last) = (0usize, 0usize, 0u32);
    for (i, p) in parts.iter().enumerate() {
        let skip = if i == 0 { 0 } else { p.first_len };
        let base = nv as u32;
        layout.push((base, skip, prev_last, nt));
        // Global start of this chunk's last plane (never its first plane: a
        // chunk has at least one slab).
        prev_last = base + p.last_start - skip;
        nv += p.positions.len() - skip as usize;
        nt += p.triangles.len();
    }
    let mut positions = vec![DVec3::ZERO; nv];
    let mut triangles = vec![[0u32; 3]; nt];
    let mut jobs = Vec::with_capacity(parts.len());
    let (mut prest, mut trest) = (&mut positions[..], &mut triangles[..]);
    for (p, &(base, skip, prev, _)) in parts.iter().zip(&layout) {
        let (pd, pr) = prest.split_at_mut(p.positions.len() - skip as usize);
        let (td, tr) = trest.split_at_mut(p.triangles.len());
        prest = pr;
        trest = tr;
        jobs.push((p, pd, td, base, skip, prev));
    }
    jobs.into_par_iter()
        .for_each(|(p, pd, td, base, skip, prev)| {
            pd.copy_from_slice(&p.positions[skip as usize..]);
            let map = |v: u32| {
                if v < skip {
                    prev + v
                } else {
                    base + (v - skip)
                }
            };
            for (d, t) in td.iter_mut().zip(&p.triangles) {
                *d = [map(t[0]), map(t[1]), map(t[2])];
            }
        });
    drop(parts);
    Ok(Mesh::new(positions, triangles)?)
}

struct Ctx<'c, S> {
    source: &'c S,
    grid: &'c Grid,
    settings: &'c Settings,
    done: &'c AtomicUsize,
    total: usize,
}

#[inline]
fn bit(row: &[u64], x: usize) -> u8 {
    ((row[x >> 6] >> (x & 63)) & 1) as u8
}

#[inline]
fn pair(row: &[u64], x: usize) -> u8 {
    bit(row, x) | (bit(row, x + 1) << 1)
}

/// Sign bits of up to 64 samples (bit `i` set iff `c[i] < thr`) and whether
/// any is non-finite. Written so that the compiler vectorizes it: the
/// comparisons go to bytes, and each 8 bytes of 0/1 are packed into 8 bits
/// with one multiplication.
#[inline(always)]
fn mask64<T: GridValue>(c: &[T], thr: T) -> (u64, bool) {
    let mut bytes = [0u8; 64];
    let mut bad = 0u8;
    for (b, &v) in bytes.iter_mut().zip(c) {
        *b = u8::from(v < thr);
        bad |= u8::from(!v.finite());
    }
    let mut out = 0u64;
    for (j, w) in bytes.chunks_exact(8).enumerate() {
        let w = u64::from_le_bytes([w[0], w[1], w[2], w[3], w[4], w[5], w[6], w[7]]);
        out |= (w.wrapping_mul(0x0102_0408_1020_4080) >> 56) << (8 * j);
    }
    (out, bad != 0)
}

/// Sign bits of one plane; returns the first non-finite sample's in-plane
/// index, if any.
fn sign_plane<T: GridValue>(
    vals: &[T],
    nx: usize,
    words: usize,
    thr: T,
    out: &mut [u64],
) -> Option<usize> {
    let mut bad = false;
    for (row, bits) in vals.chunks_exact(nx).zip(out.chunks_exact_mut(words)) {
        for (chunk, w) in row.chunks(64).zip(bits.iter_mut()) {
            let (b, nonfinite) = mask64(chunk, thr);
            *w = b;
            bad |= nonfinite;
        }
    }
    if bad {
        vals.iter().position(|v| !v.finite())
    } else {
        None
    }
}

impl<S: Source> Ctx<'_, S> {
    fn chunk(&self, z0: usize, z1: usize) -> Result<ChunkOut, McError> {
        let [nx, ny, _] = self.grid.dims;
        let words = nx.div_ceil(64);
        let n = nx * ny;
        let level = self.settings.level;
        let thr = S::V::threshold(level);
        let table = cube::table();
        let fixed_bits: Option<u8> = match self.settings.face_rule {
            FaceRule::Fixed(FaceDecision::JoinPositive) => Some(0),
            FaceRule::Fixed(FaceDecision::JoinNegative) => Some(0x3f),
            FaceRule::Asymptotic => None,
        };

        let mut out = ChunkOut {
            positions: Vec::new(),
            triangles: Vec::new(),
            first_len: 0,
            last_start: 0,
            last_len: 0,
        };
        let mut buf0 = Vec::new();
        let mut buf1 = Vec::new();
        let mut p0 = Plane::new(words, ny, n);
        let mut p1 = Plane::new(words, ny, n);
        let mut zidx = vec![0u32; n];

        // Plane z0.
        self.source.fill(z0, &mut buf0);
        self.plane_pass(
            self.source.plane(z0, &buf0),
            z0,
            thr,
            &mut p0,
            &mut out.positions,
        )?;
        out.first_len = out.positions.len() as u32;

        for z in z0..z1 {
            if self.settings.exec.is_cancelled() {
                return Err(McError::Cancelled);
            }
            self.source.fill(z + 1, &mut buf1);
            let v0: &[S::V] = self.source.plane(z, &buf0);
            let v1: &[S::V] = self.source.plane(z + 1, &buf1);
            let start = out.positions.len() as u32;
            self.plane_pass(v1, z + 1, thr, &mut p1, &mut out.positions)?;
            if z + 1 == z1 {
                out.last_start = start;
                out.last_len = out.positions.len() as u32 - start;
            }
            // z-edges of slab z.
            for y in 0..ny {
                let r0 = &p0.signs[y * words..(y + 1) * words];
                let r1 = &p1.signs[y * words..(y + 1) * words];
                for w in 0..words {
                    let mut c = r0[w] ^ r1[w];
                    while c != 0 {
                        let x = w * 64 + c.trailing_zeros() as usize;
                        c &= c - 1;
                        let i = y * nx + x;
                        let (a, b) = (v0[i].to_f64() - level, v1[i].to_f64() - level);
                        zidx[i] = self.push_crossing([x, y, z], 2, a, b, &mut out.positions);
                    }
                }
            }
            // Cells of slab z.
            for y in 0..ny - 1 {
                let ra = &p0.signs[y * words..(y + 1) * words];
                let rb = &p0.signs[(y + 1) * words..(y + 2) * words];
                let rc = &p1.signs[y * words..(y + 1) * words];
                let rd = &p1.signs[(y + 1) * words..(y + 2) * words];
                for w in 0..words {
                    let any = |i: usize| ra[i] | rb[i] | rc[i] | rd[i];
                    let all = |i: usize| ra[i] & rb[i] & rc[i] & rd[i];
                    let (o, a) = (any(w), all(w));
                    let (on, an) = if w + 1 < words {
                        (any(w + 1), all(w + 1))
                    } else {
                        (0, 0)
                    };
                    let o1 = (o >> 1) | (on << 63);
                    let a1 = (a >> 1) | (an << 63);
                    let mut mixed = (o | o1) & !(a & a1);
                    // Only cells x < nx - 1.
                    let lim = nx - 1 - w * 64;
                    if lim < 64 {
                        mixed &= (1u64 << lim) - 1;
                    }
                    while mixed != 0 {
                        let x = w * 64 + mixed.trailing_zeros() as usize;
                        mixed &= mixed - 1;
                        let case = pair(ra, x)
                            | (pair(rb, x) << 2)
                            | (pair(rc, x) << 4)
                            | (pair(rd, x) << 6);
                        let amb = table.ambiguous[case as usize];
                        let jn = if amb == 0 {
                            0
                        } else {
                            match fixed_bits {
                                Some(b) => b,
                                None => asymptotic_bits(amb, |c| {
                                    let (dx, dy, dz) =
                                        ((c & 1) as usize, (c >> 1 & 1) as usize, c >> 2 & 1);
                                    let v = if dz == 0 { v0 } else { v1 };
                                    v[(y + dy) * nx + x + dx].to_f64() - level
                                }),
                            }
                        };
                        let entry = cube::entry_index(case, jn, amb);
                        let edge_vertex = |e: u8| -> u32 {
                            let k = (e & 3) as usize;
                            let (d0, d1) = (k & 1, k >> 1);
                            match e >> 2 {
                                0 => {
                                    let p = if d1 == 0 { &p0 } else { &p1 };
                                    p.xidx[(y + d0) * nx + x]
                                }
                                1 => {
                                    let p = if d1 == 0 { &p0 } else { &p1 };
                                    p.yidx[y * nx + x + d0]
                                }
                                _ => zidx[(y + d1) * nx + x + d0],
                            }
                        };
                        let center_mask = table.centers[entry];
                        if center_mask == 0 {
                            for t in table.triangles(entry) {
                                out.triangles.push([
                                    edge_vertex(t[0]),
                                    edge_vertex(t[1]),
                                    edge_vertex(t[2]),
                                ]);
                            }
                        } else {
                            let polys = &table.polygons[entry];
                            let mut centers = [u32::MAX; 4];
                            for (k, poly) in polys.iter().enumerate() {
                                if center_mask >> k & 1 == 0 {
                                    continue;
                                }
                                let sum: DVec3 = poly
                                    .iter()
                                    .map(|&e| out.positions[edge_vertex(e) as usize])
                                    .sum();
                                centers[k] = out.positions.len() as u32;
                                out.positions.push(sum / poly.len() as f64);
                            }
                            for t in table.triangles(entry) {
                                let map = |c: u8| match VertexCode::from_code(c) {
                                    VertexCode::Edge(e) => edge_vertex(e),
                                    VertexCode::Center(k) => centers[k as usize],
                                };
                                out.triangles.push([map(t[0]), map(t[1]), map(t[2])]);
                            }
                        }
                    }
                }
            }
            std::mem::swap(&mut p0, &mut p1);
            std::mem::swap(&mut buf0, &mut buf1);
            let d = self.done.fetch_add(1, Ordering::Relaxed) + 1;
            self.settings.exec.progress(d as f32 / self.total as f32);
        }
        Ok(out)
    }

    /// Adds the vertex of the crossing lattice edge from sample `(x, y, z)`
    /// to its neighbour along `axis` (values `a` and `b` relative to the
    /// level) and returns its index.
    #[inline(always)]
    fn push_crossing(
        &self,
        [x, y, z]: [usize; 3],
        axis: usize,
        a: f64,
        b: f64,
        positions: &mut Vec<DVec3>,
    ) -> u32 {
        let mut up = [x, y, z];
        up[axis] += 1;
        let q0 = self.grid.point(x, y, z);
        let q1 = self.grid.point(up[0], up[1], up[2]);
        let t = self.source.crossing(q0, q1, a, b);
        positions.push(q0.lerp(q1, t));
        (positions.len() - 1) as u32
    }

    /// Sign bits and x/y-edge vertices of plane `z`.
    fn plane_pass(
        &self,
        vals: &[S::V],
        z: usize,
        thr: S::V,
        plane: &mut Plane,
        positions: &mut Vec<DVec3>,
    ) -> Result<(), McError> {
        let [nx, ny, _] = self.grid.dims;
        let words = nx.div_ceil(64);
        let level = self.settings.level;
        if let Some(i) = sign_plane(vals, nx, words, thr, &mut plane.signs) {
            let (x, y) = (i % nx, i / nx);
            return Err(McError::NonFinite {
                x,
                y,
                z,
                index: self.grid.index(x, y, z),
                value: vals[i].to_f64(),
            });
        }
        for y in 0..ny {
            let r = &plane.signs[y * words..(y + 1) * words];
            // x-edges.
            for w in 0..words {
                let next = if w + 1 < words { r[w + 1] } else { 0 };
                let mut c = r[w] ^ ((r[w] >> 1) | (next << 63));
                let lim = nx - 1 - w * 64;
                if lim < 64 {
                    c &= (1u64 << lim) - 1;
                }
                while c != 0 {
                    let x = w * 64 + c.trailing_zeros() as usize;
                    c &= c - 1;
                    let i = y * nx + x;
                    let (a, b) = (vals[i].to_f64() - level, vals[i + 1].to_f64() - level);
                    plane.xidx[i] = self.push_crossing([x, y, z], 0, a, b, positions);
                }
            }
            // y-edges.
            if y + 1 < ny {
                let r1 = &plane.signs[(y + 1) * words..(y + 2) * words];
                for w in 0..words {
                    let mut c = r[w] ^ r1[w];
                    while c != 0 {
                        let x = w * 64 + c.trailing_zeros() as usize;
                        c &= c - 1;
                        let i = y * nx + x;
                        let (a, b) = (vals[i].to_f64() - level, vals[i + nx].to_f64() - level);
                        plane.yidx[i] = self.push_crossing([x, y, z], 1, a, b, positions);
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunking_is_fixed() {
        assert_eq!(chunk_slabs(1), 2);
        assert_eq!(chunk_slabs(511), 22);
    }
}
