//! # fm-match
//!
//! The matching solvers. It owns:
//! - [`shape`]: [`Shape`], a mesh with its recorded preprocessing, Laplacian
//!   and spectral basis, computed once and shared by every method;
//! - [`config`]: the typed solver configuration, the named presets
//!   (`zoomout`, `bijective_zoomout`, `dirichlet`, `rhm`, `arap`, `nicp`,
//!   `shells`) and TOML overrides;
//! - [`confidence`]: ground-truth-free signals of a map (orientation score,
//!   collapse, coverage, round trip) and the warnings they raise;
//! - [`guidance`]: what binds a refinement besides its start: landmark
//!   pairs pinned in both maps, geodesic distances to them as descriptors,
//!   orientation operators for the orientation penalty, and the
//!   `[orientation]` / `[landmarks]` configuration tables;
//! - [`hypotheses`]: candidate starts refined cheaply and scored without
//!   ground truth (landmark-free matching from geodesic extremities, the
//!   handedness check of landmarks);
//! - [`init`]: initial maps (landmarks, WKS descriptors, a given map, the
//!   blurred ground truth for evaluation);
//! - [`lbfgs`]: L-BFGS with L-BFGS-B's steps and stopping rules (the
//!   reference fits its initial functional maps with it);
//! - [`solver`]: one configurable solver for ZoomOut, Discrete Optimization
//!   and the smooth method.
//!
//! Directions: S1 is the source, S2 the target; `p2p_12` has n1 entries (a
//! vertex of S2 for each vertex of S1, the CLI's `src_to_tgt`), `p2p_21` n2
//! entries; `C_12` (k2 x k1) comes from `p2p_21`. Inside this crate vertex ids
//! are those of the *processed* meshes; [`Shape`] converts from and to the
//! user's original ids.
//!
//! ```no_run
//! use fm_match::{init, solve, Shape, ShapeOptions, SolverConfig};
//! let read = |p: &str| fm_mesh::io::read_mesh(std::path::Path::new(p)).unwrap();
//! let opts = ShapeOptions::default();
//! let s1 = Shape::new(read("a.off"), &opts).unwrap();
//! let s2 = Shape::new(read("b.off"), &opts).unwrap();
//! let start = init::from_landmarks(&s1, &s2, &[(0, 0), (10, 12), (20, 25)], &Default::default()).unwrap();
//! let result = solve(&s1, &s2, &start, &SolverConfig::preset("dirichlet").unwrap(), &mut |_| {}).unwrap();
//! let src_to_tgt = s1.map_to_original(&result.p2p_12, &s2).unwrap();
//! ```

pub mod confidence;
pub mod config;
mod embedding;
mod error;
pub mod guidance;
pub mod hypotheses;
pub mod init;
pub mod lbfgs;
pub mod shape;
pub mod solver;

pub use config::{preset_names, Directions, SolverConfig};
pub use error::MatchError;
pub use guidance::{Guidance, LandmarkPairs};
pub use init::{InitialMaps, LandmarkInitOptions};
pub use shape::{Shape, ShapeOptions};
pub use solver::{solve, solve_guided, IterationRecord, MatchResult};
