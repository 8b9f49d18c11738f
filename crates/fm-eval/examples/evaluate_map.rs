//! Evaluate a pointwise map against ground truth: accuracy (mean geodesic
//! error on the target), bijectivity (round trip through the map back),
//! coverage (% of the target's area hit) and smoothness (Dirichlet energy of
//! the mapped coordinates, also relative to the identity of the source).
//!
//! `cargo run -p fm-eval --example evaluate_map -- A.off B.off MAP_12.txt GT_12.txt [MAP_21.txt]`
//!
//! Map and ground-truth files have one 0-based target id per source vertex
//! (the `src_to_tgt.txt` of `fm match`). Without arguments: the bundled pair
//! in `fixtures/pair` and its ground truth, with the nearest-vertex map in 3D
//! (after both shapes are centred and scaled to unit area) as the map and
//! its counterpart as the map back: the "no matching at all" baseline.

use fm_eval::{evaluate, GroundTruth, MetricOptions, Metrics};
use fm_mesh::io::{ids, read_mesh, IdBase};
use fm_spectral::knn::nearest_neighbors_3d;
use fm_spectral::{Shape, ShapeOptions};
use std::error::Error;
use std::path::{Path, PathBuf};

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let m = run(&args)?;
    println!(
        "accuracy     {:8.3}  (mean geodesic error x100, sqrt(area) units; {} GT points)",
        m.accuracy, m.n_gt_points
    );
    if let Some(b) = m.bijectivity {
        println!("bijectivity  {b:8.3}  (mean round-trip error on the source, same units)");
    }
    println!(
        "coverage     {:8.2}  (% of the target's area the map hits)",
        m.coverage
    );
    println!(
        "smoothness   {:8.3}  (Dirichlet energy; {:.2} x the source's own)",
        m.smoothness, m.smoothness_ratio
    );
    Ok(())
}

/// The bundled fixture file `name`.
pub fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/pair")
        .join(name)
}

/// Read the meshes, maps and ground truth named by `args` (or the bundled
/// defaults, see the top of the file) and compute their metrics.
pub fn run(args: &[String]) -> Result<Metrics, Box<dyn Error>> {
    let path =
        |k: usize, default: &str| args.get(k).map_or_else(|| fixture(default), PathBuf::from);
    let mesh_a = read_mesh(&path(0, "creature_a.off"))?;
    let mesh_b = read_mesh(&path(1, "creature_b.off"))?;
    let (n_a, n_b) = (mesh_a.n_vertices(), mesh_b.n_vertices());
    // Centred, unit-area copies with their cached geometry (areas, heat geodesics).
    let opts = ShapeOptions::default();
    let (src, tgt) = (Shape::new(mesh_a, &opts)?, Shape::new(mesh_b, &opts)?);
    let gt = GroundTruth::read_map(&path(3, "gt_a_to_b.txt"), IdBase::Zero, n_a, n_b)?;
    let (map_12, map_21) = match args.get(2) {
        Some(map) => (
            ids::read_map(Path::new(map), IdBase::Zero, n_a, n_b, ("source", "target"))?.into_vec(),
            match args.get(4) {
                Some(back) => Some(
                    ids::read_map(
                        Path::new(back),
                        IdBase::Zero,
                        n_b,
                        n_a,
                        ("target", "source"),
                    )?
                    .into_vec(),
                ),
                None => None,
            },
        ),
        None => (
            nearest_vertex_map(&src, &tgt)?,
            Some(nearest_vertex_map(&tgt, &src)?),
        ),
    };
    let options = MetricOptions {
        curve_steps: 0, // no cumulative error curve
        ..MetricOptions::default()
    };
    Ok(evaluate(
        &src,
        &tgt,
        &map_12,
        map_21.as_deref(),
        &gt,
        &options,
    )?)
}

/// For each ORIGINAL vertex of `from`, the original id of the nearest vertex
/// of `to` in 3D, both shapes centred and at unit area (`from.n_original()`
/// entries, ids of `to`'s mesh).
pub fn nearest_vertex_map(from: &Shape, to: &Shape) -> Result<Vec<usize>, Box<dyn Error>> {
    let processed = nearest_neighbors_3d(to.mesh().vertices(), from.mesh().vertices())?;
    Ok(from
        .processed_of_original()
        .iter()
        .map(|&p| to.original_ids()[processed[p]])
        .collect())
}
