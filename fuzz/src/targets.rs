//! The body of every fuzz target: one function per reader, taking the raw
//! bytes of a file. libFuzzer (`fuzz/fuzz_targets/*.rs`) and the replay
//! test of the main workspace (`tests/fuzz_corpus.rs`, which includes this
//! file) run the same code, so what the fuzzer checks, CI checks on the
//! seed corpus and on every crash input kept in `fixtures/fuzz/`.
//!
//! A body panics only when a reader or what runs after it breaks a
//! promise: a panic inside a reader, a non-finite number out of an accepted
//! mesh or configuration, an id out of the range the reader was given.
//! Errors are the expected answer to bad bytes and are ignored.

use fm_match::config::SolverConfig;
use fm_mesh::io::{ids, IdBase};
use fm_mesh::preprocess::{preprocess, PreprocessOptions};
use fm_mesh::report::MeshReport;
use fm_mesh::{laplacian, LaplacianKind, TriMesh};
use std::path::Path;

/// The fuzz targets, by name (the names of `fuzz/fuzz_targets/*.rs` and of
/// the corpus folders).
pub const TARGETS: [&str; 7] = [
    "off",
    "obj",
    "ply_ascii",
    "ply_binary",
    "landmarks",
    "map",
    "config",
];

/// Run target `name` on `data`.
pub fn run(name: &str, data: &[u8]) {
    match name {
        "off" => off(data),
        "obj" => obj(data),
        "ply_ascii" => ply_ascii(data),
        "ply_binary" => ply_binary(data),
        "landmarks" => landmarks(data),
        "map" => map(data),
        "config" => config(data),
        other => panic!("no fuzz target '{other}' (targets: {TARGETS:?})"),
    }
}

/// An OFF file.
pub fn off(data: &[u8]) {
    if let Ok(file) = fm_mesh::io::parse_off(data, Path::new("fuzz.off")) {
        check_mesh_file(&file);
    }
}

/// An OBJ file.
pub fn obj(data: &[u8]) {
    if let Ok(file) = fm_mesh::io::parse_obj(data, Path::new("fuzz.obj")) {
        check_mesh_file(&file);
    }
}

/// The first two header lines of the `ply_*` targets: the encoding is
/// forced, the fuzzer writes the rest of the header and the payload.
pub const PLY_ASCII_START: &[u8] = b"ply\nformat ascii 1.0\n";
/// See [`PLY_ASCII_START`].
pub const PLY_BINARY_START: &[u8] = b"ply\nformat binary_little_endian 1.0\n";

/// A PLY file after `ply\nformat ascii 1.0\n`.
pub fn ply_ascii(data: &[u8]) {
    ply(PLY_ASCII_START, data);
}

/// A PLY file after `ply\nformat binary_little_endian 1.0\n`.
pub fn ply_binary(data: &[u8]) {
    ply(PLY_BINARY_START, data);
}

fn ply(start: &[u8], data: &[u8]) {
    let mut bytes = start.to_vec();
    bytes.extend_from_slice(data);
    if let Ok(file) = fm_mesh::io::parse_ply(&bytes, Path::new("fuzz.ply")) {
        check_mesh_file(&file);
    }
}

/// Landmark / ground-truth pair files (`i j` lines) and `.vts` files, read
/// by the id-file module (`fm_mesh::io::ids`).
pub fn landmarks(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new("fuzz.txt");
    for base in [IdBase::Zero, IdBase::One] {
        if let Ok(pairs) = ids::parse_pairs(text, path, base, 5000, 7000) {
            assert!(pairs.iter().all(|&(a, b)| a < 5000 && b < 7000));
        }
    }
    if let Ok(vts) = ids::parse_vts(text, path, 5000, "source") {
        assert!(vts.iter().all(|&i| i < 5000));
    }
}

/// Pointwise map files (one id per line), as `fm match` writes them, read
/// by the id-file module (`fm_mesh::io::ids`).
pub fn map(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new("fuzz.txt");
    // The lines a map of this file would need, and one more (a wrong length).
    let n_domain = data.iter().filter(|&&b| b == b'\n').count().max(1);
    for base in [IdBase::Zero, IdBase::One] {
        for n in [n_domain, n_domain + 1] {
            let roles = ("source", "target");
            if let Ok(map) = ids::parse_map(text, path, base, n, 1000, roles) {
                assert_eq!(map.n_from(), n);
                assert_eq!(map.n_to(), 1000);
                assert!(map.as_slice().iter().all(|&i| i < 1000));
            }
        }
    }
}

/// TOML solver configurations (`fm match --config`): an accepted one has a
/// schedule the solver can run.
pub fn config(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(config) = SolverConfig::from_toml_str(text) else {
        return;
    };
    config.validate().expect("with_toml validated it");
    let ks = config.k_schedule();
    assert_eq!(ks.len(), config.nit + 1);
    assert_eq!(ks[0], config.k_init);
    assert!(ks.windows(2).all(|w| w[0] <= w[1]), "{ks:?}");
    assert!(config.gamma_schedule().iter().all(|g| g.is_finite()));
}

/// What every mesh target does with a mesh a reader accepted: the report,
/// the default preprocessing and (on small meshes) both Laplacians must not
/// panic either, and never produce a non-finite number.
pub fn check_mesh_file(file: &fm_mesh::io::MeshFile) {
    let mesh = &file.mesh;
    let _ = file.warnings();
    if let Some(colors) = &file.colors {
        assert_eq!(colors.len(), mesh.n_vertices());
    }
    check_mesh(mesh);
}

fn check_mesh(mesh: &TriMesh) {
    let report = MeshReport::of(mesh);
    let _ = report.warnings();
    let Ok(p) = preprocess(mesh, &PreprocessOptions::default()) else {
        return;
    };
    let _ = p.warnings();
    assert!(p.mesh.vertices().iter().flatten().all(|x| x.is_finite()));
    let nearest = p
        .original_to_processed_nearest(mesh)
        .expect("the mesh given");
    assert_eq!(nearest.len(), mesh.n_vertices());
    assert!(nearest.iter().all(|&v| v < p.mesh.n_vertices()));
    if p.mesh.n_faces() <= 256 {
        for kind in [LaplacianKind::Cotan, LaplacianKind::Intrinsic] {
            if let Ok(lap) = laplacian(&p.mesh, kind) {
                // The intrinsic Laplacian is finite by construction; the
                // cotangent one may carry inf on zero-area faces, which the
                // eigensolver refuses with a typed error.
                if kind == LaplacianKind::Intrinsic {
                    assert!(lap.mass.iter().all(|m| m.is_finite()));
                    assert!(lap.stiffness.data().iter().all(|w| w.is_finite()));
                }
            }
        }
    }
}
