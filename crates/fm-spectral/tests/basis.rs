//! Projection onto and reconstruction from the spectral basis.

mod eigen_support;

use eigen_support::*;
use fm_mesh::laplacian::cotan_laplacian;
use fm_spectral::eigen::{eigen_basis, EigenOptions};
use fm_spectral::SpectralError;
use ndarray::{Array2, Axis};

fn sphere_basis() -> (
    fm_mesh::TriMesh,
    fm_mesh::Laplacian,
    fm_spectral::basis::Basis,
) {
    let mesh = icosphere(3, [0.0; 3]);
    let lap = cotan_laplacian(&mesh);
    let basis = eigen_basis(&lap, 30, &EigenOptions::default()).unwrap();
    (mesh, lap, basis)
}

/// `Phi^T A Phi = I`, so projecting `Phi c` returns `c`.
#[test]
fn project_inverts_reconstruct() {
    let (_, lap, basis) = sphere_basis();
    let coeffs = Array2::from_shape_fn((20, 3), |(i, j)| ((i * 7 + j * 3) % 5) as f64 - 2.0);
    let f = basis.reconstruct(coeffs.view()).unwrap();
    assert_eq!(f.dim(), (basis.n(), 3));
    let back = basis.project(f.view(), &lap.mass, 20).unwrap();
    assert_eq!(back.dim(), (20, 3));
    for (x, y) in back.iter().zip(coeffs.iter()) {
        assert!((x - y).abs() < 1e-10, "{x} vs {y}");
    }
}

/// Reconstruct after project is the A-orthogonal projection onto the first
/// k eigenfunctions: idempotent, with an A-orthogonal remainder.
#[test]
fn reconstruct_of_project_is_an_a_orthogonal_projection() {
    let (mesh, lap, basis) = sphere_basis();
    let f = Array2::from_shape_fn((basis.n(), 2), |(i, j)| {
        let p = mesh.vertices()[i];
        (p[0] * 3.0 + j as f64).sin() * p[2] + p[1] * p[1]
    });
    let k = 16;
    let pf = basis
        .reconstruct(basis.project(f.view(), &lap.mass, k).unwrap().view())
        .unwrap();
    let ppf = basis
        .reconstruct(basis.project(pf.view(), &lap.mass, k).unwrap().view())
        .unwrap();
    for (x, y) in pf.iter().zip(ppf.iter()) {
        assert!((x - y).abs() < 1e-10);
    }
    let remainder = &f - &pf;
    let coeffs_of_remainder = basis.project(remainder.view(), &lap.mass, k).unwrap();
    assert!(coeffs_of_remainder.iter().all(|x| x.abs() < 1e-10));
}

/// The coordinates of the unit sphere are l = 1 spherical harmonics: the
/// first four eigenfunctions reconstruct them up to discretization error.
#[test]
fn sphere_coordinates_live_in_the_first_four_eigenfunctions() {
    let (mesh, lap, basis) = sphere_basis();
    let xyz = mesh.vertex_view().to_owned();
    let coeffs = basis.project(xyz.view(), &lap.mass, 4).unwrap();
    let back = basis.reconstruct(coeffs.view()).unwrap();
    let err = (&back - &xyz)
        .map(|x| x.abs())
        .fold(0.0f64, |m, &x| m.max(x));
    assert!(err < 0.01, "max reconstruction error {err}");
    // The constant coefficient of a centered shape is zero.
    assert!(coeffs
        .index_axis(Axis(0), 0)
        .iter()
        .all(|x| x.abs() < 1e-10));
}

#[test]
fn truncated_gives_the_first_columns_and_refuses_k_above_the_basis() {
    let (_, _, basis) = sphere_basis();
    let t = basis.truncated(5).unwrap();
    assert_eq!(t.dim(), (basis.n(), 5));
    assert_eq!(t.column(4), basis.vectors.column(4));
    assert_eq!(
        basis.eigenvalues_truncated(5).unwrap(),
        &basis.eigenvalues[..5]
    );
    assert!(matches!(
        basis.truncated(31),
        Err(SpectralError::InvalidSize(_))
    ));
    assert!(basis.eigenvalues_truncated(31).is_err());
}

#[test]
fn shape_errors_name_the_sizes() {
    let (_, lap, basis) = sphere_basis();
    let n = basis.n();
    let wrong_rows = Array2::<f64>::zeros((n - 1, 3));
    match basis.project(wrong_rows.view(), &lap.mass, 4) {
        Err(SpectralError::ShapeMismatch(msg)) => assert!(msg.contains(&format!("{}", n - 1))),
        other => panic!("expected ShapeMismatch, got {other:?}"),
    }
    let f = Array2::<f64>::zeros((n, 3));
    assert!(matches!(
        basis.project(f.view(), &lap.mass[1..], 4),
        Err(SpectralError::ShapeMismatch(_))
    ));
    assert!(matches!(
        basis.project(f.view(), &lap.mass, 31),
        Err(SpectralError::InvalidSize(_))
    ));
    assert!(matches!(
        basis.reconstruct(Array2::<f64>::zeros((31, 1)).view()),
        Err(SpectralError::InvalidSize(_))
    ));
}
