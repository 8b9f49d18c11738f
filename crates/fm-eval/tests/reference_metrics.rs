//! Our metrics on the reference's own maps (`shared/reference/cases.json`):
//! every metric of every stored map of every case, recomputed and compared
//! with the figures of the authors' Python harness.
//!
//! Tolerances: Dijkstra accuracy and bijectivity 1e-6 relative (the same
//! shortest paths), heat ones 0.5% (another implementation of the same heat
//! method; 0.03% observed), coverage 1e-9, smoothness 1e-8, conformal 1e-6
//! (relative; the conformal mean of lion_cat `bijective_zoomout` is
//! dominated by one nearly collapsed face, so it gets 1e-5).

use fm_eval::metrics::{
    bijectivity_errors_many, conformal_distortion, coverage, dirichlet_energy,
    geodesic_errors_many, identity_dirichlet_energy, mean,
};
use fm_eval::{GeodesicMethod, GroundTruth};
use fm_mesh::io::{ids, IdBase};
use fm_spectral::{Shape, ShapeOptions};
use serde_json::Value;
use std::path::PathBuf;

const METHODS: [&str; 5] = ["init", "zoomout", "bijective_zoomout", "dirichlet", "rhm"];

fn shared(rel: &str) -> PathBuf {
    fm_test_support::shared_path(rel)
}

fn cases() -> Vec<Value> {
    let text = std::fs::read_to_string(shared("reference/cases.json")).expect("cases.json");
    serde_json::from_str::<Value>(&text)
        .expect("valid JSON")
        .as_array()
        .expect("a list of cases")
        .clone()
}

fn close(ours: f64, theirs: f64, rel: f64, what: &str) {
    let err = (ours - theirs).abs() / theirs.abs().max(1e-12);
    assert!(
        err <= rel,
        "{what}: ours {ours} vs reference {theirs} (relative error {err:.3e} > {rel:.0e})"
    );
}

struct Case {
    name: String,
    src: Shape,
    tgt: Shape,
    gt: GroundTruth,
    json: Value,
}

fn load(case: &Value) -> Case {
    let path = |key: &str| shared(case[key].as_str().unwrap());
    let a = fm_mesh::io::read_mesh(&path("src")).unwrap();
    let b = fm_mesh::io::read_mesh(&path("tgt")).unwrap();
    let gt = if case["src_vts"].is_string() {
        GroundTruth::read_vts(
            &path("src_vts"),
            &path("tgt_vts"),
            a.n_vertices(),
            b.n_vertices(),
        )
        .unwrap()
    } else {
        GroundTruth::read_map(
            &path("gt_src_to_tgt"),
            IdBase::Zero,
            a.n_vertices(),
            b.n_vertices(),
        )
        .unwrap()
    };
    Case {
        name: case["name"].as_str().unwrap().to_string(),
        src: Shape::new(a.clone(), &ShapeOptions::default()).unwrap(),
        tgt: Shape::new(b.clone(), &ShapeOptions::default()).unwrap(),
        gt,
        json: case.clone(),
    }
}

fn maps(case: &Case, method: &str) -> (Vec<usize>, Option<Vec<usize>>) {
    let entry = &case.json["ref"][method];
    let (n1, n2) = (case.src.n_vertices(), case.tgt.n_vertices());
    let read = |path: &str, n_from, n_to, roles| {
        ids::read_map(&shared(path), IdBase::Zero, n_from, n_to, roles)
            .unwrap()
            .into_vec()
    };
    let p2p_12 = read(
        entry["src_to_tgt"].as_str().unwrap(),
        n1,
        n2,
        ("source", "target"),
    );
    let p2p_21 = entry["tgt_to_src"]
        .as_str()
        .map(|p| read(p, n2, n1, ("target", "source")));
    (p2p_12, p2p_21)
}

fn reference(case: &Case, method: &str, key: &str) -> f64 {
    case.json["ref"][method][key]
        .as_f64()
        .unwrap_or_else(|| panic!("{}: {method}.{key} missing", case.name))
}

#[test]
fn coverage_smoothness_and_conformal_match_on_every_stored_map() {
    for case in cases().iter().map(load) {
        let identity = identity_dirichlet_energy(&case.src);
        close(
            identity,
            2.0,
            1e-8,
            &format!("{}: identity energy", case.name),
        );
        for method in METHODS.iter().copied().chain(["gt"]) {
            let (p2p_12, _) = maps(&case, method);
            let what = |m: &str| format!("{} {method}: {m}", case.name);
            close(
                coverage(&case.tgt, &p2p_12).unwrap(),
                reference(&case, method, "coverage"),
                1e-9,
                &what("coverage"),
            );
            let energy = dirichlet_energy(&case.src, &case.tgt, &p2p_12).unwrap();
            close(
                energy,
                reference(&case, method, "smoothness"),
                1e-8,
                &what("smoothness"),
            );
            close(
                energy / identity,
                reference(&case, method, "smoothness_ratio"),
                1e-8,
                &what("smoothness_ratio"),
            );
            let conformal = conformal_distortion(&case.src, &case.tgt, &p2p_12).unwrap();
            let harness = &case.json["ref"][method]["conformal_harness"];
            let spiky = case.name.starts_with("lion") && method == "bijective_zoomout";
            let tol = if spiky { 1e-5 } else { 1e-6 };
            close(
                conformal.mean,
                reference(&case, method, "conformal"),
                tol,
                &what("conformal"),
            );
            close(
                conformal.median,
                harness["conf_K_median"].as_f64().unwrap(),
                1e-6,
                &what("conformal median"),
            );
            close(
                conformal.mips_mean,
                harness["conf_mips_mean"].as_f64().unwrap(),
                tol,
                &what("MIPS"),
            );
            close(
                conformal.collapsed_area_fraction,
                harness["conf_degenerate_area_frac"].as_f64().unwrap(),
                1e-9,
                &what("collapsed fraction"),
            );
            assert_eq!(
                conformal.n_collapsed as u64,
                harness["conf_degenerate_count"].as_u64().unwrap(),
                "{}",
                what("collapsed count")
            );
        }
    }
}

