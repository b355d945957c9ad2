//! Sharp features (ADR 0015): where the surface in a certified cell has a
//! crease or a corner, a vertex on it inside the cell, and where a crease
//! crosses a face square holding a single chord, a point on that chord's
//! bend.
//!
//! Neither changes what the certificate rests on. A loop lies on the
//! boundary of its (convex) cell, so the fan from any point strictly inside
//! the cell is an embedded disk spanning it (radial projection from that
//! point is one-to-one on the cell boundary), inside the cell, meeting the
//! faces only along the loop. A cell vertex is therefore placed only in a
//! cell with one loop (two fans from different points could cross). A face
//! point strictly inside a square with exactly one chord turns that chord
//! into a path of two segments in the square, crossing nothing else on the
//! face; both cells beside the square insert it, so the gluing along the
//! face is unchanged.
//!
//! Positions come from the surface pieces at the loop's crossings: their
//! normals, and the point minimizing the squared distances to the tangent
//! planes (the quadratic error function of Dual Contouring, solved by an
//! eigen-decomposition with small eigenvalues dropped, around the mass
//! point).

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use rayon::prelude::*;
use tp_field::{Aabb, DVec3, Piece, PieceSurface, Surface};

use crate::certificate::FeatureCounts;
use crate::octree::lattice::VertexKind;

use super::loops::Loops;
use super::{Key, Leaves, Scratch};

/// What the feature pass places.
#[derive(Default)]
pub(super) struct Placed {
    /// Face points by chord (its ends' indices among the sorted keys, in
    /// increasing order), sorted.
    pub(super) face: Vec<((u32, u32), DVec3)>,
    /// Whether the key of each index ends a chord with a face point.
    pub(super) ends: Vec<bool>,
    /// Per part of the loops: (loop index in the part, cell vertex), by
    /// loop index.
    pub(super) cell: Vec<Vec<(u32, DVec3)>>,
    pub(super) counts: FeatureCounts,
}

impl Placed {
    /// The index in [`Placed::face`] of the face point on the chord
    /// between the keys of indices `a` and `b`.
    pub(super) fn face_point(&self, a: u32, b: u32) -> Option<usize> {
        let ends = |i: u32| self.ends.get(i as usize).copied().unwrap_or(false);
        if !(ends(a) && ends(b)) {
            return None;
        }
        let pair = (a.min(b), a.max(b));
        self.face.binary_search_by(|x| x.0.cmp(&pair)).ok()
    }
}

/// Per-worker buffers of the feature pass.
#[derive(Default)]
struct Work {
    sc: Scratch,
    pieces: Vec<Piece>,
    /// Per crossing of the cell: key, position and its normals' range in
    /// the arena.
    crossings: Vec<(Key, DVec3, usize, usize)>,
}

/// The unit normals of the surface pieces through the crossings of the
/// cells that may have a crease: for the `j`-th of them (by index in the
/// sorted keys, `of[j]`), the range `ranges[j]` of `arena`.
struct Normals {
    of: Vec<u32>,
    ranges: Vec<(u32, u32)>,
    arena: Vec<DVec3>,
}

impl Normals {
    /// The range in `arena` of the normals of the key with index `i`.
    fn range(&self, i: usize) -> Option<(usize, usize)> {
        let j = self.of.binary_search(&(i as u32)).ok()?;
        Some((self.ranges[j].0 as usize, self.ranges[j].1 as usize))
    }
}

