//! The conformance suite every [`ScalarField`] implementor can run.
//!
//! [`check`] samples thousands of boxes (ordinary, tiny, huge, degenerate and
//! far away) and points, and verifies the field contract:
//!
//! - **enclosure**: `interval(b)` contains `value(p)` for corners and random
//!   points `p` of every box `b`;
//! - **sign**: known inside points are negative, outside points positive;
//! - **gradient**: `gradient(p)` matches central differences wherever the
//!   differences are stable (away from creases);
//! - **Lipschitz**: if claimed, `|f(p) - f(q)| <= L |p - q|` on random pairs;
//! - **bounds**: if claimed, the field is positive outside them;
//! - **surface access**: if offered, every sign change of the field along a
//!   random segment in a box is seen by at least one piece, and the pieces
//!   crossing at the sign change are oriented as the solid (negative on the
//!   inside).
//!
//! ```
//! use tp_field::{testing, Aabb, DVec3, Sphere};
//!
//! let mut c = testing::Conformance::new(Aabb::new(DVec3::splat(-2.0), DVec3::splat(2.0)));
//! c.inside = vec![DVec3::ZERO];
//! c.outside = vec![DVec3::new(1.5, 0.0, 0.0)];
//! let report = testing::check(&Sphere { radius: 1.0 }, &c).unwrap();
//! assert!(report.points >= 10_000);
//! ```

use glam::DVec3;

use crate::{Aabb, Mesh, Piece, RootCount, ScalarField, Surface};

