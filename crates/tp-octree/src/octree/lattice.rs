//! The lattice of the deepest level and the keys packed from it: every bit
//! layout of the crate's lattice points, corners, edges, faces, cells and
//! mesh vertices is written here, once.
//!
//! A lattice point is a `[u32; 3]` in units of the deepest level's cells
//! (`0..=2^MAX_DEPTH` per axis, so 19 bits). A cell of level `l` has the
//! lattice size `s = 2^(depth - l)`; its lattice edges and faces have the
//! length `2^log` with `log = depth - l`.

use tp_field::{Aabb, DVec3};

/// Bits of one coordinate in a packed point.
const COORD_BITS: u32 = 19;
const COORD_MASK: u64 = (1 << COORD_BITS) - 1;
/// Bits of a packed point: x in bits 0..19, y in 19..38, z in 38..57.
const POINT_BITS: u32 = 3 * COORD_BITS;
const POINT_MASK: u64 = (1 << POINT_BITS) - 1;

#[inline]
fn pack(p: [u32; 3]) -> u64 {
    u64::from(p[0]) | u64::from(p[1]) << COORD_BITS | u64::from(p[2]) << (2 * COORD_BITS)
}

#[inline]
fn unpack(k: u64) -> [u32; 3] {
    [
        (k & COORD_MASK) as u32,
        (k >> COORD_BITS & COORD_MASK) as u32,
        (k >> (2 * COORD_BITS) & COORD_MASK) as u32,
    ]
}

/// A lattice point packed into 57 bits (the key of the samples).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct PointKey(u64);

impl PointKey {
    #[inline]
    pub(crate) fn new(p: [u32; 3]) -> Self {
        PointKey(pack(p))
    }

    #[inline]
    pub(crate) fn point(self) -> [u32; 3] {
        unpack(self.0)
    }

    /// The key as one integer (for hashing into shards).
    #[inline]
    pub(crate) fn bits(self) -> u64 {
        self.0
    }
}

/// The Morton code of a lattice point (bits of x, y, z interleaved, x
/// lowest): consecutive codes are compact blocks.
#[inline]
pub(crate) fn morton(p: [u32; 3]) -> u64 {
    fn spread(v: u32) -> u64 {
        let mut x = u64::from(v) & 0x1f_ffff;
        x = (x | x << 32) & 0x1f_0000_0000_ffff;
        x = (x | x << 16) & 0x1f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        x = (x | x << 2) & 0x1249_2492_4924_9249;
        x
    }
    spread(p[0]) | spread(p[1]) << 1 | spread(p[2]) << 2
}

/// A corner of a cell, `0..8` in the cube numbering of `tp_mc::cube`: bit
/// `k` set means the upper end along axis `k`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Corner(u8);

impl Corner {
    /// The eight corners in cube order.
    pub(crate) const ALL: [Corner; 8] = [
        Corner(0),
        Corner(1),
        Corner(2),
        Corner(3),
        Corner(4),
        Corner(5),
        Corner(6),
        Corner(7),
    ];

    #[inline]
    pub(crate) fn new(c: usize) -> Self {
        debug_assert!(c < 8);
        Corner(c as u8)
    }

    /// Whether the corner is at the upper end along `axis`.
    #[inline]
    pub(crate) fn is_upper(self, axis: usize) -> bool {
        self.0 >> axis & 1 == 1
    }

    /// Its offset from the cell's lower corner in cell sizes (0 or 1 per
    /// axis).
    #[inline]
    pub(crate) fn offset(self) -> [u32; 3] {
        let c = u32::from(self.0);
        [c & 1, c >> 1 & 1, c >> 2 & 1]
    }

    /// The corner of the cell at `min` of lattice size `s` that is the
    /// lattice point `p`, if `p` is one.
    #[inline]
    pub(crate) fn at(p: [u32; 3], min: [u32; 3], s: u32) -> Option<Self> {
        let mut c = 0;
        for k in 0..3 {
            if p[k] == min[k] + s {
                c |= 1 << k;
            } else if p[k] != min[k] {
                return None;
            }
        }
        Some(Corner(c))
    }

