//! Classic one-way ZoomOut on samples (Melzi et al. 2019, "ZoomOut:
//! Spectral Upsampling for Efficient Shape Correspondence", section 5: the
//! iterations only need the map at a few well-spread points): the
//! functional map is grown from `k_init` to `k_init + nit * step` with the
//! pointwise maps computed between farthest-point samples of the two
//! shapes only, and the dense `p2p_21` computed once at the end, for every
//! vertex, from the final functional map.
//!
//! Per iteration, with `S_1`, `S_2` the sample rows and `k` the current
//! size (`C_12` is k x k):
//!
//! 1. `p2p_21` on the samples: for each sample of S2, the sample of S1
//!    whose row of `Phi_1[S_1, :k] C_12^T` is nearest to its row of
//!    `Phi_2[S_2, :k]`;
//! 2. `C_12` of size k + step by least squares on the samples:
//!    `argmin_C ||Phi_2[S_2, :k'] C - Phi_1[S_1[p2p_21], :k']||` (the
//!    samples stand for the mesh without weights, as pyFM's
//!    `mesh_zoomout_refine_p2p(subsample=...)`).
//!
//! The start is the full area-weighted conversion of the initial dense map
//! (`C_12 = Phi_2^T A_2 Pi_21 Phi_1`, k_init x k_init). With every vertex a
//! sample the iterations are those of ZoomOut with unweighted (instead of
//! area-weighted) conversions. This is not the `zoomout` preset (which
//! refines on every vertex and reproduces the reference maps): it is what
//! to call when only the speed of classic one-way ZoomOut matters;
//! `docs/performance.md` compares both with pyFM.

use crate::MatchError;
use faer::Side;
use fm_mesh::geodesic::farthest_point_sampling;
use fm_spectral::knn::nearest_neighbors;
use fm_spectral::Shape;
use ndarray::{s, Array2, ArrayView2, Axis};

/// Parameters of [`zoomout_sampled`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SampledZoomOut {
    /// The size of the first functional map (default 20).
    pub k_init: usize,
    /// The growth of k per iteration (default 5).
    pub step: usize,
    /// The number of iterations (default 16: k 20 -> 100).
    pub nit: usize,
    /// The number of farthest-point samples on each shape (default 1000;
    /// all vertices when a shape has fewer).
    pub n_samples: usize,
}

impl Default for SampledZoomOut {
    fn default() -> Self {
        SampledZoomOut {
            k_init: 20,
            step: 5,
            nit: 16,
            n_samples: 1000,
        }
    }
}

/// What [`zoomout_sampled`] returns.
#[derive(Debug, Clone)]
pub struct SampledZoomOutResult {
    /// The final functional map, k2 x k1 (`k_init + nit * step` square).
    pub c_12: Array2<f64>,
    /// n2 entries: for each vertex of S2 its vertex on S1, from `c_12`.
    pub p2p_21: Vec<usize>,
    /// The sample vertices of S1 and S2 (processed ids).
    pub samples: [Vec<usize>; 2],
}

