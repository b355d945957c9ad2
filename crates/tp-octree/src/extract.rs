//! Crack-free polygonization of the leaves of an [`Octree`] from their
//! boundary curve networks.
//!
//! Every leaf that meets the surface is polygonized from the curves the
//! surface draws on its boundary (DESIGN.md section 5, generalized): each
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
use std::sync::OnceLock;

use rayon::prelude::*;
use tp_field::{DVec3, Mesh, ScalarField};

use crate::criteria::{face_chords, segment_crossings, EdgeMark};
use crate::octree::lattice::{Corner, EdgeKey, FaceKey, OwnedKey, VertexKey, VertexKind};
use crate::octree::{Leaf, LeafKind, Octree};
use crate::OctreeError;

/// A mesh vertex.
type Key = VertexKey;

/// One square of a face's quadtree: lower corner (3D lattice, the face
/// axis fixed) and size.
#[derive(Clone, Copy, PartialEq, Eq)]
struct Square {
    o: [u32; 3],
    s: u32,
}

/// A chord: from, to, and the middle vertex if both ends lie on one side
/// of its square.
type Chord = (Key, Key, Option<Key>);

/// The polygons of a run of cells: their vertices, one polygon after the
/// other, and per polygon its length and the position in it of the vertex
/// to fan it from, or `None` to fan it from a new vertex at its centroid.
#[derive(Default)]
struct Loops {
    keys: Vec<Key>,
    loops: Vec<(u32, Option<u32>)>,
    /// Runs of `keys` by the field of the leaf they came from: (index in
    /// [`Leaves::fields`], number of keys).
    owners: Vec<(u32, u32)>,
}

impl Loops {
    /// The polygons with their first vertex's position in `keys`.
    fn iter(&self) -> impl Iterator<Item = (&[Key], Option<usize>)> {
        self.loops.iter().scan(0usize, |at, &(n, apex)| {
            let start = *at;
            *at += n as usize;
            Some((&self.keys[start..*at], apex.map(|a| a as usize)))
        })
    }
}

/// The faces (bit `2 * axis + side`) of the cell at `min` of size `s` that
/// hold the vertex `key`.
fn faces_of(key: Key, min: [u32; 3], s: u32) -> u8 {
    let edge = key.edge();
    let lo = edge.lo();
    let on = |k: usize| {
        u8::from(lo[k] == min[k]) << (2 * k) | u8::from(lo[k] == min[k] + s) << (2 * k + 1)
    };
    match key.kind() {
        VertexKind::Middle { normal, .. } => on(normal),
        VertexKind::Crossing(_) => (0..3)
            .filter(|&k| k != edge.axis())
            .map(on)
            .fold(0, |a, b| a | b),
    }
}

/// A vertex of the loop from which every diagonal leaves the cell's
/// faces (no two of its vertices that are not neighbours on the loop share
/// a face with it), so fanning from it creates no mesh edge that another
/// cell could also create; `None` if there is none.
fn apex_of(keys: &[Key], min: [u32; 3], s: u32) -> Option<usize> {
    let n = keys.len();
    if n == 3 {
        return Some(0);
    }
    let find =
        |faces: &[u8]| (0..n).find(|&a| (2..n - 1).all(|d| faces[a] & faces[(a + d) % n] == 0));
    if n <= 16 {
        let mut faces = [0u8; 16];
        for (f, &k) in faces.iter_mut().zip(keys) {
            *f = faces_of(k, min, s);
        }
        find(&faces[..n])
    } else {
        find(
            &keys
                .iter()
                .map(|&k| faces_of(k, min, s))
                .collect::<Vec<u8>>(),
        )
    }
}

/// The loops of a plain leaf ([`Octree::plain_leaf`]) as those of a lone
/// cell with its signs: every crossing one edge's (cube numbering), loop
/// after loop, each loop with its length and its apex ([`NO_APEX`]: fanned
/// from its centroid).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Plain {
    edges: [u8; 12],
    loops: [(u8, u8); 4],
    n_loops: u8,
}

const NO_APEX: u8 = u8::MAX;

/// The plain loops of every (case, star sides) as they are first needed.
type PlainTable = Vec<OnceLock<Option<Plain>>>;

/// A field that is never evaluated: the lone cell's corners are all
/// sampled and its edges cross at most once.
struct Unused;
impl ScalarField for Unused {
    fn value(&self, _: DVec3) -> f64 {
        f64::NAN
    }
    fn interval(&self, _: &tp_field::Aabb) -> tp_field::Interval {
        tp_field::Interval::ENTIRE
    }
}

