//! The sampling criteria E, F and C of DESIGN.md section 4, tested on the
//! surface pieces that meet one cell.
//!
//! Every test is conservative: it may reject a cell whose surface is
//! simple (the cell is then split, or reported at the maximum depth), but
//! it accepts only when the property holds, up to the floating-point margin
//! `tau` of the star-shape tests (see `docs/adr/0005-octree.md`).

use tp_field::mesh_sdf::{triangle_box_overlap, CrossingTriangle};
use tp_field::{Aabb, DAffine3, DVec3, Piece, PieceSurface, Poly3, RootCount, ScalarField};

use crate::lp::{max_margin_2d, max_margin_3d, HalfPlane, HalfSpace};
use crate::octree::lattice::{Corner, GroupSlot};
use crate::{Criterion, DVec2};

/// A box for [`Prep::meets`], with what every piece's test needs computed
/// once: the padding (1e-9 of the diagonal) for rounding, the padded box,
/// and the axis along which it is flat, if any.
#[derive(Clone, Copy)]
struct FaceBox {
    b: Aabb,
    padded: Aabb,
    pad: f64,
    flat: Option<usize>,
}

impl FaceBox {
    fn new(b: Aabb) -> Self {
        let pad = 1e-9 * b.diagonal().max(f64::MIN_POSITIVE);
        FaceBox {
            b,
            padded: b.padded(pad),
            pad,
            flat: (0..3).find(|&a| b.min[a] == b.max[a]),
        }
    }
}

/// A piece with its world-frame data computed once per cell.
// Triangles are the common case and live in a per-cell Vec; boxing them to
// shrink the rare variants would cost an allocation each.
#[allow(clippy::large_enum_variant)]
pub(crate) enum Prep<'a> {
    Tri {
        piece: &'a Piece,
        /// Vertices in world coordinates (for box tests).
        world: [DVec3; 3],
        /// Their bounding box.
        bbox: Aabb,
        /// Oriented plane `n . x <= d` on the solid's inside, world frame.
        n: DVec3,
        d: f64,
        /// Local plane for crossing parameters.
        local: [DVec3; 3],
        /// For a piece in world coordinates (identity frame) prepared for
        /// a cell or a group of eight siblings: the triangle for exact
        /// crossing tests, and the exact sides of its plane (-1, 0, 1) of
        /// the lattice points of the cells it may meet (slots: a cell's
        /// corners in cube numbering, or the group's 3 x 3 x 3 lattice,
        /// [`group_slots`]), shared by the cells' edges and faces.
        corners: Option<(CrossingTriangle, [i8; 27])>,
    },
    Alg {
        piece: &'a Piece,
        poly: &'a Poly3,
    },
    /// A kind of piece this crate does not know: fails every test.
    Unknown {
        piece: &'a Piece,
    },
}

/// The local (piece-frame) axis-aligned box around the image of `b`.
fn local_box(m: &DAffine3, b: &Aabb) -> Aabb {
    if *m == DAffine3::IDENTITY {
        return *b;
    }
    let c = b.corners().map(|p| m.transform_point3(p));
    let bb = Aabb::from_points(&c);
    // Rounding of the transform: pad by a few ulps of the coordinates.
    let mag = bb.min.abs().max(bb.max.abs()).max_element();
    bb.padded(mag * 4.0 * f64::EPSILON)
}

/// The slots of a cell's corners when it was prepared alone
/// ([`prepare`]): its corners themselves.
pub(crate) const CELL_SLOTS: [u8; 8] = [0, 1, 2, 3, 4, 5, 6, 7];

/// The slots of the corners of octant `c` of a group of eight siblings in
/// the group's 3 x 3 x 3 lattice (`x + 3 y + 9 z`).
pub(crate) fn group_slots(c: usize) -> [u8; 8] {
    std::array::from_fn(|k| GroupSlot::of_corner(Corner::new(c), Corner::new(k)).index() as u8)
}

/// The pieces with their world-frame data; with `cell`, the triangles in
/// world coordinates also get their planes' sides of its corners (slots
/// [`CELL_SLOTS`]).
pub(crate) fn prepare<'a>(pieces: &'a [Piece], cell: Option<&Aabb>) -> Vec<Prep<'a>> {
    let cell_corners = cell.map(Aabb::corners);
    prepare_with(pieces, |_, tri, sides| {
        let corners = cell_corners.as_ref()?;
        for (side, &c) in sides.iter_mut().zip(corners) {
            *side = tri.side(c) as i8;
        }
        Some(())
    })
}

/// The magnitude given to a corner whose sign was derived from crossing
/// parities (`octree/parity.rs`) rather than sampled: the smallest
/// positive normal `f64`, so every Lipschitz argument on it (a face or a
/// cell proved free of surface by its corners' distances) fails and the
/// pieces decide instead.
pub(crate) const SIGN_ONLY: f64 = f64::MIN_POSITIVE;

/// Whether the lattice edge `a -> b` along `axis` crosses the prepared
/// triangle `tri` (box `bbox`) whose plane has the sides `sides` of its
/// ends: the plane's sides first (computed once per lattice point; the
/// common answer is no crossing), then the edge's line against the
/// triangle's box across the axis (exact comparisons: the line meets the
/// triangle only inside that rectangle), then the exact test. `None` when
/// unresolved. E and the sign derivation both count with it, so they
/// count alike.
pub(crate) fn axis_edge_crosses(
    tri: &CrossingTriangle,
    bbox: &Aabb,
    sides: [i8; 2],
    a: DVec3,
    b: DVec3,
    axis: usize,
) -> Option<bool> {
    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
    let [si, sj] = sides;
    if si * sj > 0
        || a[u] < bbox.min[u]
        || a[u] > bbox.max[u]
        || a[v] < bbox.min[v]
        || a[v] > bbox.max[v]
    {
        return Some(false);
    }
    tri.crosses_axis_with_sides(a, b, axis, f64::from(si), f64::from(sj))
}

/// The distinct pieces of a group of eight siblings with their masks (bit
/// `c`: the piece may meet octant `c`), the triangles in world coordinates
/// with their planes' sides of the lattice points of the octants they may
/// meet (`lattice`: the group's 3 x 3 x 3 points, slots of
/// [`group_slots`]).
pub(crate) fn prepare_group<'a>(
    pieces: &'a [Piece],
    masks: &[u8],
    lattice: &[DVec3; 27],
) -> Vec<Prep<'a>> {
    // The lattice points of each octant's corners, as a mask.
    let corners: [u32; 8] =
        std::array::from_fn(|c| group_slots(c).iter().fold(0, |a, &g| a | 1 << g));
    prepare_with(pieces, |k, tri, sides| {
        let mut need = 0u32;
        for (c, &points) in corners.iter().enumerate() {
            if masks[k] >> c & 1 == 1 {
                need |= points;
            }
        }
        while need != 0 {
            let g = need.trailing_zeros() as usize;
            need &= need - 1;
            sides[g] = tri.side(lattice[g]) as i8;
        }
        Some(())
    })
}

/// [`prepare`] with `sides(k, triangle, out)` filling the sides of piece
/// `k`'s plane (a triangle in world coordinates), or `None` for none.
fn prepare_with<'a>(
    pieces: &'a [Piece],
    sides: impl Fn(usize, &CrossingTriangle, &mut [i8; 27]) -> Option<()>,
) -> Vec<Prep<'a>> {
    pieces
        .iter()
        .enumerate()
        .map(|(k, piece)| match &piece.surface {
            PieceSurface::Triangle(t) => {
                let m = &piece.to_local;
                let identity = *m == DAffine3::IDENTITY;
                let nl = (t[1] - t[0]).cross(t[2] - t[0]);
                // In world coordinates (a mesh's own triangles) the plane is
                // the local one, exactly.
                let (mut n, mut d) = if identity {
                    (nl, nl.dot(t[0]))
                } else {
                    (m.matrix3.transpose() * nl, nl.dot(t[0] - m.translation))
                };
                if piece.flipped {
                    n = -n;
                    d = -d;
                }
                let world = if identity {
                    *t
                } else {
                    let inv = m.inverse();
                    t.map(|p| inv.transform_point3(p))
                };
                let corners = identity
                    .then(|| {
                        let tri = CrossingTriangle::new(t);
                        let mut out = [0i8; 27];
                        sides(k, &tri, &mut out).map(|()| (tri, out))
                    })
                    .flatten();
                Prep::Tri {
                    piece,
                    bbox: Aabb::from_points(&world),
                    world,
                    n,
                    d,
                    local: *t,
                    corners,
                }
            }
            PieceSurface::Algebraic(poly) => Prep::Alg { piece, poly },
            // `PieceSurface` is non-exhaustive: an unknown kind of piece
            // can be neither counted nor bounded.
            _ => Prep::Unknown { piece },
        })
        .collect()
}

