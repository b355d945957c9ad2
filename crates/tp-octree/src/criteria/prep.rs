//! The surface pieces prepared once per cell or per group of eight
//! siblings: world-frame data, and the exact sides of each triangle's plane
//! of the lattice points its edges and faces are tested at.

use tp_field::coplanar::{exact_dot_plus, line_crosses_inside, linear_parts};
use tp_field::mesh_sdf::{triangle_box_overlap, CrossingTriangle};
use tp_field::{Aabb, DAffine3, DMat3, DVec3, Piece, PieceSurface, Poly3, RootCount};

use crate::octree::lattice::{Corner, GroupSlot};
use crate::DVec2;

/// A box for [`Prep::meets`], with what every piece's test needs computed
/// once: the padding (1e-9 of the diagonal) for rounding, the padded box,
/// and the axis along which it is flat, if any.
#[derive(Clone, Copy)]
pub(super) struct FaceBox {
    b: Aabb,
    padded: Aabb,
    pad: f64,
    flat: Option<usize>,
}

impl FaceBox {
    pub(super) fn new(b: Aabb) -> Self {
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
    pub(super) fn piece(&self) -> &Piece {
        match self {
            Prep::Tri { piece, .. } | Prep::Alg { piece, .. } | Prep::Unknown { piece } => piece,
        }
    }

    /// The triangle, when the piece is one in world coordinates (a mesh's
    /// own, not placed by a transform).
    pub(super) fn world_triangle(&self) -> Option<&[DVec3; 3]> {
        match &self.piece().surface {
            PieceSurface::Triangle(t) if self.piece().to_local == DAffine3::IDENTITY => Some(t),
            _ => None,
        }
    }

    /// Whether the piece may meet the (possibly flat) world box `b`, with
    /// `b`'s padding for rounding: see [`FaceBox`].
    pub(super) fn meets(&self, b: &FaceBox) -> bool {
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

    /// The axis a planar piece is normal to and its exact coordinate there:
    /// a triangle in world coordinates with three equal coordinates, or a
    /// linear polynomial `+-x_k + c` in a translated frame whose plane's
    /// position computes without rounding.
    pub(super) fn axis_plane(&self) -> Option<(usize, f64)> {
        let piece = self.piece();
        match &piece.surface {
            PieceSurface::Triangle(t) if piece.to_local == DAffine3::IDENTITY => (0..3)
                .find_map(|k| (t[0][k] == t[1][k] && t[1][k] == t[2][k]).then_some((k, t[0][k]))),
            PieceSurface::Algebraic(poly) if piece.to_local.matrix3 == DMat3::IDENTITY => {
                let (n, c) = linear_parts(poly)?;
                let axis = (0..3).find(|&k| n[k] != 0.0)?;
                if (0..3).any(|k| k != axis && n[k] != 0.0) || n[axis].abs() != 1.0 {
                    return None;
                }
                // n (x + t) + c = 0 with n = +-1: x = -n (n . t + c), exactly
                // or not at all.
                let k = exact_dot_plus(n, piece.to_local.translation, c)?;
                Some((axis, -n[axis] * k))
            }
            _ => None,
        }
    }

    /// Whether `p` is on the outside of this piece or on it (its oriented
    /// value `>= 0`), decided exactly: for a triangle in world coordinates
    /// by the exact orientation predicate, for a plane normal to an axis
    /// ([`Prep::axis_plane`]) by comparing coordinates. `None` for other
    /// pieces.
    pub(super) fn exactly_outside(&self, p: DVec3) -> Option<bool> {
        let piece = self.piece();
        let side = match &piece.surface {
            PieceSurface::Triangle(t) if piece.to_local == DAffine3::IDENTITY => {
                CrossingTriangle::new(t).side(p)
            }
            PieceSurface::Algebraic(poly) => {
                let (axis, at) = self.axis_plane()?;
                // The polynomial is +-x_axis + c: its sign at p is that of
                // its coefficient times p - at.
                let k = poly.terms().iter().find(|(_, e)| e[axis] == 1)?.0;
                let d = p[axis] - at;
                if d == 0.0 {
                    0.0
                } else {
                    k.signum() * d.signum()
                }
            }
            _ => return None,
        };
        let side = if piece.flipped { -side } else { side };
        Some(side >= 0.0)
    }

    /// Whether the line of the world segment `a -> b` crosses this piece
    /// inside (for a triangle, not through an edge or a vertex, exactly in
    /// its frame); `true` for other pieces, whose boundaries within a
    /// solid's face are other pieces' crossings.
    pub(super) fn crosses_inside(&self, a: DVec3, b: DVec3) -> bool {
        let Prep::Tri { piece, local, .. } = self else {
            return true;
        };
        let m = &piece.to_local;
        let (la, lb) = if *m == DAffine3::IDENTITY {
            (a, b)
        } else {
            (m.transform_point3(a), m.transform_point3(b))
        };
        line_crosses_inside(la, lb, local)
    }

    /// Certified brackets `[t0, t1]` (parameters along the world segment
    /// `a -> b`) of this piece's crossings, or `None` if they cannot be
    /// certified.
    pub(super) fn brackets(&self, a: DVec3, b: DVec3) -> Option<Vec<[f64; 2]>> {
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
    pub(super) fn radial_ok(&self, p: DVec3, inside: bool, b: &Aabb) -> bool {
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
    pub(crate) fn tangent(&self, c: DVec3) -> Option<(DVec3, f64)> {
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
pub(super) fn triangle_meets_rect(t: &[DVec3; 3], axis: usize, b: &Aabb, pad: f64) -> bool {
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
