#![no_main]

//! The `.npy` reader: a file read must hold as many samples as its shape
//! says, and a 3-D one must give grid dimensions that multiply to them.
//! (Products are taken without overflow: a shape with a zero dimension may
//! have huge others and hold nothing.)

use libfuzzer_sys::fuzz_target;
use tp_mc::npy::{read_npy_bytes, Data};

/// The number of samples of a shape, `None` if it overflows.
fn count(shape: &[usize]) -> Option<usize> {
    if shape.contains(&0) {
        return Some(0);
    }
    shape.iter().try_fold(1usize, |a, &d| a.checked_mul(d))
}

fuzz_target!(|data: &[u8]| {
    match read_npy_bytes(data) {
        Err(e) => {
            let _ = e.to_string();
        }
        Ok(array) => {
            let n = match &array.data {
                Data::F32(v) => v.len(),
                Data::F64(v) => v.len(),
            };
            assert_eq!(count(&array.shape), Some(n), "shape {:?}", array.shape);
            if let Ok(d) = array.grid_dims() {
                assert_eq!(count(&d), Some(n), "grid {d:?}");
            }
        }
    }
});
