//! The one error type of the mesh layer.

use std::path::PathBuf;

/// Everything that can go wrong when reading, building or processing a mesh.
///
/// Every variant names the element (vertex, face, line) at fault; errors raised
/// while reading a file are wrapped in [`MeshError::InFile`] so the message also
/// names the file.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// An operating-system error while opening, reading or writing a file.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A syntax error at a known line (1-based) of a text file.
    #[error("{path}:{line}: {message}")]
    Parse {
        path: PathBuf,
        line: usize,
        message: String,
    },
    /// A syntax or structure error not tied to a line (binary PLY, file-level structure).
    #[error("{path}: {message}")]
    Format { path: PathBuf, message: String },
    /// A validation error of the element (vertex, face) written at a known
    /// line (1-based) of a text file.
    #[error("{path}:{line}: {source}")]
    AtLine {
        path: PathBuf,
        line: usize,
        #[source]
        source: Box<MeshError>,
    },
    /// The file ends before all the vertices / faces its header declares.
    #[error("{}: truncated file: {message}", located(.path, .line))]
    Truncated {
        path: PathBuf,
        /// The last line read (text files); `None` for binary files.
        line: Option<usize>,
        message: String,
    },
    /// Per-vertex colours given for writing do not match the vertices.
    #[error("{n_colors} colours given for a mesh of {n_vertices} vertices; give exactly one colour per vertex")]
    ColorCountMismatch { n_colors: usize, n_vertices: usize },
    /// The file extension is not one we read or write.
    #[error("{path}: unsupported mesh format (use a file ending in .off, .obj or .ply)")]
    UnsupportedFormat { path: PathBuf },
    /// A validation error of the mesh data read from `path`.
    #[error("{path}: {source}")]
    InFile {
        path: PathBuf,
        #[source]
        source: Box<MeshError>,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("vertex {vertex}: coordinate {axis} is {value}; every coordinate must be a finite number (repair or remove the vertex)")]
    NonFiniteCoordinate {
        vertex: usize,
        axis: usize,
        value: f64,
    },
    /// A face refers to a vertex that does not exist.
    #[error("face {face}: vertex index {index} is out of range (the mesh has {n_vertices} vertices; indices are 0-based)")]
    FaceIndexOutOfRange {
        face: usize,
        index: i64,
        n_vertices: usize,
    },
    /// A face uses the same vertex twice, so it is not a triangle.
    #[error("face {face}: uses vertex {vertex} twice ({a}, {b}, {c}); remove such faces before matching")]
    RepeatedFaceVertex {
        face: usize,
        vertex: usize,
        a: usize,
        b: usize,
        c: usize,
    },
    /// The mesh has no vertices.
    #[error("the mesh has no vertices")]
    NoVertices,
    /// The mesh has no faces (a point cloud).
    #[error("the mesh has no faces; shape matching needs a triangle mesh, not a point cloud")]
    NoFaces,
    /// The surface has zero (or non-finite) total area, so it cannot be
    /// scaled to unit area.
    #[error("the mesh is degenerate: its total surface area is {area} (every face has zero area, or the coordinates overflow); it cannot be scaled to unit area. Check the file's coordinates and faces")]
    DegenerateArea { area: f64 },
    /// A vertex id given as an argument (a geodesic source or target) is not a vertex of the mesh.
    #[error("{role} vertex {vertex} is out of range (the mesh has {n_vertices} vertices; ids are 0-based)")]
    VertexOutOfRange {
        role: &'static str,
        vertex: usize,
        n_vertices: usize,
    },
    /// A sparse Cholesky factorization failed (the matrix is not numerically positive definite).
    #[error("sparse Cholesky factorization of {matrix} failed: {reason}")]
    Factorization {
        matrix: &'static str,
        reason: String,
    },
    /// A face is still degenerate (zero area) after intrinsic mollification.
    #[error("face {face}: edge lengths {lengths:?} leave a zero-area triangle after mollification with mollify_factor {mollify_factor}; use a positive mollify_factor (default 1e-5), or remove faces whose vertices coincide")]
    DegenerateIntrinsicFace {
        face: usize,
        lengths: [f64; 3],
        mollify_factor: f64,
    },
    /// Intrinsic Delaunay edge flipping did not finish within its budget.
    #[error("intrinsic Delaunay flipping did not converge: {flips} flips on a cover of {edges} edges (limit {limit}); the mesh is numerically degenerate: remove duplicate and zero-area faces or raise mollify_factor")]
    IntrinsicFlipLimit {
        flips: usize,
        edges: usize,
        limit: usize,
    },
    /// A vertex id in an id file (landmarks, map, `.vts`) that is not a
    /// vertex of the mesh it refers to.
    #[error("{path}:{line}: {role} vertex {id} is out of range (the {role} mesh has {n_vertices} vertices; the file's ids are {base}){}", base_hint(.suggest))]
    IdOutOfRange {
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// The id as written in the file.
        id: i64,
        /// "source" or "target".
        role: String,
        n_vertices: usize,
        /// "0-based" or "1-based".
        base: &'static str,
        /// The base the file seems to use instead, when the id is the
        /// classic off-by-one (the vertex count in a 0-based file, 0 in a
        /// 1-based one).
        suggest: Option<crate::io::ids::IdBase>,
    },
    /// A map file without one line per vertex of its domain.
    #[error("{path}: {found} ids but the {role} mesh has {expected} vertices (one line per {role} vertex)")]
    IdCount {
        path: PathBuf,
        found: usize,
        expected: usize,
        /// The domain's role, "source" or "target".
        role: String,
    },
    /// A vertex map that does not fit its vertex sets.
    #[error(transparent)]
    Map(#[from] crate::VertexMapError),
    /// An argument outside what the mesh allows (a vertex id, a size).
    #[error("{0}")]
    InvalidArgument(String),
}

impl MeshError {
    /// Attach the file this error came from (idempotent for errors that already name it).
    pub fn in_file(self, path: impl Into<PathBuf>) -> MeshError {
        match self {
            e @ (MeshError::Io { .. }
            | MeshError::Parse { .. }
            | MeshError::Format { .. }
            | MeshError::UnsupportedFormat { .. }
            | MeshError::AtLine { .. }
            | MeshError::Truncated { .. }
            | MeshError::InFile { .. }) => e,
            other => MeshError::InFile {
                path: path.into(),
                source: Box::new(other),
            },
        }
    }
}

/// `path:line` for text files, `path` alone when no line is known.
fn located(path: &std::path::Path, line: &Option<usize>) -> String {
    match line {
        Some(line) => format!("{}:{line}", path.display()),
        None => path.display().to_string(),
    }
}

/// The advice of [`MeshError::IdOutOfRange`] about the file's id base.
fn base_hint(suggest: &Option<crate::io::ids::IdBase>) -> &'static str {
    match suggest {
        Some(crate::io::ids::IdBase::One) => {
            "; an id equal to the vertex count suggests the file is 1-based"
        }
        Some(crate::io::ids::IdBase::Zero) => "; an id 0 suggests the file is 0-based",
        None => "",
    }
}
