//! The large-mesh path of the pipeline: above a size threshold the match
//! is solved on the reduced problem of each shape and the maps are made
//! dense at the end (`docs/large_meshes.md` says why this reduction, with
//! the measurements).
//!
//! 1. each shape's reduced problem ([`fm_spectral::reduced`]): m samples,
//!    compact local functions, the Galerkin Laplacian and a K-function
//!    reduced basis, as a [`Shape`] on the samples;
//!    the landmarks are the first samples, so they are vertices of it;
//! 2. the initialization in sample ids: landmarks and given maps go to the
//!    cells they fall in ([`reduced_init`]), WKS runs on the reduced basis;
//! 3. the solver, unchanged, on the two reduced shapes (every preset: the
//!    Dirichlet and RHM systems are the reduced Laplacian's, the energies
//!    that need edges use the mesh on the samples), guided as on full
//!    meshes ([`refine_reduced`]: the geodesic start, the pinned pairs and
//!    the orientation operators of the oriented presets, all built on the
//!    samples' mesh with the reduced basis);
//! 4. the dense maps ([`lift_result`]): for each vertex, the nearest vertex
//!    in the final spectral embedding (`Phi_1 C_12^T` against `Phi_2`,
//!    the reduced basis lifted to the vertices), searched only where the
//!    reduced map points. Memory O(n K).

use super::{check_cancelled, guide};
use crate::config::SolverConfig;
use crate::guidance::LandmarkPairs;
use crate::init::InitialMaps;
use crate::pipeline::InitMethod;
use crate::progress::{Progress, Stage};
use crate::solver::{solve_guided, MatchResult};
use crate::MatchError;
use fm_mesh::geodesic::dijkstra;
use fm_mesh::VertexMap;
use fm_spectral::eigen::EigenOptions;
use fm_spectral::reduced::{lift_map, LiftOptions, ReducedOptions, ReducedSpace};
use fm_spectral::{Shape, SpectralError};
use ndarray::Array2;
use rayon::prelude::*;
use serde_json::Value;
use std::sync::Arc;
use std::time::Instant;

/// Meshes with at least this many processed vertices (either shape) take
/// the large-mesh path by default: below it the full problem costs seconds
/// and results stay those of the full problem.
pub const DEFAULT_LARGE_THRESHOLD: usize = 12_000;

/// When a match takes the large-mesh path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReducedMode {
    /// When either shape has at least `threshold` processed vertices.
    Auto,
    /// Always (tests, comparisons).
    Always,
    /// Never: the full problem whatever the size.
    Never,
}

/// How the pipeline treats large meshes ([`crate::pipeline::MatchOptions`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LargeMeshOptions {
    pub mode: ReducedMode,
    /// The vertex count from which [`ReducedMode::Auto`] reduces (default
    /// [`DEFAULT_LARGE_THRESHOLD`]).
    pub threshold: usize,
    /// Samples and local functions of each reduced problem.
    pub reduced: ReducedOptions,
    /// The dense lift of the final maps.
    pub lift: LiftOptions,
}

impl Default for LargeMeshOptions {
    fn default() -> Self {
        LargeMeshOptions {
            mode: ReducedMode::Auto,
            threshold: DEFAULT_LARGE_THRESHOLD,
            reduced: ReducedOptions::default(),
            lift: LiftOptions::default(),
        }
    }
}

impl LargeMeshOptions {
    /// Whether shapes of `n_1` and `n_2` processed vertices take the path.
    /// Never when a shape has fewer vertices than samples asked for.
    pub fn applies(&self, n_1: usize, n_2: usize) -> bool {
        if n_1.min(n_2) <= self.reduced.n_samples {
            return false;
        }
        match self.mode {
            ReducedMode::Auto => n_1.max(n_2) >= self.threshold,
            ReducedMode::Always => true,
            ReducedMode::Never => false,
        }
    }
}

