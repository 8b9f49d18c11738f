//! The workspace's one sparse symmetric positive-definite factorization:
//! faer's sparse Cholesky `L L^T`, with its symbolic/numeric split kept
//! visible.
//!
//! - [`CholeskyPattern`], the symbolic half: the sparsity pattern of a
//!   symmetric `n x n` matrix, its fill-reducing (approximate minimum
//!   degree) ordering and the structure of its factor, computed once.
//! - [`SpdFactor`], one numeric factor on a pattern. It owns the matrix
//!   values, the factor values and the factorization workspace, so a
//!   refactorization after a change of values (RHM changes a diagonal at
//!   every step) allocates nothing: fresh buffers of that size would cost
//!   page faults each time. Several factors can share one pattern (the heat
//!   method's heat and Poisson systems).
//!
//! Two solves, for the two layouts the callers keep their unknowns in:
//! [`SpdFactor::solve_in_place`] for column-major right-hand sides in the
//! matrix's own numbering (faer's permuted solve, any parallelism), and
//! [`SpdFactor::solve_rows_in_factor_order`] for row-major blocks whose rows
//! are already in the factor's order ([`CholeskyPattern::new_of_old`]): for a
//! simplicial factor each factor entry then updates `k` contiguous values
//! instead of `k` scattered columns, with no permutation copies.
//!
//! The arithmetic is faer's `SymbolicLlt::try_new` + `Llt::try_new_with_symbolic`
//! and `solve_in_place` (default AMD ordering and regularization, the global
//! parallelism read at construction), so replacing either by this type gives
//! bit-identical results.

use crate::MeshError;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::supernodal::SupernodalLltRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side};
use std::sync::Arc;

/// The symbolic analysis of a symmetric `n x n` sparsity pattern, shared by
/// every [`SpdFactor`] of a matrix with that pattern.
///
/// The pattern is stored as assembled (CSC, rows sorted in each column,
/// every diagonal entry present); the factorization reads its lower triangle
/// (`row >= col`) only, so a caller may store both triangles or the lower one.
#[derive(Debug)]
pub struct CholeskyPattern {
    pattern: SymbolicSparseColMat<usize>,
    /// Index of entry `(j, j)` among the values, for each column j.
    diagonal: Vec<usize>,
    /// Position of each row of the matrix in the factor's order.
    new_of_old: Vec<usize>,
    symbolic: SymbolicCholesky<usize>,
}

