//! `fm match` through the real binary: output files and their directions on
//! an asymmetric pair, and bad input (exit code 1, a message naming the
//! problem, and no output file at all).

mod common;

use common::{assert_help_mentions, fm, fm_pair, read_ids, repo};
use std::path::{Path, PathBuf};

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

/// A short dirichlet run (k = 10..20) for the bundled meshes.
const FAST: &str = "preset = 'dirichlet'\nk_init = 10\nstep = 5\nnit = 2\nn_inner = 2\n";

/// creature_b with three extra vertices that no face uses, appended: an
/// asymmetric pair (2636 -> 2639 vertices) whose target loses vertices in
/// preprocessing.
fn target_with_unreferenced(dir: &Path) -> String {
    let text = std::fs::read_to_string(repo("fixtures/pair/creature_b.off")).unwrap();
    let mut it = text.lines();
    assert_eq!(it.next(), Some("OFF"));
    let counts: Vec<usize> = it
        .next()
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    let (nv, nf) = (counts[0], counts[1]);
    let body: Vec<&str> = it.collect();
    let mut out = format!("OFF\n{} {nf} 0\n", nv + 3);
    for l in &body[..nv] {
        out.push_str(l);
        out.push('\n');
    }
    // Copies of vertices 0, 1 and 2, slightly moved: their nearest kept
    // vertices are 0, 1 and 2.
    let v: Vec<Vec<f64>> = body[..3]
        .iter()
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    for p in &v {
        out.push_str(&format!("{} {} {}\n", p[0] + 1e-4, p[1], p[2]));
    }
    for l in &body[nv..nv + nf] {
        out.push_str(l);
        out.push('\n');
    }
    write(dir, "target_plus3.off", &out)
}

fn assert_fails_without_output(args: &[&str], out_dir: &Path, needle: &str) {
    let out = fm(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "args {args:?}: stderr {stderr}");
    assert!(stderr.contains(needle), "expected '{needle}' in: {stderr}");
    assert!(!out_dir.exists(), "{} was created", out_dir.display());
}

