//! Sparse LL^T factorizations that share one sparsity pattern, solving
//! row-major blocks of right-hand sides.
//!
//! The heat method solves two systems per source. Its right-hand sides are
//! built and read per face, over all the block's columns at once, so the
//! unknowns are stored row-major (`x[v * k + j]`: vertex `v`, column `j`)
//! and numbered in the fill-reducing order, with no permutation copies. For
//! a simplicial factor (the usual case on meshes up to ~10^4-10^5 vertices)
//! the triangular solves are done here: each factor entry then updates `k`
//! contiguous values instead of `k` scattered columns. Supernodal factors
//! use faer's solve on a row-major view.

use crate::MeshError;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

/// The lower triangle of a symmetric `n x n` pattern in CSC form, diagonal
/// present (first) in every column.
pub(super) struct LowerPattern {
    pub col_ptr: Vec<usize>,
    pub row_idx: Vec<usize>,
}

/// A symbolic factorization in fill-reducing order, for numeric factors of
/// any values on the pattern it was built from.
#[derive(Debug)]
pub(super) struct SharedPattern {
    /// Position of each original vertex in the factorization order.
    new_of_old: Vec<usize>,
    /// The reordered pattern, upper triangle.
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// For each reordered entry, the index of its value in the original pattern.
    entry_of_old: Vec<usize>,
    symbolic: SymbolicCholesky<usize>,
}

impl SharedPattern {
    /// Order `pattern` (approximate minimum degree) and analyze it.
    pub fn new(pattern: &LowerPattern) -> Result<Self, MeshError> {
        let n = pattern.col_ptr.len() - 1;
        let failed = |e: faer::sparse::FaerError| MeshError::Factorization {
            matrix: "the heat-method pattern",
            reason: format!("{e:?}"),
        };
        let original =
            SymbolicSparseColMatRef::new_checked(n, n, &pattern.col_ptr, None, &pattern.row_idx);
        let ordered = factorize_symbolic_cholesky(
            original,
            Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(failed)?;
        let new_of_old: Vec<usize> = match ordered.perm() {
            Some(perm) => perm.arrays().1.to_vec(),
            None => (0..n).collect(),
        };

        // Reorder, storing the upper triangle: faer's symbolic analysis
        // without an ordering reads only the upper one. Entry (row, col)
        // moves to (min, max) of the new indices.
        let mut entries: Vec<(usize, usize, usize)> = Vec::with_capacity(pattern.row_idx.len());
        for col in 0..n {
            for p in pattern.col_ptr[col]..pattern.col_ptr[col + 1] {
                let (a, b) = (new_of_old[pattern.row_idx[p]], new_of_old[col]);
                entries.push((a.max(b), a.min(b), p));
            }
        }
        entries.sort_unstable();
        let mut col_ptr = vec![0usize; n + 1];
        for &(col, _, _) in &entries {
            col_ptr[col + 1] += 1;
        }
        for c in 0..n {
            col_ptr[c + 1] += col_ptr[c];
        }
        let row_idx = entries.iter().map(|e| e.1).collect();
        let entry_of_old = entries.iter().map(|e| e.2).collect();
        let mut this = SharedPattern {
            new_of_old,
            col_ptr,
            row_idx,
            entry_of_old,
            symbolic: ordered,
        };
        let reordered =
            SymbolicSparseColMatRef::new_checked(n, n, &this.col_ptr, None, &this.row_idx);
        this.symbolic = factorize_symbolic_cholesky(
            reordered,
            Side::Upper,
            SymmetricOrdering::Identity,
            Default::default(),
        )
        .map_err(failed)?;
        Ok(this)
    }

    /// Position of each original vertex in the order of the unknowns.
    pub fn new_of_old(&self) -> &[usize] {
        &self.new_of_old
    }

    /// The numeric factor of the matrix with `values` (in the order of the
    /// original pattern's entries); `matrix` names it in errors.
    pub fn factor(&self, values: &[f64], matrix: &'static str) -> Result<Vec<f64>, MeshError> {
        let n = self.new_of_old.len();
        let reordered: Vec<f64> = self.entry_of_old.iter().map(|&p| values[p]).collect();
        let pattern =
            SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx);
        let mut factor = vec![0.0; self.symbolic.len_val()];
        let par = faer::get_global_parallelism();
        let mut buffer = MemBuffer::try_new(
            self.symbolic
                .factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        )
        .map_err(|e| MeshError::Factorization {
            matrix,
            reason: format!("out of memory ({e:?})"),
        })?;
        self.symbolic
            .factorize_numeric_llt::<f64>(
                &mut factor,
                SparseColMatRef::new(pattern, &reordered),
                Side::Upper,
                LltRegularization::default(),
                par,
                MemStack::new(&mut buffer),
                Default::default(),
            )
            .map_err(|e| MeshError::Factorization {
                matrix,
                reason: format!(
                    "{e:?}: the matrix is not numerically positive definite \
                     (near-degenerate triangles? use the robust option)"
                ),
            })?;
        Ok(factor)
    }