/// The reduced problems of the two shapes of a match.
#[derive(Debug)]
pub struct Reduced {
    /// The reduced shapes (vertex j is sample j), source then target.
    pub shapes: [Arc<Shape>; 2],
    /// Their samples, local functions and cells.
    pub spaces: [ReducedSpace; 2],
    pub lift: LiftOptions,
}

/// The reduced problem of `shape` with a basis of `k` functions, its first
/// samples `seeds` (processed ids: the landmarks).
pub(crate) fn reduce(
    shape: &Shape,
    k: usize,
    opts: &LargeMeshOptions,
    eigen: &EigenOptions,
    seeds: &[usize],
) -> Result<(Shape, ReducedSpace), SpectralError> {
    let space = ReducedSpace::with_seeds(shape.mesh(), shape.laplacian()?, &opts.reduced, seeds)?;
    let reduced = space.shape(shape.mesh(), k, eigen)?;
    Ok((reduced, space))
}

/// The sample (cell) of each original vertex id of `full`.
fn sample_of_original(full: &Shape, space: &ReducedSpace) -> Vec<usize> {
    full.processed_of_original()
        .iter()
        .map(|&p| space.cells[p])
        .collect()
}

/// Landmark pairs between samples (indices into each space's `samples`,
/// as the reduced shapes number their vertices) as pairs of the full
/// shapes' processed vertices.
pub(crate) fn landmarks_of_samples(
    pairs: &[(usize, usize)],
    spaces: &[ReducedSpace; 2],
) -> Vec<(usize, usize)> {
    pairs
        .iter()
        .map(|&(a, b)| (spaces[0].samples[a], spaces[1].samples[b]))
        .collect()
}

/// `init` with its ids moved from the user's meshes to the samples of the
/// reduced problems: a landmark to the sample of its cell, a given map to
/// the map of the samples (sample j of S1 goes to the cell of the image of
/// its vertex). Errors: ids out of range (checked before, by
/// [`InitMethod::check`] on the full meshes).
pub(crate) fn reduced_init(
    init: &InitMethod,
    full: [&Shape; 2],
    spaces: &[ReducedSpace; 2],
) -> Result<InitMethod, MatchError> {
    init.check(full[0].n_original(), full[1].n_original())?;
    let cell_1 = sample_of_original(full[0], &spaces[0]);
    let cell_2 = sample_of_original(full[1], &spaces[1]);
    // A map between the user's meshes as a map between samples.
    let on_samples = |map: &Option<VertexMap>, from: usize| -> Result<_, MatchError> {
        let (shape, space, cell_to) = match from {
            0 => (full[0], &spaces[0], &cell_2),
            _ => (full[1], &spaces[1], &cell_1),
        };
        map.as_ref()
            .map(|m| {
                let to: Vec<usize> = space
                    .samples
                    .iter()
                    .map(|&v| cell_to[m.as_slice()[shape.original_ids()[v]]])
                    .collect();
                VertexMap::new(to, spaces[1 - from].n_samples()).map_err(MatchError::from)
            })
            .transpose()
    };
    Ok(match init {
        InitMethod::Landmarks { pairs, options } => InitMethod::Landmarks {
            pairs: pairs.iter().map(|&(a, b)| (cell_1[a], cell_2[b])).collect(),
            options: options.clone(),
        },
        InitMethod::Wks(options) => InitMethod::Wks(options.clone()),
        InitMethod::LandmarkFree(options) => InitMethod::LandmarkFree(options.clone()),
        InitMethod::Maps {
            src_to_tgt,
            tgt_to_src,
            derive,
        } => InitMethod::Maps {
            src_to_tgt: on_samples(src_to_tgt, 0)?,
            tgt_to_src: on_samples(tgt_to_src, 1)?,
            derive: *derive,
        },
        InitMethod::GroundTruthBlur {
            src_to_tgt,
            tgt_to_src,
            k,
        } => InitMethod::GroundTruthBlur {
            src_to_tgt: on_samples(src_to_tgt, 0)?,
            tgt_to_src: on_samples(tgt_to_src, 1)?,
            k: *k,
        },
    })
}

