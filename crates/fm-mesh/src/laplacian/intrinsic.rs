//! The intrinsic-Delaunay ("tufted") Laplacian of Sharp & Crane 2020.
//!
//! (To be filled: see issue 2.)

use super::Laplacian;
use crate::{MeshError, TriMesh};

/// Mollification of edge lengths, as a fraction of the mean edge length
/// (the default of the `robust_laplacian` package).
pub const DEFAULT_MOLLIFY_FACTOR: f64 = 1e-5;

/// The intrinsic-Delaunay Laplacian of the tufted cover of `mesh`.
pub fn intrinsic_laplacian(_mesh: &TriMesh, _mollify_factor: f64) -> Result<Laplacian, MeshError> {
    Err(MeshError::InvalidArgument(
        "the intrinsic Laplacian is not implemented yet".into(),
    ))
}
