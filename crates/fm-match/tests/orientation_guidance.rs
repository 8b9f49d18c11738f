//! Orientation-aware, landmark-bound refinement (issue 10) on a shape with
//! exactly one symmetry, a mirror: a bent, lopsided icosphere that is
//! symmetric under x -> -x and under nothing else. Its mirror self-map is
//! an exact isometry, so the paper's methods keep a mirrored start as it
//! is; the orientation penalty must not. Landmarks on the symmetry plane
//! cannot tell the map from its mirror image (as a body's extremity
//! landmarks cannot tell front from back), landmarks off the plane can,
//! and a left/right swap of those is reported.
//!
//! The target is the same surface with its vertices permuted, so the
//! ground truth is known exactly and no map is the identity by accident.

mod common;

use common::{permutation, permuted, shape};
use fm_match::guidance::Guidance;
use fm_match::hypotheses::{self, LandmarkFreeOptions};
use fm_match::init::DeriveMissing;
use fm_match::{
    confidence, solve_guided, InitMethod, InitialMaps, MatchOptions, Matcher, NoProgress,
    SolverConfig,
};
use fm_mesh::{TriMesh, VertexMap};
use std::sync::Arc;

/// The test surface: the unit icosphere (642 vertices), stretched to
/// axes (1, 0.7, 0.5), bent along z by x^2 (kills z -> -z) and widened in
/// y with z (kills y -> -y); every deformation is even in x, so x -> -x
/// stays an exact symmetry of the vertex set.
fn lopsided() -> TriMesh {
    let sphere = fm_mesh::primitives::icosphere(3).unwrap();
    let (vertices, faces) = sphere.into_parts();
    let vertices = vertices
        .into_iter()
        .map(|[x, y, z]| {
            let (x, y, z) = (x, 0.7 * y, 0.5 * z);
            [x, y * (1.0 + 0.4 * z) + 0.15 * y * y, z + 0.4 * x * x]
        })
        .collect();
    TriMesh::new(vertices, faces).unwrap()
}

/// For each vertex of `mesh`, the vertex at its mirror image (x -> -x).
fn mirror_map(mesh: &TriMesh) -> Vec<usize> {
    let x = mesh.vertices();
    (0..x.len())
        .map(|v| {
            let m = [-x[v][0], x[v][1], x[v][2]];
            let d = |w: usize| (0..3).map(|k| (x[w][k] - m[k]).powi(2)).sum::<f64>();
            let best = (0..x.len()).min_by(|&a, &b| d(a).total_cmp(&d(b))).unwrap();
            assert!(d(best) < 1e-20, "the mesh is mirror-symmetric");
            best
        })
        .collect()
}

/// The pair: S1 the surface, S2 the surface with vertex q being vertex
/// `perm[q]` of S1. Returns the meshes, the ground truth `gt_12` (S1 vertex
/// v is S2 vertex `gt_12[v]`), and S1's mirror map.
fn pair() -> (TriMesh, TriMesh, Vec<usize>, Vec<usize>) {
    let mesh_1 = lopsided();
    let perm = permutation(mesh_1.n_vertices(), 7);
    let mesh_2 = permuted(&mesh_1, &perm);
    let mut gt_12 = vec![0; perm.len()];
    for (q, &v) in perm.iter().enumerate() {
        gt_12[v] = q;
    }
    let mirror = mirror_map(&mesh_1);
    (mesh_1, mesh_2, gt_12, mirror)
}

/// Vertices of S1 (as given) nearest to the points, in order.
fn nearest(mesh: &TriMesh, points: &[[f64; 3]]) -> Vec<usize> {
    let x = mesh.vertices();
    points
        .iter()
        .map(|p| {
            let d = |w: usize| (0..3).map(|k| (x[w][k] - p[k]).powi(2)).sum::<f64>();
            (0..x.len()).min_by(|&a, &b| d(a).total_cmp(&d(b))).unwrap()
        })
        .collect()
}