/// Maps between samples as maps between the full shapes' vertices, each
/// vertex sent where its cell's sample goes (piecewise constant: for the
/// outcome's record of the initial maps).
pub(crate) fn spread_maps(maps: &InitialMaps, reduced: &Reduced) -> InitialMaps {
    let [s1, s2] = &reduced.spaces;
    InitialMaps {
        p2p_12: s1
            .cells
            .iter()
            .map(|&c| s2.samples[maps.p2p_12[c]])
            .collect(),
        p2p_21: s2
            .cells
            .iter()
            .map(|&c| s1.samples[maps.p2p_21[c]])
            .collect(),
    }
}

/// The dense result of a solve on the reduced shapes: both maps for every
/// vertex of the full shapes (processed ids) by [`lift_map`] in the final
/// spectral embedding, `Y` lifted by the local functions, no precise maps
/// (the lift is the final map). The functional maps stay those of the
/// reduced bases.
pub(crate) fn lift_result(
    result: MatchResult,
    reduced: &Reduced,
) -> Result<MatchResult, MatchError> {
    let [space_1, space_2] = &reduced.spaces;
    let (k_2, k_1) = result.c_12.dim();
    let basis_1 = reduced.shapes[0].basis(k_1)?;
    let basis_2 = reduced.shapes[1].basis(k_2)?;
    let (phi_1, phi_2) = rayon::join(
        || space_1.lift(basis_1.truncated(k_1)?),
        || space_2.lift(basis_2.truncated(k_2)?),
    );
    let (phi_1, phi_2) = (phi_1?, phi_2?);
    // p2p_21 = NN(Phi_1 C_12^T, Phi_2); p2p_12 = NN(Phi_2 C_21^T, Phi_1).
    let mapped_1 = phi_1.dot(&result.c_12.t());
    let mapped_2 = phi_2.dot(&result.c_21.t());
    let (p2p_21, p2p_12) = rayon::join(
        || {
            lift_map(
                space_2,
                space_1,
                &result.p2p_21,
                phi_2.view(),
                mapped_1.view(),
                &reduced.lift,
            )
        },
        || {
            lift_map(
                space_1,
                space_2,
                &result.p2p_12,
                phi_1.view(),
                mapped_2.view(),
                &reduced.lift,
            )
        },
    );
    let lift_y = |y: Option<Array2<f64>>, space: &ReducedSpace| -> Result<_, MatchError> {
        Ok(match y {
            Some(y) => Some(space.lift(y.view())?),
            None => None,
        })
    };
    Ok(MatchResult {
        p2p_12: p2p_12?,
        p2p_21: p2p_21?,
        y_12: lift_y(result.y_12, space_1)?,
        y_21: lift_y(result.y_21, space_2)?,
        precise_12: None,
        precise_21: None,
        ..result
    })
}

/// What [`refine_reduced`] gives the outcome.
pub(crate) struct Refined {
    /// The dense result (processed ids of the full shapes).
    pub result: MatchResult,
    /// The initial maps the solver started from, spread to the full shapes.
    pub initial: InitialMaps,
    pub lift_seconds: f64,
    /// The summary's `guidance` (`null` when nothing is guided).
    pub guidance: Value,
    /// The landmarks' handedness warning, if any.
    pub warnings: Vec<String>,
}

