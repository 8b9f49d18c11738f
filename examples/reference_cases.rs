//! Our solvers from the reference's own initial maps, on the four pairs of
//! `shared/reference/cases.json`: each method's metrics beside the
//! authors' Python figures, so differences in matching are not hidden by
//! differences in initialization.
//!
//! `cargo run --release --example reference_cases [-- CASE_SUBSTRING]`
//! (prints a Markdown table; needs `../shared` beside the repository).

use fm_eval::report::{evaluate_many_processed, MetricOptions};
use fm_eval::GroundTruth;
use fm_match::init::DeriveMissing;
use fm_match::{InitMethod, MatchOptions, Matcher, NoProgress, Shape, SolverConfig};
use fm_mesh::io::{ids, IdBase};
use fm_mesh::LaplacianKind;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::Arc;

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/");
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
    let options = MatchOptions {
        laplacian: LaplacianKind::Intrinsic,
        ..MatchOptions::default()
    };
    let shape = |mesh| Arc::new(Shape::new(mesh, &options.shape_options()).unwrap());
    let (s1, s2) = (shape(a), shape(b));
    let read_map = |key: &str, n_from, n_to| {
        ids::read_map(&path(key), IdBase::Zero, n_from, n_to, ("source", "target")).unwrap()
    };
    // The reference's initial maps, both directions as given.
    let init = InitMethod::Maps {
        src_to_tgt: Some(read_map("init_src_to_tgt", n1, n2)),
        tgt_to_src: Some(read_map("init_tgt_to_src", n2, n1)),
        derive: DeriveMissing::NearestImage,
    };
    let start = Matcher::start(&s1, &s2, &init, &options, &mut NoProgress).unwrap();
    let mut results = Vec::new();
    for method in METHODS {
        if method == "init" {
            let maps = &start.maps;
            results.push((maps.p2p_12.clone(), maps.p2p_21.clone(), f64::NAN));
            continue;
        }
        let config = SolverConfig::preset(method).unwrap();
        let r = Matcher::refine(&start, &config, &mut NoProgress)
            .unwrap()
            .result;
        results.push((r.p2p_12, r.p2p_21, r.seconds));
    }
    let maps: Vec<(&[usize], Option<&[usize]>)> = results
        .iter()
        .map(|(m12, m21, _)| (m12.as_slice(), Some(m21.as_slice())))
        .collect();
    let gt_pairs = s1
        .pairs_to_processed(gt.as_pairs(), &s2, "ground truth")
        .unwrap();
    let metrics =
        evaluate_many_processed(&s1, &s2, &maps, &gt_pairs, &MetricOptions::default()).unwrap();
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
