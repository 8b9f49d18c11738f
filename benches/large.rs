//! Large meshes (docs/large_meshes.md): the FAUST_r pair 041 -> 051
//! subdivided twice (80K vertices) matched end to end by the pipeline's
//! large-mesh path (default preset, the reference's 5 landmarks), the
//! reduced problem and basis of one 80K shape, and the exact K = 200
//! eigenbasis at 20K and 80K (subdivided once and twice); and classic
//! one-way ZoomOut (k 20 -> 100) on the 6890-vertex FAUST pair 000 -> 024
//! on every vertex and on 1000 samples (docs/performance.md). Heavy:
//! minutes. `RAYON_NUM_THREADS=1 cargo bench --bench large`.

use criterion::{criterion_group, criterion_main, Criterion};
use fmkit::matching::zoomout_sampled::{zoomout_sampled, SampledZoomOut};
use fmkit::matching::{
    solve, Directions, InitMethod, InitialMaps, MatchOptions, MatchRequest, Matcher, MeshSource,
    NoProgress, SolverConfig,
};
use fmkit::mesh::io::{ids, IdBase};
use fmkit::mesh::subdivide::midpoint_subdivide;
use fmkit::mesh::{LaplacianKind, TriMesh};
use fmkit::spectral::eigen::{eigen_basis, EigenOptions};
use fmkit::spectral::reduced::{ReducedOptions, ReducedSpace};
use fmkit::spectral::{Shape, ShapeOptions};
use std::hint::black_box;
use std::path::{Path, PathBuf};

fn shared(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared")
        .join(rel)
}

/// FAUST_r mesh `name` subdivided `levels` times.
fn subdivided(name: &str, levels: usize) -> TriMesh {
    let path = shared(&format!("data/faust_r/{name}.off"));
    let mesh = fmkit::mesh::io::read_mesh(&path).unwrap_or_else(|e| panic!("{e}"));
    midpoint_subdivide(&mesh, levels).unwrap()
}

fn bench_large(c: &mut Criterion) {
    let mut group = c.benchmark_group("large");
    group.sample_size(10);
    let (m1, m2) = (subdivided("tr_reg_041", 2), subdivided("tr_reg_051", 2));
    let landmarks = ids::read_pairs(
        &shared("reference/maps/faust_r_tr_reg_041_tr_reg_051_landmarks.txt"),
        IdBase::Zero,
        m1.n_vertices(),
        m2.n_vertices(),
    )
    .unwrap();
    group.bench_function("match_80k_dirichlet_landmarks", |b| {
        b.iter(|| {
            let request = MatchRequest {
                source: MeshSource::Mesh {
                    mesh: m1.clone(),
                    name: "tr_reg_041_s2".into(),
                },
                target: MeshSource::Mesh {
                    mesh: m2.clone(),
                    name: "tr_reg_051_s2".into(),
                },
                init: InitMethod::landmarks(landmarks.clone()),
                options: MatchOptions::default(),
            };
            black_box(Matcher::run(&request, &mut NoProgress).unwrap())
        })
    });
    let shape = Shape::new(m1.clone(), &ShapeOptions::default()).unwrap();
    let laplacian = shape.laplacian().unwrap();
    let eigen = EigenOptions::default();
    group.bench_function("reduced_basis_k200_80k", |b| {
        b.iter(|| {
            let space =
                ReducedSpace::new(shape.mesh(), laplacian, &ReducedOptions::default()).unwrap();
            black_box(space.basis(200, &eigen).unwrap())
        })
    });
    for (label, levels) in [("20k", 1), ("80k", 2)] {
        let shape = Shape::new(subdivided("tr_reg_041", levels), &ShapeOptions::default()).unwrap();
        let laplacian = shape.laplacian().unwrap();
        group.bench_function(format!("exact_eigen_basis_k200_{label}"), |b| {
            b.iter(|| black_box(eigen_basis(laplacian, 200, &eigen).unwrap()))
        });
    }
    group.finish();
}

/// Classic one-way ZoomOut k 20 -> 100 on FAUST 000 -> 024 (cotan
/// Laplacian, K = 200 computed before), from the ground truth (the
/// identity) blurred through a 10 x 10 functional map as pyFM's
/// "gt-blur-10": on every vertex (the `zoomout` preset without coupling,
/// target to source) and on 1000 farthest-point samples.
fn bench_zoomout(c: &mut Criterion) {
    let mut group = c.benchmark_group("zoomout_faust_6890");
    group.sample_size(10);
    let options = ShapeOptions {
        laplacian: LaplacianKind::Cotan,
        ..ShapeOptions::default()
    };
    let shape = |name: &str| {
        let path = shared(&format!("data/faust_reg/{name}.off"));
        let mesh = fmkit::mesh::io::read_mesh(&path).unwrap_or_else(|e| panic!("{e}"));
        let shape = Shape::new(mesh, &options).unwrap();
        shape.basis(200).unwrap();
        shape
    };
    let (s1, s2) = (shape("tr_reg_000"), shape("tr_reg_024"));
    let identity: Vec<usize> = (0..s2.n_vertices()).collect();
    let blur = SampledZoomOut {
        k_init: 10,
        nit: 0,
        ..SampledZoomOut::default()
    };
    let start = zoomout_sampled(&s1, &s2, &identity, &blur).unwrap().p2p_21;
    let mut config = SolverConfig::preset("zoomout").unwrap();
    config.spectral.couple = 0.0;
    config.directions = Directions::TargetToSource;
    let initial = InitialMaps {
        p2p_12: vec![0; s1.n_vertices()],
        p2p_21: start.clone(),
    };
    group.bench_function("classic_every_vertex", |b| {
        b.iter(|| black_box(solve(&s1, &s2, &initial, &config, &mut NoProgress).unwrap()))
    });
    let sampled = SampledZoomOut::default();
    group.bench_function("sampled_1000", |b| {
        b.iter(|| black_box(zoomout_sampled(&s1, &s2, &start, &sampled).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, bench_large, bench_zoomout);
criterion_main!(benches);
