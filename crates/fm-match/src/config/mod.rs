//! The solver configuration: every parameter of ZoomOut, Discrete
//! Optimization and the smooth method, the named presets of docs/algorithm.md
//! (section 5) and partial TOML overrides on top of a preset.
//!
//! A TOML file names a preset and overrides some of its keys:
//!
//! ```toml
//! preset = "dirichlet"
//! nit = 8
//! [smooth]
//! smooth_weight = 1e-2
//! ```
//!
//! Every key must exist in the configuration (a typo is an error naming the
//! key); tables merge key by key, so unspecified keys keep the preset's value.
//! The smoothness energy's own parameters are the table named after it
//! (`[smooth.rhm] bij_weight = 1e4`; see `fm_energies::smooth::SmoothParams`
//! for its keys, including the flat ones of earlier files).

use crate::guidance::{LandmarkConfig, OrientationConfig};
use crate::MatchError;
use fm_energies::smooth::{registry, SmoothParams};
use fm_energies::spectral::SpectralTerms;
use serde::{Deserialize, Serialize};

mod oriented;
mod toml_file;

use oriented::{oriented, ORIENTED_PRESETS};

/// The presets without a smoothness energy; every registered energy
/// (`fm_energies::smooth::ENERGIES`) adds the smooth preset of its name.
const SPECTRAL_PRESETS: [&str; 2] = ["zoomout", "bijective_zoomout"];

/// The preset names accepted by [`SolverConfig::preset`]: the paper's first,
/// in the order of docs/algorithm.md (`zoomout`, `bijective_zoomout`, then
/// one per registered smoothness energy: `dirichlet`, `rhm`, `arap`, `nicp`,
/// `shells`), then ours (`rhm_oriented`, `dirichlet_oriented`).
pub fn preset_names() -> Vec<&'static str> {
    SPECTRAL_PRESETS
        .into_iter()
        .chain(registry::names())
        .chain(ORIENTED_PRESETS.iter().map(|(name, _)| *name))
        .collect()
}

/// The preset names for a help text: `"zoomout, bijective_zoomout, ..., shells"`.
pub fn preset_help() -> String {
    preset_names().join(", ")
}

/// How the functional maps are updated from the pointwise maps at each inner
/// iteration (docs/algorithm.md section 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FmapUpdateKind {
    /// `C_12 = Phi_2^T A_2 Pi_21 Phi_1` (ZoomOut).
    Single,
    /// The weighted bijective update with `w = bij_weight / couple_weight`
    /// (Discrete Optimization and every smooth preset).
    Bijective,
}

/// Which pointwise maps the solver refines at every iteration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Directions {
    /// Both `p2p_12` and `p2p_21`, each with its own functional map (every
    /// preset; needed by the bijective terms and the smooth method).
    #[default]
    Both,
    /// Only `p2p_21` (target to source) and `C_12`, as classic ZoomOut
    /// does: half the work when the two directions do not interact (single
    /// functional-map update, no bijectivity term, no smoothness energy).
    /// `C_21` is reported as `C_12^T` (the inverse of an orthogonal map),
    /// and `p2p_12` is computed once, at the last iteration, from it.
    TargetToSource,
}

/// The functional-map update.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FmapConfig {
    /// Single or weighted bijective.
    pub update: FmapUpdateKind,
    /// Weight of the bijectivity term of the bijective update (the
    /// reference's spectral `bij_weight`).
    pub bij_weight: f64,
    /// Weight of the coupling term of the bijective update (the reference's
    /// spectral `couple_weight`); the update uses `bij_weight / couple_weight`.
    pub couple_weight: f64,
    /// Replace each C by `U V^T` of its SVD after the update.
    pub orthogonalize: bool,
}

impl FmapConfig {
    /// The weight `w` of [`fm_energies::fmap_update::fmap_bijective`].
    pub fn bijective_w(&self) -> f64 {
        self.bij_weight / self.couple_weight
    }
}

/// Nearest-neighbour search options of the pointwise updates. The maps do
/// not depend on them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KnnConfig {
    /// Run the two directions' updates (fmap, smoothness, nearest
    /// neighbours) in parallel with rayon.
    pub parallel_directions: bool,
    /// Approximate distances with an f32 GEMM and re-rank the candidates in
    /// f64 (faster); false uses an f64 GEMM. Both give the exact answer.
    pub f32_gemm: bool,
    /// Pass the previous map to the nearest-neighbour search as a hint
    /// (same exact answer; the pruned search starts from tighter bounds).
    #[serde(default = "yes")]
    pub warm_start: bool,
}

