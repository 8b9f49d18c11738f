//! The nearest-neighbour embedding of a pointwise update, built from the
//! spectral blocks' coefficients instead of the blocks themselves.
//!
//! Everything here is written for the update of `p2p_21` (S2 the domain,
//! whose rows query; S1 the image, whose rows are searched), as
//! `fm_energies::spectral::spectral_blocks_21`; the update of `p2p_12`
//! passes the shapes with their roles swapped.
//!
//! Every spectral block of docs/algorithm.md section 2 is a basis times a small
//! matrix: `emb_1 = Phi_1 M_1`, `emb_2 = Phi_2 M_2` (Phi n x k, M k x w).
//! `fm_energies::spectral::spectral_blocks_21` is linear in the bases, so
//! calling it with identity "bases" (k x k) returns exactly the coefficient
//! matrices M with their weights ([`coefficient_blocks`]); nothing n-sized is
//! materialized per block.
//!
//! With `M_1`, `M_2` the weighted stack (k x D; D up to 3k with coupling +
//! orthogonal coupling + bijectivity), the query for row j of `emb_2`
//! minimizes over i `|emb_1[i]|^2 - 2 <emb_2[j], emb_1[i]>`, with
//! `|emb_1[i]|^2 = phi_1[i] M_1 M_1^T phi_1[i]^T` and the inner product
//! `phi_2[j] M_2 M_1^T phi_1[i]^T`. Factor `M_1^T = Q R` (thin QR: Q D x k
//! with orthonormal columns, R k x k) and query with
//!
//! - `v_i = [phi_1[i] R^T, primal_1[i]]`,
//! - `u_j = [phi_2[j] M_2 Q, primal_2[j]]`:
//!
//! `|v_i|^2 = phi_1[i] R^T R phi_1[i]^T` is the original norm and
//! `<u_j, v_i> = phi_2[j] M_2 Q R phi_1[i]^T` the original inner product, so
//! `|u_j - v_i|^2` is the original squared distance plus a constant of j
//! (u_j is the query projected onto the span of S1's embedding): the same
//! nearest neighbours with k + (primal width) columns instead of D +
//! (primal width), so the query, which dominates the run time, gets up to 3x
//! cheaper. The argmin is the same in exact arithmetic; rounding can only
//! matter for rows whose two best candidates tie to ~1e-13 relative. When
//! D <= k (ZoomOut) the embedding is `[Phi_1 M_1, primal]` itself.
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

/// The spectral blocks of the update of `p2p_21` as coefficient matrices:
/// each block's `emb_1` is `M_1` (k x w) and `emb_2` is `M_2` (k x w) such
/// that the real block is `(Phi_1 M_1, Phi_2 M_2)` with the same weight.
///
/// Arguments as `spectral_blocks_21`: `c_12` (k x k, from `p2p_21`),
/// `c_21`, eigenvalues (k each).
pub(crate) fn coefficient_blocks(
    terms: &SpectralTerms,
    k: usize,
    evals_1: &[f64],
    evals_2: &[f64],
    c_12: ArrayView2<'_, f64>,
    c_21: ArrayView2<'_, f64>,
) -> Result<Vec<EmbeddingBlock>, MatchError> {
    let identity = Array2::<f64>::eye(k);
    Ok(spectral_blocks_21(
        terms,
        (identity.view(), identity.view()),
        (evals_1, evals_2),
        (c_12, c_21),
        None,
    )?)
}

fn check_rows(
    primal_1: &Array2<f64>,
    primal_2: &Array2<f64>,
    n_1: usize,
    n_2: usize,
) -> Result<(), MatchError> {
    if primal_1.nrows() != n_1 || primal_2.nrows() != n_2 {
        return Err(MatchError::InvalidArgument(format!(
            "the primal blocks have {} and {} rows but the bases {n_1} and {n_2}",
            primal_1.nrows(),
            primal_2.nrows()
        )));
    }
    Ok(())
}

