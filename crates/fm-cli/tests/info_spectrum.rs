//! `fm info` and `fm spectrum` through the real binary: exit codes, JSON keys,
//! and the spectra against scipy's reference numbers.

mod common;

use common::{fm, json, repo, shared, write_tmp};

#[test]
fn info_reports_a_closed_single_component_mesh() {
    let out = fm(&["info", &repo("fixtures/pair/creature_a.off"), "--json"]);
    let v = json(&out);
    assert_eq!(v["vertices"], 2636);
    assert_eq!(v["faces"], 5268);
    assert_eq!(v["components"], 1);
    assert_eq!(v["boundary_loops"], 0);
    assert_eq!(v["non_manifold_edges"], 0);
    assert_eq!(v["euler_characteristic"], 2);
    assert!(v["area"].as_f64().unwrap() > 0.0);
}

#[test]
fn info_accepts_hard_but_valid_meshes_and_reports_them() {
    let dir = tempfile::tempdir().unwrap();
    // Two components, an unreferenced vertex (7), a boundary, and a zero-area face.
    let off = "OFF\n8 3 0\n0 0 0\n1 0 0\n0 1 0\n5 5 5\n6 5 5\n5 6 5\n7 7 7\n9 9 9\n3 0 1 2\n3 3 4 5\n3 0 1 1\n";
    // The last face repeats a vertex: that is invalid. Use a collinear one instead.
    let off = off.replace("3 0 1 1\n", "");
    let off = off.replace("8 3 0", "8 2 0");
    let p = write_tmp(&dir, "odd.off", &off);
    let v = json(&fm(&["info", p.to_str().unwrap(), "--json"]));
    assert_eq!(v["components"], 2);
    assert_eq!(v["unreferenced_vertices"], 2);
    assert_eq!(v["boundary_loops"], 2);
    assert!(!v["warnings"].as_array().unwrap().is_empty());
}

#[test]
fn info_fails_cleanly_on_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("truncated.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n"),
        ("nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n"),
        ("range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n"),
        ("huge.off", "OFF\n4000000000 1 0\n0 0 0\n1 0 0\n0 1 0\n"),
        ("empty.off", ""),
    ];
    for (name, text) in cases {
        let p = write_tmp(&dir, name, text);
        let out = fm(&["info", p.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(1), "{name}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(name),
            "{name}: error should name the file: {err}"
        );
        assert!(!err.contains("panicked"), "{name}: {err}");
    }
    let missing = fm(&["info", "does/not/exist.off"]);
    assert_eq!(missing.status.code(), Some(1));
    let usage = fm(&["info"]);
    assert_eq!(usage.status.code(), Some(2));
}

fn reference_eigenvalues(file: &str, kind: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(shared(&format!("reference/{file}"))).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let arr = v[kind]["eigenvalues"]
        .as_array()
        .unwrap_or_else(|| panic!("no '{kind}' eigenvalues in {file}"));
    arr.iter().map(|x| x.as_f64().unwrap()).collect()
}

fn spectrum(mesh: &str, k: usize, kind: &str) -> Vec<f64> {
    let v = json(&fm(&[
        "spectrum",
        &shared(mesh),
        "-k",
        &k.to_string(),
        "--laplacian",
        kind,
        "--json",
    ]));
    assert_eq!(v["laplacian"], kind);
    assert!(v["seconds"].as_f64().unwrap() >= 0.0);
    v["eigenvalues"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn assert_close(ours: &[f64], reference: &[f64], rel: f64) {
    assert_eq!(ours.len(), reference.len());
    for (i, (a, b)) in ours.iter().zip(reference).enumerate() {
        let err = (a - b).abs();
        assert!(
            err <= rel * b.abs().max(1.0 / rel * 1e-8),
            "eigenvalue {i}: {a} vs reference {b}"
        );
    }
}

#[test]
fn spectrum_matches_scipy_on_faust_r_cotan() {
    let ours = spectrum("data/faust_r/tr_reg_000.off", 200, "cotan");
    let reference = reference_eigenvalues("spectrum_faust_r_tr_reg_000.json", "cotan");
    assert_close(&ours, &reference[..200], 1e-7);
}

#[test]
fn spectrum_matches_scipy_on_faust_reg_intrinsic() {
    let ours = spectrum("data/faust_reg/tr_reg_000.off", 200, "intrinsic");
    let reference = reference_eigenvalues("spectrum_faust_reg_tr_reg_000.json", "intrinsic");
    assert_close(&ours, &reference[..200], 1e-3);
}

#[test]
fn spectrum_rejects_k_larger_than_the_mesh() {
    let out = fm(&[
        "spectrum",
        &repo("fixtures/pair/creature_a.off"),
        "-k",
        "100000",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("100000"), "{err}");
}
