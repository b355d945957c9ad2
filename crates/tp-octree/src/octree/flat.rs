//! Cells sized by error (issue 21, ADR 0016): a cell above the eps level
//! is a leaf, not split, when every surface piece that may meet it lies
//! exactly in one plane `P` and its corners lie strictly on the sides of
//! `P` their signs say. The field then has one sign on each open half of
//! the cell (no surface off `P`), so the surface in the cell is exactly
//! `P`'s section of it, a convex polygon whose vertices are the plane's
//! crossings of the cell's edges; the criteria still run, for the hints the
//! polygonizer reads. The polygon placed there differs from the section
//! only by where its vertices were placed, which the polygonizer measures
//! (`crate::polygonize`), so the cell's share of the Hausdorff bound is
//! that measure rather than its diagonal.

use rayon::prelude::*;
use tp_field::coplanar::{coincidence, Coincidence, FewPlanes};
use tp_field::{DVec3, Piece, PieceSurface, ScalarField};

use super::build::Active;
use super::classify::Outcome;
use super::lattice::{morton, Corner, PointKey};
use super::Octree;
use crate::criteria;
use crate::error::OctreeError;
use crate::planar::Planar;

/// A certified flat cell: the criteria's findings and its planes with
/// their regions' signs.
#[derive(Clone, Copy)]
pub(super) struct FlatCell {
    pub(super) info: criteria::CellInfo,
    pub(super) planar: Planar,
}

/// Whether a cell of `level` whose `pieces` lie in few planes is worth
/// trying as a flat leaf: not a cell of twice eps meeting one triangle,
/// which saves a few triangles at most while fine organic meshes have many
/// (their corners' samples cost more).
pub(super) fn worth_a_leaf(pieces: &[Piece], level: u32, eps_level: u32) -> bool {
    let one_triangle = matches!(pieces, [p] if matches!(p.surface, PieceSurface::Triangle(_)));
    !(level + 1 == eps_level && one_triangle)
}

