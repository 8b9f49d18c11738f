//! The match pipeline: one entry for everything that runs a match (`fm
//! match`, `fm demo`, `cargo xtask eval`, the examples, the Python
//! package).
//!
//! A [`MatchRequest`] (two meshes, an [`InitMethod`], [`MatchOptions`])
//! goes through [`Matcher::run`]:
//!
//! 1. read the meshes ([`MeshSource`]) and check the initialization's ids
//!    against them, before anything is computed;
//! 2. both shapes in parallel: preprocessing (ids recorded), the basis size
//!    K lowered to what the meshes allow ([`fit_to_meshes`], with a
//!    warning), Laplacian and basis ([`fm_spectral::Shape`]);
//! 3. the initial maps ([`InitMethod::initialize`]): a [`Start`];
//! 4. the solver ([`crate::solve`]), its schedule lowered with K
//!    ([`fit_config`]);
//! 5. the maps back in the user's original ids ([`MatchOutcome`]), which
//!    also writes the output folder ([`MatchOutcome::write_to`]).
//!
//! For shapes prepared once and matched many times, [`Matcher::match_shapes`]
//! runs steps 2 (bases only) to 5, and [`Matcher::start`] and
//! [`Matcher::refine`] split it so that one start serves several solver
//! configurations. Progress goes through [`crate::Progress`] (stages,
//! iterations, cancellation between them); the library prints nothing.

mod init_method;
mod outcome;
mod request;

pub use init_method::InitMethod;
pub use outcome::{MatchOutcome, Timings};
pub use request::{
    fit_config, fit_to_meshes, resolve_config, resolve_config_toml, MatchOptions, MatchRequest,
    MeshSource, DEFAULT_PRESET,
};

use crate::config::SolverConfig;
use crate::init::InitialMaps;
use crate::progress::{Progress, Stage};
use crate::solver::solve;
use crate::MatchError;
use fm_mesh::TriMesh;
use fm_spectral::{Shape, SpectralError};
use serde_json::Value;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// Runs matches (see the module documentation).
#[derive(Debug, Clone, Copy, Default)]
pub struct Matcher;

/// The initial maps of a match between two prepared shapes, ready for
/// [`Matcher::refine`] with any number of solver configurations.
#[derive(Debug, Clone)]
pub struct Start {
    pub source: Arc<Shape>,
    pub target: Arc<Shape>,
    /// The names of the meshes in the summary.
    pub source_name: String,
    pub target_name: String,
    /// The initial maps, processed ids.
    pub maps: InitialMaps,
    /// The summary's `init_kind` and `init`.
    pub kind: String,
    pub info: Value,
    /// The basis size K of both shapes.
    pub n_eigen: usize,
    /// Whether K is below the one asked for because a mesh has fewer
    /// vertices: then [`Matcher::refine`] lowers a schedule that goes
    /// beyond K (with a warning); otherwise that is an error, as in
    /// [`MatchOptions::validate`].
    pub k_lowered: bool,
    /// `load`, `shapes_wall` and `init` (`solve` is 0).
    pub timings: Timings,
    /// What preprocessing repaired and what was lowered so far (K, the
    /// initialization's sizes), one sentence each.
    pub warnings: Vec<String>,
}

impl Matcher {
    /// Run `request` from its meshes to the maps in original ids.
    ///
    /// Errors (nothing is computed after the first): invalid options, an
    /// unreadable mesh (naming the file), initialization ids that do not fit
    /// the meshes, a shape that cannot be processed (naming the mesh), then
    /// any error of initialization or solve, or [`MatchError::Cancelled`].
    pub fn run(
        request: &MatchRequest,
        progress: &mut dyn Progress,
    ) -> Result<MatchOutcome, MatchError> {
        request.options.validate()?;
        in_pool(request.options.threads, || {
            let start = start_request(request, progress)?;
            refine_start(&start, &request.options.config, progress)
        })
    }

    /// Match two shapes prepared by the caller (each may serve many
    /// matches; quantities already computed are reused): [`Matcher::start`]
    /// then [`Matcher::refine`] with `options.config`. The outcome names the
    /// shapes "source" and "target" (set its names as needed).
    pub fn match_shapes(
        source: &Arc<Shape>,
        target: &Arc<Shape>,
        init: &InitMethod,
        options: &MatchOptions,
        progress: &mut dyn Progress,
    ) -> Result<MatchOutcome, MatchError> {
        options.validate()?;
        in_pool(options.threads, || {
            let start = start_shapes(source, target, init, options, progress)?;
            refine_start(&start, &options.config, progress)
        })
    }