impl Leaves<'_> {
    /// Whether leaf `leaf`'s pieces turn by more than the feature angle
    /// (certified surface leaves only).
    fn may_crease(&self, leaf: u32) -> bool {
        self.tree.hints().may_crease[leaf as usize]
    }

    /// The feature vertices and face points of the loops in `parts`
    /// (`keys` sorted with their `positions`), for creases sharper than
    /// the angle whose cosine is `cos_angle`.
    pub(super) fn features(
        &self,
        parts: &[Loops],
        keys: &[Key],
        positions: &[DVec3],
        cos_angle: f64,
    ) -> Placed {
        let Some(sf) = self.field.surface() else {
            return Placed {
                cell: vec![Vec::new(); parts.len()],
                ..Placed::default()
            };
        };
        let at = |k: Key| keys.binary_search(&k).ok();
        // The crossings of the cells whose pieces may turn by the angle.
        let mut need: Vec<u32> = parts
            .par_iter()
            .flat_map_iter(|part| {
                part.iter()
                    .zip(&part.leaf)
                    .filter(|(_, &leaf)| self.may_crease(leaf))
                    .flat_map(|((lp, _), _)| lp.iter())
                    .filter(|k| matches!(k.kind(), VertexKind::Crossing(_)))
                    .filter_map(|&k| at(k).map(|i| i as u32))
                    .collect::<Vec<u32>>()
            })
            .collect();
        need.par_sort_unstable();
        need.dedup();
        // Their normals, once, in chunks.
        type Chunk = (Vec<(u32, u32)>, Vec<DVec3>);
        let chunks: Vec<Chunk> = need
            .par_chunks(4096)
            .map_init(Vec::new, |pieces, chunk| {
                let (mut ranges, mut arena) = (Vec::with_capacity(chunk.len()), Vec::new());
                for &i in chunk {
                    let (k, p) = (keys[i as usize], positions[i as usize]);
                    let from = arena.len() as u32;
                    let s = self
                        .tree
                        .point(k.edge().hi())
                        .distance(self.tree.point(k.edge().lo()));
                    normals_at(sf, p, 1e-7 * s, pieces, &mut arena);
                    ranges.push((from, arena.len() as u32));
                }
                (ranges, arena)
            })
            .collect();
        let mut normals = Normals {
            ranges: Vec::with_capacity(need.len()),
            of: need,
            arena: Vec::new(),
        };
        for (ranges, arena) in chunks {
            let base = normals.arena.len() as u32;
            normals
                .ranges
                .extend(ranges.iter().map(|r| (r.0 + base, r.1 + base)));
            normals.arena.extend(arena);
        }
        let found: Vec<_> = parts
            .par_iter()
            .map_init(Work::default, |w, part| {
                let mut cell = Vec::new();
                let mut face = Vec::new();
                let mut counts = FeatureCounts::default();
                let all: Vec<(&[Key], Option<usize>)> = part.iter().collect();
                let mut first = 0;
                while first < all.len() {
                    let leaf = part.leaf[first];
                    let mut end = first + 1;
                    while end < all.len() && part.leaf[end] == leaf {
                        end += 1;
                    }
                    if !self.may_crease(leaf) {
                        first = end;
                        continue;
                    }
                    let found = self.cell_features(
                        sf,
                        leaf as usize,
                        &all[first..end],
                        &at,
                        positions,
                        &normals,
                        cos_angle,
                        w,
                        &mut face,
                    );
                    for (j, (crease, v)) in found.into_iter().flatten().enumerate() {
                        match v {
                            Some(v) => {
                                counts.vertices += 1;
                                cell.push(((first + j) as u32, v));
                            }
                            None => counts.fallbacks += usize::from(crease),
                        }
                    }
                    first = end;
                }
                (cell, face, counts)
            })
            .collect();
        let mut placed = Placed {
            ends: vec![false; keys.len()],
            ..Placed::default()
        };
        for (cell, face, counts) in found {
            placed.cell.push(cell);
            for ((a, b), f) in face {
                // (Both ends are crossings of a leaf, so among the keys.)
                let (Some(a), Some(b)) = (at(a), at(b)) else {
                    continue;
                };
                (placed.ends[a], placed.ends[b]) = (true, true);
                placed.face.push(((a.min(b) as u32, a.max(b) as u32), f));
            }
            placed.counts.fallbacks += counts.fallbacks;
            placed.counts.vertices += counts.vertices;
        }
        placed.face.sort_unstable_by_key(|a| a.0);
        placed.face.dedup_by(|a, b| a.0 == b.0);
        placed.counts.face_points = placed.face.len();
        placed
    }

    /// The features of one leaf with loops `loops`: face points pushed to
    /// `face`; `None` if it has no crease, else per loop whether it has a
    /// crease and its vertex, if one lies strictly inside the cell, nearer
    /// the surface than the loop's centroid, and (with several loops) no
    /// two of the cell's fans meet (else the plain polygons stay).
    #[allow(clippy::too_many_arguments)]
    fn cell_features(
        &self,
        sf: &dyn Surface,
        leaf: usize,
        loops: &[(&[Key], Option<usize>)],
        at: &impl Fn(Key) -> Option<usize>,
        positions: &[DVec3],
        normals: &Normals,
        cos_angle: f64,
        w: &mut Work,
        face: &mut Vec<((Key, Key), DVec3)>,
    ) -> Option<Vec<(bool, Option<DVec3>)>> {
        let arena = &normals.arena;
        w.crossings.clear();
        // Each loop's crossings: w.crossings[ends[j - 1]..ends[j]].
        let mut ends = Vec::with_capacity(loops.len());
        for (lp, _) in loops {
            for &k in lp.iter() {
                if !matches!(k.kind(), VertexKind::Crossing(_)) {
                    continue;
                }
                let i = at(k)?;
                let (from, to) = normals.range(i)?;
                w.crossings.push((k, positions[i], from, to));
            }
            ends.push(w.crossings.len());
        }
        let range = |j: usize| if j == 0 { 0 } else { ends[j - 1] }..ends[j];
        // (A crossing with two normals differing is on the crease itself.)
        let crease: Vec<bool> = (0..loops.len())
            .map(|j| {
                let c = &w.crossings[range(j)];
                c.iter().enumerate().any(|(i, a)| {
                    c[i..].iter().any(|b| {
                        arena[a.2..a.3]
                            .iter()
                            .any(|x| arena[b.2..b.3].iter().any(|y| x.dot(*y) < cos_angle))
                    })
                })
            })
            .collect();
        if !crease.iter().any(|&c| c) {
            return None;
        }
        let l = &self.tree.leaves()[leaf];
        let cell = self.tree.leaf_box(l);
        let s = cell.size().x;
        // Face points: on every chord of a square with one chord whose
        // ends have no normal in common, where the two tangent lines meet.
        // (Both ends are crossings of this cell and of the cell across the
        // square, so both find the same point.)
        let apart = |a: Key, b: Key| {
            let (Some(ca), Some(cb)) = (
                w.crossings.iter().find(|c| c.0 == a),
                w.crossings.iter().find(|c| c.0 == b),
            ) else {
                return false;
            };
            !arena[ca.2..ca.3]
                .iter()
                .any(|x| arena[cb.2..cb.3].iter().any(|y| x.dot(*y) >= cos_angle))
        };
        // (The squares are found again only if two neighbours on a loop
        // have no normal in common.)
        let bent = loops
            .iter()
            .any(|(lp, _)| (0..lp.len()).any(|j| apart(lp[j], lp[(j + 1) % lp.len()])));
        w.sc.lone.clear();
        if bent && self.knobs.face_points {
            w.sc.record = true;
            self.leaf_chords(l, self.tree.leaf_case(leaf), &mut w.sc);
            w.sc.record = false;
        }
        let crossing = |k: Key| w.crossings.iter().position(|c| c.0 == k);
        let own_face = face.len();
        // (face point, its chord's ends in `w.crossings`).
        let mut bends: Vec<(DVec3, usize, usize)> = Vec::new();
        for &(a, b, o, so, axis) in &w.sc.lone {
            let (Some(ia), Some(ib)) = (crossing(a), crossing(b)) else {
                continue;
            };
            let (ca, cb) = (&w.crossings[ia], &w.crossings[ib]);
            let (na, nb) = (&arena[ca.2..ca.3], &arena[cb.2..cb.3]);
            if na.is_empty()
                || nb.is_empty()
                || na.iter().any(|x| nb.iter().any(|y| x.dot(*y) >= cos_angle))
            {
                continue;
            }
            let (lo, hi) = (
                self.tree.point(o),
                self.tree.point(std::array::from_fn(|k| {
                    o[k] + if k == axis { 0 } else { so }
                })),
            );
            // Kept only where it is nearer the surface than the chord's
            // midpoint (two creases may cross the square).
            let near = |f: &DVec3| {
                self.field.value(*f).abs() <= 0.5 * self.field.value(0.5 * (ca.1 + cb.1)).abs()
            };
            if let Some(f) = face_point(ca.1, na[0], cb.1, nb[0], axis, lo, hi).filter(near) {
                let pair = if a < b { (a, b) } else { (b, a) };
                face.push((pair, f));
                bends.push((f, ia, ib));
            }
        }
        let margin = 1e-6 * s;
        let (lo, hi) = (
            cell.min + DVec3::splat(margin),
            cell.max - DVec3::splat(margin),
        );
        let mut out: Vec<(bool, Option<DVec3>)> = Vec::with_capacity(loops.len());
        for (j, &creased) in crease.iter().enumerate() {
            let own = range(j);
            if !creased || own.is_empty() {
                out.push((creased, None));
                continue;
            }
            // The vertex: least squares over the tangent planes at the
            // loop's crossings and face points (each on both ends' planes).
            let mut rows: Vec<(DVec3, DVec3)> = Vec::new();
            for c in &w.crossings[own.clone()] {
                rows.extend(arena[c.2..c.3].iter().map(|&n| (c.1, n)));
            }
            for &(f, ia, ib) in bends.iter().filter(|b| own.contains(&b.1)) {
                let (ca, cb) = (&w.crossings[ia], &w.crossings[ib]);
                let both = arena[ca.2..ca.3].iter().chain(&arena[cb.2..cb.3]);
                rows.extend(both.map(|&n| (f, n)));
            }
            if loops.len() == 1 {
                self.unseen_planes(sf, &cell, arena, w, &mut rows);
            }
            let c = w.crossings[own.clone()].iter().map(|c| c.1).sum::<DVec3>() / own.len() as f64;
            out.push((
                true,
                Qef::new(&rows).and_then(|q| self.vertex(&q, c, lo, hi)),
            ));
        }
        if loops.len() > 1
            && out.iter().any(|x| x.1.is_some())
            && !fans_apart(loops, &out, at, positions, &face[own_face..])
        {
            for x in &mut out {
                x.1 = None;
            }
        }
        Some(out)
    }

    /// Rows for the planes of the triangles through `cell` that no
    /// crossing sees (a corner's faces that cross no edge of it, the
    /// facets of a curved part between the crossings), each by its point
    /// nearest the cell's centre when that point is in the cell and on
    /// the surface.
    fn unseen_planes(
        &self,
        sf: &dyn Surface,
        cell: &Aabb,
        arena: &[DVec3],
        w: &mut Work,
        rows: &mut Vec<(DVec3, DVec3)>,
    ) {
        let (centre, s) = (cell.center(), cell.size().x);
        w.pieces.clear();
        if !sf.pieces(cell, &mut w.pieces) {
            return;
        }
        for piece in &w.pieces {
            if !matches!(piece.surface, PieceSurface::Triangle(_)) {
                continue;
            }
            let Some((x, _, n)) = nearest_on(piece, centre) else {
                continue;
            };
            let seen = w
                .crossings
                .iter()
                .any(|c| arena[c.2..c.3].iter().any(|m| m.dot(n) > 1.0 - 1e-9));
            // (Every point of a distance field's pieces is on its surface.)
            let on = || sf.is_distance() || self.field.value(x).abs() <= 1e-9 * s;
            if !seen && cell.contains(x) && on() {
                rows.push((x, n));
            }
        }
    }

    /// The vertex of a loop with centroid `c` from its QEF: strictly inside
    /// `lo..hi` and nearer the surface than `c` (tangent planes can meet
    /// off the surface where several creases pass). The minimizer at the
    /// planes' rank, else at lower ranks (a corner outside the cell whose
    /// crease passes through it); a crease's point nearest the mass point
    /// may lie outside a cell the crease only clips: then the crease's
    /// point in the cell nearest it.
    fn vertex(&self, q: &Qef, c: DVec3, lo: DVec3, hi: DVec3) -> Option<DVec3> {
        let inside = |v: DVec3| (0..3).all(|k| v[k] > lo[k] && v[k] < hi[k]);
        // (The centroid's distance is found only for a candidate.)
        let far = std::cell::OnceCell::new();
        (1..=q.rank()).rev().find_map(|rank| {
            let (v, free) = q.solve(rank);
            let v = match free {
                _ if inside(v) => Some(v),
                Some(d) => clip_line(v, d, lo, hi),
                None => None,
            };
            v.filter(|&v| {
                inside(v)
                    && self.field.value(v).abs()
                        <= *far.get_or_init(|| 0.5 * self.field.value(c).abs())
            })
        })
    }
}

