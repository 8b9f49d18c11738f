//! What keeps [`super::eigen_basis`] converging on the Laplacians of damaged
//! meshes: an attainable-accuracy floor in the convergence test, and a
//! second, larger Lanczos run when the first one gives up.
//!
//! Root cause (measured on a FAUST_r shape with 60 faces collapsed to
//! points, intrinsic Laplacian mollified by 1e-5 of the mean edge length):
//! the mollified near-zero edges give stiffness entries up to 2.7e5 next to
//! vertex masses down to 5e-6, so `B = ||A^{-1/2} W A^{-1/2}||` (Gershgorin
//! bound) is 7.8e9, against 1.4e6 on the clean shape. Lanczos accepts a pair
//! only when the residual of the original problem,
//! `||A^{-1/2} W A^{-1/2} y - lambda y||`, is below `tolerance * (lambda -
//! shift)`: 1e-12 for the first eigenvalues. That residual is computed by a
//! sparse product whose rounding error alone is up to `eps * B` (the
//! standard bound for a matrix-vector product), 1.7e-6 here: the test could
//! not pass however good the vector, and the solver restarted until it gave
//! up ("206 of 208 eigenpairs after 100 restarts"; 90 of 208 on the CLI's
//! mesh). Neither the shift (`W + 0.01 A` factorizes fine) nor the
//! near-null space was at fault. Slivers do the same on a smaller scale
//! (needles and caps at 1/1000: B = 3e8), on both Laplacians.
//!
//! The floor: the second test accepts `max(tolerance, theta * floor)` with
//! `floor = eps * (B - shift)`, the residual a computed product can show. The
//! first test (`||S y - theta y|| <= tolerance * theta`, ARPACK's) is
//! unchanged, so the eigenvalues and the vectors keep their accuracy in the
//! shift-inverted operator. On a clean mesh the floor (3e-10 on FAUST_r) lies
//! below `tolerance * (lambda - shift)` for every eigenvalue above 3, i.e.
//! it changes the test for the constant eigenvector only.

use super::lanczos::{largest_eigenpairs, Eigenpairs, LanczosParams};
use super::shift_invert::ShiftInvert;
use crate::SpectralError;
use fm_mesh::Laplacian;

/// An upper bound of `||A^{-1/2} W A^{-1/2}||_2` (its largest absolute row
/// sum), the norm of the original operator.
pub(crate) fn scaled_stiffness_norm_bound(laplacian: &Laplacian) -> f64 {
    let inv_sqrt: Vec<f64> = laplacian.mass.iter().map(|a| 1.0 / a.sqrt()).collect();
    let mut row_sums = vec![0.0f64; inv_sqrt.len()];
    // W is symmetric: column sums are row sums.
    for (col, column) in laplacian.stiffness.outer_iterator().enumerate() {
        for (row, &w) in column.iter() {
            row_sums[col] += w.abs() * inv_sqrt[row] * inv_sqrt[col];
        }
    }
    row_sums.into_iter().fold(0.0, f64::max)
}

/// The eigenpairs of `operator` for `params`, retried once with a basis
/// twice as large and twice the restarts if the first run does not
/// converge (when the larger basis still fits below n / 2). Errors other
/// than non-convergence are returned at once.
pub(crate) fn eigenpairs_with_fallback(
    n: usize,
    laplacian: &Laplacian,
    operator: &ShiftInvert,
    shift: f64,
    mut params: LanczosParams,
) -> Result<Eigenpairs, SpectralError> {
    params.inverse_residual_floor = f64::EPSILON * (scaled_stiffness_norm_bound(laplacian) - shift);
    let run = |params: &LanczosParams| {
        largest_eigenpairs(
            n,
            |x, y| operator.apply(x, y),
            |x, y| operator.apply_inverse(x, y),
            params,
        )
    };
    let first = match run(&params) {
        Ok(pairs) => return Ok(pairs),
        Err(e) => e,
    };
    let b = params.block_size;
    let larger = (2 * params.max_dim).div_ceil(b) * b;
    if !is_non_convergence(&first) || larger + b > n / 2 {
        return Err(first);
    }
    let retry = LanczosParams {
        max_dim: larger,
        max_restarts: 2 * params.max_restarts,
        ..params
    };
    run(&retry).map_err(|second| {
        SpectralError::Numerical(format!(
            "{second} (a first run with a basis of {} vectors failed too: {first})",
            params.max_dim
        ))
    })
}

fn is_non_convergence(e: &SpectralError) -> bool {
    matches!(e, SpectralError::Numerical(m) if m.starts_with("block Lanczos did not converge"))
}