    /// The bases of size K (`options.n_eigen`, lowered for small meshes;
    /// computed unless a basis at least that large exists) and the initial
    /// maps of `init`. `options.config` is not used.
    pub fn start(
        source: &Arc<Shape>,
        target: &Arc<Shape>,
        init: &InitMethod,
        options: &MatchOptions,
        progress: &mut dyn Progress,
    ) -> Result<Start, MatchError> {
        if options.n_eigen == 0 {
            return Err(MatchError::InvalidArgument(
                "the basis size K (n_eigen) must be at least 1".into(),
            ));
        }
        in_pool(options.threads, || {
            start_shapes(source, target, init, options, progress)
        })
    }

    /// Refine `start` with `config` (its schedule lowered to the start's K
    /// when K was lowered for the meshes, with a warning) and express the
    /// maps in original ids. Error when the schedule goes beyond a K the
    /// caller asked for.
    pub fn refine(
        start: &Start,
        config: &SolverConfig,
        progress: &mut dyn Progress,
    ) -> Result<MatchOutcome, MatchError> {
        refine_start(start, config, progress)
    }
}

/// Run `f` inside a rayon pool of `threads` threads (`None`: as it is).
fn in_pool<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> Result<T, MatchError> + Send,
) -> Result<T, MatchError> {
    match threads {
        None => f(),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| MatchError::InvalidArgument(format!("cannot start {n} threads: {e}")))?
            .install(f),
    }
}

fn check_cancelled(progress: &dyn Progress) -> Result<(), MatchError> {
    if progress.cancelled() {
        Err(MatchError::Cancelled)
    } else {
        Ok(())
    }
}

fn start_request(request: &MatchRequest, progress: &mut dyn Progress) -> Result<Start, MatchError> {
    let t = Instant::now();
    progress.stage_started(Stage::Read, None);
    let read = |source: &MeshSource| -> Result<TriMesh, MatchError> {
        match source {
            MeshSource::Path(path) => Ok(fm_mesh::io::read_mesh(path)?),
            MeshSource::Mesh { mesh, .. } => Ok(mesh.clone()),
        }
    };
    let (mesh_1, mesh_2) = (read(&request.source)?, read(&request.target)?);
    let load = t.elapsed().as_secs_f64();
    progress.stage_finished(Stage::Read, load);
    request
        .init
        .check(mesh_1.n_vertices(), mesh_2.n_vertices())?;
    check_cancelled(progress)?;

    let started = Instant::now();
    progress.stage_started(Stage::Shapes, None);
    let shape_options = request.options.shape_options();
    let (shape_1, shape_2) = rayon::join(
        || Shape::new(mesh_1, &shape_options),
        || Shape::new(mesh_2, &shape_options),
    );
    let sources = [&request.source, &request.target];
    let shapes = [
        Arc::new(shape_1.map_err(|e| in_shape(e, sources[0]))?),
        Arc::new(shape_2.map_err(|e| in_shape(e, sources[1]))?),
    ];
    let named = Named {
        names: sources.map(|s| s.name()),
        paths: sources.map(|s| match s {
            MeshSource::Path(p) => Some(p.clone()),
            MeshSource::Mesh { .. } => None,
        }),
    };
    let mut start = start_prepared(
        shapes,
        named,
        &request.init,
        &request.options,
        started,
        progress,
    )?;
    start.timings.load = load;
    Ok(start)
}

fn start_shapes(
    source: &Arc<Shape>,
    target: &Arc<Shape>,
    init: &InitMethod,
    options: &MatchOptions,
    progress: &mut dyn Progress,
) -> Result<Start, MatchError> {
    progress.stage_started(Stage::Shapes, None);
    let named = Named {
        names: ["source".into(), "target".into()],
        paths: [None, None],
    };
    let shapes = [Arc::clone(source), Arc::clone(target)];
    start_prepared(shapes, named, init, options, Instant::now(), progress)
}

/// What names the two meshes.
struct Named {
    names: [String; 2],
    /// The files they came from, to name in errors.
    paths: [Option<PathBuf>; 2],
}

