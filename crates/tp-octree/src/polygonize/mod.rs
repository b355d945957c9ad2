//! Crack-free polygonization of the leaves of an [`Octree`] from their
//! boundary curve networks.
//!
//! Every leaf that meets the surface is polygonized from the curves the
//! surface draws on its boundary (docs/design.md section 5, generalized): each
//! face of the leaf is cut into the squares of its finer neighbours (a
//! quadtree, descended where a square's centre was sampled), each square's
//! crossings are joined by chords as its star point's side dictates, and
//! the chords of the six faces close into loops, one polygon each, which
//! are triangulated. Cells on both sides of a square see the same chords,
//! so the output is crack-free without 2:1 balance.
//!
//! Crossing vertices are keyed by the *finest* lattice edge that holds
//! them and their order on it: the lattice points sampled along a line
//! partition it, and every cell that sees a crossing on one of its edges
//! descends that partition to the same sub-edge. An edge may hold two
//! crossings (a sharp crease cut by the edge, certified by E); a chord
//! joining two crossings of one square side gets a middle vertex of its
//! own, so that the two chords through the same pair of crossings on the
//! two faces at that side stay distinct mesh edges. Positions are exact
//! for a single triangle crossing, else roots refined on the field
//! (Illinois regula falsi).

use std::sync::atomic::{AtomicUsize, Ordering};
use tp_field::exec::Exec;

use rayon::prelude::*;
use tp_field::{DVec3, Mesh, ScalarField};

use crate::certificate::FeatureCounts;
use crate::octree::lattice::{Corner, OwnedKey, VertexKey, VertexKind};
use crate::octree::{Leaf, LeafKind, Octree};
use crate::OctreeError;

mod faces;
mod features;
mod flat;
mod loops;
mod plain;
#[cfg(test)]
mod tests;
mod vertices;

use faces::Square;
use loops::Loops;

/// A mesh vertex.
type Key = VertexKey;

/// A block of loops polygonized: its triangles, its fans' own vertices,
/// its flat leaves' largest bound and the flat leaves that missed eps's.
type Built = (Vec<[u32; 3]>, Vec<DVec3>, f64, Vec<u32>);

/// A chord: from, to, and the middle vertex if both ends lie on one side
/// of its square.
type Chord = (Key, Key, Option<Key>);

/// Per-worker buffers.
#[derive(Default)]
struct Scratch {
    chords: Vec<Chord>,
    keys: Vec<Key>,
    side_of: Vec<u8>,
    after: Vec<bool>,
    side: Vec<Key>,
    stack: Vec<Square>,
    used: Vec<bool>,
    /// Whether [`Leaves::leaf_chords`] records the chords of squares with
    /// one chord (and no middle vertex) in `lone`, for the feature pass.
    record: bool,
    /// Those chords: from, to, and their square's lattice corner, size
    /// and normal axis.
    lone: Vec<(Key, Key, [u32; 3], u32, usize)>,
}

/// The polygonizer over the leaves of one octree.
struct Leaves<'a> {
    tree: &'a Octree,
    field: &'a dyn ScalarField,
    /// The fields the leaves were certified with (the whole field first):
    /// each the whole field on its leaves, so it places their vertices.
    fields: Vec<&'a dyn ScalarField>,
    failures: AtomicUsize,
    knobs: Knobs,
    /// The cosine of the feature angle, `None` without sharp features.
    cos_feature: Option<f64>,
}

/// What the tests change in a polygonization ([`polygonize`] takes the
/// defaults).
#[derive(Clone, Copy, Debug)]
struct Knobs {
    /// Whether plain leaves take their loops from the table (else the
    /// general path, in the test that compares both).
    use_plain: bool,
    /// Whether the feature pass places face points (not in the test that
    /// checks a flat leaf's bound sees them missing).
    face_points: bool,
    /// Added to the feature vertex of every flat leaf (in the test that
    /// checks its bound sees a misplaced vertex).
    nudge: DVec3,
}

impl Default for Knobs {
    fn default() -> Self {
        Knobs {
            use_plain: true,
            face_points: true,
            nudge: DVec3::ZERO,
        }
    }
}

