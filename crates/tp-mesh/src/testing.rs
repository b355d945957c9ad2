//! Helpers for tests and benchmarks: a small seeded random generator and
//! the corpus folder of third-party meshes (`TP_CORPUS`).

use glam::DVec3;

use crate::Aabb;

/// SplitMix64: small, fast, good enough for sampling.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    #[must_use]
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }
    /// A uniform `u64`.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f64()
    }
    /// A uniform point of a box.
    pub fn point_in(&mut self, b: &Aabb) -> DVec3 {
        DVec3::new(
            self.range(b.min.x, b.max.x),
            self.range(b.min.y, b.max.y),
            self.range(b.min.z, b.max.z),
        )
    }
}

/// The corpus folder named by `TP_CORPUS`, for tests that need the shared
/// models (`None`, with a note on stderr, when it is not set). A relative
/// path is taken from the current directory if it names the corpus there
/// (it has `inventory.json`), else from the workspace root, so that
/// `TP_CORPUS=../shared/models cargo test` works from the root although
/// cargo runs each crate's tests in that crate's folder.
#[must_use]
pub fn corpus_dir() -> Option<std::path::PathBuf> {
    let Some(dir) = std::env::var_os("TP_CORPUS").map(std::path::PathBuf::from) else {
        eprintln!("TP_CORPUS is not set: corpus test skipped");
        return None;
    };
    if dir.is_absolute() || dir.join("inventory.json").is_file() {
        return Some(dir);
    }
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    Some(root.join(dir))
}
