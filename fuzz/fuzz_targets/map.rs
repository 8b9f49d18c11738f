#![no_main]
//! Pointwise map files (one id per line), as `fm match` writes them.
use fm_eval::ground_truth::{read_map_file, IdBase};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = fmkit_fuzz::as_file(data, "txt");
    let n_domain = data.iter().filter(|&&b| b == b'\n').count().max(1);
    for base in [IdBase::Zero, IdBase::One] {
        for n in [n_domain, n_domain + 1] {
            if let Ok(map) = read_map_file(&path, base, n, 1000, "target") {
                assert_eq!(map.len(), n);
                assert!(map.iter().all(|&i| i < 1000));
            }
        }
    }
});
