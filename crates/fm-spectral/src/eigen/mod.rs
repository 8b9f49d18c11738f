//! The K smallest eigenpairs of the generalized problem `W phi = lambda A phi`
//! (W: stiffness, A: lumped mass) of a Laplacian.
//!
//! - [`eigen_basis`]: shift-invert thick-restart block Lanczos on a sparse
//!   Cholesky factorization of `W - shift A` (the solver for real meshes);
//! - [`eigen_basis_mass_matrix`]: the same solver for a sparse,
//!   non-diagonal mass matrix M (the consistent mass of a reduced problem,
//!   `crate::reduced`), returning M-orthonormal vectors;
//! - [`dense_eigen`]: the dense reference for small meshes and tests.
//!
//! Both return a [`Basis`] with ascending eigenvalues and A-orthonormal
//! vectors, with the same sign convention: **each eigenvector's entry of
//! largest magnitude is positive** (the lowest vertex id wins a tie). Within a
//! repeated eigenvalue the basis of the eigenspace is whatever the solver
//! produced (deterministic for a given input, but not canonical).
//!
//! Reproducibility: the Lanczos start block comes from a fixed-seed
//! generator, so the same input gives the same basis bit for bit under the
//! same faer parallelism setting. Different thread counts change the
//! summation order inside faer's kernels: the results then agree to
//! rounding (about 1e-11 on FAUST), and a basis inside a numerically
//! degenerate eigenspace may rotate.
//!
//! Guarantees checked on every call of [`eigen_basis`]: every returned pair
//! meets the residual tolerance (up to the accuracy rounding allows on an
//! ill-conditioned Laplacian, see `robust.rs`), and the vectors are orthonormal to 1e-8
//! (a duplicated eigenvector would fail this); `guard_pairs` extra pairs are
//! converged so that none below the K-th is missing.

mod dense;
mod generalized;
mod lanczos;
mod random;
mod robust;
mod shift_invert;

pub use dense::{dense_eigen, DENSE_MAX_VERTICES};
pub use generalized::eigen_basis_mass_matrix;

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
    /// Relative residual at which an eigenpair is accepted:
    /// `||W phi - lambda A phi||_{A^{-1}} <= tolerance * (lambda - shift)`
    /// for `||phi||_A = 1` (the Euclidean residual of the symmetrized
    /// problem `A^{-1/2} W A^{-1/2}`).
    pub tolerance: f64,
    /// Maximum number of thick restarts before giving up.
    pub max_restarts: usize,
    /// Extra eigenpairs converged beyond the K returned. A cluster straddling
    /// the K-th eigenvalue converges slowly at its lower end; converging a
    /// few more pairs makes the K returned ones complete (no gap at the top).
    pub guard_pairs: usize,
    /// Seed of the pseudo-random Lanczos start block (fixed, so that the
    /// basis is reproducible bit for bit).
    pub seed: u64,
}

impl Default for EigenOptions {
    fn default() -> Self {
        EigenOptions {
            shift: -0.01,
            block_size: 6,
            tolerance: 1e-10,
            max_restarts: 100,
            guard_pairs: 8,
            seed: 0x5EED_F00D_CAFE_0001,
        }
    }
}

