//! The K smallest eigenpairs of the generalized problem `W phi = lambda A phi`
//! (W: stiffness, A: lumped mass) of a Laplacian.
//!
//! - [`eigen_basis`]: shift-invert thick-restart block Lanczos on a sparse
//!   Cholesky factorization of `W - shift A` (the solver for real meshes);
//! - [`dense_eigen`]: the dense reference for small meshes and tests.
//!
//! Both return a [`Basis`] with ascending eigenvalues and A-orthonormal
//! vectors, with the same sign convention: **each eigenvector's entry of
//! largest magnitude is positive** (the lowest vertex id wins a tie). Within a
//! repeated eigenvalue the basis of the eigenspace is whatever the solver
//! produced (deterministic for a given input, but not canonical).

mod dense;

pub use dense::{dense_eigen, DENSE_MAX_VERTICES};

use crate::basis::Basis;
use crate::SpectralError;
use fm_mesh::Laplacian;
use ndarray::Array2;

/// Parameters of [`eigen_basis`].
#[derive(Debug, Clone, PartialEq)]
pub struct EigenOptions {
    /// The shift sigma of shift-invert: the factorized matrix is
    /// `W - shift * A`, which must be positive definite, so `shift` must be
    /// below the smallest eigenvalue (0): -0.01 as the reference's eigsh.
    pub shift: f64,
    /// Number of vectors per Lanczos block (4-8 resolves multiplicities
    /// up to the block size in one step and amortizes the solves).
    pub block_size: usize,
    /// Relative residual at which a Ritz pair is accepted:
    /// `||W phi - lambda A phi|| <= tolerance * (|lambda| + |shift|) * ||A phi||`
    /// (norms in the A^{-1} inner product).
    pub tolerance: f64,
    /// Maximum number of thick restarts before giving up.
    pub max_restarts: usize,
}

impl Default for EigenOptions {
    fn default() -> Self {
        EigenOptions {
            shift: -0.01,
            block_size: 6,
            tolerance: 1e-10,
            max_restarts: 100,
        }
    }
}

/// The `k` smallest eigenpairs of `W phi = lambda A phi` for `laplacian`
/// (W n x n, mass n entries > 0).
///
/// Returns a [`Basis`]: `k` eigenvalues ascending, vectors n x k with
/// `Phi^T A Phi = I`; signs as in the module documentation.
pub fn eigen_basis(
    laplacian: &Laplacian,
    k: usize,
    opts: &EigenOptions,
) -> Result<Basis, SpectralError> {
    let _ = opts;
    let n = check_input(laplacian, k)?;
    if n <= 3000 {
        return dense_eigen(laplacian, k);
    }
    Err(SpectralError::InvalidSize(format!(
        "eigen_basis: the sparse solver is not available yet (n = {n}, k = {k})"
    )))
}

/// Validate the Laplacian and `k`; returns n.
pub(crate) fn check_input(laplacian: &Laplacian, k: usize) -> Result<usize, SpectralError> {
    let w = &laplacian.stiffness;
    let n = laplacian.mass.len();
    if w.rows() != n || w.cols() != n {
        return Err(SpectralError::ShapeMismatch(format!(
            "the stiffness matrix is {} x {} but the mass has {n} entries (W must be n x n)",
            w.rows(),
            w.cols()
        )));
    }
    if !w.is_csc() {
        return Err(SpectralError::ShapeMismatch(
            "the stiffness matrix must be in CSC storage (use fm_mesh::linalg::csc)".into(),
        ));
    }
    if k == 0 {
        return Err(SpectralError::InvalidSize(
            "asked for k = 0 eigenpairs; k must be at least 1".into(),
        ));
    }
    if k > n {
        return Err(SpectralError::InvalidSize(format!(
            "asked for k = {k} eigenpairs of a mesh with only n = {n} vertices (k must be <= n)"
        )));
    }
    for (i, &a) in laplacian.mass.iter().enumerate() {
        if !(a.is_finite() && a > 0.0) {
            return Err(SpectralError::Numerical(format!(
                "vertex {i} has mass {a}; every vertex mass must be finite and > 0 \
                 (remove unreferenced vertices and zero-area faces first)"
            )));
        }
    }
    for (col, column) in w.outer_iterator().enumerate() {
        for (row, &value) in column.iter() {
            if !value.is_finite() {
                return Err(SpectralError::Numerical(format!(
                    "the stiffness matrix entry ({row}, {col}) is {value}; check the mesh for \
                     degenerate (zero-area or needle) triangles"
                )));
            }
        }
    }
    Ok(n)
}

/// The sign convention: flip each column so that its entry of largest
/// magnitude is positive (first such entry on a tie).
pub(crate) fn normalize_signs(vectors: &mut Array2<f64>) {
    for mut column in vectors.columns_mut() {
        let mut best = 0.0f64;
        let mut sign = 1.0;
        for &x in column.iter() {
            if x.abs() > best {
                best = x.abs();
                sign = x.signum();
            }
        }
        if sign < 0.0 {
            column.mapv_inplace(|x| -x);
        }
    }
}
