//! Spectral point descriptors from a basis (eigenvalues + A-orthonormal
//! eigenvectors): the heat kernel signature (Sun, Ovsjanikov, Guibas 2009)
//! and the wave kernel signature (Aubry, Schlickewei, Cremers 2011), over
//! the whole shape or localized at landmarks, with pyFM's conventions
//! (`HKS`, `lm_HKS`, `auto_HKS`, `WKS`, `lm_WKS`, `auto_WKS`).
//!
//! Every descriptor is a sum over eigenpairs of a filter times
//! `phi_i(x)^2` or `phi_i(l) phi_i(x)`, so it does not depend on the signs of
//! the eigenvectors. With `scaled`, each column is divided by the sum of its
//! filter coefficients (pyFM's `scaled=True`, the default of the `auto`
//! versions). Landmark outputs are n x (n_landmarks * n_scales) with column
//! `l * n_scales + s` for landmark `l` and scale `s` (pyFM's order).
//!
//! The eigenvalues are used through their absolute values, as pyFM does
//! (a tiny negative first eigenvalue from the solver is harmless).

use crate::SpectralError;
use faer::linalg::matmul::matmul;
use faer::{Accum, Par};
use fm_mesh::linalg::{faer_view, to_ndarray};
use ndarray::{Array2, ArrayView2};

/// WKS over the whole shape skips eigenvalues up to this (pyFM's `WKS`).
pub const WKS_MIN_EIGENVALUE: f64 = 1e-5;
/// Landmark WKS skips eigenvalues up to this (pyFM's `lm_WKS`).
pub const LANDMARK_WKS_MIN_EIGENVALUE: f64 = 1e-2;

fn check_basis(eigenvalues: &[f64], vectors: &ArrayView2<'_, f64>) -> Result<(), SpectralError> {
    if eigenvalues.len() != vectors.ncols() {
        return Err(SpectralError::ShapeMismatch(format!(
            "descriptors: {} eigenvalues but the eigenvectors have {} columns (must be n x K)",
            eigenvalues.len(),
            vectors.ncols()
        )));
    }
    if let Some(i) = eigenvalues.iter().position(|v| !v.is_finite()) {
        return Err(SpectralError::Numerical(format!(
            "descriptors: eigenvalue {i} is {}",
            eigenvalues[i]
        )));
    }
    Ok(())
}

fn check_scales(values: &[f64], what: &str) -> Result<(), SpectralError> {
    if values.is_empty() {
        return Err(SpectralError::InvalidSize(format!(
            "descriptors: no {what} given"
        )));
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(SpectralError::Numerical(format!(
            "descriptors: {what} {i} is {}",
            values[i]
        )));
    }
    Ok(())
}

fn check_landmarks(landmarks: &[usize], n: usize) -> Result<(), SpectralError> {
    if landmarks.is_empty() {
        return Err(SpectralError::InvalidSize(
            "landmark descriptors: the landmark list is empty".into(),
        ));
    }
    match landmarks.iter().position(|&l| l >= n) {
        Some(pos) => Err(SpectralError::IndexOutOfRange {
            what: format!("landmark descriptors: landmark {pos}"),
            index: landmarks[pos],
            n_vertices: n,
        }),
        None => Ok(()),
    }
}

fn check_sigma(sigma: f64) -> Result<(), SpectralError> {
    if !(sigma > 0.0 && sigma.is_finite()) {
        return Err(SpectralError::InvalidSize(format!(
            "WKS: sigma must be positive and finite, got {sigma}"
        )));
    }
    Ok(())
}

/// `coefs[s, i]`: the filter of scale `s` at eigenpair `i` (n_scales x K).
/// Whole-shape descriptor `D[x, s] = sum_i coefs[s, i] phi_i(x)^2`.
fn natural_descriptor(
    coefs: &Array2<f64>,
    vectors: &ArrayView2<'_, f64>,
    scaled: bool,
) -> Array2<f64> {
    let squares = vectors.mapv(|v| v * v);
    // (n x K) (K x n_scales)
    let mut out = faer::Mat::<f64>::zeros(vectors.nrows(), coefs.nrows());
    matmul(
        out.as_mut(),
        Accum::Replace,
        faer_view(&squares.view()),
        faer_view(&coefs.view()).transpose(),
        1.0,
        Par::Seq,
    );
    let mut out = to_ndarray(out.as_ref());
    if scaled {
        scale_columns(&mut out, coefs, 1);
    }
    out
}

