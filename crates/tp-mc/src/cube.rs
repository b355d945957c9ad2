//! The unit cube's numbering and the Marching Cubes case tables, generated
//! from first principles.
//!
//! # Numbering
//! - **Corner** `c` in `0..8` sits at `(c & 1, (c >> 1) & 1, (c >> 2) & 1)`
//!   ([`CORNERS`]).
//! - **Edge** `e = 4 * axis + k` in `0..12` runs along `axis` (0 = x, 1 = y,
//!   2 = z) from its lower to its upper corner; `k = b0 + 2 * b1` holds the
//!   coordinates of the two other axes in increasing axis order
//!   ([`EDGES`]).
//! - **Face** `f = 2 * axis + side` in `0..6` is the face where the `axis`
//!   coordinate equals `side` ([`FACES`] lists its corners counter-clockwise
//!   seen from outside the cube).
//! - A **case** is a `u8` whose bit `c` is set when corner `c` is
//!   **negative** (inside, `value < level`). A value equal to the level is
//!   positive, everywhere and consistently.
//!
//! # How the tables are generated
//! For every case and every choice of face decisions:
//! 1. On each face, walk its four corners counter-clockwise (seen from
//!    outside). A sign change between two consecutive corners is a crossing
//!    on the edge between them; a face has 0, 2 or 4 crossings.
//! 2. Each crossing where the walk goes from positive to negative *starts* a
//!    face segment; the segment ends at the next crossing along the walk if
//!    the face separates its negative corners ([`FaceDecision::JoinPositive`])
//!    or at the previous one if it joins them
//!    ([`FaceDecision::JoinNegative`]). With two crossings both give the same
//!    segment; only faces with four crossings (the alternating, *ambiguous*
//!    pattern) depend on the decision. Oriented this way, every segment has
//!    the positive part of the face on its left seen from outside.
//! 3. Every crossing edge lies on two faces and is the start of exactly one
//!    segment and the end of exactly one other, so following segments from
//!    edge to edge gives disjoint cycles: the **polygons**. A polygon lists
//!    its edges in the order that makes its normal (right-hand rule) point
//!    from the negative side to the positive side, i.e. **outward**.
//! 4. Each polygon is triangulated by a fan from the first vertex whose
//!    diagonals never join two vertices on a common cube face (so no
//!    triangle edge other than a face segment can be shared with a
//!    neighbouring cell). When no such apex exists the polygon is fanned
//!    around an extra vertex at its centroid ([`VertexCode::Center`]).
//!
//! # The face rule and the cell interior
//! The default rule, used wherever the caller gives no decision, is
//! **[`FaceDecision::JoinPositive`]: on an ambiguous face the positive
//! corners are joined and the negative corners separated**. It depends only
//! on the four corner signs of the face, so both cells that share a face
//! always make the same decision, and their segments on the face coincide
//! (with opposite orientation): the output is watertight. With the default
//! rule, negative corners are connected only along grid edges
//! (6-connectivity) and positive corners also across face diagonals
//! (18-connectivity).
//!
//! A caller may decide ambiguous faces itself (the asymptotic decider
//! [`asymptotic_decider`], or an octree's certified answer); it must then give
//! the same answer to both cells that share the face.
//!
//! Inside a cell, every polygon is a disk spanning its cycle: the tables
//! never create a tunnel through the cell interior. For the body-diagonal
//! configuration (two opposite corners of one sign, the other six of the
//! other sign, no ambiguous face) this separates the two lone corners and
//! gives the cell centre the majority sign, the choice the certified
//! octree's cell criterion assumes (see `docs/design.md`, criterion C).

use std::sync::OnceLock;

/// Corner offsets: corner `c` sits at `(c & 1, (c >> 1) & 1, (c >> 2) & 1)`.
pub const CORNERS: [[u8; 3]; 8] = {
    let mut out = [[0u8; 3]; 8];
    let mut c = 0;
    while c < 8 {
        out[c] = [(c & 1) as u8, ((c >> 1) & 1) as u8, ((c >> 2) & 1) as u8];
        c += 1;
    }
    out
};

