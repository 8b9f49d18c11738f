//! A narrower embedding with the same nearest neighbours as the stacked
//! blocks of a pointwise update.
//!
//! Every spectral block of ALGORITHM.md section 2 is a basis times a small
//! matrix: `emb_b = Phi_b M_b`, `emb_a = Phi_a M_a` (Phi n x k, M k x D,
//! D up to 3k with coupling + orthogonal coupling + bijectivity). The
//! nearest-neighbour query for row j of `emb_a` minimizes over i
//! `|emb_b[i]|^2 - 2 <emb_a[j], emb_b[i]>`, and the inner product is
//! `phi_a[j] K phi_b[i]^T` with `K = M_a M_b^T` (k x k). Factor
//! `K = (U S^1/2)(V S^1/2)^T` (SVD) and write
//!
//! - `v_i = [phi_b[i] V S^1/2, primal_b[i], t_i]`,
//! - `u_j = [phi_a[j] U S^1/2, primal_a[j], 0]`,
//!
//! with `t_i = sqrt(|emb_b[i]|^2 - |phi_b[i] V S^1/2|^2 + r)` (r >= 0 makes
//! every radicand nonnegative). Then `|u_j - v_i|^2` equals the original
//! squared distance plus a constant of j, so the nearest neighbours agree,
//! with k + 1 + (primal width) columns instead of D + (primal width): the
//! query, which dominates the run time, gets up to 3x cheaper. The argmin is
//! the same in exact arithmetic; rounding can only matter for rows whose two
//! best candidates tie to ~1e-13 relative.
//!
//! Not used for the precise (vertex-to-point) projection: `t` is not linear
//! on triangles.

use crate::MatchError;
use faer::linalg::matmul::matmul;
use faer::{Accum, Par};
use fm_energies::spectral::{stack_blocks, EmbeddingBlock};
use fm_mesh::linalg::{faer_view, to_ndarray};
use ndarray::{concatenate, s, Array2, ArrayView2, Axis};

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

/// `Phi^T A E` (k x D): the coefficients of E's columns in the basis.
fn coefficients(phi: ArrayView2<'_, f64>, mass: &[f64], e: ArrayView2<'_, f64>) -> Array2<f64> {
    let mut weighted = e.to_owned();
    for (mut row, &a) in weighted.rows_mut().into_iter().zip(mass) {
        row *= a;
    }
    let mut out = faer::Mat::<f64>::zeros(phi.ncols(), e.ncols());
    matmul(
        out.as_mut(),
        Accum::Replace,
        faer_view(&phi).transpose(),
        faer_view(&weighted.view()),
        1.0,
        Par::Seq,
    );
    to_ndarray(out.as_ref())
}

/// The embeddings `(emb_b, emb_a)` (n_b and n_a rows) for updating
/// `p2p_ab` (n_a entries, a vertex of b for each vertex of a) whose nearest
/// neighbours are those of `stack_blocks(spectral ++ primal)`.
///
/// `spectral`: blocks whose `emb_1` (n_b rows) lies in the span of `phi_b`
/// (n_b x k, A_b-orthonormal, `mass_b`) and whose `emb_2` (n_a rows) lies in
/// the span of `phi_a` (n_a x k, `mass_a`); `primal`: any other blocks.
pub(crate) fn reduced_embeddings(
    spectral: &[EmbeddingBlock],
    primal: &[EmbeddingBlock],
    phi_b: ArrayView2<'_, f64>,
    mass_b: &[f64],
    phi_a: ArrayView2<'_, f64>,
    mass_a: &[f64],
) -> Result<(Array2<f64>, Array2<f64>), MatchError> {
    let k = phi_b.ncols().min(phi_a.ncols());
    let width: usize = spectral.iter().map(|b| b.emb_1.ncols()).sum();
    if spectral.is_empty() || width <= k + 1 {
        let all: Vec<EmbeddingBlock> = spectral.iter().chain(primal).cloned().collect();
        return Ok(stack_blocks(&all)?);
    }
    let (e_b, e_a) = stack_blocks(spectral)?;
    let m_b = coefficients(phi_b, mass_b, e_b.view());
    let m_a = coefficients(phi_a, mass_a, e_a.view());
    let cross = matmul_nn(m_a.view(), m_b.t());
    let svd = faer_view(&cross.view()).thin_svd().map_err(|e| {
        MatchError::Spectral(fm_spectral::SpectralError::Numerical(format!(
            "the SVD of the {k} x {k} embedding cross matrix failed ({e:?})"
        )))
    })?;
    let sqrt_s: Vec<f64> = (0..k).map(|i| svd.S()[i].max(0.0).sqrt()).collect();
    let left = Array2::from_shape_fn((k, k), |(i, j)| svd.U()[(i, j)] * sqrt_s[j]);
    let right = Array2::from_shape_fn((k, k), |(i, j)| svd.V()[(i, j)] * sqrt_s[j]);
    let u = matmul_nn(phi_a.slice(s![.., ..k]), left.view());
    let v = matmul_nn(phi_b.slice(s![.., ..k]), right.view());
    let sq = |m: &Array2<f64>| -> Vec<f64> { m.rows().into_iter().map(|r| r.dot(&r)).collect() };
    let (full_sq, v_sq) = (sq(&e_b), sq(&v));
    let shift = full_sq
        .iter()
        .zip(&v_sq)
        .map(|(f, v)| v - f)
        .fold(0.0f64, f64::max);
    let t = Array2::from_shape_fn((v.nrows(), 1), |(i, _)| {
        (full_sq[i] - v_sq[i] + shift).max(0.0).sqrt()
    });
    let zero = Array2::<f64>::zeros((u.nrows(), 1));
    let (p_b, p_a) = if primal.is_empty() {
        (Array2::zeros((v.nrows(), 0)), Array2::zeros((u.nrows(), 0)))
    } else {
        stack_blocks(primal)?
    };
    if p_b.nrows() != v.nrows() || p_a.nrows() != u.nrows() {
        return Err(MatchError::InvalidArgument(format!(
            "the primal blocks have {} and {} rows but the spectral ones {} and {}",
            p_b.nrows(),
            p_a.nrows(),
            v.nrows(),
            u.nrows()
        )));
    }
    let emb_b =
        concatenate(Axis(1), &[v.view(), p_b.view(), t.view()]).expect("equal row counts checked");
    let emb_a = concatenate(Axis(1), &[u.view(), p_a.view(), zero.view()])
        .expect("equal row counts checked");
    Ok((emb_b, emb_a))
}