/// Mean Euclidean distance between the image of each S1 vertex and its
/// true image, on S2.
fn error(mesh_2: &TriMesh, p2p_12: &[usize], gt_12: &[usize]) -> f64 {
    let x = mesh_2.vertices();
    let d = |a: usize, b: usize| {
        (0..3)
            .map(|k| (x[a][k] - x[b][k]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    p2p_12
        .iter()
        .zip(gt_12)
        .map(|(&a, &b)| d(a, b))
        .sum::<f64>()
        / p2p_12.len() as f64
}

/// A schedule for a basis of 40 functions: k = 10..40 geometrically, two
/// inner iterations each.
fn short(preset: &str) -> SolverConfig {
    let mut c = SolverConfig::preset(preset).unwrap();
    c.k_init = 10;
    c.k_max = Some(40);
    c.nit = 4;
    c.n_inner = 2;
    c
}

/// The mirror self-map is a perfect fixed point of the paper's `rhm`: from
/// it, the map stays mirrored. The confidence signals see it without ground
/// truth: the refined map scores below 0 and is reported as mirrored; the
/// ground truth scores +1, covers everything, comes back exactly and raises
/// no warning. (The orientation penalty at the `*_oriented` presets'
/// weights does not break this exact fixed point either, which is why those
/// presets start from the geodesic-distance map: docs/algorithm.md.)
#[test]
fn a_mirrored_map_is_detected_without_ground_truth() {
    let (mesh_1, mesh_2, gt_12, mirror) = pair();
    let (s1, s2) = (shape(mesh_1.clone(), 40), shape(mesh_2.clone(), 40));
    let inverse = |p2p_12: &[usize]| {
        let mut p2p_21 = vec![0; p2p_12.len()];
        for (v, &w) in p2p_12.iter().enumerate() {
            p2p_21[w] = v;
        }
        p2p_21
    };
    let truth = confidence::assess(&s1, &s2, &gt_12, &inverse(&gt_12)).unwrap();
    assert!((truth.orientation_score - 1.0).abs() < 1e-12, "{truth:?}");
    assert!((truth.orientation_score_21 - 1.0).abs() < 1e-12);
    assert!(truth.collapsed_fraction == 0.0 && truth.round_trip == 0.0);
    assert!((truth.coverage_12 - 1.0).abs() < 1e-12);
    assert!(truth.warnings.is_empty(), "{:?}", truth.warnings);

    // Mirrored start: v -> gt(mirror(v)), and back.
    let p2p_12: Vec<usize> = (0..gt_12.len()).map(|v| gt_12[mirror[v]]).collect();
    let start = InitialMaps {
        p2p_21: inverse(&p2p_12),
        p2p_12,
    };
    let mirrored_error = error(&mesh_2, &start.p2p_12, &gt_12);
    assert!(mirrored_error > 0.3, "the mirror is far from the truth");
    let refined = solve_guided(
        &s1,
        &s2,
        &start,
        &short("rhm"),
        &Guidance::default(),
        &mut NoProgress,
    )
    .unwrap();
    assert!(error(&mesh_2, &refined.p2p_12, &gt_12) > 0.5 * mirrored_error);
    let signals = confidence::assess(&s1, &s2, &refined.p2p_12, &refined.p2p_21).unwrap();
    assert!(
        signals.orientation_score < -0.5 && signals.orientation_score_21 < -0.5,
        "{signals:?}"
    );
    assert!(
        signals.warnings.iter().any(|w| w.contains("mirrored")),
        "{:?}",
        signals.warnings
    );
}

/// Through the pipeline: with the default-style preset the output maps send
/// every landmark exactly to its partner in both directions; landmarks
/// whose off-plane pairs are left/right swapped are reported (a warning in
/// the outcome and in `summary.json`), correct ones are not.
#[test]
fn landmarks_hold_exactly_and_a_wrong_handed_set_is_reported() {
    let (mesh_1, mesh_2, gt_12, mirror) = pair();
    let (s1, s2) = (
        Arc::new(shape(mesh_1.clone(), 40)),
        Arc::new(shape(mesh_2, 40)),
    );
    // Two on the plane, three off it (left side).
    let marks = nearest(
        &mesh_1,
        &[
            [0.0, 0.0, 0.6],
            [0.0, 0.8, 0.0],
            [0.9, 0.1, 0.3],
            [0.5, -0.5, 0.2],
            [0.6, 0.4, -0.2],
        ],
    );
    let options = MatchOptions {
        n_eigen: 40,
        ..MatchOptions::with_config(short("rhm_oriented"))
    };
    let run = |pairs: Vec<(usize, usize)>| {
        Matcher::match_shapes(
            &s1,
            &s2,
            &InitMethod::landmarks(pairs),
            &options,
            &mut NoProgress,
        )
        .unwrap()
    };
    let handed = |o: &fm_match::MatchOutcome| {
        o.warnings
            .iter()
            .any(|w| w.contains("wrong-handed") && w.contains("landmarks"))
    };

    let right: Vec<(usize, usize)> = marks.iter().map(|&v| (v, gt_12[v])).collect();
    let outcome = run(right.clone());
    for &(a, b) in &right {
        assert_eq!(outcome.src_to_tgt.as_slice()[a], b, "landmark {a} -> {b}");
        assert_eq!(outcome.tgt_to_src.as_slice()[b], a, "landmark {b} -> {a}");
    }
    assert!(!handed(&outcome), "{:?}", outcome.warnings);
    assert!(outcome.confidence.orientation_score > 0.5);
    let summary = outcome.summary();
    assert!(summary["confidence"]["orientation_score"].as_f64().unwrap() > 0.5);
    assert!(summary["guidance"]["landmark_handedness"].as_f64().unwrap() > 0.0);

    // The same landmarks with left and right swapped: v -> gt(mirror(v)).
    let swapped: Vec<(usize, usize)> = marks.iter().map(|&v| (v, gt_12[mirror[v]])).collect();
    let outcome = run(swapped.clone());
    assert!(handed(&outcome), "{:?}", outcome.warnings);
    let summary = outcome.summary();
    assert!(summary["guidance"]["landmark_handedness"].as_f64().unwrap() < 0.0);
    assert!(summary["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains("wrong-handed")));
    // Still honoured exactly: the user's pairs are never silently changed.
    for &(a, b) in &swapped {
        assert_eq!(outcome.src_to_tgt.as_slice()[a], b);
        assert_eq!(outcome.tgt_to_src.as_slice()[b], a);
    }
}

/// Both meshes as shapes with bases of 40 functions, for the pipeline.
fn shared_shapes(
    mesh_1: &TriMesh,
    mesh_2: &TriMesh,
) -> (Arc<fm_match::Shape>, Arc<fm_match::Shape>) {
    (
        Arc::new(shape(mesh_1.clone(), 40)),
        Arc::new(shape(mesh_2.clone(), 40)),
    )
}

/// Mean Euclidean distance on S2 between the partners of landmark pairs
/// and `truth` of their S1 vertices.
fn pair_error(mesh_2: &TriMesh, pairs: &[(usize, usize)], truth: impl Fn(usize) -> usize) -> f64 {
    let (a, b): (Vec<usize>, Vec<usize>) = pairs.iter().map(|&(a, b)| (b, truth(a))).unzip();
    error(mesh_2, &a, &b)
}

/// The landmark-free start on the mirror-symmetric pair: among the
/// matchings of the extremities are the true one and its mirror image (the
/// shapes cannot tell them apart by distances), and the ground-truth-free
/// scoring chooses the true one; the pipeline's map from it is right, and
/// `summary.json` names the chosen hypothesis and scores every one.
#[test]
fn the_landmark_free_start_chooses_the_true_hypothesis_not_its_mirror() {
    let (mesh_1, mesh_2, gt_12, mirror) = pair();
    let (s1, s2) = shared_shapes(&mesh_1, &mesh_2);
    let options = LandmarkFreeOptions::default();
    let candidates =
        hypotheses::extremity_hypotheses(&s1, &s2, options.extremities, options.hypotheses)
            .unwrap();
    let true_error = |pairs: &[(usize, usize)]| pair_error(&mesh_2, pairs, |a| gt_12[a]);
    let mirror_error = |pairs: &[(usize, usize)]| pair_error(&mesh_2, pairs, |a| gt_12[mirror[a]]);
    assert!(
        candidates
            .iter()
            .any(|h| mirror_error(&h.pairs) < 0.1 && true_error(&h.pairs) > 0.3),
        "the mirror matching is a candidate"
    );

    // The scoring alone, on the two matchings distances cannot tell apart
    // (both exact isometries): the mirror image first, the truth second.
    let tips = hypotheses::extremities(&s1, options.extremities).unwrap();
    let exact = |truth: &dyn Fn(usize) -> usize| hypotheses::LandmarkHypothesis {
        pairs: tips.iter().map(|&a| (a, truth(a))).collect(),
        distortion: 0.0,
    };
    let both = [exact(&|a| gt_12[mirror[a]]), exact(&|a| gt_12[a])];
    let (scores, best) =
        hypotheses::score_landmark_hypotheses(&s1, &s2, &both, &short("rhm_oriented"), 30).unwrap();
    assert_eq!(best, 1, "{scores:?}");
    assert!(scores[0].orientation_score < 0.0 && scores[1].orientation_score > 0.0);

    // The whole landmark-free start.
    let found = hypotheses::landmark_free(&s1, &s2, &options).unwrap();
    assert_eq!(found.scores.len(), candidates.len());
    assert!(
        true_error(&found.pairs) < 0.05 && mirror_error(&found.pairs) > 0.3,
        "chosen {:?} of {:?}",
        found.chosen,
        found.scores
    );
    assert!(found.scores[found.chosen].orientation_score > 0.0);

    let outcome = Matcher::match_shapes(
        &s1,
        &s2,
        &InitMethod::landmark_free(),
        &MatchOptions {
            n_eigen: 40,
            ..MatchOptions::with_config(short("rhm_oriented"))
        },
        &mut NoProgress,
    )
    .unwrap();
    let mirrored: Vec<usize> = (0..gt_12.len()).map(|v| gt_12[mirror[v]]).collect();
    let map_error = error(&mesh_2, outcome.src_to_tgt.as_slice(), &gt_12);
    assert!(
        map_error < 0.1 * error(&mesh_2, &mirrored, &gt_12),
        "landmark-free map error {map_error}"
    );
    assert!(outcome.confidence.orientation_score > 0.5);
    let summary = outcome.summary();
    assert_eq!(summary["init_kind"], "landmark_free");
    let init = &summary["init"];
    let scores = init["hypotheses"].as_array().unwrap();
    assert_eq!(scores.len(), candidates.len());
    assert!(scores
        .iter()
        .all(|h| h["quality"].is_f64() && h["orientation_score"].is_f64()));
    let finalists = init["finalists"].as_array().unwrap();
    assert_eq!(finalists.len(), options.finalists);
    assert!(finalists.iter().all(|h| h["final_score"].is_f64()));
    assert_eq!(init["chosen"].as_u64().unwrap() as usize, found.chosen);
    assert_eq!(
        init["chosen_landmarks"].as_array().unwrap().len(),
        found.pairs.len()
    );
}

/// A mirrored start without landmarks (the true map composed with the
/// shape's symmetry) is an exact fixed point of the refinement; with the
/// default-style preset the pipeline sees that it is mirrored, also
/// refines it composed with the target's own left/right symmetry, keeps
/// that map (right to within a small fraction of the mirror's error) and
/// says so. The paper's preset is left as it is (no repair tried).
#[test]
fn a_mirrored_start_is_repaired_by_the_oriented_preset() {
    let (mesh_1, mesh_2, gt_12, mirror) = pair();
    let (s1, s2) = shared_shapes(&mesh_1, &mesh_2);
    let p2p_12: Vec<usize> = (0..gt_12.len()).map(|v| gt_12[mirror[v]]).collect();
    let mut p2p_21 = vec![0; p2p_12.len()];
    for (v, &w) in p2p_12.iter().enumerate() {
        p2p_21[w] = v;
    }
    let n = p2p_12.len();
    let init = InitMethod::Maps {
        src_to_tgt: Some(VertexMap::new(p2p_12.clone(), n).unwrap()),
        tgt_to_src: Some(VertexMap::new(p2p_21, n).unwrap()),
        derive: DeriveMissing::NearestImage,
    };
    let run = |preset: &str| {
        let options = MatchOptions {
            n_eigen: 40,
            ..MatchOptions::with_config(short(preset))
        };
        Matcher::match_shapes(&s1, &s2, &init, &options, &mut NoProgress).unwrap()
    };
    let mirrored_error = error(&mesh_2, &p2p_12, &gt_12);

    let repaired = run("rhm_oriented");
    let repaired_error = error(&mesh_2, repaired.src_to_tgt.as_slice(), &gt_12);
    assert!(
        repaired_error < 0.1 * mirrored_error,
        "repaired {repaired_error} against mirrored {mirrored_error}"
    );
    assert!(repaired.confidence.orientation_score > 0.5);
    assert!(
        repaired
            .warnings
            .iter()
            .any(|w| w.contains("looks mirrored") && w.contains("symmetry")),
        "{:?}",
        repaired.warnings
    );
    let summary = repaired.summary();
    let repair = &summary["guidance"]["mirror_repair"];
    assert!(repair["start_orientation_score"].as_f64().unwrap() < 0.0);
    assert_eq!(repair["kept"], "composed with the symmetry");
    assert_eq!(repair["refined"].as_array().unwrap().len(), 2);

    let paper = run("rhm");
    assert!(error(&mesh_2, paper.src_to_tgt.as_slice(), &gt_12) > 0.5 * mirrored_error);
    assert!(paper.summary()["guidance"].is_null());
}