/// Divide column `c` by the coefficient sum of scale `c % n_scales`
/// (`repeat` = how many landmark groups share the scales).
fn scale_columns(out: &mut Array2<f64>, coefs: &Array2<f64>, repeat: usize) {
    let n_scales = coefs.nrows();
    let sums: Vec<f64> = coefs.rows().into_iter().map(|r| r.sum()).collect();
    for group in 0..repeat {
        for (s, &sum) in sums.iter().enumerate() {
            let mut col = out.column_mut(group * n_scales + s);
            col /= sum;
        }
    }
}

/// Landmark descriptor `D[x, l * n_scales + s] = sum_i coefs[s, i] phi_i(l) phi_i(x)`.
fn landmark_descriptor(
    coefs: &Array2<f64>,
    vectors: &ArrayView2<'_, f64>,
    landmarks: &[usize],
    scaled: bool,
) -> Array2<f64> {
    let n_scales = coefs.nrows();
    let k = vectors.ncols();
    // weighted[i, l * n_scales + s] = coefs[s, i] phi_i(l): K x (p * n_scales)
    let mut weighted = Array2::<f64>::zeros((k, landmarks.len() * n_scales));
    for (li, &l) in landmarks.iter().enumerate() {
        for s in 0..n_scales {
            for i in 0..k {
                weighted[[i, li * n_scales + s]] = coefs[[s, i]] * vectors[[l, i]];
            }
        }
    }
    let mut out = faer::Mat::<f64>::zeros(vectors.nrows(), weighted.ncols());
    matmul(
        out.as_mut(),
        Accum::Replace,
        faer_view(vectors),
        faer_view(&weighted.view()),
        1.0,
        Par::Seq,
    );
    let mut out = to_ndarray(out.as_ref());
    if scaled {
        scale_columns(&mut out, coefs, landmarks.len());
    }
    out
}

fn hks_coefs(eigenvalues: &[f64], times: &[f64]) -> Array2<f64> {
    Array2::from_shape_fn((times.len(), eigenvalues.len()), |(s, i)| {
        (-times[s] * eigenvalues[i].abs()).exp()
    })
}

/// Filter coefficients of the WKS for the eigenvalues above `min_eigenvalue`,
/// and the matching eigenvector columns.
fn wks_coefs(
    eigenvalues: &[f64],
    vectors: &ArrayView2<'_, f64>,
    energies: &[f64],
    sigma: f64,
    min_eigenvalue: f64,
) -> Result<(Array2<f64>, Array2<f64>), SpectralError> {
    let kept: Vec<usize> = (0..eigenvalues.len())
        .filter(|&i| eigenvalues[i].abs() > min_eigenvalue)
        .collect();
    if kept.is_empty() {
        return Err(SpectralError::InvalidSize(format!(
            "WKS: no eigenvalue above {min_eigenvalue} (the WKS needs log(lambda))"
        )));
    }
    let log_ev: Vec<f64> = kept.iter().map(|&i| eigenvalues[i].abs().ln()).collect();
    let coefs = Array2::from_shape_fn((energies.len(), kept.len()), |(s, i)| {
        let diff = energies[s] - log_ev[i];
        (-diff * diff / (2.0 * sigma * sigma)).exp()
    });
    let sub = vectors.select(ndarray::Axis(1), &kept);
    Ok((coefs, sub))
}

/// HKS, n x n_times: `D[x, s] = sum_i exp(-t_s |lambda_i|) phi_i(x)^2`
/// (divided by `sum_i exp(-t_s |lambda_i|)` if `scaled`). `eigenvalues` (K),
/// `vectors` n x K (A-orthonormal), `times` (n_times).
pub fn hks(
    eigenvalues: &[f64],
    vectors: ArrayView2<'_, f64>,
    times: &[f64],
    scaled: bool,
) -> Result<Array2<f64>, SpectralError> {
    check_basis(eigenvalues, &vectors)?;
    check_scales(times, "time values")?;
    Ok(natural_descriptor(
        &hks_coefs(eigenvalues, times),
        &vectors,
        scaled,
    ))
}

