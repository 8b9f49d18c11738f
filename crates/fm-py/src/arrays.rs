//! numpy arrays in and out, and when they are copied.
//!
//! In: a `Mesh` keeps the caller's arrays themselves when their layout is
//! the one the library reads (vertices C-contiguous float64 (n, 3); faces
//! C-contiguous (m, 3) of int64, int32, uint32 or uint64); any other
//! layout or dtype (float32 vertices, Fortran order, a slice with strides,
//! a list) is converted once, by numpy, when the `Mesh` is made. Id arrays
//! (maps, landmarks, ground truth) of any integer dtype are read where they
//! are; only non-integer dtypes are refused (no silent rounding).
//!
//! Out: results are handed to numpy without a copy (`IntoPyArray` /
//! `from_owned_array` give numpy the Rust allocation); vertex ids become
//! int64.

use fm_mesh::{MeshError, TriMesh};
use ndarray::Array2;
use numpy::prelude::*;
use numpy::{PyArray1, PyArray2, PyUntypedArray};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The numpy module.
fn np(py: Python<'_>) -> PyResult<Bound<'_, PyModule>> {
    py.import("numpy")
}

/// `obj` as a numpy array (no copy when it already is one), with its dtype
/// kind checked against `kinds` (numpy's one-letter kinds: `f` float, `i`
/// signed, `u` unsigned integer).
fn as_array<'py>(
    obj: &Bound<'py, PyAny>,
    kinds: &str,
    what: &str,
    expected: &str,
) -> PyResult<Bound<'py, PyUntypedArray>> {
    let array = np(obj.py())?.call_method1("asarray", (obj,))?;
    let array = array.cast_into::<PyUntypedArray>()?;
    let kind = array.dtype().kind() as char;
    // An empty list becomes float64: let it through to the size checks.
    let empty = array.shape().contains(&0);
    if !kinds.contains(kind) && !empty {
        return Err(PyValueError::new_err(format!(
            "{what} must be {expected}, got an array of dtype {}",
            array.dtype()
        )));
    }
    Ok(array)
}

/// The array `obj` as C-contiguous `dtype` (`np.ascontiguousarray`: no copy
/// when it already is).
fn contiguous<'py>(obj: &Bound<'py, PyAny>, dtype: &str) -> PyResult<Bound<'py, PyAny>> {
    let np = np(obj.py())?;
    np.call_method1("ascontiguousarray", (obj, np.getattr(dtype)?))
}

fn check_rows_of_3(array: &Bound<'_, PyUntypedArray>, what: &str, expected: &str) -> PyResult<()> {
    let shape = array.shape();
    if shape.len() != 2 || shape[1] != 3 {
        return Err(PyValueError::new_err(format!(
            "{what} must be {expected}, got an array of shape {shape:?}"
        )));
    }
    Ok(())
}

/// The vertex array a `Mesh` keeps: `obj` itself when it is C-contiguous
/// float64 (n, 3), else a float64 copy (from any real or integer dtype).
pub fn vertices_array<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    const EXPECTED: &str = "an (n, 3) array of coordinates (float64)";
    if let Ok(array) = obj.cast::<PyArray2<f64>>() {
        if array.is_c_contiguous() {
            check_rows_of_3(array.as_untyped(), "vertices", EXPECTED)?;
            return Ok(array.clone());
        }
    }
    let array = as_array(obj, "fiu", "vertices", EXPECTED)?;
    check_rows_of_3(&array, "vertices", EXPECTED)?;
    Ok(contiguous(array.as_any(), "float64")?.cast_into::<PyArray2<f64>>()?)
}

/// The face array a `Mesh` keeps: `obj` itself when it is C-contiguous
/// (m, 3) of int64, int32, uint32 or uint64, else an int64 copy (from any
/// integer dtype; floats are refused).
pub fn faces_array<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyUntypedArray>> {
    const EXPECTED: &str = "an (m, 3) array of 0-based vertex ids (integers)";
    let array = as_array(obj, "iu", "faces", EXPECTED)?;
    check_rows_of_3(&array, "faces", EXPECTED)?;
    let kept = array.is_c_contiguous()
        && (array.cast::<PyArray2<i64>>().is_ok()
            || array.cast::<PyArray2<i32>>().is_ok()
            || array.cast::<PyArray2<u32>>().is_ok()
            || array.cast::<PyArray2<u64>>().is_ok());
    if kept {
        return Ok(array);
    }
    Ok(contiguous(array.as_any(), "int64")?.cast_into::<PyUntypedArray>()?)
}

