//! Several candidate starts, each refined cheaply and scored without ground
//! truth; the best is the one to refine fully.
//!
//! Two uses:
//! - **landmark-free matching** of near-isometric shapes: candidate landmark
//!   sets from the shapes' geodesic extremities ([`extremities`]), matched
//!   by how well they preserve the distances between them
//!   ([`extremity_hypotheses`]); the tips of a body (head, hands, feet,
//!   tail) are found on each shape alone, but which tip is which is
//!   ambiguous up to the shape's symmetries, so several matchings are
//!   tried;
//! - **the handedness of landmarks**: the same landmarks refined towards an
//!   orientation-preserving and an orientation-reversing map; if the
//!   reversing one is the better map, the landmarks look left/right
//!   swapped ([`handedness`]).
//!
//! The score of a refined hypothesis ([`quality`]) is the sum of the
//! spectral energies of the last iteration (coupling and bijectivity, both
//! directions): how far the pointwise maps are from being explained by
//! functional maps of the given size, i.e. from a near-isometry. It needs
//! no parameter and compares hypotheses of the same pair refined with the
//! same configuration. Hypotheses whose map reverses orientation
//! (confidence orientation score below 0) are ranked after every
//! orientation-preserving one.

use crate::confidence::orientation_score;
use crate::guidance::{
    descriptor_initial_maps, geodesic_distances, wks_descriptors, Guidance, LandmarkPairs,
};
use crate::init::InitialMaps;
use crate::solver::{solve_guided, MatchResult};
use crate::{MatchError, SolverConfig};
use fm_spectral::Shape;

/// The geodesic extremities of a shape: `m` vertices by farthest-point
/// sampling with heat-method distances, starting from the vertex farthest
/// from the vertex nearest the area-weighted centroid (so the result does
/// not depend on the vertex numbering). On bodies the first picks are the
/// tips of the limbs, the head and the tail.
pub fn extremities(shape: &Shape, m: usize) -> Result<Vec<usize>, MatchError> {
    let mesh = shape.mesh();
    let n = mesh.n_vertices();
    if m == 0 || n == 0 {
        return Ok(Vec::new());
    }
    let centroid = fm_mesh::geometry::area_weighted_centroid(mesh);
    let center = (0..n)
        .min_by(|&a, &b| {
            let d = |v: usize| {
                let p = mesh.vertices()[v];
                (0..3).map(|k| (p[k] - centroid[k]).powi(2)).sum::<f64>()
            };
            d(a).total_cmp(&d(b))
        })
        .expect("n > 0");
    let heat = shape.heat(&Default::default())?;
    let argmax = |values: &[f64]| {
        values
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_finite())
            .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)))
            .map_or(0, |(i, _)| i)
    };
    let from_center = heat.distances_from(&[center])?;
    let mut picks = vec![argmax(&from_center)];
    let mut nearest = heat.distances_from(&picks)?;
    while picks.len() < m.min(n) {
        let next = argmax(&nearest);
        if picks.contains(&next) {
            break;
        }
        picks.push(next);
        let from_next = heat.distances_from(&[next])?;
        for (a, b) in nearest.iter_mut().zip(from_next) {
            *a = a.min(b);
        }
    }
    Ok(picks)
}

/// A candidate set of landmark pairs and how well it preserves the
/// distances between its landmarks (lower is better).
#[derive(Debug, Clone, PartialEq)]
pub struct LandmarkHypothesis {
    /// `(S1 vertex, S2 vertex)` pairs, processed ids.
    pub pairs: Vec<(usize, usize)>,
    /// Root mean square difference of the pairwise geodesic distances
    /// between the landmarks, x100 on the unit-area shapes.
    pub distortion: f64,
}

