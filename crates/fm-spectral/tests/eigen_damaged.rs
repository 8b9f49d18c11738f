//! The eigensolver on Laplacians of damaged meshes (issue: "block Lanczos
//! did not converge: 90 of 208 eigenpairs" on a FAUST_r shape with 60
//! collapsed faces and the intrinsic Laplacian). Mollified near-zero edges
//! and slivers make `A^{-1/2} W A^{-1/2}` ~1e4 times worse conditioned than on
//! the clean shape; the basis must still come out, A-orthonormal, with
//! small residuals, and agree with the spectrum of the repaired mesh.

use fm_mesh::damage::{damage, Damage};
use fm_mesh::preprocess::{preprocess, PreprocessOptions};
use fm_mesh::{laplacian, Laplacian, LaplacianKind, TriMesh};
use fm_spectral::basis::Basis;
use fm_spectral::eigen::{eigen_basis, EigenOptions};

const K: usize = 120;

fn faust() -> TriMesh {
    fm_test_support::shared_mesh("data/faust_r/tr_reg_000.off")
}

fn laplacian_of(mesh: &TriMesh, opts: &PreprocessOptions, kind: LaplacianKind) -> Laplacian {
    laplacian(&preprocess(mesh, opts).unwrap().mesh, kind).unwrap()
}

/// `||W phi - lambda A phi||_{A^{-1}}` of every pair.
fn residuals(lap: &Laplacian, basis: &Basis) -> Vec<f64> {
    let n = lap.mass.len();
    (0..basis.k())
        .map(|j| {
            let mut w_phi = vec![0.0; n];
            for (c, column) in lap.stiffness.outer_iterator().enumerate() {
                for (r, &w) in column.iter() {
                    w_phi[r] += w * basis.vectors[[c, j]];
                }
            }
            let lambda = basis.eigenvalues[j];
            (0..n)
                .map(|i| {
                    (w_phi[i] - lambda * lap.mass[i] * basis.vectors[[i, j]]).powi(2) / lap.mass[i]
                })
                .sum::<f64>()
                .sqrt()
        })
        .collect()
}

fn check_basis(name: &str, lap: &Laplacian, basis: &Basis) {
    assert_eq!(basis.k(), K);
    assert!(
        basis.eigenvalues[0].abs() < 1e-6,
        "{name}: {}",
        basis.eigenvalues[0]
    );
    assert!(basis.eigenvalues.windows(2).all(|w| w[0] <= w[1]), "{name}");
    // A-orthonormal.
    let n = lap.mass.len();
    for a in [0, 1, K / 2, K - 1] {
        for b in [0, 1, K / 2, K - 1] {
            let dot: f64 = (0..n)
                .map(|i| lap.mass[i] * basis.vectors[[i, a]] * basis.vectors[[i, b]])
                .sum();
            let want = if a == b { 1.0 } else { 0.0 };
            assert!(
                (dot - want).abs() < 1e-8,
                "{name}: <phi_{a}, phi_{b}>_A = {dot}"
            );
        }
    }
    // Residuals far below the eigenvalue gaps (the shape's eigenvalues are
    // O(1)-O(1000) apart): the vectors are eigenvectors, not just orthonormal.
    let res = residuals(lap, basis);
    for (j, r) in res.iter().enumerate() {
        assert!(
            *r < 1e-4 * (basis.eigenvalues[j] + 1.0),
            "{name}: residual of pair {j} is {r:e}"
        );
    }
}

#[test]
fn collapsed_faces_without_welding_give_a_basis_close_to_the_repaired_shape() {
    let clean = faust();
    let d = damage(&clean, &Damage::CollapsedFaces { count: 60 }, 11).unwrap();
    let opts = EigenOptions::default();
    let raw = laplacian_of(
        &d.mesh,
        &PreprocessOptions::keep_everything(),
        LaplacianKind::Intrinsic,
    );
    let basis = eigen_basis(&raw, K, &opts).expect("converges on the mollified Laplacian");
    check_basis("collapsed, unwelded", &raw, &basis);
    // Welding turns each collapsed face into a vertex: nearly the same
    // surface, so nearly the same low spectrum.
    let welded = laplacian_of(
        &d.mesh,
        &PreprocessOptions::default(),
        LaplacianKind::Intrinsic,
    );
    let reference = eigen_basis(&welded, K, &opts).unwrap();
    for j in 1..30 {
        let (a, b) = (basis.eigenvalues[j], reference.eigenvalues[j]);
        assert!(
            (a - b).abs() < 5e-3 * b,
            "eigenvalue {j}: {a} vs {b} welded"
        );
    }
}

#[test]
fn slivers_give_a_basis_with_both_laplacians() {
    let clean = faust();
    let d = damage(&clean, &Damage::Slivers { count: 60 }, 11).unwrap();
    let reference = eigen_basis(
        &laplacian_of(
            &clean,
            &PreprocessOptions::default(),
            LaplacianKind::Intrinsic,
        ),
        K,
        &EigenOptions::default(),
    )
    .unwrap();
    for kind in [LaplacianKind::Intrinsic, LaplacianKind::Cotan] {
        let lap = laplacian_of(&d.mesh, &PreprocessOptions::default(), kind);
        let basis = eigen_basis(&lap, K, &EigenOptions::default())
            .unwrap_or_else(|e| panic!("{kind:?}: {e}"));
        check_basis(kind.name(), &lap, &basis);
        // Splitting edges and faces does not change the surface.
        for j in 1..30 {
            let (a, b) = (basis.eigenvalues[j], reference.eigenvalues[j]);
            assert!(
                (a - b).abs() < 5e-3 * b,
                "{kind:?} eigenvalue {j}: {a} vs {b}"
            );
        }
    }
}