fn yes() -> bool {
    true
}

impl Default for KnnConfig {
    fn default() -> Self {
        KnnConfig {
            parallel_directions: true,
            f32_gemm: true,
            warm_start: true,
        }
    }
}

impl KnnConfig {
    /// The options of `fm_spectral::knn::nearest_neighbors_with`.
    pub fn options(&self) -> fm_spectral::knn::KnnOptions {
        fm_spectral::knn::KnnOptions {
            precision: if self.f32_gemm {
                fm_spectral::knn::Precision::F32Rerank
            } else {
                fm_spectral::knn::Precision::F64
            },
            ..Default::default()
        }
    }
}

/// Everything the solver needs besides the shapes and the initial maps.
///
/// Build one with [`SolverConfig::preset`], change fields directly or through
/// [`SolverConfig::with_toml`]; [`crate::solver::solve`] validates it.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverConfig {
    /// The preset this configuration started from (informational).
    pub preset: String,
    /// First spectral size k.
    pub k_init: usize,
    /// Increase of k per outer iteration (ignored when `k_max` is set).
    pub step: usize,
    /// Number of outer iterations after the first: k takes nit+1 values.
    pub nit: usize,
    /// Inner iterations at each k.
    pub n_inner: usize,
    /// Refine both pointwise maps (default) or only `p2p_21`.
    #[serde(default)]
    pub directions: Directions,
    /// Last k; when set, k goes from `k_init` to `k_max` in nit+1 values,
    /// geometrically if `log_space`, else linearly (and `step` is ignored).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_max: Option<usize>,
    /// Geometric spacing of k when `k_max` is set.
    pub log_space: bool,
    /// After the last iteration, also compute vertex-to-point ("precise")
    /// maps by projecting onto triangles in the final embedding.
    pub precise_final: bool,
    /// Weights of the spectral embedding blocks of the pointwise update.
    pub spectral: SpectralTerms,
    /// The functional-map update.
    pub fmap: FmapConfig,
    /// The smoothness energy of the smooth method, with the schedule of its
    /// primal block (`sm_weight_range`, `normalize_terms`); `None` for
    /// ZoomOut and Discrete Optimization.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub smooth: Option<SmoothParams>,
    /// Nearest-neighbour options.
    pub knn: KnnConfig,
    /// The orientation penalty of the functional-map updates (off unless
    /// `weight > 0` and the guidance has operators).
    #[serde(default)]
    pub orientation: OrientationConfig,
    /// How landmark pairs bind the refinement (off unless set and the
    /// guidance has landmarks).
    #[serde(default)]
    pub landmarks: LandmarkConfig,
}

fn spectral_terms(
    couple: f64,
    orth_couple: f64,
    bijective: f64,
    normalize_terms: bool,
    global_reweight: f64,
) -> SpectralTerms {
    SpectralTerms {
        couple,
        orth_couple,
        bijective,
        conformal: 0.0,
        descriptor: 0.0,
        normalize_terms,
        global_reweight,
    }
}