    /// Whether this corner is negative in the corner signs `case` (bit
    /// `c`: corner `c` negative).
    #[inline]
    pub(crate) fn is_negative_in(self, case: u8) -> bool {
        case >> self.0 & 1 == 1
    }

    /// The corner of its parent at which the cell at `min` of lattice size
    /// `s` lies (its octant).
    #[inline]
    pub(crate) fn of_child(min: [u32; 3], s: u32) -> Self {
        let o = min.map(|x| x / s % 2);
        Corner((o[0] | o[1] << 1 | o[2] << 2) as u8)
    }

    /// The lattice point of this corner of the cell at `min` of lattice
    /// size `s`.
    #[inline]
    pub(crate) fn of(self, min: [u32; 3], s: u32) -> [u32; 3] {
        let o = self.offset();
        [min[0] + o[0] * s, min[1] + o[1] * s, min[2] + o[2] * s]
    }

    /// This corner of the world box `b`.
    #[inline]
    pub(crate) fn of_box(self, b: &Aabb) -> DVec3 {
        DVec3::new(
            if self.is_upper(0) { b.max.x } else { b.min.x },
            if self.is_upper(1) { b.max.y } else { b.min.y },
            if self.is_upper(2) { b.max.z } else { b.min.z },
        )
    }
}

/// A point of the 3 x 3 x 3 lattice of a group of eight sibling cells (the
/// corners of all eight), as the slot `x + 3 y + 9 z` (`0..27`, the centre
/// 13).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct GroupSlot(u8);

impl GroupSlot {
    /// The group's centre, the corner all eight cells share.
    pub(crate) const CENTRE: GroupSlot = GroupSlot(13);

    /// The slot at offsets `g` (each `0..3`, in cell sizes from the group's
    /// lower corner).
    #[inline]
    pub(crate) fn new(g: [u32; 3]) -> Self {
        debug_assert!(g.iter().all(|&x| x < 3));
        GroupSlot((g[0] + 3 * g[1] + 9 * g[2]) as u8)
    }

    #[inline]
    pub(crate) fn from_index(g: usize) -> Self {
        debug_assert!(g < 27);
        GroupSlot(g as u8)
    }

    /// The slot of corner `corner` of the group's octant `octant` (whose
    /// bits are a [`Corner`]'s).
    #[inline]
    pub(crate) fn of_corner(octant: Corner, corner: Corner) -> Self {
        let (a, b) = (octant.offset(), corner.offset());
        GroupSlot::new([a[0] + b[0], a[1] + b[1], a[2] + b[2]])
    }

    #[inline]
    pub(crate) fn index(self) -> usize {
        usize::from(self.0)
    }

    /// Its offsets from the group's lower corner, in cell sizes.
    #[inline]
    pub(crate) fn offsets(self) -> [u32; 3] {
        let g = u32::from(self.0);
        [g % 3, g / 3 % 3, g / 9]
    }

    /// Its lattice point, for the group at `min` of cells of size `s`.
    #[inline]
    pub(crate) fn point(self, min: [u32; 3], s: u32) -> [u32; 3] {
        let g = self.offsets();
        [min[0] + g[0] * s, min[1] + g[1] * s, min[2] + g[2] * s]
    }
}

/// Bits of [`EdgeKey`] and [`FaceKey`]: the point, then the axis (2 bits),
/// then `log` (5 bits, at most `MAX_DEPTH`).
const AXIS_SHIFT: u32 = POINT_BITS;
const LOG_SHIFT: u32 = POINT_BITS + 2;

/// The lattice edge from `lo` along `axis` of length `2^log`: the point in
/// bits 0..57, the axis in 57..59, `log` from bit 59. Ordered as the
/// integer, so a sorted list of edges is searched by key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct EdgeKey(u64);

impl EdgeKey {
    #[inline]
    pub(crate) fn new(lo: [u32; 3], axis: usize, log: u32) -> Self {
        EdgeKey(pack(lo) | (axis as u64) << AXIS_SHIFT | u64::from(log) << LOG_SHIFT)
    }

