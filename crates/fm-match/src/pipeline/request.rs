//! What a match is asked to do: the two meshes ([`MeshSource`]), how to
//! start ([`crate::pipeline::InitMethod`]) and the options
//! ([`MatchOptions`]: the resolved solver configuration, the Laplacian, the
//! basis size K, threads, preprocessing). Also where a configuration comes
//! from ([`resolve_config`]: a preset and a TOML file of overrides) and how
//! a basis size too large for a small mesh is lowered ([`fit_to_meshes`],
//! [`fit_config`]).

use crate::config::SolverConfig;
use crate::pipeline::InitMethod;
use crate::MatchError;
use fm_mesh::preprocess::PreprocessOptions;
use fm_mesh::{LaplacianKind, TriMesh};
use fm_spectral::eigen::EigenOptions;
use fm_spectral::ShapeOptions;
use std::path::{Path, PathBuf};

/// The preset of a match when neither the caller nor a configuration file
/// names one.
pub const DEFAULT_PRESET: &str = "dirichlet";

/// One of the two meshes of a match.
#[derive(Debug, Clone)]
pub enum MeshSource {
    /// A mesh file (.off, .obj, .ply), read by the match; it is named by
    /// its path in the summary.
    Path(PathBuf),
    /// A mesh in memory (original vertex ids are its vertex order), with
    /// the name the summary gives it.
    Mesh { mesh: TriMesh, name: String },
}

impl MeshSource {
    /// The name of the summary's `source` / `target` entries.
    pub fn name(&self) -> String {
        match self {
            MeshSource::Path(path) => path.display().to_string(),
            MeshSource::Mesh { name, .. } => name.clone(),
        }
    }
}

/// Everything a match needs besides the meshes and the initialization.
#[derive(Debug, Clone)]
pub struct MatchOptions {
    /// The solver configuration (a preset with overrides, already
    /// resolved: see [`resolve_config`]).
    pub config: SolverConfig,
    /// The Laplacian of both shapes (default intrinsic Delaunay).
    pub laplacian: LaplacianKind,
    /// The basis size K of both shapes (default 200, as the reference).
    /// Every k of the schedule must fit in it; it is lowered (with a
    /// warning, and the schedule with it) on meshes with fewer vertices
    /// ([`fit_to_meshes`], [`fit_config`]).
    pub n_eigen: usize,
    /// Run inside a rayon pool of this many threads (`None`: the global
    /// pool, `RAYON_NUM_THREADS` or one per core).
    pub threads: Option<usize>,
    /// The clean-up of both meshes before anything is computed.
    pub preprocess: PreprocessOptions,
    /// Eigensolver parameters.
    pub eigen: EigenOptions,
}

impl Default for MatchOptions {
    fn default() -> Self {
        MatchOptions {
            config: SolverConfig::preset(DEFAULT_PRESET).expect("the default preset exists"),
            laplacian: LaplacianKind::Intrinsic,
            n_eigen: 200,
            threads: None,
            preprocess: PreprocessOptions::default(),
            eigen: EigenOptions::default(),
        }
    }
}

impl MatchOptions {
    /// The defaults with the solver configuration `config`.
    pub fn with_config(config: SolverConfig) -> MatchOptions {
        MatchOptions {
            config,
            ..MatchOptions::default()
        }
    }

    /// How each shape is built.
    pub fn shape_options(&self) -> ShapeOptions {
        ShapeOptions {
            laplacian: self.laplacian,
            preprocess: self.preprocess,
            eigen: self.eigen.clone(),
        }
    }

    /// Everything that can be checked without the meshes: the
    /// configuration's ranges, K >= 1, every k of the schedule (and the
    /// basis functions the energy reads, Smooth Shells' K) within K, a
    /// thread count >= 1.
    pub fn validate(&self) -> Result<(), MatchError> {
        let config = &self.config;
        config.validate()?;
        if self.n_eigen == 0 {
            return Err(MatchError::InvalidArgument(
                "the basis size K (n_eigen) must be at least 1".into(),
            ));
        }
        check_schedule(config, self.n_eigen)?;
        if self.threads == Some(0) {
            return Err(MatchError::InvalidArgument(
                "threads must be at least 1 (or unset for the global pool)".into(),
            ));
        }
        Ok(())
    }
}

