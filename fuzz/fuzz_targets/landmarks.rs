#![no_main]
//! Landmark / ground-truth pair files ("i j" lines) and .vts files.
use fm_eval::ground_truth::{read_vts_file, GroundTruth, IdBase};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = fmkit_fuzz::as_file(data, "txt");
    for base in [IdBase::Zero, IdBase::One] {
        if let Ok(gt) = GroundTruth::read_pairs(&path, base, 5000, 7000) {
            assert!(gt.as_pairs().iter().all(|&(a, b)| a < 5000 && b < 7000));
        }
    }
    if let Ok(ids) = read_vts_file(&path, 5000, "source") {
        assert!(ids.iter().all(|&i| i < 5000));
    }
});
