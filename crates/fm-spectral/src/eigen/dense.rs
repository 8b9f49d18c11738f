//! The dense reference eigensolver: exact up to rounding, O(n^2) memory and
//! O(n^3) time by design. It exists for tests (a reference the sparse solver
//! is checked against) and as the fallback of [`super::eigen_basis`] when K
//! is close to n on a small mesh, where Lanczos has no room to work.

use super::{check_input, normalize_signs};
use crate::basis::Basis;
use crate::SpectralError;
use faer::{Mat, Side};
use fm_mesh::Laplacian;
use ndarray::Array2;

/// Above this many vertices [`dense_eigen`] refuses (an n x n f64 matrix of
/// 4000 vertices is 128 MB and takes tens of seconds to decompose).
pub const DENSE_MAX_VERTICES: usize = 4000;

/// The `k` smallest eigenpairs of `W phi = lambda A phi` by a dense
/// self-adjoint eigendecomposition of `A^{-1/2} W A^{-1/2}`.
///
/// `laplacian`: stiffness W (n x n) and lumped mass A (n, all > 0).
/// Returns a [`Basis`] with `k` ascending eigenvalues and n x k A-orthonormal
/// eigenvectors, signed by the convention of [`super::eigen_basis`].
///
/// Dense by design: memory n^2, time n^3. Meant for tests and n <= ~3000;
/// refuses n > [`DENSE_MAX_VERTICES`] with [`SpectralError::InvalidSize`].
/// Use [`super::eigen_basis`] for real meshes.
pub fn dense_eigen(laplacian: &Laplacian, k: usize) -> Result<Basis, SpectralError> {
    let n = check_input(laplacian, k)?;
    if n > DENSE_MAX_VERTICES {
        return Err(SpectralError::InvalidSize(format!(
            "dense_eigen: the mesh has n = {n} vertices, above the dense limit of {DENSE_MAX_VERTICES} \
             (an n x n matrix); use eigen_basis"
        )));
    }
    let inv_sqrt_mass: Vec<f64> = laplacian.mass.iter().map(|a| 1.0 / a.sqrt()).collect();
    // Symmetric scaling keeps the problem self-adjoint in the Euclidean inner
    // product, so the standard dense solver applies.
    let mut scaled = Mat::<f64>::zeros(n, n);
    let w = &laplacian.stiffness;
    for (col, column) in w.outer_iterator().enumerate() {
        for (row, &value) in column.iter() {
            scaled[(row, col)] += value * inv_sqrt_mass[row] * inv_sqrt_mass[col];
        }
    }
    // Symmetrize to remove the rounding asymmetry of the input; the solver
    // reads one triangle only.
    for j in 0..n {
        for i in j + 1..n {
            let m = 0.5 * (scaled[(i, j)] + scaled[(j, i)]);
            scaled[(i, j)] = m;
            scaled[(j, i)] = m;
        }
    }
    let evd = scaled.self_adjoint_eigen(Side::Lower).map_err(|e| {
        SpectralError::Numerical(format!(
            "dense_eigen: the dense eigendecomposition did not converge ({e:?})"
        ))
    })?;
    let s = evd.S().column_vector();
    let u = evd.U();
    let eigenvalues: Vec<f64> = (0..k).map(|j| s[j]).collect();
    let mut vectors = Array2::from_shape_fn((n, k), |(i, j)| u[(i, j)] * inv_sqrt_mass[i]);
    normalize_signs(&mut vectors);
    Basis::new(eigenvalues, vectors)
}