impl Named {
    /// An error of shape `i`, naming its file or its name.
    fn error(&self, e: SpectralError, i: usize) -> MatchError {
        match &self.paths[i] {
            Some(path) => in_shape(e, &MeshSource::Path(path.clone())),
            None => MatchError::InShape {
                name: self.names[i].clone(),
                source: Box::new(e.into()),
            },
        }
    }
}

/// A shape's error naming its mesh: the file for mesh errors of a file,
/// else the mesh's name.
fn in_shape(e: SpectralError, source: &MeshSource) -> MatchError {
    match (e, source) {
        (SpectralError::Mesh(m), MeshSource::Path(path)) => MatchError::Mesh(m.in_file(path)),
        (e, source) => MatchError::InShape {
            name: source.name(),
            source: Box::new(e.into()),
        },
    }
}

/// Steps 2 (K and the bases; the stage [`Stage::Shapes`] is open since
/// `started`) and 3 of the pipeline.
fn start_prepared(
    shapes: [Arc<Shape>; 2],
    named: Named,
    init: &InitMethod,
    options: &MatchOptions,
    started: Instant,
    progress: &mut dyn Progress,
) -> Result<Start, MatchError> {
    let [shape_1, shape_2] = shapes;
    // What preprocessing repaired (welds, dropped faces, debris), then what
    // the match lowers.
    let mut warnings: Vec<String> = Vec::new();
    for (role, shape, name) in [
        ("source", &shape_1, &named.names[0]),
        ("target", &shape_2, &named.names[1]),
    ] {
        let repaired = shape.preprocessed().warnings();
        warnings.extend(repaired.into_iter().map(|w| format!("{role} {name}: {w}")));
    }
    let (k, warning) = fit_to_meshes(options.n_eigen, shape_1.n_vertices(), shape_2.n_vertices());
    warnings.extend(warning);
    let (basis_1, basis_2) = rayon::join(|| shape_1.basis(k), || shape_2.basis(k));
    basis_1.map_err(|e| named.error(e, 0))?;
    basis_2.map_err(|e| named.error(e, 1))?;
    let shapes_wall = started.elapsed().as_secs_f64();
    progress.stage_finished(Stage::Shapes, shapes_wall);
    check_cancelled(progress)?;

    let t = Instant::now();
    progress.stage_started(Stage::Init, None);
    let mut init = init.clone();
    warnings.extend(init.fit_basis_size(k));
    let (maps, info) = init.initialize(&shape_1, &shape_2)?;
    let init_seconds = t.elapsed().as_secs_f64();
    progress.stage_finished(Stage::Init, init_seconds);
    check_cancelled(progress)?;
    let [source_name, target_name] = named.names;
    Ok(Start {
        source: shape_1,
        target: shape_2,
        source_name,
        target_name,
        maps,
        kind: init.kind().to_string(),
        info,
        n_eigen: k,
        k_lowered: k < options.n_eigen,
        timings: Timings {
            load: 0.0,
            shapes_wall,
            init: init_seconds,
            solve: 0.0,
        },
        warnings,
    })
}

/// Steps 4 and 5 of the pipeline.
fn refine_start(
    start: &Start,
    config: &SolverConfig,
    progress: &mut dyn Progress,
) -> Result<MatchOutcome, MatchError> {
    if !start.k_lowered {
        request::check_schedule(config, start.n_eigen)?;
    }
    let (config, lowered) = fit_config(config, start.n_eigen);
    let (shape_1, shape_2) = (&start.source, &start.target);
    progress.stage_started(Stage::Solve, Some((config.nit + 1) * config.n_inner));
    let result = solve(shape_1, shape_2, &start.maps, &config, progress)?;
    progress.stage_finished(Stage::Solve, result.seconds);
    let src_to_tgt = shape_1.map_to_original(&result.p2p_12, shape_2)?;
    let tgt_to_src = shape_2.map_to_original(&result.p2p_21, shape_1)?;
    let mut warnings = start.warnings.clone();
    warnings.extend(lowered);
    Ok(MatchOutcome {
        source: Arc::clone(shape_1),
        target: Arc::clone(shape_2),
        source_name: start.source_name.clone(),
        target_name: start.target_name.clone(),
        src_to_tgt,
        tgt_to_src,
        initial: start.maps.clone(),
        init_kind: start.kind.clone(),
        init_info: start.info.clone(),
        laplacian: shape_1.laplacian_kind(),
        n_eigen: start.n_eigen,
        timings: Timings {
            solve: result.seconds,
            ..start.timings
        },
        result,
        config,
        warnings,
    })
}
