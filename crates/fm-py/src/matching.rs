//! `fmkit.match` and `fmkit.MatchResult`: one call of the library's match
//! pipeline (`fm_match::Matcher::run`, as `fm match` runs it), with the GIL
//! released and Ctrl-C polled between stages and iterations.

use crate::arrays;
use crate::errors::match_error;
use crate::mesh::mesh_source;
use fm_match::init::DeriveMissing;
use fm_match::pipeline::{resolve_config, resolve_config_toml};
use fm_match::{InitMethod, MatchError, MatchOptions, MatchOutcome, MatchRequest, Matcher};
use fm_match::{MeshSource, Progress, SolverConfig};
use fm_mesh::{LaplacianKind, VertexMap};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Mutex};
use std::time::{Duration, Instant};

/// What a running match asks between stages and iterations: whether the
/// thread watching the interpreter saw Ctrl-C.
struct CancelFlag<'a>(&'a AtomicBool);

impl Progress for CancelFlag<'_> {
    fn cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// Run `job` on a worker thread with the GIL released, while the calling
/// thread watches for signals: every 50 ms it takes the GIL for a moment
/// and calls `Python::check_signals` (which runs Python's own handlers, so
/// on the main thread Ctrl-C raises there). A raised exception sets the
/// flag the job's `Progress` reads; the job stops at its next check and
/// the exception (usually `KeyboardInterrupt`) is returned. The watching
/// thread is the caller's, so this works whatever pool the job runs in.
/// A panic of the job becomes a `RuntimeError`.
fn run_interruptible<T: Send>(
    py: Python<'_>,
    job: impl FnOnce(&mut dyn Progress) -> T + Send,
) -> PyResult<Result<T, PyErr>> {
    let cancel = AtomicBool::new(false);
    let (done_tx, done_rx) = mpsc::channel::<()>();
    // Shared with the GIL-free wait below, which must be `Send`.
    let done_rx = Mutex::new(done_rx);
    let mut raised: Option<PyErr> = None;
    let joined = std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let out = job(&mut CancelFlag(&cancel));
            let _ = done_tx.send(());
            out
        });
        loop {
            let waited = py.detach(|| {
                let done = done_rx.lock().unwrap_or_else(|e| e.into_inner());
                done.recv_timeout(Duration::from_millis(50))
            });
            if !matches!(waited, Err(mpsc::RecvTimeoutError::Timeout)) {
                break;
            }
            if raised.is_none() {
                if let Err(e) = py.check_signals() {
                    raised = Some(e);
                    cancel.store(true, Ordering::Relaxed);
                }
            }
        }
        py.detach(|| worker.join())
    });
    let out = joined.map_err(|payload| crate::errors::panic_error(payload.as_ref()))?;
    Ok(match raised {
        Some(e) => Err(e),
        None => Ok(out),
    })
}

/// The library's Laplacian kind from its name.
pub fn laplacian_kind(name: &str) -> PyResult<LaplacianKind> {
    name.parse().map_err(PyValueError::new_err)
}

/// The solver configuration of `preset` with the `config` overrides: None,
/// the path of a TOML file (as `fm match --config`), or a dict of the same
/// keys (`{"nit": 8, "smooth": {"smooth_weight": 1e-2}}`).
fn solver_config(preset: &str, config: Option<&Bound<'_, PyAny>>) -> PyResult<SolverConfig> {
    let Some(config) = config else {
        return resolve_config(Some(preset), None).map_err(match_error);
    };
    if let Ok(dict) = config.cast::<PyDict>() {
        let json: String = config
            .py()
            .import("json")?
            .call_method1("dumps", (dict,))?
            .extract()?;
        let value: serde_json::Value = serde_json::from_str(&json)
            .map_err(|e| PyValueError::new_err(format!("config: {e}")))?;
        let text = toml::Value::try_from(value)
            .and_then(|v| toml::to_string(&v))
            .map_err(|e| {
                PyValueError::new_err(format!(
                    "config: {e} (values must be numbers, booleans, strings or dicts of them)"
                ))
            })?;
        return resolve_config_toml(Some(preset), &text, "config").map_err(match_error);
    }
    match config.extract::<PathBuf>() {
        Ok(path) => resolve_config(Some(preset), Some(&path)).map_err(match_error),
        Err(_) => Err(PyTypeError::new_err(
            "config must be None, a dict of configuration keys, or the path of a TOML file",
        )),
    }
}

