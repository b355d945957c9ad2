//! Times uniform-grid extraction on `.npy` grids (extraction only: the file
//! is read and converted before the clock starts), for `bench/mc/compare.py`.
//!
//! ```text
//! cargo run --release -p tp-mc --example time_npy -- [--repeats N] [--threads 1,2] GRID.npy...
//! ```
//!
//! Prints one JSON object per grid and thread count: median and all run
//! times, Mvoxels/s, triangle and vertex counts, and the output's topology
//! (closed, manifold, Euler characteristic, components).

use std::time::Instant;

use tp_mc::npy::{self, Data};
use tp_mc::{extract_grid, Grid, Settings};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut repeats = 3usize;
    let mut threads = vec![1usize, 2];
    let mut files = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--repeats" => repeats = args.next().ok_or("--repeats needs a value")?.parse()?,
            "--threads" => {
                threads = args
                    .next()
                    .ok_or("--threads needs a value")?
                    .split(',')
                    .map(str::parse)
                    .collect::<Result<_, _>>()?
            }
            _ => files.push(a),
        }
    }
    for f in &files {
        let array = npy::read_npy(f)?;
        let dims = array.grid_dims()?;
        let n = dims[0];
        let grid = Grid::cube(n, -1.0, 1.0);
        let grid = Grid::new(dims, grid.origin, grid.spacing);
        for &t in &threads {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build()?;
            let settings = Settings::default();
            let mut times = Vec::new();
            let mut mesh = None;
            for _ in 0..repeats {
                // Drop the previous output outside the timed region.
                drop(mesh.take());
                let start = Instant::now();
                let m = pool.install(|| match &array.data {
                    Data::F32(v) => extract_grid(v, &grid, &settings),
                    Data::F64(v) => extract_grid(v, &grid, &settings),
                })?;
                times.push(start.elapsed().as_secs_f64());
                mesh = Some(m);
            }
            let mesh = mesh.ok_or("no run")?;
            let r = mesh.report();
            let mut sorted = times.clone();
            sorted.sort_by(f64::total_cmp);
            let median = sorted[sorted.len() / 2];
            let voxels = (dims[0] * dims[1] * dims[2]) as f64;
            println!(
                "{{\"file\": {:?}, \"shape\": [{}, {}, {}], \"threads\": {t}, \"median_s\": {median}, \"runs\": {:?}, \"mvox_per_s\": {}, \"triangles\": {}, \"vertices\": {}, \"closed\": {}, \"manifold\": {}, \"oriented\": {}, \"euler\": {}, \"components\": {}}}",
                f,
                dims[2],
                dims[1],
                dims[0],
                times,
                voxels / median / 1e6,
                mesh.triangle_count(),
                mesh.vertex_count(),
                r.closed,
                r.manifold,
                r.oriented,
                r.euler,
                r.components.len()
            );
        }
    }
    Ok(())
}
