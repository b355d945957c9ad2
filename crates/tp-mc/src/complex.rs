//! Polygonization of any cell complex (a uniform grid, a caller's adaptive
//! complex) through one small trait.

use rayon::prelude::*;
use tp_field::{DVec3, Mesh};

use crate::cube::{self, asymptotic_bits, clamp_t, FaceDecision, EDGE_FACES};
use crate::settings::{FaceRule, Settings};
use crate::triangulate::triangulate_loop;
use crate::McError;
use crate::{Grid, GridValue};

/// A key naming one crossing vertex of a complex: equal keys mean the same
/// vertex, so cells that share an edge (or an edge point) must use the same
/// key for it. A lattice edge key (for example `3 * lower corner + axis`) is
/// the usual choice.
pub type VertexKey = u64;

/// One cell as the polygonizer sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cell {
    /// The case: bit `c` set iff corner `c` is negative (see [`crate::cube`]
    /// for the numbering).
    pub case: u8,
    /// The vertex key of each edge's crossing; read only for the edges
    /// whose ends differ in sign.
    pub edge_keys: [VertexKey; 12],
    /// The decision on each face; read only for ambiguous faces, and both
    /// cells sharing a face must agree.
    pub decisions: [FaceDecision; 6],
}

impl Default for Cell {
    fn default() -> Self {
        Cell {
            case: 0,
            edge_keys: [0; 12],
            decisions: [FaceDecision::JoinPositive; 6],
        }
    }
}

/// A cell complex whose cells are polygonized by Marching Cubes:
/// [`GridCells`] implements it for a sampled grid; an adaptive complex
/// implements it with [`CellComplex::face_polyline`].
///
/// Object safe. Implementations must be deterministic: the same index must
/// always give the same cell and the same key the same position.
pub trait CellComplex: Sync {
    /// Number of cells; cells are `0..cell_count()`.
    fn cell_count(&self) -> usize;

    /// Cell `index`, or `None` if it has no sign change (fast skip).
    fn cell(&self, index: usize) -> Option<Cell>;

    /// Position of the crossing vertex `key` (linear interpolation, or a root
    /// refined on the field).
    fn vertex_position(&self, key: VertexKey) -> DVec3;

    /// Extra vertices on a face segment: the segment of cell `index` on
    /// `face` runs from the crossing on edge `from` to the crossing on edge
    /// `to`; an adaptive complex whose face borders finer cells pushes onto
    /// `out`, in order from `from` to `to`, the keys of the finer crossings
    /// the segment must pass through so that both sides share them. The
    /// default adds none (a conforming complex).
    fn face_polyline(&self, index: usize, face: u8, from: u8, to: u8, out: &mut Vec<VertexKey>) {
        let _ = (index, face, from, to, out);
    }
}

/// One polygon of the complex before vertex numbering.
struct Poly {
    keys: Vec<VertexKey>,
    /// Fan apex for a plain table polygon, `None` for a centroid fan,
    /// `Patched` for a loop with extra vertices.
    kind: Kind,
}

#[derive(Clone, Copy)]
enum Kind {
    Apex(usize),
    Centroid,
    Patched,
}

/// Polygonizes every cell of `complex` and returns the welded, indexed
/// mesh: one vertex per distinct key (numbered in increasing key order),
/// then one centroid vertex per polygon that needs one (in cell order).
///
/// Table polygons are fanned as in [`cube::triangulate_cell`]; polygons
/// with extra face-polyline vertices are triangulated by
/// [`triangulate_loop`]. The output does not depend on the thread count
/// (`settings.exec`'s pool); its cancel token and progress sink are
/// honoured per block of cells; the level, face rule and interpolation in
/// `settings` are the complex's business and are not read here.
///
/// # Errors
/// [`McError::Cancelled`], or [`McError::Mesh`]
/// if the complex returns non-finite positions.
pub fn polygonize(complex: &dyn CellComplex, settings: &Settings) -> Result<Mesh, McError> {
    settings
        .exec
        .install(|| polygonize_in_pool(complex, settings))
}

