//! The large-mesh path of the pipeline (`MatchOptions::large`): a
//! self-match on it gives the identity, a subdivided FAUST_r pair on it
//! scores within 10% of the full match of the originals, the stages
//! include the lift, below the threshold nothing changes, and the oriented
//! presets' guidance (geodesic start, pinned landmarks, orientation
//! penalty, the wrong-handed check) works on it.

mod common;

use common::{outcome_error, read, read_landmarks, read_map, repo, shared};
use fm_match::{
    InitMethod, IterationRecord, LargeMeshOptions, MatchOptions, MatchOutcome, MatchRequest,
    Matcher, MeshSource, NoProgress, Progress, ReducedMode, SolverConfig, Stage,
};
use fm_mesh::io::{ids, IdBase};
use fm_mesh::subdivide::midpoint_subdivide;
use fm_mesh::TriMesh;

const N: usize = 2636;

fn landmarks() -> Vec<(usize, usize)> {
    ids::read_pairs(
        std::path::Path::new(&repo("fixtures/pair/landmarks.txt")),
        IdBase::Zero,
        N,
        N,
    )
    .unwrap()
}

/// The dirichlet preset with K = 60 (k 10 -> 60), on the large-mesh path
/// (`mode`) with 800 samples.
fn options(mode: ReducedMode) -> MatchOptions {
    let mut large = LargeMeshOptions {
        mode,
        ..LargeMeshOptions::default()
    };
    large.reduced.n_samples = 800;
    MatchOptions {
        n_eigen: 60,
        large,
        ..MatchOptions::with_config(SolverConfig::preset("dirichlet").unwrap())
    }
}

fn run(source: &str, target: &str, init: InitMethod, options: MatchOptions) -> MatchOutcome {
    let mesh = |name: &str| MeshSource::Mesh {
        mesh: read(&repo(&format!("fixtures/pair/{name}"))),
        name: name.into(),
    };
    let request = MatchRequest {
        source: mesh(source),
        target: mesh(target),
        init,
        options,
    };
    Matcher::run(&request, &mut NoProgress).unwrap()
}

/// Mean Euclidean error on the target (processed, unit-area coordinates)
/// of `outcome.src_to_tgt` over the ground-truth pairs `(source, target)`
/// (original ids).
fn error(outcome: &MatchOutcome, gt: &[(usize, usize)]) -> f64 {
    outcome_error(outcome, gt.iter().copied())
}

#[test]
fn a_self_match_on_the_reduced_problem_is_the_identity() {
    let pairs: Vec<(usize, usize)> = landmarks().iter().map(|&(a, _)| (a, a)).collect();
    let outcome = run(
        "creature_a.off",
        "creature_a.off",
        InitMethod::landmarks(pairs),
        options(ReducedMode::Always),
    );
    for map in [&outcome.src_to_tgt, &outcome.tgt_to_src] {
        assert_eq!((map.n_from(), map.n_to()), (N, N));
        let fixed = map.as_slice().iter().enumerate().filter(|&(i, &j)| i == j);
        assert!(fixed.count() as f64 >= 0.99 * N as f64);
    }
    assert!(outcome
        .warnings
        .iter()
        .any(|w| w.contains("reduced problems")));
}

