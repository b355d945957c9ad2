//! Maximum-margin linear programs in two and three variables (Seidel's
//! randomized incremental algorithm).
//!
//! The star-shape tests of the sampling criteria (DESIGN.md section 4, `C`
//! and `F3`) ask for a point `p` of a cell (or of a cell face) that lies
//! strictly on one side of every triangle plane meeting the cell, with a
//! margin. This module answers the underlying question once:
//!
//! > given half-spaces `a_i . x <= b_i` and a box `[lo, hi]`, find the point
//! > `x` of the box that maximizes `delta(x) = min_i (b_i - a_i . x) / |a_i|`.
//!
//! `delta(x)` is the Euclidean distance from `x` to the nearest constraint
//! plane, signed positive on the allowed side, so the optimum is the centre
//! of the largest ball inside the feasible region whose centre lies in the
//! box (a Chebyshev centre restricted to the box). The box only bounds
//! where `x` may go; it does not count in the margin (pass its faces as
//! constraints if they should). With the extra variable `delta` this is the
//! linear program `maximize delta  s.t.  a_i . x + |a_i| delta <= b_i,
//! lo <= x <= hi` in 3 ([`max_margin_2d`]) or 4 ([`max_margin_3d`])
//! variables, solved by Seidel's algorithm: expected time linear in the
//! number of constraints, one scratch allocation per call.
//!
//! [`star_point`] and [`star_point_2d`] wrap this for the criteria: they try
//! both sides of the planes and return a point whose margin exceeds the
//! caller's `tau`.
//!
//! ```
//! use tp_octree::lp::{max_margin_2d, HalfPlane, MarginStatus};
//! use tp_octree::DVec2;
//!
//! // The triangle x >= 0, y >= 0, x + y <= 2: incircle radius 2 - sqrt 2.
//! let triangle = [
//!     HalfPlane::new(DVec2::new(-1.0, 0.0), 0.0),
//!     HalfPlane::new(DVec2::new(0.0, -1.0), 0.0),
//!     HalfPlane::new(DVec2::new(1.0, 1.0), 2.0),
//! ];
//! let m = max_margin_2d(&triangle, DVec2::splat(-5.0), DVec2::splat(5.0))?;
//! let r = 2.0 - 2f64.sqrt();
//! assert_eq!(m.status, MarginStatus::Feasible);
//! assert!((m.delta - r).abs() < 1e-12);
//! assert!(m.point.distance(DVec2::splat(r)) < 1e-9);
//! # Ok::<(), tp_octree::lp::LpError>(())
//! ```
//!
//! # What is guaranteed
//! - The returned point always lies in the box, and the returned `delta` is
//!   **recomputed** from the caller's constraints at that point
//!   (`min_i (b_i - a_i . x) / |a_i|` in `f64`), never taken from the solver.
//!   A caller that accepts when `delta > tau` therefore relies only on that
//!   evaluation, not on the solver's internals: an inaccurate solve can
//!   only lose optimality (a false "no"), never produce a point whose
//!   reported margin it does not have.
//! - No panic, no endless loop and no NaN for any input: non-finite or
//!   out-of-range values and inverted boxes are an [`LpError`]; everything
//!   else returns a finite point and a delta that is finite, or `+inf` when
//!   no usable constraint is left ([`MarginStatus::Unconstrained`]).
//! - Bit-identical output for identical input (no threads, no global state;
//!   the shuffle is a fixed-seed SplitMix64 keyed by the constraint count).
//!
//! # Numerical behaviour
//! The solver runs in `f64` on a rescaled copy of the problem: the box is
//! translated to the origin and divided by its largest half-extent (so the
//! box is within `[-1, 1]^d`), every normal is made unit length and the
//! margin axis is recentred on a window of width at most `2 sqrt(d) + 2`
//! that provably contains the optimum. In those units:
//! - when Seidel's algorithm asks whether the current optimum must move, a
//!   constraint violated by at most `1e-13` (the feasibility tolerance, a few
//!   hundred ulps) counts as satisfied; the one-dimensional base case uses
//!   exact interval bounds;
//! - when a constraint or objective coefficient is eliminated onto a plane,
//!   a result smaller than `1e-12` times the magnitude of its operands is
//!   cancellation noise and is set to exactly zero (planes within about
//!   `1e-12` radians of parallel are treated as parallel);
//! - subproblems that look infeasible only through rounding (impossible in
//!   exact arithmetic, since the margin variable keeps the top problem
//!   feasible) do not fail: a constraint that no point of the current box
//!   can meet is skipped, and an empty interval in the base case resolves
//!   to its midpoint, clamped to the box. If a solve still produced a
//!   non-finite point, the box centre is used. All of this can only cost
//!   optimality, because the margin is recomputed afterwards.
//!
//! For inputs whose box and planes have comparable scale the optimal margin
//! is found to about `1e-12` times the box's half-extent (the tests check
//! `1e-9` against an exhaustive vertex enumeration, and `1e-12` on closed
//! forms). Recentring the margin axis rounds every offset to the precision
//! of the planes' distance `D` from the box, an absolute error of about
//! `1e-16 * D`; far planes therefore cost accuracy in proportion.
//!
//! When the optimum is not unique (a slab between parallel planes, a box
//! longer than it is wide) ties are broken lexicographically: largest `x`,
//! then `y`, then `z` among the points of largest margin, so the returned
//! point lies on the boundary of the optimal set, not at its middle.
//!
//! Inputs are limited to magnitudes at most [`MAX_ABS`] so that every
//! intermediate stays finite. A normal whose components are all below
//! [`MIN_NORMAL`] in magnitude (such as the normal of a zero-area triangle)
//! has no meaningful distance: it is skipped and counted in `ignored`.
//! Delta is a distance in the caller's units; the recomputation itself
//! rounds (relative error about `1e-16` of the magnitudes involved), so a
//! caller that needs strict separation should use a `tau` above that.

