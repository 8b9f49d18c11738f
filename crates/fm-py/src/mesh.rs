//! `fmkit.Mesh` and `fmkit.load_mesh`: a triangle mesh as two numpy arrays,
//! and how the other functions take a mesh (a `Mesh` or a file path).

use crate::arrays;
use crate::errors::mesh_error;
use fm_match::MeshSource;
use fm_mesh::TriMesh;
use ndarray::Array2;
use numpy::prelude::*;
use numpy::{PyArray2, PyUntypedArray};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use std::path::PathBuf;

/// A triangle mesh: `vertices` (n, 3) float64 positions and `faces` (m, 3)
/// 0-based vertex ids, counter-clockwise seen from outside.
///
/// `Mesh(vertices, faces)` keeps the arrays themselves (no copy) when
/// vertices are C-contiguous float64 and faces C-contiguous int64, int32,
/// uint32 or uint64; other dtypes or layouts are converted once (see
/// docs/python.md). The mesh is validated when made: every coordinate
/// finite, every face id in range, no face using a vertex twice
/// (`ValueError` naming the vertex or face). Vertex ids of maps and
/// landmarks are row numbers of `vertices`.
#[pyclass(frozen, module = "fmkit", name = "Mesh")]
pub struct Mesh {
    vertices: Py<PyArray2<f64>>,
    faces: Py<PyUntypedArray>,
    /// The file it was read from: the summary's name of the mesh.
    path: Option<PathBuf>,
}

impl Mesh {
    /// The library's mesh (one copy of the arrays into its own layout,
    /// validated again: the arrays may have been changed in place).
    pub fn to_tri_mesh(&self, py: Python<'_>) -> PyResult<TriMesh> {
        arrays::tri_mesh(self.vertices.bind(py), self.faces.bind(py))
    }

    /// The name of the mesh in a summary: its path, else a description.
    pub fn name(&self, py: Python<'_>) -> String {
        match &self.path {
            Some(p) => p.display().to_string(),
            None => format!("<Mesh of {} vertices>", self.n_vertices(py)),
        }
    }

    fn n_vertices(&self, py: Python<'_>) -> usize {
        self.vertices.bind(py).shape()[0]
    }

    /// A mesh of the library as numpy arrays (numpy takes the allocations).
    pub fn from_tri_mesh(py: Python<'_>, mesh: TriMesh, path: Option<PathBuf>) -> Mesh {
        let (vertices, faces) = mesh.into_parts();
        let n = vertices.len();
        let vertices = Array2::from_shape_vec((n, 3), vertices.into_flattened())
            .expect("n x 3 layout of [f64; 3] rows");
        let m = faces.len();
        let faces: Vec<i64> = faces.into_iter().flatten().map(|i| i as i64).collect();
        let faces = Array2::from_shape_vec((m, 3), faces).expect("m x 3 layout");
        Mesh {
            vertices: PyArray2::from_owned_array(py, vertices).unbind(),
            faces: PyArray2::from_owned_array(py, faces)
                .into_any()
                .cast_into::<PyUntypedArray>()
                .expect("a numpy array")
                .unbind(),
            path,
        }
    }
}

#[pymethods]
impl Mesh {
    #[new]
    #[pyo3(text_signature = "(vertices, faces)")]
    fn new(vertices: &Bound<'_, PyAny>, faces: &Bound<'_, PyAny>) -> PyResult<Mesh> {
        let vertices = arrays::vertices_array(vertices)?;
        let faces = arrays::faces_array(faces)?;
        // Validate now, so that a bad mesh fails where it is made.
        arrays::tri_mesh(&vertices, &faces)?;
        Ok(Mesh {
            vertices: vertices.unbind(),
            faces: faces.unbind(),
            path: None,
        })
    }

    /// (n, 3) float64 vertex positions (the array given, or its float64
    /// copy).
    #[getter]
    fn vertices(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.vertices.clone_ref(py)
    }

    /// (m, 3) integer vertex ids of the triangles (the array given, or its
    /// int64 copy; int64 for meshes read from files).
    #[getter]
    fn faces(&self, py: Python<'_>) -> Py<PyUntypedArray> {
        self.faces.clone_ref(py)
    }

    /// Number of vertices n.
    #[getter(n_vertices)]
    fn py_n_vertices(&self, py: Python<'_>) -> usize {
        self.n_vertices(py)
    }

    /// Number of triangles m.
    #[getter]
    fn n_faces(&self, py: Python<'_>) -> usize {
        self.faces.bind(py).shape()[0]
    }

    /// The file the mesh was read from (`load_mesh`), else None.
    #[getter]
    fn path(&self) -> Option<PathBuf> {
        self.path.clone()
    }

    /// Write the mesh to `path` (.off, .obj or .ply by the extension; PLY
    /// binary), atomically: a failed write leaves no partial file.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let mesh = self.to_tri_mesh(py)?;
        py.detach(|| fm_mesh::io::write_mesh(&path, &mesh, None))
            .map_err(mesh_error)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let path = match &self.path {
            Some(p) => format!(", path={:?}", p.display().to_string()),
            None => String::new(),
        };
        format!(
            "Mesh(n_vertices={}, n_faces={}{path})",
            self.n_vertices(py),
            self.n_faces(py)
        )
    }
}

/// Read a mesh file (.off, .obj or .ply).
///
/// Raises OSError (FileNotFoundError, ...) when the file cannot be read and
/// ValueError when it is not a valid mesh (naming the line).
#[pyfunction]
pub fn load_mesh(py: Python<'_>, path: PathBuf) -> PyResult<Mesh> {
    let mesh = py
        .detach(|| fm_mesh::io::read_mesh(&path))
        .map_err(mesh_error)?;
    Ok(Mesh::from_tri_mesh(py, mesh, Some(path)))
}

/// A mesh argument: a `Mesh` or the path of a mesh file.
pub fn mesh_source(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<MeshSource> {
    let py = obj.py();
    if let Ok(mesh) = obj.cast::<Mesh>() {
        let mesh = mesh.get();
        return Ok(MeshSource::Mesh {
            mesh: mesh.to_tri_mesh(py)?,
            name: mesh.name(py),
        });
    }
    match obj.extract::<PathBuf>() {
        Ok(path) => Ok(MeshSource::Path(path)),
        Err(_) => Err(PyTypeError::new_err(format!(
            "{what} must be an fmkit.Mesh or the path of a mesh file, got {}",
            obj.get_type().name()?
        ))),
    }
}

/// A mesh argument read into the library's mesh (files are read here).
pub fn tri_mesh_of(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<TriMesh> {
    match mesh_source(obj, what)? {
        MeshSource::Mesh { mesh, .. } => Ok(mesh),
        MeshSource::Path(path) => {
            let py = obj.py();
            py.detach(|| fm_mesh::io::read_mesh(&path))
                .map_err(mesh_error)
        }
    }
}
