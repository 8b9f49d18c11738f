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
//! 4. the solver ([`crate::solve_guided`]), its schedule lowered with K
//!    ([`fit_config`]), guided by the start's landmarks as the
//!    configuration's `[landmarks]` and `[orientation]` tables ask (pinned
//!    pairs, geodesic start, orientation penalty; nothing in the paper's
//!    presets);
//! 5. the maps back in the user's original ids ([`MatchOutcome`]) with
//!    their ground-truth-free confidence signals
//!    ([`crate::confidence::assess`], also in `warnings`); the outcome
//!    also writes the output folder ([`MatchOutcome::write_to`]).
//!
//! Above a size threshold ([`LargeMeshOptions`], by default
//! [`DEFAULT_LARGE_THRESHOLD`] vertices) steps 3 and 4 run on the reduced
//! problems of the shapes and the maps are made dense before step 5
//! (the large-mesh path, `large.rs`).
//!
//! For shapes prepared once and matched many times, [`Matcher::match_shapes`]
//! runs steps 2 (bases only) to 5, and [`Matcher::start`] and
//! [`Matcher::refine`] split it so that one start serves several solver
//! configurations. Progress goes through [`crate::Progress`] (stages,
//! iterations, cancellation between them); the library prints nothing.

mod guide;
mod init_method;
mod large;
mod outcome;
mod request;

pub use init_method::{InitMethod, Initialized, LandmarkOrigin};
pub use large::{LargeMeshOptions, Reduced, ReducedMode, DEFAULT_LARGE_THRESHOLD};
pub use outcome::{MatchOutcome, Timings};
pub use request::{
    fit_config, fit_to_meshes, resolve_config, resolve_config_toml, MatchOptions, MatchRequest,
    MeshSource, DEFAULT_PRESET,
};

