//! # fm-eval
//!
//! Evaluation. It owns:
//! - [`metrics`]: accuracy, bijectivity, coverage, smoothness, conformal distortion;
//! - [`ground_truth`]: identity, map files, `.vts` template correspondences;
//! - [`datasets`]: FAUST, FAUST_r, TOSCA, DeformingThings4D-Matching, generic folders;
//! - [`tables`]: evaluation tables (CSV, Markdown, JSON).

pub mod datasets;
pub mod ground_truth;
pub mod metrics;
pub mod tables;
