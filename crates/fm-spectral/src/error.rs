//! The error type of the spectral layer.

/// Everything that can go wrong in the spectral layer.
#[derive(Debug, thiserror::Error)]
pub enum SpectralError {
    /// An error from the mesh layer (IO, validation, Laplacian).
    #[error(transparent)]
    Mesh(#[from] fm_mesh::MeshError),
    /// A requested size does not fit the data (k above the basis size or the
    /// number of vertices, an empty embedding...).
    #[error("{0}")]
    InvalidSize(String),
    /// Arrays whose lengths or shapes must agree do not (map length vs vertex
    /// count, embedding widths...).
    #[error("{0}")]
    ShapeMismatch(String),
    /// A vertex id outside the mesh (in a map, landmark list...).
    #[error("{what}: vertex id {index} is out of range (the mesh has {n_vertices} vertices)")]
    IndexOutOfRange {
        what: String,
        index: usize,
        n_vertices: usize,
    },
    /// A numerical failure: the factorization broke down or the
    /// eigensolver did not converge.
    #[error("{0}")]
    Numerical(String),
}

/// A vertex map error in this layer's terms: an entry out of range is
/// [`SpectralError::IndexOutOfRange`] (naming the map and the entry), any
/// other misfit [`SpectralError::ShapeMismatch`].
impl From<fm_mesh::VertexMapError> for SpectralError {
    fn from(e: fm_mesh::VertexMapError) -> SpectralError {
        match e {
            fm_mesh::VertexMapError::OutOfRange {
                what,
                position,
                id,
                n_to,
            } => SpectralError::IndexOutOfRange {
                what: format!("{what} (entry {position})"),
                index: id,
                n_vertices: n_to,
            },
            other => SpectralError::ShapeMismatch(other.to_string()),
        }
    }
}
