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
