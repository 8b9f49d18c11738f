//! Nearest-neighbour throughput, the hot spot of every pointwise-map update.
//! 5000 x 5000 random points at d = 3 (kd-tree), 60 and 180 (GEMM), both
//! precisions. Run single-threaded for comparable numbers:
//! `RAYON_NUM_THREADS=1 cargo bench --bench knn`.

use criterion::{criterion_group, criterion_main, Criterion};
use fmkit::spectral::knn::{nearest_neighbors_with, KnnOptions, Precision};
use ndarray::Array2;
use std::hint::black_box;

const N: usize = 5000;

fn random_embedding(seed: u64, n: usize, d: usize) -> Array2<f64> {
    let mut state = seed;
    Array2::from_shape_fn((n, d), |_| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    })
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
                ..KnnOptions::default()
            };
            group.bench_function(format!("d{d}_{precision:?}"), |b| {
                b.iter(|| {
                    black_box(nearest_neighbors_with(emb_1.view(), emb_2.view(), &options).unwrap())
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench_knn);
criterion_main!(benches);
