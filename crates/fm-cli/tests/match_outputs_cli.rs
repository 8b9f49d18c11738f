//! `fm match` with ground truth, colours and a rendering: the metrics land in
//! summary.json, the coloured meshes parse back, the PNG has the asked size,
//! and a bad ground-truth file stops the run before anything is written.

mod common;

use common::{fm_pair, repo};

#[test]
fn match_with_ground_truth_colors_and_render() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let png = dir.path().join("pair.png");
    let html = dir.path().join("pair.html");
    let (a, b) = (
        repo("fixtures/pair/creature_a.off"),
        repo("fixtures/pair/creature_b.off"),
    );
    let res = fm_pair(
        "match",
        &a,
        &b,
        &[
            "--landmarks",
            &repo("fixtures/pair/landmarks.txt"),
            "--preset",
            "zoomout",
            "-k",
            "120",
            "--quiet",
            "-o",
            out.to_str().unwrap(),
            "--colors",
            "--render",
            png.to_str().unwrap(),
            "--views",
            "front,back",
            "--view",
            html.to_str().unwrap(),
            "--gt-map",
            &repo("fixtures/pair/gt_a_to_b.txt"),
        ],
    );
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let m = &summary["metrics"];
    for key in [
        "accuracy",
        "coverage",
        "smoothness",
        "smoothness_ratio",
        "conformal",
        "n_gt_points",
    ] {
        assert!(m[key].is_number(), "metrics.{key} missing: {m}");
    }
    assert_eq!(m["n_gt_points"], 2636);
    let coverage = m["coverage"].as_f64().unwrap();
    assert!(coverage > 0.0 && coverage <= 100.0);

    let (mesh, colors) = fm_mesh::io::read_mesh_with_colors(&out.join("tgt_colored.ply")).unwrap();
    assert_eq!(mesh.n_vertices(), 2636);
    assert_eq!(colors.unwrap().len(), 2636);
    let image = fm_viz::read_png(&png).unwrap();
    assert_eq!((image.width(), image.height()), (1200, 1200));
    // The page carries both maps (base64 of 4 bytes per vertex, padded).
    let page = std::fs::read_to_string(&html).unwrap();
    let b64_len = 4 * (4 * 2636usize).div_ceil(3);
    for key in ["\"p2p_12\":\"", "\"p2p_21\":\""] {
        let start = page.find(key).unwrap_or_else(|| panic!("no {key}")) + key.len();
        assert_eq!(page[start..].find('"'), Some(b64_len), "{key}");
    }
}

#[test]
fn bad_ground_truth_fails_before_writing_anything() {
    let dir = tempfile::tempdir().unwrap();
    let short_gt = dir.path().join("gt.txt");
    std::fs::write(&short_gt, "0\n1\n2\n").unwrap();
    let out = dir.path().join("run");
    let res = fm_pair(
        "match",
        &repo("fixtures/pair/creature_a.off"),
        &repo("fixtures/pair/creature_b.off"),
        &[
            "--landmarks",
            &repo("fixtures/pair/landmarks.txt"),
            "--quiet",
            "-o",
            out.to_str().unwrap(),
            "--gt-map",
            short_gt.to_str().unwrap(),
        ],
    );
    assert_eq!(res.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&res.stderr).contains("gt.txt"));
    assert!(!out.exists(), "nothing may be written on bad input");
}