/// The two axes other than `axis`, in increasing order.
const fn others(axis: usize) -> (usize, usize) {
    match axis {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    }
}

/// Edges as `[lower corner, upper corner]`; edge `4 * axis + k` runs along
/// `axis`, with `k = b0 + 2 * b1` the coordinates on the other two axes in
/// increasing axis order.
pub const EDGES: [[u8; 2]; 12] = {
    let mut out = [[0u8; 2]; 12];
    let mut e = 0;
    while e < 12 {
        let axis = e / 4;
        let k = e % 4;
        let (u, v) = others(axis);
        let lo = ((k & 1) << u) | (((k >> 1) & 1) << v);
        out[e] = [lo as u8, (lo | (1 << axis)) as u8];
        e += 1;
    }
    out
};

/// Corners of face `f = 2 * axis + side`, counter-clockwise seen from
/// outside the cube (the right-hand normal points out of the cube).
pub const FACES: [[u8; 4]; 6] = {
    let mut out = [[0u8; 4]; 6];
    let mut f = 0;
    while f < 6 {
        let axis = f / 2;
        let side = f % 2;
        // (axis, u, v) cyclic, so (u, v) is counter-clockwise seen from +axis.
        let (u, v) = match axis {
            0 => (1, 2),
            1 => (2, 0),
            _ => (0, 1),
        };
        let base = side << axis;
        let quad = if side == 1 {
            [(0, 0), (1, 0), (1, 1), (0, 1)]
        } else {
            [(0, 0), (0, 1), (1, 1), (1, 0)]
        };
        let mut i = 0;
        while i < 4 {
            let (a, b) = quad[i];
            out[f][i] = (base | (a << u) | (b << v)) as u8;
            i += 1;
        }
        f += 1;
    }
    out
};

/// The edge joining corners `a` and `b` (which must differ in one bit).
const fn edge_between(a: u8, b: u8) -> u8 {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    let d = hi ^ lo;
    let axis = d.trailing_zeros() as usize;
    let (u, v) = others(axis);
    let k = ((lo >> u) & 1) | (((lo >> v) & 1) << 1);
    (4 * axis as u8) + k
}

/// The edges of face `f`: `FACE_EDGES[f][i]` joins `FACES[f][i]` and
/// `FACES[f][(i + 1) % 4]`.
pub const FACE_EDGES: [[u8; 4]; 6] = {
    let mut out = [[0u8; 4]; 6];
    let mut f = 0;
    while f < 6 {
        let mut i = 0;
        while i < 4 {
            out[f][i] = edge_between(FACES[f][i], FACES[f][(i + 1) % 4]);
            i += 1;
        }
        f += 1;
    }
    out
};

/// The two faces that contain edge `e`, as a 6-bit mask.
pub const EDGE_FACES: [u8; 12] = {
    let mut out = [0u8; 12];
    let mut e = 0;
    while e < 12 {
        let axis = e / 4;
        let k = e % 4;
        let (u, v) = others(axis);
        out[e] = (1 << (2 * u + (k & 1))) | (1 << (2 * v + ((k >> 1) & 1)));
        e += 1;
    }
    out
};

/// How an ambiguous face (corners alternating in sign) is resolved: which
/// pair of diagonally opposite corners is connected across the face.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FaceDecision {
    /// The positive corners are joined across the face centre and the
    /// negative corners are cut off separately. The default rule.
    #[default]
    JoinPositive,
    /// The negative corners are joined across the face centre and the
    /// positive corners are cut off separately.
    JoinNegative,
}

/// The case index of eight corner values: bit `c` set iff
/// `values[c] < level` (a value equal to the level is positive).
#[must_use]
#[inline]
pub fn case_index(values: &[f64; 8], level: f64) -> u8 {
    let mut case = 0u8;
    for (c, &v) in values.iter().enumerate() {
        case |= u8::from(v < level) << c;
    }
    case
}

