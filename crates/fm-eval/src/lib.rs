//! # fm-eval
//!
//! Evaluation of pointwise maps between shapes. It owns:
//! - [`metrics`]: accuracy, bijectivity, coverage, smoothness (Dirichlet
//!   energy), conformal distortion, cumulative error curves, each with its
//!   exact formula and direction;
//! - [`ground_truth`]: identity, map files, `.vts` template correspondences,
//!   sparse pairs, all validated with errors naming the file and line;
//! - [`report`]: every metric of a map at once, in the user's original ids,
//!   and the JSON `fm eval` / `fm match` print;
//! - [`landmarks`]: farthest-point landmarks over ground-truth points;
//! - [`datasets`]: FAUST, FAUST_r, TOSCA, DeformingThings4D-Matching and
//!   described folders;
//! - [`tables`]: per-pair result rows, CSV, Markdown and JSON summaries;
//! - [`viz`]: colours that follow a map, fields carried along it, headless
//!   pictures of a pair and plots of errors.
//!
//! Pictures of maps and errors (colours, rendering, charts) are drawn by the
//! `fm-viz` crate from the plain arrays computed here.
//!
//! Conventions: SRC is the source, TGT the target; `p2p_12` has n_src
//! entries (the TGT vertex of each SRC vertex, `fm match`'s
//! `src_to_tgt.txt`), `p2p_21` n_tgt entries. Metrics take the shapes as
//! [`fm_spectral::Shape`]s (the same values matching uses, whose cached
//! areas, cotan stiffness and heat factorizations every metric shares):
//! meshes are centered and scaled to unit area before anything is
//! measured, so geodesic figures are in units of sqrt(area), x100.
//!
//! ```no_run
//! use fm_eval::{report, GroundTruth};
//! use fm_spectral::{Shape, ShapeOptions};
//! let read = |p: &str| fm_mesh::io::read_mesh(std::path::Path::new(p)).unwrap();
//! let (a, b) = (read("a.off"), read("b.off"));
//! let (n_a, n_b) = (a.n_vertices(), b.n_vertices());
//! let opts = ShapeOptions::default();
//! let (src, tgt) = (Shape::new(a, &opts).unwrap(), Shape::new(b, &opts).unwrap());
//! let gt = GroundTruth::identity(n_a, n_b).unwrap();
//! let map: Vec<usize> = (0..n_a).collect();
//! let m = report::evaluate(&src, &tgt, &map, None, &gt, &Default::default()).unwrap();
//! assert_eq!(m.accuracy, 0.0);
//! ```

pub mod datasets;
mod error;
pub mod ground_truth;
pub mod landmarks;
pub mod metrics;
pub mod report;
pub mod tables;

pub use error::EvalError;
pub use fm_mesh::geodesic::GeodesicMethod;
pub use ground_truth::{GroundTruth, GroundTruthKind, IdBase};
pub use report::{evaluate, metrics_json, MetricOptions, Metrics};
