//! Step 4 of the pipeline, before the solver: what binds the refinement
//! besides its start ([`crate::guidance::Guidance`]), built from the
//! start's landmarks as the configuration's `[landmarks]` and
//! `[orientation]` tables ask, and the geodesic start that replaces the
//! initialization's maps when `[landmarks] geodesic_start` is set.

use crate::config::SolverConfig;
use crate::guidance::{descriptor_initial_maps, Guidance, LandmarkPairs};
use crate::init::InitialMaps;
use crate::MatchError;
use fm_spectral::Shape;
use serde_json::{json, Value};

/// The guidance of a refinement with `config` between the processed
/// shapes, from `landmarks` (processed ids; `None`: nothing to guide with),
/// the initial maps to use instead of the initialization's when the
/// configuration asks for the geodesic start, and the summary's
/// description of both (`Value::Null` when nothing is guided).
///
/// Errors: landmark pairs that cannot be pinned (a vertex paired with two
/// partners, naming them), geodesic or basis failures.
pub(crate) fn guidance_for(
    shape_1: &Shape,
    shape_2: &Shape,
    landmarks: Option<&[(usize, usize)]>,
    config: &SolverConfig,
) -> Result<(Guidance, Option<InitialMaps>, Value), MatchError> {
    let uses_landmarks = config.landmarks.is_used() || config.orientation.is_on();
    let Some(pairs) = landmarks.filter(|_| uses_landmarks) else {
        return Ok((Guidance::default(), None, Value::Null));
    };
    let (n1, n2) = (shape_1.n_vertices(), shape_2.n_vertices());
    let pairs = LandmarkPairs::new(pairs, n1, n2, 1)?;
    let n_pairs = pairs.len();
    let orientation = &config.orientation;
    let (k_orientation, max_orientation) = if orientation.is_on() {
        (orientation.k, orientation.max_descriptors)
    } else {
        (0, 0)
    };
    let guidance =
        Guidance::from_landmarks(shape_1, shape_2, pairs, k_orientation, max_orientation)?;
    let start = if config.landmarks.geodesic_start {
        Some(descriptor_initial_maps(&guidance, n1, n2)?)
    } else {
        None
    };
    let n_operators = guidance.orientation.as_ref().map_or(0, |o| o.len());
    let info = json!({
        "landmarks": n_pairs,
        "pinned": config.landmarks.pin,
        "start": if start.is_some() {
            "nearest geodesic distances to the landmarks (replaces the initialization's maps)"
        } else {
            "the initialization's maps"
        },
        "orientation_operators": n_operators,
    });
    Ok((guidance, start, info))
}
