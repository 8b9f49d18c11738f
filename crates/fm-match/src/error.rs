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
    /// A vertex map whose length is not the vertex count of its domain, or
    /// with an entry that is not a vertex of the shape it points into.
    #[error(transparent)]
    Map(#[from] fm_mesh::VertexMapError),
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
    /// A spectral size above what a basis of the mesh can have (one
    /// function per vertex).
    #[error(
        "k={k} exceeds the largest basis K={basis_k}{which} (at most one basis function per vertex after preprocessing); lower k (nit/step/k_max of the schedule, or the fit size)"
    )]
    BasisTooSmall {
        k: usize,
        /// The largest possible basis size: the processed vertex count.
        basis_k: usize,
        /// Which shape, e.g. " of the target", or empty.
        which: String,
    },
    /// Any other argument outside what is allowed.
    #[error("{0}")]
    InvalidArgument(String),
    /// An error while processing one mesh of a match, naming it.
    #[error("{name}: {source}")]
    InShape {
        /// The mesh's name (its path, for a file).
        name: String,
        #[source]
        source: Box<MatchError>,
    },
    /// The caller's [`crate::Progress`] asked the match to stop.
    #[error("cancelled")]
    Cancelled,
}
