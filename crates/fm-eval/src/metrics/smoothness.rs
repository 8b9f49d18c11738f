//! Smoothness: the Dirichlet energy of a map, raw and relative to the
//! identity of its domain.

use crate::EvalError;
use fm_mesh::vec3::dot;
use fm_spectral::Shape;
use sprs::CsMat;

/// `tr((Pi_12 X_TGT)^T W_SRC (Pi_12 X_TGT))`: the Dirichlet energy of the
/// map's coordinate functions, with `W_SRC` the cotan stiffness of the SRC
/// mesh (n_src x n_src, `W_ij = -(cot a + cot b) / 2`) and `X_TGT` the
/// processed TGT coordinates (n_tgt x 3). `p2p_12`: n_src entries, a TGT
/// vertex for each SRC vertex. Invariant to rotating or translating TGT.
pub fn dirichlet_energy(src: &Shape, tgt: &Shape, p2p_12: &[usize]) -> Result<f64, EvalError> {
    super::check_p2p_12(src, tgt, p2p_12)?;
    let points = tgt.mesh().vertices();
    let image: Vec<[f64; 3]> = p2p_12.iter().map(|&j| points[j]).collect();
    Ok(quadratic_trace(&src.cotan().stiffness, &image))
}

/// `tr(X_SRC^T W_SRC X_SRC)`, the energy of the identity of SRC: twice the
/// area (2 after unit-area scaling) on a closed surface.
pub fn identity_dirichlet_energy(src: &Shape) -> f64 {
    quadratic_trace(&src.cotan().stiffness, src.mesh().vertices())
}

/// [`dirichlet_energy`] divided by [`identity_dirichlet_energy`]: 1 means as
/// smooth as the source itself.
pub fn smoothness_ratio(src: &Shape, tgt: &Shape, p2p_12: &[usize]) -> Result<f64, EvalError> {
    Ok(dirichlet_energy(src, tgt, p2p_12)? / identity_dirichlet_energy(src))
}

/// `sum_d y_d^T W y_d` over the three coordinate columns of `y` (n rows).
fn quadratic_trace(stiffness: &CsMat<f64>, y: &[[f64; 3]]) -> f64 {
    let mut total = 0.0;
    for (value, (row, col)) in stiffness.iter() {
        let (a, b) = (y[row], y[col]);
        total += value * dot(a, b);
    }
    total
}
