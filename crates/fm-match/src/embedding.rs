//! The nearest-neighbour embedding of a pointwise update, built from the
//! spectral blocks' coefficients instead of the blocks themselves.
//!
//! Every spectral block of ALGORITHM.md section 2 is a basis times a small
//! matrix: `emb_b = Phi_b M_b`, `emb_a = Phi_a M_a` (Phi n x k, M k x w).
//! `fm_energies::spectral::spectral_blocks_21` is linear in the bases, so
//! calling it with identity "bases" (k x k) returns exactly the coefficient
//! matrices M with their weights ([`coefficient_blocks`]); nothing n-sized is
//! materialized per block.
//!
//! With `M_b`, `M_a` the weighted stack (k x D; D up to 3k with coupling +
//! orthogonal coupling + bijectivity), the query for row j of `emb_a`
//! minimizes over i `|emb_b[i]|^2 - 2 <emb_a[j], emb_b[i]>`, with
//! `|emb_b[i]|^2 = phi_b[i] M_b M_b^T phi_b[i]^T` and the inner product
//! `phi_a[j] M_a M_b^T phi_b[i]^T`. Factor `M_b^T = Q R` (thin QR: Q D x k
//! with orthonormal columns, R k x k) and query with
//!
//! - `v_i = [phi_b[i] R^T, primal_b[i]]`,
//! - `u_j = [phi_a[j] M_a Q, primal_a[j]]`:
//!
//! `|v_i|^2 = phi_b[i] R^T R phi_b[i]^T` is the original norm and
//! `<u_j, v_i> = phi_a[j] M_a Q R phi_b[i]^T` the original inner product, so
//! `|u_j - v_i|^2` is the original squared distance plus a constant of j
//! (u_j is the query projected onto the span of b's embedding): the same
//! nearest neighbours with k + (primal width) columns instead of D +
//! (primal width), so the query, which dominates the run time, gets up to 3x
//! cheaper. The argmin is the same in exact arithmetic; rounding can only
//! matter for rows whose two best candidates tie to ~1e-13 relative. When
//! D <= k (ZoomOut) the embedding is `[Phi_b M_b, primal]` itself.
//!
//! The per-block energies for the logs come from k x k Gram matrices
//! ([`block_energies`]), again without materializing the blocks.

use crate::MatchError;
use faer::linalg::matmul::matmul;
use faer::{Accum, Par};
use fm_energies::spectral::{spectral_blocks_21, stack_blocks, EmbeddingBlock, SpectralTerms};
use fm_mesh::linalg::{faer_view, to_ndarray};
use fm_spectral::maps::{pull_back_gram, pull_back_p2p};
use ndarray::{concatenate, Array2, ArrayView2, Axis};

fn matmul_nn(a: ArrayView2<'_, f64>, b: ArrayView2<'_, f64>) -> Array2<f64> {
    let mut out = faer::Mat::<f64>::zeros(a.nrows(), b.ncols());
    matmul(
        out.as_mut(),
        Accum::Replace,
        faer_view(&a),
        faer_view(&b),
        1.0,
        Par::Seq,
    );
    to_ndarray(out.as_ref())
}

fn matmul_tn(a: ArrayView2<'_, f64>, b: ArrayView2<'_, f64>) -> Array2<f64> {
    let mut out = faer::Mat::<f64>::zeros(a.ncols(), b.ncols());
    matmul(
        out.as_mut(),
        Accum::Replace,
        faer_view(&a).transpose(),
        faer_view(&b),
        1.0,
        Par::Seq,
    );
    to_ndarray(out.as_ref())
}

/// The spectral blocks of the update of `p2p_ab` as coefficient matrices:
/// each block's `emb_1` is `M_b` (k x w) and `emb_2` is `M_a` (k x w) such
/// that the real block is `(Phi_b M_b, Phi_a M_a)` with the same weight.
///
/// Arguments as `spectral_blocks_21` with S1 := b and S2 := a: `c_ba`
/// (k x k, from `p2p_ab`), `c_ab`, eigenvalues (k each).
pub(crate) fn coefficient_blocks(
    terms: &SpectralTerms,
    k: usize,
    evals_b: &[f64],
    evals_a: &[f64],
    c_ba: ArrayView2<'_, f64>,
    c_ab: ArrayView2<'_, f64>,
) -> Result<Vec<EmbeddingBlock>, MatchError> {
    let identity = Array2::<f64>::eye(k);
    Ok(spectral_blocks_21(
        terms,
        identity.view(),
        identity.view(),
        evals_b,
        evals_a,
        c_ba,
        c_ab,
        None,
    )?)
}