    /// Overwrite the row-major `n x k` block `x` (unknowns in factorization
    /// order) with the solution of `M x = x`, `M` the matrix `factor` came from.
    pub fn solve_in_place(&self, factor: &[f64], x: &mut [f64], k: usize) {
        let n = self.new_of_old.len();
        debug_assert_eq!(x.len(), n * k);
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(simplicial) => {
                let l = simplicial.factor();
                solve_simplicial(l.col_ptr(), l.row_idx(), factor, x, k);
            }
            SymbolicCholeskyRaw::Supernodal(_) => {
                // The parallelism is across blocks, so sequential inside.
                let mut buffer =
                    MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(k, Par::Seq));
                LltRef::new(&self.symbolic, factor).solve_in_place_with_conj(
                    Conj::No,
                    MatMut::from_row_major_slice_mut(x, n, k),
                    Par::Seq,
                    MemStack::new(&mut buffer),
                );
            }
        }
    }
}

/// `L L^T x = b` for a simplicial lower factor `L` (CSC, diagonal first in
/// each column), `x` row-major `n x k` holding `b` on entry.
fn solve_simplicial(col_ptr: &[usize], row_idx: &[usize], values: &[f64], x: &mut [f64], k: usize) {
    let n = col_ptr.len() - 1;
    // Forward: L y = b, column by column.
    for j in 0..n {
        let (start, end) = (col_ptr[j], col_ptr[j + 1]);
        let (done, below) = x.split_at_mut((j + 1) * k);
        let xj = &mut done[j * k..];
        let inverse_diagonal = 1.0 / values[start];
        for v in xj.iter_mut() {
            *v *= inverse_diagonal;
        }
        for p in start + 1..end {
            let offset = (row_idx[p] - j - 1) * k;
            let lij = values[p];
            for (xi, &y) in below[offset..offset + k].iter_mut().zip(xj.iter()) {
                *xi -= lij * y;
            }
        }
    }
    // Backward: L^T x = y.
    for j in (0..n).rev() {
        let (start, end) = (col_ptr[j], col_ptr[j + 1]);
        let (done, below) = x.split_at_mut((j + 1) * k);
        let xj = &mut done[j * k..];
        for p in start + 1..end {
            let offset = (row_idx[p] - j - 1) * k;
            let lij = values[p];
            for (v, &xi) in xj.iter_mut().zip(&below[offset..offset + k]) {
                *v -= lij * xi;
            }
        }
        let inverse_diagonal = 1.0 / values[start];
        for v in xj.iter_mut() {
            *v *= inverse_diagonal;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 1D Laplacian plus identity on a path of `n` vertices, scrambled
    /// by a vertex relabelling so the ordering matters.
    fn path_matrix(n: usize) -> (LowerPattern, Vec<f64>, Vec<[usize; 2]>) {
        let label = |i: usize| (i * 7) % n;
        let edges: Vec<[usize; 2]> = (0..n - 1).map(|i| [label(i), label(i + 1)]).collect();
        let mut columns: Vec<Vec<(usize, f64)>> = (0..n).map(|c| vec![(c, 1.0)]).collect();
        for &[a, b] in &edges {
            columns[a].first_mut().unwrap().1 += 1.0;
            columns[b].first_mut().unwrap().1 += 1.0;
            let (lo, hi) = (a.min(b), a.max(b));
            columns[lo].push((hi, -1.0));
        }
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        let mut values = Vec::new();
        for mut column in columns {
            column[1..].sort_by_key(|e| e.0);
            for (r, v) in column {
                row_idx.push(r);
                values.push(v);
            }
            col_ptr.push(row_idx.len());
        }
        (LowerPattern { col_ptr, row_idx }, values, edges)
    }

    #[test]
    fn block_solve_inverts_the_matrix_in_original_numbering() {
        let n = 50;
        let (pattern, values, edges) = path_matrix(n);
        let shared = SharedPattern::new(&pattern).unwrap();
        let factor = shared.factor(&values, "test").unwrap();
        let k = 3;
        // Known solutions z (original numbering) -> b = M z.
        let z = |v: usize, j: usize| ((v * (j + 2)) as f64).sin();
        let mut b = vec![0.0; n * k];
        for v in 0..n {
            for j in 0..k {
                b[v * k + j] += z(v, j);
            }
        }
        for &[a, c] in &edges {
            for j in 0..k {
                b[a * k + j] += z(a, j) - z(c, j);
                b[c * k + j] += z(c, j) - z(a, j);
            }
        }
        let map = shared.new_of_old();
        let mut x = vec![0.0; n * k];
        for v in 0..n {
            for j in 0..k {
                x[map[v] * k + j] = b[v * k + j];
            }
        }
        shared.solve_in_place(&factor, &mut x, k);
        for v in 0..n {
            for j in 0..k {
                assert!((x[map[v] * k + j] - z(v, j)).abs() < 1e-12);
            }
        }
    }
}
