//! `fm eval` through the real binary: the ground truth scores perfectly,
//! JSON keys are the documented ones, bad maps exit 1 naming file and line.

mod common;

use common::{
    assert_fails_naming, assert_help_mentions, fm, inverse_permutation, json, lines, read_ids,
    repo, write_tmp,
};
use std::path::Path;
use std::process::Output;

fn gt_map() -> Vec<usize> {
    read_ids(repo("fixtures/pair/gt_a_to_b.txt"))
}

/// Run `fm eval` on the bundled pair with the map file `map`, then `extra`.
fn eval_bundled(map: &str, extra: &[&str]) -> Output {
    let (a, b) = (
        repo("fixtures/pair/creature_a.off"),
        repo("fixtures/pair/creature_b.off"),
    );
    let mut args = vec!["eval", &a, &b, "--map", map];
    args.extend(extra);
    fm(&args)
}

#[test]
fn the_ground_truth_and_its_inverse_score_perfectly() {
    let dir = tempfile::tempdir().unwrap();
    let gt = gt_map();
    let back = write_tmp(&dir, "tgt_to_src.txt", &lines(&inverse_permutation(&gt)));
    let gt_file = repo("fixtures/pair/gt_a_to_b.txt");
    let out = eval_bundled(
        &gt_file,
        &[
            "--map-back",
            back.to_str().unwrap(),
            "--gt-map",
            &gt_file,
            "--geodesics",
            "dijkstra",
            "--json",
        ],
    );
    let v = json(&out);
    for key in [
        "accuracy",
        "bijectivity",
        "coverage",
        "smoothness",
        "smoothness_ratio",
        "conformal",
        "n_gt_points",
    ] {
        assert!(v.get(key).is_some(), "missing key {key} in {v}");
    }
    assert_eq!(v["accuracy"].as_f64().unwrap(), 0.0);
    assert_eq!(v["bijectivity"].as_f64().unwrap(), 0.0);
    assert!((v["coverage"].as_f64().unwrap() - 100.0).abs() < 1e-9);
    assert_eq!(v["n_gt_points"].as_u64().unwrap(), gt.len() as u64);
    // A bijection between two triangulations of the same surface: no face
    // collapses and the distortion is finite and at least 1.
    assert_eq!(v["conformal_collapsed_fraction"].as_f64().unwrap(), 0.0);
    assert!(v["conformal"].as_f64().unwrap() >= 1.0);
}

#[test]
fn without_map_back_there_is_no_bijectivity_and_text_output_works() {
    let gt_file = repo("fixtures/pair/gt_a_to_b.txt");
    let truth = ["--gt-map", &gt_file, "--geodesics", "dijkstra"];
    let v = json(&eval_bundled(&gt_file, &[&truth[..], &["--json"]].concat()));
    assert!(v.get("bijectivity").is_none(), "{v}");
    let out = eval_bundled(&gt_file, &truth);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("accuracy") && text.contains("coverage"),
        "{text}"
    );
}

#[test]
fn a_map_of_the_wrong_length_or_with_bad_ids_exits_1_naming_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let gt = gt_map();
    let short = write_tmp(&dir, "short.txt", &lines(&gt[..gt.len() - 1]));
    let run = |map: &Path| eval_bundled(map.to_str().unwrap(), &["--gt-identity"]);
    let out = run(&short);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("short.txt") && err.contains(&format!("{}", gt.len())),
        "{err}"
    );

    let mut bad = gt.clone();
    bad[10] = 999_999;
    let bad_path = write_tmp(&dir, "bad.txt", &lines(&bad));
    let out = run(&bad_path);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.txt:11") && err.contains("999999"),
        "{err}"
    );

    let text_path = write_tmp(&dir, "text.txt", "0\nfoo\n");
    let out = run(&text_path);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("text.txt:2"));
}

#[test]
fn one_based_ground_truth_files_are_read_with_gt_one_based() {
    let dir = tempfile::tempdir().unwrap();
    let gt = gt_map();
    let one_based: Vec<usize> = gt.iter().map(|i| i + 1).collect();
    let path = write_tmp(&dir, "gt1.txt", &lines(&one_based));
    let gt_file = repo("fixtures/pair/gt_a_to_b.txt");
    let run = |extra: &[&str]| {
        let truth = [
            "--gt-map",
            path.to_str().unwrap(),
            "--geodesics",
            "dijkstra",
        ];
        eval_bundled(&gt_file, &[&truth[..], &["--json"], extra].concat())
    };
    let v = json(&run(&["--gt-one-based"]));
    assert_eq!(v["accuracy"].as_f64().unwrap(), 0.0);
    // Read as 0-based, the last vertex's id equals the vertex count.
    let out = run(&[]);
    assert_fails_naming(&out, 1, "0-based", &["gt1.txt", "--gt-one-based"]);
}

#[test]
fn ground_truth_is_required_and_exclusive_and_help_has_an_example() {
    let gt_file = repo("fixtures/pair/gt_a_to_b.txt");
    let out = eval_bundled(&gt_file, &[]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--gt-identity"));
    let both = eval_bundled(&gt_file, &["--gt-identity", "--gt-map", "x.txt"]);
    assert_eq!(both.status.code(), Some(2));
    assert_help_mentions(&["eval"], &["Example", "--gt-vts"]);
}