/// Matchings of the `m` extremities of each shape: every bijection between
/// them, ranked by distance distortion, the best `max_hypotheses`.
/// `m` is capped at 7 (5040 bijections).
pub fn extremity_hypotheses(
    shape_1: &Shape,
    shape_2: &Shape,
    m: usize,
    max_hypotheses: usize,
) -> Result<Vec<LandmarkHypothesis>, MatchError> {
    let m = m.min(7);
    let (e_1, e_2) = rayon::join(|| extremities(shape_1, m), || extremities(shape_2, m));
    let (e_1, e_2) = (e_1?, e_2?);
    let m = e_1.len().min(e_2.len());
    let (e_1, e_2) = (&e_1[..m], &e_2[..m]);
    let (d_1, d_2) = rayon::join(
        || geodesic_distances(shape_1, e_1),
        || geodesic_distances(shape_2, e_2),
    );
    let (d_1, d_2) = (d_1?, d_2?);
    // Pairwise distances between the extremities, m x m.
    let between = |d: &ndarray::Array2<f64>, e: &[usize]| -> Vec<Vec<f64>> {
        e.iter()
            .map(|&v| (0..m).map(|j| d[[v, j]]).collect())
            .collect()
    };
    let (b_1, b_2) = (between(&d_1, e_1), between(&d_2, e_2));
    let mut ranked: Vec<(f64, Vec<usize>)> = permutations(m)
        .into_iter()
        .map(|perm| {
            let mut sq = 0.0;
            let mut count = 0usize;
            for i in 0..m {
                for j in i + 1..m {
                    let sym_1 = 0.5 * (b_1[i][j] + b_1[j][i]);
                    let sym_2 = 0.5 * (b_2[perm[i]][perm[j]] + b_2[perm[j]][perm[i]]);
                    sq += (sym_1 - sym_2).powi(2);
                    count += 1;
                }
            }
            (100.0 * (sq / count.max(1) as f64).sqrt(), perm)
        })
        .collect();
    ranked.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    Ok(ranked
        .into_iter()
        .take(max_hypotheses.max(1))
        .map(|(distortion, perm)| LandmarkHypothesis {
            pairs: (0..m).map(|i| (e_1[i], e_2[perm[i]])).collect(),
            distortion,
        })
        .collect())
}

/// Every permutation of `0..m`, in lexicographic order.
fn permutations(m: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    let mut current: Vec<usize> = (0..m).collect();
    loop {
        out.push(current.clone());
        // Next permutation (lexicographic).
        let Some(i) = (1..m).rev().find(|&i| current[i - 1] < current[i]) else {
            break;
        };
        let j = (i..m)
            .rev()
            .find(|&j| current[j] > current[i - 1])
            .expect("exists");
        current.swap(i - 1, j);
        current[i..].reverse();
    }
    out
}

/// The cheap version of `config` a hypothesis is refined with: the
/// schedule cut at `k <= k_max_cheap` (at least two values of k), two
/// inner iterations at each.
pub fn cheap_config(config: &SolverConfig, k_max_cheap: usize) -> SolverConfig {
    let mut cheap = config.clone();
    let ks = config.k_schedule();
    let keep = ks.iter().take_while(|&&k| k <= k_max_cheap).count().max(2);
    cheap.nit = keep.min(ks.len()).saturating_sub(1);
    if let Some(k_max) = config.k_max {
        cheap.k_max = Some(ks.get(cheap.nit).copied().unwrap_or(k_max));
    }
    cheap.n_inner = config.n_inner.min(2);
    // The weight schedules keep their values at the k that remain.
    if config.orientation.final_weight.is_some() {
        let weights = config.orientation.weight_schedule(ks.len());
        cheap.orientation.final_weight = weights.get(cheap.nit).copied();
    }
    if let Some(sm) = cheap.smooth.as_mut() {
        let gammas = config.gamma_schedule();
        if let Some(&g) = gammas.get(cheap.nit) {
            sm.sm_weight_range[1] = g;
        }
    }
    cheap
}

/// The GT-free score of a refined map (lower is better): the sum of the
/// spectral block energies (`coupling`, `orth_coupling`, `bijectivity`,
/// both directions) of the last iteration. NaN without iterations.
pub fn quality(result: &MatchResult) -> f64 {
    result.iterations.last().map_or(f64::NAN, |last| {
        last.energies
            .iter()
            .filter(|(name, _)| {
                ["coupling_", "orth_coupling_", "bijectivity_"]
                    .iter()
                    .any(|p| name.starts_with(p))
            })
            .map(|(_, e)| e)
            .sum()
    })
}