/// A polygonized octree: the mesh, the cells whose boundary curves could
/// not be closed, and the sharp features placed.
#[derive(Debug)]
pub struct Polygonized {
    /// The welded, indexed, oriented mesh.
    pub mesh: Mesh,
    /// Cells whose boundary curves could not be closed into loops (zero
    /// when every leaf is certified; non-zero makes the output
    /// uncertified).
    pub failures: usize,
    /// Feature vertices and face points placed (ADR 0015).
    pub features: FeatureCounts,
    /// The largest Hausdorff bound measured on a flat leaf (a cell larger
    /// than eps, [`crate::Options::flat_cells`]); 0 without them.
    pub flat_bound: f64,
    /// The flat leaves (by index) whose bound exceeds an eps leaf's
    /// diagonal: [`crate::extract`] builds again with flat leaves of one
    /// plane only inside them.
    pub(crate) coarse: Vec<u32>,
}

/// Polygonizes the leaves of `tree` (built on `field`): every certified
/// surface leaf, and the uncertified leaves with a sign change. Returns the
/// welded, indexed, oriented mesh (the crossings in increasing key order,
/// then the face points, then the fans' vertices) and
/// the number of cells whose boundary curves could not be closed into
/// loops (zero when every leaf is certified; a non-zero count makes the
/// output uncertified). A tree built with a feature angle
/// ([`crate::Options::feature_angle`]) gets vertices on its creases
/// sharper than it, inside the cells and on their faces, where the
/// certificate allows (ADR 0015). The holes such cells leave are closed by fans
/// from their centroids (`Mesh::fill_holes`), so the mesh is closed
/// wherever its boundary curves form loops. Output does not depend on the thread count; it
/// runs in `exec`'s pool, stops when its token is cancelled and reports
/// its progress.
///
/// # Errors
/// [`OctreeError::Cancelled`], [`OctreeError::Mc`] for non-finite
/// positions.
pub fn polygonize(
    tree: &Octree,
    field: &dyn ScalarField,
    exec: &Exec,
) -> Result<Polygonized, OctreeError> {
    polygonize_with(tree, field, exec, Knobs::default())
}

/// [`polygonize`], with the tests' knobs.
fn polygonize_with(
    tree: &Octree,
    field: &dyn ScalarField,
    exec: &Exec,
    knobs: Knobs,
) -> Result<Polygonized, OctreeError> {
    let out: Result<Polygonized, OctreeError> = exec.install(|| {
        let leaves = Leaves {
            tree,
            field,
            fields: tree.restricted_fields(field),
            failures: AtomicUsize::new(0),
            knobs,
            cos_feature: tree.crease_cos(),
        };
        let (mut mesh, features, flat_bound, coarse) = leaves.run(exec)?;
        let failures = leaves.failures.load(Ordering::Relaxed);
        // The polygons of a cell whose curves do not close are left out;
        // the holes they leave (and any crack beside an uncertified leaf)
        // are closed by fans, so the output is never an open mesh.
        if failures > 0
            || tree
                .leaves()
                .iter()
                .any(|l| matches!(l.kind, LeafKind::Uncertified(_)))
        {
            mesh.fill_holes();
        }
        Ok(Polygonized {
            mesh,
            failures,
            features,
            flat_bound,
            coarse,
        })
    });
    out.map_err(|e| e.explained(exec))
}