/// Whether the fans of a cell's loops (each from its vertex in `placed`,
/// else as the plain polygon: from its apex or centroid; the face points
/// in `face` inserted) meet only within one loop, tested exactly.
fn fans_apart(
    loops: &[(&[Key], Option<usize>)],
    placed: &[(bool, Option<DVec3>)],
    at: &impl Fn(Key) -> Option<usize>,
    positions: &[DVec3],
    face: &[((Key, Key), DVec3)],
) -> bool {
    let fans: Vec<Vec<[DVec3; 3]>> = loops
        .iter()
        .zip(placed)
        .map(|((lp, apex), &(_, v))| {
            let mut ring = Vec::new();
            let mut bent = false;
            for (j, &k) in lp.iter().enumerate() {
                ring.push(at(k).map_or(DVec3::NAN, |i| positions[i]));
                let next = lp[(j + 1) % lp.len()];
                let pair = if k < next { (k, next) } else { (next, k) };
                if let Some(f) = face.iter().find(|x| x.0 == pair) {
                    ring.push(f.1);
                    bent = true;
                }
            }
            let n = ring.len();
            match (apex, v, bent) {
                (Some(a), None, false) => (1..n - 1)
                    .map(|d| [ring[*a], ring[(a + d) % n], ring[(a + d + 1) % n]])
                    .collect(),
                _ => {
                    let c = v.unwrap_or_else(|| ring.iter().sum::<DVec3>() / n as f64);
                    (0..n).map(|d| [c, ring[d], ring[(d + 1) % n]]).collect()
                }
            }
        })
        .collect();
    let boxes: Vec<Vec<Aabb>> = fans
        .iter()
        .map(|f| f.iter().map(|t| Aabb::from_points(t.iter())).collect())
        .collect();
    let meet = |(t, tb): (&[DVec3; 3], &Aabb), (u, ub): (&[DVec3; 3], &Aabb)| {
        tb.intersects(ub) && tp_field::selfx::triangles_intersect(t, u)
    };
    (0..fans.len()).all(|i| {
        (i + 1..fans.len()).all(|j| {
            fans[i]
                .iter()
                .zip(&boxes[i])
                .all(|a| fans[j].iter().zip(&boxes[j]).all(|b| !meet(a, b)))
        })
    })
}

