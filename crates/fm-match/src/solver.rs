//! One solver for ZoomOut, Discrete Optimization and the smooth method
//! (docs/algorithm.md sections 2-5), driven by a [`SolverConfig`].
//!
//! For each k of the schedule (`k_init + step * t`, t = 0..=nit, or spaced to
//! `k_max`), `n_inner` times:
//! 1. `C_12` from `p2p_21` (and `p2p_12` for the bijective update), `C_21`
//!    symmetrically; optionally orthogonalized;
//! 2. with a smoothness energy: `Y_21` (n2 x 3, positions on S1 for S2's
//!    vertices) and `Y_12` from the current maps;
//! 3. `p2p_12` and `p2p_21` by exact nearest neighbours on the stacked
//!    spectral blocks (weighted, normalized, times `global_reweight`) and
//!    the primal block `[X_1 ; Y_21]` times `gamma_t`.
//!
//! The two directions of each step are independent, so they run in parallel
//! (`config.knn.parallel_directions`); the result does not depend on it.

use crate::config::{Directions, FmapConfig, FmapUpdateKind, SolverConfig};
use crate::embedding::{
    block_energies, coefficient_blocks, euclidean_gram, reduced_embeddings, stacked_block_energies,
};
use crate::guidance::Guidance;
use crate::progress::Progress;
use crate::{InitialMaps, MatchError};
use fm_energies::fmap_orientation::{
    fmap_bijective_pair_oriented, fmap_single_oriented, OrientationPenalty,
};
use fm_energies::fmap_update::{fmap_bijective_pair, fmap_single, try_orthogonalize};
use fm_energies::smooth::{make_energy, SmoothInput, SmoothnessEnergy};
use fm_energies::spectral::{
    block_energy, primal_block, spectral_blocks_21, stack_blocks, EmbeddingBlock,
};
use fm_mesh::vertex_map::check_map;
use fm_spectral::knn::{nearest_neighbors_with_memory, SearchMemory};
use fm_spectral::maps::PrecisePointMap;
use fm_spectral::projection::{precise_map_from_embeddings, PreciseOptions};
use fm_spectral::Shape;
use ndarray::{Array2, ArrayView2};
use std::time::Instant;

/// What happened in one inner iteration.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct IterationRecord {
    /// The spectral size k of this iteration.
    pub k: usize,
    /// Index of k in the schedule (0..=nit).
    pub outer: usize,
    /// Inner iteration at this k (0..n_inner).
    pub inner: usize,
    /// The factor `gamma_t` of the primal block (`None` without smoothness).
    pub gamma: Option<f64>,
    /// Energies after this iteration's pointwise update, by name: each
    /// embedding block of each direction (`"coupling_21"`, ... with its
    /// weight applied, evaluated at the new map) and each smoothness energy
    /// (`"dirichlet_21"`, ... at the new `Y`, before the map update).
    pub energies: Vec<(String, f64)>,
    /// Wall seconds of this iteration.
    pub seconds: f64,
}

/// The output of [`solve`]. Processed vertex ids throughout.
#[derive(Debug, Clone)]
pub struct MatchResult {
    /// n1 entries: for each vertex of S1 its vertex on S2.
    pub p2p_12: Vec<usize>,
    /// n2 entries: for each vertex of S2 its vertex on S1.
    pub p2p_21: Vec<usize>,
    /// `C_12` (k x k, the last k) of the last iteration: the functional map
    /// from which the final `p2p_21` was computed (from the previous maps).
    pub c_12: Array2<f64>,
    /// `C_21` (k x k), likewise for `p2p_12`.
    pub c_21: Array2<f64>,
    /// The last `Y_12` (n1 x 3, positions on S2 for S1's vertices), smooth
    /// method only.
    pub y_12: Option<Array2<f64>>,
    /// The last `Y_21` (n2 x 3), smooth method only.
    pub y_21: Option<Array2<f64>>,
    /// With `precise_final`: S2's vertices sent to points on S1's triangles,
    /// by projection in the final embedding.
    pub precise_21: Option<PrecisePointMap>,
    /// With `precise_final`: S1's vertices sent to points on S2's triangles.
    pub precise_12: Option<PrecisePointMap>,
    /// One record per inner iteration.
    pub iterations: Vec<IterationRecord>,
    /// Wall seconds of the whole solve.
    pub seconds: f64,
}