/// The distance from `p` to triangle `abc` by brute force, written apart
/// from [`crate::MeshSdf`] so that tests can judge it: the projection on
/// the plane if it falls inside, else the nearest point of the three edges.
#[must_use]
pub fn triangle_distance(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let n = (b - a).cross(c - a);
    let nn = n.length_squared();
    if nn > 0.0 {
        let q = p - n * ((p - a).dot(n) / nn);
        let inside = [(a, b), (b, c), (c, a)]
            .iter()
            .all(|&(u, v)| (v - u).cross(q - u).dot(n) >= 0.0);
        if inside {
            return p.distance(q);
        }
    }
    let seg = |u: DVec3, v: DVec3| {
        let d = v - u;
        let t = if d.length_squared() > 0.0 {
            ((p - u).dot(d) / d.length_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        p.distance(u + t * d)
    };
    seg(a, b).min(seg(b, c)).min(seg(c, a))
}

/// The distance from `p` to the nearest triangle of `mesh`, by brute force
/// over all of them ([`triangle_distance`]).
#[must_use]
pub fn mesh_distance(mesh: &Mesh, p: DVec3) -> f64 {
    mesh.triangle_positions()
        .map(|[a, b, c]| triangle_distance(p, a, b, c))
        .fold(f64::INFINITY, f64::min)
}
pub use tp_mesh::testing::{corpus_dir, Rng};

/// The convex hull of `n` random points in the cube of half-size `size`
/// around `at` (drawn again until they span a volume).
pub fn random_convex(rng: &mut Rng, n: usize, size: f64, at: DVec3) -> Mesh {
    loop {
        let p: Vec<DVec3> = (0..n)
            .map(|_| {
                at + size
                    * DVec3::new(
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                    )
            })
            .collect();
        if let Some(h) = crate::convex_hull(&p) {
            return h;
        }
    }
}

/// What to check, where, and how hard.
#[derive(Clone, Debug)]
pub struct Conformance {
    /// The region to sample (far-away and huge boxes are derived from it).
    pub domain: Aabb,
    /// Points known to be inside (must be negative).
    pub inside: Vec<DVec3>,
    /// Points known to be outside (must be positive).
    pub outside: Vec<DVec3>,
    /// Random boxes for the enclosure check.
    pub boxes: usize,
    /// Random points per box, besides its corners.
    pub samples_per_box: usize,
    /// Points for the gradient check.
    pub gradient_points: usize,
    /// Allowed relative gradient error.
    pub gradient_tolerance: f64,
    /// Boxes for the surface-access check.
    pub piece_boxes: usize,
    /// Random seed; the same seed checks the same boxes.
    pub seed: u64,
}

impl Conformance {
    /// Default effort over `domain`.
    #[must_use]
    pub fn new(domain: Aabb) -> Self {
        Conformance {
            domain,
            inside: Vec::new(),
            outside: Vec::new(),
            boxes: 2000,
            samples_per_box: 6,
            gradient_points: 400,
            gradient_tolerance: 1e-5,
            piece_boxes: 60,
            seed: 0x5eed,
        }
    }
}

/// What [`check`] looked at.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ConformanceReport {
    /// Boxes whose interval was checked.
    pub boxes: usize,
    /// Point values checked against intervals.
    pub points: usize,
    /// Gradients compared with central differences.
    pub gradients: usize,
    /// Point pairs checked against the Lipschitz constant.
    pub lipschitz_pairs: usize,
    /// Sign changes along segments checked against the surface pieces.
    pub piece_crossings: usize,
    /// Sign changes located on a tiny segment that some piece crosses,
    /// checked for the orientation of the pieces there (one must be
    /// negative on the field's inside).
    pub oriented_crossings: usize,
    /// Segments checked for a sign change exactly when their pieces'
    /// crossings are odd (fields that claim
    /// [`Surface::sign_is_crossing_parity`]).
    pub parity_segments: usize,
    /// Sign changes along segments in one octant of a box checked against
    /// that octant's pieces from [`Surface::pieces_of_octants`].
    pub octant_crossings: usize,
    /// Boxes that [`Surface::meets_surface`] said no surface meets,
    /// checked for one sign at sample points.
    pub surfaceless_boxes: usize,
    /// Boxes for which [`Surface::meets_surface_restricted`] offered a
    /// restriction, checked for equal values at sample points.
    pub restricted_boxes: usize,
}

/// The first violation of the contract found.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConformanceError {
    /// The interval on a box misses a value at a point of the box.
    #[error("interval [{lo}, {hi}] on box {min}..{max} misses value {value} at {point}")]
    Enclosure {
        /// Box lower corner.
        min: DVec3,
        /// Box upper corner.
        max: DVec3,
        /// The point.
        point: DVec3,
        /// Its value.
        value: f64,
        /// Interval lower end.
        lo: f64,
        /// Interval upper end.
        hi: f64,
    },
    /// A known inside or outside point has the wrong sign.
    #[error("value {value} at {point}, expected {expected}")]
    Sign {
        /// The point.
        point: DVec3,
        /// Its value.
        value: f64,
        /// `"negative"` or `"positive"`.
        expected: &'static str,
    },
    /// The gradient disagrees with central differences.
    #[error("gradient {analytic} at {point}, central differences give {numeric}")]
    Gradient {
        /// The point.
        point: DVec3,
        /// The field's gradient.
        analytic: DVec3,
        /// Central differences.
        numeric: DVec3,
    },
    /// Too few points had stable central differences to compare.
    #[error("only {compared} of {tried} gradient points could be compared")]
    TooFewGradients {
        /// Compared.
        compared: usize,
        /// Tried.
        tried: usize,
    },
    /// The claimed Lipschitz constant is exceeded.
    #[error("|f({p}) - f({q})| = {diff} exceeds {lipschitz} * |p - q|")]
    Lipschitz {
        /// First point.
        p: DVec3,
        /// Second point.
        q: DVec3,
        /// Value difference.
        diff: f64,
        /// Claimed constant.
        lipschitz: f64,
    },
    /// A point outside the claimed bounds is not positive.
    #[error("value {value} at {point}, outside the claimed bounds")]
    Bounds {
        /// The point.
        point: DVec3,
        /// Its value.
        value: f64,
    },
    /// The field changes sign along a segment that no piece crosses.
    #[error("sign change on segment {a}..{b} seen by none of {pieces} pieces")]
    MissingPiece {
        /// Segment start.
        a: DVec3,
        /// Segment end.
        b: DVec3,
        /// Pieces offered for the box.
        pieces: usize,
    },
    /// Every piece crossing where the field changes sign is negative on the
    /// field's outside: the one carrying the surface is oriented against
    /// the whole solid.
    #[error("piece {piece} is oriented against the solid at {point} (field {field}, piece {value} just inside)")]
    MisorientedPiece {
        /// Where the field changes sign.
        point: DVec3,
        /// The piece's index in the box's list.
        piece: usize,
        /// The field just on the inner side.
        field: f64,
        /// The piece there.
        value: f64,
    },
    /// A field claiming [`Surface::sign_is_crossing_parity`] whose
    /// sign change along a segment disagrees with the parity of its
    /// pieces' crossings.
    #[error("sign change {changes} on segment {a}..{b}, but {crossings} piece crossings")]
    Parity {
        /// Segment start.
        a: DVec3,
        /// Segment end.
        b: DVec3,
        /// Whether the sign changes.
        changes: bool,
        /// Exact crossings of the box's pieces.
        crossings: usize,
    },
    /// `meets_surface` said no surface meets a box where the field changes
    /// sign.
    #[error("meets_surface says no surface meets {min}..{max}, but the sign changes at {point}")]
    SurfaceDenied {
        /// Box lower corner.
        min: DVec3,
        /// Box upper corner.
        max: DVec3,
        /// A point with the other sign than the box's centre.
        point: DVec3,
    },
    /// `meets_surface_restricted` answered otherwise than `meets_surface`,
    /// or offered a restriction that differs from the field on the box.
    #[error(
        "restriction on {min}..{max}: value {restricted} at {point}, the field's is {value} \
         (meets_surface {meets:?}, with the restriction {meets_restricted:?})"
    )]
    Restriction {
        /// Box lower corner.
        min: DVec3,
        /// Box upper corner.
        max: DVec3,
        /// The point compared (the box's centre for a different answer).
        point: DVec3,
        /// The field's value there.
        value: f64,
        /// The restriction's value there.
        restricted: f64,
        /// `meets_surface` on the box.
        meets: Option<bool>,
        /// The answer given with the restriction.
        meets_restricted: Option<bool>,
    },
}