/// A piece's point nearest `p` (for a polynomial, `p` itself), its
/// distance from `p` (first order for a polynomial) and the unit outward
/// normal there, in world coordinates.
fn nearest_on(piece: &Piece, p: DVec3) -> Option<(DVec3, f64, DVec3)> {
    let q = piece.to_local.transform_point3(p);
    let jt = piece.to_local.matrix3.transpose();
    let (x, d, n) = match &piece.surface {
        PieceSurface::Triangle([a, b, c]) => {
            let (x, _) = tp_field::mesh_sdf::closest_on_triangle(q, *a, *b, *c);
            let back = piece.to_local.inverse().transform_point3(x);
            (back, back.distance(p), jt * (*b - *a).cross(*c - *a))
        }
        PieceSurface::Algebraic(poly) => {
            let g = jt * poly.gradient(q);
            (p, poly.value(q).abs() / g.length(), g)
        }
        _ => return None,
    };
    let n = if piece.flipped { -n } else { n };
    Some((x, d, n.try_normalize()?)).filter(|x| x.1.is_finite())
}

/// The unit outward normals of the pieces through `p` (within `tol` of
/// the nearest), appended to `out` without repeats.
fn normals_at(sf: &dyn Surface, p: DVec3, tol: f64, pieces: &mut Vec<Piece>, out: &mut Vec<DVec3>) {
    pieces.clear();
    if !sf.pieces(
        &Aabb::new(p - DVec3::splat(tol), p + DVec3::splat(tol)),
        pieces,
    ) {
        return;
    }
    let near: Vec<(f64, DVec3)> = pieces
        .iter()
        .filter_map(|piece| nearest_on(piece, p).map(|x| (x.1, x.2)))
        .collect();
    let Some(dmin) = near.iter().map(|x| x.0).reduce(f64::min) else {
        return;
    };
    let start = out.len();
    for (d, n) in near {
        if d <= dmin + tol && !out[start..].iter().any(|m| m.dot(n) > 1.0 - 1e-9) {
            out.push(n);
        }
    }
}

