//! The sparse SPD systems of the smoothness energies, on the workspace's one
//! factor type ([`fm_mesh::linalg::SpdFactor`]): assembled from triplets,
//! factored once (or refactored numerically when a diagonal changes, RHM),
//! solved for the 3 columns of a primal variable.

use crate::EnergyError;
use fm_mesh::linalg::{faer_view, to_ndarray, SpdFactor};
use ndarray::{Array2, ArrayView2};
use sprs::CsMat;

/// The energies' reading of a factorization failure: what the system is
/// and the usual cause.
fn factorization_error(e: fm_mesh::MeshError) -> EnergyError {
    EnergyError::Numerical(format!(
        "{e}; check that every vertex has positive area, the weights are > 0 and the mesh \
         was preprocessed (no isolated vertices)"
    ))
}

/// Assemble the n x n matrix from `(row, col, value)` triplets (duplicates
/// summed; both triangles must be given) and factor it. The diagonal is
/// always part of the pattern, so it can be changed by [`refactor_with_diagonal`].
/// `what` names the system in errors.
pub(crate) fn factor(
    what: &'static str,
    n: usize,
    triplets: impl IntoIterator<Item = (usize, usize, f64)>,
) -> Result<SpdFactor, EnergyError> {
    SpdFactor::from_triplets(what, n, triplets).map_err(factorization_error)
}

/// Refactor `system` numerically as the matrix `base + diag(extra)`
/// (`base`: values in the pattern's order, `extra`: n entries).
pub(crate) fn refactor_with_diagonal(
    system: &mut SpdFactor,
    base: &[f64],
    extra: &[f64],
) -> Result<(), EnergyError> {
    system
        .refactor_with(|pattern, values| {
            values.copy_from_slice(base);
            for (&pos, &d) in pattern.diagonal_positions().iter().zip(extra) {
                values[pos] += d;
            }
        })
        .map_err(factorization_error)
}

/// Solve `M x = rhs` for the factored `system`; `rhs` n x c, returns n x c.
pub(crate) fn solve(system: &SpdFactor, rhs: ArrayView2<f64>) -> Result<Array2<f64>, EnergyError> {
    let mut x = faer_view(&rhs).to_owned();
    system.solve_in_place(x.as_mut());
    let out = to_ndarray(x.as_ref());
    if let Some(v) = out.iter().find(|v| !v.is_finite()) {
        return Err(EnergyError::Numerical(format!(
            "{}: the solution has a non-finite entry ({v}); the right-hand side or weights are not finite",
            system.name()
        )));
    }
    Ok(out)
}

/// The triplets of a sprs CSC matrix `w` (all stored entries).
pub(crate) fn csc_triplets(w: &CsMat<f64>) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
    w.outer_iterator().enumerate().flat_map(|(col, column)| {
        column
            .iter()
            .map(move |(row, &v)| (row, col, v))
            .collect::<Vec<_>>()
    })
}

/// The undirected edges of the stiffness matrix `w` (n x n, CSC, symmetric)
/// with their weights `w_ij = -W_ij` (the cotan weights `(cot a + cot b)/2`),
/// each edge once with `i < j`. Read from W's pattern rather than the faces,
/// so an intrinsic Laplacian's edges (which may join vertices not adjacent
/// in the mesh) are the ones used, as in the reference (`get_cotan_mat`).
pub(crate) fn stiffness_edges(w: &CsMat<f64>) -> Vec<(usize, usize, f64)> {
    let mut edges = Vec::new();
    for (col, column) in w.outer_iterator().enumerate() {
        for (row, &v) in column.iter() {
            if row < col && v != 0.0 {
                edges.push((row, col, -v));
            }
        }
    }
    edges
}
