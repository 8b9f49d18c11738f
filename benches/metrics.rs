//! Cost of the evaluation metrics on a 5K-vertex pair: FAUST_r 041 -> 051
//! with the reference's `rhm` maps (`shared/reference/maps`), 5000 `.vts`
//! ground-truth lines. Also heat-method distances from 1000 sources.
//!
//! `cargo bench --bench metrics` (add `RAYON_NUM_THREADS=1` for
//! single-thread figures). Needs `../shared` beside the repository.

use criterion::{criterion_group, criterion_main, Criterion};
use fmkit::eval::metrics::{
    bijectivity_errors, conformal_distortion, coverage, dirichlet_energy, geodesic_errors,
};
use fmkit::eval::{GeodesicMethod, GroundTruth};
use fmkit::mesh::geodesic::{HeatGeodesics, HeatOptions};
use fmkit::spectral::{Shape, ShapeOptions};
use std::hint::black_box;

use fm_test_support::{read_map, shared_path as shared};

struct Pair {
    src: Shape,
    tgt: Shape,
    p2p_12: Vec<usize>,
    p2p_21: Vec<usize>,
    gt_pairs: Vec<(usize, usize)>,
}

fn load() -> Pair {
    let a = fmkit::mesh::io::read_mesh(&shared("data/faust_r/tr_reg_041.off")).unwrap();
    let b = fmkit::mesh::io::read_mesh(&shared("data/faust_r/tr_reg_051.off")).unwrap();
    let (n1, n2) = (a.n_vertices(), b.n_vertices());
    let gt = GroundTruth::read_vts(
        &shared("data/faust_r/corres/tr_reg_041.vts"),
        &shared("data/faust_r/corres/tr_reg_051.vts"),
        n1,
        n2,
    )
    .unwrap();
    let maps = "reference/maps/faust_r_tr_reg_041_tr_reg_051_rhm";
    let p2p_12 = read_map(&shared(&format!("{maps}_src_to_tgt.txt")), n1, n2);
    let p2p_21 = read_map(&shared(&format!("{maps}_tgt_to_src.txt")), n2, n1);
    let src = Shape::new(a, &ShapeOptions::default()).unwrap();
    let tgt = Shape::new(b, &ShapeOptions::default()).unwrap();
    let gt_pairs = src
        .pairs_to_processed(gt.as_pairs(), &tgt, "ground truth")
        .unwrap();
    Pair {
        src,
        tgt,
        p2p_12,
        p2p_21,
        gt_pairs,
    }
}

fn bench_metrics(c: &mut Criterion) {
    let pair = load();
    let heat = GeodesicMethod::default();
    // Factor once outside the timings (cached in the Shapes).
    pair.tgt.heat(&HeatOptions::default()).unwrap();
    pair.src.heat(&HeatOptions::default()).unwrap();
    let mut group = c.benchmark_group("metrics_faust_r_041_051");
    group.sample_size(10);
    group.bench_function("accuracy_heat_5000_gt_lines", |b| {
        b.iter(|| geodesic_errors(&pair.tgt, &pair.p2p_12, &pair.gt_pairs, &heat).unwrap())
    });
    group.bench_function("accuracy_dijkstra_5000_gt_lines", |b| {
        b.iter(|| {
            geodesic_errors(
                &pair.tgt,
                &pair.p2p_12,
                &pair.gt_pairs,
                &GeodesicMethod::Dijkstra,
            )
            .unwrap()
        })
    });
    group.bench_function("bijectivity_heat_5000_vertices", |b| {
        b.iter(|| bijectivity_errors(&pair.src, &pair.p2p_12, &pair.p2p_21, &heat).unwrap())
    });
    group.bench_function("coverage", |b| {
        b.iter(|| coverage(&pair.tgt, black_box(&pair.p2p_12)).unwrap())
    });
    group.bench_function("dirichlet_energy", |b| {
        b.iter(|| dirichlet_energy(&pair.src, &pair.tgt, black_box(&pair.p2p_12)).unwrap())
    });
    group.bench_function("conformal_distortion", |b| {
        b.iter(|| conformal_distortion(&pair.src, &pair.tgt, black_box(&pair.p2p_12)).unwrap())
    });
    group.finish();

    let mut heat_group = c.benchmark_group("heat_geodesics_faust_r_041");
    heat_group.sample_size(10);
    let mesh = pair.src.mesh();
    heat_group.bench_function("factor_robust", |b| {
        b.iter(|| HeatGeodesics::new(mesh, &HeatOptions::default()).unwrap())
    });
    let solver = HeatGeodesics::new(mesh, &HeatOptions::default()).unwrap();
    let sources: Vec<usize> = (0..1000).map(|i| i * mesh.n_vertices() / 1000).collect();
    // One target per source: the cost is the 1000 solves, not the output.
    let queries: Vec<(usize, usize)> = sources.iter().map(|&s| (s, 0)).collect();
    heat_group.bench_function("distances_from_1000_sources", |b| {
        b.iter(|| solver.distances_at(black_box(&queries)).unwrap())
    });
    heat_group.finish();
}

criterion_group!(benches, bench_metrics);
criterion_main!(benches);
