//! The pipeline entry (`Matcher`): stages and cancellation, the basis size
//! lowered for small meshes, the same maps whichever entry runs them, the
//! initialization checked before anything is computed, and the output
//! folder read back.

mod common;

use common::{permutation, permuted, read, repo};
use fm_match::init::DeriveMissing;
use fm_match::pipeline::Start;
use fm_match::{
    InitMethod, IterationRecord, MatchError, MatchOptions, MatchOutcome, MatchRequest, Matcher,
    MeshSource, NoProgress, Progress, Shape, SolverConfig, Stage,
};
use fm_mesh::io::{ids, IdBase};
use fm_mesh::{TriMesh, VertexMap};
use std::sync::Arc;

/// A short dirichlet run (k = 10, 15, 20; two inner iterations) with K = 30.
fn short_options() -> MatchOptions {
    let mut config = SolverConfig::preset("dirichlet").unwrap();
    config.nit = 2;
    config.n_inner = 2;
    MatchOptions {
        n_eigen: 30,
        ..MatchOptions::with_config(config)
    }
}

fn landmarks() -> Vec<(usize, usize)> {
    ids::read_pairs(
        std::path::Path::new(&repo("fixtures/pair/landmarks.txt")),
        IdBase::Zero,
        2636,
        2636,
    )
    .unwrap()
}

fn request(init: InitMethod, options: MatchOptions) -> MatchRequest {
    MatchRequest {
        source: MeshSource::Path(repo("fixtures/pair/creature_a.off").into()),
        target: MeshSource::Mesh {
            mesh: read(&repo("fixtures/pair/creature_b.off")),
            name: "creature_b".into(),
        },
        init,
        options,
    }
}

/// Records every call, and cancels once it has seen `cancel_after`
/// iterations (or when `cancel_at` starts).
#[derive(Default)]
struct Recorder {
    calls: Vec<String>,
    iterations: usize,
    cancel_after: Option<usize>,
    cancel_at: Option<Stage>,
    cancel: bool,
}

impl Progress for Recorder {
    fn stage_started(&mut self, stage: Stage, steps: Option<usize>) {
        self.calls.push(format!("start {} {steps:?}", stage.name()));
        self.cancel |= self.cancel_at == Some(stage);
    }
    fn stage_finished(&mut self, stage: Stage, seconds: f64) {
        assert!(seconds >= 0.0);
        self.calls.push(format!("end {}", stage.name()));
    }
    fn iteration(&mut self, _record: &IterationRecord) {
        self.iterations += 1;
        self.cancel |= self.cancel_after == Some(self.iterations);
    }
    fn cancelled(&self) -> bool {
        self.cancel
    }
}

#[test]
fn stages_come_in_order_and_cancellation_stops_the_match() {
    let mut seen = Recorder::default();
    let outcome = Matcher::run(
        &request(InitMethod::landmarks(landmarks()), short_options()),
        &mut seen,
    )
    .unwrap();
    assert_eq!(
        seen.calls,
        [
            "start read None",
            "end read",
            "start shapes None",
            "end shapes",
            "start init None",
            "end init",
            "start solve Some(6)",
            "end solve"
        ]
    );
    assert_eq!(seen.iterations, 6);
    assert_eq!(outcome.result.iterations.len(), 6);
    assert!(outcome.warnings.is_empty());
    assert_eq!(outcome.source_name, repo("fixtures/pair/creature_a.off"));
    assert_eq!(outcome.target_name, "creature_b");

    for mut cancelling in [
        Recorder {
            cancel_after: Some(2),
            ..Recorder::default()
        },
        Recorder {
            cancel_at: Some(Stage::Init),
            ..Recorder::default()
        },
    ] {
        let e = Matcher::run(
            &request(InitMethod::landmarks(landmarks()), short_options()),
            &mut cancelling,
        )
        .unwrap_err();
        assert!(matches!(e, MatchError::Cancelled), "{e}");
        assert!(cancelling.iterations <= 2);
    }
}

