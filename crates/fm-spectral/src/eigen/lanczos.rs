//! Thick-restart block Lanczos for the largest eigenpairs of a symmetric
//! positive definite operator given only by its action on blocks of vectors.
//!
//! Why this shape:
//! - **Block** (several vectors per step): a repeated eigenvalue of
//!   multiplicity up to the block size enters the Krylov space in one step
//!   (single-vector Lanczos finds the extra copies only through rounding),
//!   and the operator (a sparse triangular solve) is applied to all vectors
//!   at once, which is much faster per vector than one at a time.
//! - **Full reorthogonalization** against the whole basis, twice (classical
//!   Gram-Schmidt done as two matrix products): without it, rounding makes
//!   converged eigenvectors reappear and the solver returns duplicates while
//!   missing others.
//! - **Explicit projected matrix**: the coefficients of the Gram-Schmidt are
//!   stored as the projected matrix `H = V^T S V`, so a restart that keeps
//!   Ritz vectors ("thick restart", Wu & Simon 2000) only has to set the
//!   kept Ritz values and their coupling to the residual block.
//! - **Locking**: converged Ritz pairs leave the active Rayleigh-Ritz problem
//!   (they stay in the basis for orthogonalization), so later restarts work
//!   on a smaller problem.

use super::random::XorShift64;
use crate::SpectralError;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par, Side};

/// Applications of the operator to the random start block (see
/// [`largest_eigenpairs`]).
const START_SMOOTHING_STEPS: usize = 2;

/// Sizes and stopping rule of [`largest_eigenpairs`].
pub(crate) struct LanczosParams {
    /// Number of wanted eigenpairs.
    pub nev: usize,
    /// Vectors per block.
    pub block_size: usize,
    /// Largest basis size before a restart (excluding the residual block).
    pub max_dim: usize,
    /// A Ritz pair `(theta, y)` with residual `r = S y - theta y` is
    /// converged when `||r|| <= tolerance * theta` and
    /// `||S^{-1} r|| <= tolerance`, i.e. the relative residual of the pair
    /// `(1/theta, y)` of `S^{-1}` is below `tolerance`. (The second condition
    /// is the one that matters: `S^{-1}` is the original, unbounded
    /// operator, and a residual small for `S` can be large for it.)
    pub tolerance: f64,
    /// The smallest `||S^{-1} y - y / theta||` rounding lets a unit vector
    /// reach (about machine epsilon times `||S^{-1}||`, see `robust.rs`): the
    /// second condition above is relaxed to `||S^{-1} r|| <= max(tolerance,
    /// theta * inverse_residual_floor)`. 0 keeps it strict.
    pub inverse_residual_floor: f64,
    /// Restarts before giving up.
    pub max_restarts: usize,
    /// Seed of the start block.
    pub seed: u64,
}

/// Converged eigenpairs, eigenvalues descending.
pub(crate) struct Eigenpairs {
    /// `nev` eigenvalues of `S`, descending.
    pub values: Vec<f64>,
    /// n x nev orthonormal eigenvectors, column j for `values[j]`.
    pub vectors: Mat<f64>,
}

/// The `nev` largest eigenpairs of the symmetric positive definite n x n
/// operator whose action on an n x b block is `apply(input, output)`.
///
/// `apply_inverse(input, output)` applies `S^{-1}` (cheap: it is the
/// original operator); it is used only for the convergence test.
/// The Ritz vectors `picks` (indices from the largest Ritz value down) of
/// the active block `v_active` (n x nact): `v_active * R[:, nact - 1 - t]`
/// for each `t` of `picks`, n x picks.len(). `ritz_vectors` (nact x nact)
/// holds the eigenvectors of the projected matrix, ascending.
fn ritz_combination(
    v_active: MatRef<'_, f64>,
    ritz_vectors: MatRef<'_, f64>,
    picks: &[usize],
    par: Par,
) -> Mat<f64> {
    let nact = v_active.ncols();
    let mut selection = Mat::<f64>::zeros(nact, picks.len());
    for (s, &t) in picks.iter().enumerate() {
        selection
            .col_mut(s)
            .copy_from(ritz_vectors.col(nact - 1 - t));
    }
    let mut combined = Mat::<f64>::zeros(v_active.nrows(), picks.len());
    matmul(
        combined.as_mut(),
        Accum::Replace,
        v_active,
        selection.as_ref(),
        1.0,
        par,
    );
    combined
}

