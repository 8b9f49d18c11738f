//! Our landmark-bound, orientation-aware presets (`rhm_oriented`, the
//! default, and `dirichlet_oriented`): a paper smooth preset plus the
//! `[landmarks]` and `[orientation]` tables (docs/algorithm.md section 6).

use super::SolverConfig;
use crate::guidance::{LandmarkConfig, OrientationConfig};

/// Our landmark-bound, orientation-aware presets (issue 10,
/// docs/algorithm.md), each with the paper's smooth preset it builds on.
pub(super) const ORIENTED_PRESETS: [(&str, &str); 2] =
    [("rhm_oriented", "rhm"), ("dirichlet_oriented", "dirichlet")];

/// A smooth preset made landmark-bound and orientation-aware (the
/// `*_oriented` presets): with landmarks, the start is the nearest
/// geodesic-distance vector ([`crate::guidance::descriptor_initial_maps`])
/// instead of the paper's 5 x 5 fit, the landmark pairs are pinned in both
/// maps, and every functional-map update carries the orientation penalty
/// of the landmarks' distance fields, from weight 1 at the first k down to
/// 0.01 at the last (geometrically): strong while the map is coarse and a
/// mirror image is still reachable, nearly off once the map is fine, so it
/// does not fight the smoothness energy. Without landmarks these presets
/// are their paper preset.
pub(super) fn oriented(mut config: SolverConfig, name: &str) -> SolverConfig {
    config.preset = name.to_string();
    config.orientation = OrientationConfig {
        weight: 1.0,
        final_weight: Some(0.01),
        ..OrientationConfig::default()
    };
    config.landmarks = LandmarkConfig {
        pin: true,
        weight: 0.0,
        geodesic_start: true,
    };
    config
}