#[test]
fn every_entry_gives_the_same_maps() {
    let options = short_options();
    let from_run = Matcher::run(
        &request(InitMethod::landmarks(landmarks()), options.clone()),
        &mut NoProgress,
    )
    .unwrap();
    let shape = |name: &str| {
        let mesh = read(&repo(&format!("fixtures/pair/{name}")));
        Arc::new(Shape::new(mesh, &options.shape_options()).unwrap())
    };
    let (s1, s2) = (shape("creature_a.off"), shape("creature_b.off"));
    let init = InitMethod::landmarks(landmarks());
    let from_shapes = Matcher::match_shapes(&s1, &s2, &init, &options, &mut NoProgress).unwrap();
    let start: Start = Matcher::start(&s1, &s2, &init, &options, &mut NoProgress).unwrap();
    let refined = Matcher::refine(&start, &options.config, &mut NoProgress).unwrap();
    // A schedule beyond the K the caller asked for is an error, not lowered
    // (lowering is for a K lowered to fit a small mesh).
    let beyond = SolverConfig::preset("dirichlet").unwrap();
    let e = Matcher::refine(&start, &beyond, &mut NoProgress).unwrap_err();
    assert!(
        e.to_string().contains("k=60 exceeds the basis size K=30"),
        "{e}"
    );
    let one_thread = Matcher::run(
        &request(
            InitMethod::landmarks(landmarks()),
            MatchOptions {
                threads: Some(1),
                ..options.clone()
            },
        ),
        &mut NoProgress,
    )
    .unwrap();
    for other in [&from_shapes, &refined, &one_thread] {
        assert_eq!(other.src_to_tgt, from_run.src_to_tgt);
        assert_eq!(other.tgt_to_src, from_run.tgt_to_src);
        assert_eq!(other.initial, from_run.initial);
        // The functional maps agree to rounding: faer's parallel products
        // sum in an order that depends on the thread count.
        let gap = (&other.result.c_12 - &from_run.result.c_12)
            .iter()
            .fold(0.0f64, |m, d| m.max(d.abs()));
        assert!(gap < 1e-9, "C_12 differs by {gap:e}");
    }
    for other in [&from_shapes, &refined] {
        assert_eq!(other.result.c_12, from_run.result.c_12);
    }
    // faer splits its factorizations by the pool's thread count, so with
    // one thread the functional maps agree to rounding (the maps exactly).
    let c_gap = (&one_thread.result.c_12 - &from_run.result.c_12)
        .iter()
        .fold(0.0f64, |m, d| m.max(d.abs()));
    assert!(c_gap < 1e-10, "{c_gap}");
    // The maps in original ids are the processed maps expressed back.
    let back = from_run
        .source
        .map_to_original(&from_run.result.p2p_12, &from_run.target)
        .unwrap();
    assert_eq!(back, from_run.src_to_tgt);
    assert_eq!(
        (from_run.src_to_tgt.n_from(), from_run.src_to_tgt.n_to()),
        (2636, 2636)
    );
}

/// A small mesh without symmetries: an octahedron refined once (18
/// vertices, below the default preset's top k = 60), squashed.
fn blob() -> TriMesh {
    let (vertices, faces) = fm_mesh::primitives::octasphere(1).unwrap().into_parts();
    let squashed = vertices
        .iter()
        .map(|p| [1.3 * p[0] + 0.2 * p[1] * p[1], 0.9 * p[1], 0.7 * p[2]])
        .collect();
    TriMesh::new(squashed, faces).unwrap()
}

/// The dirichlet preset with 20 steps of k (10 to 110), two inner
/// iterations each.
fn long_dirichlet() -> SolverConfig {
    let mut config = SolverConfig::preset("dirichlet").unwrap();
    config.nit = 20;
    config.n_inner = 2;
    config
}

#[test]
fn a_small_mesh_lowers_the_basis_and_the_schedule_and_says_so() {
    let mesh = blob();
    let n = mesh.n_vertices();
    let perm = permutation(n, 3);
    let target = permuted(&mesh, &perm);
    // Vertex q of the target is vertex perm[q] of the source.
    let mut truth_12 = vec![0; n];
    for (q, &old) in perm.iter().enumerate() {
        truth_12[old] = q;
    }
    let request = MatchRequest {
        source: MeshSource::Mesh {
            mesh,
            name: "blob".into(),
        },
        target: MeshSource::Mesh {
            mesh: target,
            name: "blob permuted".into(),
        },
        init: InitMethod::Maps {
            src_to_tgt: Some(VertexMap::new(truth_12.clone(), n).unwrap()),
            tgt_to_src: None,
            derive: DeriveMissing::Spectral { k: 100 },
        },
        // The default K = 200 and dirichlet with twice its steps, up to
        // k = 110: both above the 66 vertices.
        options: MatchOptions::with_config(long_dirichlet()),
    };
    let outcome = Matcher::run(&request, &mut NoProgress).unwrap();
    assert_eq!(outcome.n_eigen, n);
    assert_eq!(outcome.source.computed_basis().unwrap().k(), n);
    let schedule = outcome.config.k_schedule();
    assert_eq!(schedule.len(), 21, "the same number of steps");
    assert_eq!((schedule[0], *schedule.last().unwrap()), (10, n));
    assert!(schedule.windows(2).all(|w| w[0] <= w[1]), "{schedule:?}");
    let warnings = outcome.warnings.join("\n");
    for needle in [
        format!("lowered from 200 to {n}"),
        "schedule of preset dirichlet".to_string(),
        "spectral derivation's k is lowered from 100".to_string(),
    ] {
        assert!(warnings.contains(&needle), "{needle} in {warnings}");
    }
    let summary = outcome.summary();
    assert_eq!(summary["n_eigen"], n);
    assert_eq!(summary["warnings"].as_array().unwrap().len(), 3);
    // Started from the truth on a permuted copy, the match keeps it.
    let kept = truth_12
        .iter()
        .zip(outcome.src_to_tgt.iter())
        .filter(|(a, b)| **a == *b)
        .count();
    assert!(kept as f64 >= 0.95 * n as f64, "{kept} of {n}");
    // Explicitly asking for more k than K is still an error.
    let too_small = MatchOptions {
        n_eigen: 30,
        ..MatchOptions::with_config(long_dirichlet())
    };
    let e = Matcher::run(
        &MatchRequest {
            options: too_small,
            ..request
        },
        &mut NoProgress,
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("k=110 exceeds the basis size K=30"),
        "{e}"
    );
}

