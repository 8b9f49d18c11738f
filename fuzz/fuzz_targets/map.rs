#![no_main]
//! Pointwise map files, as fm match writes them. The body is `fmkit_fuzz::targets::map`.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| fmkit_fuzz::targets::map(data));
