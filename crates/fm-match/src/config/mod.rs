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

use crate::MatchError;
use fm_energies::smooth::{registry, SmoothParams};
use fm_energies::spectral::SpectralTerms;
use serde::{Deserialize, Serialize};

mod toml_file;

/// The presets without a smoothness energy; every registered energy
/// (`fm_energies::smooth::ENERGIES`) adds the smooth preset of its name.
const SPECTRAL_PRESETS: [&str; 2] = ["zoomout", "bijective_zoomout"];

/// The preset names accepted by [`SolverConfig::preset`], in the order of
/// docs/algorithm.md: `zoomout`, `bijective_zoomout`, then one per registered
/// smoothness energy (`dirichlet`, `rhm`, `arap`, `nicp`, `shells`).
pub fn preset_names() -> Vec<&'static str> {
    SPECTRAL_PRESETS
        .into_iter()
        .chain(registry::names())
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
        };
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
mod tests {
    use super::*;

    #[test]
    fn every_preset_builds_and_validates() {
        for name in preset_names() {
            let c = SolverConfig::preset(name).unwrap();
            c.validate().unwrap();
            assert_eq!(&c.preset, name);
            assert_eq!(c.k_schedule().len(), c.nit + 1);
        }
    }

    #[test]
    fn preset_values_match_the_reference_table() {
        let z = SolverConfig::preset("zoomout").unwrap();
        assert_eq!((z.k_init, z.step, z.nit, z.n_inner), (20, 5, 16, 1));
        assert_eq!(z.spectral.couple, 1.0);
        assert_eq!(z.spectral.orth_couple, 1.0);
        assert_eq!(z.fmap.update, FmapUpdateKind::Single);
        assert!(z.smooth.is_none());
        assert_eq!(z.k_schedule().last(), Some(&100));

        let d = SolverConfig::preset("dirichlet").unwrap();
        assert_eq!((d.k_init, d.step, d.nit, d.n_inner), (10, 5, 10, 5));
        assert_eq!(d.spectral.global_reweight, 0.25);
        assert!(d.spectral.normalize_terms);
        assert_eq!(d.spectral.orth_couple, 1.0);
        let sm = d.smooth.as_ref().unwrap();
        assert_eq!(sm.kind(), "dirichlet");
        assert_eq!(sm.smooth_weight, 1e-3);
        assert_eq!(sm.sm_weight_range, [1e-2, 1.0]);
        assert_eq!(
            d.k_schedule(),
            vec![10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60]
        );

        let r = SolverConfig::preset("rhm").unwrap();
        let bij = |c: &SolverConfig| {
            let sm = c.smooth.as_ref().unwrap();
            sm.energy_params::<fm_energies::smooth::RhmParams>()
                .unwrap()
                .bij_weight
        };
        assert_eq!(bij(&r), 1e4);
        assert_eq!(r.spectral.orth_couple, 0.0);
        let n = SolverConfig::preset("nicp").unwrap();
        let nicp = n.smooth.as_ref().unwrap();
        let nicp = nicp.energy_params::<fm_energies::smooth::NicpParams>();
        assert_eq!(nicp.unwrap().skew_weight, 1e3);
        let a = SolverConfig::preset("arap").unwrap();
        assert_eq!(a.smooth.as_ref().unwrap().smooth_weight, 1e2);
        let s = SolverConfig::preset("shells").unwrap();
        assert_eq!(s.smooth.as_ref().unwrap().couple_weight, 1e-3);
    }

