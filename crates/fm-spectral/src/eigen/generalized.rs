//! The smallest eigenpairs of `W phi = lambda M phi` with a sparse,
//! non-diagonal mass matrix M (the consistent Galerkin mass of a reduced
//! problem, see [`crate::reduced`]), by the same shift-invert block Lanczos
//! as [`super::eigen_basis`].
//!
//! With the sparse Cholesky factorization `P M P^T = L L^T` (fill-reducing
//! permutation P) write `M = B B^T`, `B = P^T L`. For `y = B^T phi` the
//! problem becomes `B^{-1} W B^{-T} y = lambda y`, and shift-inverted
//! `S y = theta y` with
//!
//! `S = B^T (W - shift M)^{-1} B`, `theta = 1 / (lambda - shift)`:
//!
//! symmetric positive definite in the Euclidean inner product, so the
//! Lanczos of `lanczos.rs` applies unchanged; orthonormal `y` give
//! M-orthonormal `phi = B^{-T} y`. Two sparse Cholesky factorizations (M
//! and `W - shift M`), both once.

use super::lanczos;
use super::{lanczos_basis_size, normalize_signs, EigenOptions};
use crate::basis::Basis;
use crate::SpectralError;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Conj, MatMut, MatRef, Par, Side};
use sprs::CsMat;

/// The `k` smallest eigenpairs of `W phi = lambda M phi`: `stiffness` W
/// (n x n, symmetric positive semi-definite) and `mass` M (n x n, symmetric
/// positive definite), both CSC.
///
/// Returns a [`Basis`] with `k` ascending eigenvalues and vectors n x k,
/// **M-orthonormal** (`Phi^T M Phi = I`; not A-orthonormal for a lumped A:
/// there is none), signs as in [`super`].
///
/// Errors: [`SpectralError::ShapeMismatch`] for matrices that are not
/// square, of different sizes or not CSC; [`SpectralError::InvalidSize`]
/// for `k == 0` or `k` too close to n for Lanczos (its basis must stay
/// below n / 2); [`SpectralError::Numerical`] for non-finite entries, a mass
/// or shifted stiffness that is not positive definite, or non-convergence.
pub fn eigen_basis_mass_matrix(
    stiffness: &CsMat<f64>,
    mass: &CsMat<f64>,
    k: usize,
    opts: &EigenOptions,
) -> Result<Basis, SpectralError> {
    let n = check_pencil(stiffness, mass, k)?;
    super::check_options(opts)?;
    let b = opts.block_size;
    let nev = k + opts.guard_pairs;
    let max_dim = lanczos_basis_size(nev, b);
    if max_dim + b > n / 2 {
        return Err(SpectralError::InvalidSize(format!(
            "asked for k = {k} eigenpairs of a {n} x {n} problem: too close to n for the Lanczos \
             solver (its basis would need {max_dim} of the n vectors); ask for fewer eigenpairs or \
             use a larger reduced problem"
        )));
    }
    let operator = GeneralizedShiftInvert::new(stiffness, mass, opts.shift)?;
    let params = lanczos::LanczosParams {
        nev,
        block_size: b,
        max_dim,
        tolerance: opts.tolerance,
        // The residual a computed product with S^{-1} can show (see
        // `robust.rs`): machine epsilon times its norm, estimated from
        // above by twice a power iteration.
        inverse_residual_floor: f64::EPSILON * 2.0 * operator.inverse_norm_estimate(),
        max_restarts: opts.max_restarts,
        seed: opts.seed,
    };
    let pairs = lanczos::largest_eigenpairs(
        n,
        |x, y| operator.apply(x, y),
        |x, y| operator.apply_inverse(x, y),
        &params,
    )?;
    let eigenvalues: Vec<f64> = pairs.values[..k]
        .iter()
        .map(|&theta| opts.shift + 1.0 / theta)
        .collect();
    let mut phi = pairs.vectors.subcols(0, k).to_owned();
    operator.mass.solve_bt(phi.as_mut());
    let mut vectors = ndarray::Array2::from_shape_fn((n, k), |(i, j)| phi[(i, j)]);
    normalize_signs(&mut vectors);
    Basis::new(eigenvalues, vectors)
}

