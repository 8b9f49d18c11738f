//! Bad input and bad options give typed errors (never panics), and the
//! solver is deterministic.

mod eigen_support;

use eigen_support::*;
use fm_mesh::laplacian::cotan_laplacian;
use fm_mesh::Laplacian;
use fm_spectral::eigen::{dense_eigen, eigen_basis, EigenOptions};
use fm_spectral::SpectralError;

fn sphere_laplacian(levels: usize) -> Laplacian {
    cotan_laplacian(&icosphere(levels, [0.0; 3]))
}

#[test]
fn same_input_gives_the_same_basis_bit_for_bit() {
    let lap = sphere_laplacian(3);
    let opts = EigenOptions::default();
    let a = eigen_basis(&lap, 40, &opts).unwrap();
    let b = eigen_basis(&lap, 40, &opts).unwrap();
    assert_eq!(a.eigenvalues, b.eigenvalues);
    assert_eq!(a.vectors, b.vectors);
}

#[test]
fn eigenvectors_follow_the_sign_convention() {
    let lap = sphere_laplacian(3);
    for basis in [
        eigen_basis(&lap, 30, &EigenOptions::default()).unwrap(),
        dense_eigen(&lap, 30).unwrap(),
    ] {
        for (j, column) in basis.vectors.columns().into_iter().enumerate() {
            let largest =
                column
                    .iter()
                    .copied()
                    .fold(0.0f64, |m, x| if x.abs() > m.abs() { x } else { m });
            assert!(
                largest > 0.0,
                "eigenvector {j}: largest entry {largest} is negative"
            );
        }
    }
}

#[test]
fn k_zero_and_k_above_n_are_invalid_sizes_naming_k_and_n() {
    let lap = sphere_laplacian(1);
    let n = lap.mass.len();
    let opts = EigenOptions::default();
    for k in [0, n + 1] {
        for result in [eigen_basis(&lap, k, &opts), dense_eigen(&lap, k)] {
            match result {
                Err(SpectralError::InvalidSize(msg)) => {
                    assert!(msg.contains(&format!("k = {k}")), "{msg}")
                }
                other => panic!("k = {k}: expected InvalidSize, got {other:?}"),
            }
        }
    }
}

/// Above the dense fallback size, k too close to n is refused up front (no
/// factorization, no n x n matrix), naming k and n.
#[test]
fn k_close_to_n_on_a_large_mesh_is_refused() {
    let lap = sphere_laplacian(5);
    let n = lap.mass.len();
    assert!(n > 10_000);
    let k = n - 100;
    match eigen_basis(&lap, k, &EigenOptions::default()) {
        Err(SpectralError::InvalidSize(msg)) => {
            assert!(
                msg.contains(&format!("k = {k}")) && msg.contains(&format!("n = {n}")),
                "{msg}"
            )
        }
        other => panic!("expected InvalidSize, got {:?}", other.map(|b| b.k())),
    }
    assert!(matches!(
        dense_eigen(&lap, 10),
        Err(SpectralError::InvalidSize(_))
    ));
}

#[test]
fn non_negative_or_non_finite_shift_is_refused_with_advice() {
    let lap = sphere_laplacian(2);
    for shift in [0.0, 0.5, f64::NAN] {
        let opts = EigenOptions {
            shift,
            ..Default::default()
        };
        match eigen_basis(&lap, 10, &opts) {
            Err(SpectralError::Numerical(msg)) => assert!(msg.contains("-0.01"), "{msg}"),
            other => panic!(
                "shift {shift}: expected Numerical, got {:?}",
                other.map(|b| b.k())
            ),
        }
    }
}

/// A stiffness that is not positive semi-definite makes `W - shift A`
/// indefinite: the Cholesky factorization fails and says why.
#[test]
fn indefinite_shifted_matrix_is_a_numerical_error() {
    let mut lap = sphere_laplacian(2);
    lap.stiffness = lap.stiffness.map(|x| -x);
    match eigen_basis(&lap, 10, &EigenOptions::default()) {
        Err(SpectralError::Numerical(msg)) => assert!(msg.contains("positive definite"), "{msg}"),
        other => panic!("expected Numerical, got {:?}", other.map(|b| b.k())),
    }
}

#[test]
fn non_finite_or_non_positive_input_is_a_numerical_error() {
    let opts = EigenOptions::default();
    let mut lap = sphere_laplacian(2);
    lap.mass[7] = 0.0;
    for result in [eigen_basis(&lap, 10, &opts), dense_eigen(&lap, 10)] {
        match result {
            Err(SpectralError::Numerical(msg)) => assert!(msg.contains("vertex 7"), "{msg}"),
            other => panic!("expected Numerical, got {:?}", other.map(|b| b.k())),
        }
    }
    let mut lap = sphere_laplacian(2);
    lap.stiffness.data_mut()[5] = f64::INFINITY;
    for result in [eigen_basis(&lap, 10, &opts), dense_eigen(&lap, 10)] {
        assert!(matches!(result, Err(SpectralError::Numerical(_))));
    }
}

#[test]
fn mismatched_stiffness_and_mass_is_a_shape_mismatch() {
    let mut lap = sphere_laplacian(2);
    lap.mass.pop();
    let opts = EigenOptions::default();
    for result in [eigen_basis(&lap, 10, &opts), dense_eigen(&lap, 10)] {
        match result {
            Err(SpectralError::ShapeMismatch(_)) => {}
            other => panic!("expected ShapeMismatch, got {:?}", other.map(|b| b.k())),
        }
    }
}

#[test]
fn bad_options_are_refused() {
    let lap = sphere_laplacian(2);
    let bad = [
        EigenOptions {
            block_size: 0,
            ..Default::default()
        },
        EigenOptions {
            tolerance: 0.0,
            ..Default::default()
        },
        EigenOptions {
            tolerance: f64::NAN,
            ..Default::default()
        },
    ];
    for opts in bad {
        assert!(eigen_basis(&lap, 10, &opts).is_err(), "{opts:?}");
    }
}

/// A solver allowed no restarts on a problem that needs them reports
/// non-convergence instead of returning unconverged pairs.
#[test]
fn non_convergence_is_reported() {
    let lap = sphere_laplacian(4);
    let opts = EigenOptions {
        max_restarts: 0,
        tolerance: 1e-14,
        ..Default::default()
    };
    match eigen_basis(&lap, 150, &opts) {
        Err(SpectralError::Numerical(msg)) => assert!(msg.contains("max_restarts"), "{msg}"),
        other => panic!("expected Numerical, got {:?}", other.map(|b| b.k())),
    }
}
