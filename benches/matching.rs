//! Whole matching runs on the FAUST_r pair tr_reg_041 -> tr_reg_051 (5000 /
//! 5001 vertices) from the authors' initial maps (`shared/reference/maps`):
//! the `dirichlet`, `rhm` and `zoomout` presets, each with both eigenbases
//! (K = 200, intrinsic Delaunay Laplacian, as the reference) computed
//! inside the measured loop, and each solve alone on precomputed bases.
//!
//! The authors' Python took 27.8 s for the `dirichlet` fit and 13.8 s for
//! `rhm` on this pair (quiet machine, `shared/reference/README.md`); side
//! by side figures are in `docs/performance.md`. Run single-threaded for
//! comparable numbers: `RAYON_NUM_THREADS=1 cargo bench --bench matching`.

use criterion::{criterion_group, criterion_main, Criterion};
use fmkit::matching::{solve, InitialMaps, Shape, ShapeOptions, SolverConfig};
use fmkit::mesh::io::read_mesh;
use fmkit::mesh::{LaplacianKind, TriMesh};
use std::hint::black_box;
use std::path::Path;

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared");
const CASE: &str = "reference/maps/faust_r_tr_reg_041_tr_reg_051";

fn mesh(name: &str) -> TriMesh {
    let path = format!("{SHARED}/data/faust_r/{name}.off");
    read_mesh(Path::new(&path)).unwrap_or_else(|e| panic!("{e}"))
}

fn map(suffix: &str) -> Vec<usize> {
    let path = format!("{SHARED}/{CASE}_{suffix}.txt");
    std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .lines()
        .map(|l| l.trim().parse().unwrap())
        .collect()
}

fn bench_matching(c: &mut Criterion) {
    let (m1, m2) = (mesh("tr_reg_041"), mesh("tr_reg_051"));
    let init = InitialMaps {
        p2p_12: map("init_src_to_tgt"),
        p2p_21: map("init_tgt_to_src"),
    };
    let options = ShapeOptions {
        laplacian: LaplacianKind::Intrinsic,
        ..ShapeOptions::default()
    };
    let mut group = c.benchmark_group("matching_faust_r_041_051");
    group.sample_size(10);
    for preset in ["dirichlet", "rhm", "zoomout"] {
        let config = SolverConfig::preset(preset).unwrap();
        group.bench_function(format!("{preset}_with_bases_k200"), |b| {
            b.iter(|| {
                let s1 = Shape::new(m1.clone(), &options).unwrap();
                let s2 = Shape::new(m2.clone(), &options).unwrap();
                black_box(solve(&s1, &s2, &init, &config, &mut fm_match::NoProgress).unwrap())
            })
        });
    }
    let s1 = Shape::new(m1.clone(), &options).unwrap();
    let s2 = Shape::new(m2.clone(), &options).unwrap();
    for preset in ["dirichlet", "rhm", "zoomout"] {
        let config = SolverConfig::preset(preset).unwrap();
        group.bench_function(format!("{preset}_solve_only"), |b| {
            b.iter(|| {
                black_box(solve(&s1, &s2, &init, &config, &mut fm_match::NoProgress).unwrap())
            })
        });
    }
    // Classic pyFM ZoomOut (k 20 -> 100, orthogonal coupling only, p2p_21
    // refined alone), the algorithm pyfmaps times.
    let classic = SolverConfig::preset("zoomout")
        .unwrap()
        .with_toml("directions = \"target_to_source\"\n[spectral]\ncouple = 0.0\n")
        .unwrap();
    group.bench_function("classic_zoomout_one_way_solve_only", |b| {
        b.iter(|| black_box(solve(&s1, &s2, &init, &classic, &mut fm_match::NoProgress).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, bench_matching);
criterion_main!(benches);