/// Run `f` and `g`, in parallel when `parallel`.
fn both<A: Send, B: Send>(
    parallel: bool,
    f: impl FnOnce() -> A + Send,
    g: impl FnOnce() -> B + Send,
) -> (A, B) {
    if parallel {
        rayon::join(f, g)
    } else {
        (f(), g())
    }
}

/// `(C_12, C_21)` (k2 x k1, k1 x k2) from the maps, as `fmap` says; the
/// bijective update computes both directions at once (shared products).
/// `one_way` ([`Directions::TargetToSource`], single update only): `C_12`
/// alone, and `C_21 = C_12^T`. With an orientation `penalty`, the oriented
/// updates (`C_21` with the operators' roles swapped).
fn update_fmaps(
    fmap: &FmapConfig,
    one_way: bool,
    parallel: bool,
    penalty: Option<&OrientationPenalty<'_>>,
    (p2p_12, p2p_21): (&[usize], &[usize]),
    (phi_1, phi_2): (ArrayView2<'_, f64>, ArrayView2<'_, f64>),
    (mass_1, mass_2): (&[f64], &[f64]),
) -> Result<(Array2<f64>, Array2<f64>), MatchError> {
    let orthogonal = |c: Array2<f64>| -> Result<Array2<f64>, MatchError> {
        Ok(if fmap.orthogonalize {
            try_orthogonalize(c.view())?
        } else {
            c
        })
    };
    // C_12 from p2p_21, and C_21 from p2p_12 (the penalty's roles swapped).
    let single_12 = || -> Result<Array2<f64>, MatchError> {
        Ok(match penalty {
            Some(p) => fmap_single_oriented(p2p_21, phi_1, phi_2, mass_2, p)?.0,
            None => fmap_single(p2p_21, phi_1, phi_2, mass_2)?,
        })
    };
    if one_way {
        let c_12 = orthogonal(single_12()?)?;
        let c_21 = c_12.t().to_owned();
        return Ok((c_12, c_21));
    }
    let single_21 = || -> Result<Array2<f64>, MatchError> {
        Ok(match penalty {
            Some(p) => fmap_single_oriented(p2p_12, phi_2, phi_1, mass_1, &p.swapped())?.0,
            None => fmap_single(p2p_12, phi_2, phi_1, mass_1)?,
        })
    };
    let (c_12, c_21) = match fmap.update {
        FmapUpdateKind::Single => {
            let (c_12, c_21) = both(parallel, single_12, single_21);
            (c_12?, c_21?)
        }
        FmapUpdateKind::Bijective => {
            let (maps, bases, masses) = ((p2p_12, p2p_21), (phi_1, phi_2), (mass_1, mass_2));
            let w = fmap.bijective_w();
            match penalty {
                Some(p) => fmap_bijective_pair_oriented(maps, bases, masses, w, p)?.0,
                None => fmap_bijective_pair(maps, bases, masses, w)?,
            }
        }
    };
    let (o_12, o_21) = both(parallel, || orthogonal(c_12), || orthogonal(c_21));
    Ok((o_12?, o_21?))
}

/// One direction's view of the two shapes, written as the update of
/// `p2p_21`: "2" is the domain of the map being updated (its rows query),
/// "1" the shape it points into (searched), as in
/// `fm_energies::spectral::spectral_blocks_21`. The update of `p2p_12`
/// takes S1 as "2" and S2 as "1" (see `solve`).
struct Side<'a> {
    /// The guidance's descriptors of the image and the domain (n_1 x p,
    /// n_2 x p), when the configuration weighs them.
    descriptors: Option<(ArrayView2<'a, f64>, ArrayView2<'a, f64>)>,
    /// Basis of the domain, n_2 x k.
    phi_2: ArrayView2<'a, f64>,
    /// Basis of the image, n_1 x k.
    phi_1: ArrayView2<'a, f64>,
    evals_2: &'a [f64],
    evals_1: &'a [f64],
    /// Vertex positions of the image, n_1 x 3.
    points_1: ArrayView2<'a, f64>,
    /// Lumped mass of the domain, n_2 entries.
    mass_2: &'a [f64],
    /// [`euclidean_gram`] of `phi_2`, for the block energies.
    gram_2: ArrayView2<'a, f64>,
}