#[test]
fn bad_initializations_fail_before_anything_is_computed() {
    let mut seen = Recorder::default();
    let out_of_range = InitMethod::landmarks(vec![(0, 0), (1, 1), (2, 9999)]);
    let e = Matcher::run(&request(out_of_range, short_options()), &mut seen).unwrap_err();
    assert!(
        matches!(
            e,
            MatchError::LandmarkOutOfRange {
                pair: 2,
                shape: "target",
                vertex: 9999,
                ..
            }
        ),
        "{e}"
    );
    let few = InitMethod::landmarks(vec![(0, 0), (1, 1), (0, 0)]);
    let e = Matcher::run(&request(few, short_options()), &mut seen).unwrap_err();
    assert!(
        matches!(e, MatchError::TooFewLandmarks { given: 2, .. }),
        "{e}"
    );
    let short_map = InitMethod::Maps {
        src_to_tgt: Some(VertexMap::new(vec![0; 10], 2636).unwrap()),
        tgt_to_src: None,
        derive: DeriveMissing::NearestImage,
    };
    let e = Matcher::run(&request(short_map, short_options()), &mut seen).unwrap_err();
    assert!(e.to_string().contains("src_to_tgt has 10 entries"), "{e}");
    let none = InitMethod::Maps {
        src_to_tgt: None,
        tgt_to_src: None,
        derive: DeriveMissing::NearestImage,
    };
    assert!(Matcher::run(&request(none, short_options()), &mut seen).is_err());
    // No shape was ever built.
    assert!(
        seen.calls.iter().all(|c| !c.starts_with("start shapes")),
        "{:?}",
        seen.calls
    );
}

#[test]
fn the_output_folder_reads_back_as_the_outcome() {
    let outcome: MatchOutcome = Matcher::run(
        &request(InitMethod::landmarks(landmarks()), short_options()),
        &mut NoProgress,
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let written = outcome.write_to(dir.path()).unwrap();
    let names: Vec<String> = written
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "src_to_tgt.txt",
            "tgt_to_src.txt",
            "fmap_12.txt",
            "fmap_21.txt",
            "summary.json"
        ]
    );
    let roles = ("source", "target");
    let back = ids::read_map(&written[0], IdBase::Zero, 2636, 2636, roles).unwrap();
    assert_eq!(back, outcome.src_to_tgt);
    let back = ids::read_map(&written[1], IdBase::Zero, 2636, 2636, roles).unwrap();
    assert_eq!(back, outcome.tgt_to_src);
    let fmap: Vec<Vec<f64>> = std::fs::read_to_string(&written[2])
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split(' ').map(|v| v.parse().unwrap()).collect())
        .collect();
    let c_12 = &outcome.result.c_12;
    assert_eq!((fmap.len(), fmap[0].len()), c_12.dim());
    assert!(fmap
        .iter()
        .enumerate()
        .all(|(i, row)| row.iter().enumerate().all(|(j, &v)| v == c_12[[i, j]])));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&written[4]).unwrap()).unwrap();
    let mut expected = outcome.summary();
    expected["outputs"] = serde_json::json!(written[..4]
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>());
    assert_eq!(summary, expected);
    assert_eq!(summary["init_kind"], "landmarks");
    assert_eq!(summary["vertices"]["source"], 2636);
    assert_eq!(summary["k_schedule"], serde_json::json!([10, 15, 20]));
    assert_eq!(summary["warnings"], serde_json::json!([]));
}