/// One scored hypothesis.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ScoredHypothesis {
    /// What it is (e.g. `"extremities #2"`, `"reversing"`).
    pub name: String,
    /// [`quality`] after the cheap refinement (lower is better).
    pub quality: f64,
    /// Orientation score of the refined `p2p_12`
    /// ([`crate::confidence::orientation_score`]).
    pub orientation_score: f64,
    /// For extremity hypotheses: their distance distortion.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distortion: Option<f64>,
    /// For extremity hypotheses: [`descriptor_error`] of the refined maps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub descriptor_error: Option<f64>,
    /// For the finalists of [`landmark_free`]: the descriptor error divided
    /// by the orientation score (lower is better; see there).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_score: Option<f64>,
}

/// Sort key: orientation-preserving first, then by the final score or
/// else the descriptor error (when scored), then by quality.
fn rank_key(h: &ScoredHypothesis) -> (bool, f64, f64) {
    (
        h.orientation_score < 0.0,
        h.final_score.or(h.descriptor_error).unwrap_or(0.0),
        h.quality,
    )
}

/// Refine each landmark hypothesis cheaply with `config` (geodesic-distance
/// start, its landmarks pinned, orientation operators of its distance
/// fields) and score it. Returns the scores in the hypotheses' order and
/// the index of the best (orientation-preserving first, then lowest
/// quality).
pub fn score_landmark_hypotheses(
    shape_1: &Shape,
    shape_2: &Shape,
    hypotheses: &[LandmarkHypothesis],
    config: &SolverConfig,
    k_max_cheap: usize,
) -> Result<(Vec<ScoredHypothesis>, usize), MatchError> {
    let (scored, _) =
        refine_landmark_hypotheses(shape_1, shape_2, hypotheses, config, k_max_cheap)?;
    let best = best_index(&scored);
    Ok((scored, best))
}

/// [`score_landmark_hypotheses`] without the choice, with the refined maps
/// of every hypothesis.
fn refine_landmark_hypotheses(
    shape_1: &Shape,
    shape_2: &Shape,
    hypotheses: &[LandmarkHypothesis],
    config: &SolverConfig,
    k_max_cheap: usize,
) -> Result<(Vec<ScoredHypothesis>, Vec<InitialMaps>), MatchError> {
    let cheap = cheap_config(config, k_max_cheap);
    let k_wks = cheap.max_k();
    let (w_1, w_2) = rayon::join(
        || wks_descriptors(shape_1, k_wks, N_WKS),
        || wks_descriptors(shape_2, k_wks, N_WKS),
    );
    let (w_1, w_2) = (w_1?, w_2?);
    let mut scored = Vec::with_capacity(hypotheses.len());
    let mut maps = Vec::with_capacity(hypotheses.len());
    for (i, h) in hypotheses.iter().enumerate() {
        let (result, mut score) = refine_hypothesis(shape_1, shape_2, h, &cheap, config)?;
        score.name = format!("extremities #{i}");
        score.descriptor_error = Some(descriptor_error(
            shape_1,
            shape_2,
            (&w_1, &w_2),
            &result.p2p_12,
            &result.p2p_21,
        )?);
        scored.push(score);
        maps.push(InitialMaps {
            p2p_12: result.p2p_12,
            p2p_21: result.p2p_21,
        });
    }
    Ok((scored, maps))
}

/// Number of WKS energies of [`descriptor_error`].
const N_WKS: usize = 50;

/// How far a pair of pointwise maps is from preserving the descriptors
/// `f_1` (n1 x p) and `f_2` (n2 x p): the area-weighted mean of
/// `|f_1(v) - f_2(p2p_12[v])|^2` over S1, relative to the mean of
/// `|f_1(v)|^2`, plus the same from S2; 0 for maps that preserve them
/// exactly. Used with whole-shape WKS: a body matched to its own front/back
/// turned round (which the orientation score cannot see: it keeps the
/// orientation) sends toes to heels and the face to the back of the head.
pub fn descriptor_error(
    shape_1: &Shape,
    shape_2: &Shape,
    (f_1, f_2): (&ndarray::Array2<f64>, &ndarray::Array2<f64>),
    p2p_12: &[usize],
    p2p_21: &[usize],
) -> Result<f64, MatchError> {
    let one_way =
        |from: &ndarray::Array2<f64>, to: &ndarray::Array2<f64>, mass: &[f64], map: &[usize]| {
            let (mut diff, mut norm) = (0.0, 0.0);
            for (v, (&w, &a)) in map.iter().zip(mass).enumerate() {
                let (x, y) = (from.row(v), to.row(w));
                diff += a * x.iter().zip(y).map(|(p, q)| (p - q).powi(2)).sum::<f64>();
                norm += a * x.iter().map(|p| p * p).sum::<f64>();
            }
            if norm > 0.0 {
                diff / norm
            } else {
                0.0
            }
        };
    Ok(one_way(f_1, f_2, shape_1.mass()?, p2p_12) + one_way(f_2, f_1, shape_2.mass()?, p2p_21))
}