/// The primal block of the update of `p2p_21`: `[X_1 ; y_21]` times
/// `gamma_t` (empty without a smoothness energy).
fn primal_blocks(
    config: &SolverConfig,
    side: &Side<'_>,
    y_21: Option<ArrayView2<'_, f64>>,
    gamma: Option<f64>,
) -> Result<Vec<EmbeddingBlock>, MatchError> {
    let mut primal = Vec::new();
    if let (Some(sm), Some(y), Some(gamma)) = (&config.smooth, y_21, gamma) {
        primal.push(primal_block(
            side.points_1,
            y,
            side.mass_2,
            sm.couple_weight,
            sm.normalize_terms,
            gamma,
        )?);
    }
    if let Some((d_1, d_2)) = side.descriptors {
        primal.push(crate::guidance::descriptor_block(
            d_1,
            d_2,
            side.mass_2,
            config.landmarks.weight,
        )?);
    }
    Ok(primal)
}

/// Every embedding block of the update of `p2p_21`, materialized (n_1 and
/// n_2 rows): for the precise projection, which needs the real embedding.
fn full_blocks(
    config: &SolverConfig,
    side: &Side<'_>,
    c_12: ArrayView2<'_, f64>,
    c_21: ArrayView2<'_, f64>,
    y_21: Option<ArrayView2<'_, f64>>,
    gamma: Option<f64>,
) -> Result<Vec<EmbeddingBlock>, MatchError> {
    let mut blocks = spectral_blocks_21(
        &config.spectral,
        (side.phi_1, side.phi_2),
        (side.evals_1, side.evals_2),
        (c_12, c_21),
        None,
    )?;
    blocks.extend(primal_blocks(config, side, y_21, gamma)?);
    Ok(blocks)
}