/// The `k` smallest eigenpairs of `W phi = lambda A phi` for `laplacian`
/// (stiffness W n x n, lumped mass A: n entries > 0).
///
/// Returns a [`Basis`]: `k` eigenvalues ascending, vectors n x k with
/// `Phi^T A Phi = I`; signs as in the module documentation.
///
/// Method: `W - shift A` is factorized once (sparse Cholesky); a
/// thick-restart block Lanczos with full reorthogonalization finds the
/// `k + guard_pairs` largest eigenvalues `theta = 1 / (lambda - shift)` of the
/// symmetrized shift-inverted operator (see `shift_invert.rs`,
/// `lanczos.rs`). On an ill-conditioned Laplacian (slivers, mollified
/// near-zero edges) the residual test stops at the accuracy rounding
/// allows, and a run that still does not converge is retried once with a
/// basis twice as large (see `robust.rs`). Memory: O(n k) dense plus the
/// Cholesky factor.
///
/// When `k` is too close to `n` for a Krylov method (its basis of about
/// `1.5 (k + guard_pairs)` vectors must stay below n / 2), meshes of at most
/// [`DENSE_FALLBACK_MAX_VERTICES`] vertices fall back to [`dense_eigen`];
/// larger ones get [`SpectralError::InvalidSize`] naming the largest
/// feasible k.
///
/// Cost (one core, K = 200): about 0.5 s on a 5000-vertex mesh and 0.65 s
/// on a 6890-vertex one (see `benches/eigenbasis.rs`), most of it in the
/// reorthogonalization.
///
/// Errors: [`SpectralError::InvalidSize`] for `k == 0`, `k > n` or the case
/// above; [`SpectralError::ShapeMismatch`] when W and the mass disagree;
/// [`SpectralError::Numerical`] for non-finite input, non-positive mass, a
/// failed factorization (shift not below the spectrum) or non-convergence.
pub fn eigen_basis(
    laplacian: &Laplacian,
    k: usize,
    opts: &EigenOptions,
) -> Result<Basis, SpectralError> {
    let n = check_input(laplacian, k)?;
    check_options(opts)?;
    let b = opts.block_size;
    let nev = k + opts.guard_pairs;
    let max_dim = lanczos_basis_size(nev, b);
    // The Krylov basis (n x max_dim) must stay well below n x n, and Lanczos
    // needs room to grow beyond the wanted pairs.
    if max_dim + b > n / 2 {
        if n <= DENSE_FALLBACK_MAX_VERTICES {
            return dense_eigen(laplacian, k);
        }
        let largest_k = (0..k)
            .rev()
            .find(|&kk| lanczos_basis_size(kk + opts.guard_pairs, b) + b <= n / 2)
            .unwrap_or(0);
        return Err(SpectralError::InvalidSize(format!(
            "asked for k = {k} eigenpairs of a mesh with n = {n} vertices: too close to n for the \
             Lanczos solver, whose basis would need {max_dim} of the n vectors; use k <= \
             {largest_k} (meshes of at most {DENSE_FALLBACK_MAX_VERTICES} vertices fall back to \
             the dense solver instead)"
        )));
    }
    let operator = shift_invert::ShiftInvert::new(laplacian, opts.shift)?;
    let params = lanczos::LanczosParams {
        nev,
        block_size: b,
        max_dim,
        tolerance: opts.tolerance,
        inverse_residual_floor: 0.0,
        max_restarts: opts.max_restarts,
        seed: opts.seed,
    };
    let pairs = robust::eigenpairs_with_fallback(n, laplacian, &operator, opts.shift, params)?;
    let inv_sqrt_mass: Vec<f64> = laplacian.mass.iter().map(|a| 1.0 / a.sqrt()).collect();
    let eigenvalues: Vec<f64> = pairs.values[..k]
        .iter()
        .map(|&theta| opts.shift + 1.0 / theta)
        .collect();
    let mut vectors =
        Array2::from_shape_fn((n, k), |(i, j)| pairs.vectors[(i, j)] * inv_sqrt_mass[i]);
    normalize_signs(&mut vectors);
    Basis::new(eigenvalues, vectors)
}

/// The Lanczos basis size for `nev` wanted pairs: 1.5 nev (measured on
/// FAUST with K = 200: 2 nev converges in fewer restarts but costs more,
/// as reorthogonalization grows with the square of the basis), at least 4
/// blocks beyond `nev`, in whole blocks.
pub(crate) fn lanczos_basis_size(nev: usize, b: usize) -> usize {
    (nev + nev.div_ceil(2)).max(nev + 4 * b).div_ceil(b) * b
}

/// Meshes up to this size fall back to [`dense_eigen`] when `k` is too close
/// to `n` for Lanczos.
pub const DENSE_FALLBACK_MAX_VERTICES: usize = 3000;

pub(crate) fn check_options(opts: &EigenOptions) -> Result<(), SpectralError> {
    if !(opts.shift.is_finite() && opts.shift < 0.0) {
        return Err(SpectralError::Numerical(format!(
            "EigenOptions::shift is {}; it must be a finite negative number (the smallest \
             eigenvalue of a Laplacian is 0, and W - shift A must be positive definite): use -0.01",
            opts.shift
        )));
    }
    if opts.block_size == 0 || opts.block_size > 64 {
        return Err(SpectralError::InvalidSize(format!(
            "EigenOptions::block_size is {}; use 4 to 8",
            opts.block_size
        )));
    }
    if !(opts.tolerance.is_finite() && opts.tolerance > 0.0 && opts.tolerance < 1.0) {
        return Err(SpectralError::Numerical(format!(
            "EigenOptions::tolerance is {}; it must lie in (0, 1), e.g. 1e-10",
            opts.tolerance
        )));
    }
    Ok(())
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