/// Accuracy and bijectivity of every method on one case, with the geodesics
/// `method`; each distinct source is solved once for all maps.
fn check_geodesic_metrics(case: &Case, geodesics: &GeodesicMethod, suffix: &str, tol: f64) {
    let gt_pairs = case
        .src
        .pairs_to_processed(case.gt.as_pairs(), &case.tgt, "ground truth")
        .unwrap();
    assert_eq!(
        gt_pairs.len() as u64,
        case.json["n_gt_points"]
            .as_u64()
            .or(case.json["n_vts_lines"].as_u64())
            .unwrap()
    );
    let all: Vec<(Vec<usize>, Option<Vec<usize>>)> =
        METHODS.iter().map(|m| maps(case, m)).collect();
    let maps_12: Vec<&[usize]> = all.iter().map(|(m, _)| m.as_slice()).collect();
    let accuracy = geodesic_errors_many(&case.tgt, &maps_12, &gt_pairs, geodesics).unwrap();
    let round_trips: Vec<(&[usize], &[usize])> = all
        .iter()
        .map(|(a, b)| (a.as_slice(), b.as_deref().unwrap()))
        .collect();
    let bijectivity = bijectivity_errors_many(&case.src, &round_trips, geodesics).unwrap();
    for (i, method) in METHODS.iter().enumerate() {
        let what = |m: &str| format!("{} {method}: {m}{suffix}", case.name);
        // Shown with --nocapture: how close the geodesic figures are.
        eprintln!(
            "{}: accuracy{suffix} {:.6} vs {:.6}, bijectivity{suffix} {:.6} vs {:.6}",
            what(""),
            mean(&accuracy[i]),
            reference(case, method, &format!("accuracy{suffix}")),
            mean(&bijectivity[i]),
            reference(case, method, &format!("bijectivity{suffix}"))
        );
        close(
            mean(&accuracy[i]),
            reference(case, method, &format!("accuracy{suffix}")),
            tol,
            &what("accuracy"),
        );
        close(
            mean(&bijectivity[i]),
            reference(case, method, &format!("bijectivity{suffix}")),
            tol,
            &what("bijectivity"),
        );
    }
}

#[test]
fn dijkstra_accuracy_and_bijectivity_match_to_rounding() {
    for case in cases().iter().map(load) {
        check_geodesic_metrics(&case, &GeodesicMethod::Dijkstra, "_dijkstra", 1e-6);
    }
}

#[test]
fn heat_accuracy_and_bijectivity_match_within_a_percent() {
    // One FAUST_r case and lion_cat (different vertex counts, a dense map
    // as ground truth); the other cases' heat figures differ from their
    // Dijkstra ones (checked to 1e-6 above) only by the geodesic solver.
    for case in cases().iter().filter(|c| {
        let name = c["name"].as_str().unwrap();
        name == "faust_r_tr_reg_041_tr_reg_051" || name.starts_with("lion_cat")
    }) {
        let case = load(case);
        check_geodesic_metrics(&case, &GeodesicMethod::default(), "", 5e-3);
    }
}

#[test]
fn farthest_point_landmarks_are_the_reference_lines() {
    for case in cases()
        .iter()
        .filter(|c| c["landmark_vts_lines_0based"].is_array())
    {
        let case = load(case);
        let expected: Vec<usize> = case.json["landmark_vts_lines_0based"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap() as usize)
            .collect();
        let pairs = case
            .src
            .pairs_to_processed(case.gt.as_pairs(), &case.tgt, "ground truth")
            .unwrap();
        let picks =
            fm_eval::landmarks::farthest_point_landmarks(case.src.mesh(), &pairs, 5).unwrap();
        assert_eq!(picks, expected, "{}", case.name);
    }
}

#[test]
fn dense_gt_map_is_the_reference_gt_map() {
    for case in cases().iter().filter(|c| c["src_vts"].is_string()) {
        let case = load(case);
        let dense = case.gt.dense_map_12(case.src.mesh().vertices()).unwrap();
        let (reference_map, _) = maps(&case, "gt");
        assert_eq!(dense, reference_map, "{}", case.name);
    }
}