impl SolverConfig {
    /// The named preset (docs/algorithm.md section 5; `shells` from the seed's
    /// section 5). Error listing the valid names for an unknown one.
    ///
    /// - `zoomout`: docs/algorithm.md's row (the reference's Discrete-Optimization
    ///   `zoomout`): single C, coupling + orthogonal coupling, k = 20, 25, ...,
    ///   100, one inner iteration. Classic ZoomOut is `[spectral] couple = 0`
    ///   (with `directions = "target_to_source"` to refine `p2p_21` alone, as
    ///   pyFM).
    /// - `bijective_zoomout`: Discrete Optimization: coupling + orthogonal
    ///   coupling + bijectivity, weighted bijective C, same schedule.
    /// - `dirichlet`, `rhm`, `arap`, `nicp`, `shells`: the smooth method with
    ///   that smoothness energy, k = 10, 15, ..., 60, five inner iterations,
    ///   weighted bijective C, normalized spectral terms reweighted by 0.25.
    pub fn preset(name: &str) -> Result<SolverConfig, MatchError> {
        let zoomout_schedule = |preset: &str, spectral, fmap| SolverConfig {
            preset: preset.to_string(),
            k_init: 20,
            step: 5,
            nit: 16,
            n_inner: 1,
            directions: Directions::Both,
            k_max: None,
            log_space: false,
            spectral,
            fmap,
            smooth: None,
            precise_final: false,
            knn: KnnConfig::default(),
            orientation: OrientationConfig::default(),
            landmarks: LandmarkConfig::default(),
        };
        let bijective_fmap = FmapConfig {
            update: FmapUpdateKind::Bijective,
            bij_weight: 1.0,
            couple_weight: 1.0,
            orthogonalize: false,
        };
        let smooth_preset = |preset: &str, orth_couple: f64, smooth: SmoothParams| SolverConfig {
            preset: preset.to_string(),
            k_init: 10,
            step: 5,
            nit: 10,
            n_inner: 5,
            directions: Directions::Both,
            k_max: None,
            log_space: true,
            spectral: spectral_terms(1.0, orth_couple, 1.0, true, 0.25),
            fmap: bijective_fmap.clone(),
            // The reference's smoothness weights (smoothFM v1); Shells is not
            // in the reference: the seed's section 5 (coupling 1e-3, gamma
            // from 0.1 to 1).
            smooth: Some(smooth),
            precise_final: false,
            knn: KnnConfig::default(),
            orientation: OrientationConfig::default(),
            landmarks: LandmarkConfig::default(),
        };
        if let Some((_, base)) = ORIENTED_PRESETS
            .iter()
            .find(|(oriented, _)| *oriented == name)
        {
            return Ok(oriented(SolverConfig::preset(base)?, name));
        }
        let config = match name {
            // docs/algorithm.md's `zoomout` row (the reference's Discrete-Optimization
            // preset): coupling plus orthogonal coupling. It reproduces the
            // reference maps exactly from the same init; classic pyFM ZoomOut
            // (orthogonal coupling only) is this preset with `[spectral] couple = 0`.
            "zoomout" => zoomout_schedule(
                name,
                spectral_terms(1.0, 1.0, 0.0, false, 1.0),
                FmapConfig {
                    update: FmapUpdateKind::Single,
                    bij_weight: 0.0,
                    couple_weight: 1.0,
                    orthogonalize: false,
                },
            ),
            "bijective_zoomout" => zoomout_schedule(
                name,
                spectral_terms(1.0, 1.0, 1.0, false, 1.0),
                bijective_fmap.clone(),
            ),
            other => match registry::find(other) {
                // Each energy's preset: its reference weights, and the
                // orthogonal coupling the reference pairs it with.
                Ok(entry) => smooth_preset(name, entry.preset_orth_couple, entry.reference()),
                Err(_) => {
                    return Err(MatchError::UnknownPreset {
                        name: other.to_string(),
                        valid: preset_help(),
                    })
                }
            },
        };
        Ok(config)
    }

    /// The values of k of the outer loop (nit+1 of them), docs/algorithm.md
    /// section 4: `k_init + step * t` for t = 0..=nit, or from `k_init` to
    /// `k_max` geometrically (`log_space`) or linearly.
    pub fn k_schedule(&self) -> Vec<usize> {
        let n = self.nit + 1;
        match self.k_max {
            None => (0..n).map(|t| self.k_init + self.step * t).collect(),
            Some(k_max) => {
                let spaced = spaced_values(self.k_init as f64, k_max as f64, n, self.log_space);
                // Truncation as numpy's integer geomspace/linspace, with the
                // endpoints exact and a tolerance against 59.999... -> 59.
                spaced
                    .iter()
                    .enumerate()
                    .map(|(t, &x)| {
                        if t == 0 {
                            self.k_init
                        } else if t + 1 == n {
                            k_max
                        } else {
                            (x + 1e-9).floor() as usize
                        }
                    })
                    .collect()
            }
        }
    }

    /// The factor `gamma_t` of the primal block at each of the nit+1 values
    /// of k: geometric from `sm_weight_range[0]` to `[1]`. Empty for
    /// configurations without a smoothness energy.
    pub fn gamma_schedule(&self) -> Vec<f64> {
        match &self.smooth {
            None => Vec::new(),
            Some(sm) => spaced_values(
                sm.sm_weight_range[0],
                sm.sm_weight_range[1],
                self.nit + 1,
                true,
            ),
        }
    }