use glam::DVec2;
use tp_mc::tp_field::DVec3;

/// Largest accepted magnitude of any input value (box coordinates, normal
/// components, offsets). Larger or non-finite values are an [`LpError`].
pub const MAX_ABS: f64 = 1e100;

/// A normal whose components are all smaller than this in magnitude is
/// treated as zero: its constraint is skipped and counted in `ignored`.
pub const MIN_NORMAL: f64 = 1e-100;

/// Feasibility tolerance in the rescaled units (box half-extent 1).
const TOL: f64 = 1e-13;

/// Relative cancellation threshold used when eliminating a variable.
const CANCEL: f64 = 1e-12;

/// Maximum number of LP variables (3 coordinates and the margin).
const MAXV: usize = 4;

/// A half-plane `normal . x <= offset` in two dimensions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfPlane {
    /// Outward normal of the boundary line (need not be unit length).
    pub normal: DVec2,
    /// Right-hand side: the half-plane is `normal . x <= offset`.
    pub offset: f64,
}

impl HalfPlane {
    /// The half-plane `normal . x <= offset`.
    #[must_use]
    pub const fn new(normal: DVec2, offset: f64) -> Self {
        Self { normal, offset }
    }

    /// The half-plane bounded by the line through `point` with outward
    /// `normal` (the side `normal` points away from).
    #[must_use]
    pub fn through(point: DVec2, normal: DVec2) -> Self {
        Self {
            normal,
            offset: normal.dot(point),
        }
    }

    /// The complementary closed half-plane `-normal . x <= -offset`.
    #[must_use]
    pub fn flipped(self) -> Self {
        Self {
            normal: -self.normal,
            offset: -self.offset,
        }
    }

    /// Signed distance from `x` to the boundary line, positive inside:
    /// `(offset - normal . x) / |normal|`. Infinite or NaN for a zero normal.
    #[must_use]
    pub fn slack(&self, x: DVec2) -> f64 {
        (self.offset - self.normal.dot(x)) / self.normal.length()
    }
}

/// A half-space `normal . x <= offset` in three dimensions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfSpace {
    /// Outward normal of the boundary plane (need not be unit length).
    pub normal: DVec3,
    /// Right-hand side: the half-space is `normal . x <= offset`.
    pub offset: f64,
}

impl HalfSpace {
    /// The half-space `normal . x <= offset`.
    #[must_use]
    pub const fn new(normal: DVec3, offset: f64) -> Self {
        Self { normal, offset }
    }

    /// The half-space bounded by the plane through `point` with outward
    /// `normal`; for a triangle with outward normal this is its inner side.
    #[must_use]
    pub fn through(point: DVec3, normal: DVec3) -> Self {
        Self {
            normal,
            offset: normal.dot(point),
        }
    }

