//! The spectral preprocessing of a shape: cotangent Laplacian assembly and
//! the K = 200 eigenbasis (shift-invert block Lanczos), on the ~5K-vertex
//! FAUST_r mesh and the 6890-vertex FAUST mesh, centered and scaled to unit
//! area. Run single-threaded for comparable numbers:
//! `RAYON_NUM_THREADS=1 cargo bench --bench eigenbasis`.

use criterion::{criterion_group, criterion_main, Criterion};
use fmkit::mesh::laplacian::cotan_laplacian;
use fmkit::mesh::preprocess::{preprocess, PreprocessOptions};
use fmkit::mesh::TriMesh;
use fmkit::spectral::eigen::{eigen_basis, EigenOptions};
use std::hint::black_box;
use std::path::Path;

const MESHES: [(&str, &str); 2] = [
    ("faust_r_4999", "data/faust_r/tr_reg_000.off"),
    ("faust_reg_6890", "data/faust_reg/tr_reg_000.off"),
];

fn load(rel: &str) -> TriMesh {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared")
        .join(rel);
    let mesh = fmkit::mesh::io::read_mesh(&path).unwrap_or_else(|e| panic!("{e}"));
    preprocess(&mesh, &PreprocessOptions::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .mesh
}

fn bench_eigenbasis(c: &mut Criterion) {
    let mut group = c.benchmark_group("eigenbasis");
    group.sample_size(10);
    for (name, rel) in MESHES {
        let mesh = load(rel);
        group.bench_function(format!("cotan_laplacian_{name}"), |b| {
            b.iter(|| black_box(cotan_laplacian(black_box(&mesh))))
        });
        let laplacian = cotan_laplacian(&mesh);
        let options = EigenOptions::default();
        group.bench_function(format!("eigen_basis_k200_{name}"), |b| {
            b.iter(|| black_box(eigen_basis(black_box(&laplacian), 200, &options).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_eigenbasis);
criterion_main!(benches);
