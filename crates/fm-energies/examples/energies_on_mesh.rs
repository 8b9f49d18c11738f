//! Build and solve every smoothness energy on one mesh, with timings.
//!
//! S1 = S2 = the given mesh (default: FAUST tr_reg_000 from the shared data),
//! preprocessed (centered, unit area); `p2p_21` is the identity with 10% of
//! its entries replaced by random vertices. For each energy (reference
//! presets) it prints the construction time (the factorizations done once),
//! the time of one solve, and the energy at `Pi_21 X_1` and at the solution.
//!
//! Run: `cargo run -p fm-energies --example energies_on_mesh [mesh.off]`

use fm_energies::smooth::{make_energy, SmoothInput, ENERGIES};
use fm_mesh::preprocess::{preprocess, PreprocessOptions};
use fm_mesh::{laplacian, LaplacianKind};
use ndarray::Array2;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).unwrap_or_else(|| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/data/faust_reg/tr_reg_000.off"
        )
        .to_string()
    });
    let raw = fm_mesh::io::read_mesh(std::path::Path::new(&path))?;
    let mesh = preprocess(&raw, &PreprocessOptions::default())?.mesh;
    let n = mesh.n_vertices();
    let lap = laplacian(&mesh, LaplacianKind::Cotan)?;
    let t = Instant::now();
    let basis = fm_spectral::eigen::eigen_basis(&lap, 60, &Default::default())?;
    println!(
        "{path}: {n} vertices; basis of 60 in {:.2} s",
        t.elapsed().as_secs_f64()
    );
    let mut rng = fm_mesh::rng::SplitMix64::new(11);
    let mut next = move || rng.next_u64();
    let p2p: Vec<usize> = (0..n)
        .map(|j| {
            if next().is_multiple_of(10) {
                (next() % n as u64) as usize
            } else {
                j
            }
        })
        .collect();
    let x = mesh.vertex_view().to_owned();
    let pulled = Array2::from_shape_fn((n, 3), |(j, c)| x[[p2p[j], c]]);
    println!(
        "{:>10} {:>10} {:>10} {:>14} {:>14}",
        "energy", "build s", "solve s", "E(Pi X)", "E(Y)"
    );
    for entry in ENERGIES {
        let params = entry.reference();
        let t = Instant::now();
        let mut energy = make_energy(&params, &mesh, &lap, Some(&basis))?;
        let build = t.elapsed().as_secs_f64();
        let input = SmoothInput {
            p2p_21: &p2p,
            p2p_12: &p2p,
            points_1: x.view(),
            mass_1: &lap.mass,
            y_prev: None,
        };
        let t = Instant::now();
        let y = energy.solve(&input)?;
        let solve = t.elapsed().as_secs_f64();
        println!(
            "{:>10} {:>10.3} {:>10.3} {:>14.6e} {:>14.6e}",
            energy.name(),
            build,
            solve,
            energy.energy(&input, pulled.view()),
            energy.energy(&input, y.view())
        );
    }
    Ok(())
}