/// One landmark hypothesis refined with `cheap` from the geodesic start of
/// its landmarks (pinned; orientation operators as `config`'s
/// `[orientation]` table sizes them), and its score.
fn refine_hypothesis(
    shape_1: &Shape,
    shape_2: &Shape,
    hypothesis: &LandmarkHypothesis,
    cheap: &SolverConfig,
    config: &SolverConfig,
) -> Result<(MatchResult, ScoredHypothesis), MatchError> {
    let (n1, n2) = (shape_1.n_vertices(), shape_2.n_vertices());
    let pairs = LandmarkPairs::new(&hypothesis.pairs, n1, n2, 1)?;
    let guidance = Guidance::from_landmarks(
        shape_1,
        shape_2,
        pairs,
        config.orientation.k,
        config.orientation.max_descriptors,
    )?;
    let start = descriptor_initial_maps(&guidance, n1, n2)?;
    let result = solve_guided(
        shape_1,
        shape_2,
        &start,
        cheap,
        &guidance,
        &mut crate::NoProgress,
    )?;
    let (orientation, _) = orientation_score(shape_1, shape_2, &result.p2p_12)?;
    let scored = ScoredHypothesis {
        name: String::new(),
        quality: quality(&result),
        orientation_score: orientation,
        distortion: Some(hypothesis.distortion),
        descriptor_error: None,
        final_score: None,
    };
    Ok((result, scored))
}

/// An orientation-reversing self-map of `shape` (n entries, `p2p[v]` the
/// vertex standing for v in the mirror image: a body's left/right
/// symmetry), when one is found: the matchings of the shape's extremities
/// with themselves other than the identity, each refined cheaply towards
/// an orientation-reversing map (`options.preset` with its orientation
/// penalty reversed); the reversing one (score below 0) of lowest
/// [`quality`]. `None` when no matching gives a reversing map (a shape
/// without such a symmetry).
pub fn self_symmetry(
    shape: &Shape,
    options: &LandmarkFreeOptions,
) -> Result<Option<(Vec<usize>, ScoredHypothesis)>, MatchError> {
    let hypotheses =
        extremity_hypotheses(shape, shape, options.extremities, options.hypotheses + 1)?;
    let (mut config, _) =
        crate::pipeline::fit_config(&SolverConfig::preset(&options.preset)?, basis_size(shape));
    config.orientation.reversing = true;
    let cheap = cheap_config(&config, options.k_max_cheap);
    let mut best: Option<(Vec<usize>, ScoredHypothesis)> = None;
    for (i, h) in hypotheses.iter().enumerate() {
        if h.pairs.iter().all(|(a, b)| a == b) {
            continue;
        }
        let (result, mut scored) = refine_hypothesis(shape, shape, h, &cheap, &config)?;
        scored.name = format!("self-matching #{i}");
        let better = best
            .as_ref()
            .is_none_or(|(_, b)| scored.quality < b.quality);
        if scored.orientation_score < 0.0 && better {
            best = Some((result.p2p_12, scored));
        }
    }
    Ok(best)
}

/// The index of the best scored hypothesis (0 for an empty list).
pub fn best_index(scored: &[ScoredHypothesis]) -> usize {
    (0..scored.len())
        .min_by(|&a, &b| {
            let (ra, rb) = (rank_key(&scored[a]), rank_key(&scored[b]));
            ra.0.cmp(&rb.0)
                .then(ra.1.total_cmp(&rb.1))
                .then(ra.2.total_cmp(&rb.2))
        })
        .unwrap_or(0)
}

