//! The one error type of the energy layer.

/// Everything that can go wrong when building or evaluating an energy.
///
/// Messages name the argument at fault and its expected shape, so a caller
/// can tell which array of which shape was wrong.
#[derive(Debug, thiserror::Error)]
pub enum EnergyError {
    /// An error from the spectral layer (basis sizes, maps...).
    #[error(transparent)]
    Spectral(#[from] fm_spectral::SpectralError),
    /// An error from the mesh layer.
    #[error(transparent)]
    Mesh(#[from] fm_mesh::MeshError),
    /// Arrays whose shapes must agree do not (map length vs vertex count,
    /// basis rows vs mass length, embedding widths...).
    #[error("{0}")]
    ShapeMismatch(String),
    /// A vertex id outside its mesh, in a pointwise map.
    #[error("{what}: entry {position} is vertex {index}, out of range (the mesh has {n_vertices} vertices)")]
    IndexOutOfRange {
        /// Which map (e.g. "p2p_21").
        what: String,
        /// Position of the bad entry in the map.
        position: usize,
        /// The bad vertex id.
        index: usize,
        /// Number of vertices of the mesh the map points into.
        n_vertices: usize,
    },
    /// A weight or size parameter outside its valid range (negative or
    /// non-finite weight, zero basis size...).
    #[error("{0}")]
    InvalidParameter(String),
    /// A numerical failure: a factorization broke down (matrix not positive
    /// definite), or a result is not finite.
    #[error("{0}")]
    Numerical(String),
}

/// A vertex map error in this layer's terms: an entry out of range is
/// [`EnergyError::IndexOutOfRange`], a wrong length
/// [`EnergyError::ShapeMismatch`].
impl From<fm_mesh::VertexMapError> for EnergyError {
    fn from(e: fm_mesh::VertexMapError) -> EnergyError {
        match e {
            fm_mesh::VertexMapError::OutOfRange {
                what,
                position,
                id,
                n_to,
            } => EnergyError::IndexOutOfRange {
                what,
                position,
                index: id,
                n_vertices: n_to,
            },
            other => EnergyError::ShapeMismatch(other.to_string()),
        }
    }
}