/// Validate the pencil and `k`; returns n.
fn check_pencil(w: &CsMat<f64>, m: &CsMat<f64>, k: usize) -> Result<usize, SpectralError> {
    let n = m.rows();
    for (what, a) in [("stiffness", w), ("mass", m)] {
        if a.rows() != n || a.cols() != n {
            return Err(SpectralError::ShapeMismatch(format!(
                "the {what} matrix is {} x {} but the mass is {n} x {}: both must be n x n",
                a.rows(),
                a.cols(),
                m.cols()
            )));
        }
        if !a.is_csc() {
            return Err(SpectralError::ShapeMismatch(format!(
                "the {what} matrix must be in CSC storage (use fm_mesh::linalg::csc)"
            )));
        }
        for (col, column) in a.outer_iterator().enumerate() {
            if let Some((row, value)) = column.iter().find(|(_, v)| !v.is_finite()) {
                return Err(SpectralError::Numerical(format!(
                    "the {what} matrix entry ({row}, {col}) is {value}; every entry must be finite"
                )));
            }
        }
    }
    if k == 0 || k > n {
        return Err(SpectralError::InvalidSize(format!(
            "asked for k = {k} eigenpairs of a {n} x {n} problem; k must lie in 1..={n}"
        )));
    }
    Ok(n)
}

