#![no_main]
//! TOML solver configurations (fm match --config). The body is `fmkit_fuzz::targets::config`.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| fmkit_fuzz::targets::config(data));
