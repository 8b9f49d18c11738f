//! `fm eval` through the real binary: the ground truth scores perfectly,
//! JSON keys are the documented ones, bad maps exit 1 naming file and line.

mod common;

use common::{fm, json, repo, write_tmp};
use std::path::Path;
use std::process::Command;

fn gt_map() -> Vec<usize> {
    std::fs::read_to_string(repo("fixtures/pair/gt_a_to_b.txt"))
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| l.trim().parse().unwrap())
        .collect()
}

fn lines(ids: &[usize]) -> String {
    ids.iter().map(|i| format!("{i}\n")).collect()
}

#[test]
fn the_ground_truth_and_its_inverse_score_perfectly() {
    let dir = tempfile::tempdir().unwrap();
    let gt = gt_map();
    let mut inverse = vec![0; gt.len()];
    for (a, &b) in gt.iter().enumerate() {
        inverse[b] = a;
    }
    let back = write_tmp(&dir, "tgt_to_src.txt", &lines(&inverse));
    let out = fm(&[
        "eval",
        &repo("fixtures/pair/creature_a.off"),
        &repo("fixtures/pair/creature_b.off"),
        "--map",
        &repo("fixtures/pair/gt_a_to_b.txt"),
        "--map-back",
        back.to_str().unwrap(),
        "--gt-map",
        &repo("fixtures/pair/gt_a_to_b.txt"),
        "--geodesics",
        "dijkstra",
        "--json",
    ]);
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
    let out = fm(&[
        "eval",
        &repo("fixtures/pair/creature_a.off"),
        &repo("fixtures/pair/creature_b.off"),
        "--map",
        &repo("fixtures/pair/gt_a_to_b.txt"),
        "--gt-map",
        &repo("fixtures/pair/gt_a_to_b.txt"),
        "--geodesics",
        "dijkstra",
        "--json",
    ]);
    let v = json(&out);
    assert!(v.get("bijectivity").is_none(), "{v}");
    let out = fm(&[
        "eval",
        &repo("fixtures/pair/creature_a.off"),
        &repo("fixtures/pair/creature_b.off"),
        "--map",
        &repo("fixtures/pair/gt_a_to_b.txt"),
        "--gt-map",
        &repo("fixtures/pair/gt_a_to_b.txt"),
        "--geodesics",
        "dijkstra",
    ]);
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
    let run = |map: &Path| {
        fm(&[
            "eval",
            &repo("fixtures/pair/creature_a.off"),
            &repo("fixtures/pair/creature_b.off"),
            "--map",
            map.to_str().unwrap(),
            "--gt-identity",
        ])
    };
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
    let run = |extra: &[&str]| {
        let mut args = vec![
            "eval".to_string(),
            repo("fixtures/pair/creature_a.off"),
            repo("fixtures/pair/creature_b.off"),
            "--map".into(),
            repo("fixtures/pair/gt_a_to_b.txt"),
            "--gt-map".into(),
            path.to_str().unwrap().into(),
            "--geodesics".into(),
            "dijkstra".into(),
            "--json".into(),
        ];
        args.extend(extra.iter().map(|s| s.to_string()));
        Command::new(env!("CARGO_BIN_EXE_fm"))
            .args(&args)
            .output()
            .unwrap()
    };
    let v = json(&run(&["--gt-one-based"]));
    assert_eq!(v["accuracy"].as_f64().unwrap(), 0.0);
    // Read as 0-based, the last vertex's id equals the vertex count.
    let out = run(&[]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("gt1.txt") && err.contains("--gt-one-based"),
        "{err}"
    );
}

#[test]
fn ground_truth_is_required_and_exclusive_and_help_has_an_example() {
    let args = [
        "eval",
        &repo("fixtures/pair/creature_a.off"),
        &repo("fixtures/pair/creature_b.off"),
        "--map",
        &repo("fixtures/pair/gt_a_to_b.txt"),
    ];
    let out = fm(&args);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--gt-identity"));
    let mut both = args.to_vec();
    both.extend(["--gt-identity", "--gt-map", "x.txt"]);
    assert_eq!(fm(&both).status.code(), Some(2));
    let help = fm(&["eval", "--help"]);
    let text = String::from_utf8_lossy(&help.stdout);
    assert!(
        text.contains("Example") && text.contains("--gt-vts"),
        "{text}"
    );
}
