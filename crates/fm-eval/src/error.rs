//! The one error type of the evaluation layer.

use std::path::PathBuf;

/// Everything that can go wrong when reading ground truth, maps or datasets,
/// or when computing metrics.
///
/// Messages name the file and the (1-based) line or the element at fault,
/// and say what to do about it.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// An error from the mesh layer (reading a mesh, geodesics, Laplacian).
    #[error(transparent)]
    Mesh(#[from] fm_mesh::MeshError),
    /// An error from the spectral layer.
    #[error(transparent)]
    Spectral(#[from] fm_spectral::SpectralError),
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A file a dataset or a description needs does not exist.
    #[error("{path}: missing {what} (expected by {expected_by})")]
    MissingFile {
        path: PathBuf,
        /// What the file is ("mesh", "correspondence file", "pairs file").
        what: String,
        /// Which dataset layout or description asked for it.
        expected_by: String,
    },
    /// A line of a text file that does not parse.
    #[error("{path}:{line}: {message}")]
    Parse {
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        message: String,
    },
    /// A map or correspondence file with the wrong number of entries.
    #[error("{path}: {found} entries, but {expected} are needed ({why})")]
    WrongLength {
        path: PathBuf,
        found: usize,
        expected: usize,
        why: String,
    },
    /// A map given in memory that does not fit its meshes.
    #[error("{what}: {message}")]
    InvalidMap { what: String, message: String },
    /// A vertex map of the wrong length or with an id out of range.
    #[error(transparent)]
    Map(#[from] fm_mesh::VertexMapError),
    /// A dataset that cannot be loaded as asked (unknown name, bad layout).
    #[error("{0}")]
    Dataset(String),
    /// A dataset description (TOML) that does not parse or names unknown keys.
    #[error("{path}: {message}")]
    Description { path: PathBuf, message: String },
    /// Any other argument outside what is allowed.
    #[error("{0}")]
    InvalidArgument(String),
}

impl EvalError {
    /// Wrap an IO error with the path it concerns.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> EvalError {
        EvalError::Io {
            path: path.into(),
            source,
        }
    }
}
