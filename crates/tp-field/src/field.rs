//! The scalar-field contract.

use std::sync::Arc;

use glam::{DAffine3, DVec3};

use crate::poly::{Poly3, RootCount};
use crate::{Aabb, Interval};

/// A scalar field `f: R^3 -> R` describing a solid: **negative inside**, zero
/// on the boundary, positive outside.
///
/// Object safe; use `&dyn ScalarField` or `Arc<dyn ScalarField>` where the
/// field is chosen at run time, and generics in hot loops.
///
/// # Contract
/// - [`value`](ScalarField::value) is the field at a point (finite for finite
///   points).
/// - [`interval`](ScalarField::interval) **encloses** every value the field
///   takes on the closed box, including the effect of rounding. Every
///   topological guarantee of tp rests on this; the [`crate::testing`]
///   conformance suite checks it.
/// - [`lipschitz`](ScalarField::lipschitz), when `Some(L)`, bounds
///   `|f(p) - f(q)| <= L |p - q|`. Signed distance fields have `L = 1`.
///
/// # What certification needs
/// `value` and `interval` are enough to evaluate and to extract on a
/// uniform grid, but the certified octree (tp-octree) also needs:
/// - **surface access**: [`surface`](ScalarField::surface) returning a
///   [`Surface`] whose [`pieces`](Surface::pieces) lists every piece of the
///   boundary that may meet a box (algebraic patches of degree at most 4,
///   or mesh triangles), oriented against the whole solid; without it every
///   surface cell is reported uncertified;
/// - **a domain**: [`bounds`](ScalarField::bounds), a box the solid lies
///   in (or the `domain` of tp-octree's `Options`); without one the extraction is refused
///   as unbounded.
///
/// The conformance suite [`crate::testing::check`] checks all of it,
/// including the orientation of the pieces.
pub trait ScalarField: Send + Sync {
    /// The field at `p`.
    fn value(&self, p: DVec3) -> f64;

    /// An interval enclosing every value of the field on `b`.
    fn interval(&self, b: &Aabb) -> Interval;

    /// The gradient at `p`. The default uses central differences with a step
    /// of `1e-6` (relative to `|p|`, at least `1e-9`); implementors with an
    /// analytic gradient override it.
    fn gradient(&self, p: DVec3) -> DVec3 {
        let h = 1e-6 * p.abs().max_element().max(1e-3);
        let d = |e: DVec3| (self.value(p + h * e) - self.value(p - h * e)) / (2.0 * h);
        DVec3::new(d(DVec3::X), d(DVec3::Y), d(DVec3::Z))
    }

    /// The field at every point of `points`, written to `out`.
    ///
    /// # Panics
    /// If `out` is shorter than `points`.
    fn values(&self, points: &[DVec3], out: &mut [f64]) {
        assert!(out.len() >= points.len(), "output slice too short");
        for (o, &p) in out.iter_mut().zip(points) {
            *o = self.value(p);
        }
    }

    /// A Lipschitz constant, if one is known.
    fn lipschitz(&self) -> Option<f64> {
        None
    }

    /// Whether the field is at least the Euclidean distance to the solid at
    /// every point outside it: true for exact signed distances (spheres,
    /// boxes, capsules, meshes, their similarity transforms) and unions of
    /// such. Then the solid grown by `r` (`Offset`) lies within `r` of the
    /// bounds. The default is false.
    fn is_distance_outside(&self) -> bool {
        false
    }

    /// A box containing every point where the field is `<= 0` (the solid),
    /// or `None` if the solid is unbounded (a half-space, a complement) or
    /// no box is known. Outside this box the field is positive.
    fn bounds(&self) -> Option<Aabb> {
        None
    }

    /// Surface access, when the field can list the pieces of its boundary
    /// (algebraic patches, mesh triangles): what the certified octree's
    /// criteria run on. `None` (the default) for a field that cannot.
    fn surface(&self) -> Option<&dyn Surface> {
        None
    }
}

/// Surface access of a [`ScalarField`], reached through
/// [`ScalarField::surface`]: the pieces of the boundary that meet a box,
/// and the queries the octree's optimisations ask of them. Only
/// [`Surface::pieces`] is required; the rest have defaults built on it that
/// a field overrides where it can answer faster (a mesh's hierarchy) or
/// knows more (a union's restrictions, a mesh's crossing parity).
pub trait Surface: Send + Sync {
    /// Appends to `out` the pieces of the boundary that may meet the box
    /// `b` (a superset is allowed, a missing piece is not), each oriented so
    /// that its [`Piece::value`] is negative on the side of the whole
    /// solid's inside. Returns `false` if the list for `b` is incomplete
    /// (then `out` must not be used).
    fn pieces(&self, b: &Aabb, out: &mut Vec<Piece>) -> bool;

