//! All metrics of one map at once, in the user's original ids, as a typed
//! [`Metrics`] record or as the JSON object `fm eval --json` prints and
//! `fm match` adds to its `summary.json` ([`metrics_json`]).

use crate::ground_truth::GroundTruth;
use crate::metrics::{
    bijectivity_errors_many, conformal_distortion, coverage, cumulative_curve, default_thresholds,
    dirichlet_energy, geodesic_errors_many, identity_dirichlet_energy, mean, CumulativeCurve,
};
use crate::EvalError;
use fm_mesh::geodesic::GeodesicMethod;
use fm_spectral::Shape;

/// What [`evaluate`] computes besides the always-computed metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricOptions {
    /// Geodesics of `accuracy` and `bijectivity` (default: heat, robust).
    pub geodesics: GeodesicMethod,
    /// Also report `accuracy_dijkstra` when the main geodesics are heat
    /// (default false).
    pub also_dijkstra: bool,
    /// Largest threshold of the cumulative error curve (x100 units, default
    /// 25) and its number of steps (default 100); `curve_steps = 0` skips
    /// the curve.
    pub curve_max: f64,
    pub curve_steps: usize,
    /// Keep the per-pair geodesic errors of `accuracy` in
    /// [`Metrics::errors`] (default false: one value per ground-truth pair),
    /// for pictures of them without computing the geodesics again.
    pub keep_errors: bool,
}

impl Default for MetricOptions {
    fn default() -> Self {
        MetricOptions {
            geodesics: GeodesicMethod::default(),
            also_dijkstra: false,
            curve_max: 25.0,
            curve_steps: 100,
            keep_errors: false,
        }
    }
}

/// The metrics of a map (docs/algorithm.md section 7); see [`crate::metrics`]
/// for each formula. Geodesic figures are x100, in units of sqrt(area).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// Mean geodesic error on TGT over the GT pairs (lower is better).
    pub accuracy: f64,
    /// The same with edge-graph Dijkstra distances, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accuracy_dijkstra: Option<f64>,
    /// Mean d_SRC(x, T_21(T_12(x))) over SRC vertices; only with a map back.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bijectivity: Option<f64>,
    /// % of TGT area (lumped vertex areas) hit by the map (higher is better).
    pub coverage: f64,
    /// Dirichlet energy tr((Pi X)^T W (Pi X)) (lower is smoother).
    pub smoothness: f64,
    /// smoothness / energy of the identity of SRC (1 = as smooth as SRC).
    pub smoothness_ratio: f64,
    /// Area-weighted mean sigma_max / sigma_min over non-collapsed SRC faces.
    pub conformal: f64,
    /// Median sigma_max / sigma_min over the same faces.
    pub conformal_median: f64,
    /// Area-weighted mean MIPS energy over the same faces.
    pub conformal_mips: f64,
    /// Fraction of SRC area in faces the map collapses, in [0, 1].
    pub conformal_collapsed_fraction: f64,
    /// Number of GT pairs the accuracy averages over.
    pub n_gt_points: usize,
    /// `heat` or `dijkstra`.
    pub geodesics: String,
    /// Wall seconds of the method that produced the map, when known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seconds: Option<f64>,
    /// Cumulative error curve of the accuracy errors.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub curve: Option<CumulativeCurve>,
    /// The accuracy's per-pair errors (x100), in the order of the ground
    /// truth's pairs, with [`MetricOptions::keep_errors`]; never serialized.
    #[serde(skip)]
    pub errors: Option<Vec<f64>>,
}

/// Every metric of `p2p_12` (and of the round trip with `p2p_21` if given),
/// in processed ids: `p2p_12` n_src entries (processed TGT vertex of each
/// processed SRC vertex), `p2p_21` n_tgt entries, `gt_pairs` processed
/// `(SRC vertex, TGT vertex)` pairs.
pub fn evaluate_processed(
    src: &Shape,
    tgt: &Shape,
    p2p_12: &[usize],
    p2p_21: Option<&[usize]>,
    gt_pairs: &[(usize, usize)],
    opts: &MetricOptions,
) -> Result<Metrics, EvalError> {
    Ok(
        evaluate_many_processed(src, tgt, &[(p2p_12, p2p_21)], gt_pairs, opts)?
            .pop()
            .expect("one map in, one record out"),
    )
}