impl Octree {
    /// The flat candidates of a level above eps (`candidates`, indices into
    /// `active`, which lists them with the fields of `fields`): their
    /// corners sampled and each classified ([`Octree::classify_flat`]),
    /// its outcome replacing the split in `outcomes`. The cells `near`
    /// flat leaves of coarser levels ([`Active::near_flat`]) first have
    /// their corners on those leaves' boxes sampled.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn settle_flat(
        &mut self,
        fields: &[&dyn ScalarField],
        active: &Active,
        near: &[usize],
        candidates: &[usize],
        level: u32,
        outcomes: &mut [Outcome],
        cancelled: &(dyn Fn() -> bool + Sync),
    ) -> Result<(), OctreeError> {
        let s = self.lattice_size(level);
        let pick = |of: &[usize]| -> (Vec<[u32; 3]>, Vec<u32>) {
            of.iter()
                .map(|&i| (active.cells[i], active.owner[i]))
                .unzip()
        };
        if !near.is_empty() {
            let (cells, owners) = pick(near);
            let keys = self.flat_boundary_corners(&cells, &owners, s);
            self.sample_keys(fields, keys, s);
        }
        if candidates.is_empty() {
            return Ok(());
        }
        let (cells, owners) = pick(candidates);
        self.sample_corners(fields, &cells, &owners, s);
        let tree = &*self;
        let settled: Option<Vec<Outcome>> = cells
            .par_iter()
            .zip(&owners)
            .map_init(Vec::new, |pieces, (&m, &id)| {
                (!cancelled()).then(|| {
                    let f = fields[id as usize];
                    pieces.clear();
                    let b = tree.cell_box(m, s);
                    if f.surface().is_some_and(|sf| sf.pieces(&b, pieces)) {
                        tree.classify_flat(f, m, level, pieces)
                    } else {
                        Outcome::Split
                    }
                })
            })
            .collect();
        let settled = settled.ok_or(OctreeError::Cancelled)?;
        for (&i, out) in candidates.iter().zip(settled) {
            outcomes[i] = out;
        }
        Ok(())
    }

    /// The verdict on the cell at `m` of `level` (above the eps level, its
    /// corners sampled) whose `pieces` lie in at most three planes
    /// ([`tp_field::coplanar::few_planes`]), several only for a tree with a
    /// feature angle and planes meeting at more than it: a certified flat
    /// leaf, or split.
    pub(super) fn classify_flat(
        &self,
        field: &dyn ScalarField,
        m: [u32; 3],
        level: u32,
        pieces: &[Piece],
    ) -> Outcome {
        let s = self.lattice_size(level);
        let b = self.cell_box(m, s);
        let vals: [f64; 8] = std::array::from_fn(|c| {
            self.corners
                .get(PointKey::new(Corner::new(c).of(m, s)))
                .expect("sampled corner")
        });
        let owned = criteria::prepare(pieces, Some(&b));
        let preps: Vec<&criteria::Prep<'_>> = owned.iter().collect();
        // Each plane by its first piece (the pieces were found in at most
        // three planes, each facing one way).
        let mut firsts: Vec<usize> = Vec::new();
        for (i, p) in pieces.iter().enumerate() {
            if !firsts
                .iter()
                .any(|&f| coincidence(&pieces[f], p) == Some(Coincidence::Same))
            {
                firsts.push(i);
            }
        }
        let planes: Option<Vec<(DVec3, f64)>> = firsts
            .iter()
            .map(|&f| {
                let (n, d) = preps[f].tangent(b.center())?;
                let len = n.length();
                Some((n / len, d / len))
            })
            .collect();
        let Some(planes) = planes else {
            return Outcome::Split;
        };
        // Several planes where a crease sharper than the feature angle
        // gets its vertex (else the polygon would cut the crease off).
        let sharp = |cos: f64| {
            let few = FewPlanes {
                max: 3,
                cos: Some(cos),
            };
            let normals: Vec<DVec3> = planes.iter().map(|p| p.0).collect();
            (1..normals.len()).all(|i| few.meets_sharply(&normals[..i], normals[i]))
        };
        if planes.len() > 1 && !self.crease_cos.is_some_and(sharp) {
            return Outcome::Split;
        }
        let scale = b.min.abs().max(b.max.abs()).max_element();
        let margin = 1e-9 * b.diagonal() + 1e-12 * scale;
        let Some(planar) = Planar::of_cell(&planes, &b, margin, |x| field.value(x)) else {
            return Outcome::Split;
        };
        // Each corner strictly inside a region of its sign, by a margin
        // far above the rounding of the planes' equations.
        let sides = (0..8).all(|c| {
            planar
                .region(Corner::new(c).of_box(&b), margin)
                .is_some_and(|r| planar.is_inside(r) == (vals[c] < 0.0))
        });
        if !sides || planar.used() == 0 {
            return Outcome::Split;
        }
        match criteria::check_cell(field, &preps, &criteria::CELL_SLOTS, &b, &vals, None) {
            Ok(mut info) if info.surface => {
                info.may_crease = self
                    .crease_cos
                    .is_some_and(|cos| criteria::may_crease(&preps, &b, cos));
                Outcome::Flat(Box::new(FlatCell { info, planar }))
            }
            _ => Outcome::Split,
        }
    }

    /// The corners of `cells` (of lattice size `s`, evaluated with the
    /// fields `owners`) that lie on the closed box of a flat leaf, as
    /// [`Octree::sample_keys`] takes them: the points that partition the
    /// flat leaves' faces and edges where their neighbours are finer.
    pub(super) fn flat_boundary_corners(
        &self,
        cells: &[[u32; 3]],
        owners: &[u32],
        s: u32,
    ) -> Vec<(u64, PointKey, u32)> {
        let mut by_size: Vec<(u32, rustc_hash::FxHashSet<[u32; 3]>)> = Vec::new();
        for &(i, ..) in &self.flat {
            let leaf = &self.leaves[i as usize];
            let size = self.lattice_size(leaf.level);
            match by_size.iter_mut().find(|x| x.0 == size) {
                Some((_, set)) => {
                    set.insert(leaf.min);
                }
                None => by_size.push((size, [leaf.min].into_iter().collect())),
            }
        }
        // Whether a cell of `size` in `set` holds `p` in its closed box:
        // the cell below `p` or, where `p` lies on its lower faces, the
        // cells before it along those axes.
        let on = |p: [u32; 3]| {
            by_size.iter().any(|(size, set)| {
                let lo = p.map(|c| c / size * size);
                (0..8u32).any(|k| {
                    let mut m = lo;
                    for a in 0..3 {
                        if k >> a & 1 == 1 {
                            match lo[a].checked_sub(*size) {
                                Some(v) if p[a] == lo[a] => m[a] = v,
                                _ => return false,
                            }
                        }
                    }
                    set.contains(&m)
                })
            })
        };
        cells
            .par_iter()
            .zip(owners)
            .flat_map_iter(|(&m, &id)| {
                Corner::ALL
                    .map(|c| c.of(m, s))
                    .into_iter()
                    .filter(|&p| on(p))
                    .map(move |p| (morton(p), PointKey::new(p), id))
            })
            .collect()
    }
}