impl CholeskyPattern {
    /// Assemble an `n x n` symmetric matrix from `(row, col, value)`
    /// triplets (duplicates summed in the order given; the diagonal is
    /// always part of the pattern, zero where no triplet sets it) and analyze
    /// its pattern. Returns the pattern and the values in its entry order.
    ///
    /// Store the triangles you want AMD to see: the ordering is computed on
    /// the pattern of `M + M^T`, so both triangles or the lower one give the
    /// same factor, but only one of them reproduces a given earlier ordering
    /// exactly. `what` names the matrix in errors.
    ///
    /// Errors ([`MeshError::Factorization`]): an entry outside the matrix, or
    /// the analysis running out of memory or index range.
    pub fn from_triplets(
        what: &'static str,
        n: usize,
        triplets: impl IntoIterator<Item = (usize, usize, f64)>,
    ) -> Result<(Arc<Self>, Vec<f64>), MeshError> {
        let failed = |reason: String| MeshError::Factorization {
            matrix: what,
            reason,
        };
        let mut columns: Vec<Vec<(usize, f64)>> = (0..n).map(|j| vec![(j, 0.0)]).collect();
        for (row, col, value) in triplets {
            if row >= n || col >= n {
                return Err(failed(format!(
                    "entry ({row}, {col}) lies outside the {n} x {n} matrix"
                )));
            }
            columns[col].push((row, value));
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        let mut values = Vec::new();
        let mut diagonal = vec![0; n];
        col_ptr.push(0);
        for (j, mut column) in columns.into_iter().enumerate() {
            // Stable: duplicates are summed in the order they were given.
            column.sort_by_key(|&(row, _)| row);
            for (row, value) in column {
                if row_idx.len() > col_ptr[j] && row_idx.last() == Some(&row) {
                    *values.last_mut().expect("an entry was pushed") += value;
                } else {
                    if row == j {
                        diagonal[j] = row_idx.len();
                    }
                    row_idx.push(row);
                    values.push(value);
                }
            }
            col_ptr.push(row_idx.len());
        }
        let pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let symbolic = factorize_symbolic_cholesky(
            pattern.as_ref(),
            Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(|e| failed(format!("symbolic analysis failed ({e:?})")))?;
        let new_of_old = match symbolic.perm() {
            Some(perm) => perm.arrays().1.to_vec(),
            None => (0..n).collect(),
        };
        let this = CholeskyPattern {
            pattern,
            diagonal,
            new_of_old,
            symbolic,
        };
        Ok((Arc::new(this), values))
    }

    /// The matrix size n.
    pub fn n(&self) -> usize {
        self.new_of_old.len()
    }

    /// Number of stored entries (the length of a values array).
    pub fn nnz(&self) -> usize {
        self.pattern.row_idx().len()
    }

    /// The stored entries `(row, col)`, in the order of the values.
    pub fn entries(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let col_ptr = self.pattern.col_ptr();
        let row_idx = self.pattern.row_idx();
        (0..self.n()).flat_map(move |col| {
            row_idx[col_ptr[col]..col_ptr[col + 1]]
                .iter()
                .map(move |&row| (row, col))
        })
    }

    /// For each column j, the index of entry `(j, j)` among the values (n entries).
    pub fn diagonal_positions(&self) -> &[usize] {
        &self.diagonal
    }

    /// The factor's order: row `v` of the matrix is unknown `new_of_old[v]`
    /// of [`SpdFactor::solve_rows_in_factor_order`] (n entries).
    pub fn new_of_old(&self) -> &[usize] {
        &self.new_of_old
    }
}

/// The numeric factor `L L^T` of one symmetric positive-definite matrix on a
/// [`CholeskyPattern`].
///
/// After a failed [`SpdFactor::refactor_with`] the factor is not usable:
/// its solves are meaningless until a refactorization succeeds.
pub struct SpdFactor {
    what: &'static str,
    pattern: Arc<CholeskyPattern>,
    /// The matrix values, in the pattern's entry order.
    matrix: Vec<f64>,
    /// The values of `L`.
    factor: Vec<f64>,
    /// Scratch of the numeric factorization, kept for refactorizations.
    workspace: MemBuffer,
    par: Par,
}

impl std::fmt::Debug for SpdFactor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpdFactor")
            .field("what", &self.what)
            .field("n", &self.pattern.n())
            .field("nnz", &self.pattern.nnz())
            .field("factor_nnz", &self.factor.len())
            .finish()
    }
}

impl SpdFactor {
    /// Factor the matrix with `values` (in `pattern`'s entry order, `nnz`
    /// of them). `what` names the matrix in errors.
    ///
    /// Errors ([`MeshError::Factorization`]): a wrong number of values, a
    /// non-finite value (naming its entry), the matrix not numerically
    /// positive definite, or no memory for the workspace.
    pub fn new(
        pattern: Arc<CholeskyPattern>,
        values: Vec<f64>,
        what: &'static str,
    ) -> Result<Self, MeshError> {
        if values.len() != pattern.nnz() {
            return Err(MeshError::Factorization {
                matrix: what,
                reason: format!(
                    "{} values given for a pattern of {} entries",
                    values.len(),
                    pattern.nnz()
                ),
            });
        }
        let par = faer::get_global_parallelism();
        let workspace = MemBuffer::try_new(
            pattern
                .symbolic
                .factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        )
        .map_err(|e| MeshError::Factorization {
            matrix: what,
            reason: format!("out of memory for the workspace ({e:?})"),
        })?;
        let mut this = SpdFactor {
            what,
            factor: vec![0.0; pattern.symbolic.len_val()],
            pattern,
            matrix: values,
            workspace,
            par,
        };
        this.factor_values()?;
        Ok(this)
    }

    /// Assemble (as [`CholeskyPattern::from_triplets`]) and factor a matrix
    /// that gets a pattern of its own.
    pub fn from_triplets(
        what: &'static str,
        n: usize,
        triplets: impl IntoIterator<Item = (usize, usize, f64)>,
    ) -> Result<Self, MeshError> {
        let (pattern, values) = CholeskyPattern::from_triplets(what, n, triplets)?;
        SpdFactor::new(pattern, values, what)
    }