/// The goal of the large-mesh path at a size a test can afford: the
/// FAUST_r pair 041 -> 051 subdivided once (20K vertices, original ids
/// first, so the ground truth carries over) matched on the reduced path
/// scores within 10% of the same match of the 5K originals.
#[test]
fn the_subdivided_pair_on_the_reduced_path_scores_within_ten_percent_of_the_originals() {
    let data = |name: &str| read(&shared(&format!("data/faust_r/{name}.off")));
    let vts = |name: &str| read_map(&shared(&format!("data/faust_r/corres/{name}.vts")));
    let gt: Vec<(usize, usize)> = vts("tr_reg_041")
        .into_iter()
        .zip(vts("tr_reg_051"))
        .map(|(a, b)| (a - 1, b - 1))
        .collect();
    let landmarks = read_landmarks(&shared(
        "reference/maps/faust_r_tr_reg_041_tr_reg_051_landmarks.txt",
    ));
    let run_on = |source: TriMesh, target: TriMesh, mode| {
        let mut options = MatchOptions::default();
        options.large.mode = mode;
        let request = MatchRequest {
            source: MeshSource::Mesh {
                mesh: source,
                name: "source".into(),
            },
            target: MeshSource::Mesh {
                mesh: target,
                name: "target".into(),
            },
            init: InitMethod::landmarks(landmarks.clone()),
            options,
        };
        Matcher::run(&request, &mut NoProgress).unwrap()
    };
    let (m1, m2) = (data("tr_reg_041"), data("tr_reg_051"));
    let fine = |m: &TriMesh| midpoint_subdivide(m, 1).unwrap();
    let reduced = run_on(fine(&m1), fine(&m2), ReducedMode::Always);
    let original = run_on(m1, m2, ReducedMode::Never);
    let (e_reduced, e_original) = (error(&reduced, &gt), error(&original, &gt));
    assert!(
        e_reduced <= 1.1 * e_original,
        "reduced at 20K: {e_reduced}, full at 5K: {e_original}"
    );
    // Dense maps, and the reduced problem's functional maps (k = 60).
    let n = reduced.source.n_vertices();
    assert_eq!(reduced.result.p2p_12.len(), n);
    assert_eq!(reduced.result.c_12.dim(), (60, 60));
    assert_eq!(reduced.result.y_12.as_ref().map(|y| y.dim()), Some((n, 3)));
}