impl Prep<'_> {
    fn piece(&self) -> &Piece {
        match self {
            Prep::Tri { piece, .. } | Prep::Alg { piece, .. } | Prep::Unknown { piece } => piece,
        }
    }

    /// Whether the piece may meet the (possibly flat) world box `b`, with
    /// `b`'s padding for rounding: see [`FaceBox`].
    fn meets(&self, b: &FaceBox) -> bool {
        let FaceBox {
            b,
            padded: bp,
            pad,
            flat,
        } = *b;
        match self {
            Prep::Tri { world, bbox, .. } => {
                if !bbox.intersects(&bp) {
                    return false;
                }
                match flat {
                    Some(axis) => triangle_meets_rect(world, axis, &b, pad),
                    None => triangle_box_overlap(world, &bp),
                }
            }
            Prep::Alg { piece, poly } => {
                poly.terms().is_empty()
                    || poly
                        .interval(&local_box(&piece.to_local, &b))
                        .contains_zero()
            }
            Prep::Unknown { .. } => true,
        }
    }

    /// The parameter along the world segment `a -> b` where it meets the
    /// plane of this triangle piece (computed in the piece's frame, as the
    /// mesh distance field's `crossing_point` does), if it is finite and
    /// in `[0, 1]`; `None` for other pieces.
    pub(crate) fn crossing_parameter(&self, a: DVec3, b: DVec3) -> Option<f64> {
        let Prep::Tri { piece, local, .. } = self else {
            return None;
        };
        let m = &piece.to_local;
        let (la, lb) = if *m == DAffine3::IDENTITY {
            (a, b)
        } else {
            (m.transform_point3(a), m.transform_point3(b))
        };
        let n = (local[1] - local[0]).cross(local[2] - local[0]);
        let (sa, sb) = (n.dot(la - local[0]), n.dot(lb - local[0]));
        let s = sa / (sa - sb);
        (s.is_finite() && (0.0..=1.0).contains(&s)).then_some(s)
    }

    /// Certified brackets `[t0, t1]` (parameters along the world segment
    /// `a -> b`) of this piece's crossings, or `None` if they cannot be
    /// certified.
    fn brackets(&self, a: DVec3, b: DVec3) -> Option<Vec<[f64; 2]>> {
        let m = &self.piece().to_local;
        let (la, lb) = (m.transform_point3(a), m.transform_point3(b));
        match self {
            Prep::Tri { piece, local, .. } => match piece.count_crossings(a, b) {
                RootCount::Exact(0) => Some(Vec::new()),
                RootCount::Exact(_) => {
                    let nl = (local[1] - local[0]).cross(local[2] - local[0]);
                    let (sa, sb) = (nl.dot(la - local[0]), nl.dot(lb - local[0]));
                    let t = sa / (sa - sb);
                    // The rounding of `t` is a few ulps of the ratio (with a
                    // generous factor); keeping brackets this narrow
                    // separates the two crossings of a thin fin.
                    let hw = 1e-12 + 16.0 * f64::EPSILON * (sa.abs() + sb.abs()) / (sa - sb).abs();
                    if !t.is_finite() || !hw.is_finite() {
                        return None;
                    }
                    Some(vec![[(t - hw).max(0.0), (t + hw).min(1.0)]])
                }
                _ => None,
            },
            Prep::Alg { poly, .. } => {
                let up = poly.restrict(la, lb);
                let mut out = up.isolate_roots()?;
                for br in &mut out {
                    // Refine while the interval signs stay certain: the
                    // bracket holds exactly one simple root.
                    let s0 = up.eval(br[0]);
                    if !(s0.is_positive() || s0.is_negative()) {
                        continue;
                    }
                    for _ in 0..40 {
                        if br[1] - br[0] < 1e-9 {
                            break;
                        }
                        let mid = 0.5 * (br[0] + br[1]);
                        let v = up.eval(mid);
                        if v.is_positive() == s0.is_positive() && !v.contains_zero() {
                            br[0] = mid;
                        } else if !v.contains_zero() {
                            br[1] = mid;
                        } else {
                            break;
                        }
                    }
                }
                Some(out)
            }
            Prep::Unknown { .. } => None,
        }
    }

    /// Whether every ray from `p` crosses this piece inside the world box
    /// `b` from the solid's inside to its outside (`inside == true`) or the
    /// other way. Triangles are handled by the LP; this is the certificate
    /// for algebraic pieces.
    fn radial_ok(&self, p: DVec3, inside: bool, b: &Aabb) -> bool {
        let (piece, poly) = match self {
            Prep::Tri { .. } => return true,
            Prep::Unknown { .. } => return false,
            Prep::Alg { piece, poly } => (piece, poly),
        };
        if poly.terms().is_empty() {
            return false;
        }
        let q = piece.to_local.transform_point3(p);
        let want_positive = inside != piece.flipped;
        radial_rec(poly, q, &local_box(&piece.to_local, b), want_positive, 0)
    }

    /// A linearization of an algebraic piece at `c` (the LP's guidance; the
    /// certificate is [`Prep::radial_ok`]): `n . x <= d`, or `None` where
    /// the gradient vanishes.
    fn tangent(&self, c: DVec3) -> Option<(DVec3, f64)> {
        match self {
            Prep::Tri { n, d, .. } => Some((*n, *d)),
            Prep::Alg { piece, poly } => {
                let m = &piece.to_local;
                let y = m.transform_point3(c);
                let s = if piece.flipped { -1.0 } else { 1.0 };
                let g = s * poly.value(y);
                let n = s * (m.matrix3.transpose() * poly.gradient(y));
                (n.length() > 0.0 && n.is_finite() && g.is_finite()).then(|| (n, n.dot(c) - g))
            }
            Prep::Unknown { .. } => None,
        }
    }
}

/// Whether the triangle `t` may meet the flat box `b` (zero extent along
/// `axis`), padded by `pad`: the triangle's section by the plane is a
/// segment, clipped against the rectangle (Liang-Barsky). Conservative: a
/// nearly coplanar triangle, or any doubt from rounding within `pad`,
/// answers `true`.
fn triangle_meets_rect(t: &[DVec3; 3], axis: usize, b: &Aabb, pad: f64) -> bool {
    let c = b.min[axis];
    let d = t.map(|p| p[axis] - c);
    if d.iter().all(|&x| x > pad) || d.iter().all(|&x| x < -pad) {
        return false;
    }
    if d.iter().all(|&x| x.abs() <= pad) {
        return true;
    }
    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
    // Points where the edges cross the plane (or vertices on it).
    let mut pts: [DVec2; 3] = [DVec2::ZERO; 3];
    let mut n = 0;
    for i in 0..3 {
        let (j, a, bq) = ((i + 1) % 3, t[i], t[(i + 1) % 3]);
        let (da, db) = (d[i], d[j]);
        if da.abs() <= pad {
            if n < 3 {
                pts[n] = DVec2::new(a[u], a[v]);
                n += 1;
            }
        } else if (da > 0.0) != (db > 0.0) && db.abs() > pad {
            let s = da / (da - db);
            let p = a.lerp(bq, s);
            if n < 3 {
                pts[n] = DVec2::new(p[u], p[v]);
                n += 1;
            }
        }
    }
    if n == 0 {
        return true;
    }
    let lo = DVec2::new(b.min[u], b.min[v]) - DVec2::splat(pad);
    let hi = DVec2::new(b.max[u], b.max[v]) + DVec2::splat(pad);
    // The section lies in the hull of the points found: clip each pair.
    let clip = |p: DVec2, q: DVec2| {
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let dlt = q - p;
        for k in 0..2 {
            for (num, den) in [(p[k] - lo[k], -dlt[k]), (hi[k] - p[k], dlt[k])] {
                if den == 0.0 {
                    if num < 0.0 {
                        return false;
                    }
                } else {
                    let r = num / den;
                    if den < 0.0 {
                        t0 = t0.max(r);
                    } else {
                        t1 = t1.min(r);
                    }
                }
            }
        }
        t0 <= t1
    };
    (0..n).any(|i| (i..n).any(|j| clip(pts[i], pts[j])))
}

fn radial_rec(poly: &Poly3, q: DVec3, b: &Aabb, want_positive: bool, depth: u32) -> bool {
    if !poly.interval(b).contains_zero() {
        return true;
    }
    let r = poly.radial_interval_on_zero_set(q, b);
    if (want_positive && r.lo() > 0.0) || (!want_positive && r.hi() < 0.0) {
        return true;
    }
    if depth >= 3 {
        return false;
    }
    let c = b.center();
    b.corners()
        .iter()
        .all(|&k| radial_rec(poly, q, &Aabb::new(c, k), want_positive, depth + 1))
}

