//! The pieces the star tests may use in a cell where faces of different
//! operands coincide (ADR 0011): the regularized surface there lies on
//! fewer planes than the pieces do.
//!
//! A cube on a cube lists both cubes' faces on the shared plane, with
//! opposite insides, and no star point is on one side of both. But the
//! surface of the regularized union does not contain the shared face. In a
//! cell whose pieces are all planar, the field cannot vanish off their
//! planes, so it has one sign on each region of the arrangement of those
//! planes in the cell; a piece of a plane is part of the regularized
//! surface exactly where the regions on its two sides differ in sign. Each
//! plane whose pieces point both ways is cut by the other planes into
//! facets, and each facet is classified by the field's sign just above and
//! just below a point inside it. A plane without surface facets is dropped
//! from the star tests; a plane whose surface facets all have one inside
//! keeps one piece of that orientation; a plane with both (two solids
//! touching along an edge) fails. Every step that depends on rounding is
//! done with a margin and fails rather than guesses.

use tp_field::coplanar::{coincidence, line_crosses_inside, Coincidence};
use tp_field::mesh_sdf::CrossingTriangle;
use tp_field::{Aabb, DVec3, RootCount, ScalarField};

use super::prep::Prep;

/// At most this many pieces in a cell are grouped by plane. A Minkowski
/// sum lists many overlapping facets in one plane where the solid's and
/// the tool's faces are parallel (each face plus each of the other's
/// vertices, each pair of edges): where two parts' sums touch face to
/// face (a cube plus two cubes its width apart), a cell at the middle of
/// the shared face has about 130. The rule runs only in cells that fail
/// F or C otherwise.
const MAX_PIECES: usize = 256;

/// At most this many distinct planes in a cell are cut into facets.
const MAX_PLANES: usize = 4;

/// One plane of the cell's pieces, with its members.
struct Plane {
    /// Unit normal and offset of the lead piece, `n . x <= d` inside.
    n: DVec3,
    d: f64,
    /// Member pieces, with whether each has the lead's orientation.
    members: Vec<(usize, bool)>,
}

/// The pieces for the star tests of F and C in the cell `b`, when some
/// provably coincident pieces point both ways and the regularized surface
/// needs fewer: the list without the planes that carry none of it. `None`
/// when the cell has nothing to regularize, a curved piece, too many
/// planes, a plane that carries the surface both ways, or any doubt; `mu`
/// is the margin every floating-point decision must clear.
pub(super) fn regular_pieces<'p>(
    field: &dyn ScalarField,
    preps: &[&'p Prep<'p>],
    b: &Aabb,
    mu: f64,
) -> Option<Vec<&'p Prep<'p>>> {
    // Coincident faces come in cells with a few pieces (or a sum's
    // overlapping facets); a cell with very many (a fine mesh's corner) is
    // not worth the pairwise tests.
    if preps.len() > MAX_PIECES {
        return None;
    }
    let (planes, curved) = group_planes(preps, b)?;
    let both = |p: &Plane| p.members.iter().any(|m| m.1) && p.members.iter().any(|m| !m.1);
    if !planes.iter().any(both) {
        return None;
    }
    let mut keep = vec![true; preps.len()];
    for (i, plane) in planes.iter().enumerate() {
        if !both(plane) {
            continue;
        }
        let [lead_side, other_side] = if let Some(t) = one_triangle(preps, plane) {
            // The same triangle in both solids (a face they share, with its
            // vertices): its own inside decides, wherever the planes of
            // the other pieces are.
            triangle_sides(field, preps, plane, &t, b, mu)?
        } else if curved {
            // Curved pieces cut the plane along curves: only the field's
            // enclosures on the two halves of the cell can tell.
            half_cell_sides(field, preps, plane, b)?
        } else {
            if planes.len() > MAX_PLANES {
                return None;
            }
            let others: Vec<(DVec3, f64)> = planes
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, p)| (p.n, p.d))
                .collect();
            facet_sides(field, plane, &others, b, mu)?
        };
        if lead_side && other_side {
            return None;
        }
        for &(k, with_lead) in &plane.members {
            keep[k] = (lead_side && with_lead) || (other_side && !with_lead);
        }
    }
    Some(
        preps
            .iter()
            .zip(&keep)
            .filter(|(_, &k)| k)
            .map(|(p, _)| *p)
            .collect(),
    )
}