fn check_rows(
    primal_b: &Array2<f64>,
    primal_a: &Array2<f64>,
    n_b: usize,
    n_a: usize,
) -> Result<(), MatchError> {
    if primal_b.nrows() != n_b || primal_a.nrows() != n_a {
        return Err(MatchError::InvalidArgument(format!(
            "the primal blocks have {} and {} rows but the bases {n_b} and {n_a}",
            primal_b.nrows(),
            primal_a.nrows()
        )));
    }
    Ok(())
}

/// The query embedding of one pointwise update.
pub(crate) struct QueryEmbedding {
    /// n_b rows (the searched shape).
    pub emb_b: Array2<f64>,
    /// n_a rows (the queries).
    pub emb_a: Array2<f64>,
    /// True when the columns are the stacked real blocks themselves (in
    /// order, each scaled by the square root of its weight), false for the
    /// reduced form.
    pub stacked: bool,
}

/// `phi m`, without the product when `m` is a multiple of the identity
/// (the blocks whose S2 side is the basis itself).
fn basis_times(phi: ArrayView2<'_, f64>, m: ArrayView2<'_, f64>) -> Array2<f64> {
    let (r, c) = m.dim();
    let scale = m[[0, 0]];
    let scaled_identity = r == c
        && m.indexed_iter()
            .all(|((i, j), &v)| v == if i == j { scale } else { 0.0 });
    if scaled_identity {
        phi.mapv(|v| v * scale)
    } else {
        matmul_nn(phi, m)
    }
}

/// The embeddings (n_b and n_a rows) for updating `p2p_ab` (n_a entries, a
/// vertex of b for each vertex of a) whose nearest neighbours are those of
/// the stacked real blocks.
///
/// `coefficients`: from [`coefficient_blocks`]; `primal`: blocks with n_b /
/// n_a rows (used as they are); `phi_b` n_b x k, `phi_a` n_a x k.
pub(crate) fn reduced_embeddings(
    coefficients: &[EmbeddingBlock],
    primal: &[EmbeddingBlock],
    phi_b: ArrayView2<'_, f64>,
    phi_a: ArrayView2<'_, f64>,
) -> Result<QueryEmbedding, MatchError> {
    let k = phi_b.ncols();
    let (n_b, n_a) = (phi_b.nrows(), phi_a.nrows());
    let (p_b, p_a) = if primal.is_empty() {
        (Array2::zeros((n_b, 0)), Array2::zeros((n_a, 0)))
    } else {
        stack_blocks(primal)?
    };
    check_rows(&p_b, &p_a, n_b, n_a)?;
    if coefficients.is_empty() {
        return Ok(QueryEmbedding {
            emb_b: p_b,
            emb_a: p_a,
            stacked: true,
        });
    }
    let (m_b, m_a) = stack_blocks(coefficients)?;
    if m_b.nrows() != k || phi_a.ncols() != k {
        return Err(MatchError::InvalidArgument(format!(
            "coefficient blocks have {} rows but the bases {k} and {} columns",
            m_b.nrows(),
            phi_a.ncols()
        )));
    }
    let width = m_b.ncols();
    if width <= k {
        let e_b = basis_times(phi_b, m_b.view());
        let e_a = basis_times(phi_a, m_a.view());
        return Ok(QueryEmbedding {
            emb_b: concatenate(Axis(1), &[e_b.view(), p_b.view()]).expect("equal rows"),
            emb_a: concatenate(Axis(1), &[e_a.view(), p_a.view()]).expect("equal rows"),
            stacked: true,
        });
    }
    // M_b^T = Q R (thin QR: Q D x k, R k x k), so M_b M_b^T = R^T R and
    // M_a M_b^T = (M_a Q) R.
    let qr = faer_view(&m_b.t()).qr();
    let q = qr.compute_thin_Q();
    let r = qr.thin_R();
    let right = Array2::from_shape_fn((k, k), |(i, j)| r[(j, i)]);
    let left = matmul_nn(m_a.view(), to_ndarray(q.as_ref()).view());
    if !right.iter().chain(left.iter()).all(|v| v.is_finite()) {
        return Err(MatchError::Spectral(fm_spectral::SpectralError::Numerical(
            "the QR factorization of the embedding coefficients is not finite".into(),
        )));
    }
    // Both embeddings are written in place, row-major, columns
    // [spectral (k), primal]: no intermediate n-sized copies.
    let primal_width = p_b.ncols();
    let width = k + primal_width;
    let mut emb_b = Array2::<f64>::zeros((n_b, width));
    let mut emb_a = Array2::<f64>::zeros((n_a, width));
    matmul_into(&mut emb_b, phi_b, right.view());
    matmul_into(&mut emb_a, phi_a, left.view());
    if primal_width > 0 {
        for (mut row, primal) in emb_b.rows_mut().into_iter().zip(p_b.rows()) {
            row.slice_mut(ndarray::s![k..]).assign(&primal);
        }
        for (mut row, primal) in emb_a.rows_mut().into_iter().zip(p_a.rows()) {
            row.slice_mut(ndarray::s![k..]).assign(&primal);
        }
    }
    Ok(QueryEmbedding {
        emb_b,
        emb_a,
        stacked: false,
    })
}

