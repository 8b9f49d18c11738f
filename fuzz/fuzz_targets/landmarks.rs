#![no_main]
//! Landmark / ground-truth pair files and .vts files. The body is `fmkit_fuzz::targets::landmarks`.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| fmkit_fuzz::targets::landmarks(data));
