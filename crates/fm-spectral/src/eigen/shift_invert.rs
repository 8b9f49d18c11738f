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
use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Conj, MatMut, MatRef, Side};
use fm_mesh::Laplacian;

/// `S = A^{1/2} (W - shift A)^{-1} A^{1/2}` with `W - shift A` factorized
/// once by a sparse Cholesky decomposition.
pub(crate) struct ShiftInvert {
    llt: Llt<usize, f64>,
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
        let shifted = lower_triangle_shifted(laplacian, shift)?;
        let not_definite = |detail: String| {
            SpectralError::Numerical(format!(
                "the shifted stiffness W - ({shift}) A is not positive definite ({detail}); \
                 the shift must lie below the smallest eigenvalue: use a small negative shift \
                 such as the default -0.01, and check that W is a Laplacian (symmetric positive \
                 semi-definite)"
            ))
        };
        let symbolic = SymbolicLlt::try_new(shifted.symbolic(), Side::Lower).map_err(|e| {
            SpectralError::Numerical(format!(
                "symbolic Cholesky factorization of the {n} x {n} shifted stiffness failed: {e:?}"
            ))
        })?;
        let llt = Llt::try_new_with_symbolic(symbolic, shifted.as_ref(), Side::Lower)
            .map_err(|e| not_definite(format!("{e:?}")))?;
        let sqrt_mass: Vec<f64> = laplacian.mass.iter().map(|a| a.sqrt()).collect();
        let mut scaled_stiffness = laplacian.stiffness.clone();
        for (col, mut column) in scaled_stiffness.outer_iterator_mut().enumerate() {
            for (row, value) in column.iter_mut() {
                *value /= sqrt_mass[row] * sqrt_mass[col];
            }
        }
        Ok(ShiftInvert {
            llt,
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
        self.llt.solve_in_place_with_conj(Conj::No, out.as_mut());
        for j in 0..out.ncols() {
            for (i, &s) in sqrt_mass.iter().enumerate() {
                out[(i, j)] *= s;
            }
        }
    }
}

/// The lower triangle (diagonal included) of `W - shift A` in faer CSC form.
fn lower_triangle_shifted(
    laplacian: &Laplacian,
    shift: f64,
) -> Result<SparseColMat<usize, f64>, SpectralError> {
    let w = &laplacian.stiffness;
    let n = laplacian.mass.len();
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::with_capacity(w.nnz() / 2 + n);
    let mut values = Vec::with_capacity(w.nnz() / 2 + n);
    col_ptr.push(0usize);
    for (col, column) in w.outer_iterator().enumerate() {
        // Every column gets an explicit diagonal (W may omit zero diagonals),
        // then its strictly lower entries in ascending row order; repeated
        // entries (unsorted or duplicated input) are summed.
        let mut diagonal = -shift * laplacian.mass[col];
        let mut lower: Vec<(usize, f64)> = Vec::new();
        for (row, &value) in column.iter() {
            if row == col {
                diagonal += value;
            } else if row > col {
                lower.push((row, value));
            }
        }
        lower.sort_by_key(|&(row, _)| row);
        row_idx.push(col);
        values.push(diagonal);
        for (row, value) in lower {
            if *row_idx.last().unwrap() == row {
                *values.last_mut().unwrap() += value;
            } else {
                row_idx.push(row);
                values.push(value);
            }
        }
        col_ptr.push(row_idx.len());
    }
    let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
    Ok(SparseColMat::new(symbolic, values))
}