    /// Edge `e` (cube numbering of `tp_mc::cube`: axis `e / 4`) of the cell
    /// at `min` of lattice size `s`.
    #[inline]
    pub(crate) fn of_cell(min: [u32; 3], e: usize, s: u32) -> Self {
        let lo = Corner::new(usize::from(tp_mc::cube::EDGES[e][0])).of(min, s);
        EdgeKey::new(lo, e / 4, s.trailing_zeros())
    }

    /// Its lower end.
    #[inline]
    pub(crate) fn lo(self) -> [u32; 3] {
        unpack(self.0 & POINT_MASK)
    }

    #[inline]
    pub(crate) fn axis(self) -> usize {
        (self.0 >> AXIS_SHIFT & 3) as usize
    }

    /// The base-2 logarithm of its length.
    #[inline]
    pub(crate) fn log(self) -> u32 {
        (self.0 >> LOG_SHIFT) as u32
    }

    /// Its upper end.
    #[inline]
    pub(crate) fn hi(self) -> [u32; 3] {
        let mut hi = self.lo();
        hi[self.axis()] += 1 << self.log();
        hi
    }
}

/// The square lattice face with lower corner `lo`, normal `axis` and side
/// `2^log`: the bits of an [`EdgeKey`], the normal in place of the edge's
/// axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct FaceKey(u64);

impl FaceKey {
    #[inline]
    pub(crate) fn new(lo: [u32; 3], normal: usize, log: u32) -> Self {
        FaceKey(EdgeKey::new(lo, normal, log).0)
    }
}

/// The cell at `min` of `level`: the point in bits 0..57, the level from
/// bit 57.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct CellKey(u64);

impl CellKey {
    #[inline]
    pub(crate) fn new(min: [u32; 3], level: u32) -> Self {
        CellKey(pack(min) | u64::from(level) << POINT_BITS)
    }
}

/// What a [`VertexKey`] stands for on its edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum VertexKind {
    /// The first (0) or second (1) crossing on the (finest) edge, from its
    /// lower end.
    Crossing(u8),
    /// The middle vertex of the chord that joins the two crossings of the
    /// edge (a square's side) on the square with normal `normal` that lies
    /// on the `upper` side of the edge along the third axis.
    Middle {
        /// The square's normal axis.
        normal: usize,
        /// Whether the square lies above the edge along the third axis.
        upper: bool,
    },
}

/// A mesh vertex of the polygonizer: the [`EdgeKey`] in bits 0..64 and the
/// kind from bit 64: 0 or 1 for a crossing, `2 + 2 * normal + upper` for a
/// chord's middle vertex. Ordered as the integer (kind first), which is
/// the order of the output's vertices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct VertexKey(u128);

impl VertexKey {
    /// Crossing `j` (0 or 1) on `edge`.
    #[inline]
    pub(crate) fn crossing(edge: EdgeKey, j: u8) -> Self {
        debug_assert!(j < 2);
        VertexKey::from_parts(edge, j)
    }

    /// The middle vertex of the chord on `edge` (see [`VertexKind::Middle`]).
    #[inline]
    pub(crate) fn middle(edge: EdgeKey, normal: usize, upper: bool) -> Self {
        VertexKey::from_parts(edge, 2 + 2 * normal as u8 + u8::from(upper))
    }

    #[inline]
    fn from_parts(edge: EdgeKey, kind: u8) -> Self {
        VertexKey(u128::from(edge.0) | u128::from(kind) << 64)
    }

    #[inline]
    pub(crate) fn edge(self) -> EdgeKey {
        EdgeKey(self.0 as u64)
    }

    #[inline]
    fn kind_bits(self) -> u8 {
        (self.0 >> 64) as u8
    }

    #[inline]
    pub(crate) fn kind(self) -> VertexKind {
        match self.kind_bits() {
            k @ 0..=1 => VertexKind::Crossing(k),
            k => VertexKind::Middle {
                normal: usize::from((k - 2) / 2),
                upper: (k - 2) % 2 == 1,
            },
        }
    }
}

