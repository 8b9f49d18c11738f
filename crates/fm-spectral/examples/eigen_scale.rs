//! K eigenpairs of a mesh at scale: the exact shift-invert Lanczos of
//! `fm_spectral::eigen` and the reduced basis of `fm_spectral::reduced`,
//! with CPU seconds and peak memory, for docs/large_meshes.md.
//!
//! ```text
//! RAYON_NUM_THREADS=1 cargo run --release -p fm-spectral --example eigen_scale -- MESH.off [K] [exact|reduced|both|lift] [N_SAMPLES]
//! ```

use fm_mesh::io::read_mesh;
use fm_mesh::preprocess::{preprocess, PreprocessOptions};
use fm_mesh::{laplacian, LaplacianKind};
use fm_spectral::eigen::{eigen_basis, EigenOptions};
use fm_spectral::reduced::{lift_map, LiftOptions, ReducedOptions, ReducedSpace};
use fm_test_support::cpu_seconds;
use std::path::Path;

/// Peak resident memory in MB (`VmHWM`).
fn peak_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .unwrap_or_default()
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(0.0, |kb| kb / 1024.0)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args
        .first()
        .ok_or("usage: eigen_scale MESH [K] [exact|reduced|both|lift] [N_SAMPLES]")?;
    let k: usize = args.get(1).map_or(Ok(200), |s| s.parse())?;
    let which = args.get(2).map_or("both", String::as_str);
    let n_samples: usize = args.get(3).map_or(Ok(3000), |s| s.parse())?;
    let mesh = preprocess(&read_mesh(Path::new(path))?, &PreprocessOptions::default())?.mesh;
    let lap = laplacian(&mesh, LaplacianKind::Cotan)?;
    println!("{path}: {} vertices, K = {k}", mesh.n_vertices());
    let mut exact = None;
    if which == "exact" || which == "both" {
        let t = cpu_seconds();
        let basis = eigen_basis(&lap, k, &EigenOptions::default())?;
        println!(
            "exact   basis: cpu {:7.2} s, peak {:6.0} MB",
            cpu_seconds() - t,
            peak_mb()
        );
        exact = Some(basis);
    }
    if which != "exact" {
        let t = cpu_seconds();
        let opts = ReducedOptions {
            n_samples,
            ..Default::default()
        };
        let space = ReducedSpace::new(&mesh, &lap, &opts)?;
        let t_space = cpu_seconds() - t;
        let basis = space.basis(k, &EigenOptions::default())?;
        println!(
            "reduced basis: cpu {:7.2} s (samples + local functions {t_space:.2} s), m = {}, peak {:6.0} MB",
            cpu_seconds() - t,
            space.n_samples(),
            peak_mb()
        );
        if which == "lift" {
            // The self-map through the identity of the samples, in the lifted
            // 60-column basis: the cost of making a reduced map dense.
            let t = cpu_seconds();
            let lifted = space.lift(basis.vectors.slice(ndarray::s![.., ..60.min(k)]))?;
            let t_lift = cpu_seconds() - t;
            let identity: Vec<usize> = (0..space.n_samples()).collect();
            let t = cpu_seconds();
            let p2p = lift_map(
                &space,
                &space,
                &identity,
                lifted.view(),
                lifted.view(),
                &LiftOptions::default(),
            )?;
            let fixed = p2p.iter().enumerate().filter(|(i, &j)| *i == j).count();
            let twins = p2p
                .iter()
                .enumerate()
                .filter(|(i, &j)| *i != j && lifted.row(*i) == lifted.row(j))
                .count();
            let single = space
                .interpolation
                .outer_iterator()
                .filter(|r| r.nnz() == 1)
                .count();
            println!("  {twins} unfixed vertices have the same embedding as their image; {single} rows of U have one entry");
            println!(
                "lift: basis lifted in {t_lift:.2} s, dense self-map in {:.2} s ({fixed} of {} vertices fixed), peak {:.0} MB",
                cpu_seconds() - t,
                p2p.len(),
                peak_mb()
            );
        }
        if let Some(exact) = &exact {
            for j in [1, 10, 50, 100, 150, k - 1].into_iter().filter(|&j| j < k) {
                let (r, e) = (basis.eigenvalues[j], exact.eigenvalues[j]);
                println!(
                    "  lambda_{j:<3}: exact {e:10.3}  reduced {r:10.3}  ({:+.2}%)",
                    100.0 * (r / e - 1.0)
                );
            }
        }
    }
    Ok(())
}