#[test]
fn writes_maps_in_original_ids_for_an_asymmetric_pair() {
    let dir = tempfile::tempdir().unwrap();
    let src = repo("fixtures/pair/creature_a.off");
    let tgt = target_with_unreferenced(dir.path());
    let config = write(dir.path(), "fast.toml", FAST);
    let out_dir = dir.path().join("out");
    let out = fm_pair(
        "match",
        &src,
        &tgt,
        &[
            "--landmarks",
            &repo("fixtures/pair/landmarks.txt"),
            "--config",
            &config,
            "-k",
            "30",
            "-o",
            out_dir.to_str().unwrap(),
            "--json",
            "--quiet",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["preset"], "dirichlet");
    assert_eq!(summary["config"]["nit"], 2);
    assert_eq!(summary["vertices"]["source"], 2636);
    assert_eq!(summary["vertices"]["target"], 2639);
    assert_eq!(summary["vertices"]["target_processed"], 2636);
    assert_eq!(summary["iterations"].as_array().unwrap().len(), 3 * 2);
    for stage in ["load", "init", "solve", "write"] {
        assert!(
            summary["seconds"][stage].as_f64().unwrap() >= 0.0,
            "{stage}"
        );
    }
    assert!(summary["seconds"]["basis"]["source"].as_f64().is_some());
    let on_disk: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(on_disk["vertices"], summary["vertices"]);

    let src_to_tgt = read_ids(out_dir.join("src_to_tgt.txt"));
    let tgt_to_src = read_ids(out_dir.join("tgt_to_src.txt"));
    assert_eq!(src_to_tgt.len(), 2636);
    assert!(
        src_to_tgt.iter().all(|&j| j < 2636),
        "dropped target vertices are never an image"
    );
    assert_eq!(tgt_to_src.len(), 2639);
    assert!(tgt_to_src.iter().all(|&i| i < 2636));
    // Each dropped vertex maps as its nearest kept vertex does.
    for (extra, kept) in [(2636, 0), (2637, 1), (2638, 2)] {
        assert_eq!(tgt_to_src[extra], tgt_to_src[kept]);
    }
    let fmap: Vec<Vec<f64>> = std::fs::read_to_string(out_dir.join("fmap_12.txt"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(fmap.len(), 20);
    assert!(fmap.iter().all(|r| r.len() == 20));
    assert!(std::fs::read_to_string(out_dir.join("fmap_12.txt"))
        .unwrap()
        .starts_with("# C_12"));
    // The constant function maps to the constant function.
    assert!(
        (fmap[0][0].abs() - 1.0).abs() < 0.05,
        "C_12[0][0] = {}",
        fmap[0][0]
    );
}

#[test]
fn an_initial_map_in_one_direction_is_accepted_and_refined() {
    let dir = tempfile::tempdir().unwrap();
    let src = repo("fixtures/pair/creature_a.off");
    let tgt = repo("fixtures/pair/creature_b.off");
    let config = write(
        dir.path(),
        "fast.toml",
        "preset = 'zoomout'\nk_init = 10\nnit = 2\n",
    );
    let out_dir = dir.path().join("out");
    let out = fm_pair(
        "match",
        &src,
        &tgt,
        &[
            "--init-map",
            &repo("fixtures/pair/gt_a_to_b.txt"),
            "--config",
            &config,
            "-k",
            "20",
            "-o",
            out_dir.to_str().unwrap(),
            "--quiet",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let gt = read_ids(repo("fixtures/pair/gt_a_to_b.txt"));
    let src_to_tgt = read_ids(out_dir.join("src_to_tgt.txt"));
    assert_eq!(src_to_tgt.len(), gt.len());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["init"]["method"], "map");
    assert!(summary["init"]["derived"]
        .as_str()
        .unwrap()
        .contains("tgt_to_src"));
}

#[test]
fn bad_inputs_fail_with_a_message_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let src = repo("fixtures/pair/creature_a.off");
    let tgt = repo("fixtures/pair/creature_b.off");
    let out_dir: PathBuf = d.join("out");
    let out = out_dir.to_str().unwrap().to_string();
    let fast = write(d, "fast.toml", FAST);
    let run = |extra: &[&str], needle: &str| {
        let mut args = vec![
            "match",
            src.as_str(),
            tgt.as_str(),
            "-o",
            out.as_str(),
            "--quiet",
        ];
        args.extend_from_slice(extra);
        assert_fails_without_output(&args, &out_dir, needle);
    };

    // Most cases run with the fast configuration at K = 30.
    let run_fast = |extra: &[&str], needle: &str| {
        run(&[extra, &["--config", &fast, "-k", "30"]].concat(), needle)
    };

    // Landmarks: out of range (the message names the file line), too few, malformed.
    let lm_range = write(d, "lm_range.txt", "# pairs\n0 0\n1 1\n\n99999 2\n3 3\n");
    run_fast(&["--landmarks", &lm_range], "lm_range.txt:5");
    run_fast(&["--landmarks", &lm_range], "out of range");
    let lm_target = write(d, "lm_target.txt", "0 0\n1 1\n2 2636\n");
    run_fast(
        &["--landmarks", &lm_target],
        "lm_target.txt:3: target vertex 2636",
    );
    let lm_few = write(d, "lm_few.txt", "0 0\n1 1\n0 0\n");
    run_fast(&["--landmarks", &lm_few], "at least 3");
    let lm_bad = write(d, "lm_bad.txt", "0 0\n1 x\n");
    run_fast(&["--landmarks", &lm_bad], "lm_bad.txt:2");
    let lm_zero = write(d, "lm_zero.txt", "1 1\n2 2\n0 3\n");
    run_fast(&["--landmarks", &lm_zero, "--one-based"], "lm_zero.txt:3");

    // Initial maps: wrong length, bad id.
    let short_map = write(d, "short.txt", &"0\n".repeat(100));
    run_fast(
        &["--init-map", &short_map],
        "100 ids but the source mesh has 2636",
    );
    let mut ids = vec!["0"; 2636];
    ids[7] = "7000";
    let bad_map = write(d, "bad_id.txt", &(ids.join("\n") + "\n"));
    run_fast(
        &["--init-map", &bad_map],
        "bad_id.txt:8: target vertex 7000",
    );
    let good_lm = repo("fixtures/pair/landmarks.txt");

    // k above the basis size asked for (dirichlet goes up to k = 60).
    run(
        &["--landmarks", &good_lm, "-k", "30"],
        "k=60 exceeds the basis size K=30",
    );

    // Configuration errors.
    let typo = write(d, "typo.toml", "preset = 'dirichlet'\nnitt = 3\n");
    run(&["--landmarks", &good_lm, "--config", &typo], "nitt");
    run(&["--landmarks", &good_lm, "--preset", "zoomin"], "zoomin");
    let rhm_and_config = [
        "--landmarks",
        &good_lm,
        "--preset",
        "rhm",
        "--config",
        &fast,
    ];
    run(&rhm_and_config, "conflicts");
    // Inconsistent initialization options.
    run_fast(&["--init", "map"], "--init-map");
    run_fast(&["--init", "wks", "--landmarks", &good_lm], "--landmarks");
    // A mesh that does not exist.
    assert_fails_without_output(
        &[
            "match",
            "/nonexistent/a.off",
            tgt.as_str(),
            "-o",
            out.as_str(),
            "--landmarks",
            &good_lm,
        ],
        &out_dir,
        "nonexistent",
    );
}

/// A mesh of fewer vertices than K = 200 (a squashed octasphere, 66
/// vertices) is matched with K and the preset's schedule lowered, and the
/// run says so on stderr and in summary.json.
#[test]
fn a_small_mesh_lowers_the_basis_size_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let (vertices, faces) = fm_mesh::primitives::octasphere(2).unwrap().into_parts();
    let squashed = vertices
        .iter()
        .map(|p| [1.3 * p[0] + 0.2 * p[1] * p[1], 0.9 * p[1], 0.7 * p[2]])
        .collect();
    let mesh = fm_mesh::TriMesh::new(squashed, faces).unwrap();
    let path = dir.path().join("blob.off");
    fm_mesh::io::write_mesh(&path, &mesh, None).unwrap();
    let identity: String = (0..mesh.n_vertices()).map(|i| format!("{i}\n")).collect();
    let map = write(dir.path(), "identity.txt", &identity);
    let out_dir = dir.path().join("out");
    let blob = path.to_str().unwrap();
    let out = fm_pair(
        "match",
        blob,
        blob,
        &[
            "--init-map",
            &map,
            "--preset",
            "zoomout",
            "-o",
            out_dir.to_str().unwrap(),
            "--json",
        ],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("fm match: the source has only 66 vertices"),
        "{stderr}"
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["n_eigen"], 66);
    let schedule = summary["k_schedule"].as_array().unwrap();
    assert_eq!(schedule.len(), 17, "zoomout keeps its 17 steps");
    assert_eq!(schedule.last().unwrap(), 66);
    let warnings = summary["warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    // The identity of a shape onto itself survives the match.
    assert_eq!(
        read_ids(out_dir.join("src_to_tgt.txt")),
        (0..66).collect::<Vec<_>>()
    );
}

#[test]
fn help_has_an_example() {
    assert_help_mentions(
        &["match"],
        &[
            "Examples:",
            "fm match",
            "--landmarks",
            "--init-map-back",
            "--n-eigen",
        ],
    );
}
