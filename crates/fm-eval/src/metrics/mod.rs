//! The metrics of the seed's tables (docs/algorithm.md section 7, conventions of
//! `shared/reference/NOTES.md`), one concept per module. Everything here
//! works on *processed* meshes and ids ([`fm_spectral::Shape`]: centered, unit
//! area); [`crate::report`] converts from the user's original ids.
//!
//! | metric | formula | better |
//! |---|---|---|
//! | [`accuracy`] | `100 * mean_(a,b) d_TGT(T(a), b) / sqrt(area_TGT)` over the GT pairs | lower |
//! | [`bijectivity`] | `100 * mean_x d_SRC(x, T_21(T_12(x))) / sqrt(area_SRC)` over SRC vertices | lower |
//! | [`coverage`] | `100 * sum_{v in T(V_SRC)} a_v / sum_v a_v`, `a_v` lumped TGT areas | higher |
//! | [`dirichlet_energy`] | `tr((Pi X)^T W (Pi X))`, W cotan stiffness of SRC, X TGT coordinates | lower |
//! | [`smoothness_ratio`] | that / `tr(X_SRC^T W X_SRC)` (1 = as smooth as the identity) | lower |
//! | [`conformal_distortion`] | area-weighted mean of `sigma_max / sigma_min` over non-collapsed SRC faces | lower (>= 1) |
//!
//! `T` is `p2p_12`: n_src entries, the TGT vertex of each SRC vertex.

use crate::EvalError;
use fm_mesh::geodesic::GeodesicMethod;
use fm_mesh::vertex_map::check_map;
use fm_spectral::Shape;

mod accuracy;
mod bijectivity;
mod conformal;
mod coverage;
mod curve;
mod smoothness;

pub use accuracy::{accuracy, geodesic_errors, geodesic_errors_many};
pub use bijectivity::{bijectivity, bijectivity_errors, bijectivity_errors_many};
pub use conformal::{conformal_distortion, ConformalStats, COLLAPSE_THRESHOLD};
pub use coverage::coverage;
pub use curve::{cumulative_curve, default_thresholds, CumulativeCurve};
pub use smoothness::{dirichlet_energy, identity_dirichlet_energy, smoothness_ratio};

/// Checks that `p2p_12` has an entry per processed SRC vertex, each a
/// processed TGT vertex.
pub(crate) fn check_p2p_12(src: &Shape, tgt: &Shape, p2p_12: &[usize]) -> Result<(), EvalError> {
    check_map(
        "map (source to target)",
        p2p_12,
        src.n_vertices(),
        tgt.n_vertices(),
    )?;
    Ok(())
}

/// The geodesic distances on `shape` of the vertex pairs `queries` (the
/// queries of `n_maps` maps, `per_map` each, one after the other), x100 in
/// units of sqrt(area): one row of `per_map` errors per map.
pub(crate) fn scaled_distances(
    shape: &Shape,
    queries: &[(usize, usize)],
    per_map: usize,
    n_maps: usize,
    method: &GeodesicMethod,
) -> Result<Vec<Vec<f64>>, EvalError> {
    let scale = 100.0 / shape.area().sqrt();
    let distances = shape.distances_at(queries, method)?;
    Ok(distances
        .chunks(per_map.max(1))
        .take(n_maps)
        .map(|c| c.iter().map(|d| d * scale).collect())
        .collect())
}

/// Mean of `values` (NaN when empty).
pub fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}
