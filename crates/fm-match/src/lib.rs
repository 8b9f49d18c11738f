//! # fm-match
//!
//! The matching solvers. It owns:
//! - [`config`]: the typed solver configuration and the named presets
//!   (`zoomout`, `bijective_zoomout`, `dirichlet`, `rhm`, `arap`, `nicp`, `shells`);
//! - [`init`]: initial maps (landmarks, WKS descriptors, a given map);
//! - [`solver`]: one configurable solver for ZoomOut, Discrete Optimization
//!   and the smooth method.

pub mod config;
pub mod init;
pub mod solver;