/// Every k of `config`'s schedule, and the basis functions its energy reads
/// (Smooth Shells' K), within a basis of `n_eigen` functions asked for by
/// the caller.
pub(crate) fn check_schedule(config: &SolverConfig, n_eigen: usize) -> Result<(), MatchError> {
    let k_top = config.max_k();
    if k_top > n_eigen {
        return Err(MatchError::InvalidArgument(format!(
            "k={k_top} exceeds the basis size K={} (preset {} goes up to k={k_top}); compute \
             a larger basis (K = {k_top} or more) or lower nit/step",
            n_eigen, config.preset
        )));
    }
    if let Some(sm) = &config.smooth {
        let energy_k = sm.energy.basis_size();
        if energy_k > n_eigen {
            return Err(MatchError::InvalidArgument(format!(
                "the '{kind}' energy reads {energy_k} basis functions, more than the basis \
                 size K={}; lower them ([smooth.{kind}]) or raise K",
                n_eigen,
                kind = sm.kind()
            )));
        }
    }
    Ok(())
}

/// A match to run: the meshes, the start and the options.
#[derive(Debug, Clone)]
pub struct MatchRequest {
    /// S1, the source.
    pub source: MeshSource,
    /// S2, the target.
    pub target: MeshSource,
    /// How the initial maps are obtained (ids of the meshes as given).
    pub init: InitMethod,
    pub options: MatchOptions,
}

/// The solver configuration from a preset name and/or a TOML file of
/// overrides (`config_file`, which may name its own `preset`).
///
/// Without a file: the preset (default [`DEFAULT_PRESET`]). With one: as
/// [`resolve_config_toml`] with the file's text. Every error names the
/// file; the result is validated.
pub fn resolve_config(
    preset: Option<&str>,
    config_file: Option<&Path>,
) -> Result<SolverConfig, MatchError> {
    let config = match config_file {
        None => SolverConfig::preset(preset.unwrap_or(DEFAULT_PRESET))?,
        Some(path) => {
            let text = std::fs::read_to_string(path).map_err(|source| MatchError::Io {
                path: path.to_path_buf(),
                source,
            })?;
            return resolve_config_toml(preset, &text, &path.display().to_string());
        }
    };
    config.validate()?;
    Ok(config)
}

/// The solver configuration from a preset name and TOML text of overrides
/// (a configuration file's text, or the Python package's `config` dict),
/// which may name its own `preset`: its keys override the preset the
/// caller names, else the text's `preset`, else [`DEFAULT_PRESET`]; naming
/// two different presets is an error. `origin` names the text in errors
/// (a file's path). The result is validated.
pub fn resolve_config_toml(
    preset: Option<&str>,
    text: &str,
    origin: &str,
) -> Result<SolverConfig, MatchError> {
    let in_origin = |e: MatchError| match e {
        MatchError::Config(m) => MatchError::Config(format!("{origin}: {m}")),
        MatchError::UnknownConfigKey { key, valid } => MatchError::Config(format!(
            "{origin}: unknown configuration key '{key}' (valid keys here: {valid})"
        )),
        other => other,
    };
    let text_preset = SolverConfig::toml_preset(text).map_err(in_origin)?;
    if let (Some(given), Some(named)) = (preset, &text_preset) {
        if given != named {
            return Err(MatchError::Config(format!(
                "preset {given} conflicts with preset = \"{named}\" in {origin}; give one of them"
            )));
        }
    }
    let base = preset
        .map(str::to_string)
        .or(text_preset)
        .unwrap_or_else(|| DEFAULT_PRESET.into());
    let config = SolverConfig::preset(&base)
        .and_then(|c| c.with_toml(text))
        .map_err(in_origin)?;
    config.validate()?;
    Ok(config)
}

