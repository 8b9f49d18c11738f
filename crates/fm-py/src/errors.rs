//! The library's errors as Python exceptions, and panics kept on the Rust
//! side of the boundary.
//!
//! - `OSError` (its subclass from the errno: `FileNotFoundError`,
//!   `PermissionError`, ...) when a file cannot be opened, read or
//!   written, with the path as its `filename`;
//! - `ValueError` for bad input: a mesh file that reads but is not a valid
//!   mesh (naming file and line), bad arrays (faces out of range, NaN
//!   coordinates), out-of-range landmark or map ids, unknown presets,
//!   Laplacians or configuration keys;
//! - `RuntimeError` for numerical failures (a factorization or the
//!   eigensolver breaking down) and for a panic, which would be a bug;
//! - `KeyboardInterrupt` when Ctrl-C cancelled a match (re-raised by
//!   `matching`, which holds the interpreter's own exception).
//!
//! The message is always the library's, which names the file, line,
//! vertex or face at fault and says what to do.

use fm_eval::EvalError;
use fm_match::MatchError;
use fm_mesh::MeshError;
use fm_spectral::SpectralError;
use fm_viz::VizError;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::{PyErr, Python};
use std::path::Path;

/// An `OSError` built as Python builds them, `OSError(errno, strerror,
/// filename)`, so that the subclass follows the errno; the message keeps
/// the library's wording.
fn os_error(path: &Path, source: &std::io::Error, message: String) -> PyErr {
    match source.raw_os_error() {
        Some(errno) => PyOSError::new_err((errno, message, path.display().to_string())),
        None => PyOSError::new_err(message),
    }
}

pub fn mesh_error(e: MeshError) -> PyErr {
    match &e {
        MeshError::Io { path, source } => os_error(path, source, e.to_string()),
        MeshError::Factorization { .. } | MeshError::IntrinsicFlipLimit { .. } => {
            PyRuntimeError::new_err(e.to_string())
        }
        _ => PyValueError::new_err(e.to_string()),
    }
}

pub fn spectral_error(e: SpectralError) -> PyErr {
    match e {
        SpectralError::Mesh(m) => mesh_error(m),
        SpectralError::Numerical(m) => PyRuntimeError::new_err(m),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// A match error; [`MatchError::Cancelled`] is handled by the caller (it
/// has the `KeyboardInterrupt` to re-raise), here it is a `RuntimeError`.
pub fn match_error(e: MatchError) -> PyErr {
    match e {
        MatchError::Mesh(m) => mesh_error(m),
        MatchError::Spectral(s) => spectral_error(s),
        MatchError::Io {
            ref path,
            ref source,
        } => os_error(path, source, e.to_string()),
        MatchError::InShape { name, source } => {
            // Keep the class of the inner error, prefix the mesh's name.
            let inner = match_error(*source);
            Python::attach(|py| {
                let message = format!("{name}: {}", inner.value(py));
                let class = inner.get_type(py);
                PyErr::from_type(class, message)
            })
        }
        MatchError::Energy(ref inner) if is_numerical_energy(inner) => {
            PyRuntimeError::new_err(e.to_string())
        }
        MatchError::Cancelled => PyRuntimeError::new_err("the match was cancelled"),
        other => PyValueError::new_err(other.to_string()),
    }
}

fn is_numerical_energy(e: &fm_energies::EnergyError) -> bool {
    matches!(e, fm_energies::EnergyError::Numerical(_))
}

pub fn eval_error(e: EvalError) -> PyErr {
    match e {
        EvalError::Mesh(m) => mesh_error(m),
        EvalError::Spectral(s) => spectral_error(s),
        EvalError::Io {
            ref path,
            ref source,
        } => os_error(path, source, e.to_string()),
        other => PyValueError::new_err(other.to_string()),
    }
}

pub fn viz_error(e: VizError) -> PyErr {
    match e {
        VizError::Mesh(m) => mesh_error(m),
        // Writing the PNG (the path is in the message).
        VizError::Png { .. } => PyOSError::new_err(e.to_string()),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// Run `f`, turning a panic into a `RuntimeError` (a bug of the library:
/// the interpreter must survive it, and `except Exception` catch it).
pub fn no_panic<T>(f: impl FnOnce() -> Result<T, PyErr>) -> Result<T, PyErr> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(payload) => {
            let what = payload
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| payload.downcast_ref::<&str>().copied())
                .unwrap_or("unknown panic");
            Err(PyRuntimeError::new_err(format!(
                "internal error in fmkit (a bug, please report it with the inputs): {what}"
            )))
        }
    }
}