/// The query embedding of one pointwise update.
pub(crate) struct QueryEmbedding {
    /// n_1 rows (the searched shape).
    pub emb_1: Array2<f64>,
    /// n_2 rows (the queries).
    pub emb_2: Array2<f64>,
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

/// The embeddings (n_1 and n_2 rows) for updating `p2p_21` (n_2 entries, a
/// vertex of S1 for each vertex of S2) whose nearest neighbours are those of
/// the stacked real blocks.
///
/// `coefficients`: from [`coefficient_blocks`]; `primal`: blocks with n_1 /
/// n_2 rows (used as they are); `phi_1` n_1 x k, `phi_2` n_2 x k.
pub(crate) fn reduced_embeddings(
    coefficients: &[EmbeddingBlock],
    primal: &[EmbeddingBlock],
    phi_1: ArrayView2<'_, f64>,
    phi_2: ArrayView2<'_, f64>,
) -> Result<QueryEmbedding, MatchError> {
    let k = phi_1.ncols();
    let (n_1, n_2) = (phi_1.nrows(), phi_2.nrows());
    let (p_1, p_2) = if primal.is_empty() {
        (Array2::zeros((n_1, 0)), Array2::zeros((n_2, 0)))
    } else {
        stack_blocks(primal)?
    };
    check_rows(&p_1, &p_2, n_1, n_2)?;
    if coefficients.is_empty() {
        return Ok(QueryEmbedding {
            emb_1: p_1,
            emb_2: p_2,
            stacked: true,
        });
    }
    let (m_1, m_2) = stack_blocks(coefficients)?;
    if m_1.nrows() != k || phi_2.ncols() != k {
        return Err(MatchError::InvalidArgument(format!(
            "coefficient blocks have {} rows but the bases {k} and {} columns",
            m_1.nrows(),
            phi_2.ncols()
        )));
    }
    let width = m_1.ncols();
    if width <= k {
        let e_1 = basis_times(phi_1, m_1.view());
        let e_2 = basis_times(phi_2, m_2.view());
        return Ok(QueryEmbedding {
            emb_1: concatenate(Axis(1), &[e_1.view(), p_1.view()]).expect("equal rows"),
            emb_2: concatenate(Axis(1), &[e_2.view(), p_2.view()]).expect("equal rows"),
            stacked: true,
        });
    }
    // M_1^T = Q R (thin QR: Q D x k, R k x k), so M_1 M_1^T = R^T R and
    // M_2 M_1^T = (M_2 Q) R.
    let qr = faer_view(&m_1.t()).qr();
    let q = qr.compute_thin_Q();
    let r = qr.thin_R();
    let right = Array2::from_shape_fn((k, k), |(i, j)| r[(j, i)]);
    let left = matmul_nn(m_2.view(), to_ndarray(q.as_ref()).view());
    if !right.iter().chain(left.iter()).all(|v| v.is_finite()) {
        return Err(MatchError::Spectral(fm_spectral::SpectralError::Numerical(
            "the QR factorization of the embedding coefficients is not finite".into(),
        )));
    }
    // Both embeddings are written in place, row-major, columns
    // [spectral (k), primal]: no intermediate n-sized copies.
    let primal_width = p_1.ncols();
    let width = k + primal_width;
    let mut emb_1 = Array2::<f64>::zeros((n_1, width));
    let mut emb_2 = Array2::<f64>::zeros((n_2, width));
    matmul_into(&mut emb_1, phi_1, right.view());
    matmul_into(&mut emb_2, phi_2, left.view());
    if primal_width > 0 {
        for (mut row, primal) in emb_1.rows_mut().into_iter().zip(p_1.rows()) {
            row.slice_mut(ndarray::s![k..]).assign(&primal);
        }
        for (mut row, primal) in emb_2.rows_mut().into_iter().zip(p_2.rows()) {
            row.slice_mut(ndarray::s![k..]).assign(&primal);
        }
    }
    Ok(QueryEmbedding {
        emb_1,
        emb_2,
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

/// The energy of each coefficient block at `p2p_21` (n_2 entries) read from
/// a stacked [`QueryEmbedding`] (its first columns are the blocks, weights
/// applied), by name. Same values as [`block_energies`].
pub(crate) fn stacked_block_energies(
    coefficients: &[EmbeddingBlock],
    embedding: &QueryEmbedding,
    p2p_21: &[usize],
) -> Vec<(&'static str, f64)> {
    let mut start = 0;
    coefficients
        .iter()
        .map(|b| {
            let cols = start..start + b.emb_1.ncols();
            start = cols.end;
            let e_1 = embedding.emb_1.slice(ndarray::s![.., cols.clone()]);
            let e_2 = embedding.emb_2.slice(ndarray::s![.., cols]);
            let energy = e_2
                .rows()
                .into_iter()
                .zip(p2p_21)
                .map(|(q, &i)| {
                    q.iter()
                        .zip(e_1.row(i).iter())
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

/// The energy `weight * sum_j ||Phi_2[j] M_2 - Phi_1[p2p_21[j]] M_1||^2` of
/// each coefficient block, by name, from the k x k Gram matrices of
/// `[Phi_2, Phi_1[p2p_21]]` (as `fm_energies::spectral::block_energy` of the
/// real block, up to rounding). `p2p_21` has n_2 entries below n_1;
/// `gram_2` is [`euclidean_gram`] of `phi_2`.
///
/// `Phi_1[p2p]^T Phi_1[p2p] = Phi_1^T diag(hits) Phi_1` is formed from the
/// vertices of S1 that the map hits, each once
/// (`fm_spectral::maps::pull_back_gram`), so the work is about `2 n k^2`
/// multiply-adds for the cross term and at most that for the S1 term.
pub(crate) fn block_energies(
    coefficients: &[EmbeddingBlock],
    phi_1: ArrayView2<'_, f64>,
    phi_2: ArrayView2<'_, f64>,
    gram_2: ArrayView2<'_, f64>,
    p2p_21: &[usize],
) -> Result<Vec<(&'static str, f64)>, MatchError> {
    if coefficients.is_empty() {
        return Ok(Vec::new());
    }
    let pulled = pull_back_p2p(p2p_21, phi_1)?;
    let s_21 = matmul_tn(phi_2, pulled.view());
    let s_11 = pull_back_gram(p2p_21, phi_1, &vec![1.0; p2p_21.len()])?;
    let inner = |x: &Array2<f64>, s: ArrayView2<'_, f64>| (x * &s).sum();
    Ok(coefficients
        .iter()
        .map(|b| {
            let (m_1, m_2) = (&b.emb_1, &b.emb_2);
            let t22 = inner(&m_2.dot(&m_2.t()), gram_2);
            let t11 = inner(&m_1.dot(&m_1.t()), s_11.view());
            let t21 = inner(&m_2.dot(&m_1.t()), s_21.view());
            (b.name, (b.weight * (t22 + t11 - 2.0 * t21)).max(0.0))
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use fm_energies::spectral::block_energy;
    use fm_spectral::knn::nearest_neighbors;

    use fm_mesh::rng::SplitMix64 as Rng;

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

    /// Random bases `phi_1` (n_1 x k) and `phi_2` (n_2 x k), maps `c_12`
    /// and `c_21` (k x k) and eigenvalues `eval_step * i`; returns the bases
    /// and the spectral blocks of [`terms`] for them, real
    /// (`spectral_blocks_21`) and as coefficients (`coefficient_blocks`).
    fn random_blocks(
        rng: &mut Rng,
        (n_1, n_2, k): (usize, usize, usize),
        eval_step: f64,
    ) -> (
        Array2<f64>,
        Array2<f64>,
        Vec<EmbeddingBlock>,
        Vec<EmbeddingBlock>,
    ) {
        let (phi_1, phi_2) = (rng.matrix(n_1, k), rng.matrix(n_2, k));
        let (c_12, c_21) = (rng.matrix(k, k), rng.matrix(k, k));
        let evals: Vec<f64> = (0..k).map(|i| eval_step * i as f64).collect();
        let real = spectral_blocks_21(
            &terms(),
            (phi_1.view(), phi_2.view()),
            (&evals, &evals),
            (c_12.view(), c_21.view()),
            None,
        )
        .unwrap();
        let coeffs =
            coefficient_blocks(&terms(), k, &evals, &evals, c_12.view(), c_21.view()).unwrap();
        (phi_1, phi_2, real, coeffs)
    }

    #[test]
    fn coefficients_reproduce_the_real_blocks() {
        let (n_1, n_2, k) = (60, 50, 6);
        let (phi_1, phi_2, real, coeffs) = random_blocks(&mut Rng::new(3), (n_1, n_2, k), 1.0);
        assert_eq!(real.len(), 4);
        assert_eq!(real.len(), coeffs.len());
        let p2p: Vec<usize> = (0..n_2).map(|j| (j * 7) % n_1).collect();
        let gram_2 = euclidean_gram(phi_2.view());
        let energies =
            block_energies(&coeffs, phi_1.view(), phi_2.view(), gram_2.view(), &p2p).unwrap();
        for ((r, c), (name, e)) in real.iter().zip(&coeffs).zip(&energies) {
            assert_eq!((r.name, r.weight), (c.name, c.weight));
            assert_eq!(r.name, *name);
            let d1 = &r.emb_1 - &phi_1.dot(&c.emb_1);
            let d2 = &r.emb_2 - &phi_2.dot(&c.emb_2);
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
        let mut rng = Rng::new(42);
        let (n_1, n_2, k) = (400, 350, 12);
        let (phi_1, phi_2, real, coeffs) = random_blocks(&mut rng, (n_1, n_2, k), 0.5);
        let primal = [EmbeddingBlock {
            name: "primal_coupling",
            emb_1: rng.matrix(n_1, 3),
            emb_2: rng.matrix(n_2, 3),
            weight: 0.05,
        }];
        for primal in [&primal[..], &[][..]] {
            let all: Vec<EmbeddingBlock> = real.iter().chain(primal).cloned().collect();
            let (full_b, full_a) = stack_blocks(&all).unwrap();
            let expected = nearest_neighbors(full_b.view(), full_a.view()).unwrap();
            let reduced = reduced_embeddings(&coeffs, primal, phi_1.view(), phi_2.view()).unwrap();
            assert!(!reduced.stacked);
            let (red_b, red_a) = (reduced.emb_1, reduced.emb_2);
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
        let mut rng = Rng::new(7);
        let (phi_1, phi_2) = (rng.matrix(50, 5), rng.matrix(40, 5));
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
        let e = reduced_embeddings(&coeffs, &[], phi_1.view(), phi_2.view()).unwrap();
        assert!(e.stacked);
        let p2p: Vec<usize> = (0..40).map(|j| (j * 3) % 50).collect();
        let direct = stacked_block_energies(&coeffs, &e, &p2p);
        let gram_2 = euclidean_gram(phi_2.view());
        let gram =
            block_energies(&coeffs, phi_1.view(), phi_2.view(), gram_2.view(), &p2p).unwrap();
        assert!((direct[0].1 - gram[0].1).abs() <= 1e-9 * gram[0].1);
        let (b, a) = (e.emb_1, e.emb_2);
        let real = spectral_blocks_21(
            &zoomout,
            (phi_1.view(), phi_2.view()),
            (&evals, &evals),
            (c.view(), c.view()),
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