    /// The largest k of the schedule (the basis size the shapes need).
    pub fn max_k(&self) -> usize {
        self.k_schedule().into_iter().max().unwrap_or(0)
    }

    /// Check every parameter's range. Called by [`SolverConfig::with_toml`]
    /// and by the solver.
    pub fn validate(&self) -> Result<(), MatchError> {
        let bad = |message: String| Err(MatchError::Config(message));
        if self.k_init == 0 {
            return bad("k_init must be at least 1".into());
        }
        if self.n_inner == 0 {
            return bad("n_inner must be at least 1".into());
        }
        if let Some(k_max) = self.k_max {
            if k_max < self.k_init {
                return bad(format!(
                    "k_max = {k_max} is below k_init = {}; k_max must be >= k_init",
                    self.k_init
                ));
            }
        }
        let s = &self.spectral;
        for (name, w) in [
            ("spectral.couple", s.couple),
            ("spectral.orth_couple", s.orth_couple),
            ("spectral.bijective", s.bijective),
            ("spectral.conformal", s.conformal),
            ("spectral.descriptor", s.descriptor),
            ("spectral.global_reweight", s.global_reweight),
            ("fmap.bij_weight", self.fmap.bij_weight),
            ("orientation.weight", self.orientation.weight),
            (
                "orientation.final_weight",
                self.orientation.final_weight.unwrap_or(0.0),
            ),
            ("landmarks.weight", self.landmarks.weight),
        ] {
            if !(w.is_finite() && w >= 0.0) {
                return bad(format!("{name} = {w}: weights must be finite and >= 0"));
            }
        }
        if s.couple + s.orth_couple + s.bijective + s.conformal + s.descriptor <= 0.0
            && self.smooth.is_none()
        {
            return bad(
                "every spectral weight is 0 and there is no smoothness energy: the pointwise \
                 update has nothing to minimize"
                    .into(),
            );
        }
        if s.descriptor > 0.0 {
            return bad(
                "spectral.descriptor > 0 is not supported by the solver (it has no descriptors); \
                 use descriptors for the initialization instead"
                    .into(),
            );
        }
        if self.orientation.is_on()
            && (self.orientation.k == 0
                || self.orientation.max_descriptors == 0
                || self.orientation.cg_iterations == 0)
        {
            return bad(format!(
                "orientation.weight = {} needs orientation.k, orientation.max_descriptors and \
                 orientation.cg_iterations >= 1 (got {}, {}, {})",
                self.orientation.weight,
                self.orientation.k,
                self.orientation.max_descriptors,
                self.orientation.cg_iterations
            ));
        }
        if self.directions == Directions::TargetToSource {
            let coupled = [
                (
                    self.fmap.update == FmapUpdateKind::Bijective,
                    "fmap.update = \"bijective\"",
                ),
                (s.bijective > 0.0, "spectral.bijective > 0"),
                (self.smooth.is_some(), "a smoothness energy ([smooth])"),
            ];
            if let Some((_, what)) = coupled.iter().find(|(on, _)| *on) {
                return bad(format!(
                    "directions = \"target_to_source\" refines one map alone, but {what} couples \
                     the two directions; use directions = \"both\" (the default)"
                ));
            }
        }
        if self.fmap.update == FmapUpdateKind::Bijective
            && !(self.fmap.couple_weight.is_finite() && self.fmap.couple_weight > 0.0)
        {
            return bad(format!(
                "fmap.couple_weight = {}: the bijective update divides by it, so it must be > 0",
                self.fmap.couple_weight
            ));
        }
        if let Some(sm) = &self.smooth {
            // Its messages name the keys of [smooth] ("rhm.bij_weight = ...").
            sm.validate()
                .map_err(|e| MatchError::Config(format!("smooth.{e}")))?;
        }
        Ok(())
    }
}

/// `n` values from `a` to `b`, geometric or linear (numpy geomspace /
/// linspace with the endpoint).
fn spaced_values(a: f64, b: f64, n: usize, geometric: bool) -> Vec<f64> {
    if n == 1 {
        return vec![a];
    }
    (0..n)
        .map(|t| {
            let s = t as f64 / (n - 1) as f64;
            if t + 1 == n {
                b
            } else if geometric {
                a * (b / a).powf(s)
            } else {
                a + (b - a) * s
            }
        })
        .collect()
}

#[cfg(test)]
mod tests;
