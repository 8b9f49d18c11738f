//! Classic one-way ZoomOut (k 20 -> 100, step 5) from a given `p2p_21`,
//! on every vertex (the `zoomout` preset without coupling, target to
//! source: pyFM's `mesh_zoomout_refine_p2p`) and on farthest-point samples
//! ([`fm_match::zoomout_sampled`], the ZoomOut paper's fast variant), with
//! the CPU seconds of each refinement (bases computed before, untimed, as
//! pyFM's `process`), the agreement of the maps, and, for a pair with the
//! same vertex count, the mean Euclidean error of `p2p_21` against the
//! identity (x100, unit-area source). `docs/performance.md` has the
//! side-by-side table with pyFM.
//!
//! ```text
//! RAYON_NUM_THREADS=1 cargo run --release -p fm-match --example zoomout_sampled -- \
//!     ../shared/data/faust_reg/tr_reg_000.off ../shared/data/faust_reg/tr_reg_024.off \
//!     INIT_P2P_21.txt [SAMPLES ...]
//! ```

use fm_match::zoomout_sampled::{zoomout_sampled, SampledZoomOut};
use fm_match::{solve, Directions, InitialMaps, NoProgress, Shape, ShapeOptions, SolverConfig};
use fm_mesh::io::{ids, read_mesh};
use fm_mesh::LaplacianKind;
use fm_test_support::{agreement, cpu_seconds};
use std::path::Path;

/// Mean Euclidean distance x100 between each vertex of S1 and the image of
/// its partner under `p2p_21` (the identity is the ground truth).
fn identity_error(shape_1: &Shape, p2p_21: &[usize]) -> f64 {
    let x = shape_1.points();
    let sum: f64 = p2p_21
        .iter()
        .enumerate()
        .map(|(j, &i)| {
            (0..3)
                .map(|d| (x[[i, d]] - x[[j, d]]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .sum();
    100.0 * sum / p2p_21.len() as f64
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [mesh_1, mesh_2, init, samples @ ..] = args.as_slice() else {
        return Err("usage: zoomout_sampled MESH_1 MESH_2 INIT_P2P_21 [SAMPLES ...]".into());
    };
    let samples: Vec<usize> = if samples.is_empty() {
        vec![SampledZoomOut::default().n_samples]
    } else {
        samples
            .iter()
            .map(|s| s.parse())
            .collect::<Result<_, _>>()?
    };
    let options = ShapeOptions {
        laplacian: LaplacianKind::Cotan,
        ..ShapeOptions::default()
    };
    let shape_1 = Shape::new(read_mesh(Path::new(mesh_1))?, &options)?;
    let shape_2 = Shape::new(read_mesh(Path::new(mesh_2))?, &options)?;
    let (n1, n2) = (shape_1.n_vertices(), shape_2.n_vertices());
    shape_1.basis(200)?;
    shape_2.basis(200)?;
    let p2p_21: Vec<usize> = ids::read_column(Path::new(init))?
        .into_iter()
        .map(|(_, id)| usize::try_from(id))
        .collect::<Result<_, _>>()?;
    let same_size = n1 == n2;
    let report = |name: &str, cpu: f64, map: &[usize], classic: Option<&[usize]>| {
        let error = if same_size {
            format!(", error {:.3}", identity_error(&shape_1, map))
        } else {
            String::new()
        };
        let equal = classic.map_or(String::new(), |c| {
            format!(", {:.1}% equal to classic", 100.0 * agreement(map, c))
        });
        println!("{name}: {cpu:.3} s CPU{error}{equal}");
    };
    report("init", 0.0, &p2p_21, None);

    let mut config = SolverConfig::preset("zoomout")?;
    config.spectral.couple = 0.0;
    config.directions = Directions::TargetToSource;
    let initial = InitialMaps {
        p2p_12: vec![0; n1],
        p2p_21: p2p_21.clone(),
    };
    let cpu = cpu_seconds();
    let classic = solve(&shape_1, &shape_2, &initial, &config, &mut NoProgress)?;
    report("classic", cpu_seconds() - cpu, &classic.p2p_21, None);

    for n_samples in samples {
        let opts = SampledZoomOut {
            n_samples,
            ..SampledZoomOut::default()
        };
        let cpu = cpu_seconds();
        let sampled = zoomout_sampled(&shape_1, &shape_2, &p2p_21, &opts)?;
        let name = format!("sampled ({n_samples})");
        report(
            &name,
            cpu_seconds() - cpu,
            &sampled.p2p_21,
            Some(&classic.p2p_21),
        );
    }
    Ok(())
}