fn random_box(rng: &mut Rng, domain: &Aabb, k: usize) -> Aabb {
    let size = domain.max_extent().max(1e-300);
    let c = rng.point_in(domain);
    match k % 8 {
        // tiny boxes, down to a few ulps
        0 => Aabb::from_center_half_extents(
            c,
            DVec3::splat(size * 10f64.powf(rng.range(-15.0, -9.0))),
        ),
        // huge boxes
        1 => {
            Aabb::from_center_half_extents(c, DVec3::splat(size * 10f64.powf(rng.range(0.0, 3.0))))
        }
        // degenerate: a point, a segment or a square
        2 => {
            let mut h = DVec3::new(rng.f64(), rng.f64(), rng.f64()) * 0.3 * size;
            let flat = (rng.next_u64() % 7) as usize + 1;
            for a in 0..3 {
                if flat & (1 << a) != 0 {
                    h[a] = 0.0;
                }
            }
            Aabb::from_center_half_extents(c, h)
        }
        // far away
        3 => {
            let dir = DVec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            );
            let far = domain.center() + dir * size * 10f64.powf(rng.range(2.0, 6.0));
            Aabb::from_center_half_extents(far, DVec3::splat(size * rng.f64()))
        }
        // ordinary boxes of log-uniform size
        _ => {
            let h = DVec3::new(rng.f64(), rng.f64(), rng.f64())
                * size
                * 10f64.powf(rng.range(-4.0, -0.3));
            Aabb::from_center_half_extents(c, h)
        }
    }
}

fn central(field: &dyn ScalarField, p: DVec3, h: f64) -> DVec3 {
    let d = |e: DVec3| (field.value(p + h * e) - field.value(p - h * e)) / (2.0 * h);
    DVec3::new(d(DVec3::X), d(DVec3::Y), d(DVec3::Z))
}

