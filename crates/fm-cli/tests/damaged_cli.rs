//! The plain commands on every kind of damaged mesh, through the real
//! binary: `fm info` reports what it detects and what `fm match` will do,
//! and `fm match A B` (no options but a short schedule) exits 0 with a map
//! line for every vertex of each file as given, finite functional maps, and
//! the preprocessing's warnings in `summary.json`. Accuracy per kind is
//! tested through the library in the root `tests/damaged_meshes.rs`.

mod common;

use common::{checked_match_outputs, fm};
use fm_mesh::damage::{damage, Damage};
use fm_test_support::repo_path as repo;
use std::path::Path;

/// A short ZoomOut schedule (k = 10..30), with `-k 40`.
const FAST_CONFIG: &str = "preset = 'zoomout'\nk_init = 10\nstep = 5\nnit = 4\n";

/// `fm -q match SRC TGT -k 40 --config CONFIG -o OUT`, which must succeed.
fn fast_match(src: &Path, tgt: &Path, config: &Path, out_dir: &Path) {
    let out = fm(&[
        "-q".as_ref(),
        "match".as_ref(),
        src.as_os_str(),
        tgt.as_os_str(),
        "-k".as_ref(),
        "40".as_ref(),
        "--config".as_ref(),
        config.as_os_str(),
        "-o".as_ref(),
        out_dir.as_os_str(),
    ]);
    assert!(
        out.status.success(),
        "{} -> {}: {}",
        src.display(),
        tgt.display(),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn info_and_match_work_on_every_damage_kind() {
    let dir = tempfile::tempdir().unwrap();
    let src = repo("fixtures/pair/creature_a.off");
    let clean = fm_mesh::io::read_mesh(&repo("fixtures/pair/creature_b.off")).unwrap();
    let config = dir.path().join("fast.toml");
    std::fs::write(&config, FAST_CONFIG).unwrap();
    let n_src = fm_mesh::io::read_mesh(&src).unwrap().n_vertices();
    for kind in Damage::catalogue() {
        let name = kind.name();
        let d = damage(&clean, &kind, 5).unwrap();
        let tgt = dir.path().join(format!("{name}.off"));
        fm_mesh::io::write_mesh(&tgt, &d.mesh, None).unwrap();

        let out = fm(&["info".as_ref(), tgt.as_os_str(), "--json".as_ref()]);
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let info: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let will = info["fm_match_preprocessing"].as_array().unwrap();
        let expect_repair = matches!(
            kind,
            Damage::CollapsedFaces { .. }
                | Damage::UnweldedSeams { .. }
                | Damage::DuplicateFaces { .. }
                | Damage::Debris { .. }
        );
        assert_eq!(!will.is_empty(), expect_repair, "{name}: {will:?}");

        let out_dir = dir.path().join(format!("out_{name}"));
        fast_match(&src, &tgt, &config, &out_dir);
        let (_, _, summary) = checked_match_outputs(&out_dir, n_src, d.mesh.n_vertices(), name);
        let warnings = summary["warnings"].as_array().unwrap();
        assert_eq!(!warnings.is_empty(), expect_repair, "{name}: {warnings:?}");
    }
}

/// A face that uses a vertex twice (`3 0 1 1`, written by real exporters)
/// is left out at read time: `fm match` gives the full map in the file's
/// ids and `summary.json` says what was dropped, as `fm info` does.
#[test]
fn a_face_using_a_vertex_twice_is_dropped_and_reported() {
    let dir = tempfile::tempdir().unwrap();
    let src = repo("fixtures/pair/creature_a.off");
    let clean = fm_mesh::io::read_mesh(&repo("fixtures/pair/creature_b.off")).unwrap();
    let (n, f) = (clean.n_vertices(), clean.n_faces());
    let mut text = format!("OFF\n{n} {} 0\n", f + 1);
    for [x, y, z] in clean.vertices() {
        text.push_str(&format!("{x} {y} {z}\n"));
    }
    for [a, b, c] in clean.faces() {
        text.push_str(&format!("3 {a} {b} {c}\n"));
    }
    text.push_str("3 0 1 1\n");
    let tgt = dir.path().join("repeated.off");
    std::fs::write(&tgt, text).unwrap();

    let out = fm(&["info".as_ref(), tgt.as_os_str(), "--json".as_ref()]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("use a vertex twice"));

    let out_dir = dir.path().join("out");
    let config = dir.path().join("fast.toml");
    std::fs::write(&config, FAST_CONFIG).unwrap();
    fast_match(&src, &tgt, &config, &out_dir);
    let map_21 = std::fs::read_to_string(out_dir.join("tgt_to_src.txt")).unwrap();
    assert_eq!(map_21.lines().count(), n, "a line per vertex of the file");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    let warnings = summary["warnings"].as_array().unwrap();
    assert!(
        warnings.iter().any(|w| {
            let w = w.as_str().unwrap();
            w.starts_with("target ") && w.contains("dropped 1 face") && w.contains("vertex twice")
        }),
        "{warnings:?}"
    );
}