/// Step 4 of the pipeline on the reduced problems: the guidance of
/// `config` from `landmarks` (processed ids of the full shapes; they are
/// samples, see [`reduce`]) built on the reduced shapes exactly as on full
/// ones (geodesic distances on the samples' mesh, orientation operators of
/// those distance fields in the reduced basis), the guided solve from
/// `maps` (sample ids) or the geodesic start, the dense lift, and the
/// landmark pairs pinned again in both dense maps when `config` pins them.
/// Opens and closes [`Stage::Solve`] and [`Stage::Lift`].
pub(crate) fn refine_reduced(
    reduced: &Reduced,
    full: [&Shape; 2],
    maps: &InitialMaps,
    landmarks: Option<&[(usize, usize)]>,
    config: &SolverConfig,
    progress: &mut dyn Progress,
) -> Result<Refined, MatchError> {
    let [r_1, r_2] = &reduced.shapes;
    let [space_1, space_2] = &reduced.spaces;
    let t = Instant::now();
    let on_samples: Option<Vec<(usize, usize)>> = landmarks.map(|pairs| {
        pairs
            .iter()
            .map(|&(a, b)| (space_1.cells[a], space_2.cells[b]))
            .collect()
    });
    let guided_by_landmarks = config.landmarks.is_used() || config.orientation.is_on();
    let distances = match landmarks {
        Some(pairs) if guided_by_landmarks => Some(sample_distances(reduced, full, pairs)?),
        _ => None,
    };
    let guided = guide::guidance_for(r_1, r_2, on_samples.as_deref(), config, distances)?;
    let initial = guided.start.unwrap_or_else(|| maps.clone());
    let mut result = solve_guided(r_1, r_2, &initial, config, &guided.guidance, progress)?;
    result.seconds = t.elapsed().as_secs_f64();
    progress.stage_finished(Stage::Solve, result.seconds);
    check_cancelled(progress)?;
    let t = Instant::now();
    progress.stage_started(Stage::Lift, None);
    let mut dense = lift_result(result, reduced)?;
    if let (Some(pairs), true) = (landmarks, config.landmarks.pin) {
        LandmarkPairs::new(pairs, dense.p2p_12.len(), dense.p2p_21.len(), 1)?
            .pin(&mut dense.p2p_12, &mut dense.p2p_21);
    }
    let lift_seconds = t.elapsed().as_secs_f64();
    progress.stage_finished(Stage::Lift, lift_seconds);
    let mut guidance = guided.info;
    if let Value::Object(fields) = &mut guidance {
        fields.insert(
            "on".into(),
            Value::from("the reduced problems (samples' mesh, reduced basis)"),
        );
    }
    Ok(Refined {
        result: dense,
        initial: spread_maps(&initial, reduced),
        lift_seconds,
        guidance,
        warnings: guided.warning.into_iter().collect(),
    })
}

/// The distances from each landmark to every sample (m x L per shape,
/// column l pair l's): edge-graph Dijkstra on the full meshes, read at the
/// samples. On the samples' own mesh (a rough dual of the cells) the heat
/// method's distances are too coarse to tell left from right reliably
/// (`docs/large_meshes.md`, measured); a Dijkstra sweep of the full mesh
/// costs O(n log n) per landmark and O(n) memory at a time.
fn sample_distances(
    reduced: &Reduced,
    full: [&Shape; 2],
    pairs: &[(usize, usize)],
) -> Result<(Array2<f64>, Array2<f64>), MatchError> {
    let on = |side: usize| -> Result<Array2<f64>, MatchError> {
        let space = &reduced.spaces[side];
        let mesh = full[side].mesh();
        let sources: Vec<usize> = pairs
            .iter()
            .map(|p| if side == 0 { p.0 } else { p.1 })
            .collect();
        let columns: Vec<Vec<f64>> = sources
            .par_iter()
            .map(|&s| {
                let field = dijkstra(mesh, &[s])?;
                Ok(space.samples.iter().map(|&v| field[v]).collect())
            })
            .collect::<Result<_, fm_mesh::MeshError>>()?;
        // Dijkstra's distances are >= 0: the clamp of distance_columns
        // changes nothing.
        Ok(crate::guidance::distance_columns(
            space.n_samples(),
            &columns,
        ))
    };
    let (d_1, d_2) = rayon::join(|| on(0), || on(1));
    Ok((d_1?, d_2?))
}
