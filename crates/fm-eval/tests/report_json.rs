//! `fm_eval::metrics_json`, the object `fm match` writes into its
//! `summary.json`: keys, and the values of a perfect map on a permuted copy.

use fm_eval::{metrics_json, GeodesicMethod, GroundTruth, MetricOptions};
use fm_mesh::primitives::octasphere;
use fm_mesh::TriMesh;
use fm_spectral::{Shape, ShapeOptions};

/// An octahedron refined twice (66 vertices), projected to a sphere and
/// squashed so it has no symmetry a map could hide behind.
fn blob() -> TriMesh {
    let (vertices, faces) = octasphere(2).unwrap().into_parts();
    let squashed = vertices
        .iter()
        .map(|p| [1.3 * p[0] + 0.2 * p[1] * p[1], 0.9 * p[1], 0.7 * p[2]])
        .collect();
    TriMesh::new(squashed, faces).unwrap()
}

#[test]
fn metrics_json_has_the_documented_keys_and_scores_the_truth_perfectly() {
    let a = blob();
    let n = a.n_vertices();
    // B: A's vertices in reverse order.
    let perm: Vec<usize> = (0..n).rev().collect();
    let b = TriMesh::new(
        perm.iter().map(|&old| a.vertices()[old]).collect(),
        a.faces().iter().map(|f| f.map(|v| n - 1 - v)).collect(),
    )
    .unwrap();
    let opts = ShapeOptions::default();
    let s1 = Shape::new(a, &opts).unwrap();
    let s2 = Shape::new(b, &opts).unwrap();
    // Nothing is dropped, so processed ids are original ids.
    let p2p_12: Vec<usize> = (0..n).map(|v| n - 1 - v).collect();
    let p2p_21 = p2p_12.clone();
    let gt = GroundTruth::from_map(&p2p_12, n, n).unwrap();
    let opts = MetricOptions {
        geodesics: GeodesicMethod::Dijkstra,
        ..MetricOptions::default()
    };
    let v = metrics_json(&s1, &s2, &p2p_12, &p2p_21, &gt, &opts).unwrap();
    for key in [
        "accuracy",
        "bijectivity",
        "coverage",
        "smoothness",
        "smoothness_ratio",
        "conformal",
        "n_gt_points",
        "conformal_collapsed_fraction",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    assert!(v.get("curve").is_none());
    assert_eq!(v["accuracy"], 0.0);
    assert_eq!(v["bijectivity"], 0.0);
    assert!((v["coverage"].as_f64().unwrap() - 100.0).abs() < 1e-9);
    assert!((v["smoothness_ratio"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    assert!((v["conformal"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    assert_eq!(v["n_gt_points"], n);
    // The identity ids are wrong on the reversed copy.
    let ids: Vec<usize> = (0..n).collect();
    let wrong = metrics_json(&s1, &s2, &ids, &ids, &gt, &opts).unwrap();
    assert!(wrong["accuracy"].as_f64().unwrap() > 1.0);
}

/// `keep_errors` hands back the accuracy's per-pair errors (one per
/// ground-truth pair, in its order, averaging to the accuracy); they never
/// reach the JSON.
#[test]
fn kept_errors_are_the_per_pair_errors_of_the_accuracy() {
    use fm_eval::evaluate;
    use fm_eval::report::to_json;
    use fm_spectral::{Shape, ShapeOptions};
    let a = blob();
    let n = a.n_vertices();
    let (src, tgt) = (
        Shape::new(a.clone(), &ShapeOptions::default()).unwrap(),
        Shape::new(a.clone(), &ShapeOptions::default()).unwrap(),
    );
    let gt = GroundTruth::from_map(&(0..n).collect::<Vec<_>>(), n, n).unwrap();
    // Every vertex sent to the next one: a nonzero error almost everywhere.
    let shifted: Vec<usize> = (0..n).map(|v| (v + 1) % n).collect();
    for keep_errors in [false, true] {
        let opts = MetricOptions {
            geodesics: GeodesicMethod::Dijkstra,
            keep_errors,
            ..MetricOptions::default()
        };
        let m = evaluate(&src, &tgt, &shifted, None, &gt, &opts).unwrap();
        assert!(m.accuracy > 0.0);
        assert!(to_json(&m).get("errors").is_none());
        match m.errors {
            None => assert!(!keep_errors),
            Some(errors) => {
                assert!(keep_errors);
                assert_eq!(errors.len(), m.n_gt_points);
                let mean = errors.iter().sum::<f64>() / errors.len() as f64;
                assert!((mean - m.accuracy).abs() <= 1e-12 * m.accuracy);
                // The pair of vertex 0 is (0, 0), mapped to 1: a positive error.
                assert!(errors[0] > 0.0);
            }
        }
    }
}
