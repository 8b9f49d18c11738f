//! A sparse symmetric positive-definite system, factored by faer's sparse
//! Cholesky (`SymbolicLlt` once, `Llt` numerically), that can be refactored
//! numerically after a change of its diagonal (RHM) without redoing the
//! symbolic analysis.

use crate::EnergyError;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, Mat, Side};
use fm_mesh::linalg::{faer_view, to_ndarray};
use ndarray::{Array2, ArrayView2};
use sprs::CsMat;

/// A factored n x n SPD matrix (both triangles stored, the lower one read).
///
/// The factor's values and the factorization's workspace are allocated
/// once and reused by every refactorization (RHM refactors at every step;
/// fresh buffers of that size cost page faults each time). The arithmetic
/// is that of faer's `Llt::try_new_with_symbolic` and `solve_in_place`.
pub(crate) struct SparseSpd {
    what: &'static str,
    pattern: SymbolicSparseColMat<usize>,
    base: Vec<f64>,
    values: Vec<f64>,
    diagonal_positions: Vec<usize>,
    symbolic: SymbolicCholesky<usize>,
    factor: Vec<f64>,
    workspace: MemBuffer,
    par: faer::Par,
}

impl SparseSpd {
    /// Assemble the n x n matrix from `(row, col, value)` triplets (duplicates
    /// summed; both triangles must be given) and factor it. The diagonal is
    /// always part of the pattern, so it can be changed by
    /// [`SparseSpd::refactor_with_diagonal`]. `what` names the system in errors.
    pub(crate) fn new(
        what: &'static str,
        n: usize,
        triplets: impl IntoIterator<Item = (usize, usize, f64)>,
    ) -> Result<Self, EnergyError> {
        let mut columns: Vec<Vec<(usize, f64)>> = (0..n).map(|j| vec![(j, 0.0)]).collect();
        for (row, col, value) in triplets {
            columns[col].push((row, value));
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        let mut base = Vec::new();
        let mut diagonal_positions = vec![0; n];
        col_ptr.push(0);
        for (j, mut column) in columns.into_iter().enumerate() {
            column.sort_by_key(|&(row, _)| row);
            for (row, value) in column {
                if row_idx.len() > col_ptr[j] && *row_idx.last().unwrap() == row {
                    *base.last_mut().unwrap() += value;
                } else {
                    if row == j {
                        diagonal_positions[j] = row_idx.len();
                    }
                    row_idx.push(row);
                    base.push(value);
                }
            }
            col_ptr.push(row_idx.len());
        }
        if let Some(bad) = base.iter().position(|v| !v.is_finite()) {
            return Err(EnergyError::Numerical(format!(
                "{what}: matrix entry {bad} is {} (non-finite weights?)",
                base[bad]
            )));
        }
        let pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let symbolic = factorize_symbolic_cholesky(
            pattern.as_ref(),
            Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(|e| EnergyError::Numerical(format!("{what}: symbolic Cholesky failed ({e:?})")))?;
        let par = faer::get_global_parallelism();
        let workspace = MemBuffer::try_new(
            symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        )
        .map_err(|e| {
            EnergyError::Numerical(format!("{what}: workspace allocation failed ({e:?})"))
        })?;
        let mut spd = SparseSpd {
            what,
            pattern,
            values: base.clone(),
            base,
            diagonal_positions,
            factor: vec![0.0; symbolic.len_val()],
            symbolic,
            workspace,
            par,
        };
        spd.factor_values()?;
        Ok(spd)
    }

    /// Factor the matrix of `self.values` into `self.factor`.
    fn factor_values(&mut self) -> Result<(), EnergyError> {
        let mat = SparseColMatRef::new(self.pattern.as_ref(), &self.values);
        self.symbolic
            .factorize_numeric_llt::<f64>(
                &mut self.factor,
                mat,
                Side::Lower,
                Default::default(),
                self.par,
                MemStack::new(&mut self.workspace),
                Default::default(),
            )
            .map_err(|e| {
                EnergyError::Numerical(format!(
                    "{}: the system matrix is not positive definite ({e:?}); check that every vertex \
                     has positive area, the weights are > 0 and the mesh was preprocessed (no isolated vertices)",
                    self.what
                ))
            })?;
        Ok(())
    }

    /// Refactor (numerically only, reusing the symbolic analysis) the matrix
    /// `base + diag(extra)`, `extra` with n entries.
    pub(crate) fn refactor_with_diagonal(&mut self, extra: &[f64]) -> Result<(), EnergyError> {
        self.values.copy_from_slice(&self.base);
        for (&pos, &d) in self.diagonal_positions.iter().zip(extra) {
            self.values[pos] += d;
        }
        self.factor_values()
    }

    /// Solve `M x = rhs` for the current matrix; `rhs` n x c, returns n x c.
    pub(crate) fn solve(&self, rhs: ArrayView2<f64>) -> Result<Array2<f64>, EnergyError> {
        let mut x: Mat<f64> = faer_view(&rhs).to_owned();
        // The solve's scratch is one n x c block: small next to the factor.
        let mut scratch = MemBuffer::new(
            self.symbolic
                .solve_in_place_scratch::<f64>(x.ncols(), self.par),
        );
        LltRef::new(&self.symbolic, &self.factor).solve_in_place_with_conj(
            Conj::No,
            x.as_mut(),
            self.par,
            MemStack::new(&mut scratch),
        );
        let out = to_ndarray(x.as_ref());
        if let Some(v) = out.iter().find(|v| !v.is_finite()) {
            return Err(EnergyError::Numerical(format!(
                "{}: the solution has a non-finite entry ({v}); the right-hand side or weights are not finite",
                self.what
            )));
        }
        Ok(out)
    }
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