/// Face rows of one integer type as vertex ids (a negative id is reported
/// as the library reports an id out of range, naming the face).
fn face_rows<T: numpy::Element + Copy + TryInto<i64>>(
    array: &Bound<'_, PyArray2<T>>,
    n_vertices: usize,
) -> PyResult<Vec<[usize; 3]>> {
    let array = array.try_readonly()?;
    let flat = array
        .as_slice()
        .map_err(|e| PyValueError::new_err(format!("faces: {e}")))?;
    let mut faces = Vec::with_capacity(flat.len() / 3);
    for (face, row) in flat.chunks_exact(3).enumerate() {
        let mut ids = [0usize; 3];
        for (slot, &value) in ids.iter_mut().zip(row) {
            let index: i64 = value.try_into().unwrap_or(i64::MAX);
            *slot = usize::try_from(index).map_err(|_| {
                crate::errors::mesh_error(MeshError::FaceIndexOutOfRange {
                    face,
                    index,
                    n_vertices,
                })
            })?;
        }
        faces.push(ids);
    }
    Ok(faces)
}

/// The library's mesh from the arrays a `Mesh` keeps (one copy into the
/// library's own layout, validated: every error names the vertex or face).
pub fn tri_mesh(
    vertices: &Bound<'_, PyArray2<f64>>,
    faces: &Bound<'_, PyUntypedArray>,
) -> PyResult<TriMesh> {
    let positions = vertices.try_readonly()?;
    let flat = positions
        .as_slice()
        .map_err(|e| PyValueError::new_err(format!("vertices: {e}")))?;
    let points: Vec<[f64; 3]> = flat.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
    let n = points.len();
    let faces = if let Ok(a) = faces.cast::<PyArray2<i64>>() {
        face_rows(a, n)?
    } else if let Ok(a) = faces.cast::<PyArray2<i32>>() {
        face_rows(a, n)?
    } else if let Ok(a) = faces.cast::<PyArray2<u32>>() {
        face_rows(a, n)?
    } else {
        face_rows(faces.cast::<PyArray2<u64>>()?, n)?
    };
    TriMesh::new(points, faces).map_err(crate::errors::mesh_error)
}

/// A 1-D array of vertex ids (any integer dtype), each `>= 0`.
pub fn ids_1d(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<usize>> {
    let expected = "a 1-D array of 0-based vertex ids (integers)";
    let array = as_array(obj, "iu", what, expected)?;
    if array.ndim() != 1 {
        return Err(PyValueError::new_err(format!(
            "{what} must be {expected}, got an array of shape {:?}",
            array.shape()
        )));
    }
    non_negative(&contiguous(array.as_any(), "int64")?, what)
}

/// An (L, 2) array of vertex-id pairs (any integer dtype), each `>= 0`.
pub fn pairs_2d(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<(usize, usize)>> {
    let expected = "an (L, 2) array of 0-based vertex ids (integers)";
    let array = as_array(obj, "iu", what, expected)?;
    let shape = array.shape();
    let empty = shape.len() == 1 && shape[0] == 0;
    if !empty && (shape.len() != 2 || shape[1] != 2) {
        return Err(PyValueError::new_err(format!(
            "{what} must be {expected}, got an array of shape {shape:?}"
        )));
    }
    let flat = non_negative(&contiguous(array.as_any(), "int64")?, what)?;
    Ok(flat.chunks_exact(2).map(|p| (p[0], p[1])).collect())
}

fn non_negative(array: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<usize>> {
    let array = array.cast::<PyUntypedArray>()?;
    let array = match array.cast::<PyArray1<i64>>() {
        Ok(a) => a.try_readonly()?.as_slice().map(<[i64]>::to_vec),
        Err(_) => array
            .cast::<PyArray2<i64>>()?
            .try_readonly()?
            .as_slice()
            .map(<[i64]>::to_vec),
    }
    .map_err(|e| PyValueError::new_err(format!("{what}: {e}")))?;
    array
        .iter()
        .enumerate()
        .map(|(i, &id)| {
            usize::try_from(id).map_err(|_| {
                PyValueError::new_err(format!(
                    "{what}: entry {i} is {id}; vertex ids are 0-based and cannot be negative"
                ))
            })
        })
        .collect()
}

/// Vertex ids as an int64 numpy array (numpy owns the new allocation).
pub fn ids_out<'py>(py: Python<'py>, ids: &[usize]) -> Bound<'py, PyArray1<i64>> {
    ids.iter()
        .map(|&i| i as i64)
        .collect::<Vec<i64>>()
        .into_pyarray(py)
}

/// A matrix handed to numpy without a copy.
pub fn matrix_out(py: Python<'_>, matrix: Array2<f64>) -> Bound<'_, PyArray2<f64>> {
    PyArray2::from_owned_array(py, matrix)
}

/// A vector handed to numpy without a copy.
pub fn vector_out(py: Python<'_>, values: Vec<f64>) -> Bound<'_, PyArray1<f64>> {
    values.into_pyarray(py)
}
