//! The certified adaptive octree: its leaves, samples and hints, built
//! level by level ([`Octree::build`]).
//!
//! - `options`: what a build is asked for ([`Options`], [`Eps`]) and what
//!   its leaves are ([`Leaf`], [`LeafKind`], [`Criterion`]);
//! - `lattice`: the lattice and every packed key of it;
//! - `samples`: the field's samples at lattice points;
//! - `build`: the level loop;
//! - `classify`: one level's cells, at and below the eps level in groups
//!   of eight siblings;
//! - `parity`: signs from crossing parity (ADR 0009);
//! - `hints`: what the build records for the polygonizer;
//! - `flat`: cells larger than eps whose surface lies in one plane.

use rustc_hash::FxHashMap;
use tp_field::{Aabb, DVec3, ScalarField};

mod build;
mod classify;
mod flat;
mod hints;
pub(crate) mod lattice;
mod options;
mod parity;
mod samples;

pub(crate) use build::Forced;
pub(crate) use hints::Hints;
use lattice::{CellKey, PointKey};
use lattice::{Corner, FaceKey};
pub use options::{
    Criterion, Eps, Leaf, LeafKind, Options, DEFAULT_EXTRA_DEPTH, DEFAULT_FEATURE_ANGLE,
    FLAT_LEVELS, MAX_DEPTH,
};
use samples::Samples;

/// An adaptive octree whose leaves passed (or are reported as failing) the
/// sampling criteria; see the [crate docs](crate).
pub struct Octree {
    origin: DVec3,
    width: f64,
    depth: u32,
    eps: f64,
    /// The first level whose cells are at most `eps` on a side.
    eps_level: u32,
    corners: Samples,
    /// The samples taken below the eps level again, in a map small enough
    /// to stay in cache: the extraction asks for many lattice points of
    /// those levels (face centres, edge midpoints of leaves) that were
    /// mostly never sampled.
    deep: FxHashMap<PointKey, f64>,
    leaves: Vec<Leaf>,
    /// What the polygonizer needs to know of the leaves beyond their
    /// corners' signs.
    hints: Hints,
    /// The field each leaf was certified with: 0 for the whole field, `k`
    /// for the restriction `restrictions[k - 1]` (found by the field's
    /// [`tp_field::Surface::meets_surface_restricted`] on a box, from the field
    /// with the index it holds), which is the whole field on the leaf.
    owners: Vec<u32>,
    restrictions: Vec<(u32, Aabb)>,
    /// The cosine of [`Options::feature_angle`], `None` without sharp
    /// features: the polygonizer's crease angle.
    crease_cos: Option<f64>,
    /// The certified leaves larger than eps ([`Options::flat_cells`]), by
    /// leaf index, with the planes the surface lies in there.
    flat: Vec<(u32, crate::planar::Planar)>,
}

impl std::fmt::Debug for Octree {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Octree")
            .field("domain", &self.domain())
            .field("depth", &self.depth)
            .field("eps", &self.eps)
            .field("corners", &self.corners.len())
            .field("leaves", &self.leaves.len())
            .finish()
    }
}

/// [`Hints::plain`] of a leaf whose loops need the general polygonizer.
pub(crate) const NOT_PLAIN: u8 = 0x80;

impl Octree {
    /// An octree from given leaves and samples (for tests of the
    /// extraction on hand-made configurations).
    #[cfg(test)]
    pub(crate) fn from_parts(depth: u32, leaves: Vec<Leaf>, samples: &[([u32; 3], f64)]) -> Self {
        let deep: FxHashMap<PointKey, f64> = samples
            .iter()
            .map(|&(p, v)| (PointKey::new(p), v))
            .collect();
        let mut corners = Samples::default();
        corners.insert_all(&deep.iter().map(|(&k, &v)| (k, v)).collect::<Vec<_>>());
        let n = leaves.len();
        let cases = leaves
            .iter()
            .map(|l| {
                let s = 1 << (depth - l.level);
                (0..8).fold(0u8, |acc, c| {
                    let v = corners.get(PointKey::new(Corner::new(c).of(l.min, s)));
                    acc | u8::from(v.is_some_and(|v| v < 0.0)) << c
                })
            })
            .collect();
        Octree {
            origin: DVec3::ZERO,
            width: f64::from(1u32 << depth),
            depth,
            eps: 1.0,
            eps_level: depth,
            deep,
            corners,
            hints: Hints::with(cases, vec![NOT_PLAIN; n], FxHashMap::default()),
            leaves,
            owners: vec![0; n],
            restrictions: Vec::new(),
            crease_cos: None,
            flat: Vec::new(),
        }
    }