/// The initialization, as `fm match` chooses it without `--init`: the
/// landmarks when given, the map(s) when given, WKS otherwise.
fn init_method(
    landmarks: Option<&Bound<'_, PyAny>>,
    init_map: Option<&Bound<'_, PyAny>>,
    n_src: usize,
    n_tgt: usize,
) -> PyResult<InitMethod> {
    match (landmarks, init_map) {
        (Some(_), Some(_)) => Err(PyValueError::new_err(
            "give landmarks or init_map, not both (they are two different initializations)",
        )),
        (Some(l), None) => Ok(InitMethod::landmarks(arrays::pairs_2d(l, "landmarks")?)),
        (None, Some(m)) => {
            // One array (src_to_tgt) or a pair (src_to_tgt, tgt_to_src),
            // either of which may be None.
            let (a, b) =
                match m.cast::<PyTuple>() {
                    Ok(t) if t.len() == 2 => (Some(t.get_item(0)?), Some(t.get_item(1)?)),
                    Ok(_) => return Err(PyValueError::new_err(
                        "init_map must be an array (src_to_tgt) or a pair (src_to_tgt, tgt_to_src)",
                    )),
                    Err(_) => (Some(m.clone()), None),
                };
            let map = |obj: Option<Bound<'_, PyAny>>, what: &str, n_to| -> PyResult<_> {
                match obj.filter(|o| !o.is_none()) {
                    None => Ok(None),
                    Some(o) => {
                        let to = arrays::ids_1d(&o, what)?;
                        let map = VertexMap::new(to, n_to)
                            .map_err(|e| match_error(MatchError::Map(e)))?;
                        Ok(Some(map))
                    }
                }
            };
            Ok(InitMethod::Maps {
                src_to_tgt: map(a, "init_map src_to_tgt", n_tgt)?,
                tgt_to_src: map(b, "init_map tgt_to_src", n_src)?,
                derive: DeriveMissing::NearestImage,
            })
        }
        (None, None) => Ok(InitMethod::landmark_free()),
    }
}

/// Read a path source here (GIL released), so that ids can be checked
/// against the mesh; the summary keeps the path as its name.
fn in_memory(py: Python<'_>, source: MeshSource) -> PyResult<(MeshSource, usize)> {
    match source {
        MeshSource::Path(path) => {
            let mesh = py
                .detach(|| fm_mesh::io::read_mesh(&path))
                .map_err(crate::errors::mesh_error)?;
            let n = mesh.n_vertices();
            let name = path.display().to_string();
            Ok((MeshSource::Mesh { mesh, name }, n))
        }
        MeshSource::Mesh { mesh, name } => {
            let n = mesh.n_vertices();
            Ok((MeshSource::Mesh { mesh, name }, n))
        }
    }
}

/// Dense correspondences between `src` (S1) and `tgt` (S2), as `fm match`.
#[pyfunction]
#[pyo3(
    name = "match",
    signature = (src, tgt, preset = fm_match::pipeline::DEFAULT_PRESET.to_string(), landmarks = None, init_map = None, n_eigen = MatchOptions::default().n_eigen, laplacian = MatchOptions::default().laplacian.name().to_string(), config = None, *, threads = None),
    text_signature = "(src, tgt, preset='rhm_oriented', landmarks=None, init_map=None, n_eigen=200, laplacian='intrinsic', config=None, *, threads=None)"
)]
#[allow(clippy::too_many_arguments)]
pub fn match_meshes(
    py: Python<'_>,
    src: &Bound<'_, PyAny>,
    tgt: &Bound<'_, PyAny>,
    preset: String,
    landmarks: Option<&Bound<'_, PyAny>>,
    init_map: Option<&Bound<'_, PyAny>>,
    n_eigen: usize,
    laplacian: String,
    config: Option<&Bound<'_, PyAny>>,
    threads: Option<usize>,
) -> PyResult<MatchResult> {
    let options = MatchOptions {
        config: solver_config(&preset, config.filter(|c| !c.is_none()))?,
        laplacian: laplacian_kind(&laplacian)?,
        n_eigen,
        threads,
        ..MatchOptions::default()
    };
    options.validate().map_err(match_error)?;
    let t = Instant::now();
    let (source, n_src) = in_memory(py, mesh_source(src, "src")?)?;
    let (target, n_tgt) = in_memory(py, mesh_source(tgt, "tgt")?)?;
    let load = t.elapsed().as_secs_f64();
    let init = init_method(
        landmarks.filter(|l| !l.is_none()),
        init_map.filter(|m| !m.is_none()),
        n_src,
        n_tgt,
    )?;
    let request = MatchRequest {
        source,
        target,
        init,
        options,
    };
    let run = run_interruptible(py, |progress| Matcher::run(&request, progress))?;
    let mut outcome = match run {
        // Ctrl-C: the interpreter's exception, whether or not the match
        // reached a check before it ended.
        Err(interrupt) => return Err(interrupt),
        Ok(result) => result.map_err(match_error)?,
    };
    outcome.timings.load = load;
    MatchResult::new(py, outcome)
}