/// The faces of `case` whose corners alternate in sign, as a 6-bit mask
/// (bit `f` for face `f`). Only these faces depend on a [`FaceDecision`].
#[must_use]
#[inline]
pub fn ambiguous_faces(case: u8) -> u8 {
    table().ambiguous[case as usize]
}

fn compute_ambiguous(case: u8) -> u8 {
    let mut mask = 0;
    for (f, q) in FACES.iter().enumerate() {
        let s: [bool; 4] = std::array::from_fn(|i| case >> q[i] & 1 == 1);
        if s[0] == s[2] && s[1] == s[3] && s[0] != s[1] {
            mask |= 1 << f;
        }
    }
    mask
}

/// The asymptotic decider for one face: `values` are the face's corner
/// values minus the level, in the face's own `(u, v)` order
/// `[(0,0), (1,0), (0,1), (1,1)]` (u, v the face's two axes in increasing
/// axis order, so both cells that share the face pass the same array).
///
/// Returns the decision of the bilinear interpolant: its saddle value
/// `(a d - b c) / (a + d - b - c)` decides which pair is joined; a saddle
/// value of exactly zero counts as positive. A face that is not ambiguous
/// gets [`FaceDecision::JoinPositive`] (it does not matter there).
#[must_use]
pub fn asymptotic_decider(values: [f64; 4]) -> FaceDecision {
    let [a, b, c, d] = values;
    let neg = |x: f64| x < 0.0;
    if neg(a) != neg(d) || neg(b) != neg(c) || neg(a) == neg(b) {
        return FaceDecision::JoinPositive;
    }
    let den = a + d - b - c;
    let saddle = (a * d - b * c) / den;
    if saddle < 0.0 {
        FaceDecision::JoinNegative
    } else {
        FaceDecision::JoinPositive
    }
}

/// Join-negative bits of the ambiguous faces `amb` by the asymptotic
/// decider; `value(c)` is corner `c`'s value minus the level.
#[inline]
pub(crate) fn asymptotic_bits(amb: u8, value: impl Fn(u8) -> f64) -> u8 {
    let mut bits = 0u8;
    for f in 0..6u8 {
        if amb >> f & 1 == 0 {
            continue;
        }
        let axis = f / 2;
        let side = f & 1;
        let (u, v) = match axis {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        let c = |du: u8, dv: u8| value((side << axis) | (du << u) | (dv << v));
        if asymptotic_decider([c(0, 0), c(1, 0), c(0, 1), c(1, 1)]) == FaceDecision::JoinNegative {
            bits |= 1 << f;
        }
    }
    bits
}

/// The polygons of one cell: up to four disjoint cycles of edge ids (at most
/// twelve edges in all), each oriented so that its right-hand normal points
/// outward (from negative to positive).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct CellPolygons {
    count: u8,
    lens: [u8; 4],
    edges: [u8; 12],
}

impl CellPolygons {
    /// Number of polygons (0 to 4).
    #[must_use]
    pub fn len(&self) -> usize {
        self.count as usize
    }

    /// True if the cell has no polygon (no sign change).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Polygon `i` as its cycle of edge ids.
    ///
    /// # Panics
    /// If `i >= self.len()`.
    #[must_use]
    pub fn polygon(&self, i: usize) -> &[u8] {
        assert!(i < self.len(), "polygon index out of range");
        let start: usize = self.lens[..i].iter().map(|&l| l as usize).sum();
        &self.edges[start..start + self.lens[i] as usize]
    }

    /// The polygons in order.
    pub fn iter(&self) -> impl Iterator<Item = &[u8]> + '_ {
        (0..self.len()).map(move |i| self.polygon(i))
    }
}

/// A vertex of a table triangle: an edge crossing, or the centroid of one of
/// the cell's polygons.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VertexCode {
    /// The crossing on this edge (`0..12`).
    Edge(u8),
    /// An extra vertex at the centroid of polygon `k` of the cell
    /// ([`CellPolygons::polygon`]).
    Center(u8),
}

