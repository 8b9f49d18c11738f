//! # fmkit
//!
//! Non-rigid shape matching with functional maps, and the smooth method of
//! "Smooth Non-Rigid Shape Matching via Effective Dirichlet Energy
//! Optimization" (Magnet et al., 3DV 2022). This facade re-exports every
//! layer; depend on a single layer crate to take only what you need.
//!
//! | layer | owns |
//! |---|---|
//! | [`mesh`] | mesh type, IO, geometry, Laplacians, geodesics |
//! | [`spectral`] | eigenbasis, functional maps, descriptors, nearest neighbours |
//! | [`energies`] | spectral and smoothness energies |
//! | [`matching`] | ZoomOut, Discrete Optimization, the smooth method, presets |
//! | [`eval`] | metrics, datasets, tables |
//! | [`viz`] | colour transfer, rendering, PNG/SVG charts |

pub use fm_energies as energies;
pub use fm_eval as eval;
pub use fm_match as matching;
pub use fm_mesh as mesh;
pub use fm_spectral as spectral;
pub use fm_viz as viz;