    /// The complementary closed half-space `-normal . x <= -offset`.
    #[must_use]
    pub fn flipped(self) -> Self {
        Self {
            normal: -self.normal,
            offset: -self.offset,
        }
    }

    /// Signed distance from `x` to the boundary plane, positive inside:
    /// `(offset - normal . x) / |normal|`. Infinite or NaN for a zero normal.
    #[must_use]
    pub fn slack(&self, x: DVec3) -> f64 {
        (self.offset - self.normal.dot(x)) / self.normal.length()
    }
}

/// What the recomputed margin says about the constraints.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MarginStatus {
    /// `delta >= 0`: the point satisfies every usable constraint.
    Feasible,
    /// `delta < 0`: no point of the box satisfies all usable constraints
    /// (up to the solver's tolerance); `-delta` is the smallest violation
    /// the solver found, a Chebyshev-style measure of how far from feasible.
    Infeasible,
    /// No usable constraint (none given, or all with a zero normal): the
    /// point is the box centre and `delta` is `+inf`.
    Unconstrained,
}

/// Result of [`max_margin_2d`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Margin2 {
    /// The maximizing point, always inside the box.
    pub point: DVec2,
    /// `min_i (offset_i - normal_i . point) / |normal_i|`, recomputed at
    /// `point` over the usable constraints (`+inf` if there are none).
    pub delta: f64,
    /// Sign classification of `delta`.
    pub status: MarginStatus,
    /// Number of constraints skipped for a zero normal (see [`MIN_NORMAL`]).
    pub ignored: usize,
}

impl Margin2 {
    /// Whether the point clears every usable constraint by more than `tau`
    /// (`delta > tau`; false for a NaN `tau`).
    #[must_use]
    pub fn accepts(&self, tau: f64) -> bool {
        self.delta > tau
    }
}

/// Result of [`max_margin_3d`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Margin3 {
    /// The maximizing point, always inside the box.
    pub point: DVec3,
    /// `min_i (offset_i - normal_i . point) / |normal_i|`, recomputed at
    /// `point` over the usable constraints (`+inf` if there are none).
    pub delta: f64,
    /// Sign classification of `delta`.
    pub status: MarginStatus,
    /// Number of constraints skipped for a zero normal (see [`MIN_NORMAL`]).
    pub ignored: usize,
}

impl Margin3 {
    /// Whether the point clears every usable constraint by more than `tau`
    /// (`delta > tau`; false for a NaN `tau`).
    #[must_use]
    pub fn accepts(&self, tau: f64) -> bool {
        self.delta > tau
    }
}

/// Invalid input to the margin LP.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum LpError {
    /// A box coordinate is NaN, infinite or larger than [`MAX_ABS`].
    #[error("box coordinate on axis {axis} is not finite or exceeds 1e100 in magnitude")]
    BoxOutOfRange {
        /// Axis index (0 = x).
        axis: usize,
    },
    /// The box has `lo > hi` on an axis.
    #[error("box is inverted on axis {axis}: lo {lo} > hi {hi}")]
    InvertedBox {
        /// Axis index (0 = x).
        axis: usize,
        /// Lower corner coordinate on that axis.
        lo: f64,
        /// Upper corner coordinate on that axis.
        hi: f64,
    },
    /// A constraint has a NaN, infinite or too large (> [`MAX_ABS`])
    /// normal component or offset.
    #[error("constraint {index} is not finite or exceeds 1e100 in magnitude")]
    ConstraintOutOfRange {
        /// Index of the constraint in the caller's slice.
        index: usize,
    },
}

/// Which side of the planes a star point found by [`star_point`] or
/// [`star_point_2d`] lies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// `normal . p <= offset - margin * |normal|` for every plane: the point
    /// is on the given (inner, for outward triangle normals) side.
    Inside,
    /// `normal . p >= offset + margin * |normal|` for every plane: the point
    /// is on the opposite side of all of them.
    Outside,
}

/// A point from which every given plane is seen from the same side, with a
/// margin (3D, see [`star_point`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StarPoint {
    /// The point, inside the box.
    pub point: DVec3,
    /// Its recomputed distance to the nearest plane (`> tau`; `+inf` when no
    /// plane is usable).
    pub margin: f64,
    /// The side of the planes the point lies on.
    pub side: Side,
}

/// A point from which every given line is seen from the same side, with a
/// margin (2D, see [`star_point_2d`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StarPoint2 {
    /// The point, inside the box.
    pub point: DVec2,
    /// Its recomputed distance to the nearest line (`> tau`; `+inf` when no
    /// line is usable).
    pub margin: f64,
    /// The side of the lines the point lies on.
    pub side: Side,
}

