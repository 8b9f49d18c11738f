//! The one error type of the matching layer.

use std::path::PathBuf;

/// Everything that can go wrong when building shapes, reading a
/// configuration, initializing or solving.
///
/// Messages name the argument at fault (which map, which landmark pair, which
/// configuration key) and say what to do about it.
#[derive(Debug, thiserror::Error)]
pub enum MatchError {
    /// An error from the mesh layer (IO, validation, preprocessing, Laplacian).
    #[error(transparent)]
    Mesh(#[from] fm_mesh::MeshError),
    /// An error from the spectral layer (eigenbasis, maps, nearest neighbours).
    #[error(transparent)]
    Spectral(#[from] fm_spectral::SpectralError),
    /// An error from the energy layer (fmap updates, smoothness solves).
    #[error(transparent)]
    Energy(#[from] fm_energies::EnergyError),
    /// A preset name that does not exist.
    #[error("unknown preset '{name}' (valid presets: {valid})")]
    UnknownPreset { name: String, valid: String },
    /// A configuration key that no preset has.
    #[error("unknown configuration key '{key}' (valid keys here: {valid})")]
    UnknownConfigKey { key: String, valid: String },
    /// A configuration that does not parse, or a parameter outside its range.
    #[error("{0}")]
    Config(String),
    /// Reading a file (a configuration) failed.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A map whose length is not the vertex count of its domain.
    #[error("{what} has {len} entries but must have one per vertex of its domain ({expected})")]
    MapLength {
        what: String,
        len: usize,
        expected: usize,
    },
    /// A map entry that is not a vertex of the shape it points into.
    #[error("{what}: entry {position} is vertex {index}, out of range (the shape has {n_vertices} vertices; ids are 0-based)")]
    MapIndexOutOfRange {
        what: String,
        position: usize,
        index: usize,
        n_vertices: usize,
    },
    /// A landmark pair with a vertex outside its shape.
    #[error("landmark pair {pair} (0-based): {shape} vertex {vertex} is out of range (the {shape} shape has {n_vertices} vertices; ids are 0-based)")]
    LandmarkOutOfRange {
        pair: usize,
        shape: &'static str,
        vertex: usize,
        n_vertices: usize,
    },
    /// Not enough landmark pairs to fit an initial map.
    #[error("{given} distinct landmark pair(s) given but at least {needed} are needed to fit the initial functional map (the paper uses 5)")]
    TooFewLandmarks { given: usize, needed: usize },
    /// A spectral size above what the computed basis (or the mesh) has.
    #[error(
        "k={k} exceeds the basis size K={basis_k}{which}; compute a larger basis or lower nit/step"
    )]
    BasisTooSmall {
        k: usize,
        basis_k: usize,
        /// Which shape, e.g. " of the target", or empty.
        which: String,
    },
    /// Any other argument outside what is allowed.
    #[error("{0}")]
    InvalidArgument(String),
}
