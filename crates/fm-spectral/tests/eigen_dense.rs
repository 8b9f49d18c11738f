//! The dense reference solver against closed-form spectra.

mod eigen_support;

use eigen_support::*;
use fm_mesh::laplacian::cotan_laplacian;
use fm_spectral::eigen::dense_eigen;

#[test]
fn dense_sphere_has_the_spherical_harmonic_spectrum() {
    let mesh = icosphere(3, [0.0; 3]);
    let lap = cotan_laplacian(&mesh);
    let basis = dense_eigen(&lap, 25).unwrap();
    assert!(basis.eigenvalues[0].abs() < 1e-8);
    let mut j = 0;
    for l in 0..5usize {
        let exact = (l * (l + 1)) as f64;
        for _ in 0..2 * l + 1 {
            let got = basis.eigenvalues[j];
            assert!(
                (got - exact).abs() <= 0.03 * exact.max(1.0) + 1e-8,
                "eigenvalue {j}: {got} vs l(l+1) = {exact}"
            );
            j += 1;
        }
    }
    assert!(orthonormality_error(basis.vectors.view(), &lap.mass) < 1e-10);
    assert!(max_relative_residual(&lap, &basis.eigenvalues, basis.vectors.view()) < 1e-9);
}
