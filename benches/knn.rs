//! Nearest-neighbour throughput, the hot spot of every pointwise-map update
//! (5000 x 5000 points). Run single-threaded for comparable numbers:
//! `RAYON_NUM_THREADS=1 cargo bench --bench knn`.
//!
//! - `random/`: uniform random points at d = 3 (kd-tree), 60 and 180
//!   (brute-force GEMM, both precisions, and the automatic choice, which
//!   must fall back to brute force: pruning cannot work on such data).
//! - `manifold/`: a sphere sampled twice (different Fibonacci lattices)
//!   mapped into d = 20, 60, 180 dimensions by smooth functions
//!   (plane waves of growing frequency and decaying amplitude, like a
//!   spectral embedding), queries with a little noise: brute force vs the
//!   cluster-pruned search, without and with a hint (the answer with one
//!   query in five moved to a neighbouring index, like a previous iteration's
//!   map).
//! - `faust_gt/`: FAUST_r tr_reg_041 / tr_reg_051 (cotan eigenbases), the
//!   ZoomOut embedding of a converged map: queries `Phi_1[:, :k]`, data
//!   `Phi_2[:, :k] C_21^T` with `C_21` from the ground-truth map, k = 30, 60.
//! - `faust_signs/`: the same bases matched directly (`Phi_2` columns
//!   sign-fixed to `Phi_1`), the test case of the pruned search: the two
//!   embeddings differ by far more than their sampling, pruning skips little
//!   and the automatic choice should cost about the brute force.

use criterion::{criterion_group, criterion_main, Criterion};
use fmkit::mesh::io::read_mesh;
use fmkit::mesh::laplacian::cotan_laplacian;
use fmkit::mesh::preprocess::{preprocess, PreprocessOptions};
use fmkit::spectral::eigen::{eigen_basis, EigenOptions};
use fmkit::spectral::knn::{
    nearest_neighbors_with, nearest_neighbors_with_hint, KnnOptions, Precision, Strategy,
};
use fmkit::spectral::maps::fmap_from_p2p;
use ndarray::{s, Array2, ArrayView2};
use std::hint::black_box;
use std::path::Path;

const N: usize = 5000;
const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared");

struct Lcg(u64);

impl Lcg {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn random_embedding(seed: u64, n: usize, d: usize) -> Array2<f64> {
    let mut rng = Lcg(seed);
    Array2::from_shape_fn((n, d), |_| rng.uniform() - 0.5)
}

/// `n` points of a Fibonacci lattice on the unit sphere, rotated by `twist`.
fn sphere(n: usize, twist: f64) -> Vec<[f64; 3]> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let t = i as f64 * golden + twist;
            [r * t.cos(), r * t.sin(), z]
        })
        .collect()
}

/// Column k: `cos(w_k . p + phase_k) / sqrt(1 + k)` with `|w_k|` growing
/// from 1 to 5, plus uniform noise of amplitude `noise` (relative).
fn smooth_embedding(points: &[[f64; 3]], d: usize, noise: f64, noise_seed: u64) -> Array2<f64> {
    let mut rng = Lcg(7);
    let waves: Vec<([f64; 3], f64, f64)> = (0..d)
        .map(|k| {
            let frequency = 1.0 + 4.0 * (k as f64 / d as f64).sqrt();
            let mut w = [
                rng.uniform() - 0.5,
                rng.uniform() - 0.5,
                rng.uniform() - 0.5,
            ];
            let norm = fmkit::mesh::vec3::norm(w);
            for x in w.iter_mut() {
                *x *= frequency / norm;
            }
            (
                w,
                rng.uniform() * std::f64::consts::TAU,
                1.0 / (1.0 + k as f64).sqrt(),
            )
        })
        .collect();
    let mut noise_rng = Lcg(noise_seed);
    Array2::from_shape_fn((points.len(), d), |(i, k)| {
        let (w, phase, amplitude) = waves[k];
        let p = points[i];
        let wave = (fmkit::mesh::vec3::dot(w, p) + phase).cos();
        amplitude * (wave + noise * (noise_rng.uniform() - 0.5))
    })
}

fn strategy(strategy: Strategy) -> KnnOptions {
    KnnOptions {
        strategy,
        ..KnnOptions::default()
    }
}

/// brute force, pruned, and pruned with a hint, on one pair.
fn bench_pair(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    emb_1: ArrayView2<'_, f64>,
    emb_2: ArrayView2<'_, f64>,
) {
    let brute = strategy(Strategy::BruteForce);
    let pruned = strategy(Strategy::Pruned);
    let exact = nearest_neighbors_with(emb_1, emb_2, &brute).unwrap();
    let hint: Vec<usize> = exact
        .iter()
        .enumerate()
        .map(|(j, &i)| {
            if j % 5 == 0 {
                (i + 1) % emb_1.nrows()
            } else {
                i
            }
        })
        .collect();
    group.bench_function(format!("{name}/brute"), |b| {
        b.iter(|| black_box(nearest_neighbors_with(emb_1, emb_2, &brute).unwrap()))
    });
    group.bench_function(format!("{name}/pruned"), |b| {
        b.iter(|| black_box(nearest_neighbors_with(emb_1, emb_2, &pruned).unwrap()))
    });
    group.bench_function(format!("{name}/pruned_hint"), |b| {
        b.iter(|| {
            black_box(nearest_neighbors_with_hint(emb_1, emb_2, Some(&hint), &pruned).unwrap())
        })
    });
}