#[cfg(test)]
mod tests {
    use super::*;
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

    /// An A-orthonormal basis (n x k) for a random positive mass.
    fn basis(rng: &mut Lcg, n: usize, k: usize) -> (Array2<f64>, Vec<f64>) {
        let mass: Vec<f64> = (0..n)
            .map(|_| 0.5 + rng.next())
            .map(|m| m / n as f64)
            .collect();
        let raw = rng.matrix(n, k);
        // Orthonormalize sqrt(A) raw, then undo the scaling.
        let mut scaled = raw.clone();
        for (mut row, &a) in scaled.rows_mut().into_iter().zip(&mass) {
            row *= a.sqrt();
        }
        let qr = faer_view(&scaled.view()).qr();
        let q = to_ndarray(qr.compute_thin_Q().as_ref());
        let mut phi = q;
        for (mut row, &a) in phi.rows_mut().into_iter().zip(&mass) {
            row /= a.sqrt();
        }
        (phi, mass)
    }

    #[test]
    fn the_reduced_embedding_has_the_same_nearest_neighbours() {
        let mut rng = Lcg(42);
        let (n_b, n_a, k) = (400, 350, 12);
        let (phi_b, mass_b) = basis(&mut rng, n_b, k);
        let (phi_a, mass_a) = basis(&mut rng, n_a, k);
        let c_ba = rng.matrix(k, k);
        let c_ab = rng.matrix(k, k);
        let block = |name, emb_1: Array2<f64>, emb_2: Array2<f64>, weight| EmbeddingBlock {
            name,
            emb_1,
            emb_2,
            weight,
        };
        let spectral = vec![
            block("orth_coupling", phi_b.dot(&c_ba.t()), phi_a.clone(), 0.3),
            block("coupling", phi_b.clone(), phi_a.dot(&c_ba), 0.7),
            block("bijectivity", phi_b.dot(&c_ab), phi_a.clone(), 1.1),
        ];
        let primal = vec![block(
            "primal_coupling",
            rng.matrix(n_b, 3),
            rng.matrix(n_a, 3),
            0.4,
        )];
        let all: Vec<EmbeddingBlock> = spectral.iter().chain(&primal).cloned().collect();
        let (full_b, full_a) = stack_blocks(&all).unwrap();
        let expected = nearest_neighbors(full_b.view(), full_a.view()).unwrap();
        for primal in [&primal[..], &[][..]] {
            let (red_b, red_a) = reduced_embeddings(
                &spectral,
                primal,
                phi_b.view(),
                &mass_b,
                phi_a.view(),
                &mass_a,
            )
            .unwrap();
            assert_eq!(red_b.ncols(), k + 1 + 3 * primal.len());
            let got = nearest_neighbors(red_b.view(), red_a.view()).unwrap();
            if primal.is_empty() {
                let spec_only = stack_blocks(&spectral).unwrap();
                let want = nearest_neighbors(spec_only.0.view(), spec_only.1.view()).unwrap();
                assert_eq!(got, want);
            } else {
                assert_eq!(got, expected);
            }
        }
        // Distances differ from the originals by a constant per query row.
        let (red_b, red_a) = reduced_embeddings(
            &spectral,
            &primal,
            phi_b.view(),
            &mass_b,
            phi_a.view(),
            &mass_a,
        )
        .unwrap();
        for j in [0, 17, 200] {
            let d = |eb: &Array2<f64>, ea: &Array2<f64>, i: usize| {
                let diff = &ea.row(j) - &eb.row(i);
                diff.dot(&diff)
            };
            let offset = d(&red_b, &red_a, 0) - d(&full_b, &full_a, 0);
            for i in [1, 50, 399] {
                let o = d(&red_b, &red_a, i) - d(&full_b, &full_a, i);
                assert!(
                    (o - offset).abs() < 1e-9 * offset.abs().max(1.0),
                    "{o} vs {offset}"
                );
            }
        }
    }

    #[test]
    fn narrow_spectral_blocks_are_stacked_as_they_are() {
        let mut rng = Lcg(7);
        let (phi_b, mass_b) = basis(&mut rng, 50, 5);
        let (phi_a, mass_a) = basis(&mut rng, 40, 5);
        let c = rng.matrix(5, 5);
        let spectral = vec![EmbeddingBlock {
            name: "orth_coupling",
            emb_1: phi_b.dot(&c.t()),
            emb_2: phi_a.clone(),
            weight: 2.0,
        }];
        let (b, a) =
            reduced_embeddings(&spectral, &[], phi_b.view(), &mass_b, phi_a.view(), &mass_a)
                .unwrap();
        let (sb, sa) = stack_blocks(&spectral).unwrap();
        assert_eq!((b, a), (sb, sa));
    }
}