/// [`evaluate_processed`] for several maps of the same pair (e.g. every
/// method's output): each distinct geodesic source is solved once for all
/// of them. One record per `(p2p_12, p2p_21)` entry, in order.
pub fn evaluate_many_processed(
    src: &Shape,
    tgt: &Shape,
    maps: &[(&[usize], Option<&[usize]>)],
    gt_pairs: &[(usize, usize)],
    opts: &MetricOptions,
) -> Result<Vec<Metrics>, EvalError> {
    if gt_pairs.is_empty() {
        return Err(EvalError::InvalidArgument(
            "the ground truth has no pair: accuracy is undefined".into(),
        ));
    }
    let maps_12: Vec<&[usize]> = maps.iter().map(|m| m.0).collect();
    let errors = geodesic_errors_many(tgt, &maps_12, gt_pairs, &opts.geodesics)?;
    let dijkstra = match (opts.also_dijkstra, &opts.geodesics) {
        (true, GeodesicMethod::Heat(_)) => Some(geodesic_errors_many(
            tgt,
            &maps_12,
            gt_pairs,
            &GeodesicMethod::Dijkstra,
        )?),
        _ => None,
    };
    let round_trips: Vec<(&[usize], &[usize])> = maps
        .iter()
        .filter_map(|(a, b)| b.map(|b| (*a, b)))
        .collect();
    let mut round_trip_errors =
        bijectivity_errors_many(src, &round_trips, &opts.geodesics)?.into_iter();
    let identity = identity_dirichlet_energy(src);
    let mut out = Vec::with_capacity(maps.len());
    for (i, &(p2p_12, p2p_21)) in maps.iter().enumerate() {
        let bijectivity = p2p_21
            .and_then(|_| round_trip_errors.next())
            .map(|e| mean(&e));
        let smoothness = dirichlet_energy(src, tgt, p2p_12)?;
        let conformal = conformal_distortion(src, tgt, p2p_12)?;
        let curve = (opts.curve_steps > 0).then(|| {
            cumulative_curve(
                &errors[i],
                &default_thresholds(opts.curve_max, opts.curve_steps),
            )
        });
        out.push(Metrics {
            accuracy: mean(&errors[i]),
            accuracy_dijkstra: dijkstra.as_ref().map(|d| mean(&d[i])),
            bijectivity,
            coverage: coverage(tgt, p2p_12)?,
            smoothness,
            smoothness_ratio: smoothness / identity,
            conformal: conformal.mean,
            conformal_median: conformal.median,
            conformal_mips: conformal.mips_mean,
            conformal_collapsed_fraction: conformal.collapsed_area_fraction,
            n_gt_points: gt_pairs.len(),
            geodesics: opts.geodesics.name().to_string(),
            seconds: None,
            curve,
            errors: opts.keep_errors.then(|| errors[i].clone()),
        });
    }
    Ok(out)
}

/// Every metric of a map given in the user's ORIGINAL ids.
///
/// `map_12`: one entry per original SRC vertex, an original TGT vertex (the
/// `src_to_tgt.txt` of `fm match`); `map_21`: one per original TGT vertex,
/// an original SRC vertex; `gt`: pairs in original ids. Metrics are computed
/// on the processed meshes (vertices dropped by preprocessing are
/// represented by their nearest kept vertex).
pub fn evaluate(
    src: &Shape,
    tgt: &Shape,
    map_12: &[usize],
    map_21: Option<&[usize]>,
    gt: &GroundTruth,
    opts: &MetricOptions,
) -> Result<Metrics, EvalError> {
    if gt.n_src() != src.n_original() || gt.n_tgt() != tgt.n_original() {
        return Err(EvalError::InvalidArgument(format!(
            "the ground truth is for meshes of {} and {} vertices, but the meshes have {} and {}",
            gt.n_src(),
            gt.n_tgt(),
            src.n_original(),
            tgt.n_original()
        )));
    }
    let p2p_12 = src.map_from_original(map_12, tgt, "source-to-target map")?;
    let p2p_21 = match map_21 {
        Some(m) => Some(tgt.map_from_original(m, src, "target-to-source map")?),
        None => None,
    };
    let gt_pairs = src.pairs_to_processed(gt.as_pairs(), tgt, "ground truth")?;
    evaluate_processed(
        src,
        tgt,
        p2p_12.as_slice(),
        p2p_21.as_ref().map(|m| m.as_slice()),
        &gt_pairs,
        opts,
    )
}

/// The metrics JSON object of `fm eval --json` and of the `metrics` entry of
/// `fm match`'s `summary.json`, for the maps of a match.
///
/// `shape_1` (SRC) and `shape_2` (TGT) are the matching shapes;
/// `p2p_12` (n1 entries) and `p2p_21` (n2 entries) are in their *processed*
/// ids, as the solver returns them; `gt` is in original ids. Keys:
/// `accuracy`, `bijectivity`, `coverage`, `smoothness`, `smoothness_ratio`,
/// `conformal`, `n_gt_points`, plus `conformal_median`, `conformal_mips`,
/// `conformal_collapsed_fraction`, `geodesics` and (with
/// `opts.also_dijkstra`) `accuracy_dijkstra`.
pub fn metrics_json(
    shape_1: &Shape,
    shape_2: &Shape,
    p2p_12: &[usize],
    p2p_21: &[usize],
    gt: &GroundTruth,
    opts: &MetricOptions,
) -> Result<serde_json::Value, EvalError> {
    let gt_pairs = shape_1.pairs_to_processed(gt.as_pairs(), shape_2, "ground truth")?;
    let opts = MetricOptions {
        curve_steps: 0,
        ..opts.clone()
    };
    let metrics = evaluate_processed(shape_1, shape_2, p2p_12, Some(p2p_21), &gt_pairs, &opts)?;
    Ok(to_json(&metrics))
}

/// The JSON object of a [`Metrics`] record (without the curve's arrays
/// unless it was computed).
pub fn to_json(metrics: &Metrics) -> serde_json::Value {
    serde_json::to_value(metrics).expect("metrics always serialize")
}