    #[test]
    fn unknown_preset_lists_the_valid_names() {
        let e = SolverConfig::preset("zoomin").unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("zoomin"), "{msg}");
        for name in preset_names() {
            assert!(msg.contains(name), "{msg}");
        }
    }

    #[test]
    fn gamma_grows_geometrically_over_the_k_values() {
        let d = SolverConfig::preset("dirichlet").unwrap();
        let g = d.gamma_schedule();
        assert_eq!(g.len(), 11);
        assert!((g[0] - 1e-2).abs() < 1e-15);
        assert!((g[10] - 1.0).abs() < 1e-15);
        let ratio = g[1] / g[0];
        for w in g.windows(2) {
            assert!((w[1] / w[0] - ratio).abs() < 1e-12);
        }
        assert!((ratio - 10f64.powf(0.2)).abs() < 1e-12);
    }

    #[test]
    fn k_max_gives_geometric_or_linear_schedules() {
        let mut c = SolverConfig::preset("zoomout").unwrap();
        c.k_init = 10;
        c.nit = 4;
        c.k_max = Some(160);
        c.log_space = true;
        assert_eq!(c.k_schedule(), vec![10, 20, 40, 80, 160]);
        c.log_space = false;
        assert_eq!(c.k_schedule(), vec![10, 47, 85, 122, 160]);
    }

    #[test]
    fn toml_overrides_merge_on_the_named_preset() {
        let c = SolverConfig::from_toml_str(
            "preset = \"dirichlet\"\nnit = 8\n[smooth]\nsmooth_weight = 1e-2\n",
        )
        .unwrap();
        assert_eq!(c.nit, 8);
        assert_eq!(c.k_init, 10);
        let sm = c.smooth.unwrap();
        assert_eq!(sm.smooth_weight, 1e-2);
        // Untouched keys of the same table keep the preset's values.
        assert_eq!(sm.couple_weight, 1.0);
        assert_eq!(sm.sm_weight_range, [1e-2, 1.0]);

        let z = SolverConfig::preset("dirichlet")
            .unwrap()
            .with_toml("preset = 'zoomout'\n[spectral]\ncouple = 0\n")
            .unwrap();
        assert_eq!(z.preset, "zoomout");
        assert_eq!(z.spectral.couple, 0.0);
        assert!(z.smooth.is_none());
    }

    #[test]
    fn unknown_keys_are_named() {
        let e = SolverConfig::from_toml_str("nitt = 3").unwrap_err();
        assert!(
            matches!(&e, MatchError::UnknownConfigKey { key, .. } if key == "nitt"),
            "{e}"
        );
        assert!(e.to_string().contains("nit"));
        let e = SolverConfig::from_toml_str("[smooth]\nsmoth_weight = 1").unwrap_err();
        assert!(
            matches!(&e, MatchError::UnknownConfigKey { key, .. } if key == "smooth.smoth_weight"),
            "{e}"
        );
        let e = SolverConfig::from_toml_str("[spectral]\nbij = 1").unwrap_err();
        assert!(e.to_string().contains("spectral.bij"), "{e}");
    }

    #[test]
    fn bad_values_and_syntax_are_errors() {
        assert!(SolverConfig::from_toml_str("nit = \"ten\"").is_err());
        assert!(SolverConfig::from_toml_str("nit = ").is_err());
        assert!(SolverConfig::from_toml_str("preset = 'nope'").is_err());
        assert!(SolverConfig::from_toml_str("n_inner = 0").is_err());
        let e = SolverConfig::from_toml_str("[smooth]\nsm_weight_range = [0.0, 1.0]").unwrap_err();
        assert!(e.to_string().contains("sm_weight_range"), "{e}");
        let e = SolverConfig::from_toml_str("[spectral]\ncouple = -1").unwrap_err();
        assert!(e.to_string().contains("spectral.couple"), "{e}");
        let e = SolverConfig::from_toml_str("spectral = 3").unwrap_err();
        assert!(e.to_string().contains("spectral"), "{e}");
        // A smooth section on a preset without one must name its kind.
        let e = SolverConfig::from_toml_str("preset='zoomout'\n[smooth]\nsmooth_weight = 1")
            .unwrap_err();
        assert!(e.to_string().contains("kind"), "{e}");
        let c = SolverConfig::from_toml_str("preset='zoomout'\n[smooth]\nkind = 'rhm'\n").unwrap();
        let sm = c.smooth.unwrap();
        let rhm = sm.energy_params::<fm_energies::smooth::RhmParams>();
        assert_eq!(rhm.unwrap().bij_weight, 1e4);
    }

    #[test]
    fn energy_parameters_come_from_their_table_or_the_earlier_flat_keys() {
        use fm_energies::smooth::{RhmParams, ShellsParams};
        let bij = |c: &SolverConfig| {
            let sm = c.smooth.as_ref().unwrap();
            sm.energy_params::<RhmParams>().unwrap().bij_weight
        };
        let c =
            SolverConfig::from_toml_str("preset = 'rhm'\n[smooth.rhm]\nbij_weight = 5").unwrap();
        assert_eq!(bij(&c), 5.0);
        // The flat key of earlier files, and the other energies' flat keys
        // (which earlier summaries list for every kind) are accepted.
        let old =
            "preset = 'rhm'\n[smooth]\nrhm_bij_weight = 6\nshells_k = 3\nnicp_skew_weight = 2";
        let c = SolverConfig::from_toml_str(old).unwrap();
        assert_eq!(bij(&c), 6.0);
        // Another kind starts from that energy's reference parameters.
        let c = SolverConfig::from_toml_str("[smooth]\nkind = 'shells'\n[smooth.shells]\nk = 7")
            .unwrap();
        let sm = c.smooth.as_ref().unwrap();
        assert_eq!(sm.couple_weight, 1e-3);
        assert_eq!(sm.energy_params::<ShellsParams>().unwrap().k, 7);
        // Another energy's table, and unknown parameters, are errors naming them.
        let e = SolverConfig::from_toml_str("[smooth.rhm]\nbij_weight = 5").unwrap_err();
        assert!(e.to_string().contains("smooth.rhm"), "{e}");
        let e = SolverConfig::from_toml_str("preset = 'rhm'\n[smooth.rhm]\nbij = 5").unwrap_err();
        assert!(e.to_string().contains("bij"), "{e}");
        let e = SolverConfig::from_toml_str("preset = 'rhm'\n[smooth.rhm]\nbij_weight = -1")
            .unwrap_err();
        assert!(e.to_string().contains("smooth.rhm.bij_weight"), "{e}");
    }

    #[test]
    fn integers_are_accepted_for_float_keys() {
        let c = SolverConfig::from_toml_str("[smooth]\nsmooth_weight = 2").unwrap();
        assert_eq!(c.smooth.unwrap().smooth_weight, 2.0);
    }

    #[test]
    fn a_config_round_trips_through_toml() {
        for name in preset_names() {
            let c = SolverConfig::preset(name).unwrap();
            let text = toml::to_string(&c).unwrap();
            let back = SolverConfig::from_toml_str(&text).unwrap();
            assert_eq!(toml::to_string(&back).unwrap(), text, "{name}");
        }
    }

    #[test]
    fn from_toml_file_names_the_file() {
        let dir = std::env::temp_dir().join(format!("fm-match-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("bad.toml");
        std::fs::write(&path, "preset = 'dirichlet'\nstepp = 3\n").unwrap();
        let e = SolverConfig::from_toml_file(&path).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("bad.toml") && msg.contains("stepp"), "{msg}");
        std::fs::write(&path, "preset = 'arap'\nnit = 3\n").unwrap();
        let c = SolverConfig::from_toml_file(&path).unwrap();
        assert_eq!((c.preset.as_str(), c.nit), ("arap", 3));
        assert!(SolverConfig::from_toml_file(dir.join("missing.toml")).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
