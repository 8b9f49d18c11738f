//! Every preset on the large-mesh path (`ReducedMode::Always`, 800
//! samples, short schedules) on the fixture pair with ground truth: the
//! maps are full length in both directions, score within a bound of the
//! same preset on the full problem, and the landmark-bound presets send
//! every landmark to its partner.

mod common;

use common::{read_landmarks, read_map, repo, short};
use fm_match::{
    preset_names, InitMethod, LargeMeshOptions, MatchOptions, MatchOutcome, MatchRequest, Matcher,
    MeshSource, NoProgress, ReducedMode,
};

const N: usize = 2636;

fn run(preset: &str, mode: ReducedMode) -> MatchOutcome {
    let mut large = LargeMeshOptions {
        mode,
        ..LargeMeshOptions::default()
    };
    large.reduced.n_samples = 800;
    let request = MatchRequest {
        source: MeshSource::Path(repo("fixtures/pair/creature_a.off").into()),
        target: MeshSource::Path(repo("fixtures/pair/creature_b.off").into()),
        init: InitMethod::landmarks(read_landmarks(&repo("fixtures/pair/landmarks.txt"))),
        options: MatchOptions {
            n_eigen: 30,
            large,
            ..MatchOptions::with_config(short(preset))
        },
    };
    Matcher::run(&request, &mut NoProgress).unwrap_or_else(|e| panic!("{preset}: {e}"))
}

/// Mean Euclidean error of `src_to_tgt` against the fixture's ground
/// truth, on the processed (unit-area) target.
fn error(outcome: &MatchOutcome, gt: &[usize]) -> f64 {
    let (x, t) = (outcome.target.points(), &outcome.target);
    let sum: f64 = gt
        .iter()
        .enumerate()
        .map(|(i, &g)| {
            let a = t
                .processed_vertex(outcome.src_to_tgt.as_slice()[i])
                .unwrap();
            let b = t.processed_vertex(g).unwrap();
            (0..3)
                .map(|d| (x[[a, d]] - x[[b, d]]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .sum();
    sum / gt.len() as f64
}

#[test]
fn every_preset_runs_on_the_reduced_path_and_scores_near_the_full_one() {
    let gt = read_map(&repo("fixtures/pair/gt_a_to_b.txt"));
    assert_eq!(gt.len(), N);
    let landmarks = read_landmarks(&repo("fixtures/pair/landmarks.txt"));
    let mut report = Vec::new();
    for preset in preset_names() {
        let reduced = run(preset, ReducedMode::Always);
        let full = run(preset, ReducedMode::Never);
        assert!(
            reduced.reduced.is_some() && full.reduced.is_none(),
            "{preset}"
        );
        for map in [&reduced.src_to_tgt, &reduced.tgt_to_src] {
            assert_eq!((map.n_from(), map.n_to()), (N, N), "{preset}");
        }
        assert_eq!(reduced.result.p2p_12.len(), reduced.source.n_vertices());
        if reduced.config.landmarks.pin {
            for &(a, b) in &landmarks {
                assert_eq!(reduced.src_to_tgt.as_slice()[a], b, "{preset}: {a} -> {b}");
                assert_eq!(reduced.tgt_to_src.as_slice()[b], a, "{preset}: {b} -> {a}");
            }
        }
        let (e_reduced, e_full) = (error(&reduced, &gt), error(&full, &gt));
        report.push(format!(
            "{preset}: reduced {e_reduced:.4}, full {e_full:.4}"
        ));
        // The reduced problem of 800 samples is a coarser problem than the
        // 2636-vertex mesh: it may lose a little (measured: at most 1.6x,
        // about one edge length), never the map (a mirror or a random map
        // is 20 to 40 times worse).
        assert!(
            e_reduced <= 2.0 * e_full,
            "{preset}: reduced {e_reduced} against full {e_full}"
        );
    }
    eprintln!("{}", report.join("\n"));
}