pub(crate) fn largest_eigenpairs(
    n: usize,
    apply: impl Fn(MatRef<'_, f64>, MatMut<'_, f64>),
    apply_inverse: impl Fn(MatRef<'_, f64>, MatMut<'_, f64>),
    params: &LanczosParams,
) -> Result<Eigenpairs, SpectralError> {
    let b = params.block_size;
    let nev = params.nev;
    let m_max = params.max_dim;
    if b == 0 || nev == 0 || nev + 2 * b > m_max || m_max + b > n {
        return Err(SpectralError::InvalidSize(format!(
            "block Lanczos: inconsistent sizes (n = {n}, wanted {nev}, block {b}, basis {m_max})"
        )));
    }
    let par = faer::get_global_parallelism();
    let mut rng = XorShift64::new(params.seed);

    // v: the basis, m_max columns plus one residual block. h: the projected
    // matrix; column j holds the coefficients of S v_j on the basis.
    let mut v = Mat::<f64>::zeros(n, m_max + b);
    let mut h = Mat::<f64>::zeros(m_max + b, m_max);
    let mut block = Mat::<f64>::zeros(n, b);
    let mut coeffs = Mat::<f64>::zeros(m_max + b, b);
    let mut r = Mat::<f64>::zeros(b, b);

    // The start block is S applied to random vectors (twice), not random
    // vectors: a random vector is dominated by the top of the spectrum of
    // S^{-1} (the unbounded original operator), and every Lanczos vector
    // inherits that content, which inflates the residuals measured for
    // S^{-1} above what the Ritz vectors can reach. Each application damps
    // a frequency mu by 1 / (mu - shift).
    let mut random = Mat::<f64>::zeros(n, b);
    for j in 0..b {
        for i in 0..n {
            random[(i, j)] = rng.next_symmetric();
        }
    }
    for _ in 0..START_SMOOTHING_STEPS {
        apply(random.as_ref(), block.as_mut());
        let scale = 1.0 / block.norm_l2();
        for j in 0..b {
            for i in 0..n {
                random[(i, j)] = block[(i, j)] * scale;
            }
        }
    }
    block.copy_from(&random);
    orthonormalize_block(
        v.as_ref().subcols(0, 0),
        block.as_mut(),
        coeffs.as_mut().subrows_mut(0, 0),
        r.as_mut(),
        &apply,
        &mut rng,
        par,
    );
    v.as_mut().subcols_mut(0, b).copy_from(&block);

    // Columns [0, nlock) of v are locked eigenvectors (values in
    // `locked_values`); [nlock, cur) are active; [cur, cur + b) is the
    // block whose image is next.
    let mut locked_values: Vec<f64> = Vec::new();
    let mut nlock = 0usize;
    let mut cur = 0usize;

    for restart in 0..=params.max_restarts {
        while cur + b <= m_max {
            apply(v.as_ref().subcols(cur, b), block.as_mut());
            let known = cur + b;
            orthonormalize_block(
                v.as_ref().subcols(0, known),
                block.as_mut(),
                coeffs.as_mut().subrows_mut(0, known),
                r.as_mut(),
                &apply,
                &mut rng,
                par,
            );
            h.as_mut()
                .submatrix_mut(0, cur, known, b)
                .copy_from(coeffs.as_ref().subrows(0, known));
            h.as_mut().submatrix_mut(known, cur, b, b).copy_from(&r);
            v.as_mut().subcols_mut(known, b).copy_from(&block);
            cur += b;
        }

        // Rayleigh-Ritz on the active part. The computed H is symmetric up
        // to rounding; use its symmetric part.
        let nact = cur - nlock;
        let mut hact = Mat::<f64>::zeros(nact, nact);
        for j in 0..nact {
            for i in 0..nact {
                hact[(i, j)] = 0.5 * (h[(nlock + i, nlock + j)] + h[(nlock + j, nlock + i)]);
            }
        }
        let evd = hact.self_adjoint_eigen(Side::Lower).map_err(|e| {
            SpectralError::Numerical(format!(
                "block Lanczos: the {nact} x {nact} projected eigenproblem did not converge ({e:?})"
            ))
        })?;
        let ritz_vectors = evd.U();
        let ritz_values_asc = evd.S().column_vector();
        // Descending order: active Ritz pair t is column nact - 1 - t.
        let ritz_value = |t: usize| ritz_values_asc[nact - 1 - t];
        let mut residual = Mat::<f64>::zeros(b, nact);
        matmul(
            residual.as_mut(),
            Accum::Replace,
            h.as_ref().submatrix(cur, nlock, b, nact),
            ritz_vectors,
            1.0,
            par,
        );
        // ||S^{-1} r|| for r = V_res s: from the Gram matrix of S^{-1} V_res.
        apply_inverse(v.as_ref().subcols(cur, b), block.as_mut());
        let mut gram = Mat::<f64>::zeros(b, b);
        matmul(
            gram.as_mut(),
            Accum::Replace,
            block.as_ref().transpose(),
            block.as_ref(),
            1.0,
            par,
        );
        let mut gram_residual = Mat::<f64>::zeros(b, nact);
        matmul(
            gram_residual.as_mut(),
            Accum::Replace,
            gram.as_ref(),
            residual.as_ref(),
            1.0,
            par,
        );
        let converged = |t: usize| {
            let c = nact - 1 - t;
            let norm = residual.col(c).norm_l2();
            let mut inverse_sq = 0.0;
            for i in 0..b {
                inverse_sq += residual[(i, c)] * gram_residual[(i, c)];
            }
            norm <= params.tolerance * ritz_value(t).abs()
                && inverse_sq.max(0.0).sqrt()
                    <= params
                        .tolerance
                        .max(params.inverse_residual_floor * ritz_value(t).abs())
        };

        // The active pairs among the global nev largest (locked or active).
        let mut all: Vec<f64> = locked_values.clone();
        all.extend((0..nact).map(ritz_value));
        all.sort_by(|x, y| y.total_cmp(x));
        let threshold = all[nev - 1];
        let want = (0..nact)
            .take_while(|&t| ritz_value(t) >= threshold)
            .count()
            .min(nev);
        let (to_lock, rest): (Vec<usize>, Vec<usize>) =
            (0..nact).partition(|&t| t < want && converged(t));

        if to_lock.len() == want {
            // Done: append the newly converged Ritz vectors to the locked ones.
            let fresh =
                ritz_combination(v.as_ref().subcols(nlock, nact), ritz_vectors, &to_lock, par);
            let mut pairs: Vec<(f64, usize)> = locked_values
                .iter()
                .enumerate()
                .map(|(j, &x)| (x, j))
                .chain(
                    to_lock
                        .iter()
                        .enumerate()
                        .map(|(s, &t)| (ritz_value(t), nlock + s)),
                )
                .collect();
            pairs.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
            pairs.truncate(nev);
            let mut vectors = Mat::<f64>::zeros(n, nev);
            for (j, &(_, source)) in pairs.iter().enumerate() {
                if source < nlock {
                    vectors.col_mut(j).copy_from(v.col(source));
                } else {
                    vectors.col_mut(j).copy_from(fresh.col(source - nlock));
                }
            }
            check_orthonormal(vectors.as_ref(), par)?;
            return Ok(Eigenpairs {
                values: pairs.iter().map(|p| p.0).collect(),
                vectors,
            });
        }
        if restart == params.max_restarts {
            break;
        }

        // Thick restart: keep the newly converged pairs (to be locked) and
        // the best unconverged ones; the residual block follows them.
        let nlock_new = nlock + to_lock.len();
        let free = m_max - nlock_new;
        let want_new = want - to_lock.len();
        if want_new + 2 * b > free {
            return Err(SpectralError::Numerical(format!(
                "block Lanczos: the basis of {m_max} vectors is too small for {nev} eigenpairs \
                 ({nlock_new} locked); increase the basis size"
            )));
        }
        let keep_unconverged = (want_new + (free - want_new) / 2)
            .min(free - b)
            .min(rest.len());
        let kept: Vec<usize> = to_lock
            .iter()
            .chain(rest.iter().take(keep_unconverged))
            .copied()
            .collect();
        let nkept = kept.len();
        let kept_vectors =
            ritz_combination(v.as_ref().subcols(nlock, nact), ritz_vectors, &kept, par);
        block.copy_from(v.as_ref().subcols(cur, b));
        v.as_mut()
            .subcols_mut(nlock, nkept)
            .copy_from(&kept_vectors);
        let new_cur = nlock + nkept;
        v.as_mut().subcols_mut(new_cur, b).copy_from(&block);

        h.fill(0.0);
        for (s, &t) in kept.iter().enumerate() {
            h[(nlock + s, nlock + s)] = ritz_value(t);
        }
        // Coupling of the kept unconverged Ritz vectors to the residual block
        // (the converged ones are deflated: their coupling is below tolerance).
        for (s, &t) in kept.iter().enumerate().skip(to_lock.len()) {
            for i in 0..b {
                h[(new_cur + i, nlock + s)] = residual[(i, nact - 1 - t)];
            }
        }
        locked_values.extend(to_lock.iter().map(|&t| ritz_value(t)));
        nlock = nlock_new;
        cur = new_cur;
    }
    Err(SpectralError::Numerical(format!(
        "block Lanczos did not converge: {nlock} of {nev} eigenpairs after {} restarts; \
         raise EigenOptions::max_restarts or loosen the tolerance ({:e})",
        params.max_restarts, params.tolerance
    )))
}