    /// The matrix's name, as given at construction (for error messages).
    pub fn name(&self) -> &'static str {
        self.what
    }

    /// The symbolic half this factor was computed on.
    pub fn pattern(&self) -> &Arc<CholeskyPattern> {
        &self.pattern
    }

    /// The factored matrix's values, in the pattern's entry order.
    pub fn values(&self) -> &[f64] {
        &self.matrix
    }

    /// Change the matrix's values in place (`update` gets the pattern and
    /// the current values) and refactor numerically, reusing the symbolic
    /// analysis, the value storage and the workspace. Errors as [`SpdFactor::new`].
    pub fn refactor_with(
        &mut self,
        update: impl FnOnce(&CholeskyPattern, &mut [f64]),
    ) -> Result<(), MeshError> {
        update(&self.pattern, &mut self.matrix);
        self.factor_values()
    }

    /// Factor `self.matrix` into `self.factor`.
    fn factor_values(&mut self) -> Result<(), MeshError> {
        if let Some(bad) = self.matrix.iter().position(|v| !v.is_finite()) {
            let (row, col) = self.pattern.entries().nth(bad).unwrap_or((bad, bad));
            return Err(MeshError::Factorization {
                matrix: self.what,
                reason: format!(
                    "entry ({row}, {col}) is {} (non-finite weights or masses?)",
                    self.matrix[bad]
                ),
            });
        }
        let pattern = &self.pattern;
        let matrix = SparseColMatRef::new(pattern.pattern.as_ref(), &self.matrix);
        pattern
            .symbolic
            .factorize_numeric_llt::<f64>(
                &mut self.factor,
                matrix,
                Side::Lower,
                Default::default(),
                self.par,
                MemStack::new(&mut self.workspace),
                Default::default(),
            )
            .map_err(|e| MeshError::Factorization {
                matrix: self.what,
                reason: format!("the matrix is not numerically positive definite ({e:?})"),
            })?;
        Ok(())
    }

    /// Overwrite `rhs` (n x c, any strides, rows in the matrix's numbering)
    /// with the solution of `M x = rhs`. Allocates the scratch of one n x c block.
    pub fn solve_in_place(&self, rhs: MatMut<'_, f64>) {
        let symbolic = &self.pattern.symbolic;
        let mut scratch =
            MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(rhs.ncols(), self.par));
        LltRef::new(symbolic, &self.factor).solve_in_place_with_conj(
            Conj::No,
            rhs,
            self.par,
            MemStack::new(&mut scratch),
        );
    }

    /// Overwrite the row-major `n x k` block `x` (`x[i * k + j]`: unknown
    /// `i` in the factor's order, column `j`; see
    /// [`CholeskyPattern::new_of_old`]) with the solution of `M x = x`.
    ///
    /// Sequential: callers parallelize across blocks.
    pub fn solve_rows_in_factor_order(&self, x: &mut [f64], k: usize) {
        let n = self.pattern.n();
        assert_eq!(x.len(), n * k, "the block must be n x k");
        match self.pattern.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(simplicial) => {
                let l = simplicial.factor();
                solve_simplicial_rows(l.col_ptr(), l.row_idx(), &self.factor, x, k);
            }
            SymbolicCholeskyRaw::Supernodal(supernodal) => {
                let mut scratch =
                    MemBuffer::new(supernodal.solve_in_place_scratch::<f64>(k, Par::Seq));
                SupernodalLltRef::new(supernodal, &self.factor).solve_in_place_with_conj(
                    Conj::No,
                    MatMut::from_row_major_slice_mut(x, n, k),
                    Par::Seq,
                    MemStack::new(&mut scratch),
                );
            }
        }
    }
}

