//! # fm-py: the Python package `fmkit`
//!
//! numpy bindings of the library's match pipeline, with no logic of their
//! own: every function is the same library calls as the `fm` command it
//! names (see `docs/python.md`). It owns:
//! - [`mesh`]: `fmkit.Mesh` (two numpy arrays, kept without a copy when
//!   their layout allows) and `fmkit.load_mesh`;
//! - [`matching`]: `fmkit.match` (`fm match`: `fm_match::Matcher::run`,
//!   GIL released, Ctrl-C polled) and `fmkit.MatchResult`;
//! - [`spectral`]: `fmkit.eigenbasis` and `fmkit.laplacian` of one shape;
//! - [`evaluate`]: `fmkit.evaluate` (`fm eval --json`) and `fmkit.render`
//!   (`fm render`);
//! - [`arrays`]: numpy arrays in and out, and when they are copied;
//! - [`errors`]: the library's errors as Python exceptions, panics caught.
//!
//! The defaults of the Python signatures are the library's
//! (`fm_match::MatchOptions::default()`, `DEFAULT_PRESET`); the module
//! exports them (`fmkit.DEFAULT_PRESET`, ...) and the tests check that the
//! signatures and the stubs say the same.

mod arrays;
mod errors;
mod evaluate;
mod matching;
mod mesh;
mod spectral;

use fm_match::MatchOptions;
use pyo3::prelude::*;

/// Non-rigid shape matching with functional maps (ZoomOut, Discrete
/// Optimization, smooth Dirichlet-energy refinement), from numpy.
#[pymodule]
#[pyo3(name = "fmkit")]
fn fmkit_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let defaults = MatchOptions::default();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("DEFAULT_PRESET", fm_match::pipeline::DEFAULT_PRESET)?;
    m.add("DEFAULT_LAPLACIAN", defaults.laplacian.name())?;
    m.add("DEFAULT_N_EIGEN", defaults.n_eigen)?;
    m.add("PRESETS", fm_match::preset_names().to_vec())?;
    m.add(
        "LAPLACIANS",
        [
            fm_mesh::LaplacianKind::Intrinsic,
            fm_mesh::LaplacianKind::Cotan,
        ]
        .map(|k| k.name()),
    )?;
    m.add_class::<mesh::Mesh>()?;
    m.add_class::<matching::MatchResult>()?;
    m.add_function(wrap_pyfunction!(mesh::load_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(matching::match_meshes, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::render, m)?)?;
    m.add_function(wrap_pyfunction!(spectral::eigenbasis, m)?)?;
    m.add_function(wrap_pyfunction!(spectral::laplacian, m)?)?;
    Ok(())
}
