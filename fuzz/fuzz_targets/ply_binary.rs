#![no_main]
//! PLY files, binary little-endian encoding (forced by the first two header lines). The body is `fmkit_fuzz::targets::ply_binary`.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| fmkit_fuzz::targets::ply_binary(data));