/// pyFM's automatic HKS times: `n_times` values log-spaced from
/// `4 ln 10 / lambda_max` to `4 ln 10 / lambda_1` (|lambda| sorted, lambda_1
/// the second smallest). Needs K >= 2 and lambda_1 != 0.
pub fn hks_auto_times(eigenvalues: &[f64], n_times: usize) -> Result<Vec<f64>, SpectralError> {
    let abs_ev = sorted_abs(eigenvalues, "HKS")?;
    let t_min = 4.0 * 10f64.ln() / abs_ev[abs_ev.len() - 1];
    let t_max = 4.0 * 10f64.ln() / abs_ev[1];
    Ok(geomspace(t_min, t_max, n_times))
}

/// HKS with pyFM's automatic times (`auto_HKS`, scaled), n x n_times.
pub fn hks_auto(
    eigenvalues: &[f64],
    vectors: ArrayView2<'_, f64>,
    n_times: usize,
) -> Result<Array2<f64>, SpectralError> {
    check_basis(eigenvalues, &vectors)?;
    let times = hks_auto_times(eigenvalues, n_times)?;
    hks(eigenvalues, vectors, &times, true)
}

/// Landmark HKS, n x (n_landmarks * n_times): column `l * n_times + s` is
/// `sum_i exp(-t_s |lambda_i|) phi_i(landmarks[l]) phi_i(x)` (heat diffused
/// from the landmark; divided by the coefficient sum if `scaled`).
pub fn hks_landmarks(
    eigenvalues: &[f64],
    vectors: ArrayView2<'_, f64>,
    landmarks: &[usize],
    times: &[f64],
    scaled: bool,
) -> Result<Array2<f64>, SpectralError> {
    check_basis(eigenvalues, &vectors)?;
    check_scales(times, "time values")?;
    check_landmarks(landmarks, vectors.nrows())?;
    Ok(landmark_descriptor(
        &hks_coefs(eigenvalues, times),
        &vectors,
        landmarks,
        scaled,
    ))
}

/// Landmark HKS with pyFM's automatic times (scaled).
pub fn hks_landmarks_auto(
    eigenvalues: &[f64],
    vectors: ArrayView2<'_, f64>,
    landmarks: &[usize],
    n_times: usize,
) -> Result<Array2<f64>, SpectralError> {
    check_basis(eigenvalues, &vectors)?;
    let times = hks_auto_times(eigenvalues, n_times)?;
    hks_landmarks(eigenvalues, vectors, landmarks, &times, true)
}

/// WKS, n x n_energies: `D[x, s] = sum_i exp(-(e_s - ln|lambda_i|)^2 / (2 sigma^2)) phi_i(x)^2`
/// over the eigenvalues with `|lambda_i| >` [`WKS_MIN_EIGENVALUE`] (divided
/// by the coefficient sum if `scaled`). `energies` are log-eigenvalues.
pub fn wks(
    eigenvalues: &[f64],
    vectors: ArrayView2<'_, f64>,
    energies: &[f64],
    sigma: f64,
    scaled: bool,
) -> Result<Array2<f64>, SpectralError> {
    check_basis(eigenvalues, &vectors)?;
    check_scales(energies, "energies")?;
    check_sigma(sigma)?;
    let (coefs, sub) = wks_coefs(eigenvalues, &vectors, energies, sigma, WKS_MIN_EIGENVALUE)?;
    Ok(natural_descriptor(&coefs, &sub.view(), scaled))
}