/// The loops the general polygonizer finds on a lone certified cell with
/// corner signs `case` and star sides `face_neg`, as edges; `None` if
/// they do not close or do not fit [`Plain`] (such leaves take the
/// general path).
fn plain_loops(case: u8, face_neg: u8) -> Option<Plain> {
    let tree = Octree::lone_cell(case, face_neg);
    let leaves = Leaves {
        tree: &tree,
        field: &Unused,
        fields: vec![&Unused],
        failures: AtomicUsize::new(0),
        use_plain: false,
    };
    let mut out = Loops::default();
    let leaf = &tree.leaves()[0];
    if !leaves.cell_loops(leaf, Some(case), &mut Scratch::default(), &mut out)
        || leaves.failures.load(Ordering::Relaxed) > 0
        || out.loops.len() > 4
    {
        return None;
    }
    let mut plain = Plain {
        edges: [0; 12],
        loops: [(0, NO_APEX); 4],
        n_loops: out.loops.len() as u8,
    };
    for (slot, &k) in plain.edges.iter_mut().zip(&out.keys) {
        let (lo, axis) = (k.edge().lo(), k.edge().axis());
        let e = (0..12).find(|&e| e / 4 == axis && EdgeKey::of_cell([0; 3], e, 2).lo() == lo)?;
        if k.kind() != VertexKind::Crossing(0) {
            return None;
        }
        *slot = e as u8;
    }
    for (slot, &(n, apex)) in plain.loops.iter_mut().zip(&out.loops) {
        *slot = (n as u8, apex.map_or(NO_APEX, |a| a as u8));
    }
    (out.keys.len() <= 12).then_some(plain)
}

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
}

/// The polygonizer over the leaves of one octree.
struct Leaves<'a> {
    tree: &'a Octree,
    field: &'a dyn ScalarField,
    /// The fields the leaves were certified with (the whole field first):
    /// each the whole field on its leaves, so it places their vertices.
    fields: Vec<&'a dyn ScalarField>,
    failures: AtomicUsize,
    /// Whether plain leaves take their loops from the table (always, but
    /// in the test that compares both paths).
    use_plain: bool,
}

/// Polygonizes the leaves of `tree` (built on `field`): every certified
/// surface leaf, and the uncertified leaves with a sign change. Returns the
/// welded, indexed, oriented mesh (vertices in increasing key order) and
/// the number of cells whose boundary curves could not be closed into
/// loops (zero when every leaf is certified; a non-zero count makes the
/// output uncertified). Output does not depend on the thread count;
/// `settings.threads`, `cancel` and `progress` are honoured.
///
/// # Errors
/// [`OctreeError::Cancelled`], [`OctreeError::Mc`] for a thread pool that
/// cannot be created or non-finite positions.
pub fn polygonize(
    tree: &Octree,
    field: &dyn ScalarField,
    settings: &tp_mc::Settings<'_>,
) -> Result<(Mesh, usize), OctreeError> {
    polygonize_with(tree, field, settings, true)
}

