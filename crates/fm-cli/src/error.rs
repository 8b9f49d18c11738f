//! The CLI's error type and exit codes.

/// A failed command. Every variant prints one message on stderr.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error(transparent)]
    Mesh(#[from] fm_mesh::MeshError),
    #[error(transparent)]
    Spectral(#[from] fm_spectral::SpectralError),
    /// Bad input that is not a mesh error (a map file, a landmark list...).
    #[error("{0}")]
    Input(String),
    /// Writing results failed.
    #[error("{path}: {source}")]
    Io {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
}

impl CliError {
    /// 1 for every failure; usage errors (2) are reported by clap itself.
    pub fn exit_code(&self) -> i32 {
        1
    }
}
