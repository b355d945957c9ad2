//! Maximum-margin linear programs in two and three variables (Seidel's
//! randomized incremental algorithm).
//!
//! The star-shape tests of the sampling criteria (docs/design.md section 4, `C`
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

mod seidel;

use seidel::solve_margin;

/// Largest accepted magnitude of any input value (box coordinates, normal
/// components, offsets). Larger or non-finite values are an [`LpError`].
pub const MAX_ABS: f64 = 1e100;

/// A normal whose components are all smaller than this in magnitude is
/// treated as zero: its constraint is skipped and counted in `ignored`.
pub const MIN_NORMAL: f64 = 1e-100;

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
/// This is the cell star test of docs/design.md section 4: with the planes of the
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