#[derive(Default)]
struct Stages(Vec<&'static str>);

impl Progress for Stages {
    fn stage_started(&mut self, stage: Stage, _steps: Option<usize>) {
        self.0.push(stage.name());
    }
    fn iteration(&mut self, _record: &IterationRecord) {}
}

#[test]
fn below_the_threshold_nothing_changes_and_the_lift_is_a_stage() {
    let mut short = SolverConfig::preset("dirichlet").unwrap();
    short.nit = 2;
    short.n_inner = 2;
    let with = |mode| MatchOptions {
        config: short.clone(),
        n_eigen: 30,
        ..options(mode)
    };
    let request = |mode| MatchRequest {
        source: MeshSource::Path(repo("fixtures/pair/creature_a.off").into()),
        target: MeshSource::Path(repo("fixtures/pair/creature_b.off").into()),
        init: InitMethod::landmarks(landmarks()),
        options: with(mode),
    };
    let (mut auto_stages, mut never_stages, mut always_stages) =
        (Stages::default(), Stages::default(), Stages::default());
    let auto = Matcher::run(&request(ReducedMode::Auto), &mut auto_stages).unwrap();
    let never = Matcher::run(&request(ReducedMode::Never), &mut never_stages).unwrap();
    Matcher::run(&request(ReducedMode::Always), &mut always_stages).unwrap();
    assert_eq!(auto.src_to_tgt, never.src_to_tgt);
    assert_eq!(auto.tgt_to_src, never.tgt_to_src);
    assert_eq!(auto_stages.0, ["read", "shapes", "init", "solve"]);
    assert_eq!(auto_stages.0, never_stages.0);
    assert_eq!(always_stages.0, ["read", "shapes", "init", "solve", "lift"]);
}

/// The default preset's guidance on the reduced path: the geodesic start
/// and the orientation operators are built on the samples, and the dense
/// maps send every landmark exactly to its partner.
#[test]
fn the_oriented_preset_is_guided_and_pinned_on_the_reduced_path() {
    let oriented = |mode| MatchOptions {
        config: SolverConfig::preset("rhm_oriented").unwrap(),
        ..options(mode)
    };
    let pairs = landmarks();
    let outcome = run(
        "creature_a.off",
        "creature_b.off",
        InitMethod::landmarks(pairs.clone()),
        oriented(ReducedMode::Always),
    );
    for &(a, b) in &pairs {
        assert_eq!(outcome.src_to_tgt.as_slice()[a], b, "landmark {a} -> {b}");
        assert_eq!(outcome.tgt_to_src.as_slice()[b], a, "landmark {b} -> {a}");
    }
    assert_eq!(outcome.guidance["landmarks"], pairs.len());
    assert!(outcome.guidance["orientation_operators"].as_u64().unwrap() > 0);
    assert!(outcome.guidance["on"].is_string());
    assert!(outcome.warnings.iter().all(|w| !w.contains("wrong-handed")));
    // The guided reduced map is as good as the guided full one (the
    // landmark pairs themselves are ground truth only at the landmarks, so
    // compare the orientation scores of the dense maps).
    let full = run(
        "creature_a.off",
        "creature_b.off",
        InitMethod::landmarks(pairs),
        oriented(ReducedMode::Never),
    );
    assert!(
        outcome.confidence.orientation_score > 0.8 * full.confidence.orientation_score,
        "reduced {} full {}",
        outcome.confidence.orientation_score,
        full.confidence.orientation_score
    );
}

/// Without landmarks on the reduced path, the landmarks the landmark-free
/// start finds on the samples guide the refinement as given ones do: the
/// summary names them in the user's ids, and the dense maps send each one
/// exactly to its partner (with the old hand-over they were sample indices
/// and nothing was guided).
#[test]
fn the_landmark_free_start_guides_the_reduced_path() {
    let oriented = MatchOptions {
        config: SolverConfig::preset("rhm_oriented").unwrap(),
        ..options(ReducedMode::Always)
    };
    let outcome = run(
        "creature_a.off",
        "creature_b.off",
        InitMethod::landmark_free(),
        oriented,
    );
    let chosen: Vec<(usize, usize)> =
        serde_json::from_value(outcome.init_info["chosen_landmarks"].clone()).unwrap();
    assert!(chosen.len() >= 3, "{chosen:?}");
    assert_eq!(outcome.guidance["landmarks"], chosen.len());
    for &(a, b) in &chosen {
        assert_eq!(outcome.src_to_tgt.as_slice()[a], b, "landmark {a} -> {b}");
        assert_eq!(outcome.tgt_to_src.as_slice()[b], a, "landmark {b} -> {a}");
    }
    assert!(outcome.warnings.iter().all(|w| !w.contains("wrong-handed")));
    assert!(
        outcome.confidence.orientation_score > 0.0,
        "{}",
        outcome.confidence.orientation_score
    );
}

/// A shape matched to its mirror image with the identity's landmarks: the
/// landmarks are wrong-handed, and the reduced path says so as the full
/// path does (the distances to them are computed on the full meshes).
#[test]
fn wrong_handed_landmarks_are_flagged_on_the_reduced_path() {
    let mesh = read(&repo("fixtures/pair/creature_a.off"));
    let mirrored: Vec<[f64; 3]> = mesh
        .vertices()
        .iter()
        .map(|p| [-p[0], p[1], p[2]])
        .collect();
    let mirror = TriMesh::new(mirrored, mesh.faces().to_vec()).unwrap();
    let pairs: Vec<(usize, usize)> = landmarks().iter().map(|&(a, _)| (a, a)).collect();
    let request = MatchRequest {
        source: MeshSource::Mesh {
            mesh,
            name: "creature_a".into(),
        },
        target: MeshSource::Mesh {
            mesh: mirror,
            name: "mirror".into(),
        },
        init: InitMethod::landmarks(pairs),
        options: MatchOptions {
            config: SolverConfig::preset("rhm_oriented").unwrap(),
            ..options(ReducedMode::Always)
        },
    };
    let outcome = Matcher::run(&request, &mut NoProgress).unwrap();
    assert!(
        outcome.guidance["landmark_handedness"].as_f64().unwrap() < 0.0,
        "{}",
        outcome.guidance
    );
    assert!(outcome.warnings.iter().any(|w| w.contains("wrong-handed")));
}
