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

/// Mean of `values` (NaN when empty).
pub fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}
