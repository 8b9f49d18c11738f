//! Geodesic distances from 1000 sources on a FAUST_r shape (~5K vertices),
//! the workload of the accuracy and bijectivity metrics: the heat method's
//! prefactorization (robust and on the mesh itself) apart from its solves,
//! and edge-graph Dijkstra. Run single-threaded for comparable numbers:
//! `RAYON_NUM_THREADS=1 cargo bench --bench geodesics`.

use criterion::{criterion_group, criterion_main, Criterion};
use fmkit::mesh::geodesic::{dijkstra_pairs, HeatGeodesics, HeatOptions};
use fmkit::mesh::io::read_mesh;
use fmkit::mesh::TriMesh;
use std::hint::black_box;
use std::path::Path;

const N_SOURCES: usize = 1000;

fn mesh() -> TriMesh {
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/faust_r/tr_reg_000.off"
    ));
    read_mesh(path).unwrap_or_else(|e| panic!("{e}"))
}

/// 1000 distinct sources spread over the vertex ids, each paired with one
/// target (as a metric over 1000 ground-truth pairs would be).
fn pairs(n: usize) -> Vec<(usize, usize)> {
    (0..N_SOURCES)
        .map(|k| (k * n / N_SOURCES, (k * 7919 + 17) % n))
        .collect()
}

fn bench_geodesics(c: &mut Criterion) {
    let mesh = mesh();
    let pairs = pairs(mesh.n_vertices());
    let mut group = c.benchmark_group("geodesics_faust_r_000");
    group.sample_size(10);
    for robust in [true, false] {
        let opts = HeatOptions {
            robust,
            ..HeatOptions::default()
        };
        let name = if robust { "robust" } else { "mesh" };
        group.bench_function(format!("heat_prefactor_{name}"), |b| {
            b.iter(|| HeatGeodesics::new(black_box(&mesh), &opts).unwrap())
        });
        let heat = HeatGeodesics::new(&mesh, &opts).unwrap();
        group.bench_function(format!("heat_1000_sources_{name}"), |b| {
            b.iter(|| heat.distances_at(black_box(&pairs)).unwrap())
        });
    }
    group.bench_function("dijkstra_1000_sources", |b| {
        b.iter(|| dijkstra_pairs(black_box(&mesh), black_box(&pairs)).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench_geodesics);
criterion_main!(benches);
