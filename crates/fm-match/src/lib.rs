//! # fm-match
//!
//! The matching layer. It owns:
//! - [`pipeline`]: the one entry that runs a match, [`Matcher`]
//!   ([`MatchRequest`] with an [`InitMethod`] and [`MatchOptions`] ->
//!   [`MatchOutcome`]: both maps in the user's original ids, the functional
//!   maps, records, timings, warnings, `summary.json`, the output folder);
//! - [`progress`]: the [`Progress`] trait (stages, iterations,
//!   cancellation) through which a match reports and can be stopped;
//! - [`config`]: the typed solver configuration, the named presets
//!   (the paper's `zoomout`, `bijective_zoomout`, `dirichlet`, `rhm`,
//!   `arap`, `nicp`, `shells`; ours `rhm_oriented`, the default, and
//!   `dirichlet_oriented`) and TOML overrides;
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
//!   and the smooth method;
//! - [`zoomout_sampled`]: classic one-way ZoomOut iterated on
//!   farthest-point samples, the dense map computed once at the end (the
//!   ZoomOut paper's fast variant; not a preset: it does not reproduce the
//!   reference maps).
//!
//! Shapes are [`fm_spectral::Shape`] (re-exported as [`Shape`]): one type
//! for matching and evaluation, computing its Laplacian and basis on first
//! use.
//!
//! Directions: S1 is the source, S2 the target; `p2p_12` has n1 entries (a
//! vertex of S2 for each vertex of S1, the CLI's `src_to_tgt`), `p2p_21` n2
//! entries; `C_12` (k2 x k1) comes from `p2p_21`. Functions taking both
//! directions take them as `(p2p_12, p2p_21)`. Below the pipeline vertex ids
//! are those of the *processed* meshes; [`Shape`] converts from and to the
//! user's original ids, and [`MatchOutcome`] holds both.
//!
//! ```no_run
//! use fm_match::{InitMethod, MatchOptions, MatchRequest, Matcher, MeshSource, NoProgress};
//! let request = MatchRequest {
//!     source: MeshSource::Path("a.off".into()),
//!     target: MeshSource::Path("b.off".into()),
//!     init: InitMethod::landmarks(vec![(0, 0), (10, 12), (20, 25)]),
//!     options: MatchOptions::default(), // the rhm_oriented preset, K = 200
//! };
//! let outcome = Matcher::run(&request, &mut NoProgress).unwrap();
//! println!("vertex 0 of a.off -> vertex {} of b.off", outcome.src_to_tgt[0]);
//! outcome.write_to(std::path::Path::new("out")).unwrap();
//! ```

pub mod confidence;
pub mod config;
mod embedding;
mod error;
pub mod guidance;
pub mod hypotheses;
pub mod init;
pub mod lbfgs;
pub mod pipeline;
pub mod progress;
pub mod solver;
pub mod zoomout_sampled;

pub use config::{preset_names, Directions, SolverConfig};
pub use error::MatchError;
pub use fm_spectral::{Shape, ShapeOptions};
pub use guidance::{Guidance, LandmarkPairs};
pub use init::{InitialMaps, LandmarkInitOptions};
pub use pipeline::{
    InitMethod, LargeMeshOptions, MatchOptions, MatchOutcome, MatchRequest, Matcher, MeshSource,
    ReducedMode, DEFAULT_LARGE_THRESHOLD,
};
pub use progress::{NoProgress, Progress, Stage};
pub use solver::{solve, solve_guided, IterationRecord, MatchResult};