/// The triangle every member of `plane` is, when they are all the same
/// triangle in world coordinates (the same three vertices, in any order).
fn one_triangle(preps: &[&Prep<'_>], plane: &Plane) -> Option<[DVec3; 3]> {
    let tri = |k: usize| preps[k].world_triangle().copied();
    let t = tri(plane.members[0].0)?;
    let key = |t: &[DVec3; 3]| {
        let mut k = t.map(|p| p.to_array().map(f64::to_bits));
        k.sort_unstable();
        k
    };
    let k0 = key(&t);
    plane
        .members
        .iter()
        .all(|&(k, _)| tri(k).is_some_and(|u| key(&u) == k0))
        .then_some(t)
}

/// [`facet_sides`] for a plane whose members are all the triangle `t`:
/// its inside within `b` is one facet when no other piece cuts through it
/// (each other triangle meets its plane only where it shares vertices with
/// it, or not at all), classified at a point inside it from which a short
/// segment along the normal crosses no other piece. `None` otherwise.
fn triangle_sides(
    field: &dyn ScalarField,
    preps: &[&Prep<'_>],
    plane: &Plane,
    t: &[DVec3; 3],
    b: &Aabb,
    mu: f64,
) -> Option<[bool; 2]> {
    let member = |k: usize| plane.members.iter().any(|m| m.0 == k);
    for (k, q) in preps.iter().enumerate() {
        if member(k) {
            continue;
        }
        let u = q.world_triangle()?;
        if !misses_inside(u, t) {
            return None;
        }
    }
    let poly = clip_triangle(t, b)?;
    let c = poly.iter().copied().sum::<DVec3>() / poly.len() as f64;
    if !line_crosses_inside(c - plane.n, c + plane.n, t) {
        return None;
    }
    let eta = 0.125 * mu;
    let (below, above) = (c - eta * plane.n, c + eta * plane.n);
    if !b.contains(below) || !b.contains(above) {
        return None;
    }
    for (k, q) in preps.iter().enumerate() {
        let want = usize::from(member(k));
        if q.piece().count_crossings(below, above) != RootCount::Exact(want) {
            return None;
        }
    }
    let (fb, fa) = (field.value(below), field.value(above));
    if !(fb.is_finite() && fa.is_finite()) || fb == 0.0 || fa == 0.0 {
        return None;
    }
    Some([fb < 0.0 && fa > 0.0, fb > 0.0 && fa < 0.0])
}

/// Whether the triangle `u` provably does not meet the inside of the
/// triangle `t`, exactly: its vertices other than those it shares with `t`
/// are strictly on one side of `t`'s plane; or it shares one vertex `v`
/// with `t` and its plane does not separate `t`'s other two vertices (then
/// the line where the planes meet leaves `v` outside `t`).
fn misses_inside(u: &[DVec3; 3], t: &[DVec3; 3]) -> bool {
    let plane_t = CrossingTriangle::new(t);
    let own: Vec<f64> = u
        .iter()
        .filter(|p| !t.contains(p))
        .map(|&p| plane_t.side(p))
        .collect();
    if own.is_empty() {
        return false;
    }
    if own.iter().all(|&x| x > 0.0) || own.iter().all(|&x| x < 0.0) {
        return true;
    }
    if own.len() != 2 || own.contains(&0.0) {
        return false;
    }
    let plane_u = CrossingTriangle::new(u);
    let rest: Vec<f64> = t
        .iter()
        .filter(|p| !u.contains(p))
        .map(|&p| plane_u.side(p))
        .collect();
    rest.len() == 2 && rest[0] * rest[1] >= 0.0
}

/// The part of the triangle `t` inside the box `b` (clipped by its six
/// planes), if it has at least three vertices.
fn clip_triangle(t: &[DVec3; 3], b: &Aabb) -> Option<Vec<DVec3>> {
    let mut poly = t.to_vec();
    for axis in 0..3 {
        for (sign, at) in [(1.0, b.max[axis]), (-1.0, b.min[axis])] {
            // Keep sign * (x - at) <= 0.
            let mut next = Vec::with_capacity(poly.len() + 1);
            for i in 0..poly.len() {
                let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
                let (sp, sq) = (sign * (p[axis] - at), sign * (q[axis] - at));
                if sp <= 0.0 {
                    next.push(p);
                }
                if (sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0) {
                    next.push(p.lerp(q, sp / (sp - sq)));
                }
            }
            poly = next;
            if poly.len() < 3 {
                return None;
            }
        }
    }
    Some(poly)
}

/// [`facet_sides`] for a plane normal to an axis when other pieces are
/// curved, from the field's enclosures on the two halves of the cell it
/// cuts: no facet has its inside on a side where the field is `>= 0`
/// throughout, or whose other side is `<= 0` throughout. Conservative
/// (`true` where a facet may exist); `None` unless the plane's position is
/// known exactly and cuts the cell.
fn half_cell_sides(
    field: &dyn ScalarField,
    preps: &[&Prep<'_>],
    plane: &Plane,
    b: &Aabb,
) -> Option<[bool; 2]> {
    let (axis, at) = preps[plane.members[0].0].axis_plane()?;
    if !(b.min[axis] < at && at < b.max[axis]) {
        return None;
    }
    let (mut lower, mut upper) = (*b, *b);
    lower.max[axis] = at;
    upper.min[axis] = at;
    // The lead's inside half first.
    let (inner, outer) = if plane.n[axis] > 0.0 {
        (field.interval(&lower), field.interval(&upper))
    } else {
        (field.interval(&upper), field.interval(&lower))
    };
    let lead = !(inner.lo() >= 0.0 || outer.hi() <= 0.0);
    let other = !(outer.lo() >= 0.0 || inner.hi() <= 0.0);
    Some([lead, other])
}

/// The unit plane `n . x <= d` (inside) of a planar piece.
fn unit_plane(p: &Prep<'_>, c: DVec3) -> Option<(DVec3, f64)> {
    let (n, d) = match p {
        Prep::Tri { n, d, .. } => (*n, *d),
        Prep::Alg { poly, .. } if poly.degree() == 1 => p.tangent(c)?,
        _ => return None,
    };
    let len = n.length();
    (len > 0.0 && len.is_finite() && d.is_finite()).then(|| (n / len, d / len))
}

/// The cell's planar pieces grouped by the plane they provably lie in, and
/// whether other (curved) pieces are present; `None` for a piece of an
/// unknown kind.
fn group_planes(preps: &[&Prep<'_>], b: &Aabb) -> Option<(Vec<Plane>, bool)> {
    let c = b.center();
    let mut planes: Vec<Plane> = Vec::new();
    let mut curved = false;
    for (k, p) in preps.iter().enumerate() {
        let Some((n, d)) = unit_plane(p, c) else {
            match p {
                Prep::Alg { .. } => {
                    curved = true;
                    continue;
                }
                _ => return None,
            }
        };
        let found = planes.iter_mut().find_map(|pl| {
            let lead = preps[pl.members[0].0].piece();
            coincidence(lead, p.piece()).map(|co| (pl, co == Coincidence::Same))
        });
        match found {
            Some((pl, same)) => pl.members.push((k, same)),
            None => {
                planes.push(Plane {
                    n,
                    d,
                    members: vec![(k, true)],
                });
            }
        }
    }
    Some((planes, curved))
}

/// Whether the regularized surface has facets on `plane` inside `b` with
/// the lead's inside (`[0]`) and with the other (`[1]`), from the field's
/// signs on the two sides of each facet of the plane cut by `others`.
fn facet_sides(
    field: &dyn ScalarField,
    plane: &Plane,
    others: &[(DVec3, f64)],
    b: &Aabb,
    mu: f64,
) -> Option<[bool; 2]> {
    let mut polys = vec![section(plane.n, plane.d, b, mu)?];
    for &(n, d) in others {
        let mut next = Vec::with_capacity(2 * polys.len());
        for poly in polys {
            split(&poly, n, d, mu, &mut next)?;
        }
        polys = next;
    }
    let eta = 0.125 * mu;
    let mut sides = [false; 2];
    for poly in &polys {
        let c = poly.iter().copied().sum::<DVec3>() / poly.len() as f64;
        if others
            .iter()
            .any(|&(n, d)| (n.dot(c) - d).abs() <= 0.25 * mu)
        {
            return None;
        }
        let (below, above) = (c - eta * plane.n, c + eta * plane.n);
        if !b.contains(below) || !b.contains(above) {
            return None;
        }
        let (fb, fa) = (field.value(below), field.value(above));
        if !(fb.is_finite() && fa.is_finite()) || fb == 0.0 || fa == 0.0 {
            return None;
        }
        match (fb < 0.0, fa < 0.0) {
            (true, false) => sides[0] = true,
            (false, true) => sides[1] = true,
            _ => {}
        }
    }
    Some(sides)
}

/// The polygon where the plane `n . x = d` cuts the box `b`, its vertices
/// in order; `None` when the plane passes within `mu` of a corner of the
/// box (the section would be degenerate) or misses it.
fn section(n: DVec3, d: f64, b: &Aabb, mu: f64) -> Option<Vec<DVec3>> {
    let corners = b.corners();
    let s = corners.map(|p| n.dot(p) - d);
    if s.iter().any(|v| v.abs() <= mu) {
        return None;
    }
    let mut pts = Vec::with_capacity(6);
    for (i, j) in tp_mc::cube::EDGES.map(|[i, j]| (usize::from(i), usize::from(j))) {
        if (s[i] < 0.0) != (s[j] < 0.0) {
            let t = s[i] / (s[i] - s[j]);
            pts.push(corners[i].lerp(corners[j], t));
        }
    }
    if pts.len() < 3 {
        return None;
    }
    // Order by angle around the mean, in a basis of the plane.
    let m = pts.iter().copied().sum::<DVec3>() / pts.len() as f64;
    let u = n.any_orthonormal_vector();
    let v = n.cross(u);
    pts.sort_by(|p, q| {
        let ap = (*p - m).dot(v).atan2((*p - m).dot(u));
        let aq = (*q - m).dot(v).atan2((*q - m).dot(u));
        ap.total_cmp(&aq)
    });
    Some(pts)
}

/// Splits the convex polygon `poly` by the plane `n . x = d` into the parts
/// on each side (one if it does not cross), appended to `out`; `None` when
/// a vertex is within `mu` of the plane.
fn split(poly: &[DVec3], n: DVec3, d: f64, mu: f64, out: &mut Vec<Vec<DVec3>>) -> Option<()> {
    let s: Vec<f64> = poly.iter().map(|&p| n.dot(p) - d).collect();
    if s.iter().any(|v| v.abs() <= mu) {
        return None;
    }
    if s.iter().all(|&v| v > 0.0) || s.iter().all(|&v| v < 0.0) {
        out.push(poly.to_vec());
        return Some(());
    }
    let (mut neg, mut pos) = (Vec::new(), Vec::new());
    for i in 0..poly.len() {
        let j = (i + 1) % poly.len();
        let (p, q) = (poly[i], poly[j]);
        if s[i] < 0.0 {
            neg.push(p);
        } else {
            pos.push(p);
        }
        if (s[i] < 0.0) != (s[j] < 0.0) {
            let x = p.lerp(q, s[i] / (s[i] - s[j]));
            neg.push(x);
            pos.push(x);
        }
    }
    out.push(neg);
    out.push(pos);
    Some(())
}