/// Where the tangent lines of the face plane (normal `axis`) through `a`
/// (normal `na`) and `b` (normal `nb`) meet, if strictly inside the square
/// from `lo` to `hi` (its coordinate along `axis` exactly the face's).
fn face_point(
    a: DVec3,
    na: DVec3,
    b: DVec3,
    nb: DVec3,
    axis: usize,
    lo: DVec3,
    hi: DVec3,
) -> Option<DVec3> {
    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
    // n . (x - p) = 0 in the face's coordinates (u, v).
    let (a1, b1, c1) = (na[u], na[v], na[u] * a[u] + na[v] * a[v]);
    let (a2, b2, c2) = (nb[u], nb[v], nb[u] * b[u] + nb[v] * b[v]);
    let det = a1 * b2 - a2 * b1;
    let scale = (a1.hypot(b1) * a2.hypot(b2)).max(f64::MIN_POSITIVE);
    if det.abs() < 1e-3 * scale {
        return None;
    }
    let mut f = lo;
    f[u] = (c1 * b2 - c2 * b1) / det;
    f[v] = (a1 * c2 - a2 * c1) / det;
    let margin = 1e-6 * (hi[u] - lo[u]);
    let inside = |k: usize| f[k] > lo[k].min(hi[k]) + margin && f[k] < lo[k].max(hi[k]) - margin;
    (inside(u) && inside(v)).then_some(f)
}