    /// The world point of a lattice point.
    #[inline]
    pub(crate) fn point(&self, p: [u32; 3]) -> DVec3 {
        let scale = self.width / f64::from(1u32 << self.depth);
        self.origin + DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])) * scale
    }

    fn cell_box(&self, m: [u32; 3], s: u32) -> Aabb {
        Aabb::new(self.point(m), self.point([m[0] + s, m[1] + s, m[2] + s]))
    }

    /// The sampled field value at a lattice point, if it was sampled; for
    /// a point whose sign was derived from exact crossing counts instead
    /// (a verified closed mesh at the eps level, ADR 0009), that sign times
    /// `f64::MIN_POSITIVE` (no magnitude was computed).
    #[must_use]
    pub fn value_at(&self, p: [u32; 3]) -> Option<f64> {
        self.corners.get(PointKey::new(p))
    }

    /// Whether cells of lattice size `s` (a power of two) are below the eps
    /// level.
    fn below_eps(&self, s: u32) -> bool {
        self.depth - s.trailing_zeros() > self.eps_level
    }

    /// [`Octree::value_at`] for a point `p` that lies on the lattice of
    /// cells of size `s` but not on that of size `2 * s` (the centre of a
    /// face or the midpoint of an edge of size `2 * s`): only cells of size
    /// `s` or smaller can have sampled it, so below the eps level the
    /// small map of those samples answers.
    pub(crate) fn value_at_size(&self, p: [u32; 3], s: u32) -> Option<f64> {
        if self.below_eps(s) {
            self.deep.get(&PointKey::new(p)).copied()
        } else {
            self.value_at(p)
        }
    }

    /// The field each leaf was certified with (index into
    /// [`Octree::restricted_fields`]).
    pub(crate) fn leaf_owner(&self, i: usize) -> u32 {
        self.owners[i]
    }

    /// The fields the leaves were certified with, from the whole `field`
    /// the tree was built on: it first, then its restrictions found again
    /// (the same calls on the same boxes). Only `field` if one of them is
    /// not found (another field than the tree's).
    pub(crate) fn restricted_fields<'f>(
        &self,
        field: &'f dyn ScalarField,
    ) -> Vec<&'f dyn ScalarField> {
        let mut list = vec![field];
        for &(from, b) in &self.restrictions {
            let surface = list[from as usize].surface();
            match surface.map_or((None, None), |sf| sf.meets_surface_restricted(&b)) {
                (Some(true), Some(f)) => list.push(f),
                _ => return vec![field; self.restrictions.len() + 1],
            }
        }
        list
    }

    /// The cosine of the feature angle the tree was built with, `None`
    /// without sharp features.
    pub(crate) fn crease_cos(&self) -> Option<f64> {
        self.crease_cos
    }

    /// The diagonal of a cell of the eps level (of the deepest, for a
    /// tree too shallow to reach it): the Hausdorff bound of every surface
    /// leaf but the flat ones.
    pub(crate) fn eps_diagonal(&self) -> f64 {
        let level = self.eps_level.min(self.depth);
        self.cell_box([0; 3], self.lattice_size(level)).diagonal()
    }

    /// The planes of leaf `i` if it is a certified leaf larger than eps
    /// ([`Options::flat_cells`]): the surface in it is where their regions
    /// of different sign meet.
    pub(crate) fn planar(&self, i: usize) -> Option<&crate::planar::Planar> {
        self.flat
            .binary_search_by_key(&(i as u32), |f| f.0)
            .ok()
            .map(|k| &self.flat[k].1)
    }

    /// The corner signs of leaf `i` (bit `c`: corner `c` negative) if it
    /// is a certified surface leaf.
    pub(crate) fn leaf_case(&self, i: usize) -> Option<u8> {
        (self.leaves[i].kind == LeafKind::Surface).then(|| self.hints.cases[i])
    }

    /// For a certified surface leaf at or below the eps level with no
    /// double crossing on its edges and no split neighbour across a face
    /// or an edge (so no sampled point inside its faces and edges): its
    /// case and the star sides of its faces with four crossings. Its loops
    /// are then those of a lone cell with these signs.
    pub(crate) fn plain_leaf(&self, i: usize) -> Option<(u8, u8)> {
        let (leaf, plain) = (&self.leaves[i], self.hints.plain[i]);
        if plain == NOT_PLAIN || leaf.level < self.eps_level || leaf.kind != LeafKind::Surface {
            return None;
        }
        if self
            .hints
            .is_beside_split(CellKey::new(leaf.min, leaf.level))
        {
            return None;
        }
        Some((self.hints.cases[i], plain))
    }

    /// The octree of one certified surface leaf (level 0 of depth 1) with
    /// corner signs `case` and star sides `face_neg` on every face: what
    /// the polygonizer's loops of a plain leaf are computed on.
    pub(crate) fn lone_cell(case: u8, face_neg: u8) -> Self {
        let leaf = Leaf {
            level: 0,
            min: [0; 3],
            kind: LeafKind::Surface,
        };
        let corners: Vec<(PointKey, f64)> = (0..8)
            .map(|c| {
                (
                    PointKey::new(Corner::new(c).of([0; 3], 2)),
                    if case >> c & 1 == 1 { -1.0 } else { 1.0 },
                )
            })
            .collect();
        let face_neg = (0..6)
            .map(|f| {
                let axis = f / 2;
                let mut o = [0; 3];
                o[axis] = 2 * (f as u32 % 2);
                (FaceKey::new(o, axis, 1), face_neg >> f & 1 == 1)
            })
            .collect();
        Octree {
            origin: DVec3::ZERO,
            width: 2.0,
            depth: 1,
            eps: 2.0,
            eps_level: 0,
            corners: {
                let mut samples = Samples::default();
                samples.insert_all(&corners);
                samples
            },
            deep: FxHashMap::default(),
            leaves: vec![leaf],
            hints: Hints::with(vec![case], vec![NOT_PLAIN], face_neg),
            owners: vec![0],
            restrictions: Vec::new(),
            crease_cos: None,
            flat: Vec::new(),
        }
    }

    /// What the build recorded for the polygonizer.
    pub(crate) fn hints(&self) -> &Hints {
        &self.hints
    }

    /// The leaves, level by level, each level in a fixed order.
    #[must_use]
    pub fn leaves(&self) -> &[Leaf] {
        &self.leaves
    }

    /// The world box of a leaf.
    #[must_use]
    pub fn leaf_box(&self, leaf: &Leaf) -> Aabb {
        self.cell_box(leaf.min, self.lattice_size(leaf.level))
    }

    /// A leaf's edge length in lattice units.
    #[must_use]
    pub fn lattice_size(&self, level: u32) -> u32 {
        1 << (self.depth - level)
    }

    /// The subdivided (cubic) domain.
    #[must_use]
    pub fn domain(&self) -> Aabb {
        Aabb::new(self.origin, self.origin + DVec3::splat(self.width))
    }

    /// The deepest level allowed.
    #[must_use]
    pub fn depth(&self) -> u32 {
        self.depth
    }

    /// The Hausdorff tolerance in world units.
    #[must_use]
    pub fn eps(&self) -> f64 {
        self.eps
    }

    /// Number of distinct lattice points whose field sign the tree holds:
    /// evaluated, or derived from exact crossing counts (see
    /// [`Octree::value_at`]).
    #[must_use]
    pub fn samples(&self) -> usize {
        self.corners.len()
    }

    /// How many leaves were certified with a restriction of the field to a
    /// box around them ([`tp_field::Surface::meets_surface_restricted`]) rather
    /// than the whole field.
    #[must_use]
    pub fn restricted_leaves(&self) -> usize {
        self.owners.iter().filter(|&&o| o != 0).count()
    }
}
