//! Eight `f32` lanes for packet queries, in two representations: portable
//! (`wide::f32x8`, two 128-bit halves unless the whole build targets AVX)
//! and, on x86-64 CPUs that have it, one 256-bit AVX register. The packet
//! traversal is written once over [`Lane8`] and compiled for both; which one
//! runs is decided once per packet at run time (see
//! `docs/adr/0006-avx-packets.md`). Both give bit-identical results: the
//! same IEEE `f32` operations on the same lanes.

use std::ops::{Add, Mul, Sub};

use wide::f32x8;

/// Eight `f32` lanes. Inputs are never NaN, so `max` and `min` need no NaN
/// rule; comparisons give a bit mask (bit `i` for lane `i`).
pub(super) trait Lane8:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self>
{
    fn splat(v: f32) -> Self;
    fn from_array(v: [f32; 8]) -> Self;
    fn max(self, o: Self) -> Self;
    fn min(self, o: Self) -> Self;
    /// The lanes where `self <= o`.
    fn le(self, o: Self) -> u8;
    /// The sum of the lanes (in any order: used only to choose an order).
    fn sum(self) -> f32;
}

impl Lane8 for f32x8 {
    #[inline(always)]
    fn splat(v: f32) -> Self {
        f32x8::splat(v)
    }
    #[inline(always)]
    fn from_array(v: [f32; 8]) -> Self {
        f32x8::from(v)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        self.fast_max(o)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        self.fast_min(o)
    }
    #[inline(always)]
    fn le(self, o: Self) -> u8 {
        self.simd_le(o).to_bitmask() as u8
    }
    #[inline(always)]
    fn sum(self) -> f32 {
        self.reduce_add()
    }
}

#[cfg(target_arch = "x86_64")]
pub(super) use avx::Avx;

/// The AVX representation. Its values are created only inside functions
/// compiled with `#[target_feature(enable = "avx2")]` that run after
/// `is_x86_feature_detected!("avx2")` said yes; that is what makes each
/// `unsafe` block below sound.
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod avx {
    use std::arch::x86_64::*;
    use std::ops::{Add, Mul, Sub};

    use super::Lane8;

    #[derive(Clone, Copy)]
    pub(in crate::mesh_sdf) struct Avx(__m256);

    impl Add for Avx {
        type Output = Avx;
        #[inline(always)]
        fn add(self, o: Avx) -> Avx {
            // SAFETY: AVX is present (see the module's documentation).
            Avx(unsafe { _mm256_add_ps(self.0, o.0) })
        }
    }

    impl Sub for Avx {
        type Output = Avx;
        #[inline(always)]
        fn sub(self, o: Avx) -> Avx {
            // SAFETY: AVX is present (see the module's documentation).
            Avx(unsafe { _mm256_sub_ps(self.0, o.0) })
        }
    }

    impl Mul for Avx {
        type Output = Avx;
        #[inline(always)]
        fn mul(self, o: Avx) -> Avx {
            // SAFETY: AVX is present (see the module's documentation).
            Avx(unsafe { _mm256_mul_ps(self.0, o.0) })
        }
    }

    impl Lane8 for Avx {
        #[inline(always)]
        fn splat(v: f32) -> Self {
            // SAFETY: AVX is present (see the module's documentation).
            Avx(unsafe { _mm256_set1_ps(v) })
        }
        #[inline(always)]
        fn from_array(v: [f32; 8]) -> Self {
            // SAFETY: AVX is present (see the module's documentation); the
            // load reads the eight floats of `v`.
            Avx(unsafe { _mm256_loadu_ps(v.as_ptr()) })
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            // SAFETY: AVX is present (see the module's documentation).
            Avx(unsafe { _mm256_max_ps(self.0, o.0) })
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            // SAFETY: AVX is present (see the module's documentation).
            Avx(unsafe { _mm256_min_ps(self.0, o.0) })
        }
        #[inline(always)]
        fn le(self, o: Self) -> u8 {
            // SAFETY: AVX is present (see the module's documentation).
            unsafe { _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(self.0, o.0)) as u8 }
        }
        #[inline(always)]
        fn sum(self) -> f32 {
            let mut v = [0f32; 8];
            // SAFETY: AVX is present (see the module's documentation); the
            // store writes the eight floats of `v`.
            unsafe { _mm256_storeu_ps(v.as_mut_ptr(), self.0) };
            v.iter().sum()
        }
    }
}