/// The point of the line `p + t d` strictly inside the box `lo..hi`
/// nearest `p`, if the line meets it.
fn clip_line(p: DVec3, d: DVec3, lo: DVec3, hi: DVec3) -> Option<DVec3> {
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..3 {
        if d[k] == 0.0 {
            if !(p[k] > lo[k] && p[k] < hi[k]) {
                return None;
            }
            continue;
        }
        let (a, b) = ((lo[k] - p[k]) / d[k], (hi[k] - p[k]) / d[k]);
        t0 = t0.max(a.min(b));
        t1 = t1.min(a.max(b));
    }
    if t0 >= t1 || t0.is_nan() || t1.is_nan() {
        return None;
    }
    let pad = 1e-3 * (t1 - t0);
    Some(p + (0.0f64).clamp(t0 + pad, t1 - pad) * d)
}

/// The quadratic error function of planes through points: the summed
/// squared distances to them, as its eigen-decomposition around the
/// points' mean.
struct Qef {
    mean: DVec3,
    /// Eigenvalues, largest first, with their unit eigenvectors.
    eig: [(f64, DVec3); 3],
    /// The normal equations' right-hand side, around the mean.
    r: DVec3,
}

impl Qef {
    /// The QEF of the planes through each row's point with its unit
    /// normal; `None` without rows.
    fn new(rows: &[(DVec3, DVec3)]) -> Option<Self> {
        if rows.is_empty() {
            return None;
        }
        let mean = rows.iter().map(|r| r.0).sum::<DVec3>() / rows.len() as f64;
        let mut m = Matrix3::<f64>::zeros();
        let mut r = DVec3::ZERO;
        for &(p, n) in rows {
            let nv = Vector3::new(n.x, n.y, n.z);
            m += nv * nv.transpose();
            r += n * n.dot(p - mean);
        }
        let e = SymmetricEigen::new(m);
        let mut eig: [(f64, DVec3); 3] = std::array::from_fn(|k| {
            let u = e.eigenvectors.column(k);
            (e.eigenvalues[k], DVec3::new(u[0], u[1], u[2]))
        });
        eig.sort_by(|a, b| b.0.total_cmp(&a.0));
        (eig[0].0 > 0.0 && mean.is_finite()).then_some(Qef { mean, eig, r })
    }