/// The lower triangle (diagonal included) of `a + alpha b` in faer CSC
/// form (rows ascending, repeated entries summed, every diagonal present).
fn lower_triangle_sum(
    a: &CsMat<f64>,
    b: &CsMat<f64>,
    alpha: f64,
) -> Result<SparseColMat<usize, f64>, SpectralError> {
    let n = a.rows();
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::new();
    let mut values = Vec::new();
    col_ptr.push(0usize);
    let mut entries: Vec<(usize, f64)> = Vec::new();
    for col in 0..n {
        entries.clear();
        entries.push((col, 0.0));
        for (scale, m) in [(1.0, a), (alpha, b)] {
            if let Some(column) = m.outer_view(col) {
                entries.extend(
                    column
                        .iter()
                        .filter(|(row, _)| *row >= col)
                        .map(|(row, &v)| (row, scale * v)),
                );
            }
        }
        entries.sort_by_key(|e| e.0);
        for &(row, value) in &entries {
            if row_idx.len() > col_ptr[col] && *row_idx.last().unwrap() == row {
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

/// `P M P^T = L L^T` with L kept (simplicial CSC), so that products and
/// solves with `B = P^T L` are available separately.
struct MassFactor {
    /// `fwd[i]`: the original row at position i of the permuted matrix
    /// (`(P x)[i] = x[fwd[i]]`).
    fwd: Vec<usize>,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
}

impl MassFactor {
    fn new(mass: &CsMat<f64>) -> Result<Self, SpectralError> {
        let n = mass.rows();
        let zero = CsMat::<f64>::zero((n, n)).to_csc();
        let lower = lower_triangle_sum(mass, &zero, 0.0)?;
        let failed = |detail: String| {
            SpectralError::Numerical(format!(
                "the {n} x {n} mass matrix is not positive definite ({detail}); the local \
                 functions of a reduced problem must be linearly independent"
            ))
        };
        let symbolic = factorize_symbolic_cholesky(
            lower.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
                ..Default::default()
            },
        )
        .map_err(|e| failed(format!("{e:?}")))?;
        let mut l_values = vec![0.0f64; symbolic.len_val()];
        let mut buffer = MemBuffer::new(
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
        );
        symbolic
            .factorize_numeric_llt(
                &mut l_values,
                lower.as_ref(),
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut buffer),
                Default::default(),
            )
            .map_err(|e| failed(format!("{e:?}")))?;
        let SymbolicCholeskyRaw::Simplicial(simplicial) = symbolic.raw() else {
            return Err(failed("the factorization is not simplicial".into()));
        };
        let pattern = simplicial.factor();
        let fwd = match symbolic.perm() {
            Some(p) => p.arrays().0.to_vec(),
            None => (0..n).collect(),
        };
        Ok(MassFactor {
            fwd,
            col_ptr: pattern.col_ptr().to_vec(),
            row_idx: pattern.row_idx().to_vec(),
            values: l_values,
        })
    }

    /// `x <- B x = P^T L x`, column by column.
    fn mul_b(&self, mut x: MatMut<'_, f64>) {
        let n = self.fwd.len();
        let mut t = vec![0.0; n];
        for j in 0..x.ncols() {
            t.fill(0.0);
            for col in 0..n {
                let xc = x[(col, j)];
                for p in self.col_ptr[col]..self.col_ptr[col + 1] {
                    t[self.row_idx[p]] += self.values[p] * xc;
                }
            }
            for (i, &ti) in t.iter().enumerate() {
                x[(self.fwd[i], j)] = ti;
            }
        }
    }

    /// `x <- B^T x = L^T P x`.
    fn mul_bt(&self, mut x: MatMut<'_, f64>) {
        let n = self.fwd.len();
        let mut t = vec![0.0; n];
        for j in 0..x.ncols() {
            for (col, tc) in t.iter_mut().enumerate() {
                let mut acc = 0.0;
                for p in self.col_ptr[col]..self.col_ptr[col + 1] {
                    acc += self.values[p] * x[(self.fwd[self.row_idx[p]], j)];
                }
                *tc = acc;
            }
            for (i, &ti) in t.iter().enumerate() {
                x[(i, j)] = ti;
            }
        }
    }

    /// `x <- B^{-1} x = L^{-1} P x` (forward substitution).
    fn solve_b(&self, mut x: MatMut<'_, f64>) {
        let n = self.fwd.len();
        let mut t = vec![0.0; n];
        for j in 0..x.ncols() {
            for (i, ti) in t.iter_mut().enumerate() {
                *ti = x[(self.fwd[i], j)];
            }
            for col in 0..n {
                let start = self.col_ptr[col];
                // The diagonal is the first entry of each column of L.
                let v = t[col] / self.values[start];
                t[col] = v;
                for p in start + 1..self.col_ptr[col + 1] {
                    t[self.row_idx[p]] -= self.values[p] * v;
                }
            }
            for (i, &ti) in t.iter().enumerate() {
                x[(i, j)] = ti;
            }
        }
    }

    /// `x <- B^{-T} x = P^T L^{-T} x` (back substitution).
    fn solve_bt(&self, mut x: MatMut<'_, f64>) {
        let n = self.fwd.len();
        let mut t = vec![0.0; n];
        for j in 0..x.ncols() {
            for (i, ti) in t.iter_mut().enumerate() {
                *ti = x[(i, j)];
            }
            for col in (0..n).rev() {
                let start = self.col_ptr[col];
                let mut acc = t[col];
                for p in start + 1..self.col_ptr[col + 1] {
                    acc -= self.values[p] * t[self.row_idx[p]];
                }
                t[col] = acc / self.values[start];
            }
            for (i, &ti) in t.iter().enumerate() {
                x[(self.fwd[i], j)] = ti;
            }
        }
    }
}

/// `S = B^T (W - shift M)^{-1} B` (see the module documentation).
struct GeneralizedShiftInvert {
    mass: MassFactor,
    shifted: Llt<usize, f64>,
    /// `W - shift M`, lower triangle, for [`Self::apply_inverse`].
    shifted_lower: SparseColMat<usize, f64>,
}

impl GeneralizedShiftInvert {
    fn new(w: &CsMat<f64>, m: &CsMat<f64>, shift: f64) -> Result<Self, SpectralError> {
        let n = m.rows();
        let mass = MassFactor::new(m)?;
        let shifted_lower = lower_triangle_sum(w, m, -shift)?;
        let not_definite = |detail: String| {
            SpectralError::Numerical(format!(
                "the shifted stiffness W - ({shift}) M ({n} x {n}) is not positive definite \
                 ({detail}); the shift must lie below the smallest eigenvalue (use -0.01)"
            ))
        };
        let symbolic = SymbolicLlt::try_new(shifted_lower.symbolic(), Side::Lower)
            .map_err(|e| not_definite(format!("{e:?}")))?;
        let shifted = Llt::try_new_with_symbolic(symbolic, shifted_lower.as_ref(), Side::Lower)
            .map_err(|e| not_definite(format!("{e:?}")))?;
        Ok(GeneralizedShiftInvert {
            mass,
            shifted,
            shifted_lower,
        })
    }

    /// `out = S input`.
    fn apply(&self, input: MatRef<'_, f64>, mut out: MatMut<'_, f64>) {
        out.copy_from(input);
        self.mass.mul_b(out.as_mut());
        self.shifted
            .solve_in_place_with_conj(Conj::No, out.as_mut());
        self.mass.mul_bt(out.as_mut());
    }

    /// About `||S^{-1}||` (the largest `lambda - shift`): 30 steps of the
    /// power method from a fixed start (a lower estimate, within a few %
    /// once the top eigenvalue dominates).
    fn inverse_norm_estimate(&self) -> f64 {
        let n = self.mass.fwd.len();
        let mut x = faer::Mat::<f64>::from_fn(n, 1, |i, _| 1.0 + ((i * 7919) % 101) as f64 / 101.0);
        let mut y = faer::Mat::<f64>::zeros(n, 1);
        let mut estimate = 0.0;
        for _ in 0..30 {
            let norm = x.norm_l2();
            if !(norm > 0.0 && norm.is_finite()) {
                break;
            }
            x *= faer::Scale(1.0 / norm);
            self.apply_inverse(x.as_ref(), y.as_mut());
            estimate = y.norm_l2();
            std::mem::swap(&mut x, &mut y);
        }
        estimate
    }

    /// `out = S^{-1} input = B^{-1} (W - shift M) B^{-T} input`, without a
    /// solve of the shifted system.
    fn apply_inverse(&self, input: MatRef<'_, f64>, mut out: MatMut<'_, f64>) {
        let mut t = input.to_owned();
        self.mass.solve_bt(t.as_mut());
        // Symmetric product from the stored lower triangle.
        out.fill(0.0);
        let l = self.shifted_lower.as_ref();
        let (col_ptr, row_idx, values) = (l.col_ptr(), l.row_idx(), l.val());
        for j in 0..t.ncols() {
            for col in 0..t.nrows() {
                for p in col_ptr[col]..col_ptr[col + 1] {
                    let (row, v) = (row_idx[p], values[p]);
                    out[(row, j)] += v * t[(col, j)];
                    if row != col {
                        out[(col, j)] += v * t[(row, j)];
                    }
                }
            }
        }
        self.mass.solve_b(out.as_mut());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    /// A random sparse SPD matrix: a band of width 3 plus a dominant diagonal.
    fn spd(n: usize, seed: u64) -> CsMat<f64> {
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut tri = sprs::TriMat::new((n, n));
        for i in 0..n {
            tri.add_triplet(i, i, 4.0 + next());
            for d in [1, 3] {
                if i + d < n {
                    let v = 0.5 * next();
                    tri.add_triplet(i, i + d, v);
                    tri.add_triplet(i + d, i, v);
                }
            }
        }
        tri.to_csc()
    }

    fn dense(a: &CsMat<f64>) -> Mat<f64> {
        let mut out = Mat::<f64>::zeros(a.rows(), a.cols());
        for (col, column) in a.outer_iterator().enumerate() {
            for (row, &v) in column.iter() {
                out[(row, col)] += v;
            }
        }
        out
    }

    #[test]
    fn the_mass_factor_reproduces_the_mass_and_inverts_itself() {
        let m = spd(40, 3);
        let f = MassFactor::new(&m).unwrap();
        let md = dense(&m);
        // B B^T e_j = M e_j for every j.
        let mut x = Mat::<f64>::identity(40, 40);
        f.mul_bt(x.as_mut());
        f.mul_b(x.as_mut());
        let err = (&x - &md).norm_max();
        assert!(err < 1e-12, "B B^T vs M: {err}");
        // B^{-1} B = I and B^{-T} B^T = I.
        let mut y = Mat::<f64>::from_fn(40, 3, |i, j| (i * 7 + j) as f64 % 5.0 - 2.0);
        let y0 = y.clone();
        f.mul_b(y.as_mut());
        f.solve_b(y.as_mut());
        assert!((&y - &y0).norm_max() < 1e-12);
        f.mul_bt(y.as_mut());
        f.solve_bt(y.as_mut());
        assert!((&y - &y0).norm_max() < 1e-12);
    }

    #[test]
    fn eigenpairs_satisfy_the_generalized_problem_and_are_m_orthonormal() {
        let n = 300;
        let m = spd(n, 5);
        // W: a path-graph Laplacian (PSD, rows sum to 0) plus a random SPD part.
        let mut tri = sprs::TriMat::new((n, n));
        for i in 0..n - 1 {
            for (a, b, v) in [
                (i, i, 1.0),
                (i + 1, i + 1, 1.0),
                (i, i + 1, -1.0),
                (i + 1, i, -1.0),
            ] {
                tri.add_triplet(a, b, v * 100.0);
            }
        }
        let w: CsMat<f64> = &tri.to_csc::<usize>() + &spd(n, 9);
        let k = 12;
        let basis = eigen_basis_mass_matrix(&w, &m, k, &EigenOptions::default()).unwrap();
        let (wd, md) = (dense(&w), dense(&m));
        let phi = Mat::<f64>::from_fn(n, k, |i, j| basis.vectors[[i, j]]);
        let gram = phi.transpose() * &md * &phi;
        assert!((&gram - Mat::<f64>::identity(k, k)).norm_max() < 1e-9);
        let wphi = &wd * &phi;
        let mphi = &md * &phi;
        for j in 0..k {
            let lambda = basis.eigenvalues[j];
            let residual = (wphi.col(j) - mphi.col(j) * lambda).norm_l2();
            assert!(
                residual < 1e-7 * lambda.abs().max(1.0),
                "pair {j}: {residual}"
            );
        }
        // The smallest ones: compare with the dense generalized problem
        // through the Cholesky of M.
        let llt = md.llt(Side::Lower).unwrap();
        let mut linv = Mat::<f64>::identity(n, n);
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(
            llt.L(),
            linv.as_mut(),
            Par::Seq,
        );
        let standard = &linv * &wd * linv.transpose();
        let sym = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (standard[(i, j)] + standard[(j, i)]));
        let evd = sym.self_adjoint_eigen(Side::Lower).unwrap();
        for j in 0..k {
            let exact = evd.S()[j];
            assert!(
                (basis.eigenvalues[j] - exact).abs() < 1e-8 * exact.abs().max(1.0),
                "eigenvalue {j}: {} vs {exact}",
                basis.eigenvalues[j]
            );
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        let m = spd(50, 1);
        let w = spd(40, 2);
        assert!(matches!(
            eigen_basis_mass_matrix(&w, &m, 3, &EigenOptions::default()),
            Err(SpectralError::ShapeMismatch(_))
        ));
        let mut not_pd = spd(200, 1);
        for v in not_pd.data_mut() {
            *v = -*v;
        }
        assert!(matches!(
            eigen_basis_mass_matrix(&spd(200, 2), &not_pd, 3, &EigenOptions::default()),
            Err(SpectralError::Numerical(_))
        ));
        // Too close to n for Lanczos.
        assert!(matches!(
            eigen_basis_mass_matrix(&spd(50, 2), &m, 3, &EigenOptions::default()),
            Err(SpectralError::InvalidSize(_))
        ));
    }
}
