//! `fm demo` in an empty folder, then every example of docs/cli.md for
//! `info`, `spectrum`, `match`, `render`, `transfer` and `demo`, in that
//! folder (the `eval` examples run in `eval_plot_cli.rs`).
//!
//! One test: the demo runs a full solve (about 15 s in the dev profile), so
//! it runs once and the documented examples reuse its files.

mod common;

use common::{assert_help_mentions, documented_commands, fm_in};
use fm_viz::read_png;

#[test]
fn demo_works_in_an_empty_folder_and_every_documented_example_runs() {
    let commands = documented_commands();
    let mine = |c: &Vec<String>| {
        matches!(
            c[0].as_str(),
            "info" | "spectrum" | "match" | "render" | "view" | "transfer" | "demo"
        )
    };
    let (demos, others): (Vec<_>, Vec<_>) = commands
        .into_iter()
        .filter(mine)
        .partition(|c| c[0] == "demo");
    assert_eq!(demos.len(), 1, "docs/cli.md has one fm demo example");
    assert!(others.iter().filter(|c| c[0] == "render").count() >= 2);
    assert!(others.iter().filter(|c| c[0] == "transfer").count() >= 2);
    assert!(others.iter().filter(|c| c[0] == "view").count() >= 2);
    for command in ["info", "spectrum", "match"] {
        assert!(
            others.iter().any(|c| c[0] == command),
            "docs/cli.md has an fm {command} example"
        );
    }

    let dir = tempfile::tempdir().unwrap();
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    let out = fm_in(dir.path(), &demos[0]);
    assert!(
        out.status.success(),
        "fm {:?} failed: {}",
        demos[0],
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("accuracy") && stdout.contains("What the numbers mean"),
        "{stdout}"
    );

    // The default output folder and every file the demo promises.
    let demo_dir = dir.path().join("fm-demo");
    for name in [
        "creature_a.off",
        "creature_b.off",
        "landmarks.txt",
        "gt_a_to_b.txt",
        "src_to_tgt.txt",
        "tgt_to_src.txt",
        "src_colored.ply",
        "tgt_colored.ply",
        "pair.png",
        "pair.html",
        "src_errors.ply",
        "errors.png",
        "labels_a.txt",
        "labels_b.txt",
        "summary.json",
    ] {
        assert!(demo_dir.join(name).is_file(), "fm-demo/{name} is missing");
        assert!(stdout.contains(name), "the report names {name}");
    }
    let n = 2636;
    let count_lines = |name: &str| {
        std::fs::read_to_string(demo_dir.join(name))
            .unwrap()
            .lines()
            .filter(|l| !l.trim().is_empty())
            .count()
    };
    assert_eq!(count_lines("src_to_tgt.txt"), n);
    assert_eq!(count_lines("tgt_to_src.txt"), n);
    assert_eq!(count_lines("labels_b.txt"), n);
    for name in ["src_colored.ply", "tgt_colored.ply", "src_errors.ply"] {
        let (mesh, colors) = fm_mesh::io::read_mesh_with_colors(&demo_dir.join(name)).unwrap();
        assert_eq!(mesh.n_vertices(), n, "{name}");
        assert_eq!(
            colors.map(|c| c.len()),
            Some(n),
            "{name} has a colour per vertex"
        );
    }
    let pair = read_png(&demo_dir.join("pair.png")).unwrap();
    assert_eq!((pair.width(), pair.height()), (1200, 1200));
    assert_eq!(pair.get(0, 0), Some([255, 255, 255]));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(demo_dir.join("summary.json")).unwrap())
            .unwrap();
    for stage in ["initial", "final"] {
        for key in [
            "accuracy",
            "bijectivity",
            "coverage",
            "smoothness_ratio",
            "conformal",
        ] {
            let v = summary[stage][key].as_f64();
            assert!(
                v.is_some_and(f64::is_finite),
                "summary {stage}.{key} = {v:?}"
            );
        }
        assert_eq!(summary[stage]["n_gt_points"], n);
    }
    let agreement = summary["label_agreement"].as_f64().unwrap();
    assert!((0.0..=100.0).contains(&agreement));

    for command in &others {
        let out = fm_in(dir.path(), command);
        assert!(
            out.status.success(),
            "documented example `fm {}` failed: {}",
            command.join(" "),
            String::from_utf8_lossy(&out.stderr)
        );
        if command.iter().any(|a| a == "--json") {
            let _: serde_json::Value = serde_json::from_slice(&out.stdout)
                .unwrap_or_else(|e| panic!("`fm {}` --json: {e}", command.join(" ")));
        }
    }
    // What the documented examples write.
    let matched = std::fs::read_to_string(dir.path().join("out/src_to_tgt.txt")).unwrap();
    assert_eq!(
        matched.lines().count(),
        n,
        "fm match wrote one line per source vertex"
    );
    assert!(dir.path().join("out/summary.json").is_file());
    let views = read_png(&dir.path().join("views.png")).unwrap();
    assert_eq!((views.width(), views.height()), (800, 2400));
    let labels_b = std::fs::read_to_string(dir.path().join("labels_b.txt")).unwrap();
    assert_eq!(
        labels_b,
        std::fs::read_to_string(demo_dir.join("labels_b.txt")).unwrap(),
        "fm transfer --map-back reproduces the demo's pull-back"
    );
    assert!(dir.path().join("seg/src_colored.ply").is_file());
    for page in ["pair.html", "errors.html"] {
        let html = std::fs::read_to_string(dir.path().join(page)).unwrap();
        assert!(
            html.contains("id=\"fm-data\"") && html.contains("WebGL"),
            "{page}"
        );
    }
    assert!(dir.path().join("seg/tgt_colored.ply").is_file());
}

#[test]
fn demo_help_has_an_example() {
    assert_help_mentions(&["demo"], &["Example", "fm demo"]);
    let dir = tempfile::tempdir().unwrap();
    let bad = fm_in(dir.path(), &["demo", "--preset", "nope", "--out", "x"]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("nope"));
    assert!(
        !dir.path().join("x").exists(),
        "a failed demo writes nothing"
    );
}
