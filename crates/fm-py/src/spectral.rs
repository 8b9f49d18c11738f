//! `fmkit.eigenbasis` and `fmkit.laplacian`: the quantities of one shape
//! as the match computes them (`fm_spectral::Shape` with the default
//! preprocessing: centered, scaled to unit area, repaired; the eigenvalues
//! of `fm spectrum`).

use crate::arrays;
use crate::errors::{no_panic, spectral_error};
use crate::matching::laplacian_kind;
use crate::mesh::tri_mesh_of;
use fm_match::MatchOptions;
use fm_spectral::{Shape, ShapeOptions};
use numpy::prelude::*;
use pyo3::exceptions::{PyImportError, PyUserWarning};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::sync::Arc;

/// The shape of `mesh` with the `laplacian` kind; a Python warning when
/// preprocessing changed the vertex set (the rows are then the kept
/// vertices, not the mesh's own).
fn shape_of(mesh: &Bound<'_, PyAny>, laplacian: &str) -> PyResult<Shape> {
    let py = mesh.py();
    let opts = ShapeOptions {
        laplacian: laplacian_kind(laplacian)?,
        ..ShapeOptions::default()
    };
    let tri = tri_mesh_of(mesh, "mesh")?;
    let shape = no_panic(|| Ok(py.detach(|| Shape::new(tri, &opts))))?.map_err(spectral_error)?;
    if shape.n_vertices() != shape.n_original() {
        let message = format!(
            "preprocessing kept {} of the mesh's {} vertices ({}): rows are the kept vertices \
             (docs/python.md, 'Repaired meshes')",
            shape.n_vertices(),
            shape.n_original(),
            shape.preprocessed().warnings().join("; ")
        );
        PyErr::warn(
            py,
            &py.get_type::<PyUserWarning>(),
            &std::ffi::CString::new(message).expect("no NUL in the message"),
            1,
        )?;
    }
    Ok(shape)
}

/// The first `k` eigenpairs of `W phi = lambda A phi` on `mesh`, as the
/// match computes them.
#[pyfunction]
#[pyo3(
    signature = (mesh, k = MatchOptions::default().n_eigen, laplacian = MatchOptions::default().laplacian.name().to_string()),
    text_signature = "(mesh, k=200, laplacian='intrinsic')"
)]
pub fn eigenbasis<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyAny>,
    k: usize,
    laplacian: String,
) -> PyResult<Bound<'py, PyTuple>> {
    let shape = shape_of(mesh, &laplacian)?;
    let (basis, mass) = no_panic(|| {
        py.detach(|| {
            let basis = shape.basis(k)?;
            Ok((basis, shape.mass()?.to_vec()))
        })
        .map_err(spectral_error)
    })?;
    drop(shape);
    // The shape is gone: the basis is ours alone, handed to numpy as is.
    let basis = Arc::try_unwrap(basis).unwrap_or_else(|shared| (*shared).clone());
    let (mut eigenvalues, mut vectors) = (basis.eigenvalues, basis.vectors);
    if eigenvalues.len() > k {
        eigenvalues.truncate(k);
        vectors = vectors.slice(ndarray::s![.., ..k]).to_owned();
    }
    PyTuple::new(
        py,
        [
            arrays::vector_out(py, eigenvalues).into_any(),
            arrays::matrix_out(py, vectors).into_any(),
            arrays::vector_out(py, mass).into_any(),
        ],
    )
}

/// The stiffness W (scipy.sparse CSC, n x n) and lumped mass (n,) of `mesh`.
#[pyfunction]
#[pyo3(
    signature = (mesh, laplacian = MatchOptions::default().laplacian.name().to_string()),
    text_signature = "(mesh, laplacian='intrinsic')"
)]
pub fn laplacian<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyAny>,
    laplacian: String,
) -> PyResult<Bound<'py, PyTuple>> {
    // Before anything is computed: the result needs scipy.
    let sparse = py.import("scipy.sparse").map_err(|e| {
        PyImportError::new_err(format!(
            "fmkit.laplacian returns a scipy.sparse matrix, but scipy cannot be imported ({}); \
             install it with `pip install scipy` (or `pip install fmkit[scipy]`)",
            e.value(py)
        ))
    })?;
    let shape = shape_of(mesh, &laplacian)?;
    let l = no_panic(|| {
        py.detach(|| shape.laplacian().cloned())
            .map_err(spectral_error)
    })?;
    let n = l.mass.len();
    let w = l.stiffness;
    let w = if w.is_csc() { w } else { w.to_csc() };
    let (indptr, indices, data) = w.into_raw_storage();
    let to_i64 = |v: Vec<usize>| v.into_iter().map(|i| i as i64).collect::<Vec<i64>>();
    let parts = (
        data.into_pyarray(py),
        to_i64(indices).into_pyarray(py),
        to_i64(indptr).into_pyarray(py),
    );
    let w = sparse.call_method1("csc_matrix", (parts, (n, n)))?;
    PyTuple::new(py, [w, arrays::vector_out(py, l.mass).into_any()])
}
