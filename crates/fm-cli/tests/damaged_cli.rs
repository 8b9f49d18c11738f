//! The plain commands on every kind of damaged mesh, through the real
//! binary: `fm info` reports what it detects and what `fm match` will do,
//! and `fm match A B` (no options but a short schedule) exits 0 with a map
//! line for every vertex of each file as given, finite functional maps, and
//! the preprocessing's warnings in `summary.json`. Accuracy per kind is
//! tested through the library in the root `tests/damaged_meshes.rs`.

mod common;

use common::fm;
use fm_mesh::damage::{damage, Damage};
use fm_test_support::repo_path as repo;

#[test]
fn info_and_match_work_on_every_damage_kind() {
    let dir = tempfile::tempdir().unwrap();
    let src = repo("fixtures/pair/creature_a.off");
    let clean = fm_mesh::io::read_mesh(&repo("fixtures/pair/creature_b.off")).unwrap();
    let config = dir.path().join("fast.toml");
    std::fs::write(
        &config,
        "preset = 'zoomout'\nk_init = 10\nstep = 5\nnit = 4\n",
    )
    .unwrap();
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
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let lines = |file: &str| -> Vec<usize> {
            std::fs::read_to_string(out_dir.join(file))
                .unwrap()
                .lines()
                .map(|l| l.parse().unwrap())
                .collect()
        };
        let (map_12, map_21) = (lines("src_to_tgt.txt"), lines("tgt_to_src.txt"));
        assert_eq!(map_12.len(), n_src, "{name}");
        assert_eq!(map_21.len(), d.mesh.n_vertices(), "{name}");
        assert!(map_12.iter().all(|&j| j < d.mesh.n_vertices()), "{name}");
        assert!(map_21.iter().all(|&i| i < n_src), "{name}");
        for fmap in ["fmap_12.txt", "fmap_21.txt"] {
            let text = std::fs::read_to_string(out_dir.join(fmap)).unwrap();
            for value in text
                .lines()
                .filter(|l| !l.starts_with('#'))
                .flat_map(str::split_whitespace)
            {
                assert!(
                    value.parse::<f64>().unwrap().is_finite(),
                    "{name} {fmap}: {value}"
                );
            }
        }
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
                .unwrap();
        let warnings = summary["warnings"].as_array().unwrap();
        assert_eq!(!warnings.is_empty(), expect_repair, "{name}: {warnings:?}");
    }
}