/// `out[:, ..b.ncols()] = a b` for a row-major `out` with at least
/// `b.ncols()` columns (the others untouched), written in place.
fn matmul_into(out: &mut Array2<f64>, a: ArrayView2<'_, f64>, b: ArrayView2<'_, f64>) {
    let (rows, width) = out.dim();
    let cols = b.ncols();
    debug_assert!(cols <= width && a.nrows() == rows && out.is_standard_layout());
    let slice = out.as_slice_mut().expect("a fresh standard-layout array");
    if rows == 0 || cols == 0 {
        return;
    }
    // (faer 0.24's `from_row_major_slice_with_stride_mut` builds the
    // column-major view instead: go through the transpose.)
    let target = faer::MatMut::from_column_major_slice_with_stride_mut(slice, cols, rows, width)
        .transpose_mut();
    matmul(
        target,
        Accum::Replace,
        faer_view(&a),
        faer_view(&b),
        1.0,
        Par::Seq,
    );
}

/// The energy of each coefficient block at `p2p_ab` (n_a entries) read from
/// a stacked [`QueryEmbedding`] (its first columns are the blocks, weights
/// applied), by name. Same values as [`block_energies`].
pub(crate) fn stacked_block_energies(
    coefficients: &[EmbeddingBlock],
    embedding: &QueryEmbedding,
    p2p_ab: &[usize],
) -> Vec<(&'static str, f64)> {
    let mut start = 0;
    coefficients
        .iter()
        .map(|b| {
            let cols = start..start + b.emb_1.ncols();
            start = cols.end;
            let e_b = embedding.emb_b.slice(ndarray::s![.., cols.clone()]);
            let e_a = embedding.emb_a.slice(ndarray::s![.., cols]);
            let energy = e_a
                .rows()
                .into_iter()
                .zip(p2p_ab)
                .map(|(q, &i)| {
                    q.iter()
                        .zip(e_b.row(i).iter())
                        .map(|(x, y)| (x - y) * (x - y))
                        .sum::<f64>()
                })
                .sum();
            (b.name, energy)
        })
        .collect()
}

/// `phi^T phi` (k x k) of a basis (n x k), the Euclidean Gram matrix that
/// [`block_energies`] takes for the query side: it depends on k only, not
/// on the maps.
pub(crate) fn euclidean_gram(phi: ArrayView2<'_, f64>) -> Array2<f64> {
    matmul_tn(phi, phi)
}

