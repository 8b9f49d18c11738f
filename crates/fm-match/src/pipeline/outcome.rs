//! [`MatchOutcome`]: everything a match produced, in the user's original
//! vertex ids and in processed ids, its `summary.json` and the files of an
//! output folder ([`MatchOutcome::write_to`]), written the same way by the
//! CLI, the demo and the Python package.

use crate::confidence::Confidence;
use crate::config::SolverConfig;
use crate::init::InitialMaps;
use crate::solver::{IterationRecord, MatchResult};
use crate::MatchError;
use fm_mesh::io::ids;
use fm_mesh::{LaplacianKind, VertexMap};
use fm_spectral::maps::PrecisePointMap;
use fm_spectral::Shape;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Wall seconds of the stages of a match (each shape's own preprocessing,
/// Laplacian and basis seconds are in [`Shape::timings`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timings {
    /// Reading the mesh files (0 for meshes given in memory; a caller that
    /// read them itself may set it).
    pub load: f64,
    /// Both shapes (preprocessing, Laplacians, bases), in parallel.
    pub shapes_wall: f64,
    /// The initial maps.
    pub init: f64,
    /// The solver.
    pub solve: f64,
}

/// The result of a match (see the module documentation). S1 is the source,
/// S2 the target.
#[derive(Debug, Clone)]
pub struct MatchOutcome {
    /// The source shape (processed mesh, preprocessing record, cached
    /// Laplacian and basis).
    pub source: Arc<Shape>,
    /// The target shape.
    pub target: Arc<Shape>,
    /// The summary's names of the meshes (their paths, for files).
    pub source_name: String,
    pub target_name: String,
    /// One entry per vertex of the source as given: its target vertex
    /// (original ids; the file `src_to_tgt.txt`).
    pub src_to_tgt: VertexMap,
    /// One entry per vertex of the target as given: its source vertex.
    pub tgt_to_src: VertexMap,
    /// The solver's output in processed ids (`p2p_12`, `p2p_21`, `C_12`
    /// from `p2p_21`, `C_21`, precise maps, per-iteration records).
    pub result: MatchResult,
    /// The initial maps in processed ids (the geodesic start when the
    /// configuration asked for it, else the initialization's).
    pub initial: InitialMaps,
    /// The summary's `guidance`: how landmarks bound the refinement
    /// (`null` when they did not).
    pub guidance: Value,
    /// Ground-truth-free signals of the output maps (orientation score,
    /// coverage, collapse, round trip); their warnings are also in
    /// `warnings`.
    pub confidence: Confidence,
    /// The summary's `init_kind` and `init` entries.
    pub init_kind: String,
    pub init_info: Value,
    /// The configuration that ran (with any lowering of
    /// [`crate::pipeline::fit_config`]).
    pub config: SolverConfig,
    pub laplacian: LaplacianKind,
    /// The basis size K that was used.
    pub n_eigen: usize,
    pub timings: Timings,
    /// What preprocessing repaired (`source NAME: welded ...`) and what
    /// the match lowered on its own (K, the schedule), one sentence each;
    /// empty for clean meshes of the usual sizes.
    pub warnings: Vec<String>,
}

impl MatchOutcome {
    /// `C_12` (k x k): transfers spectral coefficients from the source to
    /// the target, computed from `p2p_21`.
    pub fn c_12(&self) -> &ndarray::Array2<f64> {
        &self.result.c_12
    }

    /// `C_21` (k x k), from `p2p_12`.
    pub fn c_21(&self) -> &ndarray::Array2<f64> {
        &self.result.c_21
    }

    /// Per-iteration records of the solver.
    pub fn iterations(&self) -> &[IterationRecord] {
        &self.result.iterations
    }

    /// The summary of the match as `fm match` writes it to `summary.json`:
    /// preset, every parameter, vertex counts, seconds per stage,
    /// per-iteration energies, the guidance, the confidence signals and the
    /// `warnings`. The keys
    /// only a caller can fill are present with neutral values: `metrics`
    /// (null), `outputs` (empty), `seconds.write`, `seconds.eval` (0) and
    /// `seconds.total` (the sum of the stages).
    pub fn summary(&self) -> Value {
        let (s1, s2) = (&self.source, &self.target);
        let (t1, t2) = (s1.timings(), s2.timings());
        let k = self.result.c_12.nrows();
        let (n_src, n_tgt) = (s1.n_original(), s2.n_original());
        let t = &self.timings;
        json!({
            "command": "match",
            "source": self.source_name,
            "target": self.target_name,
            "preset": self.config.preset,
            "config": serde_json::to_value(&self.config).expect("the configuration serializes"),
            "laplacian": self.laplacian.name(),
            "n_eigen": self.n_eigen,
            "k_schedule": self.config.k_schedule(),
            "gamma_schedule": self.config.gamma_schedule(),
            "init": self.init_info,
            "init_kind": self.init_kind,
            "guidance": self.guidance,
            "confidence": serde_json::to_value(&self.confidence).expect("the signals serialize"),
            "vertices": {
                "source": n_src,
                "target": n_tgt,
                "source_processed": s1.n_vertices(),
                "target_processed": s2.n_vertices(),
            },
            "fmaps": {
                "fmap_12.txt": format!("C_12 ({k} x {k}): source -> target coefficients, from tgt_to_src"),
                "fmap_21.txt": format!("C_21 ({k} x {k}): target -> source coefficients, from src_to_tgt"),
            },
            "maps": {
                "src_to_tgt.txt": format!("{n_src} lines: for each source vertex its target vertex (0-based)"),
                "tgt_to_src.txt": format!("{n_tgt} lines: for each target vertex its source vertex (0-based)"),
            },
            "seconds": {
                "load": t.load,
                "preprocess": {"source": t1.preprocess, "target": t2.preprocess},
                "laplacian": {"source": t1.laplacian, "target": t2.laplacian},
                "basis": {"source": t1.basis, "target": t2.basis},
                "shapes_wall": t.shapes_wall,
                "init": t.init,
                "solve": t.solve,
                "write": 0.0,
                "eval": 0.0,
                "total": t.load + t.shapes_wall + t.init + t.solve,
            },
            "metrics": Value::Null,
            "iterations": self.result.iterations.iter().map(iteration_json).collect::<Vec<_>>(),
            "warnings": self.warnings,
            "outputs": Vec::<String>::new(),
        })
    }