/// The point of the box `[lo, hi]` that maximizes the distance margin to the
/// half-planes `constraints` (see the [module docs](self)).
///
/// # Errors
/// [`LpError`] if a value is non-finite or above [`MAX_ABS`], or if
/// `lo > hi` on an axis. A degenerate box (`lo == hi`) is fine.
pub fn max_margin_2d(constraints: &[HalfPlane], lo: DVec2, hi: DVec2) -> Result<Margin2, LpError> {
    let sol = solve_margin(
        2,
        constraints.len(),
        |i| {
            let c = &constraints[i];
            ([c.normal.x, c.normal.y, 0.0], c.offset)
        },
        [lo.x, lo.y, 0.0],
        [hi.x, hi.y, 0.0],
    )?;
    Ok(Margin2 {
        point: DVec2::new(sol.point[0], sol.point[1]),
        delta: sol.delta,
        status: sol.status,
        ignored: sol.ignored,
    })
}

/// The point of the box `[lo, hi]` that maximizes the distance margin to the
/// half-spaces `constraints` (see the [module docs](self)).
///
/// # Errors
/// [`LpError`] if a value is non-finite or above [`MAX_ABS`], or if
/// `lo > hi` on an axis. A degenerate box (`lo == hi`) is fine.
pub fn max_margin_3d(constraints: &[HalfSpace], lo: DVec3, hi: DVec3) -> Result<Margin3, LpError> {
    let sol = solve_margin(
        3,
        constraints.len(),
        |i| {
            let c = &constraints[i];
            (c.normal.to_array(), c.offset)
        },
        lo.to_array(),
        hi.to_array(),
    )?;
    Ok(Margin3 {
        point: DVec3::from_array(sol.point),
        delta: sol.delta,
        status: sol.status,
        ignored: sol.ignored,
    })
}

/// A point of the box `[lo, hi]` that lies on the same side of every plane
/// with distance more than `tau` to each, if the margin LP finds one.
///
/// This is the cell star test of DESIGN.md section 4: with the planes of the
/// (outward oriented) triangles meeting a cell, a point on one side of all
/// of them sees every triangle from the same side. Both sides are tried
/// ([`Side::Inside`]: `normal . p <= offset` for all; [`Side::Outside`]: all
/// flipped) and the larger margin wins (ties go to `Inside`). For one side
/// only, call [`max_margin_3d`] with the planes as given or
/// [`HalfSpace::flipped`]. Planes with a zero normal are ignored; with no
/// usable plane the box centre is returned with margin `+inf`.
///
/// `tau` is the caller's acceptance margin (normally `>= 0`). Invalid input
/// (see [`LpError`]) and a NaN `tau` give `None`: no point is certified.
#[must_use]
pub fn star_point(planes: &[HalfSpace], lo: DVec3, hi: DVec3, tau: f64) -> Option<StarPoint> {
    let run = |sign: f64| {
        solve_margin(
            3,
            planes.len(),
            |i| {
                let c = &planes[i];
                ((c.normal * sign).to_array(), c.offset * sign)
            },
            lo.to_array(),
            hi.to_array(),
        )
        .ok()
    };
    let (inside, outside) = (run(1.0)?, run(-1.0)?);
    let (best, side) = if outside.delta > inside.delta {
        (outside, Side::Outside)
    } else {
        (inside, Side::Inside)
    };
    (best.delta > tau).then(|| StarPoint {
        point: DVec3::from_array(best.point),
        margin: best.delta,
        side,
    })
}

/// The face version of [`star_point`]: a point of the rectangle `[lo, hi]`
/// on the same side of every line with distance more than `tau` to each.
///
/// Same conventions as [`star_point`]: both sides are tried, ties go to
/// [`Side::Inside`], zero normals are ignored, invalid input or a NaN `tau`
/// give `None`.
#[must_use]
pub fn star_point_2d(lines: &[HalfPlane], lo: DVec2, hi: DVec2, tau: f64) -> Option<StarPoint2> {
    let run = |sign: f64| {
        solve_margin(
            2,
            lines.len(),
            |i| {
                let c = &lines[i];
                ([c.normal.x * sign, c.normal.y * sign, 0.0], c.offset * sign)
            },
            [lo.x, lo.y, 0.0],
            [hi.x, hi.y, 0.0],
        )
        .ok()
    };
    let (inside, outside) = (run(1.0)?, run(-1.0)?);
    let (best, side) = if outside.delta > inside.delta {
        (outside, Side::Outside)
    } else {
        (inside, Side::Inside)
    };
    (best.delta > tau).then(|| StarPoint2 {
        point: DVec2::new(best.point[0], best.point[1]),
        margin: best.delta,
        side,
    })
}