/// Classic one-way ZoomOut on samples (see the module documentation) from
/// `p2p_21` (n2 entries, processed vertices of S1), on the shapes' bases
/// (computed up to the final k if they are smaller).
///
/// Errors: `k_init` or `n_samples` of 0, a map of the wrong size or out of
/// range, bases that cannot reach the final k, least-squares systems that
/// are singular (fewer samples than the final k: ask for more samples).
pub fn zoomout_sampled(
    shape_1: &Shape,
    shape_2: &Shape,
    p2p_21: &[usize],
    opts: &SampledZoomOut,
) -> Result<SampledZoomOutResult, MatchError> {
    let (n1, n2) = (shape_1.n_vertices(), shape_2.n_vertices());
    fm_mesh::vertex_map::check_map("initial p2p_21", p2p_21, n2, n1)?;
    if opts.k_init == 0 || opts.n_samples == 0 {
        return Err(MatchError::InvalidArgument(format!(
            "sampled ZoomOut: k_init ({}) and n_samples ({}) must be at least 1",
            opts.k_init, opts.n_samples
        )));
    }
    let k_final = opts.k_init + opts.nit * opts.step;
    let (basis_1, basis_2) = rayon::join(|| shape_1.basis(k_final), || shape_2.basis(k_final));
    let (basis_1, basis_2) = (basis_1?, basis_2?);
    let (phi_1, phi_2) = (basis_1.truncated(k_final)?, basis_2.truncated(k_final)?);
    let (fps_1, fps_2) = rayon::join(
        || farthest_point_sampling(shape_1.mesh(), opts.n_samples, &[]),
        || farthest_point_sampling(shape_2.mesh(), opts.n_samples, &[]),
    );
    let (sub_1, sub_2) = (fps_1?.vertices, fps_2?.vertices);
    if sub_2.len() < k_final {
        return Err(MatchError::InvalidArgument(format!(
            "sampled ZoomOut: {} samples of the target cannot determine a functional map of \
             size {k_final}; ask for at least {k_final} samples",
            sub_2.len()
        )));
    }
    let rows_1 = phi_1.select(Axis(0), &sub_1);
    let rows_2 = phi_2.select(Axis(0), &sub_2);
    // The start: C_12 = Phi_2^T A_2 Pi_21 Phi_1 on every vertex.
    let k = opts.k_init;
    let mass_2 = shape_2.mass()?;
    let mut c_12 = Array2::<f64>::zeros((k, k));
    for (j, &i) in p2p_21.iter().enumerate() {
        let (a, b) = (phi_2.slice(s![j, ..k]), phi_1.slice(s![i, ..k]));
        for r in 0..k {
            let w = mass_2[j] * a[r];
            c_12.row_mut(r).scaled_add(w, &b);
        }
    }
    for it in 0..opts.nit {
        let k = opts.k_init + it * opts.step;
        let emb_1 = rows_1.slice(s![.., ..k]).dot(&c_12.t());
        let on_samples = nearest_neighbors(emb_1.view(), rows_2.slice(s![.., ..k]))?;
        let k_next = k + opts.step;
        let target = rows_1.select(Axis(0), &on_samples);
        c_12 = least_squares(
            rows_2.slice(s![.., ..k_next]),
            target.slice(s![.., ..k_next]),
        )?;
    }
    let emb_1 = phi_1.dot(&c_12.t());
    let p2p_21 = nearest_neighbors(emb_1.view(), phi_2)?;
    Ok(SampledZoomOutResult {
        c_12,
        p2p_21,
        samples: [sub_1, sub_2],
    })
}

/// `argmin_C ||P C - B||_F` for P (m x k) and B (m x k_b): `C = (P^T
/// P)^{-1} P^T B` (k x k_b; `C_12` with P the rows of `Phi_2` at the
/// samples, B the rows of `Phi_1` at their images).
fn least_squares(
    p: ArrayView2<'_, f64>,
    b: ArrayView2<'_, f64>,
) -> Result<Array2<f64>, MatchError> {
    let k = p.ncols();
    let gram = p.t().dot(&p);
    let rhs = p.t().dot(&b);
    let g = faer::Mat::<f64>::from_fn(k, k, |i, j| gram[[i, j]]);
    let llt = g.llt(Side::Lower).map_err(|e| {
        MatchError::InvalidArgument(format!(
            "sampled ZoomOut: the samples do not determine the functional map ({e:?}); ask \
             for more samples"
        ))
    })?;
    let l = llt.L();
    let mut x = faer::Mat::<f64>::from_fn(k, b.ncols(), |i, j| rhs[[i, j]]);
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, x.as_mut(), faer::Par::Seq);
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(
        l.transpose(),
        x.as_mut(),
        faer::Par::Seq,
    );
    Ok(Array2::from_shape_fn((k, b.ncols()), |(r, c)| x[(r, c)]))
}
