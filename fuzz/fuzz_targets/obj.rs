#![no_main]
//! OBJ files. The body is `fmkit_fuzz::targets::obj`.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| fmkit_fuzz::targets::obj(data));