/// Dimension-independent result (unused coordinates are 0).
#[derive(Clone, Copy, Debug)]
struct Solution {
    point: [f64; 3],
    delta: f64,
    status: MarginStatus,
    ignored: usize,
}

/// A constraint `g . y <= h` of the internal LP (first `k` entries used).
#[derive(Clone, Copy, Debug)]
struct Row {
    g: [f64; MAXV],
    h: f64,
}

/// Lexicographic objectives: maximize `obj[0] . y`, then `obj[1] . y`, ...
/// A full basis makes the optimum unique, which Seidel's algorithm needs.
type Objectives = [[f64; MAXV]; MAXV];

fn in_range(v: f64) -> bool {
    v.is_finite() && v.abs() <= MAX_ABS
}

/// Validates, rescales, solves and recomputes the margin for `d` in {2, 3}.
fn solve_margin(
    d: usize,
    n: usize,
    fetch: impl Fn(usize) -> ([f64; 3], f64),
    lo: [f64; 3],
    hi: [f64; 3],
) -> Result<Solution, LpError> {
    for axis in 0..d {
        if !in_range(lo[axis]) || !in_range(hi[axis]) {
            return Err(LpError::BoxOutOfRange { axis });
        }
        if lo[axis] > hi[axis] {
            return Err(LpError::InvertedBox {
                axis,
                lo: lo[axis],
                hi: hi[axis],
            });
        }
    }
    for index in 0..n {
        let (a, b) = fetch(index);
        if !in_range(b) || a[..d].iter().any(|&v| !in_range(v)) {
            return Err(LpError::ConstraintOutOfRange { index });
        }
    }

    // Rescale: x = c + s * x', box [-r, r] with max r = 1.
    let mut c = [0.0; 3];
    let mut r = [0.0; 3];
    for q in 0..d {
        c[q] = 0.5 * lo[q] + 0.5 * hi[q];
        r[q] = (0.5 * hi[q] - 0.5 * lo[q]).max(0.0);
    }
    let s = r[..d].iter().fold(0.0f64, |m, &v| m.max(v)).max(MIN_NORMAL);
    for rq in &mut r[..d] {
        *rq = (*rq / s).min(1.0);
    }

    let k = d + 1; // variables: x'_0 .. x'_{d-1}, margin delta' at index d
    let mut rows: Vec<Row> = Vec::with_capacity(k * (n + 2 * k));
    let mut ignored = 0;
    let (mut min_hi, mut min_lo) = (f64::INFINITY, f64::INFINITY);
    for i in 0..n {
        let (a, b) = fetch(i);
        let m = a[..d].iter().fold(0.0f64, |m, &v| m.max(v.abs()));
        if m < MIN_NORMAL {
            ignored += 1;
            continue;
        }
        let mut u = [0.0; 3];
        for q in 0..d {
            u[q] = a[q] / m;
        }
        let len = u[..d].iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut g = [0.0; MAXV];
        let mut h = b / m / len;
        let mut spread = 0.0;
        for q in 0..d {
            g[q] = u[q] / len;
            h -= g[q] * c[q];
            spread += g[q].abs() * r[q];
        }
        h /= s;
        g[d] = 1.0;
        // Over the box, the margin this constraint allows is in
        // [h - spread, h + spread].
        min_hi = min_hi.min(h + spread);
        min_lo = min_lo.min(h - spread);
        rows.push(Row { g, h });
    }

    if rows.is_empty() {
        return Ok(Solution {
            point: c,
            delta: f64::INFINITY,
            status: MarginStatus::Unconstrained,
            ignored,
        });
    }

    // The optimal margin lies in [min_lo, min_hi]; widen by 1 so that neither
    // window bound is ever binding, and recentre the margin axis on it.
    let dmid = 0.5 * (min_lo + min_hi);
    let dhalf = 0.5 * (min_hi - min_lo) + 1.0;
    for row in &mut rows {
        row.h -= dmid;
    }
    let mut blo = [0.0; MAXV];
    let mut bhi = [0.0; MAXV];
    for q in 0..d {
        blo[q] = -r[q];
        bhi[q] = r[q];
    }
    blo[d] = -dhalf;
    bhi[d] = dhalf;

    // Maximize the margin, then x'_0, x'_1, ... to make the optimum unique.
    let mut obj: Objectives = [[0.0; MAXV]; MAXV];
    obj[0][d] = 1.0;
    for q in 0..d {
        obj[q + 1][q] = 1.0;
    }

    shuffle(&mut rows);
    let end = rows.len();
    let y = seidel(k, &mut rows, 0, end, &blo, &bhi, &obj);

    let mut point = c;
    let finite = y[..d].iter().all(|v| v.is_finite());
    if finite {
        for q in 0..d {
            point[q] = (c[q] + s * y[q]).max(lo[q]).min(hi[q]);
        }
    }

    // Recompute the margin from the caller's constraints.
    let mut delta = f64::INFINITY;
    for i in 0..n {
        let (a, b) = fetch(i);
        if a[..d].iter().all(|v| v.abs() < MIN_NORMAL) {
            continue;
        }
        let mut dot = 0.0;
        let mut len2 = 0.0;
        for q in 0..d {
            dot += a[q] * point[q];
            len2 += a[q] * a[q];
        }
        delta = delta.min((b - dot) / len2.sqrt());
    }
    let status = if delta >= 0.0 {
        MarginStatus::Feasible
    } else {
        MarginStatus::Infeasible
    };
    Ok(Solution {
        point,
        delta,
        status,
        ignored,
    })
}