/// pyFM's automatic WKS energies and sigma (`auto_WKS`): with
/// `e_min = ln lambda_1`, `e_max = ln lambda_max` (|lambda| sorted),
/// `sigma = 7 (e_max - e_min) / n_energies`, then `n_energies` values
/// linearly spaced from `e_min + 2 sigma` to `e_max - 2 sigma`.
pub fn wks_auto_energies(
    eigenvalues: &[f64],
    n_energies: usize,
) -> Result<(Vec<f64>, f64), SpectralError> {
    let abs_ev = sorted_abs(eigenvalues, "WKS")?;
    if n_energies == 0 {
        return Err(SpectralError::InvalidSize(
            "WKS: n_energies must be at least 1".into(),
        ));
    }
    let e_min = abs_ev[1].ln();
    let e_max = abs_ev[abs_ev.len() - 1].ln();
    let sigma = 7.0 * (e_max - e_min) / n_energies as f64;
    check_sigma(sigma)?;
    Ok((
        linspace(e_min + 2.0 * sigma, e_max - 2.0 * sigma, n_energies),
        sigma,
    ))
}

/// WKS with pyFM's automatic energies and sigma (`auto_WKS`, scaled),
/// n x n_energies.
pub fn wks_auto(
    eigenvalues: &[f64],
    vectors: ArrayView2<'_, f64>,
    n_energies: usize,
) -> Result<Array2<f64>, SpectralError> {
    check_basis(eigenvalues, &vectors)?;
    let (energies, sigma) = wks_auto_energies(eigenvalues, n_energies)?;
    wks(eigenvalues, vectors, &energies, sigma, true)
}

/// Landmark WKS, n x (n_landmarks * n_energies): column `l * n_energies + s`
/// is `sum_i exp(-(e_s - ln|lambda_i|)^2 / (2 sigma^2)) phi_i(landmarks[l]) phi_i(x)`
/// over `|lambda_i| >` [`LANDMARK_WKS_MIN_EIGENVALUE`] (pyFM's `lm_WKS`;
/// divided by the coefficient sum if `scaled`).
pub fn wks_landmarks(
    eigenvalues: &[f64],
    vectors: ArrayView2<'_, f64>,
    landmarks: &[usize],
    energies: &[f64],
    sigma: f64,
    scaled: bool,
) -> Result<Array2<f64>, SpectralError> {
    check_basis(eigenvalues, &vectors)?;
    check_scales(energies, "energies")?;
    check_sigma(sigma)?;
    check_landmarks(landmarks, vectors.nrows())?;
    let (coefs, sub) = wks_coefs(
        eigenvalues,
        &vectors,
        energies,
        sigma,
        LANDMARK_WKS_MIN_EIGENVALUE,
    )?;
    Ok(landmark_descriptor(&coefs, &sub.view(), landmarks, scaled))
}

/// Landmark WKS with pyFM's automatic energies and sigma (scaled).
pub fn wks_landmarks_auto(
    eigenvalues: &[f64],
    vectors: ArrayView2<'_, f64>,
    landmarks: &[usize],
    n_energies: usize,
) -> Result<Array2<f64>, SpectralError> {
    check_basis(eigenvalues, &vectors)?;
    let (energies, sigma) = wks_auto_energies(eigenvalues, n_energies)?;
    wks_landmarks(eigenvalues, vectors, landmarks, &energies, sigma, true)
}

fn sorted_abs(eigenvalues: &[f64], what: &str) -> Result<Vec<f64>, SpectralError> {
    if eigenvalues.len() < 2 {
        return Err(SpectralError::InvalidSize(format!(
            "{what}: automatic scales need at least 2 eigenvalues, got {}",
            eigenvalues.len()
        )));
    }
    let mut abs_ev: Vec<f64> = eigenvalues.iter().map(|v| v.abs()).collect();
    abs_ev.sort_by(f64::total_cmp);
    if abs_ev[1].partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
        || !abs_ev[abs_ev.len() - 1].is_finite()
    {
        return Err(SpectralError::InvalidSize(format!(
            "{what}: automatic scales need a nonzero second eigenvalue (got {:?}); \
             is the shape split into several components?",
            &abs_ev[..2]
        )));
    }
    Ok(abs_ev)
}

/// numpy's `geomspace(a, b, n)` (endpoints included).
fn geomspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    linspace(a.ln(), b.ln(), n)
        .into_iter()
        .map(f64::exp)
        .collect()
}

/// numpy's `linspace(a, b, n)` (endpoints included; `[a]` for n = 1).
fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![a],
        _ => (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect(),
    }
}
