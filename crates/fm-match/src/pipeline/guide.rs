//! Step 4 of the pipeline, before the solver: what binds the refinement
//! besides its start ([`crate::guidance::Guidance`]), built from the
//! start's landmarks as the configuration's `[landmarks]` and
//! `[orientation]` tables ask, and the geodesic start that replaces the
//! initialization's maps when `[landmarks] geodesic_start` is set.

use crate::confidence::{orientation_score, MIRRORED_BELOW};
use crate::config::SolverConfig;
use crate::guidance::{descriptor_initial_maps, Guidance, LandmarkPairs};
use crate::init::InitialMaps;
use crate::MatchError;
use fm_spectral::Shape;
use ndarray::Array2;
use serde_json::{json, Value};

/// The guidance of a refinement with `config` between the processed
/// shapes, from `landmarks` (processed ids; `None`: nothing to guide with),
/// the initial maps to use instead of the initialization's when the
/// configuration asks for the geodesic start, the summary's description of
/// both (`Value::Null` when nothing is guided), and a warning when the
/// landmarks look wrong-handed.
///
/// The handedness check is the orientation score
/// ([`crate::confidence::orientation_score`]) of the map the landmarks
/// alone give (nearest geodesic-distance vectors): distances to labelled
/// landmarks already separate left from right, so a left/right swap in the
/// landmarks makes that map a mirror image (score below 0), and the
/// refinement, bound to the landmarks, cannot repair it.
///
/// `distances`: the landmarks' distance fields (n1 x L, n2 x L, column l
/// pair l's) when the caller has them (the large-mesh path computes them on
/// the full meshes); `None`: heat geodesics on the shapes.
///
/// Errors: landmark pairs that cannot be pinned (a vertex paired with two
/// partners, naming them), geodesic or basis failures.
pub(crate) fn guidance_for(
    shape_1: &Shape,
    shape_2: &Shape,
    landmarks: Option<&[(usize, usize)]>,
    config: &SolverConfig,
    distances: Option<(Array2<f64>, Array2<f64>)>,
) -> Result<Guided, MatchError> {
    let uses_landmarks = config.landmarks.is_used() || config.orientation.is_on();
    let Some(pairs) = landmarks.filter(|_| uses_landmarks) else {
        return Ok(Guided::default());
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
    let guidance = match distances {
        None => Guidance::from_landmarks(shape_1, shape_2, pairs, k_orientation, max_orientation)?,
        Some(distances) => Guidance::from_landmark_distances(
            shape_1,
            shape_2,
            pairs,
            distances,
            k_orientation,
            max_orientation,
        )?,
    };
    let geodesic = descriptor_initial_maps(&guidance, n1, n2)?;
    let (handedness, _) = orientation_score(shape_1, shape_2, &geodesic.p2p_12)?;
    let warning = (handedness < MIRRORED_BELOW).then(|| {
        format!(
            "the landmarks look wrong-handed (left and right swapped?): the map given by the geodesic distances to them reverses the orientation (score {handedness:.2}; +1 keeps it, -1 is a mirror image); check the landmark file's pairs"
        )
    });
    let start = config.landmarks.geodesic_start.then_some(geodesic);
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
        "landmark_handedness": handedness,
    });
    Ok(Guided {
        guidance,
        start,
        info,
        warning,
    })
}

/// What [`guidance_for`] gives the refinement.
#[derive(Default)]
pub(crate) struct Guided {
    pub guidance: Guidance,
    /// The geodesic start, when the configuration asks for it.
    pub start: Option<InitialMaps>,
    /// The summary's `guidance` (`null` when nothing is guided).
    pub info: Value,
    /// The wrong-handed landmarks warning.
    pub warning: Option<String>,
}