/// Runs the suite (see the module docs).
///
/// # Errors
/// The first [`ConformanceError`] found.
pub fn check(
    field: &dyn ScalarField,
    c: &Conformance,
) -> Result<ConformanceReport, ConformanceError> {
    let mut rng = Rng::new(c.seed);
    let mut report = ConformanceReport::default();
    let size = c.domain.max_extent();

    for &point in &c.inside {
        let value = field.value(point);
        if value.is_nan() || value >= 0.0 {
            return Err(ConformanceError::Sign {
                point,
                value,
                expected: "negative",
            });
        }
    }
    for &point in &c.outside {
        let value = field.value(point);
        if value.is_nan() || value <= 0.0 {
            return Err(ConformanceError::Sign {
                point,
                value,
                expected: "positive",
            });
        }
    }

    for k in 0..c.boxes {
        let b = random_box(&mut rng, &c.domain, k);
        let iv = field.interval(&b);
        report.boxes += 1;
        let mut pts: Vec<DVec3> = b.corners().to_vec();
        pts.push(b.center());
        for _ in 0..c.samples_per_box {
            pts.push(rng.point_in(&b));
        }
        for point in pts {
            let value = field.value(point);
            report.points += 1;
            if value.is_nan() || !iv.contains(value) && value.is_finite() {
                return Err(ConformanceError::Enclosure {
                    min: b.min,
                    max: b.max,
                    point,
                    value,
                    lo: iv.lo(),
                    hi: iv.hi(),
                });
            }
        }
    }

    let mut tried = 0;
    for _ in 0..c.gradient_points {
        let p = rng.point_in(&c.domain);
        let h = 1e-5 * size.max(1e-9);
        let (g1, g2) = (central(field, p, h), central(field, p, 0.5 * h));
        tried += 1;
        let scale = 1.0 + g1.length();
        if (g1 - g2).length() > 1e-4 * scale || !g1.is_finite() {
            continue; // a crease or a steep spot: differences are no oracle
        }
        let g = field.gradient(p);
        report.gradients += 1;
        if (g - g2).length() > c.gradient_tolerance.max(1e-4) * scale {
            return Err(ConformanceError::Gradient {
                point: p,
                analytic: g,
                numeric: g2,
            });
        }
    }
    if c.gradient_points > 0 && report.gradients * 4 < tried {
        return Err(ConformanceError::TooFewGradients {
            compared: report.gradients,
            tried,
        });
    }

    if let Some(lipschitz) = field.lipschitz() {
        for _ in 0..c.boxes.min(2000) {
            let (p, q) = (rng.point_in(&c.domain), rng.point_in(&c.domain));
            let diff = (field.value(p) - field.value(q)).abs();
            report.lipschitz_pairs += 1;
            if diff > lipschitz * p.distance(q) * (1.0 + 1e-9) + 1e-12 * (1.0 + size) {
                return Err(ConformanceError::Lipschitz {
                    p,
                    q,
                    diff,
                    lipschitz,
                });
            }
        }
    }

    if let Some(bounds) = field.bounds() {
        let wide = c.domain.union(&bounds).padded(0.5 * size);
        for _ in 0..c.boxes.min(2000) {
            let point = rng.point_in(&wide);
            if bounds.contains(point) {
                continue;
            }
            let value = field.value(point);
            if value.is_nan() || value <= 0.0 {
                return Err(ConformanceError::Bounds { point, value });
            }
        }
    }

    // The rest checks surface access.
    let Some(surface) = field.surface() else {
        return Ok(report);
    };
    let mut pieces: Vec<Piece> = Vec::new();
    for k in 0..c.piece_boxes {
        let b = Aabb::from_center_half_extents(
            rng.point_in(&c.domain),
            DVec3::splat(size * 10f64.powf(rng.range(-2.0, -0.5)) * (1.0 + (k % 3) as f64)),
        );
        check_restriction(field, surface, &b, &mut rng, &mut report)?;
        if surface.meets_surface(&b) == Some(false) {
            report.surfaceless_boxes += 1;
            let inside = field.value(b.center()) < 0.0;
            for _ in 0..20 {
                let point = rng.point_in(&b);
                if (field.value(point) < 0.0) != inside {
                    return Err(ConformanceError::SurfaceDenied {
                        min: b.min,
                        max: b.max,
                        point,
                    });
                }
            }
        }
        pieces.clear();
        if !surface.pieces(&b, &mut pieces) {
            continue;
        }
        for _ in 0..20 {
            let (a, e) = (rng.point_in(&b), rng.point_in(&b));
            let (fa, fe) = (field.value(a), field.value(e));
            if surface.sign_is_crossing_parity() {
                let mut crossings = Some(0usize);
                for p in &pieces {
                    crossings = match (crossings, p.count_crossings(a, e)) {
                        (Some(n), RootCount::Exact(k)) => Some(n + k),
                        _ => None,
                    };
                }
                if let Some(crossings) = crossings {
                    report.parity_segments += 1;
                    let changes = (fa < 0.0) != (fe < 0.0);
                    if changes != (crossings % 2 == 1) {
                        return Err(ConformanceError::Parity {
                            a,
                            b: e,
                            changes,
                            crossings,
                        });
                    }
                }
            }
            if (fa < 0.0) == (fe < 0.0) {
                continue;
            }
            report.piece_crossings += 1;
            let seen = pieces
                .iter()
                .any(|p| p.count_crossings(a, e) != RootCount::Exact(0));
            if !seen {
                return Err(ConformanceError::MissingPiece {
                    a,
                    b: e,
                    pieces: pieces.len(),
                });
            }
            check_orientation(field, &pieces, (a, fa), e, &mut report)?;
        }
        // The same for each octant's list from one query for the box.
        let c = b.center();
        let octants: [Aabb; 8] = std::array::from_fn(|i| Aabb::new(c, b.corners()[i]));
        let mut lists: [Vec<Piece>; 8] = Default::default();
        let ok = surface.pieces_of_octants(&b, &octants, &mut lists);
        // And from the query that lists each piece once, with masks.
        let (mut all, mut masks) = (Vec::new(), Vec::new());
        let ok_masked = surface.pieces_of_octants_masked(&b, &octants, &mut all, &mut masks);
        if masks.len() != all.len() {
            return Err(ConformanceError::MissingPiece {
                a: b.min,
                b: b.max,
                pieces: all.len(),
            });
        }
        for (i, o) in octants.iter().enumerate() {
            let masked: Vec<&Piece> = all
                .iter()
                .zip(&masks)
                .filter(|(_, &m)| m >> i & 1 == 1)
                .map(|(p, _)| p)
                .collect();
            let listed: Vec<&Piece> = lists[i].iter().collect();
            for (list, ok) in [(listed, ok[i]), (masked, ok_masked[i])] {
                if !ok {
                    continue;
                }
                for _ in 0..5 {
                    let (a, e) = (rng.point_in(o), rng.point_in(o));
                    if (field.value(a) < 0.0) == (field.value(e) < 0.0) {
                        continue;
                    }
                    report.octant_crossings += 1;
                    if !list
                        .iter()
                        .any(|p| p.count_crossings(a, e) != RootCount::Exact(0))
                    {
                        return Err(ConformanceError::MissingPiece {
                            a,
                            b: e,
                            pieces: list.len(),
                        });
                    }
                }
            }
        }
    }
    Ok(report)
}