/// Bits of [`OwnedKey`] that hold the field index.
const OWNER_BITS: u32 = 32;

/// A [`VertexKey`] with the index of the field of a leaf that has it:
/// kind in bits 120..128, edge in 56..120, `u32::MAX - owner` in 0..32.
/// Ordered as the vertex keys are and, for one key, the last field first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct OwnedKey(u128);

impl OwnedKey {
    #[inline]
    pub(crate) fn new(k: VertexKey, owner: u32) -> Self {
        OwnedKey(
            u128::from(k.kind_bits()) << 120
                | u128::from(k.edge().0) << 56
                | u128::from(u32::MAX - owner),
        )
    }

    /// The key without its owner: equal for the same vertex.
    #[inline]
    pub(crate) fn vertex_bits(self) -> u128 {
        self.0 >> OWNER_BITS
    }

    #[inline]
    pub(crate) fn key(self) -> VertexKey {
        let edge = EdgeKey((self.0 >> 56) as u64);
        VertexKey::from_parts(edge, (self.0 >> 120) as u8)
    }

    #[inline]
    pub(crate) fn owner(self) -> u32 {
        u32::MAX - (self.0 as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_round_trip() {
        for (p, axis, log) in [
            ([0, 0, 0], 0, 0),
            ([262_144, 5, 7], 2, 18),
            ([3, 262_143, 1], 1, 9),
        ] {
            assert_eq!(PointKey::new(p).point(), p);
            let e = EdgeKey::new(p, axis, log);
            assert_eq!((e.lo(), e.axis(), e.log()), (p, axis, log));
            for j in 0..2 {
                let k = VertexKey::crossing(e, j);
                assert_eq!((k.edge(), k.kind()), (e, VertexKind::Crossing(j)));
            }
            let k = VertexKey::middle(e, 2, true);
            let kind = VertexKind::Middle {
                normal: 2,
                upper: true,
            };
            assert_eq!((k.edge(), k.kind()), (e, kind));
            let o = OwnedKey::new(k, 77);
            assert_eq!((o.key(), o.owner()), (k, 77));
        }
    }

    /// Owned keys sort as their vertex keys, then by owner from the last.
    #[test]
    fn owned_keys_sort_as_vertex_keys() {
        let e = |x: u32, log| EdgeKey::new([x, 1, 2], 1, log);
        let keys = [
            VertexKey::crossing(e(3, 1), 0),
            VertexKey::crossing(e(1, 4), 1),
            VertexKey::middle(e(0, 0), 0, false),
            VertexKey::crossing(e(2, 0), 0),
        ];
        let mut owned: Vec<OwnedKey> = keys
            .iter()
            .flat_map(|&k| [OwnedKey::new(k, 0), OwnedKey::new(k, 5)])
            .collect();
        owned.sort_unstable();
        let mut sorted = keys.to_vec();
        sorted.sort_unstable();
        let back: Vec<(VertexKey, u32)> = owned.iter().map(|o| (o.key(), o.owner())).collect();
        let want: Vec<(VertexKey, u32)> = sorted.iter().flat_map(|&k| [(k, 5), (k, 0)]).collect();
        assert_eq!(back, want);
    }

    #[test]
    fn group_slots_and_corners() {
        for octant in Corner::ALL {
            for c in Corner::ALL {
                let g = GroupSlot::of_corner(octant, c);
                assert_eq!(g.point([0; 3], 1), c.of(octant.of([0; 3], 1), 1));
                assert_eq!(GroupSlot::new(g.offsets()), g);
            }
        }
        assert_eq!(GroupSlot::CENTRE.offsets(), [1; 3]);
        assert_eq!(Corner::new(6).of([10, 20, 30], 4), [10, 24, 34]);
        for c in Corner::ALL {
            assert_eq!(Corner::at(c.of([10, 20, 30], 4), [10, 20, 30], 4), Some(c));
            assert!(c.is_negative_in(1 << c.0) && !c.is_negative_in(!(1 << c.0)));
        }
        assert_eq!(Corner::at([12, 20, 30], [10, 20, 30], 4), None);
    }
}