/// The preprocessed cotan eigenbasis (n x k) and lumped mass of a FAUST_r
/// mesh.
fn faust_basis(name: &str, k: usize) -> (Array2<f64>, Vec<f64>) {
    let path = format!("{SHARED}/data/faust_r/{name}.off");
    let mesh = read_mesh(Path::new(&path)).unwrap_or_else(|e| panic!("{e}"));
    let mesh = preprocess(&mesh, &PreprocessOptions::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .mesh;
    let laplacian = cotan_laplacian(&mesh);
    let basis = eigen_basis(&laplacian, k, &EigenOptions::default()).unwrap();
    (basis.vectors, laplacian.mass)
}

fn read_map(path: &str) -> Vec<usize> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .lines()
        .map(|l| l.trim().parse().unwrap())
        .collect()
}

fn bench_knn(c: &mut Criterion) {
    let mut group = c.benchmark_group("nearest_neighbors_5000x5000");
    group.sample_size(10);

    for d in [3usize, 60, 180] {
        let emb_1 = random_embedding(1, N, d);
        let emb_2 = random_embedding(2, N, d);
        let precisions: &[Precision] = if d <= 3 {
            &[Precision::F64]
        } else {
            &[Precision::F64, Precision::F32Rerank]
        };
        for &precision in precisions {
            let options = KnnOptions {
                precision,
                strategy: Strategy::BruteForce,
                ..KnnOptions::default()
            };
            group.bench_function(format!("random/d{d}_{precision:?}"), |b| {
                b.iter(|| {
                    black_box(nearest_neighbors_with(emb_1.view(), emb_2.view(), &options).unwrap())
                })
            });
        }
        if d > 3 {
            let auto = KnnOptions::default();
            group.bench_function(format!("random/d{d}_auto"), |b| {
                b.iter(|| {
                    black_box(nearest_neighbors_with(emb_1.view(), emb_2.view(), &auto).unwrap())
                })
            });
        }
    }

    let (points_1, points_2) = (sphere(N, 0.0), sphere(N, 0.37));
    for d in [20usize, 60, 180] {
        let emb_1 = smooth_embedding(&points_1, d, 0.0, 1);
        let emb_2 = smooth_embedding(&points_2, d, 0.05, 2);
        bench_pair(
            &mut group,
            &format!("manifold/d{d}"),
            emb_1.view(),
            emb_2.view(),
        );
    }

    let k_max = 60;
    let ((phi_1, mass_1), (phi_2, _)) = (
        faust_basis("tr_reg_041", k_max),
        faust_basis("tr_reg_051", k_max),
    );
    let case = format!("{SHARED}/reference/maps/faust_r_tr_reg_041_tr_reg_051");
    let p2p_12 = read_map(&format!("{case}_gt_src_to_tgt.txt"));
    for k in [30usize, 60] {
        let (phi_1k, phi_2k) = (phi_1.slice(s![.., ..k]), phi_2.slice(s![.., ..k]));
        // C_21 = Phi_1^T A_1 Pi_12 Phi_2 (k x k) from the ground truth.
        let c_21 = fmap_from_p2p(&p2p_12, phi_2k, phi_1k, &mass_1).unwrap();
        let data = phi_2k.dot(&c_21.t());
        bench_pair(&mut group, &format!("faust_gt/k{k}"), data.view(), phi_1k);

        let mut signed = phi_2k.to_owned();
        let gt_1 = read_vts("tr_reg_041");
        let gt_2 = read_vts("tr_reg_051");
        fm_test_support::align_column_signs(phi_1k, &mut signed, (&gt_1, &gt_2));
        let brute = strategy(Strategy::BruteForce);
        let auto = KnnOptions::default();
        let pruned = strategy(Strategy::Pruned);
        for (label, options) in [("brute", brute), ("auto", auto), ("pruned", pruned)] {
            group.bench_function(format!("faust_signs/k{k}/{label}"), |b| {
                b.iter(|| {
                    black_box(nearest_neighbors_with(phi_1k, signed.view(), &options).unwrap())
                })
            });
        }
    }
    group.finish();
}

/// Template ids of a FAUST_r shape (`corres/NAME.vts`, 0-based).
fn read_vts(name: &str) -> Vec<usize> {
    read_map(&format!("{SHARED}/data/faust_r/corres/{name}.vts"))
        .into_iter()
        .map(|i| i - 1)
        .collect()
}

criterion_group!(benches, bench_knn);
criterion_main!(benches);