/// `L L^T x = b` for a simplicial lower factor `L` (CSC, diagonal first in
/// each column), `x` row-major `n x k` holding `b` on entry.
fn solve_simplicial_rows(
    col_ptr: &[usize],
    row_idx: &[usize],
    values: &[f64],
    x: &mut [f64],
    k: usize,
) {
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
    use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
    use faer::Mat;

    /// The 1D Laplacian plus identity on a path of `n` vertices, vertices
    /// relabelled so that the ordering matters; both triangles.
    fn path_triplets(n: usize) -> Vec<(usize, usize, f64)> {
        let label = |i: usize| (i * 7) % n;
        let mut t: Vec<(usize, usize, f64)> = (0..n).map(|v| (v, v, 1.0)).collect();
        for i in 0..n - 1 {
            let (a, b) = (label(i), label(i + 1));
            t.extend([(a, a, 1.0), (b, b, 1.0), (a, b, -1.0), (b, a, -1.0)]);
        }
        t
    }

    /// A dense SPD matrix (`n I` plus a smooth kernel), both triangles:
    /// its factor is dense enough for faer to pick the supernodal one.
    fn dense_triplets(n: usize) -> Vec<(usize, usize, f64)> {
        let mut t = Vec::new();
        for i in 0..n {
            for j in 0..n {
                let v = 1.0 / (1.0 + (i as f64 - j as f64).abs());
                t.push((i, j, if i == j { v + n as f64 } else { v }));
            }
        }
        t
    }

    /// `M z` for the triplets' matrix, `z` column-major n x k.
    fn apply(triplets: &[(usize, usize, f64)], z: &Mat<f64>) -> Mat<f64> {
        let mut b = Mat::zeros(z.nrows(), z.ncols());
        for &(i, j, v) in triplets {
            for c in 0..z.ncols() {
                b[(i, c)] += v * z[(j, c)];
            }
        }
        b
    }

    fn known_solution(n: usize, k: usize) -> Mat<f64> {
        Mat::from_fn(n, k, |v, j| ((v * (j + 2)) as f64).sin() + 0.1 * j as f64)
    }

    /// Solve in both layouts and compare with the known solution.
    fn check_both_layouts(triplets: &[(usize, usize, f64)], n: usize) -> SpdFactor {
        let k = 3;
        let z = known_solution(n, k);
        let b = apply(triplets, &z);
        let factor = SpdFactor::from_triplets("test matrix", n, triplets.iter().copied()).unwrap();

        let mut x = b.clone();
        factor.solve_in_place(x.as_mut());
        let mut rows = vec![0.0; n * k];
        let order = factor.pattern().new_of_old();
        for v in 0..n {
            for j in 0..k {
                rows[order[v] * k + j] = b[(v, j)];
            }
        }
        factor.solve_rows_in_factor_order(&mut rows, k);
        for v in 0..n {
            for j in 0..k {
                assert!(
                    (x[(v, j)] - z[(v, j)]).abs() < 1e-10,
                    "column-major ({v}, {j})"
                );
                assert!(
                    (rows[order[v] * k + j] - z[(v, j)]).abs() < 1e-10,
                    "rows ({v}, {j})"
                );
            }
        }
        factor
    }

    /// A sparse path is factored simplicially, a dense block supernodally:
    /// both kinds invert their matrix.
    #[test]
    fn simplicial_and_supernodal_factors_invert_the_matrix_in_both_layouts() {
        let simplicial = check_both_layouts(&path_triplets(50), 50);
        let supernodal = check_both_layouts(&dense_triplets(150), 150);
        let simplicial = simplicial.pattern().symbolic.raw();
        assert!(matches!(simplicial, SymbolicCholeskyRaw::Simplicial(_)));
        let supernodal = supernodal.pattern().symbolic.raw();
        assert!(matches!(supernodal, SymbolicCholeskyRaw::Supernodal(_)));
    }

    #[test]
    fn equals_faer_llt_bit_for_bit() {
        for (n, triplets) in [(50, path_triplets(50)), (150, dense_triplets(150))] {
            let ours = SpdFactor::from_triplets("test", n, triplets.iter().copied()).unwrap();
            let pattern = &ours.pattern().pattern;
            let matrix = SparseColMatRef::new(pattern.as_ref(), ours.values());
            let symbolic = SymbolicLlt::try_new(pattern.as_ref(), Side::Lower).unwrap();
            let llt = Llt::try_new_with_symbolic(symbolic, matrix, Side::Lower).unwrap();
            let b = apply(&triplets, &known_solution(n, 4));
            let (mut x_ours, mut x_faer) = (b.clone(), b);
            ours.solve_in_place(x_ours.as_mut());
            faer::linalg::solvers::SolveCore::solve_in_place_with_conj(
                &llt,
                Conj::No,
                x_faer.as_mut(),
            );
            assert!(x_ours == x_faer, "n = {n}");
        }
    }

    #[test]
    fn refactor_equals_a_fresh_factor_bit_for_bit() {
        let n = 40;
        let triplets = path_triplets(n);
        let extra: Vec<f64> = (0..n).map(|j| 0.5 + (j % 3) as f64).collect();
        let mut factor = SpdFactor::from_triplets("test", n, triplets.iter().copied()).unwrap();
        factor
            .refactor_with(|pattern, values| {
                for (&p, &d) in pattern.diagonal_positions().iter().zip(&extra) {
                    values[p] += d;
                }
            })
            .unwrap();
        let changed = triplets
            .iter()
            .copied()
            .chain(extra.iter().enumerate().map(|(j, &d)| (j, j, d)));
        let fresh = SpdFactor::from_triplets("test", n, changed).unwrap();
        let b = known_solution(n, 2);
        let (mut x_re, mut x_fresh) = (b.clone(), b);
        factor.solve_in_place(x_re.as_mut());
        fresh.solve_in_place(x_fresh.as_mut());
        assert!(x_re == x_fresh);
    }

    #[test]
    fn assembly_sums_duplicates_and_always_stores_the_diagonal() {
        // Column 1 has no diagonal triplet; (2, 0) is given twice.
        let triplets = [(0, 0, 2.0), (2, 0, -0.5), (2, 0, -0.25), (2, 2, 3.0)];
        let (pattern, values) = CholeskyPattern::from_triplets("test", 3, triplets).unwrap();
        let entries: Vec<(usize, usize)> = pattern.entries().collect();
        assert_eq!(entries, vec![(0, 0), (2, 0), (1, 1), (2, 2)]);
        assert_eq!(values, vec![2.0, -0.75, 0.0, 3.0]);
        let diagonal: Vec<f64> = pattern
            .diagonal_positions()
            .iter()
            .map(|&p| values[p])
            .collect();
        assert_eq!(diagonal, vec![2.0, 0.0, 3.0]);
        let mut order = pattern.new_of_old().to_vec();
        order.sort_unstable();
        assert_eq!(order, vec![0, 1, 2]);
    }

    #[test]
    fn bad_matrices_are_named_errors() {
        let outside = SpdFactor::from_triplets("the test matrix", 2, [(0, 2, 1.0)]).unwrap_err();
        assert!(outside.to_string().contains("the test matrix"), "{outside}");
        assert!(outside.to_string().contains("(0, 2)"), "{outside}");

        let nan = SpdFactor::from_triplets("m", 2, [(0, 0, 1.0), (1, 1, f64::NAN)]).unwrap_err();
        assert!(nan.to_string().contains("(1, 1)"), "{nan}");

        let indefinite = SpdFactor::from_triplets("m", 2, [(0, 0, 1.0), (1, 1, -1.0)]).unwrap_err();
        assert!(
            indefinite.to_string().contains("positive definite"),
            "{indefinite}"
        );

        let (pattern, values) = CholeskyPattern::from_triplets("m", 2, [(0, 0, 1.0)]).unwrap();
        let short = SpdFactor::new(pattern, values[..1].to_vec(), "m").unwrap_err();
        assert!(short.to_string().contains("1 values"), "{short}");
    }

    #[test]
    fn a_failed_refactor_can_be_followed_by_a_good_one() {
        let mut factor = SpdFactor::from_triplets("m", 2, [(0, 0, 2.0), (1, 1, 4.0)]).unwrap();
        let negate = |_: &CholeskyPattern, v: &mut [f64]| v.iter_mut().for_each(|x| *x = -*x);
        assert!(factor.refactor_with(negate).is_err());
        factor.refactor_with(negate).unwrap();
        let mut x = Mat::from_fn(2, 1, |i, _| (i + 1) as f64);
        factor.solve_in_place(x.as_mut());
        assert!((x[(0, 0)] - 0.5).abs() < 1e-15 && (x[(1, 0)] - 0.5).abs() < 1e-15);
    }
}
