//! The software rasterizer and the colour transfer that feeds it, on the
//! bundled pair (`fixtures/pair`) with its ground-truth map: one front view
//! of the source, and the source | target pair in a `front,back` grid (what
//! `fm render` draws), at 800 x 600 and 1600 x 1200 with the default options
//! (2 x 2 supersampling); the position colours of the source and their push /
//! pull along the map.
//!
//! `cargo bench --bench rendering` (`-- --quick` for a short run; add
//! `RAYON_NUM_THREADS=1` for single-thread figures: the cells of a grid are
//! drawn in parallel).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use fmkit::mesh::TriMesh;
use fmkit::viz::{
    push_colors, render_pair, render_view, source_colors, transfer_colors, RenderOptions, View,
};
use std::hint::black_box;

const SIZES: [(u32, u32); 2] = [(800, 600), (1600, 1200)];

struct Pair {
    src: TriMesh,
    tgt: TriMesh,
    /// n_src entries: the target vertex of each source vertex.
    p2p_12: Vec<usize>,
}

fn load() -> Pair {
    let (src, tgt, p2p_12) = fm_test_support::fixture_pair();
    Pair { src, tgt, p2p_12 }
}

fn bench_rendering(c: &mut Criterion) {
    let pair = load();
    let src_colors = source_colors(&pair.src);
    let tgt_colors = push_colors(&src_colors, &pair.p2p_12, pair.tgt.n_vertices()).unwrap();
    let options = RenderOptions::default();
    let mut group = c.benchmark_group("rendering_fixture_pair");
    group.sample_size(20);
    for (w, h) in SIZES {
        let size = format!("{w}x{h}");
        group.bench_function(BenchmarkId::new("front_view", &size), |b| {
            b.iter(|| {
                black_box(render_view(&pair.src, &src_colors, View::Front, w, h, &options).unwrap())
            })
        });
        let views = [View::Front, View::Back];
        group.bench_function(BenchmarkId::new("pair_grid_front_back", &size), |b| {
            b.iter(|| {
                let grid =
                    render_pair(&pair.src, &src_colors, &pair.tgt, &tgt_colors, &views, w, h);
                black_box(grid.unwrap())
            })
        });
    }
    group.finish();

    // A partial target-to-source map from the source-to-target one: each
    // hit target vertex pulls from the last source vertex sent to it.
    let mut p2p_21 = vec![None; pair.tgt.n_vertices()];
    for (i, &j) in pair.p2p_12.iter().enumerate() {
        p2p_21[j] = Some(i);
    }
    let mut group = c.benchmark_group("colour_transfer_fixture_pair");
    group.bench_function("source_colors", |b| {
        b.iter(|| black_box(source_colors(&pair.src)))
    });
    group.bench_function("push_along_p2p_12", |b| {
        b.iter(|| black_box(push_colors(&src_colors, &pair.p2p_12, pair.tgt.n_vertices()).unwrap()))
    });
    group.bench_function("pull_along_partial_p2p_21", |b| {
        b.iter(|| black_box(transfer_colors(&src_colors, &p2p_21).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, bench_rendering);
criterion_main!(benches);