/// Fisher-Yates with SplitMix64, seeded by a constant and the row count.
fn shuffle(rows: &mut [Row]) {
    let mut state =
        0x9E37_79B9_7F4A_7C15u64 ^ (rows.len() as u64).wrapping_mul(0xD1B5_4A32_D192_ED03);
    let mut next = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    for i in (1..rows.len()).rev() {
        let j = (next() % (i as u64 + 1)) as usize;
        rows.swap(i, j);
    }
}

fn dot(k: usize, a: &[f64; MAXV], b: &[f64; MAXV]) -> f64 {
    (0..k).map(|q| a[q] * b[q]).sum()
}

/// `x - f * y`, snapped to zero when it is within cancellation noise.
fn cancel(x: f64, fy: f64) -> f64 {
    let v = x - fy;
    if v.abs() <= CANCEL * (x.abs() + fy.abs()) {
        0.0
    } else {
        v
    }
}

/// Removes entry `p` of the first `k` entries.
fn drop_index(a: &[f64; MAXV], p: usize, k: usize) -> [f64; MAXV] {
    let mut out = [0.0; MAXV];
    let mut j = 0;
    for (q, &v) in a.iter().enumerate().take(k) {
        if q != p {
            out[j] = v;
            j += 1;
        }
    }
    out
}

/// `a - f * pivot` without entry `p` (of the first `k`), with cancellation
/// noise snapped to zero.
fn eliminate(a: &[f64; MAXV], f: f64, pivot: &[f64; MAXV], p: usize, k: usize) -> [f64; MAXV] {
    let mut out = [0.0; MAXV];
    let mut j = 0;
    for (q, (&x, &y)) in a.iter().zip(pivot).enumerate().take(k) {
        if q != p {
            out[j] = cancel(x, f * y);
            j += 1;
        }
    }
    out
}

/// Restricts `row` to the plane `pivot.g . y = pivot.h` by eliminating
/// `y_p`. The restricted row's slack equals the original row's slack at the
/// lifted point, so tolerances keep their meaning at every level.
fn reduce(row: &Row, pivot: &Row, p: usize, k: usize) -> Row {
    let f = row.g[p] / pivot.g[p];
    Row {
        g: eliminate(&row.g, f, &pivot.g, p, k),
        h: row.h - f * pivot.h,
    }
}

/// Lifts a point of the restricted problem back onto the pivot plane.
fn lift(w: &[f64; MAXV], pivot: &Row, p: usize, k: usize) -> [f64; MAXV] {
    let mut v = [0.0; MAXV];
    let mut j = 0;
    let mut rest = pivot.h;
    for (q, (vq, &gq)) in v.iter_mut().zip(&pivot.g).enumerate().take(k) {
        if q != p {
            *vq = w[j];
            rest -= gq * w[j];
            j += 1;
        }
    }
    v[p] = rest / pivot.g[p];
    v
}

