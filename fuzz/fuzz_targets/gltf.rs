#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // No base directory: the fuzzer must not reach the file system.
    tp_fuzz::check(tp_mesh::io::read_gltf(data, None));
});