/// Energies by block name.
type NamedEnergies = Vec<(&'static str, f64)>;

/// The update of `p2p_21` (n_2 entries): exact nearest neighbours of the
/// spectral blocks (`c_12` k x k from `p2p_21`, `c_21`) and the primal block
/// of `y_21` (n_2 x 3), queried in the narrower equivalent embedding of
/// [`crate::embedding`] with the `previous` map as the search's hint (same
/// answer, tighter pruning from the start) and this direction's `memory`
/// of the search's partitions (same answer, less partitioning). Also
/// returns each block's energy at the new map.
#[allow(clippy::too_many_arguments)]
fn update_direction(
    config: &SolverConfig,
    side: &Side<'_>,
    c_12: ArrayView2<'_, f64>,
    c_21: ArrayView2<'_, f64>,
    y_21: Option<ArrayView2<'_, f64>>,
    gamma: Option<f64>,
    previous: &[usize],
    memory: &mut SearchMemory,
) -> Result<(Vec<usize>, NamedEnergies), MatchError> {
    let k = side.phi_2.ncols();
    let coefficients =
        coefficient_blocks(&config.spectral, k, side.evals_1, side.evals_2, c_12, c_21)?;
    let primal = primal_blocks(config, side, y_21, gamma)?;
    let embedding = reduced_embeddings(&coefficients, &primal, side.phi_1, side.phi_2)?;
    let hint = config.knn.warm_start.then_some(previous);
    let p2p = nearest_neighbors_with_memory(
        embedding.emb_1.view(),
        embedding.emb_2.view(),
        hint,
        &config.knn.options(),
        memory,
    )?;
    let mut energies = if embedding.stacked {
        stacked_block_energies(&coefficients, &embedding, &p2p)
    } else {
        block_energies(&coefficients, side.phi_1, side.phi_2, side.gram_2, &p2p)?
    };
    energies.extend(primal.iter().map(|b| (b.name, block_energy(b, &p2p))));
    Ok((p2p, energies))
}

/// The vertex-to-point map of `p2p_21` (in [`Side`] terms): each vertex of
/// the domain projected onto the image's triangles (`faces_1`) in the full
/// stacked embedding of `blocks`.
fn precise_from_blocks(
    config: &SolverConfig,
    faces_1: &[[usize; 3]],
    blocks: &[EmbeddingBlock],
    p2p_21: &[usize],
) -> Result<PrecisePointMap, MatchError> {
    let (emb_1, emb_2) = stack_blocks(blocks)?;
    let options = PreciseOptions {
        knn: config.knn.options(),
        ..PreciseOptions::default()
    };
    Ok(precise_map_from_embeddings(
        emb_1.view(),
        faces_1,
        emb_2.view(),
        Some(p2p_21),
        &options,
    )?)
}

/// Refine `init` between `shape_1` (S1, source) and `shape_2` (S2, target)
/// with `config`; `progress` hears of every inner iteration and is asked
/// after each whether to stop ([`MatchError::Cancelled`]).
///
/// Both maps are refined at every iteration, except with
/// [`Directions::TargetToSource`]: then `p2p_21` and `C_12` alone, and
/// `p2p_12` once, at the last iteration, from `C_21 = C_12^T` (the records
/// before the last have no `_12` energies).
///
/// `init.p2p_12` must have n1 entries below n2 and `init.p2p_21` n2 entries
/// below n1 (processed ids). Every k of the schedule must be at most both
/// vertex counts; the bases come from [`Shape::basis`] (the cached basis
/// when it is large enough, so compute the basis size K you want first).
/// Errors (never panics): invalid configuration, map lengths or ids, k
/// above a vertex count, numerical failures of a solve, cancellation.
pub fn solve(
    shape_1: &Shape,
    shape_2: &Shape,
    init: &InitialMaps,
    config: &SolverConfig,
    progress: &mut dyn Progress,
) -> Result<MatchResult, MatchError> {
    solve_guided(
        shape_1,
        shape_2,
        init,
        config,
        &Guidance::default(),
        progress,
    )
}

/// [`solve`] with a [`Guidance`]: as the configuration's `[orientation]`
/// and `[landmarks]` tables say, the functional-map updates carry the
/// orientation penalty of the guidance's operators, the pointwise updates
/// the block of its descriptors, and its landmark pairs are pinned in both
/// maps after every pointwise update (so the output maps send each landmark
/// exactly to its partner). Parts the configuration does not use are
/// ignored; with an empty guidance this is [`solve`].
///
/// Errors: as [`solve`], and guidance whose sizes do not fit the shapes.
pub fn solve_guided(
    shape_1: &Shape,
    shape_2: &Shape,
    init: &InitialMaps,
    config: &SolverConfig,
    guidance: &Guidance,
    progress: &mut dyn Progress,
) -> Result<MatchResult, MatchError> {
    let start = Instant::now();
    config.validate()?;
    let (n1, n2) = (shape_1.n_vertices(), shape_2.n_vertices());
    check_map("initial p2p_12 (source to target)", &init.p2p_12, n1, n2)?;
    check_map("initial p2p_21 (target to source)", &init.p2p_21, n2, n1)?;
    let ks = config.k_schedule();
    let k_top = ks.iter().copied().max().unwrap_or(0);
    // Basis functions the energy reads (Smooth Shells' K).
    let (energy_k, energy_label) = config.smooth.as_ref().map_or((0, String::new()), |sm| {
        (
            sm.energy.basis_size(),
            format!(" (read by the '{}' energy)", sm.kind()),
        )
    });
    for (shape, which) in [(shape_1, " of the source"), (shape_2, " of the target")] {
        for (k, what) in [(k_top, String::new()), (energy_k, energy_label.clone())] {
            if k > shape.n_vertices() {
                return Err(MatchError::BasisTooSmall {
                    k,
                    basis_k: shape.n_vertices(),
                    which: format!("{which}{what}"),
                });
            }
        }
    }
    let (basis_1, basis_2) = (
        shape_1.basis(k_top.max(energy_k))?,
        shape_2.basis(k_top.max(energy_k))?,
    );
    let (laplacian_1, laplacian_2) = (shape_1.laplacian()?, shape_2.laplacian()?);
    let gammas = config.gamma_schedule();
    let parallel = config.knn.parallel_directions;
    // Only p2p_21 is refined; p2p_12 is computed at the last iteration.
    let one_way = config.directions == Directions::TargetToSource;

    // energy_21 has domain S2 and gives Y_21; energy_12 has domain S1.
    let mut energies: Option<(Box<dyn SmoothnessEnergy>, Box<dyn SmoothnessEnergy>)> =
        match &config.smooth {
            None => None,
            Some(sm) => {
                let (e21, e12) = both(
                    parallel,
                    || make_energy(sm, shape_2.mesh(), laplacian_2, Some(&basis_2)),
                    || make_energy(sm, shape_1.mesh(), laplacian_1, Some(&basis_1)),
                );
                Some((e21?, e12?))
            }
        };

    let (x_1, x_2) = (shape_1.points(), shape_2.points());
    let (mass_1, mass_2) = (&laplacian_1.mass[..], &laplacian_2.mass[..]);
    guidance.check(n1, n2)?;
    let landmarks = guidance.landmarks.as_ref().filter(|_| config.landmarks.pin);
    let descriptors = guidance
        .descriptors
        .as_ref()
        .filter(|_| config.landmarks.weight > 0.0);
    let penalty = guidance
        .orientation
        .as_ref()
        .filter(|ops| config.orientation.is_on() && !ops.is_empty())
        .map(|ops| OrientationPenalty {
            ops_1: &ops.ops_1,
            ops_2: &ops.ops_2,
            weight: config.orientation.weight,
            reversing: config.orientation.reversing,
            max_iterations: config.orientation.cg_iterations,
            tolerance: 1e-6,
        });
    let penalty_weights = config.orientation.weight_schedule(ks.len());
    let mut p2p_12 = init.p2p_12.clone();
    let mut p2p_21 = init.p2p_21.clone();
    if let Some(l) = landmarks {
        l.pin(&mut p2p_12, &mut p2p_21);
    }
    let mut c_12 = Array2::<f64>::zeros((0, 0));
    let mut c_21 = Array2::<f64>::zeros((0, 0));
    let mut y_12: Option<Array2<f64>> = None;
    let mut y_21: Option<Array2<f64>> = None;
    let mut last_blocks = None;
    let (mut memory_12, mut memory_21) = (SearchMemory::new(), SearchMemory::new());
    let mut iterations = Vec::with_capacity(ks.len() * config.n_inner);

    for (outer, &k) in ks.iter().enumerate() {
        let phi_1 = basis_1.truncated(k)?;
        let phi_2 = basis_2.truncated(k)?;
        let evals_1 = basis_1.eigenvalues_truncated(k)?;
        let evals_2 = basis_2.eigenvalues_truncated(k)?;
        let gamma = gammas.get(outer).copied();
        let (gram_1, gram_2) = both(parallel, || euclidean_gram(phi_1), || euclidean_gram(phi_2));
        for inner in 0..config.n_inner {
            let t = Instant::now();
            let mut record_energies = Vec::new();

            let penalty_t = penalty.map(|p| OrientationPenalty {
                weight: penalty_weights[outer],
                ..p
            });
            (c_12, c_21) = update_fmaps(
                &config.fmap,
                one_way,
                parallel,
                penalty_t.as_ref().filter(|p| p.weight > 0.0),
                (&p2p_12, &p2p_21),
                (phi_1, phi_2),
                (mass_1, mass_2),
            )?;

            if let Some((energy_21, energy_12)) = energies.as_mut() {
                let input_21 = SmoothInput {
                    p2p_21: &p2p_21,
                    p2p_12: &p2p_12,
                    points_1: x_1,
                    mass_1,
                    y_prev: y_21.as_ref().map(|y| y.view()),
                };
                let input_12 = SmoothInput {
                    p2p_21: &p2p_12,
                    p2p_12: &p2p_21,
                    points_1: x_2,
                    mass_1: mass_2,
                    y_prev: y_12.as_ref().map(|y| y.view()),
                };
                let (new_y_21, new_y_12) = both(
                    parallel,
                    || energy_21.solve(&input_21),
                    || energy_12.solve(&input_12),
                );
                let (new_y_21, new_y_12) = (new_y_21?, new_y_12?);
                record_energies.push((
                    format!("{}_21", energy_21.name()),
                    energy_21.energy(&input_21, new_y_21.view()),
                ));
                record_energies.push((
                    format!("{}_12", energy_12.name()),
                    energy_12.energy(&input_12, new_y_12.view()),
                ));
                y_21 = Some(new_y_21);
                y_12 = Some(new_y_12);
            }

            // p2p_21: domain S2, as written; p2p_12: domain S1, roles swapped.
            let side_12 = Side {
                descriptors: descriptors.map(|(d_1, d_2)| (d_2.view(), d_1.view())),
                phi_2: phi_1,
                phi_1: phi_2,
                evals_2: evals_1,
                evals_1: evals_2,
                points_1: x_2,
                mass_2: mass_1,
                gram_2: gram_1.view(),
            };
            let side_21 = Side {
                descriptors: descriptors.map(|(d_1, d_2)| (d_1.view(), d_2.view())),
                phi_2,
                phi_1,
                evals_2,
                evals_1,
                points_1: x_1,
                mass_2,
                gram_2: gram_2.view(),
            };
            let (y_12_view, y_21_view) = (
                y_12.as_ref().map(|y| y.view()),
                y_21.as_ref().map(|y| y.view()),
            );
            let last = outer + 1 == ks.len() && inner + 1 == config.n_inner;
            if config.precise_final && last {
                // The final maps are projected in the embedding that produced them.
                last_blocks = Some((
                    full_blocks(config, &side_12, c_21.view(), c_12.view(), y_12_view, gamma)?,
                    full_blocks(config, &side_21, c_12.view(), c_21.view(), y_21_view, gamma)?,
                ));
            }
            // One way, p2p_12 keeps its start until the last iteration.
            let update_12 = !one_way || last;
            let (res_12, res_21) = both(
                parallel,
                || {
                    update_12
                        .then(|| {
                            update_direction(
                                config,
                                &side_12,
                                c_21.view(),
                                c_12.view(),
                                y_12_view,
                                gamma,
                                &p2p_12,
                                &mut memory_12,
                            )
                        })
                        .transpose()
                },
                || {
                    update_direction(
                        config,
                        &side_21,
                        c_12.view(),
                        c_21.view(),
                        y_21_view,
                        gamma,
                        &p2p_21,
                        &mut memory_21,
                    )
                },
            );
            let energies_12 = match res_12? {
                Some((new_12, energies_12)) => {
                    p2p_12 = new_12;
                    energies_12
                }
                None => Vec::new(),
            };
            let (new_21, energies_21) = res_21?;
            p2p_21 = new_21;
            if let Some(l) = landmarks {
                l.pin(&mut p2p_12, &mut p2p_21);
            }
            for (energies, suffix) in [(energies_12, "12"), (energies_21, "21")] {
                record_energies.extend(
                    energies
                        .into_iter()
                        .map(|(name, e)| (format!("{name}_{suffix}"), e)),
                );
            }
            let record = IterationRecord {
                k,
                outer,
                inner,
                gamma,
                energies: record_energies,
                seconds: t.elapsed().as_secs_f64(),
            };
            progress.iteration(&record);
            iterations.push(record);
            if progress.cancelled() {
                return Err(MatchError::Cancelled);
            }
        }
    }

    let (precise_12, precise_21) = match &last_blocks {
        Some((blocks_12, blocks_21)) => {
            let (p12, p21) = both(
                parallel,
                || precise_from_blocks(config, shape_2.mesh().faces(), blocks_12, &p2p_12),
                || precise_from_blocks(config, shape_1.mesh().faces(), blocks_21, &p2p_21),
            );
            (Some(p12?), Some(p21?))
        }
        None => (None, None),
    };

    Ok(MatchResult {
        p2p_12,
        p2p_21,
        c_12,
        c_21,
        y_12,
        y_21,
        precise_21,
        precise_12,
        iterations,
        seconds: start.elapsed().as_secs_f64(),
    })
}
