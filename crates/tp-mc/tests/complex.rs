//! The cell-complex trait: a grid complex whose face segments are patched
//! with extra vertices (as an adaptive complex's coarse faces are) still
//! polygonizes to a watertight, oriented surface.

mod common;

use common::{assert_watertight, padded};
use tp_field::exec::Exec;
use tp_field::DVec3;
use tp_mc::{polygonize, Cell, CellComplex, FaceRule, Grid, GridCells, Settings, VertexKey};

const PATCH: u64 = 1 << 63;

/// Wraps a grid complex and inserts, on every face segment, the midpoint of
/// its two crossings as an extra vertex shared by both cells of the face.
struct Patched<'a>(GridCells<'a, f64>);

impl CellComplex for Patched<'_> {
    fn cell_count(&self) -> usize {
        self.0.cell_count()
    }
    fn cell(&self, index: usize) -> Option<Cell> {
        self.0.cell(index)
    }
    fn vertex_position(&self, key: VertexKey) -> DVec3 {
        if key & PATCH == 0 {
            return self.0.vertex_position(key);
        }
        let (a, b) = ((key >> 31) & 0x7fff_ffff, key & 0x7fff_ffff);
        (self.0.vertex_position(a) + self.0.vertex_position(b)) * 0.5
    }
    fn face_polyline(&self, index: usize, _face: u8, from: u8, to: u8, out: &mut Vec<VertexKey>) {
        let cell = self.0.cell(index).expect("only mixed cells have segments");
        let (a, b) = (cell.edge_keys[from as usize], cell.edge_keys[to as usize]);
        assert!(a < 1 << 31 && b < 1 << 31);
        out.push(PATCH | (a.min(b) << 31) | a.max(b));
    }
}

fn wobbly(n: usize) -> (Vec<f64>, [usize; 3]) {
    let g = Grid::cube(n, -1.0, 1.0);
    let mut v = Vec::new();
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let p = g.point(x, y, z);
                v.push(p.length() - 0.7 + 0.2 * (6.0 * p.x).sin() * (4.0 * p.z).cos());
            }
        }
    }
    padded(&v, [n; 3])
}

#[test]
fn patched_face_segments_stay_watertight() {
    let (v, dims) = wobbly(14);
    let grid = Grid::new(dims, DVec3::ZERO, DVec3::splat(0.1));
    for rule in [
        FaceRule::Asymptotic,
        FaceRule::Fixed(tp_mc::FaceDecision::JoinNegative),
    ] {
        let plain = GridCells::new(&v, &grid, 0.0, rule).unwrap();
        let a = polygonize(&plain, &Settings::default()).unwrap();
        let patched = Patched(GridCells::new(&v, &grid, 0.0, rule).unwrap());
        let one = Settings {
            exec: Exec::with_threads(1).unwrap(),
            ..Settings::default()
        };
        let b = polygonize(&patched, &one).unwrap();
        let b2 = polygonize(
            &patched,
            &Settings {
                exec: Exec::with_threads(2).unwrap(),
                ..one
            },
        )
        .unwrap();
        assert_eq!(b, b2, "thread count changed the output");
        let ra = assert_watertight(&a, "plain");
        let rb = assert_watertight(&b, "patched");
        assert_eq!(
            (ra.components.len(), ra.euler),
            (rb.components.len(), rb.euler)
        );
        assert!(b.vertex_count() > a.vertex_count());
        // Same boundary curves on faces: the enclosed volume barely moves.
        assert!(
            (ra.volume - rb.volume).abs() < 0.01 * ra.volume,
            "{} vs {}",
            ra.volume,
            rb.volume
        );
    }
}