/// A segment that is an edge of the cell the pieces were prepared for.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CellEdge {
    /// Its ends as the cell's corners (cube numbering).
    pub ends: [usize; 2],
    /// Their slots in the pieces' sides ([`Prep::Tri`]).
    pub slots: [u8; 2],
    /// Whether [`EdgeCrossings::at`] is wanted.
    pub want_at: bool,
}

/// The surface crossings of one segment, as far as E certifies them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct EdgeCrossings {
    /// Exactly 0, 1 or 2; 2 only with equal end signs.
    pub count: u8,
    /// For two crossings: the parameter (along `a -> b`) of a point between
    /// them where the field has the other sign than the ends (a witness
    /// used to refine both roots).
    pub split: f64,
    /// For one crossing of a single triangle piece: its parameter along
    /// `a -> b`, the exact intersection of the segment with the triangle's
    /// plane (rounded once).
    pub at: Option<f64>,
}

/// E on the world segment `a -> b` with corner signs `neg_a`, `neg_b`: the
/// exact number of surface crossings if it is at most two, or `None` when
/// it is larger or cannot be certified. `edge` says which edge of the cell
/// the pieces were prepared for the segment is, if it is one: triangles
/// then use their planes' sides of the corners, computed once per cell.
///
/// Piece crossings are counted exactly; for a CSG field only those where
/// the whole field's enclosure on a certified bracket contains 0 can be
/// crossings of the result, so their number bounds the result's crossings
/// from above. One kept crossing with a sign change, or none without, is
/// exact. Two kept crossings with equal end signs are exactly two when the
/// field has the other sign at a point between their brackets (the sign
/// changes twice, and at most twice): the crossing pair of a sharp crease
/// cut by the edge.
pub(crate) fn edge_crossings(
    field: &dyn ScalarField,
    preps: &[&Prep<'_>],
    a: DVec3,
    b: DVec3,
    neg_a: bool,
    neg_b: bool,
    edge: Option<CellEdge>,
) -> Option<EdgeCrossings> {
    let ends = edge.map(|e| e.ends);
    let slots = edge.map(|e| e.slots.map(usize::from));
    let want_at = edge.is_some_and(|e| e.want_at);
    let seg = Aabb::new(a, b);
    let near = |p: &&Prep<'_>| match p {
        Prep::Tri { bbox, .. } => bbox.padded(1e-9 * seg.diagonal()).intersects(&seg),
        Prep::Alg { .. } | Prep::Unknown { .. } => true,
    };
    // Cell edges run along an axis, from corner `i` to corner `j`.
    let axis = ends.map_or(0, |[i, j]| (j ^ i).trailing_zeros() as usize);
    let mut raw = 0usize;
    let mut last = None;
    for &p in preps {
        if let (
            Prep::Tri {
                corners: Some((tri, sides)),
                bbox,
                ..
            },
            Some([i, j]),
        ) = (p, slots)
        {
            match axis_edge_crosses(tri, bbox, [sides[i], sides[j]], a, b, axis) {
                Some(true) => {
                    last = Some(p);
                    raw += 1;
                }
                Some(false) => {}
                None => return None,
            }
            continue;
        }
        if !near(&p) {
            continue;
        }
        match p {
            Prep::Unknown { .. } => return None,
            _ => match p.piece().count_crossings(a, b) {
                RootCount::Exact(n) => {
                    if n > 0 {
                        last = Some(p);
                    }
                    raw += n;
                }
                _ => return None,
            },
        }
    }
    let differ = u8::from(neg_a != neg_b);
    let single = EdgeCrossings {
        count: differ,
        split: 0.5,
        at: None,
    };
    if raw == usize::from(differ) {
        let at = match last {
            Some(p) if raw == 1 && want_at => p.crossing_parameter(a, b),
            _ => None,
        };
        return Some(EdgeCrossings { at, ..single });
    }
    if raw == 0 {
        // A sign change without any crossing: the corner signs and the
        // pieces disagree (rounding of the field); not certifiable here.
        return None;
    }
    // Keep only crossings where the whole field can vanish.
    let mut kept: [[f64; 2]; 2] = [[0.0; 2]; 2];
    let mut kept_piece = None;
    let mut n = 0usize;
    for p in preps.iter().copied().filter(near) {
        for [t0, t1] in p.brackets(a, b)? {
            let sub = Aabb::new(a.lerp(b, t0), a.lerp(b, t1));
            if field.interval(&sub).contains_zero() {
                if n == 2 {
                    return None;
                }
                kept[n] = [t0, t1];
                kept_piece = Some(p);
                n += 1;
            }
        }
    }
    if n == usize::from(differ) {
        // One kept crossing of a triangle with a sign change: the field's
        // crossing is in its bracket, which holds the triangle's.
        let at = match kept_piece {
            Some(p) if n == 1 && want_at => p.crossing_parameter(a, b),
            _ => None,
        };
        return Some(EdgeCrossings { at, ..single });
    }
    if n != 2 || differ == 1 {
        return None;
    }
    if kept[1][0] < kept[0][0] {
        kept.swap(0, 1);
    }
    if kept[0][1] >= kept[1][0] {
        return None;
    }
    let split = 0.5 * (kept[0][1] + kept[1][0]);
    let w = field.value(a.lerp(b, split));
    (w.is_finite() && w != 0.0 && (w < 0.0) != neg_a).then_some(EdgeCrossings {
        count: 2,
        split,
        at: None,
    })
}

/// [`edge_crossings`] for a segment on its own: fetches the pieces that
/// meet it. `None` without surface access or certification.
pub(crate) fn segment_crossings(
    field: &dyn ScalarField,
    a: DVec3,
    b: DVec3,
    neg_a: bool,
    neg_b: bool,
) -> Option<EdgeCrossings> {
    let mut pieces = Vec::new();
    if !field.pieces(&Aabb::new(a, b), &mut pieces) {
        return None;
    }
    let preps = prepare(&pieces, None);
    let refs: Vec<&Prep<'_>> = preps.iter().collect();
    edge_crossings(field, &refs, a, b, neg_a, neg_b, None)
}

