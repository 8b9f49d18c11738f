#![no_main]
//! PLY with the ascii encoding forced by a fixed first two header lines; the
//! fuzzer writes the rest of the header and the body.
use libfuzzer_sys::fuzz_target;

const START: &[u8] = b"ply\nformat ascii 1.0\n";

fuzz_target!(|data: &[u8]| {
    let mut bytes = START.to_vec();
    bytes.extend_from_slice(data);
    let path = std::path::Path::new("fuzz.ply");
    if let Ok((mesh, _)) = fm_mesh::io::parse_ply(&bytes, path) {
        fmkit_fuzz::check_mesh(&mesh);
    }
});