impl Leaves<'_> {
    fn fail(&self) {
        self.failures.fetch_add(1, Ordering::Relaxed);
    }

    fn value(&self, p: [u32; 3]) -> f64 {
        self.tree
            .value_at(p)
            .unwrap_or_else(|| self.field.value(self.tree.point(p)))
    }

    fn neg(&self, p: [u32; 3]) -> bool {
        self.value(p) < 0.0
    }

    fn case_of(&self, l: &Leaf) -> u8 {
        let s = self.tree.lattice_size(l.level);
        (0..8).fold(0u8, |acc, c| {
            let v = self
                .tree
                .value_at(Corner::new(c).of(l.min, s))
                .unwrap_or(1.0);
            acc | (u8::from(v < 0.0) << c)
        })
    }

    fn run(&self, exec: &Exec) -> Result<(Mesh, FeatureCounts, f64, Vec<u32>), OctreeError> {
        const BLOCK: usize = 4096;
        let cells: Vec<usize> = self
            .tree
            .leaves()
            .iter()
            .enumerate()
            .filter(|(_, l)| match l.kind {
                LeafKind::Surface => true,
                LeafKind::Uncertified(_) => !matches!(self.case_of(l), 0 | 255),
                LeafKind::Empty | LeafKind::NoSurface => false,
            })
            .map(|(i, _)| i)
            .collect();
        let blocks = cells.len().div_ceil(BLOCK);
        let done = AtomicUsize::new(0);
        let table = plain::plain_table();
        let parts: Vec<Option<Loops>> = (0..blocks)
            .into_par_iter()
            .map_init(Scratch::default, |sc, b| {
                if exec.is_cancelled() {
                    return None;
                }
                let mut loops = Loops::default();
                for &i in &cells[b * BLOCK..((b + 1) * BLOCK).min(cells.len())] {
                    let before = loops.keys.len();
                    if !self.plain_cell_loops(i, &table, &mut loops) {
                        let case = self.tree.leaf_case(i);
                        if !self.cell_loops(&self.tree.leaves()[i], case, sc, &mut loops) {
                            self.fail();
                        }
                    }
                    loops.leaf.resize(loops.loops.len(), i as u32);
                    let added = (loops.keys.len() - before) as u32;
                    let owner = self.tree.leaf_owner(i);
                    match loops.owners.last_mut() {
                        Some((o, n)) if *o == owner => *n += added,
                        _ if added > 0 => loops.owners.push((owner, added)),
                        _ => {}
                    }
                }
                let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                exec.progress(d as f32 / blocks as f32);
                Some(loops)
            })
            .collect();
        let parts: Vec<Loops> = parts
            .into_iter()
            .collect::<Option<_>>()
            .ok_or(OctreeError::Cancelled)?;
        // Each block's keys sorted and deduplicated on their own first
        // (neighbouring cells share most crossings), then all of them; a
        // key of leaves certified with different fields is placed with the
        // last of them.
        let mut owned: Vec<OwnedKey> = parts
            .par_iter()
            .flat_map_iter(|p| {
                let mut own: Vec<OwnedKey> = Vec::with_capacity(p.keys.len());
                let mut at = 0;
                for &(o, n) in &p.owners {
                    own.extend(
                        p.keys[at..at + n as usize]
                            .iter()
                            .map(|&k| OwnedKey::new(k, o)),
                    );
                    at += n as usize;
                }
                own.sort_unstable();
                own.dedup_by_key(|x| x.vertex_bits());
                own
            })
            .collect();
        owned.par_sort_unstable();
        owned.dedup_by_key(|x| x.vertex_bits());
        let keys: Vec<Key> = owned.par_iter().map(|&x| x.key()).collect();
        // The keys of each kind come by edge, as E's records of the edges:
        // each run of keys of one kind walks them once.
        let marks = self.tree.hints().marks();
        let mut positions: Vec<DVec3> = owned
            .par_chunks(1024)
            .flat_map_iter(|run| {
                let (mut c, mut of_kind) = (0, None);
                run.iter().map(move |&x| {
                    let (k, o) = (x.key(), x.owner());
                    let edge = k.edge();
                    let mut mark = None;
                    if let VertexKind::Crossing(j) = k.kind() {
                        if Some(j) != of_kind {
                            (c, of_kind) = (marks.partition_point(|x| x.0 < edge), Some(j));
                        }
                        while c < marks.len() && marks[c].0 < edge {
                            c += 1;
                        }
                        mark = marks.get(c).filter(|x| x.0 == edge).map(|x| x.1);
                    }
                    self.position_at(self.fields[o as usize], k, mark)
                })
            })
            .collect();
        let placed = match self.cos_feature {
            Some(cos) => self.features(&parts, &keys, &positions, cos),
            None => features::Placed {
                cell: vec![Vec::new(); parts.len()],
                ..features::Placed::default()
            },
        };
        let face_base = positions.len() as u32;
        positions.extend(placed.face.iter().map(|x| x.1));
        // Each loop's fan vertex, if it has one of its own (its centroid,
        // or its feature vertex), is numbered within its block (NEW set)
        // and renumbered after the face points once the blocks' counts are
        // known.
        const NEW: u32 = 1 << 31;
        let id = |k: Key| keys.binary_search(&k).map_or(u32::MAX, |i| i as u32);
        // A flat leaf whose polygon is farther than an eps leaf's diagonal
        // from its surface is reported, to be split (`crate::extract`).
        let target = self.tree.eps_diagonal();
        let built: Vec<Built> = parts
            .par_iter()
            .zip(&placed.cell)
            .map(|(part, cell)| {
                let (mut triangles, mut fans, mut flat) = (Vec::new(), Vec::new(), 0.0f64);
                let mut coarse = Vec::new();
                let (mut ids, mut own) = (Vec::new(), Vec::new());
                let mut cell = cell.iter().peekable();
                for (li, (lp, apex)) in part.iter().enumerate() {
                    ids.clear();
                    own.clear();
                    own.extend(lp.iter().map(|&k| id(k)));
                    let mut bent = false;
                    for (j, &i) in own.iter().enumerate() {
                        ids.push(i);
                        if let Some(f) = placed.face_point(i, own[(j + 1) % own.len()]) {
                            ids.push(face_base + f as u32);
                            bent = true;
                        }
                    }
                    let n = ids.len();
                    let mut vertex = cell.next_if(|c| c.0 as usize == li).map(|c| c.1);
                    let leaf = part.leaf[li] as usize;
                    if let Some(planar) = self.tree.planar(leaf) {
                        vertex = vertex.map(|v| v + self.knobs.nudge);
                        let at = |k: Key| positions[id(k) as usize];
                        let bend = |j: usize| {
                            let f = placed.face_point(own[j], own[(j + 1) % own.len()])?;
                            Some(placed.face[f].1)
                        };
                        // (A leaf's loops come one after another.)
                        let alone = (li == 0 || part.leaf[li - 1] as usize != leaf)
                            && part.leaf.get(li + 1).is_none_or(|&l| l as usize != leaf);
                        let e = if alone {
                            self.planar_error(leaf, planar, lp, at, bend, vertex)
                        } else {
                            self.tree.leaf_box(&self.tree.leaves()[leaf]).diagonal()
                        };
                        if e > target {
                            coarse.push(leaf as u32);
                        }
                        flat = flat.max(e);
                    }
                    match (apex, vertex, bent) {
                        (Some(a), None, false) => {
                            for d in 1..n - 1 {
                                triangles.push([ids[a], ids[(a + d) % n], ids[(a + d + 1) % n]]);
                            }
                        }
                        _ => {
                            let c = NEW + fans.len() as u32;
                            fans.push(vertex.unwrap_or_else(|| {
                                ids.iter().map(|&i| positions[i as usize]).sum::<DVec3>() / n as f64
                            }));
                            for d in 0..n {
                                triangles.push([c, ids[d], ids[(d + 1) % n]]);
                            }
                        }
                    }
                }
                (triangles, fans, flat, coarse)
            })
            .collect();
        let mut triangles = Vec::with_capacity(built.iter().map(|b| b.0.len()).sum());
        let flat_bound = built.iter().fold(0.0f64, |m, b| m.max(b.2));
        let coarse: Vec<u32> = built.iter().flat_map(|b| b.3.iter().copied()).collect();
        for (mut t, fans, ..) in built {
            let base = positions.len() as u32;
            for v in t.iter_mut().flatten() {
                if *v != u32::MAX && *v >= NEW {
                    *v = *v - NEW + base;
                }
            }
            triangles.extend(t);
            positions.extend(fans);
        }
        let mesh = Mesh::new(positions, triangles)
            .map_err(|e| OctreeError::Mc(tp_mc::McError::Mesh(e)))?;
        Ok((mesh, placed.counts, flat_bound, coarse))
    }
}
