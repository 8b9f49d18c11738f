//! # fm-spectral
//!
//! The spectral layer. It owns:
//! - [`eigen`]: the K smallest eigenpairs of `W phi = lambda A phi`
//!   (shift-invert block Lanczos on a sparse Cholesky factorization);
//! - [`basis`]: the A-orthonormal basis and projection / reconstruction of functions;
//! - [`maps`]: pointwise map <-> functional map conversions (vertex-to-vertex
//!   and vertex-to-point);
//! - [`knn`]: exact nearest neighbours for a run-time dimension, and 3-D;
//! - [`projection`]: projecting points onto a mesh's triangles;
//! - [`descriptors`]: HKS and WKS, whole-shape and landmark-localized;
//! - [`orientation`]: the orientation operators `g -> <n x grad f, grad g>`
//!   of descriptors in a basis, and the commutator energy of a map with them.
//! - [`shape`]: [`Shape`], the one shape type of matching and evaluation: a
//!   preprocessed mesh with its original <-> processed ids and every
//!   quantity (Laplacian, basis grown on request, cotan stiffness, areas,
//!   heat geodesics) computed on first use and cached, shareable across
//!   threads.

pub mod basis;
pub mod descriptors;
pub mod eigen;
mod error;
pub mod knn;
pub mod maps;
pub mod orientation;
pub mod projection;
pub mod shape;
pub use error::SpectralError;
pub use shape::{Shape, ShapeOptions, ShapeTimings};