/// The size of the basis computed on `shape` (its vertex count when none
/// is): what a schedule is fitted to.
fn basis_size(shape: &Shape) -> usize {
    shape
        .computed_basis()
        .map_or(shape.n_vertices(), |basis| basis.k())
}

/// Options of the landmark-free start ([`landmark_free`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LandmarkFreeOptions {
    /// Geodesic extremities found on each shape ([`extremities`]), at most
    /// 7.
    pub extremities: usize,
    /// Matchings of them refined cheaply and scored
    /// ([`extremity_hypotheses`]).
    pub hypotheses: usize,
    /// The preset whose cheap versions ([`cheap_config`]) refine and score
    /// each hypothesis (its `[orientation]` table gives the operators).
    pub preset: String,
    /// The largest k of the first, cheap refinement of every hypothesis.
    pub k_max_cheap: usize,
    /// How many of the best hypotheses after it are refined again up to
    /// `k_max_final` and ranked again (the final choice).
    pub finalists: usize,
    /// The largest k of the finalists' refinement (`None`: the preset's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k_max_final: Option<usize>,
    /// Whether the chosen hypothesis's landmarks are pinned in both maps of
    /// the full refinement (as user landmarks are, when the preset pins).
    pub pin: bool,
}

impl Default for LandmarkFreeOptions {
    fn default() -> Self {
        LandmarkFreeOptions {
            extremities: 5,
            hypotheses: 6,
            preset: crate::pipeline::DEFAULT_PRESET.to_string(),
            k_max_cheap: 30,
            finalists: 2,
            k_max_final: None,
            pin: true,
        }
    }
}

/// The outcome of [`landmark_free`].
#[derive(Debug, Clone)]
pub struct LandmarkFreeStart {
    /// The chosen hypothesis's landmark pairs, processed ids.
    pub pairs: Vec<(usize, usize)>,
    /// Its start: the nearest geodesic-distance vectors to its landmarks.
    pub maps: InitialMaps,
    /// Every hypothesis after the cheap refinement, in the order of their
    /// distance distortion.
    pub scores: Vec<ScoredHypothesis>,
    /// The finalists after their second refinement (named as in
    /// `scores`), best first.
    pub finalists: Vec<ScoredHypothesis>,
    /// The index of the chosen one in `scores`.
    pub chosen: usize,
    /// The cheaply refined maps of every hypothesis, in `scores`' order.
    pub refined: Vec<InitialMaps>,
}

/// The landmark-free start of near-isometric shapes (docs/algorithm.md
/// section 6.3): the extremities of each shape, their best matchings by
/// distance distortion, each refined cheaply from its geodesic start with
/// `options.preset` and ranked without ground truth ([`best_index`]:
/// orientation-preserving first, then the lowest [`descriptor_error`] of
/// whole-shape WKS); the best `options.finalists` refined again to a finer
/// k and ranked the same way; the chosen one's landmarks and geodesic
/// start.
///
/// Errors: the preset is unknown, fewer than 3 extremities on a shape,
/// geodesic or basis failures.
pub fn landmark_free(
    shape_1: &Shape,
    shape_2: &Shape,
    options: &LandmarkFreeOptions,
) -> Result<LandmarkFreeStart, MatchError> {
    let hypotheses =
        extremity_hypotheses(shape_1, shape_2, options.extremities, options.hypotheses)?;
    if hypotheses.first().is_none_or(|h| h.pairs.len() < 3) {
        return Err(MatchError::InvalidArgument(format!(
            "the landmark-free start found fewer than 3 geodesic extremities on a shape \
             (asked for {}); give landmarks (--landmarks) or an initial map",
            options.extremities
        )));
    }
    let (config, _) = crate::pipeline::fit_config(
        &SolverConfig::preset(&options.preset)?,
        basis_size(shape_1).min(basis_size(shape_2)),
    );
    let (scores, refined) =
        refine_landmark_hypotheses(shape_1, shape_2, &hypotheses, &config, options.k_max_cheap)?;
    // The finalists: the best after the cheap refinement, refined again.
    let mut order: Vec<usize> = (0..scores.len()).collect();
    order.sort_by(|&a, &b| {
        let best = best_index(&[scores[a].clone(), scores[b].clone()]);
        if best == 0 {
            std::cmp::Ordering::Less
        } else {
            std::cmp::Ordering::Greater
        }
    });
    order.truncate(options.finalists.max(1));
    let k_final = options.k_max_final.unwrap_or(config.max_k());
    let finalist_hypotheses: Vec<LandmarkHypothesis> =
        order.iter().map(|&i| hypotheses[i].clone()).collect();
    let (mut finalists, _) =
        refine_landmark_hypotheses(shape_1, shape_2, &finalist_hypotheses, &config, k_final)?;
    for (f, &i) in finalists.iter_mut().zip(&order) {
        f.name = scores[i].name.clone();
        f.final_score = f
            .descriptor_error
            .map(|e| e / f.orientation_score.max(f64::MIN_POSITIVE));
    }
    let winner = best_index(&finalists);
    let chosen = order[winner];
    let mut ranked: Vec<usize> = (0..finalists.len()).collect();
    ranked.sort_by_key(|&i| i != winner);
    let finalists = ranked.into_iter().map(|i| finalists[i].clone()).collect();
    let pairs = hypotheses[chosen].pairs.clone();
    let landmarks = LandmarkPairs::new(&pairs, shape_1.n_vertices(), shape_2.n_vertices(), 1)?;
    let guidance = Guidance::from_landmarks(shape_1, shape_2, landmarks, 0, 0)?;
    let maps = descriptor_initial_maps(&guidance, shape_1.n_vertices(), shape_2.n_vertices())?;
    Ok(LandmarkFreeStart {
        pairs,
        maps,
        scores,
        finalists,
        chosen,
        refined,
    })
}

