//! Smooth a noisy pointwise map with the Dirichlet energy.
//!
//! S1 and S2 are the same surface (a generated bumpy sphere of 2562 vertices,
//! or the mesh given as the first argument), S2's vertices in another order;
//! the true map is that permutation. A noisy `p2p_21` sends 10% of S2's
//! vertices to random vertices of S1. `Y_21` from the Dirichlet solve
//! `(W_2 + mu A_2) Y = mu A_2 Pi_21 X_1` is much closer to the true positions
//! than `Pi_21 X_1`, and as smooth as the shape itself.
//!
//! Run: `cargo run -p fm-energies --example dirichlet_smoothing [mesh.off]`

use fm_energies::smooth::{make_energy, SmoothInput, SmoothParams};
use fm_mesh::preprocess::{preprocess, PreprocessOptions};
use fm_mesh::primitives::icosphere_flat_subdivided;
use fm_mesh::{laplacian, LaplacianKind, TriMesh};
use ndarray::Array2;

fn bumpy_sphere(levels: usize) -> TriMesh {
    let (mut v, f) = icosphere_flat_subdivided(levels)
        .expect("a small subdivision level")
        .into_parts();
    for u in &mut v {
        let bump = 1.0 + 0.2 * (3.0 * u[0]).sin() * (2.0 * u[1]).cos();
        *u = [bump * u[0], 1.3 * bump * u[1], 0.8 * bump * u[2]];
    }
    TriMesh::new(v, f).expect("valid generated mesh")
}

fn mean_distance(a: &Array2<f64>, b: &Array2<f64>) -> f64 {
    let total: f64 = a
        .rows()
        .into_iter()
        .zip(b.rows())
        .map(|(x, y)| (&x - &y).dot(&(&x - &y)).sqrt())
        .sum();
    total / a.nrows() as f64
}

fn dirichlet(w: &sprs::CsMat<f64>, y: &Array2<f64>) -> f64 {
    w.iter()
        .map(|(v, (r, c))| v * y.row(r).dot(&y.row(c)))
        .sum()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let raw = match std::env::args().nth(1) {
        Some(path) => fm_mesh::io::read_mesh(std::path::Path::new(&path))?,
        None => bumpy_sphere(4),
    };
    // Centered, unit area: the scale every weight of the presets assumes.
    let s1 = preprocess(&raw, &PreprocessOptions::default())?.mesh;
    let n = s1.n_vertices();
    let mut rng = fm_mesh::rng::SplitMix64::new(7);
    // S2 = S1 reordered: vertex perm[i] of S2 is vertex i of S1.
    let perm = rng.permutation(n);
    let mut v2 = vec![[0.0; 3]; n];
    for (old, &new) in perm.iter().enumerate() {
        v2[new] = s1.vertices()[old];
    }
    let f2 = s1.faces().iter().map(|t| t.map(|i| perm[i])).collect();
    let s2 = TriMesh::new(v2, f2)?;
    let mut truth_21 = vec![0; n];
    for (old, &new) in perm.iter().enumerate() {
        truth_21[new] = old;
    }
    let noisy_21: Vec<usize> = truth_21
        .iter()
        .map(|&i| if rng.below(10) == 0 { rng.below(n) } else { i })
        .collect();

    let lap_2 = laplacian(&s2, LaplacianKind::Cotan)?;
    let lap_1 = laplacian(&s1, LaplacianKind::Cotan)?;
    let x_1 = s1.vertex_view().to_owned();
    let truth = Array2::from_shape_fn((n, 3), |(j, c)| x_1[[truth_21[j], c]]);
    let pulled = Array2::from_shape_fn((n, 3), |(j, c)| x_1[[noisy_21[j], c]]);
    let identity_energy = dirichlet(&lap_2.stiffness, &s2.vertex_view().to_owned());

    println!("{n} vertices, 10% of p2p_21 random");
    println!(
        "{:>8} {:>14} {:>18}",
        "mu", "mean error", "Dirichlet / shape"
    );
    println!(
        "{:>8} {:>14.5} {:>18.3}",
        "Pi X_1",
        mean_distance(&pulled, &truth),
        dirichlet(&lap_2.stiffness, &pulled) / identity_energy
    );
    for couple_weight in [1e1, 1e2, 1e3, 1e4] {
        let params = SmoothParams {
            smooth_weight: 1.0,
            couple_weight,
            ..SmoothParams::default()
        };
        // Factors W_2 + mu A_2 once.
        let mut energy = make_energy(&params, &s2, &lap_2, None)?;
        let input = SmoothInput {
            p2p_21: &noisy_21,
            p2p_12: &[],
            points_1: x_1.view(),
            mass_1: &lap_1.mass,
            y_prev: None,
        };
        let y_21 = energy.solve(&input)?;
        println!(
            "{:>8.0e} {:>14.5} {:>18.3}",
            couple_weight,
            mean_distance(&y_21, &truth),
            dirichlet(&lap_2.stiffness, &y_21) / identity_energy
        );
    }
    Ok(())
}
