//! The star tests shared by F (2D, on a face) and C (3D, in the cell): a
//! point from which every ray crosses the surface once, found by the
//! maximum-margin LP after a few cheap candidates.

use tp_field::{Aabb, DVec3};

use super::prep::Prep;
use crate::lp::{max_margin_2d, max_margin_3d, HalfPlane, HalfSpace};
use crate::DVec2;

/// The star test (F3 in 2D when `face_axis` is `Some`, C in 3D otherwise)
/// for the given pieces over the world box `b`, with the side of the star
/// point restricted to `required` (`Some(true)`: inside, i.e. negative).
/// Returns the side of the star point found (`true`: inside).
pub(super) fn star_ok(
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
pub(super) fn star_fast(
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
                    let mut p = c;
                    p[u] = m.point.x;
                    p[v] = m.point.y;
                    if !inside && m.delta > -tau && touching_star(preps, b, p, tau) {
                        return Some(false);
                    }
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
                    if !inside && m.delta > -tau && touching_star(preps, b, m.point, tau) {
                        return Some(false);
                    }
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

/// The star test's outside side with no margin, under ADR 0011's rule
/// that the result is shrunk by an infinitesimal amount (a point on the
/// surface is outside): whether `guess` (the LP's best point, with every
/// slack above `-tau`), moved exactly onto the planes it is within `tau`
/// of, lies exactly outside or on every piece, within the (possibly flat)
/// box `b`. After the shrink every plane passes strictly inside such a
/// point, so every ray from it crosses the shrunk surface at most once,
/// entering. This is where two solids touch along an edge or at a corner:
/// the star point is on the contact, outside both. Only planes whose
/// position is exact ([`Prep::axis_plane`]) can be snapped to; curved
/// pieces need their radial certificate with a margin as before.
fn touching_star(preps: &[&Prep<'_>], b: &Aabb, guess: DVec3, tau: f64) -> bool {
    // The pieces whose planes pass within `tau` of the guess.
    let tight: Vec<&Prep<'_>> = preps
        .iter()
        .copied()
        .filter(|q| {
            let planar = matches!(q, Prep::Tri { .. }) || q.axis_plane().is_some();
            planar
                && q.tangent(b.center())
                    .is_some_and(|(n, d)| (n.dot(guess) - d) / n.length() <= tau)
        })
        .collect();
    let outside_all = |p: DVec3| {
        preps.iter().all(|q| match (q.exactly_outside(p), q) {
            (Some(out), _) => out,
            // A triangle in another frame: its plane's slack, with margin.
            (None, Prep::Tri { n, d, .. }) => (n.dot(p) - d) / n.length() > tau,
            (None, _) => q.radial_ok(p, false, b),
        })
    };
    // The guess moved onto the tight planes normal to an axis.
    let mut p = guess;
    let mut fixed = [None::<f64>; 3];
    let snapped = tight.iter().all(|q| match q.axis_plane() {
        Some((axis, at)) if fixed[axis].is_none_or(|x| x == at) => {
            fixed[axis] = Some(at);
            p[axis] = at;
            true
        }
        _ => false,
    });
    if snapped && b.contains(p) && outside_all(p) {
        return true;
    }
    // A vertex the tight triangles share (solids meeting at a corner of
    // turned meshes).
    let vertex = tight.iter().any(|q| match q.world_triangle() {
        Some(t) => t.iter().any(|&v| b.contains(v) && outside_all(v)),
        None => false,
    });
    vertex || on_shared_edge(preps, &tight, b, tau)
}

/// [`touching_star`] on a line: when the tight pieces are world triangles
/// that all have two vertices `a` and `e` (solids meeting along an edge
/// of turned meshes), every point of the line through them lies exactly on
/// every tight plane, though its coordinates are not floats. A point of
/// that line in `b` (on a face, where the line crosses it) is then outside
/// or on every tight piece exactly; it is computed rounded, within far less
/// than `tau`, and every other piece must pass it with the margin `tau`.
fn on_shared_edge(preps: &[&Prep<'_>], tight: &[&Prep<'_>], b: &Aabb, tau: f64) -> bool {
    let Some(first) = tight.first().and_then(|q| q.world_triangle()) else {
        return false;
    };
    let mut shared = first.iter().filter(|v| {
        tight
            .iter()
            .all(|q| q.world_triangle().is_some_and(|t| t.contains(v)))
    });
    let (Some(&a), Some(&e)) = (shared.next(), shared.next()) else {
        return false;
    };
    let Some(p) = line_point_in(a, e, b, tau) else {
        return false;
    };
    preps.iter().all(|q| {
        tight.iter().any(|t| std::ptr::eq(*t, *q))
            || match q {
                Prep::Tri { n, d, .. } => (n.dot(p) - d) / n.length() > tau,
                _ => q.radial_ok(p, false, b),
            }
    })
}

/// A point of the line through `a` and `e` at least `tau` inside the box
/// `b` (across its other axes if it is flat: where the line crosses it,
/// if the line is not nearly parallel to it), rounded.
fn line_point_in(a: DVec3, e: DVec3, b: &Aabb, tau: f64) -> Option<DVec3> {
    let d = e - a;
    if let Some(axis) = (0..3).find(|&k| b.min[k] == b.max[k]) {
        let steep = d[axis].abs() > 1e-6 * d.length();
        if !steep {
            return None;
        }
        let t = (b.min[axis] - a[axis]) / d[axis];
        let mut p = a + t * d;
        p[axis] = b.min[axis];
        let inside = (0..3)
            .filter(|&k| k != axis)
            .all(|k| b.min[k] + tau < p[k] && p[k] < b.max[k] - tau);
        return (inside && p.is_finite()).then_some(p);
    }
    // The line clipped to the box shrunk by tau; its middle.
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..3 {
        let (lo, hi) = (b.min[k] + tau, b.max[k] - tau);
        if d[k] == 0.0 {
            if !(lo < a[k] && a[k] < hi) {
                return None;
            }
            continue;
        }
        let (u, v) = ((lo - a[k]) / d[k], (hi - a[k]) / d[k]);
        t0 = t0.max(u.min(v));
        t1 = t1.min(u.max(v));
    }
    let meets = t0 < t1;
    if !meets {
        return None;
    }
    let p = a + 0.5 * (t0 + t1) * d;
    (p.is_finite() && (0..3).all(|k| b.min[k] + tau < p[k] && p[k] < b.max[k] - tau)).then_some(p)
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