/// The handedness check of landmark-guided matching: `guidance`'s
/// landmarks refined cheaply from `start` towards an orientation-preserving
/// and an orientation-reversing map (`config`'s orientation table, its
/// `reversing` flag set both ways). Returns both scores, preserving first;
/// the landmarks look wrong-handed when the reversing map is the better one
/// ([`looks_wrong_handed`]).
pub fn handedness(
    shape_1: &Shape,
    shape_2: &Shape,
    start: &crate::InitialMaps,
    guidance: &Guidance,
    config: &SolverConfig,
    k_max_cheap: usize,
) -> Result<[ScoredHypothesis; 2], MatchError> {
    let run = |reversing: bool| -> Result<ScoredHypothesis, MatchError> {
        let mut cheap = cheap_config(config, k_max_cheap);
        cheap.orientation.reversing = reversing;
        let result = solve_guided(
            shape_1,
            shape_2,
            start,
            &cheap,
            guidance,
            &mut crate::NoProgress,
        )?;
        let (orientation, _) = orientation_score(shape_1, shape_2, &result.p2p_12)?;
        Ok(ScoredHypothesis {
            name: if reversing { "reversing" } else { "preserving" }.into(),
            quality: quality(&result),
            orientation_score: orientation,
            distortion: None,
            descriptor_error: None,
            final_score: None,
        })
    };
    let (preserving, reversing) = rayon::join(|| run(false), || run(true));
    Ok([preserving?, reversing?])
}

/// Whether the reversing hypothesis of [`handedness`] beats the preserving
/// one (lower quality).
pub fn looks_wrong_handed(scores: &[ScoredHypothesis; 2]) -> bool {
    scores[1].quality < scores[0].quality
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutations_are_all_distinct_and_ordered() {
        let p = permutations(4);
        assert_eq!(p.len(), 24);
        assert_eq!(p[0], vec![0, 1, 2, 3]);
        assert_eq!(p[23], vec![3, 2, 1, 0]);
        let set: std::collections::BTreeSet<_> = p.iter().collect();
        assert_eq!(set.len(), 24);
        assert_eq!(permutations(1), vec![vec![0]]);
    }

    #[test]
    fn preserving_hypotheses_rank_first() {
        let h = |q: f64, o: f64| ScoredHypothesis {
            name: String::new(),
            quality: q,
            orientation_score: o,
            distortion: None,
            descriptor_error: None,
            final_score: None,
        };
        assert_eq!(best_index(&[h(1.0, -0.5), h(2.0, 0.5), h(1.5, 0.7)]), 2);
        assert_eq!(best_index(&[h(1.0, -0.5), h(0.5, -0.1)]), 1);
    }
}