use crate::confidence::assess;
use crate::config::SolverConfig;
use crate::init::InitialMaps;
use crate::progress::{Progress, Stage};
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
    /// The initial maps, processed ids of the shapes that are solved: on
    /// the large-mesh path, sample ids of the reduced shapes.
    pub maps: InitialMaps,
    /// The initialization's landmark pairs, processed ids (`None` without
    /// landmarks): they guide the refinement when its configuration asks.
    pub landmarks: Option<Vec<(usize, usize)>>,
    /// Where `landmarks` come from (given ones are pinned and checked for
    /// handedness; found ones as the landmark-free options say).
    pub landmark_origin: LandmarkOrigin,
    /// The reduced problems, on the large-mesh path.
    pub reduced: Option<Arc<Reduced>>,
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
    // The mesh and what its reader left out (faces using a vertex twice).
    let read = |source: &MeshSource| -> Result<(TriMesh, Vec<String>), MatchError> {
        match source {
            MeshSource::Path(path) => {
                let file = fm_mesh::io::read_mesh_file(path)?;
                let warnings = file.warnings();
                Ok((file.mesh, warnings))
            }
            MeshSource::Mesh { mesh, .. } => Ok((mesh.clone(), Vec::new())),
        }
    };
    let (mesh_1, read_1) = read(&request.source)?;
    let (mesh_2, read_2) = read(&request.target)?;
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
    let read_warnings = [
        ("source", request.source.name(), read_1),
        ("target", request.target.name(), read_2),
    ]
    .into_iter()
    .flat_map(|(role, name, ws)| ws.into_iter().map(move |w| format!("{role} {name}: {w}")));
    start.warnings.splice(0..0, read_warnings);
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
    let landmarks = init.processed_landmarks(&shape_1, &shape_2)?;
    let reduced = if options
        .large
        .applies(shape_1.n_vertices(), shape_2.n_vertices())
    {
        // The landmarks are the first samples (exact on the reduced problems).
        let seeds = |side: fn(&(usize, usize)) -> usize| -> Vec<usize> {
            landmarks.iter().flatten().map(side).collect()
        };
        let (seeds_1, seeds_2) = (seeds(|p| p.0), seeds(|p| p.1));
        let (r_1, r_2) = rayon::join(
            || large::reduce(&shape_1, k, &options.large, &options.eigen, &seeds_1),
            || large::reduce(&shape_2, k, &options.large, &options.eigen, &seeds_2),
        );
        let ((r_1, space_1), (r_2, space_2)) = (
            r_1.map_err(|e| named.error(e, 0))?,
            r_2.map_err(|e| named.error(e, 1))?,
        );
        warnings.push(format!(
            "large meshes ({} and {} vertices): solved on reduced problems of {} and {} samples, \
             maps made dense at the end (MatchOptions::large, fm match --reduce)",
            shape_1.n_vertices(),
            shape_2.n_vertices(),
            space_1.n_samples(),
            space_2.n_samples()
        ));
        Some(Arc::new(Reduced {
            shapes: [Arc::new(r_1), Arc::new(r_2)],
            spaces: [space_1, space_2],
            lift: options.large.lift,
        }))
    } else {
        let (basis_1, basis_2) = rayon::join(|| shape_1.basis(k), || shape_2.basis(k));
        basis_1.map_err(|e| named.error(e, 0))?;
        basis_2.map_err(|e| named.error(e, 1))?;
        None
    };
    let shapes_wall = started.elapsed().as_secs_f64();
    progress.stage_finished(Stage::Shapes, shapes_wall);
    check_cancelled(progress)?;

    let t = Instant::now();
    progress.stage_started(Stage::Init, None);
    let mut init = init.clone();
    warnings.extend(init.fit_basis_size(k));
    let initialized = match &reduced {
        None => init.initialize(&shape_1, &shape_2)?,
        Some(r) => {
            let on_samples = large::reduced_init(&init, [&shape_1, &shape_2], &r.spaces)?;
            let mut on_samples = on_samples.initialize(&r.shapes[0], &r.shapes[1])?;
            // The reduced path guides with landmarks on the full shapes:
            // the given ones, or those the landmark-free start found on the
            // samples, moved to the samples' vertices (and the summary's
            // `chosen_landmarks` to the user's ids).
            let found = match (on_samples.origin, on_samples.landmarks.take()) {
                (LandmarkOrigin::Found { .. }, Some(pairs)) => {
                    let full = large::landmarks_of_samples(&pairs, &r.spaces);
                    let original = init_method::original_pairs(&full, &shape_1, &shape_2);
                    if let Some(info) = on_samples.info.as_object_mut() {
                        info.insert("chosen_landmarks".into(), serde_json::json!(original));
                    }
                    Some(full)
                }
                _ => None,
            };
            init_method::Initialized {
                landmarks: found.or_else(|| landmarks.clone()),
                ..on_samples
            }
        }
    };
    let init_seconds = t.elapsed().as_secs_f64();
    progress.stage_finished(Stage::Init, init_seconds);
    check_cancelled(progress)?;
    let [source_name, target_name] = named.names;
    Ok(Start {
        source: shape_1,
        target: shape_2,
        source_name,
        target_name,
        maps: initialized.maps,
        landmarks: initialized.landmarks,
        landmark_origin: initialized.origin,
        reduced,
        kind: init.kind().to_string(),
        info: initialized.info,
        n_eigen: k,
        k_lowered: k < options.n_eigen,
        timings: Timings {
            load: 0.0,
            shapes_wall,
            init: init_seconds,
            solve: 0.0,
            lift: 0.0,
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
    let (mut config, lowered) = fit_config(config, start.n_eigen);
    config.landmarks.pin &= start.landmark_origin.pin();
    let (shape_1, shape_2) = (&start.source, &start.target);
    let mut warnings = start.warnings.clone();
    warnings.extend(lowered);
    progress.stage_started(Stage::Solve, Some((config.nit + 1) * config.n_inner));
    let t = Instant::now();
    let (result, initial, lift_seconds, guidance_info) = match &start.reduced {
        None => {
            let guided =
                guide::guidance_for(shape_1, shape_2, start.landmarks.as_deref(), &config, None)?;
            let initial = guided.start.unwrap_or_else(|| start.maps.clone());
            let repaired = guide::solve_repairing(
                shape_1,
                shape_2,
                initial,
                &config,
                &guided.guidance,
                progress,
            )?;
            let mut result = repaired.result;
            // Building the guidance (geodesics, operators) counts as solving.
            result.seconds = t.elapsed().as_secs_f64();
            progress.stage_finished(Stage::Solve, result.seconds);
            if start.landmark_origin == LandmarkOrigin::Given {
                warnings.extend(guided.warning);
            }
            warnings.extend(repaired.warning);
            let mut info = guided.info;
            if let Some(repair) = repaired.info {
                info = serde_json::json!({ "mirror_repair": repair });
            }
            (result, repaired.initial, 0.0, info)
        }
        Some(reduced) => {
            if config.precise_final {
                warnings.push(
                    "precise_final is not available on the large-mesh path: the final maps are \
                     vertex to vertex"
                        .into(),
                );
                config.precise_final = false;
            }
            let refined = large::refine_reduced(
                reduced,
                [shape_1, shape_2],
                &start.maps,
                start.landmarks.as_deref(),
                &config,
                progress,
            )?;
            // Its warnings are the landmarks' handedness check: for given
            // landmarks only, as on the full path.
            if start.landmark_origin == LandmarkOrigin::Given {
                warnings.extend(refined.warnings);
            }
            (
                refined.result,
                refined.initial,
                refined.lift_seconds,
                refined.guidance,
            )
        }
    };
    let src_to_tgt = shape_1.map_to_original(&result.p2p_12, shape_2)?;
    let tgt_to_src = shape_2.map_to_original(&result.p2p_21, shape_1)?;
    let confidence = assess(shape_1, shape_2, &result.p2p_12, &result.p2p_21)?;
    warnings.extend(confidence.warnings.iter().cloned());
    Ok(MatchOutcome {
        source: Arc::clone(shape_1),
        target: Arc::clone(shape_2),
        source_name: start.source_name.clone(),
        target_name: start.target_name.clone(),
        src_to_tgt,
        tgt_to_src,
        initial,
        guidance: guidance_info,
        confidence,
        init_kind: start.kind.clone(),
        init_info: start.info.clone(),
        laplacian: shape_1.laplacian_kind(),
        n_eigen: start.n_eigen,
        timings: Timings {
            solve: result.seconds,
            lift: lift_seconds,
            ..start.timings
        },
        reduced: start.reduced.clone(),
        result,
        config,
        warnings,
    })
}