    /// [`Surface::pieces`] for each of the eight `octants` of the box
    /// `parent` (they lie in it): appends to `out[i]` the pieces that may
    /// meet `octants[i]` and returns whether each list is complete. The
    /// default asks for each octant; a field whose hierarchy answers one
    /// query for the parent faster and then sorts its answer among the
    /// octants (a mesh) does that.
    fn pieces_of_octants(
        &self,
        parent: &Aabb,
        octants: &[Aabb; 8],
        out: &mut [Vec<Piece>; 8],
    ) -> [bool; 8] {
        let _ = parent;
        let mut ok = [false; 8];
        for ((b, o), k) in octants.iter().zip(out.iter_mut()).zip(&mut ok) {
            *k = self.pieces(b, o);
        }
        ok
    }

    /// [`Surface::pieces_of_octants`] with each piece listed once:
    /// appends to `out` the pieces that may meet some octant and to `masks`
    /// one mask per piece, bit `i` set if it may meet `octants[i]`; the
    /// pieces with bit `i`, in order, are a list for `octants[i]` (complete
    /// where the returned flag `i` says so). The default concatenates the
    /// octants' lists; a field whose octants share pieces (a mesh's
    /// triangles across octant boundaries) lists each once.
    fn pieces_of_octants_masked(
        &self,
        parent: &Aabb,
        octants: &[Aabb; 8],
        out: &mut Vec<Piece>,
        masks: &mut Vec<u8>,
    ) -> [bool; 8] {
        let mut lists: [Vec<Piece>; 8] = Default::default();
        let ok = self.pieces_of_octants(parent, octants, &mut lists);
        for (i, list) in lists.into_iter().enumerate() {
            masks.extend(std::iter::repeat_n(1u8 << i, list.len()));
            out.extend(list);
        }
        ok
    }

    /// Whether the surface may meet the box `b`, from surface access:
    /// `Some(false)` only when no piece of it does (the field then has one
    /// sign on `b`), `Some(true)` when a piece may, `None` when the field
    /// cannot tell. The default lists the
    /// [`Surface::pieces`]; fields that can stop at the first piece
    /// found (a mesh's hierarchy) do.
    fn meets_surface(&self, b: &Aabb) -> Option<bool> {
        let mut out = Vec::new();
        self.pieces(b, &mut out).then_some(!out.is_empty())
    }

    /// Whether the pieces that may meet `b` all lie exactly in planes as
    /// `planes` allows ([`crate::coplanar::few_planes`]); if so they are
    /// appended to `out` (else `out` holds some of them and must not be
    /// used). The default lists the [`Surface::pieces`]; a mesh stops at
    /// the first triangle off the planes it allows.
    fn pieces_in_few_planes(
        &self,
        b: &Aabb,
        planes: crate::coplanar::FewPlanes,
        out: &mut Vec<Piece>,
    ) -> bool {
        self.pieces(b, out) && crate::coplanar::few_planes(out, planes)
    }

    /// [`Surface::meets_surface`], and with it, where there is one, a
    /// field that equals this one on `b` and is cheaper to evaluate there:
    /// for a union, the one operand that lies below all the others across
    /// `b` (away from where the operands' surfaces meet). Equal means the
    /// same value bit for bit at every point of `b` where this field's
    /// operands are finite, so the same signs and surface; its enclosures,
    /// pieces and Lipschitz bound are valid for this field on `b`. An octree
    /// evaluates `b`'s sub-boxes with it. The default finds none.
    fn meets_surface_restricted(&self, b: &Aabb) -> (Option<bool>, Option<&dyn ScalarField>) {
        (self.meets_surface(b), None)
    }

    /// Where the segment `a -> b` crosses the surface, for a field that can
    /// tell cheaply and exactly that it crosses exactly once (a mesh's
    /// distance field: one triangle crossed, counted with exact
    /// predicates); `None` when it cannot, and then callers find the point
    /// otherwise (from [`Surface::pieces`] or by root refinement).
    fn crossing_point(&self, a: DVec3, b: DVec3) -> Option<DVec3> {
        let _ = (a, b);
        None
    }