/// [`polygonize`], with plain leaves polygonized from the table or not.
fn polygonize_with(
    tree: &Octree,
    field: &dyn ScalarField,
    settings: &tp_mc::Settings<'_>,
    use_plain: bool,
) -> Result<(Mesh, usize), OctreeError> {
    tp_mc::run_in_pool(settings.threads, || {
        let leaves = Leaves {
            tree,
            field,
            fields: tree.restricted_fields(field),
            failures: AtomicUsize::new(0),
            use_plain,
        };
        let mesh = leaves.run(settings)?;
        Ok((mesh, leaves.failures.load(Ordering::Relaxed)))
    })?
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

    fn run(&self, settings: &tp_mc::Settings<'_>) -> Result<Mesh, OctreeError> {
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
        let table: PlainTable = (0..1 << 14).map(|_| OnceLock::new()).collect();
        let parts: Vec<Option<Loops>> = (0..blocks)
            .into_par_iter()
            .map_init(Scratch::default, |sc, b| {
                if settings.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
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
                    let added = (loops.keys.len() - before) as u32;
                    let owner = self.tree.leaf_owner(i);
                    match loops.owners.last_mut() {
                        Some((o, n)) if *o == owner => *n += added,
                        _ if added > 0 => loops.owners.push((owner, added)),
                        _ => {}
                    }
                }
                let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                if let Some(p) = settings.progress {
                    p(d as f32 / blocks as f32);
                }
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
        // Centroid vertices follow the crossings, block after block: each
        // block's first index comes from the counts of those before it.
        let mut first = Vec::with_capacity(parts.len());
        let mut next = positions.len() as u32;
        for p in &parts {
            first.push(next);
            next += p.loops.iter().filter(|l| l.1.is_none()).count() as u32;
        }
        let id = |k: Key| keys.binary_search(&k).map_or(u32::MAX, |i| i as u32);
        let built: Vec<(Vec<[u32; 3]>, Vec<DVec3>)> = parts
            .par_iter()
            .zip(first)
            .map(|(part, mut c)| {
                let (mut triangles, mut centroids) = (Vec::new(), Vec::new());
                let mut ids = Vec::new();
                for (lp, apex) in part.iter() {
                    ids.clear();
                    ids.extend(lp.iter().map(|&k| id(k)));
                    let n = ids.len();
                    match apex {
                        Some(a) => {
                            for d in 1..n - 1 {
                                triangles.push([ids[a], ids[(a + d) % n], ids[(a + d + 1) % n]]);
                            }
                        }
                        None => {
                            let sum: DVec3 = ids.iter().map(|&i| positions[i as usize]).sum();
                            centroids.push(sum / n as f64);
                            for d in 0..n {
                                triangles.push([c, ids[d], ids[(d + 1) % n]]);
                            }
                            c += 1;
                        }
                    }
                }
                (triangles, centroids)
            })
            .collect();
        let mut triangles = Vec::with_capacity(built.iter().map(|b| b.0.len()).sum());
        for (t, c) in built {
            triangles.extend(t);
            positions.extend(c);
        }
        Mesh::new(positions, triangles).map_err(|e| OctreeError::Mc(tp_mc::McError::Mesh(e)))
    }

    /// Appends the loops of leaf `i` to `out` from `table` if it is plain
    /// ([`Octree::plain_leaf`]) and its lone cell's loops close; `false`
    /// (nothing appended) otherwise.
    fn plain_cell_loops(&self, i: usize, table: &PlainTable, out: &mut Loops) -> bool {
        let Some((case, face_neg)) = self.tree.plain_leaf(i).filter(|_| self.use_plain) else {
            return false;
        };
        let entry = &table[usize::from(case) << 6 | usize::from(face_neg & 63)];
        let Some(plain) = entry.get_or_init(|| plain_loops(case, face_neg)) else {
            return false;
        };
        let leaf = &self.tree.leaves()[i];
        let s = self.tree.lattice_size(leaf.level);
        let mut at = 0;
        for &(n, apex) in &plain.loops[..usize::from(plain.n_loops)] {
            out.keys.extend(
                plain.edges[at..at + usize::from(n)].iter().map(|&e| {
                    VertexKey::crossing(EdgeKey::of_cell(leaf.min, usize::from(e), s), 0)
                }),
            );
            out.loops
                .push((u32::from(n), (apex != NO_APEX).then_some(u32::from(apex))));
            at += usize::from(n);
        }
        true
    }

    /// Appends the loops of `leaf` to `out`; `false` if its chords do not
    /// close into loops (nothing is appended then). Each loop is fanned
    /// from a vertex whose diagonals all cross the cell's interior, or else
    /// from its centroid, so no triangulation edge can coincide with one of
    /// a neighbour's.
    fn cell_loops(&self, leaf: &Leaf, case: Option<u8>, sc: &mut Scratch, out: &mut Loops) -> bool {
        let s = self.tree.lattice_size(leaf.level);
        // The sign of a lattice point: from the leaf's corner signs where
        // it is a corner, else from the samples.
        let neg = |p: [u32; 3]| {
            let mut c = 0;
            for k in 0..3 {
                if p[k] == leaf.min[k] + s {
                    c |= 1 << k;
                } else if p[k] != leaf.min[k] {
                    return self.neg(p);
                }
            }
            match case {
                Some(case) => case >> c & 1 == 1,
                None => self.neg(p),
            }
        };
        sc.chords.clear();
        for f in 0..6 {
            let (axis, side) = (f / 2, f as u32 % 2);
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let mut o = leaf.min;
            o[axis] += side * s;
            sc.stack.push(Square { o, s });
            while let Some(sq) = sc.stack.pop() {
                let h = sq.s / 2;
                let mut centre = sq.o;
                centre[u] += h;
                centre[v] += h;
                if sq.s > 1 && self.tree.value_at_size(centre, h).is_some() {
                    for (du, dv) in [(0, 0), (h, 0), (0, h), (h, h)] {
                        let mut c = sq.o;
                        c[u] += du;
                        c[v] += dv;
                        sc.stack.push(Square { o: c, s: h });
                    }
                    continue;
                }
                self.square_chords(sq, axis, side == 1, &neg, sc);
            }
        }
        // Close the chords into loops: each crossing starts one chord and
        // ends one.
        let chords = &mut sc.chords;
        chords.sort_unstable_by_key(|c| c.0);
        if chords.windows(2).any(|w| w[0].0 == w[1].0) {
            return false;
        }
        sc.used.clear();
        sc.used.resize(chords.len(), false);
        let (keys_start, loops_start) = (out.keys.len(), out.loops.len());
        let undo = |out: &mut Loops| {
            out.keys.truncate(keys_start);
            out.loops.truncate(loops_start);
            false
        };
        for first in 0..chords.len() {
            if sc.used[first] {
                continue;
            }
            let start = out.keys.len();
            let mut i = first;
            loop {
                sc.used[i] = true;
                let (from, to, mid) = chords[i];
                out.keys.push(from);
                out.keys.extend(mid);
                match chords.binary_search_by_key(&to, |c| c.0) {
                    Ok(j) if j == first => break,
                    Ok(j) if !sc.used[j] => i = j,
                    _ => return undo(out),
                }
            }
            let lp = &out.keys[start..];
            if lp.len() < 3 {
                return undo(out);
            }
            let apex = apex_of(lp, leaf.min, s).map(|a| a as u32);
            out.loops.push((lp.len() as u32, apex));
        }
        true
    }

    /// The chords of one finest square of a leaf's face (normal `axis`,
    /// outward normal along `+axis` if `upper`), pushed to `sc.chords`.
    fn square_chords(
        &self,
        sq: Square,
        axis: usize,
        upper: bool,
        neg: &impl Fn([u32; 3]) -> bool,
        sc: &mut Scratch,
    ) {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let log = sq.s.trailing_zeros();
        let at = |du: u32, dv: u32| {
            let mut p = sq.o;
            p[u] += du * sq.s;
            p[v] += dv * sq.s;
            p
        };
        // Counter-clockwise seen from outside the leaf.
        let c = if upper {
            [at(0, 0), at(1, 0), at(1, 1), at(0, 1)]
        } else {
            [at(0, 0), at(0, 1), at(1, 1), at(1, 0)]
        };
        let neg = c.map(neg);
        // Side i runs from corner i to corner i + 1: its lattice edge (lower
        // end, axis) and whether the walk goes along it upwards.
        let sides: [([u32; 3], usize, bool); 4] = std::array::from_fn(|i| {
            let (p, q) = (c[i], c[(i + 1) % 4]);
            let a = if p[u] != q[u] { u } else { v };
            let forward = p[a] < q[a];
            (if forward { p } else { q }, a, forward)
        });
        sc.keys.clear();
        sc.side_of.clear();
        sc.after.clear();
        for (i, &(lo, a, forward)) in sides.iter().enumerate() {
            let count = if neg[i] != neg[(i + 1) % 4] {
                1
            } else if self.tree.hints().is_double(EdgeKey::new(lo, a, log)) {
                2
            } else {
                0
            };
            sc.side.clear();
            self.side_crossings(lo, a, log, count, &mut sc.side);
            if !forward {
                sc.side.reverse();
            }
            for (j, &k) in sc.side.iter().enumerate() {
                sc.keys.push(k);
                sc.side_of.push(i as u8);
                sc.after.push(neg[i] != (j % 2 == 0));
            }
        }
        let n = sc.keys.len();
        if n == 0 {
            return;
        }
        let star_neg = n >= 4
            && self
                .tree
                .hints()
                .face_star_neg(FaceKey::new(sq.o, axis, log))
                .unwrap_or(false);
        let (keys, side_of, after, chords) = (&sc.keys, &sc.side_of, &sc.after, &mut sc.chords);
        face_chords(
            n,
            |i| after[i],
            star_neg,
            |i, j| {
                let mid = (side_of[i] == side_of[j]).then(|| {
                    let (lo, a, _) = sides[usize::from(side_of[i])];
                    // The square lies on the upper side of this side along the
                    // third axis if the side is at the square's lower bound.
                    let w = 3 - axis - a;
                    let upper = lo[w] == sq.o[w];
                    VertexKey::middle(EdgeKey::new(lo, a, log), axis, upper)
                });
                chords.push((keys[i], keys[j], mid));
            },
        );
    }

    /// The keys of the `count` crossings of the lattice edge from `lo`
    /// along `axis` of length `2^log`, in order from `lo`, each on the
    /// finest sampled sub-edge that holds it.
    fn side_crossings(&self, lo: [u32; 3], axis: usize, log: u32, count: u8, out: &mut Vec<Key>) {
        if count == 0 {
            return;
        }
        if log > 0 {
            let mut mid = lo;
            mid[axis] += 1 << (log - 1);
            if let Some(vm) = self.tree.value_at_size(mid, 1 << (log - 1)) {
                let (neg_lo, neg_mid) = (self.neg(lo), vm < 0.0);
                let h = log - 1;
                if count == 1 {
                    let from = if neg_mid != neg_lo { lo } else { mid };
                    return self.side_crossings(from, axis, h, 1, out);
                }
                if neg_mid != neg_lo {
                    self.side_crossings(lo, axis, h, 1, out);
                    return self.side_crossings(mid, axis, h, 1, out);
                }
                // Both crossings in one half: which one is recorded by the
                // certified leaf that has it as an edge, or counted again.
                let lower = if self.tree.hints().is_double(EdgeKey::new(lo, axis, h)) {
                    Some(true)
                } else if self.tree.hints().is_double(EdgeKey::new(mid, axis, h)) {
                    Some(false)
                } else {
                    let (pa, pm) = (self.tree.point(lo), self.tree.point(mid));
                    segment_crossings(self.field, pa, pm, neg_lo, neg_lo).map(|x| x.count == 2)
                };
                match lower {
                    Some(true) => return self.side_crossings(lo, axis, h, 2, out),
                    Some(false) => return self.side_crossings(mid, axis, h, 2, out),
                    None => self.fail(),
                }
            }
        }
        let e = EdgeKey::new(lo, axis, log);
        out.extend((0..count).map(|j| VertexKey::crossing(e, j)));
    }

    /// The position of the vertex `key`, placed with `field` (the whole
    /// field on a leaf that has it).
    fn position(&self, field: &dyn ScalarField, key: Key) -> DVec3 {
        let mark = match key.kind() {
            VertexKind::Crossing(_) => self.tree.hints().mark_at(key.edge()),
            VertexKind::Middle { .. } => None,
        };
        self.position_at(field, key, mark)
    }

    /// [`Leaves::position`], given what E recorded of the key's edge.
    fn position_at(&self, field: &dyn ScalarField, key: Key, mark: Option<EdgeMark>) -> DVec3 {
        let edge = key.edge();
        let kind = match key.kind() {
            VertexKind::Middle { normal, upper } => return self.middle(field, edge, normal, upper),
            VertexKind::Crossing(j) => j,
        };
        let (lo, hi) = (edge.lo(), edge.hi());
        let (pa, pb) = (self.tree.point(lo), self.tree.point(hi));
        if let (Some(EdgeMark::Crossing(t)), 0) = (mark, kind) {
            return pa.lerp(pb, t);
        }
        // Root refinement starts from the ends' values: a corner whose
        // sign was derived from crossings has only its sign, and gets the
        // field's magnitude there.
        let valued = |v: f64, p: DVec3| {
            if v.abs() != crate::criteria::SIGN_ONLY {
                return v;
            }
            let f = field.value(p).abs();
            if f.is_finite() {
                v.signum() * f.max(crate::criteria::SIGN_ONLY)
            } else {
                v
            }
        };
        let (fa, fb) = (valued(self.value(lo), pa), valued(self.value(hi), pb));
        if (fa < 0.0) != (fb < 0.0) {
            if let Some(p) = field.crossing_point(pa, pb) {
                return p;
            }
            if let Some(p) = single_triangle_crossing(field, pa, pb) {
                return p;
            }
            return refine_root(field, pa, pb, fa, fb);
        }
        // Two crossings: one on each side of the witness between them (as
        // E found it, or found again).
        let neg = fa < 0.0;
        let split = match mark {
            Some(EdgeMark::Split(t)) => Some(t),
            _ => segment_crossings(field, pa, pb, neg, neg)
                .filter(|x| x.count == 2)
                .map(|x| x.split),
        };
        if let Some(split) = split {
            let w = pa.lerp(pb, split);
            let fw = field.value(w);
            return if kind == 0 {
                refine_root(field, pa, w, fa, fw)
            } else {
                refine_root(field, w, pb, fw, fb)
            };
        }
        pa.lerp(pb, (1.0 + f64::from(kind)) / 3.0)
    }

    /// The middle vertex of the chord joining the two crossings of the
    /// square side `edge` on the square with normal `normal` on the
    /// `upper` side of it: between the crossings, a quarter of their
    /// distance into the square.
    fn middle(&self, field: &dyn ScalarField, edge: EdgeKey, normal: usize, upper: bool) -> DVec3 {
        let (lo, axis) = (edge.lo(), edge.axis());
        let mut ends = Vec::with_capacity(2);
        self.side_crossings(lo, axis, edge.log(), 2, &mut ends);
        let p: Vec<DVec3> = ends.iter().map(|&k| self.position(field, k)).collect();
        let (a, b) = match p.as_slice() {
            [a, b] => (*a, *b),
            _ => (self.tree.point(lo), self.tree.point(edge.hi())),
        };
        let w = 3 - normal - axis;
        let mut d = DVec3::ZERO;
        d[w] = if upper { 1.0 } else { -1.0 };
        0.5 * (a + b) + 0.25 * a.distance(b) * d
    }
}

/// The exact crossing point when the only surface pieces near the segment
/// are triangles and exactly one of them crosses it (the usual case for a
/// mesh's distance field): cheaper and more accurate than refining on the
/// field. `None` otherwise.
fn single_triangle_crossing(field: &dyn ScalarField, pa: DVec3, pb: DVec3) -> Option<DVec3> {
    let mut pieces = Vec::new();
    if !field.pieces(&tp_field::Aabb::new(pa, pb), &mut pieces) {
        return None;
    }
    let mut hit = None;
    for piece in &pieces {
        let tp_field::PieceSurface::Triangle(t) = &piece.surface else {
            return None;
        };
        match piece.count_crossings(pa, pb) {
            tp_field::RootCount::Exact(0) => {}
            tp_field::RootCount::Exact(1) if hit.is_none() => hit = Some((piece, *t)),
            _ => return None,
        }
    }
    let (piece, t) = hit?;
    let m = &piece.to_local;
    let (la, lb) = (m.transform_point3(pa), m.transform_point3(pb));
    let n = (t[1] - t[0]).cross(t[2] - t[0]);
    let (sa, sb) = (n.dot(la - t[0]), n.dot(lb - t[0]));
    let s = sa / (sa - sb);
    (s.is_finite() && (0.0..=1.0).contains(&s)).then(|| pa.lerp(pb, s))
}

/// A point of the segment where the field changes sign ([`tp_mc::refine_root`],
/// Illinois regula falsi, to `1e-10` of the edge), or the midpoint if the
/// end values do not differ in sign.
pub(crate) fn refine_root(
    field: &dyn ScalarField,
    pa: DVec3,
    pb: DVec3,
    fa: f64,
    fb: f64,
) -> DVec3 {
    if (fa < 0.0) == (fb < 0.0) || !fa.is_finite() || !fb.is_finite() {
        return pa.lerp(pb, 0.5);
    }
    let t = tp_mc::refine_root(|t| field.value(pa.lerp(pb, t)), fa, fb, 1e-10, 48);
    pa.lerp(pb, t.clamp(0.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::octree::{Leaf, LeafKind, Octree};
    use tp_field::testing::Rng;
    use tp_field::{Aabb, Interval};

    /// A field that is zero everywhere: root refinement then stops at the
    /// first secant point, i.e. linear interpolation of the samples.
    struct Flat;
    impl ScalarField for Flat {
        fn value(&self, _: DVec3) -> f64 {
            0.0
        }
        fn interval(&self, _: &Aabb) -> Interval {
            Interval::ZERO
        }
    }

    fn signed(rng: &mut Rng, neg: bool) -> f64 {
        let m = 0.25 + rng.f64();
        if neg {
            -m
        } else {
            m
        }
    }

    /// A coarse cell (level 2 of depth 3, lattice size 2) with case `case`
    /// next to a neighbour split into eight finer cells across face `face`.
    /// The finer cells' samples on the shared face interpolate the coarse
    /// face bilinearly (so the coarse face passes E and F), the rest are
    /// random. Returns the mesh and the number of patch failures.
    fn coarse_next_to_fine(case: u8, face: u8, rng: &mut Rng) -> (tp_field::Mesh, usize) {
        let (axis, side) = (usize::from(face / 2), u32::from(face % 2));
        let a_min = [2u32; 3];
        let mut b_min = a_min;
        if side == 1 {
            b_min[axis] += 2;
        } else {
            b_min[axis] -= 2;
        }
        let mut samples: Vec<([u32; 3], f64)> = Vec::new();
        let mut value = std::collections::HashMap::new();
        for c in 0..8 {
            let p = Corner::new(c).of(a_min, 2);
            let v = signed(rng, case >> c & 1 == 1);
            value.insert(p, v);
        }
        // The shared face plane's coordinate.
        let plane = a_min[axis] + 2 * side;
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let face_value = |p: [u32; 3], value: &std::collections::HashMap<[u32; 3], f64>| {
            // Bilinear interpolation of the coarse face corners.
            let su = f64::from(p[u] - a_min[u]) / 2.0;
            let sv = f64::from(p[v] - a_min[v]) / 2.0;
            let at = |du: u32, dv: u32| {
                let mut q = p;
                q[u] = a_min[u] + 2 * du;
                q[v] = a_min[v] + 2 * dv;
                value[&q]
            };
            (1.0 - su) * (1.0 - sv) * at(0, 0)
                + su * (1.0 - sv) * at(1, 0)
                + (1.0 - su) * sv * at(0, 1)
                + su * sv * at(1, 1)
        };
        for x in 0..3 {
            for y in 0..3 {
                for z in 0..3 {
                    let p = [b_min[0] + x, b_min[1] + y, b_min[2] + z];
                    if value.contains_key(&p) {
                        continue;
                    }
                    let val = if p[axis] == plane {
                        let mut f = face_value(p, &value);
                        let centre = p[u] == a_min[u] + 1 && p[v] == a_min[v] + 1;
                        let corners = [(0, 0), (2, 0), (2, 2), (0, 2)].map(|(du, dv)| {
                            let mut q = p;
                            q[u] = a_min[u] + du;
                            q[v] = a_min[v] + dv;
                            value[&q] < 0.0
                        });
                        let ambiguous = (0..4).all(|i| corners[i] != corners[(i + 1) % 4]);
                        if centre && ambiguous {
                            // The coarse face joins its positive corners.
                            f = f.abs().max(0.1);
                        }
                        if f == 0.0 {
                            f = 1e-3;
                        }
                        f
                    } else {
                        let neg = rng.f64() < 0.5;
                        signed(rng, neg)
                    };
                    value.insert(p, val);
                }
            }
        }
        samples.extend(value.iter().map(|(&p, &v)| (p, v)));
        samples.sort_by_key(|s| s.0);
        let mut leaves = vec![Leaf {
            level: 2,
            min: a_min,
            kind: LeafKind::Surface,
        }];
        leaves.extend((0..8).map(|c| Leaf {
            level: 3,
            min: Corner::new(c).of(b_min, 1),
            kind: LeafKind::Surface,
        }));
        let tree = Octree::from_parts(3, leaves, &samples);
        polygonize(&tree, &Flat, &tp_mc::Settings::default()).unwrap()
    }

    /// Every Marching Cubes case of a coarse cell, with finer neighbours on
    /// each of its faces in turn: the coarse polygons pass through the finer
    /// crossings, so no mesh edge inside the shared face is a boundary edge
    /// (a crack), and every walk succeeds.
    #[test]
    fn every_case_with_finer_neighbours_on_every_face_is_crack_free() {
        let mut rng = Rng::new(2026);
        let mut patched = 0usize;
        for face in 0..6u8 {
            let (axis, side) = (usize::from(face / 2), face % 2);
            let plane = 2.0 + 2.0 * f64::from(side);
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for case in 1..255u8 {
                for _ in 0..3 {
                    let (mesh, failures) = coarse_next_to_fine(case, face, &mut rng);
                    assert_eq!(failures, 0, "case {case:#010b}, face {face}");
                    let mut count = std::collections::HashMap::new();
                    for t in mesh.triangles() {
                        for k in 0..3 {
                            let (a, b) = (t[k], t[(k + 1) % 3]);
                            *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
                        }
                    }
                    let pos = mesh.positions();
                    for (&(a, b), &n) in &count {
                        assert!(n <= 2, "non-manifold edge, case {case:#010b}, face {face}");
                        if n == 2 {
                            continue;
                        }
                        let m = 0.5 * (pos[a as usize] + pos[b as usize]);
                        let inside_face = (m[axis] - plane).abs() < 1e-12
                            && m[u] > 2.0 + 1e-9
                            && m[u] < 4.0 - 1e-9
                            && m[v] > 2.0 + 1e-9
                            && m[v] < 4.0 - 1e-9;
                        assert!(
                            !inside_face,
                            "crack on the shared face: case {case:#010b}, face {face}, edge {m}"
                        );
                    }
                    patched += usize::from(mesh.positions().iter().any(|p| {
                        (p[axis] - plane).abs() < 1e-12
                            && p[u] > 2.0
                            && p[u] < 4.0
                            && p[v] > 2.0
                            && p[v] < 4.0
                    }));
                }
            }
        }
        // Most configurations put finer crossings inside the shared face.
        assert!(patched > 1000, "{patched}");
    }

    /// Whether leaf `i` of `tree` is a certified surface leaf that is not
    /// plain only because a neighbour at its level was split.
    fn next_to_refined(tree: &Octree, i: usize) -> bool {
        let leaf = &tree.leaves()[i];
        let s = tree.lattice_size(leaf.level);
        tree.plain_leaf(i).is_none()
            && leaf.kind == LeafKind::Surface
            && (0..27u32).any(|d| {
                let off = [d % 3, d / 3 % 3, d / 9];
                let moved = off.iter().filter(|&&o| o != 1).count();
                let m: Option<Vec<u32>> = (0..3)
                    .map(|k| (leaf.min[k] + off[k] * s).checked_sub(s))
                    .collect();
                (1..=2).contains(&moved)
                    && m.is_some_and(|m| {
                        tree.leaves().iter().any(|l| {
                            l.level > leaf.level
                                && (0..3).all(|k| l.min[k] >= m[k] && l.min[k] < m[k] + s)
                        })
                    })
            })
    }

    /// The loops of plain leaves, taken from the table of lone cells, are
    /// the general polygonizer's: on trees with cells split below the eps
    /// level next to certified leaves (nearly touching balls), edges
    /// crossed twice (a bar's crease) and faces with four crossings, the
    /// meshes with and without the table are the same, and the trees hold
    /// plain leaves of each kind and leaves that are not plain for each
    /// reason.
    #[test]
    fn plain_leaves_polygonize_as_the_general_path() {
        use std::sync::Arc;
        use tp_field::{shapes, DQuat, Field, MeshSdf, Similarity, Sphere, Torus, Transformed};
        use tp_field::{Mesh, Union};
        let moved = |m: &Mesh, rot: DQuat, c: DVec3| -> Field {
            let p = m.positions().iter().map(|&p| rot * p + c).collect();
            let m = Mesh::new(p, m.triangles().to_vec()).unwrap();
            Arc::new(MeshSdf::new(&m).unwrap())
        };
        let ball = |c: DVec3| -> Field {
            Arc::new(Transformed::new(Sphere { radius: 1.0 }, Similarity::translation(c)).unwrap())
        };
        let axis = DVec3::new(1.0, 0.31, -0.17).normalize();
        let sphere = shapes::uv_sphere(1.0, 48, 24);
        let bar = shapes::cuboid(DVec3::new(0.6, 0.5, 2.0));
        let tilt = DQuat::from_axis_angle(DVec3::new(0.3, 1.0, 0.2).normalize(), 0.7);
        // Two unit balls at -a and b.
        let pair = |a: DVec3, b: DVec3| -> Field {
            Arc::new(Union::new(vec![ball(-a), ball(b)]).unwrap())
        };
        let fields: Vec<(Field, f64)> = vec![
            (
                pair(axis * 1.003, axis * 1.003 + DVec3::Y * 0.01),
                1.0 / 16.0,
            ),
            (
                Arc::new(
                    Union::new(vec![
                        moved(&sphere, DQuat::IDENTITY, -axis * 1.004),
                        moved(&bar, tilt, axis * 0.9),
                    ])
                    .unwrap(),
                ),
                1.0 / 24.0,
            ),
            (
                Arc::new(Torus {
                    major: 1.0,
                    minor: 0.3,
                }),
                1.0 / 20.0,
            ),
            // Overlapping a little: a thin neck, which crosses some faces
            // four times with the inside connected across them.
            (
                pair(axis * 0.995, axis * 0.995 + DVec3::Z * 0.013),
                1.0 / 16.0,
            ),
            // A plate 0.8 cells thick at 45 degrees to x and y: on most
            // faces normal to z that it crosses, the two corners on one
            // diagonal are inside it and the other two outside.
            (
                moved(
                    &shapes::cuboid(DVec3::new(0.08, 2.0, 2.0)),
                    DQuat::from_rotation_z(std::f64::consts::FRAC_PI_4),
                    DVec3::new(0.013, 0.021, 0.0),
                ),
                -0.1,
            ),
            // The same with a gap of the plate's width between two slabs:
            // the outside is connected across those faces.
            (
                Arc::new(
                    Union::new(
                        [-1.0, 1.0]
                            .map(|side| {
                                let n = DVec3::new(1.0, 1.0, 0.0).normalize();
                                moved(
                                    &shapes::cuboid(DVec3::new(0.5, 2.0, 2.0)),
                                    DQuat::from_rotation_z(std::f64::consts::FRAC_PI_4),
                                    DVec3::new(0.013, 0.021, 0.0) + n * side * 0.29,
                                )
                            })
                            .to_vec(),
                    )
                    .unwrap(),
                ),
                -0.1,
            ),
        ];
        let (mut plain, mut multi, mut inside, mut doubled, mut beside) = (0, 0, 0, 0, 0);
        for (f, eps) in &fields {
            let options = crate::Options {
                // A negative eps stands for an absolute one.
                eps: if *eps > 0.0 {
                    crate::Eps::Relative(*eps)
                } else {
                    crate::Eps::Absolute(-eps)
                },
                ..crate::Options::default()
            };
            let tree = Octree::build(&**f, &options).unwrap();
            let settings = tp_mc::Settings::default();
            let fast = polygonize_with(&tree, &**f, &settings, true).unwrap();
            let slow = polygonize_with(&tree, &**f, &settings, false).unwrap();
            // (Compared whole, without printing the meshes.)
            let same = fast.1 == slow.1
                && fast.0.triangles() == slow.0.triangles()
                && fast.0.positions() == slow.0.positions();
            assert!(
                same,
                "eps {eps}: the table's loops differ from the general path's"
            );
            for i in 0..tree.leaves().len() {
                match tree.plain_leaf(i) {
                    Some((case, face_neg)) => {
                        plain += 1;
                        // A face whose corners alternate in sign.
                        let checker = tp_mc::cube::FACES.iter().any(|f| {
                            let n = f.map(|c| case >> c & 1);
                            n[0] == n[2] && n[1] == n[3] && n[0] != n[1]
                        });
                        multi += usize::from(checker);
                        inside += usize::from(checker && face_neg != 0);
                    }
                    None if tree.leaf_case(i).is_some() => {
                        doubled += usize::from(tree.hints().plain[i] == crate::octree::NOT_PLAIN);
                        beside += usize::from(next_to_refined(&tree, i));
                    }
                    None => {}
                }
            }
        }
        eprintln!(
            "plain {plain}, with faces of four crossings {multi} (inside star {inside}), \
             crossed twice {doubled}, next to split cells {beside}"
        );
        assert!(plain > 1000 && inside > 0 && multi > inside && doubled > 0 && beside > 0);
    }
}