/// The energy `weight * sum_j ||Phi_a[j] M_a - Phi_b[p2p_ab[j]] M_b||^2` of
/// each coefficient block, by name, from the k x k Gram matrices of
/// `[Phi_a, Phi_b[p2p_ab]]` (as `fm_energies::spectral::block_energy` of the
/// real block, up to rounding). `p2p_ab` has n_a entries below n_b;
/// `gram_a` is [`euclidean_gram`] of `phi_a`.
///
/// `Phi_b[p2p]^T Phi_b[p2p] = Phi_b^T diag(hits) Phi_b` is formed from the
/// vertices of b that the map hits, each once
/// (`fm_spectral::maps::pull_back_gram`), so the work is about `2 n k^2`
/// multiply-adds for the cross term and at most that for the b term.
pub(crate) fn block_energies(
    coefficients: &[EmbeddingBlock],
    phi_b: ArrayView2<'_, f64>,
    phi_a: ArrayView2<'_, f64>,
    gram_a: ArrayView2<'_, f64>,
    p2p_ab: &[usize],
) -> Result<Vec<(&'static str, f64)>, MatchError> {
    if coefficients.is_empty() {
        return Ok(Vec::new());
    }
    let pulled = pull_back_p2p(p2p_ab, phi_b)?;
    let s_ab = matmul_tn(phi_a, pulled.view());
    let s_bb = pull_back_gram(p2p_ab, phi_b, &vec![1.0; p2p_ab.len()])?;
    let inner = |x: &Array2<f64>, s: ArrayView2<'_, f64>| (x * &s).sum();
    Ok(coefficients
        .iter()
        .map(|b| {
            let (m_b, m_a) = (&b.emb_1, &b.emb_2);
            let aa = inner(&m_a.dot(&m_a.t()), gram_a);
            let bb = inner(&m_b.dot(&m_b.t()), s_bb.view());
            let ab = inner(&m_a.dot(&m_b.t()), s_ab.view());
            (b.name, (b.weight * (aa + bb - 2.0 * ab)).max(0.0))
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use fm_energies::spectral::block_energy;
    use fm_spectral::knn::nearest_neighbors;

    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        }
        fn matrix(&mut self, r: usize, c: usize) -> Array2<f64> {
            Array2::from_shape_fn((r, c), |_| self.next())
        }
    }

    fn terms() -> SpectralTerms {
        SpectralTerms {
            couple: 0.7,
            orth_couple: 0.3,
            bijective: 1.1,
            conformal: 0.2,
            descriptor: 0.0,
            normalize_terms: true,
            global_reweight: 0.5,
        }
    }

    #[test]
    fn coefficients_reproduce_the_real_blocks() {
        let mut rng = Lcg(3);
        let (n_b, n_a, k) = (60, 50, 6);
        let (phi_b, phi_a) = (rng.matrix(n_b, k), rng.matrix(n_a, k));
        let (c_ba, c_ab) = (rng.matrix(k, k), rng.matrix(k, k));
        let evals: Vec<f64> = (0..k).map(|i| i as f64).collect();
        let real = spectral_blocks_21(
            &terms(),
            phi_b.view(),
            phi_a.view(),
            &evals,
            &evals,
            c_ba.view(),
            c_ab.view(),
            None,
        )
        .unwrap();
        let coeffs =
            coefficient_blocks(&terms(), k, &evals, &evals, c_ba.view(), c_ab.view()).unwrap();
        assert_eq!(real.len(), 4);
        assert_eq!(real.len(), coeffs.len());
        let p2p: Vec<usize> = (0..n_a).map(|j| (j * 7) % n_b).collect();
        let gram_a = euclidean_gram(phi_a.view());
        let energies =
            block_energies(&coeffs, phi_b.view(), phi_a.view(), gram_a.view(), &p2p).unwrap();
        for ((r, c), (name, e)) in real.iter().zip(&coeffs).zip(&energies) {
            assert_eq!((r.name, r.weight), (c.name, c.weight));
            assert_eq!(r.name, *name);
            let d1 = &r.emb_1 - &phi_b.dot(&c.emb_1);
            let d2 = &r.emb_2 - &phi_a.dot(&c.emb_2);
            assert!(
                d1.iter().chain(d2.iter()).all(|v| v.abs() < 1e-12),
                "{}",
                r.name
            );
            let direct = block_energy(r, &p2p);
            assert!(
                (direct - e).abs() <= 1e-9 * direct.max(1.0),
                "{name}: {direct} vs {e}"
            );
        }
    }

    #[test]
    fn the_reduced_embedding_has_the_same_nearest_neighbours() {
        let mut rng = Lcg(42);
        let (n_b, n_a, k) = (400, 350, 12);
        let (phi_b, phi_a) = (rng.matrix(n_b, k), rng.matrix(n_a, k));
        let (c_ba, c_ab) = (rng.matrix(k, k), rng.matrix(k, k));
        let evals: Vec<f64> = (0..k).map(|i| 0.5 * i as f64).collect();
        let real = spectral_blocks_21(
            &terms(),
            phi_b.view(),
            phi_a.view(),
            &evals,
            &evals,
            c_ba.view(),
            c_ab.view(),
            None,
        )
        .unwrap();
        let coeffs =
            coefficient_blocks(&terms(), k, &evals, &evals, c_ba.view(), c_ab.view()).unwrap();
        let primal = [EmbeddingBlock {
            name: "primal_coupling",
            emb_1: rng.matrix(n_b, 3),
            emb_2: rng.matrix(n_a, 3),
            weight: 0.05,
        }];
        for primal in [&primal[..], &[][..]] {
            let all: Vec<EmbeddingBlock> = real.iter().chain(primal).cloned().collect();
            let (full_b, full_a) = stack_blocks(&all).unwrap();
            let expected = nearest_neighbors(full_b.view(), full_a.view()).unwrap();
            let reduced = reduced_embeddings(&coeffs, primal, phi_b.view(), phi_a.view()).unwrap();
            assert!(!reduced.stacked);
            let (red_b, red_a) = (reduced.emb_b, reduced.emb_a);
            assert_eq!(red_b.ncols(), k + 3 * primal.len());
            assert_eq!(
                nearest_neighbors(red_b.view(), red_a.view()).unwrap(),
                expected
            );
            // Distances differ from the originals by a constant per query row.
            for j in [0, 17, 200] {
                let d = |eb: &Array2<f64>, ea: &Array2<f64>, i: usize| {
                    let diff = &ea.row(j) - &eb.row(i);
                    diff.dot(&diff)
                };
                let offset = d(&red_b, &red_a, 0) - d(&full_b, &full_a, 0);
                for i in [1, 50, 399] {
                    let o = d(&red_b, &red_a, i) - d(&full_b, &full_a, i);
                    assert!((o - offset).abs() < 1e-9 * offset.abs().max(1.0));
                }
            }
        }
    }

    #[test]
    fn narrow_spectral_blocks_are_used_as_they_are() {
        let mut rng = Lcg(7);
        let (phi_b, phi_a) = (rng.matrix(50, 5), rng.matrix(40, 5));
        let c = rng.matrix(5, 5);
        let zoomout = SpectralTerms {
            couple: 0.0,
            orth_couple: 1.0,
            bijective: 0.0,
            conformal: 0.0,
            descriptor: 0.0,
            normalize_terms: false,
            global_reweight: 1.0,
        };
        let evals = [0.0; 5];
        let coeffs = coefficient_blocks(&zoomout, 5, &evals, &evals, c.view(), c.view()).unwrap();
        let e = reduced_embeddings(&coeffs, &[], phi_b.view(), phi_a.view()).unwrap();
        assert!(e.stacked);
        let p2p: Vec<usize> = (0..40).map(|j| (j * 3) % 50).collect();
        let direct = stacked_block_energies(&coeffs, &e, &p2p);
        let gram_a = euclidean_gram(phi_a.view());
        let gram =
            block_energies(&coeffs, phi_b.view(), phi_a.view(), gram_a.view(), &p2p).unwrap();
        assert!((direct[0].1 - gram[0].1).abs() <= 1e-9 * gram[0].1);
        let (b, a) = (e.emb_b, e.emb_a);
        let real = spectral_blocks_21(
            &zoomout,
            phi_b.view(),
            phi_a.view(),
            &evals,
            &evals,
            c.view(),
            c.view(),
            None,
        )
        .unwrap();
        let (sb, sa) = stack_blocks(&real).unwrap();
        assert!((&b - &sb)
            .iter()
            .chain((&a - &sa).iter())
            .all(|v| v.abs() < 1e-12));
    }
}
