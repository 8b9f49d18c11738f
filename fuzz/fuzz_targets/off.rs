#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new("fuzz.off");
    if let Ok((mesh, _)) = fm_mesh::io::parse_off(std::io::Cursor::new(data), path) {
        fmkit_fuzz::check_mesh(&mesh);
    }
});
