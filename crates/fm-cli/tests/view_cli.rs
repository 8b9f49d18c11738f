//! `fm view` and `fm eval --view` through the real binary: the page holds
//! exactly the meshes, maps, landmarks and errors of its inputs (decoded
//! back from its data), stays within 3x the OFF files, scores the ground
//! truth at 0, and bad inputs exit 1 (2 for usage) writing nothing.

mod common;

use common::{fm, fm_pair, inverse_permutation, lines, read_ids, repo, s, stderr};
use std::path::{Path, PathBuf};

/// Run `fm COMMAND SRC TGT OPTIONS... --json`, which must succeed; its JSON.
fn fm_json(command: &str, src: &str, tgt: &str, options: &[&str]) -> serde_json::Value {
    let out = fm_pair(command, src, tgt, &[options, &["--json"]].concat());
    assert!(
        out.status.success(),
        "{command} {options:?}: {}",
        stderr(&out)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The JSON data of a viewer page.
fn page_data(path: &Path) -> serde_json::Value {
    let page = std::fs::read_to_string(path).unwrap();
    let start = page.find(r#"id="fm-data">"#).unwrap() + r#"id="fm-data">"#.len();
    let end = start + page[start..].find("</script>").unwrap();
    serde_json::from_str(&page[start..end]).unwrap()
}

/// Standard padded base64, decoded.
fn unbase64(text: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    };
    let mut out = Vec::new();
    for chunk in text.as_bytes().chunks(4) {
        let n = chunk
            .iter()
            .take_while(|&&c| c != b'=')
            .fold((0u32, 0), |(n, k), &c| {
                (n | u32::from(value(c)) << (18 - 6 * k), k + 1)
            });
        let bytes = n.0.to_be_bytes();
        out.extend_from_slice(&bytes[1..n.1.max(1)]);
    }
    out
}

fn u32s(value: &serde_json::Value) -> Vec<usize> {
    unbase64(value.as_str().unwrap())
        .chunks(4)
        .map(|b| u32::from_le_bytes(b.try_into().unwrap()) as usize)
        .collect()
}

fn f32s(value: &serde_json::Value) -> Vec<f32> {
    unbase64(value.as_str().unwrap())
        .chunks(4)
        .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
        .collect()
}

/// The bundled pair, its ground truth as p2p_12 and that map inverted as
/// p2p_21 (written to `dir`).
fn bundled(dir: &Path) -> (String, String, String, PathBuf) {
    let gt = repo("fixtures/pair/gt_a_to_b.txt");
    let p2p_21 = inverse_permutation(&read_ids(&gt));
    let back = dir.join("back.txt");
    std::fs::write(&back, lines(&p2p_21)).unwrap();
    (
        repo("fixtures/pair/creature_a.off"),
        repo("fixtures/pair/creature_b.off"),
        gt,
        back,
    )
}

#[test]
fn the_page_holds_the_inputs_exactly_and_is_small() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, map, back) = bundled(dir.path());
    let html = dir.path().join("pair.html");
    let lmk = repo("fixtures/pair/landmarks.txt");
    let summary = fm_json(
        "view",
        &a,
        &b,
        &[
            "--map",
            &map,
            "--map-back",
            s(&back),
            "--landmarks",
            &lmk,
            "-o",
            s(&html),
        ],
    );
    assert_eq!(
        summary["maps"],
        serde_json::json!(["src_to_tgt", "tgt_to_src"])
    );
    assert_eq!(summary["landmarks"], 5);

    let data = page_data(&html);
    assert_eq!(u32s(&data["p2p_12"]), read_ids(&map));
    assert_eq!(u32s(&data["p2p_21"]), read_ids(s(&back)));
    assert!(data["errors"].is_null());
    assert_eq!(data["mode"], "position");
    for (k, path) in [&a, &b].into_iter().enumerate() {
        let mesh = fm_mesh::io::read_mesh(Path::new(path)).unwrap();
        let m = &data["meshes"][k];
        let positions = f32s(&m["positions"]);
        let expected: Vec<f32> = mesh
            .vertices()
            .iter()
            .flatten()
            .map(|&x| x as f32)
            .collect();
        assert_eq!(positions, expected);
        let faces = u32s(&m["faces"]);
        let expected: Vec<usize> = mesh.faces().iter().flatten().copied().collect();
        assert_eq!(faces, expected);
    }
    let landmarks: Vec<[usize; 2]> = serde_json::from_value(data["landmarks"].clone()).unwrap();
    let lines: Vec<[usize; 2]> = std::fs::read_to_string(&lmk)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let v: Vec<usize> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [v[0], v[1]]
        })
        .collect();
    assert_eq!(landmarks, lines);

    let off = |p: &str| std::fs::metadata(p).unwrap().len();
    let ratio = std::fs::metadata(&html).unwrap().len() as f64 / (off(&a) + off(&b)) as f64;
    assert!(ratio <= 3.0, "page = {ratio:.2} x the OFF files");
}