/// The final guard against duplicates: a converged eigenvector that came
/// back through lost orthogonality would show up as a pair of columns with
/// overlap near 1.
fn check_orthonormal(vectors: MatRef<'_, f64>, par: Par) -> Result<(), SpectralError> {
    let k = vectors.ncols();
    let mut gram = Mat::<f64>::zeros(k, k);
    matmul(
        gram.as_mut(),
        Accum::Replace,
        vectors.transpose(),
        vectors,
        1.0,
        par,
    );
    for j in 0..k {
        for i in 0..k {
            let target = if i == j { 1.0 } else { 0.0 };
            let error = (gram[(i, j)] - target).abs();
            if error > 1e-8 {
                return Err(SpectralError::Numerical(format!(
                    "block Lanczos lost orthogonality (eigenvectors {i} and {j}: overlap error \
                     {error:e}); this is a bug or an extremely ill-conditioned Laplacian: try \
                     another EigenOptions::seed or block_size"
                )));
            }
        }
    }
    Ok(())
}

/// Make `block` (n x b) orthonormal and orthogonal to the orthonormal
/// `basis` (n x m): on return `block_in = basis coeffs + block_out r`, with
/// `coeffs` m x b and `r` b x b upper triangular. A direction that vanishes
/// (the Krylov space became invariant) is replaced by a smoothed random unit
/// vector (`apply` is the operator) orthogonal to everything, with a zero
/// diagonal entry in `r`, which keeps the relation exact.
fn orthonormalize_block(
    basis: MatRef<'_, f64>,
    mut block: MatMut<'_, f64>,
    mut coeffs: MatMut<'_, f64>,
    mut r: MatMut<'_, f64>,
    apply: &dyn Fn(MatRef<'_, f64>, MatMut<'_, f64>),
    rng: &mut XorShift64,
    par: Par,
) {
    let n = block.nrows();
    let b = block.ncols();
    let m = basis.ncols();
    let original_norms: Vec<f64> = (0..b).map(|j| block.as_ref().col(j).norm_l2()).collect();
    // Two passes of block classical Gram-Schmidt: the second removes what
    // rounding left after the first ("twice is enough").
    coeffs.fill(0.0);
    if m > 0 {
        // The coefficients are computed transposed (b x m = block^T basis):
        // faer's kernel for a short-and-wide output is several times faster
        // than for the tall-and-skinny basis^T block.
        let mut pass = Mat::<f64>::zeros(b, m);
        for round in 0..2 {
            matmul(
                pass.as_mut(),
                Accum::Replace,
                block.as_ref().transpose(),
                basis,
                1.0,
                par,
            );
            matmul(
                block.as_mut(),
                Accum::Add,
                basis,
                pass.as_ref().transpose(),
                -1.0,
                par,
            );
            for j in 0..b {
                for i in 0..m {
                    coeffs[(i, j)] += pass[(j, i)];
                }
            }
            // The second pass is needed only where the first cancelled much
            // of the vector (Daniel-Gragg-Kaufman-Stewart criterion): then
            // its rounding error is large relative to what is left.
            if round == 0
                && (0..b).all(|j| {
                    block.as_ref().col(j).norm_l2()
                        >= std::f64::consts::FRAC_1_SQRT_2 * original_norms[j]
                })
            {
                break;
            }
        }
    }
    // Modified Gram-Schmidt inside the block, also twice.
    r.fill(0.0);
    for j in 0..b {
        for _ in 0..2 {
            for i in 0..j {
                let d = dot(block.as_ref(), i, j);
                r[(i, j)] += d;
                axpy(block.as_mut(), -d, i, j);
            }
        }
        let norm = block.as_ref().col(j).norm_l2();
        if norm > 1e-10 * original_norms[j].max(f64::MIN_POSITIVE) && norm > 0.0 {
            r[(j, j)] = norm;
            scale(block.as_mut(), 1.0 / norm, j);
            continue;
        }
        // Invariant subspace: continue the Krylov space with a fresh
        // direction (its coefficient in the relation is 0), smoothed like
        // the start block. Lanczos runs only with a basis below n / 2, so a
        // random direction keeps a large part outside it; if it did not,
        // the column is zeroed, which decouples it (a zero Ritz value,
        // never wanted).
        let mut fresh = Mat::<f64>::zeros(n, 1);
        let mut smoothed = Mat::<f64>::zeros(n, 1);
        let mut found = false;
        for _attempt in 0..4 {
            for i in 0..n {
                fresh[(i, 0)] = rng.next_symmetric();
            }
            for _ in 0..START_SMOOTHING_STEPS {
                apply(fresh.as_ref(), smoothed.as_mut());
                let norm = smoothed.norm_l2();
                for i in 0..n {
                    fresh[(i, 0)] = smoothed[(i, 0)] / norm;
                }
            }
            block.as_mut().subcols_mut(j, 1).copy_from(&fresh);
            for _ in 0..2 {
                if m > 0 {
                    let mut pass = Mat::<f64>::zeros(m, 1);
                    matmul(
                        pass.as_mut(),
                        Accum::Replace,
                        basis.transpose(),
                        block.as_ref().subcols(j, 1),
                        1.0,
                        par,
                    );
                    matmul(
                        block.as_mut().subcols_mut(j, 1),
                        Accum::Add,
                        basis,
                        pass.as_ref(),
                        -1.0,
                        par,
                    );
                }
                for i in 0..j {
                    let d = dot(block.as_ref(), i, j);
                    axpy(block.as_mut(), -d, i, j);
                }
            }
            let norm = block.as_ref().col(j).norm_l2();
            if norm > 1e-3 {
                scale(block.as_mut(), 1.0 / norm, j);
                found = true;
                break;
            }
        }
        if !found {
            block.as_mut().col_mut(j).fill(0.0);
        }
    }
}