/// The basis size K for meshes of `n_1` and `n_2` processed vertices: the
/// asked `n_eigen`, or the smaller vertex count when that is lower (a basis
/// has at most one function per vertex), with a sentence saying so.
pub fn fit_to_meshes(n_eigen: usize, n_1: usize, n_2: usize) -> (usize, Option<String>) {
    let n = n_1.min(n_2);
    if n_eigen <= n {
        return (n_eigen, None);
    }
    let which = if n_1 <= n_2 { "source" } else { "target" };
    let warning = format!(
        "the {which} has only {n} vertices after preprocessing: the basis size K is lowered from \
         {n_eigen} to {n}"
    );
    (n, Some(warning))
}

/// `config` with its schedule and the basis functions its energy reads
/// (Smooth Shells' K) within a basis of `k` functions, and a sentence for
/// each change (none when it fits). The schedule keeps its form: it runs
/// from `k_init` (lowered if above `k`) to `k` in the same number of
/// steps, linearly, or geometrically when it already ended at `k_max` with
/// `log_space`.
pub fn fit_config(config: &SolverConfig, k: usize) -> (SolverConfig, Vec<String>) {
    let mut config = config.clone();
    let mut warnings = Vec::new();
    if config.max_k() > k {
        let old = config.k_schedule();
        config.log_space = config.k_max.is_some() && config.log_space;
        config.k_init = config.k_init.min(k);
        config.k_max = Some(k);
        warnings.push(format!(
            "the schedule of preset {} is lowered to fit K={k}: k = {:?} instead of {:?}",
            config.preset,
            config.k_schedule(),
            old
        ));
    }
    if let Some(sm) = config.smooth.as_mut() {
        let energy_k = sm.energy.basis_size();
        if energy_k > k {
            warnings.push(format!(
                "the basis functions read by the '{}' energy are lowered from {energy_k} to K={k}",
                sm.kind()
            ));
            sm.energy = sm.energy.with_basis_size(k);
        }
    }
    (config, warnings)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A TOML text and the same text in a file resolve to one
    /// configuration; presets named twice must agree; errors name the origin.
    #[test]
    fn toml_text_resolves_as_its_file() {
        let text = "nit = 3\nstep = 7\n[smooth]\nsmooth_weight = 0.25\n";
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.toml");
        std::fs::write(&path, text).unwrap();
        let from_file = resolve_config(Some("dirichlet"), Some(&path)).unwrap();
        let from_text = resolve_config_toml(Some("dirichlet"), text, "config").unwrap();
        let json = |c: &SolverConfig| serde_json::to_value(c).unwrap();
        assert_eq!(json(&from_file), json(&from_text));
        assert_eq!((from_text.nit, from_text.step), (3, 7));
        let weight = |c: &SolverConfig| c.smooth.as_ref().map(|s| s.smooth_weight);
        assert_eq!(weight(&from_text), Some(0.25));
        assert_ne!(
            weight(&SolverConfig::preset("dirichlet").unwrap()),
            Some(0.25)
        );
        // The text's own preset, else the default.
        let named = resolve_config_toml(None, "preset = \"zoomout\"\n", "config").unwrap();
        assert_eq!(named.preset, "zoomout");
        assert_eq!(
            resolve_config_toml(None, "", "config").unwrap().preset,
            DEFAULT_PRESET
        );
        let conflict = resolve_config_toml(Some("rhm"), "preset = \"zoomout\"\n", "my dict")
            .unwrap_err()
            .to_string();
        assert!(
            conflict.contains("conflicts") && conflict.contains("my dict"),
            "{conflict}"
        );
        let unknown = resolve_config_toml(None, "no_such_key = 1\n", "my dict")
            .unwrap_err()
            .to_string();
        assert!(
            unknown.starts_with("my dict: unknown configuration key 'no_such_key'"),
            "{unknown}"
        );
    }
}