/// The ground truth scored against itself is 0 everywhere it is defined;
/// `fm eval --view` writes the same errors for a worse map and opens on them.
#[test]
fn errors_are_zero_for_the_truth_and_eval_writes_them_for_another_map() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, map, back) = bundled(dir.path());
    let html = dir.path().join("truth.html");
    let out = fm_pair(
        "view",
        &a,
        &b,
        &["--map", &map, "--gt-map", &map, "-o", s(&html), "-q"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let data = page_data(&html);
    assert_eq!(data["mode"], "error");
    let errors = f32s(&data["errors"]);
    assert_eq!(errors.len(), read_ids(&map).len());
    assert!(
        errors.iter().all(|&e| e.abs() < 1e-6),
        "max {:?}",
        errors.iter().cloned().fold(0.0, f32::max)
    );

    // A worse map: every source vertex sent where its neighbour id goes.
    let truth = read_ids(&map);
    let worse: String = (0..truth.len())
        .map(|i| format!("{}\n", truth[(i + 1) % truth.len()]))
        .collect();
    let worse_path = dir.path().join("worse.txt");
    std::fs::write(&worse_path, worse).unwrap();
    let page = dir.path().join("eval.html");
    let report = fm_json(
        "eval",
        &a,
        &b,
        &[
            "--map",
            s(&worse_path),
            "--map-back",
            s(&back),
            "--gt-map",
            &map,
            "--view",
            s(&page),
        ],
    );
    let data = page_data(&page);
    assert_eq!(data["mode"], "error");
    let errors = f32s(&data["errors"]);
    let mean = errors.iter().map(|&e| f64::from(e)).sum::<f64>() / errors.len() as f64;
    let accuracy = report["accuracy"].as_f64().unwrap();
    // One ground-truth pair per vertex: the per-vertex mean is the accuracy.
    assert!(
        (mean - accuracy).abs() < 1e-3 * accuracy.max(1.0),
        "{mean} vs {accuracy}"
    );
    assert!(accuracy > 1.0);
}

#[test]
fn bad_inputs_fail_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, map, back) = bundled(dir.path());
    let html = dir.path().join("never.html");
    let short = dir.path().join("short.txt");
    std::fs::write(&short, "0\n1\n").unwrap();
    let far = dir.path().join("far.txt");
    std::fs::write(&far, "0 1\n1 999999\n").unwrap();
    for (args, code, needle) in [
        (vec!["--map", s(&short)], 1, "short.txt"),
        (vec!["--map", &map, "--landmarks", s(&far)], 1, "far.txt:2"),
        (vec!["--map-back", s(&back), "--gt-map", &map], 1, "--map"),
        (vec![], 2, "--map"),
        (vec!["--map", &map, "--color-max", "-1"], 2, "-1"),
    ] {
        let mut all = vec!["view", &a, &b, "-o", s(&html)];
        all.extend(args.iter().copied());
        let out = fm(&all);
        assert_eq!(out.status.code(), Some(code), "{all:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(needle), "{all:?}: {}", stderr(&out));
        assert!(!html.exists(), "{all:?} wrote the page");
    }
}