fn dot(block: MatRef<'_, f64>, i: usize, j: usize) -> f64 {
    let x = column(block, i);
    let y = column(block, j);
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

/// `block[:, j] += alpha * block[:, i]` for `i < j`.
fn axpy(block: MatMut<'_, f64>, alpha: f64, i: usize, j: usize) {
    let (left, right) = block.split_at_col_mut(j);
    let x = column(left.as_ref(), i);
    let y = column_mut(right, 0);
    for (yk, xk) in y.iter_mut().zip(x) {
        *yk += alpha * xk;
    }
}

fn scale(block: MatMut<'_, f64>, alpha: f64, j: usize) {
    for x in column_mut(block, j) {
        *x *= alpha;
    }
}

/// Column `j` as a slice (the blocks here are always column-major).
fn column(m: MatRef<'_, f64>, j: usize) -> &[f64] {
    m.col(j)
        .try_as_col_major()
        .expect("Lanczos blocks are column-major")
        .as_slice()
}

fn column_mut(m: MatMut<'_, f64>, j: usize) -> &mut [f64] {
    m.col_mut(j)
        .try_as_col_major_mut()
        .expect("Lanczos blocks are column-major")
        .as_slice_mut()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`largest_eigenpairs`] of the diagonal matrix `diagonal` (nonzero entries).
    fn diagonal_largest_eigenpairs(diagonal: &[f64], params: &LanczosParams) -> Eigenpairs {
        let apply = |x: MatRef<'_, f64>, mut y: MatMut<'_, f64>| {
            for j in 0..x.ncols() {
                for i in 0..x.nrows() {
                    y[(i, j)] = diagonal[i] * x[(i, j)];
                }
            }
        };
        let apply_inverse = |x: MatRef<'_, f64>, mut y: MatMut<'_, f64>| {
            for j in 0..x.ncols() {
                for i in 0..x.nrows() {
                    y[(i, j)] = x[(i, j)] / diagonal[i];
                }
            }
        };
        largest_eigenpairs(diagonal.len(), apply, apply_inverse, params).unwrap()
    }

    /// The eigenvalues are `expected` (to 1e-12, as many as returned) and the
    /// vectors orthonormal: no eigenvector returned twice.
    fn assert_pairs(pairs: &Eigenpairs, expected: &[f64]) {
        assert_eq!(pairs.values.len(), expected.len());
        for (j, (&got, &want)) in pairs.values.iter().zip(expected).enumerate() {
            assert!(
                (got - want).abs() < 1e-12,
                "eigenvalue {j}: {got} vs {want}"
            );
        }
        let k = expected.len();
        let mut gram = Mat::<f64>::zeros(k, k);
        matmul(
            gram.as_mut(),
            Accum::Replace,
            pairs.vectors.transpose(),
            pairs.vectors.as_ref(),
            1.0,
            Par::Seq,
        );
        for i in 0..k {
            for j in 0..k {
                let target = if i == j { 1.0 } else { 0.0 };
                assert!((gram[(i, j)] - target).abs() < 1e-12);
            }
        }
    }

    /// A diagonal operator with a 5-fold eigenvalue, a tight cluster and a
    /// 7-fold eigenvalue straddling the number of wanted pairs (more copies
    /// than the block size): every copy must be found, none twice.
    #[test]
    fn finds_all_copies_of_repeated_eigenvalues_of_a_diagonal_operator() {
        let n = 400;
        let mut diagonal: Vec<f64> = (0..n).map(|i| 1.0 / (1.0 + i as f64)).collect();
        for d in diagonal.iter_mut().skip(3).take(5) {
            *d = 0.2;
        }
        for (j, d) in diagonal.iter_mut().skip(10).take(4).enumerate() {
            *d = 0.08 + 1e-9 * j as f64;
        }
        for d in diagonal.iter_mut().skip(20).take(7) {
            *d = 0.045;
        }
        let params = LanczosParams {
            nev: 24,
            block_size: 4,
            max_dim: 48,
            tolerance: 1e-10,
            inverse_residual_floor: 0.0,
            max_restarts: 200,
            seed: 7,
        };
        let pairs = diagonal_largest_eigenpairs(&diagonal, &params);
        let mut expected = diagonal.clone();
        expected.sort_by(|a, b| b.total_cmp(a));
        assert_pairs(&pairs, &expected[..24]);
    }

    /// Three distinct eigenvalues: the block Krylov space becomes invariant
    /// after three steps, and the 5-fold top eigenvalue has more copies than
    /// the block size, so the solver must continue with fresh directions.
    #[test]
    fn continues_past_an_invariant_krylov_space() {
        let n = 300;
        let diagonal: Vec<f64> = (0..n)
            .map(|i| match i % 60 {
                0..=4 if i < 60 => 1.0,
                5..=9 if i < 60 => 0.5,
                _ => 0.25,
            })
            .collect();
        let params = LanczosParams {
            nev: 10,
            block_size: 4,
            max_dim: 40,
            tolerance: 1e-10,
            inverse_residual_floor: 0.0,
            max_restarts: 50,
            seed: 3,
        };
        let pairs = diagonal_largest_eigenpairs(&diagonal, &params);
        let expected = [1.0, 1.0, 1.0, 1.0, 1.0, 0.5, 0.5, 0.5, 0.5, 0.5];
        assert_pairs(&pairs, &expected);
    }
}
