//! Our solvers from the reference's own initial maps, on the four pairs of
//! `shared/reference/cases.json`: each method's metrics beside the
//! authors' Python figures, so differences in matching are not hidden by
//! differences in initialization.
//!
//! `cargo run --release -p fm-eval --example reference_cases [-- CASE_SUBSTRING]`
//! (prints a Markdown table; needs `../shared` beside the repository).

use fm_eval::ground_truth::{read_map_file, IdBase};
use fm_eval::report::{evaluate_many_processed, MetricOptions};
use fm_eval::{EvalShape, GroundTruth};
use fm_match::{solve, InitialMaps, Shape, ShapeOptions, SolverConfig};
use fm_mesh::LaplacianKind;
use serde_json::Value;
use std::path::{Path, PathBuf};

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/");
const METHODS: [&str; 5] = ["init", "zoomout", "bijective_zoomout", "dirichlet", "rhm"];

fn shared(rel: &str) -> PathBuf {
    Path::new(SHARED).join(rel)
}

fn main() {
    let filter = std::env::args().nth(1).unwrap_or_default();
    let text = std::fs::read_to_string(shared("reference/cases.json")).expect("cases.json");
    let cases: Vec<Value> = serde_json::from_str(&text).expect("JSON");
    println!("| case | method | acc ours / ref | bij ours / ref | cov ours / ref | smooth ours / ref | conf ours / ref | s ours / ref (quiet) |");
    println!("|---|---|---|---|---|---|---|---|");
    for case in cases
        .iter()
        .filter(|c| c["name"].as_str().unwrap().contains(&filter))
    {
        run_case(case);
    }
}

fn run_case(case: &Value) {
    let name = case["name"].as_str().unwrap();
    let path = |key: &str| shared(case[key].as_str().unwrap());
    let read = |p: &Path| fm_mesh::io::read_mesh(p).unwrap();
    let (a, b) = (read(&path("src")), read(&path("tgt")));
    let (n1, n2) = (a.n_vertices(), b.n_vertices());
    let gt = if case["src_vts"].is_string() {
        GroundTruth::read_vts(&path("src_vts"), &path("tgt_vts"), n1, n2).unwrap()
    } else {
        GroundTruth::read_map(&path("gt_src_to_tgt"), IdBase::Zero, n1, n2).unwrap()
    };
    let opts = ShapeOptions {
        laplacian: LaplacianKind::Intrinsic,
        ..ShapeOptions::default()
    };
    let (s1, s2) = (Shape::new(a, &opts).unwrap(), Shape::new(b, &opts).unwrap());
    let (e1, e2) = (
        EvalShape::from_match_shape(&s1),
        EvalShape::from_match_shape(&s2),
    );
    let init_12 = read_map_file(&path("init_src_to_tgt"), IdBase::Zero, n1, n2, "target").unwrap();
    let init_21 = read_map_file(&path("init_tgt_to_src"), IdBase::Zero, n2, n1, "source").unwrap();
    let initial = InitialMaps {
        p2p_12: s1.map_from_original(&init_12, &s2, "init").unwrap(),
        p2p_21: s2.map_from_original(&init_21, &s1, "init").unwrap(),
    };
    let mut results = Vec::new();
    for method in METHODS {
        if method == "init" {
            results.push((initial.p2p_12.clone(), initial.p2p_21.clone(), f64::NAN));
            continue;
        }
        let config = SolverConfig::preset(method).unwrap();
        let r = solve(&s1, &s2, &initial, &config, &mut |_| {}).unwrap();
        results.push((r.p2p_12, r.p2p_21, r.seconds));
    }
    let maps: Vec<(&[usize], Option<&[usize]>)> = results
        .iter()
        .map(|(m12, m21, _)| (m12.as_slice(), Some(m21.as_slice())))
        .collect();
    let gt_pairs = e1.pairs_to_processed(gt.as_pairs(), &e2).unwrap();
    let metrics =
        evaluate_many_processed(&e1, &e2, &maps, &gt_pairs, &MetricOptions::default()).unwrap();
    for ((method, m), (_, _, seconds)) in METHODS.iter().zip(&metrics).zip(&results) {
        let r = &case["ref"][*method];
        let f = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
        let quiet = r["seconds_rerun_quiet"].as_f64().unwrap_or(f("seconds"));
        println!(
            "| {name} | {method} | {:.2} / {:.2} | {:.2} / {:.2} | {:.1} / {:.1} | {:.2} / {:.2} | {:.2} / {:.2} | {:.1} / {:.1} |",
            m.accuracy,
            f("accuracy"),
            m.bijectivity.unwrap_or(f64::NAN),
            f("bijectivity"),
            m.coverage,
            f("coverage"),
            m.smoothness,
            f("smoothness"),
            m.conformal,
            f("conformal"),
            seconds,
            quiet
        );
    }
}