impl VertexCode {
    /// Decodes the compact table form: `0..12` edges, `12 + k` the centroid
    /// of polygon `k`.
    #[must_use]
    #[inline]
    pub fn from_code(code: u8) -> VertexCode {
        if code < 12 {
            VertexCode::Edge(code)
        } else {
            VertexCode::Center(code - 12)
        }
    }
}

/// Generates the polygons of `case` under `decisions` from first principles
/// (see the module documentation). `decisions[f]` matters only where face
/// `f` is ambiguous. This is what the tables hold; it is exposed so callers
/// and tests can regenerate them.
#[must_use]
pub fn generate_polygons(case: u8, decisions: [FaceDecision; 6]) -> CellPolygons {
    // next[e] = the edge where the segment starting at e ends.
    let mut next = [u8::MAX; 12];
    for f in 0..6 {
        let q = FACES[f];
        let neg: [bool; 4] = std::array::from_fn(|i| case >> q[i] & 1 == 1);
        let crossing: [bool; 4] = std::array::from_fn(|i| neg[i] != neg[(i + 1) % 4]);
        for k in 0..4 {
            if !(crossing[k] && !neg[k] && neg[(k + 1) % 4]) {
                continue;
            }
            let step = match decisions[f] {
                FaceDecision::JoinPositive => 1,
                FaceDecision::JoinNegative => 3,
            };
            let mut j = (k + step) % 4;
            while !crossing[j] {
                j = (j + step) % 4;
            }
            let from = FACE_EDGES[f][k] as usize;
            debug_assert_eq!(next[from], u8::MAX, "edge starts two segments");
            next[from] = FACE_EDGES[f][j];
        }
    }
    let mut out = CellPolygons::default();
    let mut used = 0u16;
    let mut total = 0usize;
    for start in 0..12u8 {
        if next[start as usize] == u8::MAX || used >> start & 1 == 1 {
            continue;
        }
        let mut e = start;
        let mut len = 0u8;
        loop {
            used |= 1 << e;
            out.edges[total] = e;
            total += 1;
            len += 1;
            e = next[e as usize];
            if e == start {
                break;
            }
        }
        out.lens[out.count as usize] = len;
        out.count += 1;
    }
    out
}

/// The fan apex the tables use for a polygon (a cycle of edge ids): the
/// first vertex none of whose diagonals joins two vertices on a common cube
/// face, so that no triangle edge except a face segment can coincide with
/// one of a neighbouring cell. `None` if there is none (then the polygon is
/// fanned around its centroid).
#[must_use]
pub fn fan_apex(poly: &[u8]) -> Option<usize> {
    let n = poly.len();
    (0..n).find(|&i| {
        (0..n).all(|j| {
            let adjacent = j == i || j == (i + 1) % n || j == (i + n - 1) % n;
            adjacent || EDGE_FACES[poly[i] as usize] & EDGE_FACES[poly[j] as usize] == 0
        })
    })
}

/// Triangulates the polygons of a cell as the tables do: a fan from
/// [`fan_apex`], or around the centroid where there is no apex. Triangles
/// are in compact [`VertexCode`] form and keep each polygon's orientation.
#[must_use]
pub fn triangulate_cell(polygons: &CellPolygons) -> Vec<[u8; 3]> {
    let mut tris = Vec::new();
    for (k, poly) in polygons.iter().enumerate() {
        let n = poly.len();
        match fan_apex(poly) {
            Some(i) => {
                for s in 1..n - 1 {
                    tris.push([poly[i], poly[(i + s) % n], poly[(i + s + 1) % n]]);
                }
            }
            None => {
                let c = 12 + k as u8;
                for s in 0..n {
                    tris.push([c, poly[s], poly[(s + 1) % n]]);
                }
            }
        }
    }
    tris
}

/// The generated tables: for every case and every combination of decisions
/// on its ambiguous faces, the polygons and their triangles.
pub(crate) struct Table {
    pub(crate) ambiguous: [u8; 256],
    /// `tri_start[i]..tri_start[i + 1]` indexes `tris` for entry `i`.
    pub(crate) tri_start: Vec<u32>,
    pub(crate) tris: Vec<[u8; 3]>,
    pub(crate) polygons: Vec<CellPolygons>,
    /// Bit `k` set: polygon `k` of entry `i` is fanned around its centroid.
    pub(crate) centers: Vec<u8>,
}

