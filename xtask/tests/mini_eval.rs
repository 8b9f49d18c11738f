//! `cargo xtask eval` on the bundled dataset (fixtures/creatures): tables
//! are written, a second run resumes from the cache, shards merge into the
//! full table; a dataset that is not bundled needs --root.

use std::path::Path;
use std::process::Command;

fn xtask(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .output()
        .expect("run xtask");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn csv_rows(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("results.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(str::to_string)
        .collect()
}

#[test]
fn eval_writes_tables_and_resumes_from_its_cache() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = out.to_str().unwrap();
    let args = [
        "eval",
        "--out",
        o,
        "--methods",
        "init,zoomout",
        "--limit",
        "1",
    ];
    let (ok, log) = xtask(&args);
    assert!(ok, "{log}");
    assert!(log.contains("dataset creatures (1 pairs)"), "{log}");
    assert!(
        !log.contains("/../") && !log.contains("/./"),
        "paths are normalized: {log}"
    );
    let rows = csv_rows(&out);
    assert_eq!(rows.len(), 2, "{rows:?}");
    assert!(rows[0].contains(",init,landmarks,") && rows[1].contains(",zoomout,landmarks,"));
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(
        summary.contains("| init | 1 |") && summary.contains("| zoomout | 1 |"),
        "{summary}"
    );
    for f in ["summary.json", "curves.svg", "curves.png"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // The identity of the results: a second run computes nothing.
    let (ok, log) = xtask(&args);
    assert!(ok, "{log}");
    assert!(log.contains("1 of 1 pairs already done"), "{log}");
    assert_eq!(csv_rows(&out), rows);
}

#[test]
fn shards_merge_into_the_whole_table() {
    let dir = tempfile::tempdir().unwrap();
    let mut runs = Vec::new();
    for i in 0..2 {
        let out = dir.path().join(format!("shard{i}"));
        let shard = format!("{i}/2");
        let (ok, log) = xtask(&[
            "eval",
            "--out",
            out.to_str().unwrap(),
            "--methods",
            "init",
            "--shard",
            &shard,
        ]);
        assert!(ok, "{log}");
        runs.push(out);
    }
    // 3 pairs: shard 0 has pairs 0 and 2, shard 1 has pair 1.
    assert_eq!(csv_rows(&runs[0]).len(), 2);
    assert_eq!(csv_rows(&runs[1]).len(), 1);
    let merged = dir.path().join("merged");
    let (ok, log) = xtask(&[
        "merge",
        "--out",
        merged.to_str().unwrap(),
        runs[0].to_str().unwrap(),
        runs[1].to_str().unwrap(),
    ]);
    assert!(ok, "{log}");
    let rows = csv_rows(&merged);
    assert_eq!(rows.len(), 3);
    let (ok, log) = xtask(&["eval", "--shard", "2/2"]);
    assert!(!ok && log.contains("shard"), "{log}");
    let (ok, log) = xtask(&["eval", "--methods", "nope"]);
    assert!(!ok && log.contains("unknown method 'nope'"), "{log}");
}

/// Asking for a dataset that is not bundled without --root is an error
/// that says what is bundled and what --root is, never a silent run on
/// another dataset.
#[test]
fn a_dataset_without_its_root_is_refused() {
    for dataset in ["faust", "faust_r", "tosca"] {
        let (ok, log) = xtask(&["eval", "--dataset", dataset]);
        assert!(!ok, "{dataset}: {log}");
        assert!(
            log.contains(&format!("--dataset {dataset} needs --root")),
            "{log}"
        );
        assert!(log.contains("bundled dataset creatures"), "{log}");
        assert!(!log.contains("pairs)"), "{dataset} must not run: {log}");
    }
    let (ok, log) = xtask(&["eval", "--root", "/tmp"]);
    assert!(!ok && log.contains("takes no --root"), "{log}");
}