/// The lexicographically best vertex of the box (the box is separable, so
/// each coordinate follows the first objective that cares about it).
fn box_vertex(k: usize, lo: &[f64; MAXV], hi: &[f64; MAXV], obj: &Objectives) -> [f64; MAXV] {
    let mut v = [0.0; MAXV];
    for q in 0..k {
        v[q] = match obj.iter().map(|o| o[q]).find(|&c| c != 0.0) {
            Some(c) if c > 0.0 => hi[q],
            Some(_) => lo[q],
            None => 0.5 * (lo[q] + hi[q]),
        };
    }
    v
}

/// Seidel's algorithm on `rows[start..end]` within the box `[lo, hi]` of
/// the first `k` variables. Rows pushed past `end` are scratch for the
/// recursion and are removed again before returning.
fn seidel(
    k: usize,
    rows: &mut Vec<Row>,
    start: usize,
    end: usize,
    lo: &[f64; MAXV],
    hi: &[f64; MAXV],
    obj: &Objectives,
) -> [f64; MAXV] {
    if k == 1 {
        return solve_1d(&rows[start..end], lo[0], hi[0], obj);
    }
    let mut v = box_vertex(k, lo, hi, obj);
    for i in start..end {
        let row = rows[i];
        if dot(k, &row.g, &v) - row.h <= TOL {
            continue;
        }
        // A row that no point of the box satisfies can only come from
        // rounding in a subproblem (the top problem is always feasible):
        // skip it rather than project onto a meaningless plane.
        let mut best = -row.h;
        for q in 0..k {
            best += (row.g[q] * lo[q]).min(row.g[q] * hi[q]);
        }
        if best > TOL {
            continue;
        }
        // The new optimum lies on this row's plane: eliminate the variable
        // with the largest coefficient and solve on the plane.
        let mut p = 0;
        for q in 1..k {
            if row.g[q].abs() > row.g[p].abs() {
                p = q;
            }
        }
        rows.truncate(end);
        let mut e = [0.0; MAXV];
        e[p] = 1.0;
        rows.push(reduce(&Row { g: e, h: hi[p] }, &row, p, k));
        e[p] = -1.0;
        rows.push(reduce(&Row { g: e, h: -lo[p] }, &row, p, k));
        for m in start..i {
            let earlier = rows[m];
            rows.push(reduce(&earlier, &row, p, k));
        }
        let mut sub_obj: Objectives = [[0.0; MAXV]; MAXV];
        for (o, so) in obj.iter().zip(sub_obj.iter_mut()) {
            *so = eliminate(o, o[p] / row.g[p], &row.g, p, k);
        }
        let sub_end = rows.len();
        let w = seidel(
            k - 1,
            rows,
            end,
            sub_end,
            &drop_index(lo, p, k),
            &drop_index(hi, p, k),
            &sub_obj,
        );
        rows.truncate(end);
        v = lift(&w, &row, p, k);
    }
    v
}