/// Entry index: the case in the low 8 bits, bit `8 + f` set when face `f`
/// is decided [`FaceDecision::JoinNegative`] (bits of faces that are not
/// ambiguous are ignored).
#[inline]
pub(crate) fn entry_index(case: u8, join_negative: u8, ambiguous: u8) -> usize {
    case as usize | (((join_negative & ambiguous) as usize) << 8)
}

fn decisions_from_bits(bits: u8) -> [FaceDecision; 6] {
    std::array::from_fn(|f| {
        if bits >> f & 1 == 1 {
            FaceDecision::JoinNegative
        } else {
            FaceDecision::JoinPositive
        }
    })
}

fn build() -> Table {
    let mut ambiguous = [0u8; 256];
    for (c, a) in ambiguous.iter_mut().enumerate() {
        *a = compute_ambiguous(c as u8);
    }
    let n = 256 * 64;
    let mut tri_start = Vec::with_capacity(n + 1);
    let mut tris = Vec::new();
    let mut polygons = Vec::with_capacity(n);
    let mut centers = Vec::with_capacity(n);
    for i in 0..n {
        let case = (i & 255) as u8;
        let bits = (i >> 8) as u8 & ambiguous[case as usize];
        let p = generate_polygons(case, decisions_from_bits(bits));
        let t = triangulate_cell(&p);
        tri_start.push(tris.len() as u32);
        centers.push(
            t.iter()
                .flatten()
                .filter(|&&v| v >= 12)
                .fold(0u8, |m, &v| m | 1 << (v - 12)),
        );
        tris.extend(t);
        polygons.push(p);
    }
    tri_start.push(tris.len() as u32);
    Table {
        ambiguous,
        tri_start,
        tris,
        polygons,
        centers,
    }
}

pub(crate) fn table() -> &'static Table {
    static TABLE: OnceLock<Table> = OnceLock::new();
    TABLE.get_or_init(build)
}

impl Table {
    #[inline]
    pub(crate) fn triangles(&self, entry: usize) -> &[[u8; 3]] {
        &self.tris[self.tri_start[entry] as usize..self.tri_start[entry + 1] as usize]
    }
}

fn decision_bits(decisions: &[FaceDecision; 6]) -> u8 {
    let mut bits = 0;
    for (f, d) in decisions.iter().enumerate() {
        if *d == FaceDecision::JoinNegative {
            bits |= 1 << f;
        }
    }
    bits
}

/// The tabulated polygons of `case` under `decisions` (only decisions of
/// ambiguous faces matter). Equal to [`generate_polygons`], but a lookup.
#[must_use]
pub fn cell_polygons(case: u8, decisions: &[FaceDecision; 6]) -> &'static CellPolygons {
    let t = table();
    &t.polygons[entry_index(case, decision_bits(decisions), t.ambiguous[case as usize])]
}

/// The tabulated triangles of `case` under `decisions`, in compact
/// [`VertexCode`] form (`0..12` edge crossings, `12 + k` the centroid of
/// polygon `k`). Equal to `triangulate_cell(&generate_polygons(..))`.
#[must_use]
pub fn cell_triangles(case: u8, decisions: &[FaceDecision; 6]) -> &'static [[u8; 3]] {
    let t = table();
    t.triangles(entry_index(
        case,
        decision_bits(decisions),
        t.ambiguous[case as usize],
    ))
}

