#![no_main]

//! The `.npy` reader: a file read must hold as many samples as its shape
//! says, and a 3-D one must give grid dimensions that multiply to them.

use libfuzzer_sys::fuzz_target;
use tp_mc::npy::{read_npy_bytes, Data};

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
            assert_eq!(array.shape.iter().product::<usize>(), n, "shape {:?}", array.shape);
            if let Ok(d) = array.grid_dims() {
                assert_eq!(d.iter().product::<usize>(), n);
            }
        }
    }
});