/// The star test (F3 in 2D when `face_axis` is `Some`, C in 3D otherwise)
/// for the given pieces over the world box `b`, with the side of the star
/// point restricted to `required` (`Some(true)`: inside, i.e. negative).
/// Returns the side of the star point found (`true`: inside).
fn star_ok(
    preps: &[&Prep<'_>],
    b: &Aabb,
    face_axis: Option<usize>,
    required: Option<bool>,
    tau: f64,
) -> Option<bool> {
    // The constraint lists of every cell and face reuse one set of buffers
    // per thread (star_ok does not recurse): most cells have a handful of
    // pieces, and allocating them was a noticeable part of the criteria.
    thread_local! {
        static SCRATCH: std::cell::RefCell<StarScratch> = std::cell::RefCell::default();
    }
    SCRATCH.with(|s| star_ok_in(preps, b, face_axis, required, tau, &mut s.borrow_mut()))
}

/// The first step of [`star_ok`] for triangles alone, without its
/// buffers: whether a corner or the centre of `b` has slack above `tau`
/// from every triangle's plane on the first side allowed (inside unless
/// `required` says outside), with `star_ok`'s arithmetic. `Some(side)`
/// is then `star_ok`'s answer; `None` leaves the question to it.
fn star_fast(
    preps: &[&Prep<'_>],
    b: &Aabb,
    face_axis: Option<usize>,
    required: Option<bool>,
    tau: f64,
) -> Option<bool> {
    const MAX: usize = 8;
    if preps.len() > MAX {
        return None;
    }
    let inside = required.unwrap_or(true);
    let s = if inside { 1.0 } else { -1.0 };
    let c = b.center();
    let mut planes = [(DVec3::ZERO, 0.0); MAX];
    for (slot, p) in planes.iter_mut().zip(preps) {
        let Prep::Tri { n, d, .. } = p else {
            return None;
        };
        *slot = (*n, *d);
    }
    let planes = &planes[..preps.len()];
    let ok = match face_axis {
        Some(axis) => {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            // `HalfPlane::slack` with each normal's length computed once.
            let mut lines = [(DVec2::ZERO, 0.0, 0.0); MAX];
            for (l, &(n, d)) in lines.iter_mut().zip(planes) {
                let n2 = DVec2::new(n[u], n[v]);
                if n2.length() <= 1e-9 * n.length() {
                    return None;
                }
                let h = HalfPlane::new(n2 * s, (d - n[axis] * c[axis]) * s);
                *l = (h.normal, h.offset, h.normal.length());
            }
            let lines = &lines[..planes.len()];
            let ok = |p: &DVec3| {
                let q = DVec2::new(p[u], p[v]);
                lines
                    .iter()
                    .map(|&(n, o, len)| (o - n.dot(q)) / len)
                    .fold(f64::INFINITY, f64::min)
                    > tau
            };
            b.corners().iter().any(ok) || ok(&c)
        }
        None => {
            // `HalfSpace::slack` with each normal's length computed once.
            let mut spaces = [(DVec3::ZERO, 0.0, 0.0); MAX];
            for (h, &(n, d)) in spaces.iter_mut().zip(planes) {
                let hs = HalfSpace::new(n * s, d * s);
                *h = (hs.normal, hs.offset, hs.normal.length());
            }
            let spaces = &spaces[..planes.len()];
            let ok = |p: &DVec3| {
                spaces
                    .iter()
                    .map(|&(n, o, len)| (o - n.dot(*p)) / len)
                    .fold(f64::INFINITY, f64::min)
                    > tau
            };
            b.corners().iter().any(ok) || ok(&c)
        }
    };
    ok.then_some(inside)
}

/// Reusable constraint lists for [`star_ok`].
#[derive(Default)]
struct StarScratch {
    /// Tangent planes `n . x <= d` of the pieces that have one, and whether
    /// the piece is a triangle.
    planes: Vec<(DVec3, f64, bool)>,
    lines: Vec<HalfPlane>,
    spaces: Vec<HalfSpace>,
}

fn star_ok_in(
    preps: &[&Prep<'_>],
    b: &Aabb,
    face_axis: Option<usize>,
    required: Option<bool>,
    tau: f64,
    scratch: &mut StarScratch,
) -> Option<bool> {
    let c = b.center();
    let StarScratch {
        planes,
        lines,
        spaces,
    } = scratch;
    planes.clear();
    planes.extend(preps.iter().filter_map(|p| {
        p.tangent(c)
            .map(|(n, d)| (n, d, matches!(p, Prep::Tri { .. })))
    }));
    for inside in [true, false] {
        if required.is_some_and(|r| r != inside) {
            continue;
        }
        let s = if inside { 1.0 } else { -1.0 };
        let point = match face_axis {
            Some(axis) => {
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                lines.clear();
                let mut degenerate = false;
                for &(n, d, triangle) in planes.iter() {
                    let n2 = DVec2::new(n[u], n[v]);
                    if n2.length() <= 1e-9 * n.length() {
                        // A triangle (or tangent plane) parallel to the
                        // face: the section is not a curve. (The flag
                        // travels with the plane: pieces without a tangent
                        // plane are not in the list, so list positions are
                        // not piece positions.)
                        if triangle {
                            degenerate = true;
                        }
                        continue;
                    }
                    lines.push(HalfPlane::new(n2 * s, (d - n[axis] * c[axis]) * s));
                }
                if degenerate {
                    return None;
                }
                // Fast path: the face's corners and centre, checked directly
                // (2D distances to the lines), before the LP.
                let slack = |p: DVec3| {
                    lines
                        .iter()
                        .map(|l| l.slack(DVec2::new(p[u], p[v])))
                        .fold(f64::INFINITY, f64::min)
                };
                if let Some(p) = best_candidate(b, slack, tau) {
                    if preps.iter().all(|q| q.radial_ok(p, inside, b)) {
                        return Some(inside);
                    }
                }
                let lo = DVec2::new(b.min[u], b.min[v]);
                let hi = DVec2::new(b.max[u], b.max[v]);
                let Ok(m) = max_margin_2d(lines, lo, hi) else {
                    return None;
                };
                if !m.accepts(tau) {
                    continue;
                }
                let mut p = c;
                p[u] = m.point.x;
                p[v] = m.point.y;
                p
            }
            None => {
                spaces.clear();
                spaces.extend(planes.iter().map(|&(n, d, _)| HalfSpace::new(n * s, d * s)));
                let slack = |p: DVec3| {
                    spaces
                        .iter()
                        .map(|h| h.slack(p))
                        .fold(f64::INFINITY, f64::min)
                };
                if let Some(p) = best_candidate(b, slack, tau) {
                    if preps.iter().all(|q| q.radial_ok(p, inside, b)) {
                        return Some(inside);
                    }
                }
                let Ok(m) = max_margin_3d(spaces, b.min, b.max) else {
                    return None;
                };
                if !m.accepts(tau) {
                    continue;
                }
                m.point
            }
        };
        if preps.iter().all(|p| p.radial_ok(point, inside, b)) {
            return Some(inside);
        }
    }
    None
}

/// The corner or centre of `b` with the largest slack, if it exceeds `tau`:
/// for the common nearly flat surface section one of them is a star point,
/// and checking nine points is much cheaper than the LP.
fn best_candidate(b: &Aabb, slack: impl Fn(DVec3) -> f64, tau: f64) -> Option<DVec3> {
    let mut best = (f64::NEG_INFINITY, b.center());
    for p in b.corners().into_iter().chain([b.center()]) {
        let m = slack(p);
        if m > best.0 {
            best = (m, p);
        }
    }
    (best.0 > tau).then_some(best.1)
}

/// What the criteria proved about a certified cell that the extraction
/// needs beyond the corner signs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct CellInfo {
    /// Bit `e`: edge `e` (cube numbering) crosses the surface twice (its
    /// ends have equal signs).
    pub doubles: u16,
    /// Bit `f`: face `f` has four or more crossings, so its pairing depends
    /// on the star point's side (`face_neg`).
    pub multi: u8,
    /// Bit `f`: the star point of face `f` is inside (its negative part is
    /// connected); read for the faces in `multi`.
    pub face_neg: u8,
    /// Whether the surface meets the cell (some edge has a crossing).
    pub surface: bool,
    /// The corner signs (bit `c`: corner `c` negative).
    pub case: u8,
    /// For the edges from the lowest corner along x, y and z (edges 0, 4
    /// and 8): the parameter of their crossing where it is one triangle's
    /// ([`EdgeCrossings::at`]), or for an edge crossed twice the point
    /// between the crossings ([`EdgeCrossings::split`]). Each lattice edge
    /// is the lowest-corner edge of one cell of its size, so each is
    /// computed once, and the extraction places the vertices with it.
    pub at: [Option<EdgeMark>; 3],
}

/// What E found on a lattice edge that places its vertices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum EdgeMark {
    /// The parameter of its one crossing, a single triangle's.
    Crossing(f64),
    /// Crossed twice: the parameter of a point between the crossings, of
    /// the other sign than the ends.
    Split(f64),
}

/// E's and F's answers on the lattice edges and faces of a group of eight
/// sibling cells (slots by axis and lower lattice point of the group's
/// 3x3x3 lattice), so each is computed by the first cell that has it.
pub(crate) struct Shared {
    edges: [Option<Option<EdgeCrossings>>; 81],
    faces: [Option<FaceAnswer>; 81],
}

impl Shared {
    /// The slot of the lattice edge along (or face normal to) `axis` at
    /// the group's lattice point `lo`.
    #[inline]
    fn index(axis: usize, lo: GroupSlot) -> usize {
        axis * 27 + lo.index()
    }
    /// Records E's answer on the group's lattice edge along `axis` from
    /// `lo`, as E would find it for a cell that has it.
    pub(crate) fn set_edge(&mut self, axis: usize, lo: GroupSlot, x: EdgeCrossings) {
        self.edges[Shared::index(axis, lo)] = Some(Some(x));
    }
}

impl Default for Shared {
    fn default() -> Self {
        Shared {
            edges: [None; 81],
            faces: [None; 81],
        }
    }
}

/// F's answer on one face.
#[derive(Clone, Copy, Debug, PartialEq)]
enum FaceAnswer {
    /// No surface meets the face.
    Free,
    /// F fails.
    Fail,
    /// F holds, with the star point's side (inside or not).
    Star(bool),
}

/// F on the face `(axis, side)` of the cell `b`: its corners `cs` and the
/// number of crossings on its edges.
#[allow(clippy::too_many_arguments)]
fn face_answer<'p>(
    field: &dyn ScalarField,
    preps: &[&'p Prep<'p>],
    slots: &[u8; 8],
    b: &Aabb,
    vals: &[f64; 8],
    neg: &[bool; 8],
    cs: [usize; 4],
    crossings: u8,
    axis: usize,
    side: usize,
    lipschitz: Option<f64>,
    scale: f64,
    tau: f64,
    touching: &mut Vec<&'p Prep<'p>>,
) -> FaceAnswer {
    let mut fb = *b;
    if side == 0 {
        fb.max[axis] = b.min[axis];
    } else {
        fb.min[axis] = b.max[axis];
    }
    // The face is free of surface if its corners prove it (Lipschitz
    // fields: every |value| above L times the face's half-diagonal) or,
    // for other fields, if the interval excludes 0.
    let free = match lipschitz {
        Some(l) => {
            let reach = l * 0.5 * fb.diagonal() * (1.0 + 1e-9) + 1e-12 * scale;
            crossings == 0 && cs.iter().all(|&c| vals[c].abs() > reach)
        }
        None => !field.interval(&fb).contains_zero(),
    };
    if free {
        return if crossings > 0 {
            FaceAnswer::Fail
        } else {
            FaceAnswer::Free
        };
    }
    touching.clear();
    let face = FaceBox::new(fb);
    touching.extend(preps.iter().copied().filter(|p| {
        // A triangle whose plane has all four corners of the face strictly
        // on one side cannot meet it.
        if let Prep::Tri {
            corners: Some((_, sides)),
            ..
        } = p
        {
            let side = |c: usize| sides[usize::from(slots[c])];
            let s0 = side(cs[0]);
            if s0 != 0 && cs[1..].iter().all(|&c| side(c) == s0) {
                return false;
            }
        }
        p.meets(&face)
    }));
    if touching.is_empty() {
        return if crossings == 0 {
            FaceAnswer::Free
        } else {
            FaceAnswer::Fail
        };
    }
    // F3, and F2 for a face without crossings: a star point whose sign is
    // the corners' proves that no surface meets the face (every ray from it
    // ends on the face boundary with its own sign, so it crosses the
    // surface an even number of times, at most once). With crossings, the
    // star point's side fixes how they pair up (F1): the parts of the
    // boundary of the other sign are cut off one by one, the part of its
    // own sign is connected.
    let required = (crossings == 0).then_some(neg[cs[0]]);
    match star_fast(touching, &fb, Some(axis), required, tau)
        .or_else(|| star_ok(touching, &fb, Some(axis), required, tau))
    {
        Some(inside) => FaceAnswer::Star(inside),
        // Last resort for a face without crossings: the field's own
        // enclosure may still exclude 0 there (one more evaluation for a
        // mesh, so it is not the first test).
        None if crossings == 0 && lipschitz.is_some() && !field.interval(&fb).contains_zero() => {
            FaceAnswer::Free
        }
        None => FaceAnswer::Fail,
    }
}

