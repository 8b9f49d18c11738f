//! # fm-energies
//!
//! The energies minimized by functional-map refinement. It owns:
//! - [`spectral`]: the spectral energies as nearest-neighbour embedding blocks
//!   (coupling, orthogonal coupling, bijectivity, Laplacian commutativity, descriptors);
//! - [`fmap_update`]: the functional-map updates (single and weighted bijective);
//! - [`smooth`]: the smoothness energies behind one trait (Dirichlet, reversible
//!   harmonic maps, ARAP, non-rigid ICP, Smooth Shells).

pub mod fmap_update;
pub mod smooth;
pub mod spectral;
