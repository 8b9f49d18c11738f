//! Argument validation and small dense helpers shared by the modules.
//!
//! Every public function validates its input here first, so shape errors
//! become typed [`EnergyError`]s instead of panics deep inside faer.

use crate::EnergyError;
use fm_mesh::linalg::{faer_view, to_ndarray};
use ndarray::{Array2, ArrayView2};

/// `map` must have `len` entries, each `< n_target`
/// ([`fm_mesh::vertex_map::check_map`], the one validator of vertex maps).
pub(crate) fn map(
    what: &str,
    map: &[usize],
    len: usize,
    n_target: usize,
) -> Result<(), EnergyError> {
    Ok(fm_mesh::vertex_map::check_map(what, map, len, n_target)?)
}

/// `a` must be `rows x cols` (`None`: any count).
pub(crate) fn shape(
    what: &str,
    a: &ArrayView2<'_, f64>,
    rows: Option<usize>,
    cols: Option<usize>,
) -> Result<(), EnergyError> {
    let (r, c) = a.dim();
    let bad = rows.is_some_and(|n| n != r) || cols.is_some_and(|n| n != c);
    if bad {
        let show = |x: Option<usize>| x.map_or("any".to_string(), |n| n.to_string());
        return Err(EnergyError::ShapeMismatch(format!(
            "{what}: is {r} x {c} but must be {} x {}",
            show(rows),
            show(cols)
        )));
    }
    Ok(())
}

/// `values` must have `len` entries.
pub(crate) fn len(what: &str, values: &[f64], len: usize) -> Result<(), EnergyError> {
    if values.len() != len {
        return Err(EnergyError::ShapeMismatch(format!(
            "{what}: has {} entries but must have {len}",
            values.len()
        )));
    }
    Ok(())
}

/// A weight must be finite and `>= 0`.
pub(crate) fn weight(what: &str, w: f64) -> Result<(), EnergyError> {
    if !w.is_finite() || w < 0.0 {
        return Err(EnergyError::InvalidParameter(format!(
            "{what} = {w}: a weight must be finite and >= 0"
        )));
    }
    Ok(())
}

/// A weight must be finite and `> 0`.
pub(crate) fn positive(what: &str, w: f64) -> Result<(), EnergyError> {
    if !w.is_finite() || w <= 0.0 {
        return Err(EnergyError::InvalidParameter(format!(
            "{what} = {w}: must be finite and > 0"
        )));
    }
    Ok(())
}

/// A mass (lumped area) vector must be finite and `>= 0`.
pub(crate) fn mass(what: &str, mass: &[f64]) -> Result<(), EnergyError> {
    if let Some(j) = mass.iter().position(|a| !a.is_finite() || *a < 0.0) {
        return Err(EnergyError::InvalidParameter(format!(
            "{what}: entry {j} is {}; vertex areas must be finite and >= 0",
            mass[j]
        )));
    }
    Ok(())
}

/// Every entry of `a` must be finite.
pub(crate) fn finite(what: &str, a: &ArrayView2<'_, f64>) -> Result<(), EnergyError> {
    if let Some(((i, j), v)) = a.indexed_iter().find(|(_, v)| !v.is_finite()) {
        return Err(EnergyError::Numerical(format!(
            "{what}: entry ({i}, {j}) is {v}"
        )));
    }
    Ok(())
}

/// `Pi a`: row `j` of the result is row `map[j]` of `a`
/// ([`fm_spectral::maps::pull_back_p2p`]); every caller has checked the ids
/// against `a`'s rows first, with the error naming its own argument.
pub(crate) fn gather_rows(a: ArrayView2<'_, f64>, map: &[usize]) -> Array2<f64> {
    fm_spectral::maps::pull_back_p2p(map, a).expect("ids checked by the caller")
}

/// Each row `j` of `a` multiplied by `w[j]`.
pub(crate) fn scale_rows(mut a: Array2<f64>, w: &[f64]) -> Array2<f64> {
    for (mut row, &wj) in a.rows_mut().into_iter().zip(w) {
        row *= wj;
    }
    a
}

/// `a b`, computed by faer.
pub(crate) fn matmul(a: ArrayView2<'_, f64>, b: ArrayView2<'_, f64>) -> Array2<f64> {
    to_ndarray((faer_view(&a) * faer_view(&b)).as_ref())
}

/// `a^T b`, computed by faer.
pub(crate) fn matmul_tn(a: ArrayView2<'_, f64>, b: ArrayView2<'_, f64>) -> Array2<f64> {
    to_ndarray((faer_view(&a).transpose() * faer_view(&b)).as_ref())
}
