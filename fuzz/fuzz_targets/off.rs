#![no_main]
//! OFF files. The body is `fmkit_fuzz::targets::off`.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| fmkit_fuzz::targets::off(data));
