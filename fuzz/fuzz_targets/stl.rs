#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    tp_fuzz::check(tp_mesh::io::read_stl(data));
});