/// [`Surface::meets_surface_restricted`] on `b`: the same answer as
/// [`Surface::meets_surface`], and a restriction offered must have the
/// field's values bit for bit at the box's corners and at random points of
/// it, one at a time and in a batch.
/// Bisects the segment `a -> e` (whose ends have opposite signs) down to a
/// tiny segment across the sign change. The pieces that change sign on it
/// include the one carrying the surface there (several when planes
/// coincide or at a crease); if every one of them is positive on the
/// field's negative side, that piece is oriented against the solid.
fn check_orientation(
    field: &dyn ScalarField,
    pieces: &[Piece],
    (a, fa): (DVec3, f64),
    e: DVec3,
    report: &mut ConformanceReport,
) -> Result<(), ConformanceError> {
    let (mut lo, mut hi) = (a, e);
    let lo_inside = fa < 0.0;
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if (field.value(mid) < 0.0) == lo_inside {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let (inner, outer) = if lo_inside { (lo, hi) } else { (hi, lo) };
    let mut crossing = pieces
        .iter()
        .enumerate()
        .filter(|(_, p)| (p.value(inner) < 0.0) != (p.value(outer) < 0.0))
        .peekable();
    let Some(&(i, first)) = crossing.peek() else {
        return Ok(());
    };
    report.oriented_crossings += 1;
    if crossing.any(|(_, p)| p.value(inner) < 0.0) {
        return Ok(());
    }
    Err(ConformanceError::MisorientedPiece {
        point: inner,
        piece: i,
        field: field.value(inner),
        value: first.value(inner),
    })
}

fn check_restriction(
    field: &dyn ScalarField,
    surface: &dyn Surface,
    b: &Aabb,
    rng: &mut Rng,
    report: &mut ConformanceReport,
) -> Result<(), ConformanceError> {
    let meets = surface.meets_surface(b);
    let (meets_restricted, sub) = surface.meets_surface_restricted(b);
    let error = |point: DVec3, value: f64, restricted: f64| ConformanceError::Restriction {
        min: b.min,
        max: b.max,
        point,
        value,
        restricted,
        meets,
        meets_restricted,
    };
    if meets != meets_restricted {
        return Err(error(b.center(), f64::NAN, f64::NAN));
    }
    let Some(sub) = sub else {
        return Ok(());
    };
    report.restricted_boxes += 1;
    let mut points: Vec<DVec3> = b.corners().to_vec();
    points.extend((0..24).map(|_| rng.point_in(b)));
    let (mut mine, mut theirs) = (vec![0.0; points.len()], vec![0.0; points.len()]);
    field.values(&points, &mut mine);
    sub.values(&points, &mut theirs);
    for (k, &p) in points.iter().enumerate() {
        let (v, r) = (field.value(p), sub.value(p));
        let same = |x: f64, y: f64| x.to_bits() == y.to_bits() || !x.is_finite();
        if !same(v, r) {
            return Err(error(p, v, r));
        }
        if !same(mine[k], theirs[k]) {
            return Err(error(p, mine[k], theirs[k]));
        }
    }
    Ok(())
}