    /// Write the maps into `dir` (created if needed), each file atomically:
    /// `src_to_tgt.txt`, `tgt_to_src.txt` (original ids, a line per vertex),
    /// `fmap_12.txt`, `fmap_21.txt` (one row per line, with a header) and,
    /// when the solver computed them, `src_to_tgt_precise.txt` and
    /// `tgt_to_src_precise.txt`. Returns the paths written, in that order.
    pub fn write_maps(&self, dir: &Path) -> Result<Vec<PathBuf>, MatchError> {
        std::fs::create_dir_all(dir).map_err(|source| MatchError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        let k = self.result.c_12.nrows();
        let header_12 = format!(
            "C_12, {k} x {k} (rows: target basis functions, columns: source basis functions).\n\
             It maps spectral coefficients of source functions to the target: f_tgt = Phi_tgt C_12 a_src.\n\
             Computed from the target-to-source map (C_12 = Phi_tgt^T A_tgt Pi_21 Phi_src)."
        );
        let header_21 = format!(
            "C_21, {k} x {k} (rows: source basis functions, columns: target basis functions).\n\
             It maps spectral coefficients of target functions to the source.\n\
             Computed from the source-to-target map (C_21 = Phi_src^T A_src Pi_12 Phi_tgt)."
        );
        let mut files: Vec<(&str, String)> = vec![
            (
                "src_to_tgt.txt",
                ids::lines_text(self.src_to_tgt.as_slice()),
            ),
            (
                "tgt_to_src.txt",
                ids::lines_text(self.tgt_to_src.as_slice()),
            ),
            (
                "fmap_12.txt",
                ids::matrix_text(&header_12, self.result.c_12.view()),
            ),
            (
                "fmap_21.txt",
                ids::matrix_text(&header_21, self.result.c_21.view()),
            ),
        ];
        if let (Some(p12), Some(p21)) = (&self.result.precise_12, &self.result.precise_21) {
            let (s1, s2) = (&self.source, &self.target);
            files.push((
                "src_to_tgt_precise.txt",
                precise_lines(p12, s1.processed_of_original(), s2.original_ids()),
            ));
            files.push((
                "tgt_to_src_precise.txt",
                precise_lines(p21, s2.processed_of_original(), s1.original_ids()),
            ));
        }
        let mut written = Vec::with_capacity(files.len());
        for (name, text) in files {
            let path = dir.join(name);
            ids::write_text(&path, &text)?;
            written.push(path);
        }
        Ok(written)
    }

    /// Write `summary` (usually [`MatchOutcome::summary`] with the caller's
    /// additions) as `dir/summary.json`, pretty, atomically.
    pub fn write_summary(dir: &Path, summary: &Value) -> Result<PathBuf, MatchError> {
        let mut text = serde_json::to_string_pretty(summary).expect("JSON values serialize");
        text.push('\n');
        let path = dir.join("summary.json");
        ids::write_text(&path, &text)?;
        Ok(path)
    }

    /// [`MatchOutcome::write_maps`], then the summary with `outputs` listing
    /// the files written. Returns every path, `summary.json` last.
    pub fn write_to(&self, dir: &Path) -> Result<Vec<PathBuf>, MatchError> {
        let mut written = self.write_maps(dir)?;
        let mut summary = self.summary();
        summary["outputs"] = json!(written
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>());
        written.push(Self::write_summary(dir, &summary)?);
        Ok(written)
    }
}

/// One iteration of the summary's `iterations`.
fn iteration_json(r: &IterationRecord) -> Value {
    let energies: serde_json::Map<String, Value> = r
        .energies
        .iter()
        .map(|(name, v)| (name.clone(), json!(v)))
        .collect();
    json!({
        "k": r.k,
        "outer": r.outer,
        "inner": r.inner,
        "gamma": r.gamma,
        "energies": energies,
        "seconds": r.seconds,
    })
}

/// A precise map file: for each original vertex of the domain (rows via
/// `rows_of`, its processed stand-in), the three vertices of the other
/// shape's triangle in original ids (`ids_of`) and the barycentric weights.
fn precise_lines(precise: &PrecisePointMap, rows_of: &[usize], ids_of: &[usize]) -> String {
    let mut text = String::from(
        "# per line: 3 vertex ids of the other shape (0-based, file order), then 3 barycentric weights\n",
    );
    for &row in rows_of {
        let f = precise.faces_vertices[row];
        let w = precise.weights[row];
        text.push_str(&format!(
            "{} {} {} {:.17e} {:.17e} {:.17e}\n",
            ids_of[f[0]], ids_of[f[1]], ids_of[f[2]], w[0], w[1], w[2]
        ));
    }
    text
}
