//! The K = 200 spectra of two FAUST meshes against scipy's
//! `eigsh(W, 200, M=A, sigma=-0.01)` (the reference implementation's
//! solver; `shared/reference/spectrum_*.json`), and the residual and
//! A-orthonormality of the basis on a real mesh.

mod eigen_support;

use eigen_support::*;
use fm_mesh::laplacian::cotan_laplacian;
use fm_mesh::laplacian::intrinsic::{intrinsic_laplacian, DEFAULT_MOLLIFY_FACTOR};
use fm_spectral::eigen::{eigen_basis, EigenOptions};

const FAUST_REG: &str = "data/faust_reg/tr_reg_000.off";
const FAUST_R: &str = "data/faust_r/tr_reg_000.off";

fn reference_eigenvalues(file: &str, kind: &str) -> Vec<f64> {
    let path = fm_test_support::shared_path(&format!("reference/{file}"));
    let text = fm_test_support::read_text(&path);
    let path = path.display();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    json[kind]["eigenvalues"]
        .as_array()
        .unwrap_or_else(|| panic!("{path}: no {kind}.eigenvalues"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The first (zero) eigenvalue absolutely to 1e-8, the others relatively to `rel`.
fn assert_spectrum_matches(got: &[f64], expected: &[f64], rel: f64) {
    assert_eq!(got.len(), expected.len());
    assert!(
        (got[0] - expected[0]).abs() < 1e-8,
        "first eigenvalue {} vs reference {}",
        got[0],
        expected[0]
    );
    for j in 1..got.len() {
        let err = (got[j] - expected[j]).abs() / expected[j];
        assert!(
            err < rel,
            "eigenvalue {j}: {} vs reference {} (relative {err:e}); a gap or a duplicate \
             shifts every later eigenvalue",
            got[j],
            expected[j]
        );
    }
}

#[test]
fn cotan_spectrum_of_faust_reg_matches_scipy_with_small_residuals() {
    let mesh = shared_mesh(FAUST_REG);
    assert_eq!(mesh.n_vertices(), 6890);
    let lap = cotan_laplacian(&mesh);
    let basis = eigen_basis(&lap, 200, &EigenOptions::default()).unwrap();
    let expected = reference_eigenvalues("spectrum_faust_reg_tr_reg_000.json", "cotan");
    assert_spectrum_matches(&basis.eigenvalues, &expected, 1e-8);
    assert!(orthonormality_error(basis.vectors.view(), &lap.mass) < 1e-10);
    let residual = max_relative_residual(&lap, &basis.eigenvalues, basis.vectors.view());
    assert!(residual < 1e-8, "relative residual {residual:e}");
}

#[test]
fn cotan_spectrum_of_faust_r_matches_scipy() {
    let mesh = shared_mesh(FAUST_R);
    let lap = cotan_laplacian(&mesh);
    let basis = eigen_basis(&lap, 200, &EigenOptions::default()).unwrap();
    let expected = reference_eigenvalues("spectrum_faust_r_tr_reg_000.json", "cotan");
    assert_spectrum_matches(&basis.eigenvalues, &expected, 1e-8);
}

#[test]
fn k50_basis_of_faust_r_is_a_orthonormal_with_small_residuals_and_a_prefix_of_k200() {
    let mesh = shared_mesh(FAUST_R);
    let lap = cotan_laplacian(&mesh);
    let basis = eigen_basis(&lap, 50, &EigenOptions::default()).unwrap();
    assert_eq!((basis.n(), basis.k()), (4999, 50));
    assert!(orthonormality_error(basis.vectors.view(), &lap.mass) < 1e-10);
    let residual = max_relative_residual(&lap, &basis.eigenvalues, basis.vectors.view());
    assert!(residual < 1e-8, "relative residual {residual:e}");
    let expected = reference_eigenvalues("spectrum_faust_r_tr_reg_000.json", "cotan");
    assert_spectrum_matches(&basis.eigenvalues, &expected[..50], 1e-8);
}

/// The intrinsic-Delaunay Laplacian is assembled by different code than
/// robust_laplacian (it agrees to ~1e-8 today; 1e-6 leaves room for
/// round-off in the Delaunay flips, whose order may differ).
fn assert_intrinsic_spectrum_matches(file: &str, reference: &str) {
    let mesh = shared_mesh(file);
    let lap = intrinsic_laplacian(&mesh, DEFAULT_MOLLIFY_FACTOR).unwrap();
    let basis = eigen_basis(&lap, 200, &EigenOptions::default()).unwrap();
    let expected = reference_eigenvalues(reference, "intrinsic");
    assert_spectrum_matches(&basis.eigenvalues, &expected, 1e-6);
}

#[test]
fn intrinsic_spectrum_of_faust_reg_matches_scipy() {
    assert_intrinsic_spectrum_matches(FAUST_REG, "spectrum_faust_reg_tr_reg_000.json");
}

#[test]
fn intrinsic_spectrum_of_faust_r_matches_scipy() {
    assert_intrinsic_spectrum_matches(FAUST_R, "spectrum_faust_r_tr_reg_000.json");
}