/// Polygonizes one cell from its corner values: the case from the signs
/// (`value < level` is negative), each ambiguous face decided by
/// `overrides[f]` when given, else by `rule`. Returns the polygons as cycles
/// of edge ids (shared with neighbours through the edges), oriented outward;
/// place their vertices with [`edge_crossing`] and triangulate with
/// [`cell_triangles`] or [`crate::triangulate_loop`].
///
/// `rule` should depend only on a face's own corners (both built-in rules
/// do) and `overrides` must agree between the two cells of a face;
/// otherwise neighbouring cells can disagree and the surface tears.
#[must_use]
pub fn polygonize_cell(
    values: &[f64; 8],
    level: f64,
    rule: crate::FaceRule,
    overrides: &[Option<FaceDecision>; 6],
) -> &'static CellPolygons {
    let case = case_index(values, level);
    let t = table();
    let amb = t.ambiguous[case as usize];
    let by_rule = match rule {
        crate::FaceRule::Fixed(FaceDecision::JoinPositive) => 0,
        crate::FaceRule::Fixed(FaceDecision::JoinNegative) => amb,
        crate::FaceRule::Asymptotic => asymptotic_bits(amb, |c| values[c as usize] - level),
    };
    let mut bits = 0u8;
    for (f, o) in overrides.iter().enumerate() {
        let join_negative = match *o {
            Some(d) => d == FaceDecision::JoinNegative,
            None => by_rule >> f & 1 == 1,
        };
        bits |= u8::from(join_negative) << f;
    }
    &t.polygons[entry_index(case, bits, amb)]
}

/// Smallest edge parameter a vertex may take: crossings are kept strictly
/// inside their edge so that vertices of different edges never coincide.
const T_MIN: f64 = 1.0 / 1048576.0;

#[inline]
pub(crate) fn clamp_t(t: f64) -> f64 {
    if t.is_nan() {
        0.5
    } else {
        t.clamp(T_MIN, 1.0 - T_MIN)
    }
}

/// The crossing parameter on edge `e` of a cell with corner `values`: the
/// linear-interpolation root between its lower and upper corner, in
/// `[2^-20, 1 - 2^-20]` (crossings stay strictly inside the edge). The
/// vertex is `lower + t * (upper - lower)`. Meaningful only where the edge's
/// ends differ in sign.
#[must_use]
pub fn edge_crossing(values: &[f64; 8], level: f64, e: u8) -> f64 {
    let [a, b] = EDGES[e as usize % 12];
    let (va, vb) = (values[a as usize] - level, values[b as usize] - level);
    clamp_t(va / (va - vb))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbering_is_consistent() {
        for (e, [a, b]) in EDGES.iter().enumerate() {
            assert_eq!((a ^ b).count_ones(), 1);
            assert_eq!(edge_between(*a, *b) as usize, e);
        }
        for f in 0..6 {
            let axis = f / 2;
            let side = (f % 2) as u8;
            for c in FACES[f] {
                assert_eq!(CORNERS[c as usize][axis], side);
            }
            for e in FACE_EDGES[f] {
                assert!(EDGE_FACES[e as usize] >> f & 1 == 1);
            }
        }
        assert_eq!(FACES[4], [0, 2, 3, 1]);
    }

    #[test]
    fn polygonize_cell_from_values() {
        // Corners 0 and 3 negative on face z = 0 (ambiguous), weak positives:
        // the asymptotic decider joins the negatives.
        let v = [-1.0, 0.1, 0.1, -1.0, 1.0, 1.0, 1.0, 1.0];
        let none = [None; 6];
        let p = polygonize_cell(&v, 0.0, crate::FaceRule::Asymptotic, &none);
        assert_eq!(p.len(), 1);
        let fixed = crate::FaceRule::Fixed(FaceDecision::JoinPositive);
        assert_eq!(polygonize_cell(&v, 0.0, fixed, &none).len(), 2);
        let mut o = none;
        o[4] = Some(FaceDecision::JoinNegative);
        assert_eq!(polygonize_cell(&v, 0.0, fixed, &o).len(), 1);
        let t = edge_crossing(&v, 0.0, 0);
        assert!((t - 1.0 / 1.1).abs() < 1e-12);
    }

    #[test]
    fn default_rule_never_needs_a_centroid() {
        let t = table();
        for case in 0..=255u8 {
            assert_eq!(t.centers[case as usize], 0, "case {case}");
        }
    }
}
