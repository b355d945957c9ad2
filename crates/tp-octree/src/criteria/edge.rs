//! E: the exact number of surface crossings of a cell's edges, at most
//! two (two only with a witness of the other sign between them).

use tp_field::coplanar::coincidence;
use tp_field::mesh_sdf::CrossingTriangle;
use tp_field::{Aabb, DVec3, RootCount, ScalarField};

use super::prep::{prepare, Prep};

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
    let mut kept: Vec<([f64; 2], &Prep<'_>)> = Vec::new();
    for p in preps.iter().copied().filter(near) {
        for [t0, t1] in p.brackets(a, b)? {
            let sub = Aabb::new(a.lerp(b, t0), a.lerp(b, t1));
            if field.interval(&sub).contains_zero() {
                kept.push(([t0, t1], p));
            }
        }
    }
    let n = kept.len();
    if n == usize::from(differ) {
        // One kept crossing of a triangle with a sign change: the field's
        // crossing is in its bracket, which holds the triangle's.
        let at = match kept.first() {
            Some((_, p)) if n == 1 && want_at => p.crossing_parameter(a, b),
            _ => None,
        };
        return Some(EdgeCrossings { at, ..single });
    }
    if n == 2 && differ == 0 {
        let (mut k0, mut k1) = (kept[0].0, kept[1].0);
        if k1[0] < k0[0] {
            std::mem::swap(&mut k0, &mut k1);
        }
        if k0[1] < k1[0] {
            let split = 0.5 * (k0[1] + k1[0]);
            let w = field.value(a.lerp(b, split));
            if w.is_finite() && w != 0.0 && (w < 0.0) != neg_a {
                return Some(EdgeCrossings {
                    count: 2,
                    split,
                    at: None,
                });
            }
        }
    }
    coincident_crossings(field, &mut kept, a, b, neg_a, neg_b, want_at)
}

/// E's last resort on the segment `a -> b` (ADR 0011): crossings at one
/// point of pieces that provably lie in one plane (coincident faces of
/// different operands) are one crossing point, and the result crosses
/// there exactly when the field's sign differs on the two sides. The
/// field is evaluated between the groups of overlapping brackets (where it
/// cannot vanish) and the sign changes are counted. `None` when brackets
/// of pieces not in one plane overlap (unless the pieces of their range's
/// own box cross it at most once), when a coincident crossing is on a
/// triangle's edge (a rim, not a flat point), or when there are more than
/// two sign changes.
fn coincident_crossings(
    field: &dyn ScalarField,
    kept: &mut [([f64; 2], &Prep<'_>)],
    a: DVec3,
    b: DVec3,
    neg_a: bool,
    neg_b: bool,
    want_at: bool,
) -> Option<EdgeCrossings> {
    kept.sort_by(|x, y| x.0[0].total_cmp(&y.0[0]));
    // Groups of overlapping brackets: (range, first member, members).
    let mut groups: Vec<([f64; 2], usize, usize)> = Vec::new();
    for (k, &([t0, t1], _)) in kept.iter().enumerate() {
        match groups.last_mut() {
            Some((r, _, len)) if t0 <= r[1] => {
                r[1] = r[1].max(t1);
                *len += 1;
            }
            _ => groups.push(([t0, t1], k, 1)),
        }
    }
    for &(range, first, len) in &groups {
        if len == 1 {
            continue;
        }
        let members = &kept[first..first + len];
        let lead = members[0].1.piece();
        let flat = members.iter().all(|(_, p)| {
            (std::ptr::eq(p.piece(), lead) || coincidence(lead, p.piece()).is_some())
                && p.crosses_inside(a, b)
        });
        if !flat && !at_most_one_crossing(field, a.lerp(b, range[0]), a.lerp(b, range[1])) {
            return None;
        }
    }
    // Signs: the ends, and a point between consecutive groups.
    let mut signs = Vec::with_capacity(groups.len() + 1);
    signs.push((neg_a, 0.0));
    for w in groups.windows(2) {
        let t = 0.5 * (w[0].0[1] + w[1].0[0]);
        let v = field.value(a.lerp(b, t));
        if !v.is_finite() || v == 0.0 {
            return None;
        }
        signs.push((v < 0.0, t));
    }
    signs.push((neg_b, 1.0));
    let changes: Vec<usize> = (1..signs.len())
        .filter(|&i| signs[i].0 != signs[i - 1].0)
        .collect();
    match changes.len() {
        0 => Some(EdgeCrossings {
            count: 0,
            split: 0.5,
            at: None,
        }),
        1 => {
            let (_, first, len) = groups[changes[0] - 1];
            let at = want_at
                .then(|| {
                    kept[first..first + len]
                        .iter()
                        .find_map(|(_, p)| p.crossing_parameter(a, b))
                })
                .flatten();
            Some(EdgeCrossings {
                count: 1,
                split: 0.5,
                at,
            })
        }
        2 => {
            // The ends agree; the sign between is the other one somewhere.
            let split = signs.iter().find(|s| s.0 != neg_a).map(|s| s.1)?;
            Some(EdgeCrossings {
                count: 2,
                split,
                at: None,
            })
        }
        _ => None,
    }
}

/// Whether the surface crosses the segment `a -> b` (the range of a group
/// of overlapping brackets) at most once, by the pieces of the segment's
/// own box: they hold the surface there, and a field can list fewer for a
/// smaller box (an offset's moved planes of two faces almost in one plane,
/// each only above its own face), so their exact crossings may total one
/// where those of the cell's pieces did not.
fn at_most_one_crossing(field: &dyn ScalarField, a: DVec3, b: DVec3) -> bool {
    let mut pieces = Vec::new();
    if !field
        .surface()
        .is_some_and(|sf| sf.pieces(&Aabb::new(a, b), &mut pieces))
    {
        return false;
    }
    let mut total = 0;
    for p in &pieces {
        match p.count_crossings(a, b) {
            RootCount::Exact(n) => total += n,
            _ => return false,
        }
        if total > 1 {
            return false;
        }
    }
    true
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
    if !field
        .surface()
        .is_some_and(|sf| sf.pieces(&Aabb::new(a, b), &mut pieces))
    {
        return None;
    }
    let preps = prepare(&pieces, None);
    let refs: Vec<&Prep<'_>> = preps.iter().collect();
    edge_crossings(field, &refs, a, b, neg_a, neg_b, None)
}