    /// Whether this field's sign is the parity of its surface crossings:
    /// along any segment whose ends are off the surface, the sign changes
    /// exactly when the segment crosses the [`Surface::pieces`] that
    /// meet it an odd number of times, counted exactly (every piece a
    /// triangle in world coordinates, crossings by exact predicates with a
    /// consistent rule for segments through shared edges and vertices).
    /// Then the sign at one point and the crossing counts give the signs
    /// of its neighbours without evaluating the field: an octree derives
    /// most of its corners' signs that way. True for the distance to a
    /// mesh verified to be a closed oriented manifold without
    /// self-intersections (the boundary of a solid); the default is false.
    fn sign_is_crossing_parity(&self) -> bool {
        false
    }

    /// Whether the field's magnitude is the exact Euclidean distance to the
    /// union of its pieces (a mesh's distance field): then an offset of it
    /// by `r` is the set at distance `r`, whose pieces are the pieces'
    /// offsets (planes, cylinders and spheres; `Offset`). The default is
    /// false.
    fn is_distance(&self) -> bool {
        false
    }

    /// The field's own frame, when it is a node placed by a similarity:
    /// `Some((m, inner))` when the field is `s * inner(m^-1 p)` (`s` the
    /// similarity's scale), so that the octree can extract `inner` in its
    /// frame and map the mesh by `m`. There a placed part's faces are
    /// aligned with the lattice and the coincident faces of its operands
    /// lie exactly in one plane (ADR 0011). The default has none.
    fn placed(&self) -> Option<(crate::Similarity, &dyn ScalarField)> {
        None
    }
}

/// The geometry of a [`Piece`].
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum PieceSurface {
    /// The zero set of a polynomial of degree at most 4.
    Algebraic(Poly3),
    /// A mesh triangle, counter-clockwise seen from outside.
    Triangle([DVec3; 3]),
}

/// One piece of a field's boundary surface, as handed out by
/// [`Surface::pieces`]: a surface in its own local frame, the map from
/// world coordinates into that frame, and its orientation relative to the
/// whole solid.
///
/// A piece covers a superset of the actual boundary (a cylinder's side is
/// the whole infinite quadric): a crossing of a piece is on the solid's
/// boundary only if the whole field changes sign there. The criteria of the
/// octree filter them that way.
#[derive(Clone, Debug, PartialEq)]
pub struct Piece {
    /// The surface in local coordinates.
    pub surface: PieceSurface,
    /// World to local coordinates.
    pub to_local: DAffine3,
    /// `true` when the solid's inside is where the local surface function is
    /// positive (a subtracted or complemented operand).
    pub flipped: bool,
}

impl Piece {
    /// The oriented surface function at world point `p`: negative on the
    /// side of the solid's inside (not a distance).
    #[must_use]
    pub fn value(&self, p: DVec3) -> f64 {
        let q = self.to_local.transform_point3(p);
        let v = match &self.surface {
            PieceSurface::Algebraic(poly) => poly.value(q),
            PieceSurface::Triangle([a, b, c]) => (*b - *a).cross(*c - *a).dot(q - *a),
        };
        if self.flipped {
            -v
        } else {
            v
        }
    }

    /// Certified number of crossings of the piece with the open world
    /// segment `(a, b)`.
    ///
    /// The segment's endpoints are mapped to the local frame in floating
    /// point; the count is exact for the mapped segment.
    #[must_use]
    pub fn count_crossings(&self, a: DVec3, b: DVec3) -> RootCount {
        let (la, lb) = (
            self.to_local.transform_point3(a),
            self.to_local.transform_point3(b),
        );
        match &self.surface {
            PieceSurface::Algebraic(poly) => poly.count_crossings(la, lb),
            PieceSurface::Triangle(t) => crate::mesh_sdf::triangle_piece_crossings(t, la, lb),
        }
    }
}

macro_rules! forward {
    ($($t:ty),*) => {$(
        impl<F: ScalarField + ?Sized> ScalarField for $t {
            fn value(&self, p: DVec3) -> f64 {
                (**self).value(p)
            }
            fn interval(&self, b: &Aabb) -> Interval {
                (**self).interval(b)
            }
            fn gradient(&self, p: DVec3) -> DVec3 {
                (**self).gradient(p)
            }
            fn values(&self, points: &[DVec3], out: &mut [f64]) {
                (**self).values(points, out)
            }
            fn lipschitz(&self) -> Option<f64> {
                (**self).lipschitz()
            }
            fn is_distance_outside(&self) -> bool {
                (**self).is_distance_outside()
            }
            fn bounds(&self) -> Option<Aabb> {
                (**self).bounds()
            }
            fn surface(&self) -> Option<&dyn Surface> {
                (**self).surface()
            }
        }
    )*};
}

forward!(&F, Box<F>, Arc<F>);
