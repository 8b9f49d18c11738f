//! `cargo xtask eval` on the bundled dataset (fixtures/creatures): tables
//! are written, a second run resumes from the cache, shards merge into the
//! full table; a dataset that is not bundled needs --root; K is lowered on
//! small meshes, with a message.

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

/// A dataset of meshes smaller than the default K = 200: K is lowered to
/// the vertex count and the run says so on stderr, as `fm match` does.
#[test]
fn k_is_lowered_on_small_meshes_and_said() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    let sphere = fm_mesh::primitives::icosphere(2).unwrap();
    let n = sphere.n_vertices();
    assert!(n < 200, "{n}");
    std::fs::create_dir(root.join("corres")).unwrap();
    let vts: String = (1..=n).map(|i| format!("{i}\n")).collect();
    for name in ["ball_a", "ball_b"] {
        fm_mesh::io::write_mesh(&root.join(format!("{name}.off")), &sphere, None).unwrap();
        std::fs::write(root.join(format!("corres/{name}.vts")), &vts).unwrap();
    }
    std::fs::write(root.join("pairs.txt"), "ball_a ball_b\n").unwrap();
    std::fs::write(
        root.join("dataset.toml"),
        "name = \"balls\"\nmeshes = \".\"\npairs = \"pairs.txt\"\n\n[ground_truth]\nkind = \"vts\"\nfolder = \"corres\"\n",
    )
    .unwrap();
    let description = root.join("dataset.toml");
    let out = root.join("run");
    let (ok, log) = xtask(&[
        "eval",
        "--dataset",
        "described",
        "--root",
        description.to_str().unwrap(),
        "--methods",
        "init,zoomout",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{log}");
    assert!(
        log.contains(&format!("the basis size K is lowered from 200 to {n}")),
        "{log}"
    );
    assert_eq!(csv_rows(&out).len(), 2);
}