    /// The planes' rank: eigenvalues above 1/100 of the largest.
    fn rank(&self) -> usize {
        self.eig
            .iter()
            .filter(|e| e.0 > 1e-2 * self.eig[0].0)
            .count()
    }

    /// The minimizer keeping the `rank` largest eigenvalues, nearest the
    /// mean along the others, and the free direction if there is exactly
    /// one (the planes meet in a line: a crease).
    fn solve(&self, rank: usize) -> (DVec3, Option<DVec3>) {
        let v = self.mean
            + self.eig[..rank]
                .iter()
                .map(|&(l, u)| u * (u.dot(self.r) / l))
                .sum::<DVec3>();
        (v, (rank == 2).then_some(self.eig[2].1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_qef_of_three_planes_is_their_corner() {
        let corner = DVec3::new(0.3, -0.2, 0.7);
        let rows = [DVec3::X, DVec3::Y, DVec3::Z]
            .map(|n| (corner + 0.4 * n.cross(DVec3::ONE).normalize(), n));
        let q = Qef::new(&rows).unwrap();
        assert_eq!(q.rank(), 3);
        let (v, free) = q.solve(3);
        assert!(v.distance(corner) < 1e-12, "{v}");
        assert_eq!(free, None);
    }

    #[test]
    fn the_qef_of_two_planes_lies_on_their_crease_nearest_the_mean() {
        let (n1, n2) = (
            DVec3::new(1.0, 1.0, 0.0).normalize(),
            DVec3::new(-1.0, 1.0, 0.0).normalize(),
        );
        // Both planes through the z axis; points spread along it.
        let rows = [
            (DVec3::new(-1.0, 1.0, 0.2), n1),
            (DVec3::new(1.0, 1.0, 0.4), n2),
        ];
        let q = Qef::new(&rows).unwrap();
        assert_eq!(q.rank(), 2);
        let (v, free) = q.solve(2);
        assert!(free.unwrap().cross(DVec3::Z).length() < 1e-12);
        assert!(v.x.abs() < 1e-12 && v.y.abs() < 1e-12, "{v}");
        assert!((v.z - 0.3).abs() < 1e-12, "{v}");
    }

    #[test]
    fn tangent_lines_meet_inside_the_square_or_not_at_all() {
        // The face z = 0.5 from (0, 0) to (1, 1); the traces x = 0.6 and
        // y = 0.3 meet at (0.6, 0.3).
        let (lo, hi) = (DVec3::new(0.0, 0.0, 0.5), DVec3::new(1.0, 1.0, 0.5));
        let f = face_point(
            DVec3::new(0.6, 0.0, 0.5),
            DVec3::X,
            DVec3::new(1.0, 0.3, 0.5),
            DVec3::Y,
            2,
            lo,
            hi,
        );
        assert_eq!(f, Some(DVec3::new(0.6, 0.3, 0.5)));
        let out = face_point(
            DVec3::new(1.6, 0.0, 0.5),
            DVec3::X,
            DVec3::new(1.0, 0.3, 0.5),
            DVec3::Y,
            2,
            lo,
            hi,
        );
        assert_eq!(out, None);
        let parallel = face_point(
            DVec3::new(0.6, 0.0, 0.5),
            DVec3::X,
            DVec3::new(0.7, 1.0, 0.5),
            DVec3::X,
            2,
            lo,
            hi,
        );
        assert_eq!(parallel, None);
    }
}
