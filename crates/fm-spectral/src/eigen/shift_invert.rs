//! The shift-inverted operator of the generalized problem, in the
//! coordinates where it is symmetric.
//!
//! With `y = A^{1/2} phi`, `W phi = lambda A phi` becomes
//! `S y = theta y` for `S = A^{1/2} (W - shift A)^{-1} A^{1/2}` and
//! `theta = 1 / (lambda - shift)`: the smallest `lambda` are the largest
//! `theta`, well separated, and `S` is symmetric positive definite in the
//! Euclidean inner product, so a plain symmetric Lanczos applies and
//! orthonormal `y` give A-orthonormal `phi`.

use crate::SpectralError;
use faer::{MatMut, MatRef};
use fm_mesh::linalg::SpdFactor;
use fm_mesh::Laplacian;

/// `S = A^{1/2} (W - shift A)^{-1} A^{1/2}` with `W - shift A` factorized
/// once by a sparse Cholesky decomposition.
pub(crate) struct ShiftInvert {
    factor: SpdFactor,
    sqrt_mass: Vec<f64>,
    /// `A^{-1/2} W A^{-1/2}` in CSC form (symmetric), for [`Self::apply_inverse`].
    scaled_stiffness: sprs::CsMat<f64>,
    shift: f64,
}

impl ShiftInvert {
    /// Factorize `W - shift A`. The input is assumed validated (square,
    /// finite, positive mass).
    pub(crate) fn new(laplacian: &Laplacian, shift: f64) -> Result<Self, SpectralError> {
        let n = laplacian.mass.len();
        let factor = SpdFactor::from_triplets(
            "the shifted stiffness W - shift A",
            n,
            lower_triangle_shifted(laplacian, shift),
        )
        .map_err(|e| {
            SpectralError::Numerical(format!(
                "{e}; the shift ({shift}) must lie below the smallest eigenvalue: use a small \
                 negative shift such as the default -0.01, and check that W is a Laplacian \
                 (symmetric positive semi-definite)"
            ))
        })?;
        let sqrt_mass: Vec<f64> = laplacian.mass.iter().map(|a| a.sqrt()).collect();
        let mut scaled_stiffness = laplacian.stiffness.clone();
        for (col, mut column) in scaled_stiffness.outer_iterator_mut().enumerate() {
            for (row, value) in column.iter_mut() {
                *value /= sqrt_mass[row] * sqrt_mass[col];
            }
        }
        Ok(ShiftInvert {
            factor,
            sqrt_mass,
            scaled_stiffness,
            shift,
        })
    }

    /// `out = S^{-1} input = (A^{-1/2} W A^{-1/2} - shift I) input`, by sparse
    /// products (no solve): the residual of a Ritz pair of `S` mapped back to
    /// the original problem.
    pub(crate) fn apply_inverse(&self, input: MatRef<'_, f64>, mut out: MatMut<'_, f64>) {
        for j in 0..input.ncols() {
            for i in 0..input.nrows() {
                out[(i, j)] = -self.shift * input[(i, j)];
            }
            // W is symmetric, so its CSC columns are its rows.
            for (row, column) in self.scaled_stiffness.outer_iterator().enumerate() {
                let mut acc = 0.0;
                for (col, &w) in column.iter() {
                    acc += w * input[(col, j)];
                }
                out[(row, j)] += acc;
            }
        }
    }

    /// `out = S input` for a block of columns (one multi-right-hand-side solve).
    pub(crate) fn apply(&self, input: MatRef<'_, f64>, mut out: MatMut<'_, f64>) {
        let sqrt_mass = &self.sqrt_mass;
        for j in 0..input.ncols() {
            for (i, &s) in sqrt_mass.iter().enumerate() {
                out[(i, j)] = input[(i, j)] * s;
            }
        }
        self.factor.solve_in_place(out.as_mut());
        for j in 0..out.ncols() {
            for (i, &s) in sqrt_mass.iter().enumerate() {
                out[(i, j)] *= s;
            }
        }
    }
}

/// The triplets of the lower triangle (diagonal included) of `W - shift A`:
/// in each column the shift's term first, then W's entries in storage order
/// (the sums of repeated entries are formed in that order).
fn lower_triangle_shifted(
    laplacian: &Laplacian,
    shift: f64,
) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
    let w = &laplacian.stiffness;
    w.outer_iterator()
        .enumerate()
        .flat_map(move |(col, column)| {
            let lower = column
                .iter()
                .filter(move |&(row, _)| row >= col)
                .map(move |(row, &value)| (row, col, value));
            std::iter::once((col, col, -shift * laplacian.mass[col]))
                .chain(lower)
                .collect::<Vec<_>>()
        })
}