fn polygonize_in_pool(complex: &dyn CellComplex, settings: &Settings) -> Result<Mesh, McError> {
    const BLOCK: usize = 4096;
    let n = complex.cell_count();
    let blocks = n.div_ceil(BLOCK);
    let done = std::sync::atomic::AtomicUsize::new(0);
    let parts: Vec<Result<Vec<Poly>, McError>> = (0..blocks)
        .into_par_iter()
        .map(|b| {
            if settings.exec.is_cancelled() {
                return Err(McError::Cancelled);
            }
            let mut polys = Vec::new();
            let mut extra = Vec::new();
            for index in b * BLOCK..((b + 1) * BLOCK).min(n) {
                let Some(cell) = complex.cell(index) else {
                    continue;
                };
                let cp = cube::cell_polygons(cell.case, &cell.decisions);
                for poly in cp.iter() {
                    let m = poly.len();
                    let mut keys = Vec::with_capacity(m);
                    let mut patched = false;
                    for i in 0..m {
                        let (e, f) = (poly[i], poly[(i + 1) % m]);
                        keys.push(cell.edge_keys[e as usize]);
                        let face =
                            (EDGE_FACES[e as usize] & EDGE_FACES[f as usize]).trailing_zeros();
                        extra.clear();
                        complex.face_polyline(index, face as u8, e, f, &mut extra);
                        if !extra.is_empty() {
                            patched = true;
                            keys.extend_from_slice(&extra);
                        }
                    }
                    let kind = if patched {
                        Kind::Patched
                    } else {
                        match cube::fan_apex(poly) {
                            Some(a) => Kind::Apex(a),
                            None => Kind::Centroid,
                        }
                    };
                    polys.push(Poly { keys, kind });
                }
            }
            let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            settings.exec.progress(d as f32 / blocks as f32);
            Ok(polys)
        })
        .collect();
    let mut polys = Vec::new();
    for p in parts {
        polys.extend(p?);
    }
    let mut keys: Vec<VertexKey> = polys.iter().flat_map(|p| p.keys.iter().copied()).collect();
    keys.par_sort_unstable();
    keys.dedup();
    let mut positions: Vec<DVec3> = keys
        .par_iter()
        .map(|&k| complex.vertex_position(k))
        .collect();
    let id = |k: VertexKey| keys.binary_search(&k).map_or(u32::MAX, |i| i as u32);
    let mut triangles = Vec::new();
    for p in &polys {
        let ids: Vec<u32> = p.keys.iter().map(|&k| id(k)).collect();
        let m = ids.len();
        match p.kind {
            Kind::Apex(a) => {
                for s in 1..m - 1 {
                    triangles.push([ids[a], ids[(a + s) % m], ids[(a + s + 1) % m]]);
                }
            }
            Kind::Centroid => {
                let c = positions.len() as u32;
                let sum: DVec3 = ids.iter().map(|&i| positions[i as usize]).sum();
                positions.push(sum / m as f64);
                for s in 0..m {
                    triangles.push([c, ids[s], ids[(s + 1) % m]]);
                }
            }
            Kind::Patched => {
                let pts: Vec<DVec3> = ids.iter().map(|&i| positions[i as usize]).collect();
                for t in triangulate_loop(&pts) {
                    triangles.push(t.map(|j| ids[j as usize]));
                }
            }
        }
    }
    Ok(Mesh::new(positions, triangles)?)
}

/// A sampled grid seen as a [`CellComplex`]: cell
/// `x + (nx - 1) * (y + (ny - 1) * z)`, vertex key
/// `3 * (lower sample index) + axis`, linear interpolation. [`crate::extract_grid`] is the fast path for grids; this
/// is the reference implementation of the trait and gives the same surface.
#[derive(Clone, Copy, Debug)]
pub struct GridCells<'a, T> {
    values: &'a [T],
    grid: Grid,
    level: f64,
    face_rule: FaceRule,
}

impl<'a, T: GridValue> GridCells<'a, T> {
    /// Wraps `values` laid out as documented on [`Grid`].
    ///
    /// # Errors
    /// As [`crate::extract_grid`] for size, geometry, level and non-finite
    /// samples.
    pub fn new(
        values: &'a [T],
        grid: &Grid,
        level: f64,
        face_rule: FaceRule,
    ) -> Result<Self, McError> {
        grid.check_samples(values.len(), level)?;
        if let Some(i) = values.iter().position(|v| !v.finite()) {
            let [nx, ny, _] = grid.dims;
            return Err(McError::NonFinite {
                x: i % nx,
                y: (i / nx) % ny,
                z: i / (nx * ny),
                index: i,
                value: values[i].to_f64(),
            });
        }
        Ok(GridCells {
            values,
            grid: *grid,
            level,
            face_rule,
        })
    }

    fn value(&self, i: usize) -> f64 {
        self.values[i].to_f64() - self.level
    }
}

impl<T: GridValue> CellComplex for GridCells<'_, T> {
    fn cell_count(&self) -> usize {
        let [nx, ny, nz] = self.grid.dims;
        (nx - 1) * (ny - 1) * (nz - 1)
    }

    fn cell(&self, index: usize) -> Option<Cell> {
        let [nx, ny, _] = self.grid.dims;
        let (x, y, z) = (
            index % (nx - 1),
            (index / (nx - 1)) % (ny - 1),
            index / ((nx - 1) * (ny - 1)),
        );
        let corner = |c: u8| {
            self.grid.index(
                x + (c & 1) as usize,
                y + (c >> 1 & 1) as usize,
                z + (c >> 2 & 1) as usize,
            )
        };
        let mut case = 0u8;
        for c in 0..8u8 {
            case |= u8::from(self.value(corner(c)) < 0.0) << c;
        }
        if case == 0 || case == 255 {
            return None;
        }
        let amb = cube::ambiguous_faces(case);
        let bits = match self.face_rule {
            FaceRule::Fixed(FaceDecision::JoinPositive) => 0,
            FaceRule::Fixed(FaceDecision::JoinNegative) => amb,
            FaceRule::Asymptotic => asymptotic_bits(amb, |c| self.value(corner(c))),
        };
        let decisions = std::array::from_fn(|f| {
            if bits >> f & 1 == 1 {
                FaceDecision::JoinNegative
            } else {
                FaceDecision::JoinPositive
            }
        });
        let edge_keys = std::array::from_fn(|e| {
            let lo = cube::EDGES[e][0];
            3 * corner(lo) as u64 + (e / 4) as u64
        });
        Some(Cell {
            case,
            edge_keys,
            decisions,
        })
    }

    fn vertex_position(&self, key: VertexKey) -> DVec3 {
        let [nx, ny, _] = self.grid.dims;
        let axis = (key % 3) as usize;
        let i = (key / 3) as usize;
        let (x, y, z) = (i % nx, (i / nx) % ny, i / (nx * ny));
        let step = [1, nx, nx * ny][axis];
        let mut d = [0usize; 3];
        d[axis] = 1;
        let p0 = self.grid.point(x, y, z);
        let p1 = self.grid.point(x + d[0], y + d[1], z + d[2]);
        let (a, b) = (self.value(i), self.value(i + step));
        p0.lerp(p1, clamp_t(a / (a - b)))
    }
}
