//! C: whether the part of the cell boundary opposite a star point is one
//! disk per boundary loop of the surface, by Euler characteristic.

/// The chords of one face: its crossings listed counter-clockwise seen
/// from outside, `neg_after(i)` the sign of the boundary just after
/// crossing `i`, `star_neg` the side of the face's star point. Every
/// boundary arc of the other side than the star point is cut off by a
/// chord joining its ends. Chords run from the crossing where the walk
/// enters the negative part to the one where it leaves it, so the positive
/// part is on their left seen from outside (the Marching Cubes tables'
/// orientation, `tp_mc::cube`).
pub(crate) fn face_chords(
    n: usize,
    neg_after: impl Fn(usize) -> bool,
    star_neg: bool,
    mut chord: impl FnMut(usize, usize),
) {
    for i in 0..n {
        let a = neg_after(i);
        if a != star_neg {
            let j = (i + 1) % n;
            if a {
                chord(i, j);
            } else {
                chord(j, i);
            }
        }
    }
}

/// [`boundary_is_disks`], remembered for the common cells whose edges
/// cross at most once: the answer then depends only on the corner signs,
/// the star sides of the faces with four crossings and `inside` (2^15
/// cases, filled in as they occur).
pub(super) fn boundary_is_disks_memo(
    neg: &[bool; 8],
    counts: &[u8; 12],
    face_neg: &[bool; 6],
    inside: bool,
) -> bool {
    use std::sync::atomic::{AtomicU8, Ordering};
    use tp_mc::cube::FACE_EDGES;
    // 0: not known yet, 1: false, 2: true.
    static MEMO: [AtomicU8; 1 << 15] = [const { AtomicU8::new(0) }; 1 << 15];
    if counts.iter().any(|&c| c > 1) {
        return boundary_is_disks(neg, counts, face_neg, inside);
    }
    let case = (0..8).fold(0usize, |acc, c| acc | usize::from(neg[c]) << c);
    let multi = (0..6).fold(0usize, |acc, f| {
        let k: u8 = FACE_EDGES[f].iter().map(|&e| counts[usize::from(e)]).sum();
        acc | usize::from(k >= 4 && face_neg[f]) << f
    });
    let key = case | multi << 8 | usize::from(inside) << 14;
    match MEMO[key].load(Ordering::Relaxed) {
        0 => {
            let r = boundary_is_disks(neg, counts, face_neg, inside);
            MEMO[key].store(1 + u8::from(r), Ordering::Relaxed);
            r
        }
        m => m == 2,
    }
}

/// Whether the part of the cell boundary on the other side than a star
/// point on side `inside` is a union of disks, one per boundary loop of
/// the surface, given the corner signs, the edge crossing counts and the
/// face star points' sides.
///
/// The part lies on a sphere, so each of its components is a sphere with
/// `b_i >= 1` holes and Euler characteristic `2 - b_i`; all are disks iff
/// the Euler characteristic of the part equals the number of loops. The
/// characteristic is counted on the cell complex of the boundary: corners
/// and crossings, edge segments and face chords, face regions (a face cut
/// by `k` chords has one region on its star point's side and `k` on the
/// other). This subsumes Marching Cubes' sign rule: without crossings the
/// star point must have the corners' sign (no hidden bubble), and in the
/// body-diagonal case the majority sign.
pub(super) fn boundary_is_disks(
    neg: &[bool; 8],
    counts: &[u8; 12],
    face_neg: &[bool; 6],
    inside: bool,
) -> bool {
    use tp_field::tp_mesh::union_find::{find, union};
    use tp_mc::cube::{EDGES, FACES, FACE_EDGES};
    // The part's side: negative iff the star point is outside.
    let part_neg = !inside;
    let mut base = [0usize; 13];
    for e in 0..12 {
        base[e + 1] = base[e] + usize::from(counts[e]);
    }
    let crossings = base[12];
    let mut v = crossings + neg.iter().filter(|&&n| n == part_neg).count();
    let mut edges = 0usize;
    for e in 0..12 {
        let lo = neg[usize::from(EDGES[e][0])];
        // Segments alternate in sign starting with the lower corner's.
        edges += (0..=usize::from(counts[e]))
            .filter(|&k| (lo != (k % 2 == 1)) == part_neg)
            .count();
    }
    let mut faces = 0usize;
    let mut parent: [u8; 24] = std::array::from_fn(|i| i as u8);
    // At most two crossings per edge: 24 on the cell, 8 on a face.
    let (mut ids, mut after) = ([0u8; 8], [false; 8]);
    for f in 0..6 {
        let mut n = 0;
        for i in 0..4 {
            let c = usize::from(FACES[f][i]);
            let e = usize::from(FACE_EDGES[f][i]);
            let k = usize::from(counts[e]);
            let forward = usize::from(EDGES[e][0]) == c;
            for j in 0..k {
                let idx = if forward { j } else { k - 1 - j };
                ids[n] = (base[e] + idx) as u8;
                after[n] = neg[c] != (j % 2 == 0);
                n += 1;
            }
        }
        let k = n / 2;
        edges += k;
        faces += if k == 0 {
            usize::from(neg[usize::from(FACES[f][0])] == part_neg)
        } else if face_neg[f] == part_neg {
            1
        } else {
            k
        };
        face_chords(
            n,
            |i| after[i],
            face_neg[f],
            |i, j| {
                union(&mut parent, ids[i], ids[j]);
            },
        );
    }
    let loops = (0..crossings as u8)
        .filter(|&x| find(&mut parent, x) == x)
        .count();
    v += faces;
    v == edges + loops
}
