//! Step 4 of the pipeline: what binds the refinement besides its start
//! ([`crate::guidance::Guidance`]), built from the start's landmarks as the
//! configuration's `[landmarks]` and `[orientation]` tables ask, the
//! geodesic start that replaces the initialization's maps when
//! `[landmarks] geodesic_start` is set, and the refinement itself, which
//! repairs a mirrored start without landmarks ([`solve_repairing`]).

use crate::confidence::{orientation_score, MIRRORED_BELOW};
use crate::config::SolverConfig;
use crate::guidance::{descriptor_initial_maps, Guidance, LandmarkPairs};
use crate::hypotheses::{
    best_index, quality, self_symmetry, LandmarkFreeOptions, ScoredHypothesis,
};
use crate::init::InitialMaps;
use crate::progress::Progress;
use crate::solver::{solve_guided, MatchResult};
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

/// Step 4 itself: `initial` refined with `config` and `guidance`. When the
/// configuration is orientation-aware (`[orientation]` on), the start has
/// no landmarks to fix its handedness, and it looks mirrored (its
/// orientation score below [`MIRRORED_BELOW`]), the start composed with the
/// target's left/right symmetry ([`crate::hypotheses::self_symmetry`]) is
/// refined too and the better of the two refined maps is kept by the
/// ground-truth-free ranking of [`crate::hypotheses::best_index`]
/// (orientation-preserving first, then the lower quality): a mirrored
/// start is an exact fixed point of the refinement, so only a start on the
/// other side of the symmetry leaves it. Returns the result, the start it
/// came from, the summary's `mirror_repair` (`None` when not tried) and a
/// warning saying what was done.
pub(crate) fn solve_repairing(
    shape_1: &Shape,
    shape_2: &Shape,
    initial: InitialMaps,
    config: &SolverConfig,
    guidance: &Guidance,
    progress: &mut dyn Progress,
) -> Result<Repaired, MatchError> {
    let plain = |initial: InitialMaps, progress: &mut dyn Progress| {
        let result = solve_guided(shape_1, shape_2, &initial, config, guidance, progress)?;
        Ok::<_, MatchError>((result, initial))
    };
    let unguided = guidance.landmarks.is_none();
    let (start_score, _) = orientation_score(shape_1, shape_2, &initial.p2p_12)?;
    if !(config.orientation.is_on() && unguided && start_score < MIRRORED_BELOW) {
        let (result, initial) = plain(initial, progress)?;
        return Ok(Repaired {
            result,
            initial,
            info: None,
            warning: None,
        });
    }
    let options = LandmarkFreeOptions {
        preset: config.preset.clone(),
        ..LandmarkFreeOptions::default()
    };
    let Some((symmetry, symmetry_score)) = self_symmetry(shape_2, &options)? else {
        let (result, initial) = plain(initial, progress)?;
        let warning = format!(
            "the initial map looks mirrored (orientation score {start_score:.2}) and no \
             left/right symmetry of the target was found to repair it: the map is refined as given"
        );
        return Ok(Repaired {
            result,
            initial,
            info: Some(json!({"start_orientation_score": start_score, "symmetry": null})),
            warning: Some(warning),
        });
    };
    let flipped = InitialMaps {
        p2p_12: initial.p2p_12.iter().map(|&w| symmetry[w]).collect(),
        p2p_21: symmetry.iter().map(|&w| initial.p2p_21[w]).collect(),
    };
    let mut candidates = Vec::with_capacity(2);
    for (name, start) in [
        ("as given", initial),
        ("composed with the symmetry", flipped),
    ] {
        let (result, start) = plain(start, progress)?;
        let (orientation, _) = orientation_score(shape_1, shape_2, &result.p2p_12)?;
        let scored = ScoredHypothesis {
            name: name.to_string(),
            quality: quality(&result),
            orientation_score: orientation,
            distortion: None,
            descriptor_error: None,
            final_score: None,
        };
        candidates.push((result, start, scored));
    }
    let scores: Vec<ScoredHypothesis> = candidates.iter().map(|c| c.2.clone()).collect();
    let kept = best_index(&scores);
    let (result, initial, scored) = candidates.swap_remove(kept);
    let warning = format!(
        "the initial map looks mirrored (orientation score {start_score:.2}): it was also refined \
         composed with the target's left/right symmetry, and the map refined from the start {} \
         is kept (orientation score {:.2}; see summary.json guidance.mirror_repair)",
        scored.name, scored.orientation_score
    );
    let info = json!({
        "start_orientation_score": start_score,
        "symmetry": symmetry_score,
        "refined": scores,
        "kept": scored.name,
    });
    Ok(Repaired {
        result,
        initial,
        info: Some(info),
        warning: Some(warning),
    })
}

/// What [`solve_repairing`] gives.
pub(crate) struct Repaired {
    pub result: MatchResult,
    /// The start the kept map was refined from.
    pub initial: InitialMaps,
    /// The summary's `guidance.mirror_repair`, when the repair was tried.
    pub info: Option<Value>,
    pub warning: Option<String>,
}