/// Runs E, F and C on the cell `b` with corner values `vals` (cube
/// numbering of `tp_mc::cube`) and the prepared pieces meeting it, whose
/// sides of the cell's corners are in `slots` ([`CELL_SLOTS`] for pieces
/// prepared for the cell, [`group_slots`] for its group's). Returns what the extraction needs, or the first criterion that fails.
pub(crate) fn check_cell(
    field: &dyn ScalarField,
    preps: &[&Prep<'_>],
    slots: &[u8; 8],
    b: &Aabb,
    vals: &[f64; 8],
    mut shared: Option<(&mut Shared, Corner)>,
) -> Result<CellInfo, Criterion> {
    use tp_mc::cube::{EDGES, FACES, FACE_EDGES};
    // Corner `c` of the octant `o` of the group's 3x3x3 lattice as a slot
    // index, with an axis.
    let slot = |o: Corner, c: usize, axis: usize| {
        Shared::index(axis, GroupSlot::of_corner(o, Corner::new(c)))
    };
    let corner = |c: usize| Corner::new(c).of_box(b);
    let neg: [bool; 8] = std::array::from_fn(|c| vals[c] < 0.0);
    let case = (0..8).fold(0u8, |acc, c| acc | u8::from(neg[c]) << c);
    if vals.iter().any(|&v| v == 0.0 || !v.is_finite()) {
        return Err(Criterion::Edge);
    }
    // E on the twelve edges: exact counts, at most two.
    let mut counts = [0u8; 12];
    let mut info = CellInfo {
        case,
        ..CellInfo::default()
    };
    for e in 0..12 {
        let [lo, hi] = EDGES[e].map(usize::from);
        let compute = |want_at| {
            edge_crossings(
                field,
                preps,
                corner(lo),
                corner(hi),
                neg[lo],
                neg[hi],
                Some(CellEdge {
                    ends: [lo, hi],
                    slots: [slots[lo], slots[hi]],
                    want_at,
                }),
            )
        };
        // A sibling that has this edge too computed it already (the same
        // triangles meet it: both lists hold every one that does).
        let x = match shared.as_mut() {
            Some((sh, o)) => {
                let k = slot(*o, lo, e / 4);
                *sh.edges[k].get_or_insert_with(|| compute(true))
            }
            None => compute(e % 4 == 0),
        }
        .ok_or(Criterion::Edge)?;
        counts[e] = x.count;
        if e % 4 == 0 {
            info.at[e / 4] = match x.count {
                2 => Some(EdgeMark::Split(x.split)),
                _ => x.at.map(EdgeMark::Crossing),
            };
        }
        if x.count == 2 {
            info.doubles |= 1 << e;
        }
    }
    info.surface = counts.iter().any(|&c| c > 0);
    let scale = b.min.abs().max(b.max.abs()).max_element();
    let tau = 1e-9 * b.size().max_element() + 1e-13 * scale;
    let lipschitz = field.lipschitz().filter(|l| l.is_finite() && *l >= 0.0);
    // F on the six faces.
    let mut touching: Vec<&Prep<'_>> = Vec::with_capacity(preps.len());
    let mut face_neg = [false; 6];
    for f in 0..6 {
        let cs = FACES[f].map(usize::from);
        let crossings: u8 = FACE_EDGES[f].iter().map(|&e| counts[usize::from(e)]).sum();
        let (axis, side) = (f / 2, f % 2);
        let mut face = || {
            face_answer(
                field,
                preps,
                slots,
                b,
                vals,
                &neg,
                cs,
                crossings,
                axis,
                side,
                lipschitz,
                scale,
                tau,
                &mut touching,
            )
        };
        // The sibling on the other side of an inner face of the group
        // answered it already (the same corners, crossings and pieces).
        let answer = match shared.as_mut() {
            Some((sh, o)) => {
                let k = slot(*o, side << axis, axis);
                *sh.faces[k].get_or_insert_with(face)
            }
            None => face(),
        };
        match answer {
            FaceAnswer::Free => continue,
            FaceAnswer::Fail => return Err(Criterion::Face),
            FaceAnswer::Star(inside) => face_neg[f] = inside,
        }
        if crossings >= 4 {
            info.multi |= 1 << f;
            info.face_neg |= u8::from(face_neg[f]) << f;
        }
    }
    // C: a star point on a side whose opposite part of the cell boundary is
    // a union of disks, one per boundary loop (the surface in the cell is
    // then homeomorphic to that part: one disk per loop).
    let disks =
        [true, false].map(|inside| boundary_is_disks_memo(&neg, &counts, &face_neg, inside));
    let required = match disks {
        [false, false] => return Err(Criterion::Cell),
        [true, true] => None,
        [inside, _] => Some(inside),
    };
    if star_fast(preps, b, None, required, tau)
        .or_else(|| star_ok(preps, b, None, required, tau))
        .is_none()
    {
        return Err(Criterion::Cell);
    }
    Ok(info)
}

/// The chords of one face: its crossings listed counter-clockwise seen
/// from outside, `neg_after(i)` the sign of the boundary just after
/// crossing `i`, `star_neg` the side of the face's star point. Every
/// boundary arc of the other side than the star point is cut off by a
/// chord joining its ends. Chords run from the crossing where the walk
/// enters the negative part to the one where it leaves it, so the positive
/// part is on their left seen from outside (the Marching Cubes tables'
/// orientation, `tp_mc::cube`).
pub(crate) fn face_chords(
    n: usize,
    neg_after: impl Fn(usize) -> bool,
    star_neg: bool,
    mut chord: impl FnMut(usize, usize),
) {
    for i in 0..n {
        let a = neg_after(i);
        if a != star_neg {
            let j = (i + 1) % n;
            if a {
                chord(i, j);
            } else {
                chord(j, i);
            }
        }
    }
}

/// Whether the part of the cell boundary on the other side than a star
/// point on side `inside` is a union of disks, one per boundary loop of
/// the surface, given the corner signs, the edge crossing counts and the
/// face star points' sides.
///
/// The part lies on a sphere, so each of its components is a sphere with
/// `b_i >= 1` holes and Euler characteristic `2 - b_i`; all are disks iff
/// the Euler characteristic of the part equals the number of loops. The
/// characteristic is counted on the cell complex of the boundary: corners
/// and crossings, edge segments and face chords, face regions (a face cut
/// by `k` chords has one region on its star point's side and `k` on the
/// other). This subsumes Marching Cubes' sign rule: without crossings the
/// star point must have the corners' sign (no hidden bubble), and in the
/// body-diagonal case the majority sign.
/// [`boundary_is_disks`], remembered for the common cells whose edges
/// cross at most once: the answer then depends only on the corner signs,
/// the star sides of the faces with four crossings and `inside` (2^15
/// cases, filled in as they occur).
fn boundary_is_disks_memo(
    neg: &[bool; 8],
    counts: &[u8; 12],
    face_neg: &[bool; 6],
    inside: bool,
) -> bool {
    use std::sync::atomic::{AtomicU8, Ordering};
    use tp_mc::cube::FACE_EDGES;
    // 0: not known yet, 1: false, 2: true.
    static MEMO: [AtomicU8; 1 << 15] = [const { AtomicU8::new(0) }; 1 << 15];
    if counts.iter().any(|&c| c > 1) {
        return boundary_is_disks(neg, counts, face_neg, inside);
    }
    let case = (0..8).fold(0usize, |acc, c| acc | usize::from(neg[c]) << c);
    let multi = (0..6).fold(0usize, |acc, f| {
        let k: u8 = FACE_EDGES[f].iter().map(|&e| counts[usize::from(e)]).sum();
        acc | usize::from(k >= 4 && face_neg[f]) << f
    });
    let key = case | multi << 8 | usize::from(inside) << 14;
    match MEMO[key].load(Ordering::Relaxed) {
        0 => {
            let r = boundary_is_disks(neg, counts, face_neg, inside);
            MEMO[key].store(1 + u8::from(r), Ordering::Relaxed);
            r
        }
        m => m == 2,
    }
}

pub(crate) fn boundary_is_disks(
    neg: &[bool; 8],
    counts: &[u8; 12],
    face_neg: &[bool; 6],
    inside: bool,
) -> bool {
    use tp_mc::cube::{EDGES, FACES, FACE_EDGES};
    // The part's side: negative iff the star point is outside.
    let part_neg = !inside;
    let mut base = [0usize; 13];
    for e in 0..12 {
        base[e + 1] = base[e] + usize::from(counts[e]);
    }
    let crossings = base[12];
    let mut v = crossings + neg.iter().filter(|&&n| n == part_neg).count();
    let mut edges = 0usize;
    for e in 0..12 {
        let lo = neg[usize::from(EDGES[e][0])];
        // Segments alternate in sign starting with the lower corner's.
        edges += (0..=usize::from(counts[e]))
            .filter(|&k| (lo != (k % 2 == 1)) == part_neg)
            .count();
    }
    let mut faces = 0usize;
    let mut parent: [u8; 24] = std::array::from_fn(|i| i as u8);
    fn find(p: &mut [u8], mut x: u8) -> u8 {
        while p[usize::from(x)] != x {
            p[usize::from(x)] = p[usize::from(p[usize::from(x)])];
            x = p[usize::from(x)];
        }
        x
    }
    // At most two crossings per edge: 24 on the cell, 8 on a face.
    let (mut ids, mut after) = ([0u8; 8], [false; 8]);
    for f in 0..6 {
        let mut n = 0;
        for i in 0..4 {
            let c = usize::from(FACES[f][i]);
            let e = usize::from(FACE_EDGES[f][i]);
            let k = usize::from(counts[e]);
            let forward = usize::from(EDGES[e][0]) == c;
            for j in 0..k {
                let idx = if forward { j } else { k - 1 - j };
                ids[n] = (base[e] + idx) as u8;
                after[n] = neg[c] != (j % 2 == 0);
                n += 1;
            }
        }
        let k = n / 2;
        edges += k;
        faces += if k == 0 {
            usize::from(neg[usize::from(FACES[f][0])] == part_neg)
        } else if face_neg[f] == part_neg {
            1
        } else {
            k
        };
        face_chords(
            n,
            |i| after[i],
            face_neg[f],
            |i, j| {
                let (a, b) = (find(&mut parent, ids[i]), find(&mut parent, ids[j]));
                parent[usize::from(a)] = b;
            },
        );
    }
    let loops = (0..crossings as u8)
        .filter(|&x| find(&mut parent, x) == x)
        .count();
    v += faces;
    v == edges + loops
}

#[cfg(test)]
mod tests {
    use super::{
        boundary_is_disks, check_cell, group_slots, prepare, prepare_group, CellInfo, CELL_SLOTS,
    };
    use crate::Criterion;
    use std::sync::Arc;
    use tp_field::{
        Aabb, Cylinder, DQuat, DVec3, Field, ScalarField, Similarity, Sphere, Transformed, Union,
    };

    fn ball(c: DVec3, r: f64) -> Field {
        Arc::new(Transformed::new(Sphere { radius: r }, Similarity::translation(c)).unwrap())
    }

    /// Runs the criteria on the cell `b` of `field`.
    fn check(field: &dyn ScalarField, b: &Aabb) -> Result<(), Criterion> {
        let mut pieces = Vec::new();
        assert!(field.pieces(b, &mut pieces));
        let vals = b.corners().map(|p| field.value(p));
        let preps = prepare(&pieces, None);
        let refs: Vec<_> = preps.iter().collect();
        check_cell(field, &refs, &CELL_SLOTS, b, &vals, None).map(|_| ())
    }

    /// The extraction data of a certified cell.
    fn info(field: &dyn ScalarField, b: &Aabb) -> Result<CellInfo, Criterion> {
        let mut pieces = Vec::new();
        assert!(field.pieces(b, &mut pieces));
        let vals = b.corners().map(|p| field.value(p));
        let preps = prepare(&pieces, None);
        let refs: Vec<_> = preps.iter().collect();
        check_cell(field, &refs, &CELL_SLOTS, b, &vals, None)
    }

    /// Eight siblings sharing their answers on common edges and faces get
    /// exactly the answers each gets alone (mesh cells near the surface of
    /// all sizes, most certified, some failing), and sharing happens; and
    /// with their pieces prepared once for the group (each listed once
    /// with the octants it may meet, sides of the group's lattice points)
    /// the same answers again.
    #[test]
    fn siblings_sharing_edges_and_faces_get_their_own_answers() {
        let mesh = tp_field::shapes::torus(1.0, 0.35, 48, 24);
        let sdf = tp_field::MeshSdf::new(&mesh).unwrap();
        let mut rng = tp_field::testing::Rng::new(3);
        let (mut certified, mut failed, mut reused, mut multi) = (0, 0, 0, 0);
        let domain = Aabb::new(DVec3::new(-1.5, -1.5, -0.5), DVec3::new(1.5, 1.5, 0.5));
        while certified + failed < 800 {
            let c = rng.point_in(&domain);
            if sdf.value(c).abs() > 0.05 {
                continue;
            }
            let h = 10f64.powf(rng.range(-2.5, 0.0));
            let min = c - DVec3::splat(h);
            // The group's lattice, and its cells' boxes from it.
            let lattice: [DVec3; 27] = std::array::from_fn(|g| {
                let g = [g % 3, g / 3 % 3, g / 9].map(|x| x as f64);
                min + DVec3::from_array(g) * h
            });
            let cell = |k: usize| {
                let o = (k & 1) + 3 * (k >> 1 & 1) + 9 * (k >> 2 & 1);
                Aabb::new(lattice[o], lattice[o + 13])
            };
            let octants: [Aabb; 8] = std::array::from_fn(cell);
            let (mut all, mut masks) = (Vec::new(), Vec::new());
            let parent = Aabb::new(lattice[0], lattice[26]);
            assert_eq!(
                sdf.pieces_of_octants_masked(&parent, &octants, &mut all, &mut masks),
                [true; 8]
            );
            multi += masks.iter().filter(|m| m.count_ones() > 1).count();
            let group = prepare_group(&all, &masks, &lattice);
            let (mut shared, mut shared_group) =
                (super::Shared::default(), super::Shared::default());
            for k in 0..8 {
                let b = cell(k);
                let mut pieces = Vec::new();
                assert!(sdf.pieces(&b, &mut pieces));
                let preps = prepare(&pieces, Some(&b));
                let refs: Vec<_> = preps.iter().collect();
                let vals = b.corners().map(|p| sdf.value(p));
                let before = shared.edges.iter().flatten().count();
                let o = crate::octree::lattice::Corner::new(k);
                let with = check_cell(&sdf, &refs, &CELL_SLOTS, &b, &vals, Some((&mut shared, o)));
                let alone = check_cell(&sdf, &refs, &CELL_SLOTS, &b, &vals, None);
                assert_eq!(with, alone, "cell {k} of {min} size {h}");
                let mine: Vec<_> = group
                    .iter()
                    .zip(&masks)
                    .filter(|(_, &m)| m >> k & 1 == 1)
                    .map(|(p, _)| p)
                    .collect();
                let slots = group_slots(k);
                let grouped =
                    check_cell(&sdf, &mine, &slots, &b, &vals, Some((&mut shared_group, o)));
                assert_eq!(
                    grouped, alone,
                    "cell {k} of {min} size {h}, prepared for the group"
                );
                let computed = shared.edges.iter().flatten().count() - before;
                if with.is_ok() {
                    certified += 1;
                    reused += 12 - computed;
                } else {
                    failed += 1;
                }
            }
        }
        assert!(
            failed > 0 && certified > 400,
            "{certified} certified, {failed} failed"
        );
        assert!(reused > certified, "{reused} edges reused");
        assert!(multi > 1000, "{multi} pieces shared by octants");
    }

    fn cube(min: DVec3, size: f64) -> Aabb {
        Aabb::new(min, min + DVec3::splat(size))
    }

    /// A triangle lying flat in a face makes the face test fail even when
    /// it comes after a piece without a tangent plane at the face's centre
    /// (a quadric centred there), which drops out of the constraint list.
    #[test]
    fn face_test_sees_a_flat_triangle_after_a_piece_without_tangent() {
        use tp_field::{DAffine3, Piece, PieceSurface, Poly3};
        let face = Aabb::new(DVec3::ZERO, DVec3::new(1.0, 1.0, 0.0));
        let quadric = Poly3::quadric(
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            DVec3::new(-1.0, -1.0, 0.0),
            0.5 - 0.01,
        );
        let c = face.center();
        assert!(quadric.gradient(c).length() < 1e-12);
        let piece = |surface| Piece {
            surface,
            to_local: DAffine3::IDENTITY,
            flipped: false,
        };
        let flat = [
            DVec3::new(0.2, 0.2, 0.0),
            DVec3::new(0.8, 0.2, 0.0),
            DVec3::new(0.2, 0.8, 0.0),
        ];
        let pieces = [
            piece(PieceSurface::Algebraic(quadric)),
            piece(PieceSurface::Triangle(flat)),
        ];
        let preps = prepare(&pieces, None);
        let refs: Vec<_> = preps.iter().collect();
        assert_eq!(super::star_ok(&refs, &face, Some(2), None, 1e-9), None);
        // The triangle alone fails too.
        assert_eq!(super::star_ok(&refs[1..], &face, Some(2), None, 1e-9), None);
    }

    #[test]
    fn a_sphere_cap_through_a_small_cell_passes() {
        let f = ball(DVec3::ZERO, 1.0);
        let b = cube(DVec3::new(0.93, 0.11, -0.07), 0.1);
        assert_eq!(check(&*f, &b), Ok(()));
    }

    /// A long box (a mesh) rotated 45 degrees about z so that one of its
    /// edges is a ridge along z at `(x, y)`, pointing to +y.
    fn ridge(x: f64, y: f64) -> tp_field::MeshSdf {
        let bar = tp_field::shapes::cuboid(DVec3::new(1.0, 1.0, 4.0));
        let rot = DQuat::from_rotation_z(std::f64::consts::FRAC_PI_4);
        let c = DVec3::new(x, y - 0.5 * 2f64.sqrt(), 0.5);
        let positions = bar.positions().iter().map(|&p| rot * p + c).collect();
        let mesh = tp_field::Mesh::new(positions, bar.triangles().to_vec()).unwrap();
        tp_field::MeshSdf::new(&mesh).unwrap()
    }

    #[test]
    fn a_crease_across_two_edges_is_certified_with_doubles() {
        // The ridge pokes across the cell's x edges at y = 0 (z = 0 and
        // z = 1): each crosses the surface twice with both ends outside.
        // The face y = 0 has four crossings, its negative part is a band:
        // its star point must be inside.
        let f = ridge(0.5, 0.05);
        let b = cube(DVec3::ZERO, 1.0);
        assert!(b.corners().iter().all(|&p| f.value(p) > 0.0));
        let i = info(&f, &b).unwrap();
        assert_eq!(i.doubles, 0b101, "edges 0 and 2");
        assert_eq!(i.multi, 1 << 2, "face y = 0");
        assert_eq!(i.face_neg, 1 << 2);
        assert!(i.surface);
        // Two ridges through the same edge: four crossings, E fails.
        let two = Union::new(vec![Arc::new(ridge(0.3, 0.05)), Arc::new(ridge(0.7, 0.05))]).unwrap();
        assert_eq!(check(&two, &b), Err(Criterion::Edge));
    }

    #[test]
    fn two_crossings_outside_the_result_are_not_a_double() {
        // Union of two unit balls, centres 1.2 apart on x: the x edge at
        // y = 0.79 passes just inside the crease circle (radius 0.8), so
        // both spheres cross it close together, but the union contains the
        // whole edge: no crossing, whatever the brackets say.
        let u = Union::new(vec![
            ball(DVec3::new(0.0, 0.0, 0.0), 1.0),
            ball(DVec3::new(1.2, 0.0, 0.0), 1.0),
        ])
        .unwrap();
        let (p, q) = (DVec3::new(0.5, 0.79, 0.0), DVec3::new(0.7, 0.79, 0.0));
        let mut pieces = Vec::new();
        assert!(u.pieces(&Aabb::new(p, q), &mut pieces));
        let preps = prepare(&pieces, None);
        let refs: Vec<_> = preps.iter().collect();
        let x = super::edge_crossings(&u, &refs, p, q, true, true, None);
        assert!(
            matches!(x, None | Some(super::EdgeCrossings { count: 0, .. })),
            "{x:?}"
        );
        // The intersection of the same balls has a crease there instead:
        // the edge leaves the lens and comes back... it is outside at both
        // ends and inside in the middle.
        let i = tp_field::Intersection::new(vec![
            ball(DVec3::new(0.0, 0.0, 0.0), 1.0),
            ball(DVec3::new(1.2, 0.0, 0.0), 1.0),
        ])
        .unwrap();
        let (p, q) = (DVec3::new(0.5, 0.79, 0.0), DVec3::new(0.7, 0.79, 0.0));
        assert!(i.value(p) > 0.0 && i.value(q) > 0.0 && i.value(DVec3::new(0.6, 0.79, 0.0)) < 0.0);
        let mut pieces = Vec::new();
        assert!(i.pieces(&Aabb::new(p, q), &mut pieces));
        let preps = prepare(&pieces, None);
        let refs: Vec<_> = preps.iter().collect();
        let x = super::edge_crossings(&i, &refs, p, q, false, false, None).unwrap();
        assert_eq!(x.count, 2);
        let w = p.lerp(q, x.split);
        assert!(i.value(w) < 0.0);
    }

    #[test]
    fn crossings_inside_another_operand_are_filtered() {
        // Two overlapping unit balls, centres 1.2 apart on x. At y = 0.7 the
        // x-edge from 0.45 to 0.75 crosses B's sphere at x = 0.486 (inside
        // A) and A's sphere at x = 0.714 (inside B): two piece crossings,
        // none on the union's boundary, both ends inside. The cell reaches
        // up to the crease circle (x = 0.6, radius 0.8).
        let u = Union::new(vec![
            ball(DVec3::new(0.0, 0.0, 0.0), 1.0),
            ball(DVec3::new(1.2, 0.0, 0.0), 1.0),
        ])
        .unwrap();
        let b = Aabb::new(DVec3::new(0.45, 0.7, 0.013), DVec3::new(0.75, 0.76, 0.073));
        let (p, q) = (b.min, DVec3::new(b.max.x, b.min.y, b.min.z));
        assert!(u.value(p) < 0.0 && u.value(q) < 0.0);
        let mut pieces = Vec::new();
        assert!(u.pieces(&b, &mut pieces));
        let preps = prepare(&pieces, None);
        let refs: Vec<_> = preps.iter().collect();
        assert_eq!(raw_crossings(&refs, p, q), 2, "both spheres cross the edge");
        assert_eq!(
            super::edge_crossings(&u, &refs, p, q, true, true, None).map(|x| x.count),
            Some(0)
        );
        assert_eq!(check(&u, &b), Ok(()));
    }

    /// The pieces' crossings of the segment `p -> q`, each counted on its
    /// own (99 for one that cannot be counted).
    fn raw_crossings(preps: &[&super::Prep<'_>], p: DVec3, q: DVec3) -> usize {
        preps
            .iter()
            .map(|pr| match pr.piece().count_crossings(p, q) {
                tp_field::RootCount::Exact(n) => n,
                _ => 99,
            })
            .sum()
    }

    /// An edge crossing two mesh operands of a union, one crossing inside
    /// the other operand: the kept crossing's parameter is the triangle's,
    /// a point of the union's surface, as for a single operand.
    #[test]
    fn one_kept_crossing_of_a_union_gets_its_triangles_parameter() {
        let ball = |c: DVec3| -> Field {
            let m = tp_field::shapes::uv_sphere(1.0, 48, 24);
            let p = m.positions().iter().map(|&p| p + c).collect();
            let m = tp_field::Mesh::new(p, m.triangles().to_vec()).unwrap();
            Arc::new(tp_field::MeshSdf::new(&m).unwrap())
        };
        let u = Union::new(vec![ball(DVec3::ZERO), ball(DVec3::new(1.2, 0.0, 0.0))]).unwrap();
        let (p, q) = (DVec3::new(0.6, 0.3, 0.1), DVec3::new(2.5, 0.3, 0.1));
        assert!(u.value(p) < 0.0 && u.value(q) > 0.0);
        let mut pieces = Vec::new();
        assert!(u.pieces(&Aabb::new(p, q), &mut pieces));
        let preps = prepare(&pieces, None);
        let refs: Vec<_> = preps.iter().collect();
        assert_eq!(raw_crossings(&refs, p, q), 2, "both spheres cross the edge");
        let edge = super::CellEdge {
            ends: [0, 1],
            slots: [0, 1],
            want_at: true,
        };
        // Without the cell's sides (prepared alone), the general path.
        let x = super::edge_crossings(&u, &refs, p, q, true, false, Some(edge)).unwrap();
        assert_eq!(x.count, 1);
        let t = x.at.expect("the kept crossing's parameter");
        let on = p.lerp(q, t);
        assert!(on.x > 2.0, "the second sphere's crossing, at {on}");
        assert!(
            u.value(on).abs() < 1e-12,
            "on the union's surface: {}",
            u.value(on)
        );
    }

    #[test]
    fn an_ambiguous_face_fails_f() {
        // Two parallel cylinders along z through diagonally opposite
        // vertical edges of the cell: every horizontal face is ambiguous.
        let rot = DQuat::IDENTITY;
        let cyl = |x: f64, y: f64| -> Field {
            let s = Similarity {
                rotation: rot,
                translation: DVec3::new(x, y, 0.5),
                scale: 1.0,
            };
            Arc::new(
                Transformed::new(
                    Cylinder {
                        radius: 0.3,
                        height: 4.0,
                    },
                    s,
                )
                .unwrap(),
            )
        };
        let u = Union::new(vec![cyl(0.0, 0.0), cyl(1.0, 1.0)]).unwrap();
        let b = cube(DVec3::new(0.0, 0.0, 0.013), 1.0);
        assert_eq!(check(&u, &b), Err(Criterion::Face));
    }

    #[test]
    fn a_bubble_inside_a_cell_fails_c() {
        // A small ball strictly inside the cell: no corner or edge sees it.
        let f = ball(DVec3::new(0.51, 0.49, 0.5), 0.2);
        let b = cube(DVec3::ZERO, 1.0);
        assert!(b.corners().iter().all(|&p| f.value(p) > 0.0));
        assert_eq!(check(&*f, &b), Err(Criterion::Cell));
    }

    #[test]
    fn a_tube_along_the_body_diagonal_fails_c() {
        // Corners 0 and 7 inside, joined by a thin square tube (a mesh):
        // MC would output two disks, the surface is an annulus. A star point
        // would have to be inside the tube (the minority sign): rejected.
        let d = DVec3::ONE.normalize();
        let rot = DQuat::from_rotation_arc(DVec3::Z, d);
        let bar = tp_field::shapes::cuboid(DVec3::new(0.2, 0.2, 4.0));
        let positions = bar
            .positions()
            .iter()
            .map(|&p| rot * p + DVec3::splat(0.5))
            .collect();
        let mesh = tp_field::Mesh::new(positions, bar.triangles().to_vec()).unwrap();
        let tube = tp_field::MeshSdf::new(&mesh).unwrap();
        let b = cube(DVec3::ZERO, 1.0);
        let vals = b.corners().map(|p| tube.value(p));
        assert!(vals[0] < 0.0 && vals[7] < 0.0);
        assert!((1..7).all(|c| vals[c] > 0.0));
        assert_eq!(check(&tube, &b), Err(Criterion::Cell));
        // The same cell with only corner 0's end of the tube (a single
        // disk) passes C: the sign rule, not the geometry, rejected it.
        let stub = tp_field::shapes::cuboid(DVec3::new(0.2, 0.2, 1.0));
        let positions = stub.positions().iter().map(|&p| rot * p).collect();
        let mesh = tp_field::Mesh::new(positions, stub.triangles().to_vec()).unwrap();
        let stub = tp_field::MeshSdf::new(&mesh).unwrap();
        assert_eq!(check(&stub, &b), Ok(()));
    }

    /// The face test never misses an overlap the separating-axis test finds
    /// (it may only answer `true` more often).
    #[test]
    fn rectangle_test_is_a_superset_of_the_box_test() {
        let mut rng = tp_field::testing::Rng::new(5);
        let (mut hits, mut n) = (0, 0);
        for _ in 0..20_000 {
            let axis = (rng.next_u64() % 3) as usize;
            let mut min = DVec3::new(
                rng.range(-1.0, 0.0),
                rng.range(-1.0, 0.0),
                rng.range(-1.0, 0.0),
            );
            let mut max = min
                + DVec3::new(
                    rng.range(0.1, 1.0),
                    rng.range(0.1, 1.0),
                    rng.range(0.1, 1.0),
                );
            let c = rng.range(-1.0, 1.0);
            min[axis] = c;
            max[axis] = c;
            let face = Aabb::new(min, max);
            let t: [DVec3; 3] = std::array::from_fn(|_| {
                DVec3::new(
                    rng.range(-1.5, 1.5),
                    rng.range(-1.5, 1.5),
                    rng.range(-1.5, 1.5),
                )
            });
            let pad = 1e-9 * face.diagonal();
            let sat = super::triangle_box_overlap(&t, &face.padded(pad));
            let rect = super::triangle_meets_rect(&t, axis, &face, pad);
            assert!(!sat || rect, "missed: {t:?} {face:?}");
            hits += usize::from(sat);
            n += usize::from(rect);
        }
        assert!(hits > 2000, "{hits}");
        // And it is not much looser.
        assert!(n < hits + hits / 20, "{n} vs {hits}");
    }

    #[test]
    fn boundary_topology_rule() {
        let none = [0u8; 12];
        let pos = [false; 8];
        let no_faces = [false; 6];
        // No crossings: the star point must have the corners' sign.
        assert!(boundary_is_disks(&pos, &none, &no_faces, false));
        assert!(!boundary_is_disks(&pos, &none, &no_faces, true));
        // One negative corner: a disk whichever the side.
        let mut one = pos;
        one[0] = true;
        let counts_of = |neg: &[bool; 8]| {
            tp_mc::cube::EDGES.map(|[a, b]| u8::from(neg[usize::from(a)] != neg[usize::from(b)]))
        };
        let counts = counts_of(&one);
        assert!(boundary_is_disks(&one, &counts, &no_faces, false));
        assert!(boundary_is_disks(&one, &counts, &no_faces, true));
        // Body diagonal: only the majority (positive) side.
        let mut diag = one;
        diag[7] = true;
        let counts = counts_of(&diag);
        assert!(boundary_is_disks(&diag, &counts, &no_faces, false));
        assert!(!boundary_is_disks(&diag, &counts, &no_faces, true));
        // A crease through one edge (two crossings, all corners positive):
        // a lens, a disk on both sides.
        let mut lens = none;
        lens[0] = 2;
        assert!(boundary_is_disks(&pos, &lens, &no_faces, false));
        assert!(boundary_is_disks(&pos, &lens, &no_faces, true));
        // A crease through two opposite edges of the face z = 0, the
        // face's star point inside (its negative part a band joining the
        // two edges): one loop around lens, band, lens; both parts disks.
        let mut strip = none;
        strip[0] = 2; // x edge at y = 0, z = 0
        strip[1] = 2; // x edge at y = 1, z = 0
        let mut faces = no_faces;
        faces[4] = true; // z = 0: the negative band is connected
        assert!(boundary_is_disks(&pos, &strip, &faces, false));
        assert!(boundary_is_disks(&pos, &strip, &faces, true));
        // The same crossings paired the other way on that face (a lens at
        // each edge): two loops; the negative part is two disks, the
        // positive part an annulus.
        assert!(boundary_is_disks(&pos, &strip, &no_faces, false));
        assert!(!boundary_is_disks(&pos, &strip, &no_faces, true));
    }
}