/// The one-variable base case: intersect the intervals, then follow the
/// first objective with a nonzero coefficient. An empty intersection (only
/// possible through rounding) falls back to its midpoint, clamped to the box.
fn solve_1d(rows: &[Row], lo: f64, hi: f64, obj: &Objectives) -> [f64; MAXV] {
    let (mut l, mut u) = (lo, hi);
    for row in rows {
        let g = row.g[0];
        if g > 0.0 {
            u = u.min(row.h / g);
        } else if g < 0.0 {
            l = l.max(row.h / g);
        }
    }
    let t = if l <= u {
        match obj.iter().map(|o| o[0]).find(|&c| c != 0.0) {
            Some(c) if c > 0.0 => u,
            Some(_) => l,
            None => 0.5 * (l + u),
        }
    } else {
        match (l.is_finite(), u.is_finite()) {
            (true, true) => 0.5 * (l + u),
            (true, false) => l,
            (false, true) => u,
            (false, false) => 0.5 * (lo + hi),
        }
        .max(lo)
        .min(hi)
    };
    let mut v = [0.0; MAXV];
    v[0] = t;
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shuffle_is_a_deterministic_permutation() {
        let make = || {
            (0..50)
                .map(|i| Row {
                    g: [i as f64, 0.0, 0.0, 0.0],
                    h: 0.0,
                })
                .collect::<Vec<_>>()
        };
        let (mut a, mut b) = (make(), make());
        shuffle(&mut a);
        shuffle(&mut b);
        let ka: Vec<f64> = a.iter().map(|r| r.g[0]).collect();
        let kb: Vec<f64> = b.iter().map(|r| r.g[0]).collect();
        assert_eq!(ka, kb);
        let mut sorted = ka.clone();
        sorted.sort_by(f64::total_cmp);
        assert_eq!(sorted, (0..50).map(|i| i as f64).collect::<Vec<_>>());
        assert_ne!(ka, sorted, "50 elements should not stay in order");
    }

    #[test]
    fn reduce_and_lift_preserve_slack() {
        let pivot = Row {
            g: [0.3, -0.9, 0.2, 1.0],
            h: 0.4,
        };
        let row = Row {
            g: [-0.5, 0.1, 0.7, 1.0],
            h: -0.2,
        };
        let p = 3;
        let red = reduce(&row, &pivot, p, 4);
        let w = [0.25, -0.5, 0.75, 0.0];
        let v = lift(&w, &pivot, p, 4);
        assert!((dot(4, &pivot.g, &v) - pivot.h).abs() < 1e-15);
        let slack_full = dot(4, &row.g, &v) - row.h;
        let slack_red = dot(3, &red.g, &w) - red.h;
        assert!((slack_full - slack_red).abs() < 1e-15);
    }

    #[test]
    fn cancel_snaps_noise_only() {
        assert_eq!(cancel(0.1 + 0.2, 0.3), 0.0);
        assert_eq!(cancel(1.0, 0.5), 0.5);
        assert_eq!(cancel(0.0, 0.0), 0.0);
    }

    #[test]
    fn one_dimensional_cases() {
        let mut obj: Objectives = [[0.0; MAXV]; MAXV];
        obj[0][0] = 1.0;
        let rows = [
            Row {
                g: [2.0, 0.0, 0.0, 0.0],
                h: 1.0,
            },
            Row {
                g: [-1.0, 0.0, 0.0, 0.0],
                h: 0.25,
            },
        ];
        let t = solve_1d(&rows, -1.0, 1.0, &obj)[0];
        assert!((t - 0.5).abs() < 1e-11);
        obj[0][0] = -1.0;
        let t = solve_1d(&rows, -1.0, 1.0, &obj)[0];
        assert!((t + 0.25).abs() < 1e-11);
        // Contradictory (only possible through rounding): midpoint, in box.
        let bad = [
            Row {
                g: [1.0, 0.0, 0.0, 0.0],
                h: -0.5,
            },
            Row {
                g: [-1.0, 0.0, 0.0, 0.0],
                h: -0.5,
            },
        ];
        let t = solve_1d(&bad, -1.0, 1.0, &obj)[0];
        assert!(t.abs() < 1e-11);
        // Tiny coefficients give infinite bounds, never NaN.
        let tiny = [
            Row {
                g: [1e-320, 0.0, 0.0, 0.0],
                h: -1.0,
            },
            Row {
                g: [-1e-320, 0.0, 0.0, 0.0],
                h: -1.0,
            },
        ];
        let t = solve_1d(&tiny, -1.0, 1.0, &obj)[0];
        assert!(t.is_finite() && (-1.0..=1.0).contains(&t));
    }

    #[test]
    fn box_vertex_follows_lexicographic_objectives() {
        let mut obj: Objectives = [[0.0; MAXV]; MAXV];
        obj[0] = [0.0, 0.0, 1.0, 0.0];
        obj[1] = [-1.0, 0.0, 5.0, 0.0];
        obj[2] = [0.0, 1.0, 0.0, 0.0];
        let v = box_vertex(3, &[-1.0, -2.0, -3.0, 0.0], &[1.0, 2.0, 3.0, 0.0], &obj);
        assert_eq!(&v[..3], &[-1.0, 2.0, 3.0]);
        // Objectives past the first k still break ties after a projection.
        let mut obj: Objectives = [[0.0; MAXV]; MAXV];
        obj[1] = [1.0, 0.0, 0.0, 0.0];
        obj[3] = [0.0, -1.0, 0.0, 0.0];
        let v = box_vertex(2, &[-1.0, -2.0, 0.0, 0.0], &[1.0, 2.0, 0.0, 0.0], &obj);
        assert_eq!(&v[..2], &[1.0, -2.0]);
    }
}