/// The result of `fmkit.match`: both maps in the meshes' own vertex ids,
/// both functional maps and the summary of `summary.json`.
#[pyclass(frozen, module = "fmkit", name = "MatchResult")]
pub struct MatchResult {
    outcome: MatchOutcome,
    src_to_tgt: Py<PyArray1<i64>>,
    tgt_to_src: Py<PyArray1<i64>>,
    fmap_12: Py<PyArray2<f64>>,
    fmap_21: Py<PyArray2<f64>>,
    summary: Py<PyAny>,
}

impl MatchResult {
    fn new(py: Python<'_>, outcome: MatchOutcome) -> PyResult<MatchResult> {
        let summary = json_to_py(py, &outcome.summary())?;
        Ok(MatchResult {
            src_to_tgt: arrays::ids_out(py, outcome.src_to_tgt.as_slice()).unbind(),
            tgt_to_src: arrays::ids_out(py, outcome.tgt_to_src.as_slice()).unbind(),
            fmap_12: arrays::matrix_out(py, outcome.c_12().clone()).unbind(),
            fmap_21: arrays::matrix_out(py, outcome.c_21().clone()).unbind(),
            summary: summary.unbind(),
            outcome,
        })
    }
}

/// A JSON value as the Python object `json.loads` makes of it.
pub fn json_to_py<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).expect("JSON values serialize");
    py.import("json")?.call_method1("loads", (text,))
}

#[pymethods]
impl MatchResult {
    /// (n_src,) int64: for each source vertex (row of src.vertices), its
    /// target vertex (the file src_to_tgt.txt of `fm match`).
    #[getter]
    fn src_to_tgt(&self, py: Python<'_>) -> Py<PyArray1<i64>> {
        self.src_to_tgt.clone_ref(py)
    }

    /// (n_tgt,) int64: for each target vertex, its source vertex.
    #[getter]
    fn tgt_to_src(&self, py: Python<'_>) -> Py<PyArray1<i64>> {
        self.tgt_to_src.clone_ref(py)
    }

    /// (K, K) float64 C_12: spectral coefficients of source functions to
    /// the target's (f_tgt = Phi_tgt C_12 a_src), computed from tgt_to_src.
    #[getter]
    fn fmap_12(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.fmap_12.clone_ref(py)
    }

    /// (K, K) float64 C_21: target coefficients to the source's, from
    /// src_to_tgt.
    #[getter]
    fn fmap_21(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.fmap_21.clone_ref(py)
    }

    /// The dict of `summary.json` (preset, parameters, vertex counts,
    /// seconds per stage, per-iteration energies, warnings).
    #[getter]
    fn summary(&self, py: Python<'_>) -> Py<PyAny> {
        self.summary.clone_ref(py)
    }

    /// What preprocessing repaired and what the match lowered (K, the
    /// schedule), one sentence each.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.outcome.warnings.clone()
    }

    /// The preset that ran.
    #[getter]
    fn preset(&self) -> String {
        self.outcome.config.preset.clone()
    }

    /// The basis size K used (lowered for meshes with fewer vertices).
    #[getter]
    fn n_eigen(&self) -> usize {
        self.outcome.n_eigen
    }

    /// Write the files of `fm match -o DIR` into `dir` (created if needed,
    /// each file atomically): src_to_tgt.txt, tgt_to_src.txt, fmap_12.txt,
    /// fmap_21.txt, the precise maps when computed, summary.json. Returns
    /// the paths written.
    fn write<'py>(&self, py: Python<'py>, dir: PathBuf) -> PyResult<Bound<'py, PyList>> {
        let written = py
            .detach(|| self.outcome.write_to(&dir))
            .map_err(match_error)?;
        PyList::new(py, written)
    }

    fn __repr__(&self) -> String {
        let o = &self.outcome;
        format!(
            "MatchResult(preset={:?}, n_src={}, n_tgt={}, n_eigen={}, init={:?}, seconds={:.2})",
            o.config.preset,
            o.src_to_tgt.n_from(),
            o.tgt_to_src.n_from(),
            o.n_eigen,
            o.init_kind,
            o.timings.load + o.timings.shapes_wall + o.timings.init + o.timings.solve
        )
    }
}
