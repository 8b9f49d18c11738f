//! `fm transfer` through the real binary: identity and permutation maps move
//! fields exactly, push-forward fills holes as documented, coloured PLYs
//! read back, bad fields exit 1 naming file and line.

mod common;

use common::{
    assert_fails_naming, assert_help_mentions, fm, inverse_permutation, lines, read_ids, repo, s,
    stderr, write_tmp,
};
use fm_mesh::primitives::{self, Diagonals};
use fm_viz::colors::{label_colors, pair_colors, source_colors};
use std::path::Path;
use std::process::Output;

/// Run `fm transfer SRC TGT --map MAP --field FIELD` followed by `extra`.
fn transfer(src: &str, tgt: &str, map: &str, field: &str, extra: &[&str]) -> Output {
    let mut args = vec!["transfer", src, tgt, "--map", map, "--field", field];
    args.extend(extra);
    fm(&args)
}

fn rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .map(|l| l.split_whitespace().map(|t| t.parse().unwrap()).collect())
        .collect()
}

/// A 4 x 4 grid (16 vertices) and, for the target, the same grid with its
/// vertices renumbered by `perm` (new vertex perm[i] is old vertex i).
fn grid_off(perm: Option<&[usize]>) -> String {
    let n = 4;
    let side = (n - 1) as f64;
    let grid = primitives::grid(n, n, [0.0; 2], [side; 2], Diagonals::Uniform).unwrap();
    let id = |v: usize| perm.map_or(v, |p| p[v]);
    let mut vertices = vec![[0.0; 3]; n * n];
    for (v, p) in grid.vertices().iter().enumerate() {
        vertices[id(v)] = [p[0], p[1], 0.1 * ((v * 7) % 5) as f64];
    }
    let mut text = format!("OFF\n{} {} 0\n", n * n, grid.n_faces());
    for p in &vertices {
        text.push_str(&format!("{} {} {}\n", p[0], p[1], p[2]));
    }
    for f in grid.faces() {
        text.push_str(&format!("3 {} {} {}\n", id(f[0]), id(f[1]), id(f[2])));
    }
    text
}

const PERM: [usize; 16] = [5, 12, 0, 9, 3, 15, 7, 1, 14, 2, 10, 6, 13, 4, 11, 8];

fn field_text() -> String {
    (0..16)
        .map(|i| {
            format!(
                "{} {} {:e}\n",
                i as f64 * 0.1,
                -(i as f64) / 3.0,
                1e-30 * i as f64
            )
        })
        .collect()
}

#[test]
fn identity_map_returns_the_field_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_tmp(&dir, "grid.off", &grid_off(None));
    let identity = write_tmp(&dir, "id.txt", &lines(&(0..16).collect::<Vec<_>>()));
    let field = write_tmp(&dir, "f.txt", &field_text());
    for with_back in [false, true] {
        let back: &[&str] = if with_back {
            &["--map-back", s(&identity)]
        } else {
            &[]
        };
        let out = transfer(s(&mesh), s(&mesh), s(&identity), s(&field), back);
        assert!(out.status.success(), "{}", stderr(&out));
        assert_eq!(
            rows(&String::from_utf8_lossy(&out.stdout)),
            rows(&field_text()),
            "map back: {with_back}"
        );
    }
}

#[test]
fn permutation_map_permutes_fields_and_labels() {
    let dir = tempfile::tempdir().unwrap();
    let src = write_tmp(&dir, "src.off", &grid_off(None));
    let tgt = write_tmp(&dir, "tgt.off", &grid_off(Some(&PERM)));
    let map = write_tmp(&dir, "map.txt", &lines(&PERM));
    let inverse = inverse_permutation(&PERM);
    let back = write_tmp(&dir, "back.txt", &lines(&inverse));
    let field = write_tmp(&dir, "f.txt", &field_text());
    let expected_field: Vec<Vec<f64>> = {
        let f = rows(&field_text());
        (0..16).map(|j| f[inverse[j]].clone()).collect()
    };
    let labels: Vec<i64> = (0..16).map(|i| (i as i64 * 5) % 7 - 3).collect();
    let label_file = write_tmp(&dir, "labels.txt", &lines(&labels));
    let expected_labels: String = (0..16)
        .map(|j| format!("{}\n", labels[inverse[j]]))
        .collect();
    for with_back in [false, true] {
        let out_path = dir.path().join(format!("out_{with_back}.txt"));
        let back: &[&str] = if with_back {
            &["--map-back", s(&back)]
        } else {
            &[]
        };
        let mut to_file = vec!["-o", s(&out_path)];
        to_file.extend(back);
        let out = transfer(s(&src), s(&tgt), s(&map), s(&field), &to_file);
        assert!(out.status.success(), "{}", stderr(&out));
        assert_eq!(
            rows(&std::fs::read_to_string(&out_path).unwrap()),
            expected_field
        );
        let out = transfer(s(&src), s(&tgt), s(&map), s(&label_file), back);
        assert!(out.status.success(), "{}", stderr(&out));
        assert_eq!(
            String::from_utf8_lossy(&out.stdout),
            expected_labels,
            "labels stay integers"
        );
    }
}

#[test]
fn push_forward_averages_and_fills_unreached_vertices() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_tmp(&dir, "grid.off", &grid_off(None));
    // Every source vertex lands on target 0 or 15 (opposite corners).
    let map: Vec<usize> = (0..16).map(|i| if i < 8 { 0 } else { 15 }).collect();
    let map = write_tmp(&dir, "map.txt", &lines(&map));
    let values: Vec<f64> = (0..16).map(|i| i as f64).collect();
    let field = write_tmp(&dir, "f.txt", &lines(&values));
    let out_path = dir.path().join("nan.txt");
    let continuous = ["--kind", "continuous"];
    let mut nan_to_file = vec!["--unhit", "nan", "-o", s(&out_path), "--json"];
    nan_to_file.extend(continuous);
    let out = transfer(s(&mesh), s(&mesh), s(&map), s(&field), &nan_to_file);
    assert!(out.status.success(), "{}", stderr(&out));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["tgt_unreached"], 14);
    assert_eq!(summary["missing_rows"], 14);
    assert_eq!(summary["method"], "push_forward");
    let got = rows(&std::fs::read_to_string(&out_path).unwrap());
    assert_eq!(got.len(), 16);
    assert_eq!(got[0], vec![3.5], "mean of 0..8");
    assert_eq!(got[15], vec![11.5], "mean of 8..16");
    assert!(got[1..15].iter().all(|r| r[0].is_nan()));
    // Nearest reached vertex along the edges: the grid's corner 0 is (0, 0),
    // corner 15 is (3, 3); vertex 1 = (1, 0) is nearer 0, vertex 14 nearer 15.
    let out = transfer(s(&mesh), s(&mesh), s(&map), s(&field), &continuous);
    assert!(out.status.success(), "{}", stderr(&out));
    let got = rows(&String::from_utf8_lossy(&out.stdout));
    assert!(got.iter().all(|r| r[0] == 3.5 || r[0] == 11.5));
    assert_eq!(got[1][0], 3.5);
    assert_eq!(got[4][0], 3.5);
    assert_eq!(got[14][0], 11.5);
    assert_eq!(got[11][0], 11.5);
}

#[test]
fn colour_files_read_back_with_the_expected_colours() {
    let dir = tempfile::tempdir().unwrap();
    let a = repo("fixtures/pair/creature_a.off");
    let b = repo("fixtures/pair/creature_b.off");
    let gt = repo("fixtures/pair/gt_a_to_b.txt");
    let mesh_a = fm_mesh::io::read_mesh(Path::new(&a)).unwrap();
    let mesh_b = fm_mesh::io::read_mesh(Path::new(&b)).unwrap();
    let n = mesh_a.n_vertices();
    let labels: Vec<i64> = mesh_a
        .vertices()
        .iter()
        .map(|p| i64::from(p[1] > 0.0))
        .collect();
    let field = write_tmp(&dir, "labels.txt", &lines(&labels));
    let out_path = dir.path().join("labels_b.txt");
    let colors = dir.path().join("coords");
    let out = transfer(
        &a,
        &b,
        &gt,
        s(&field),
        &["-o", s(&out_path), "--colors", s(&colors)],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let gt_map = read_ids(&gt);
    let (src_expected, tgt_expected) = pair_colors(&mesh_a, &mesh_b, &gt_map, None).unwrap();
    assert_eq!(src_expected, source_colors(&mesh_a));
    for (name, mesh, expected) in [
        ("src_colored.ply", &mesh_a, &src_expected),
        ("tgt_colored.ply", &mesh_b, &tgt_expected),
    ] {
        let (read, read_colors) = fm_mesh::io::read_mesh_with_colors(&colors.join(name)).unwrap();
        assert_eq!(read.n_vertices(), mesh.n_vertices(), "{name}");
        assert_eq!(read.faces(), mesh.faces(), "{name}");
        assert_eq!(read_colors.as_ref(), Some(expected), "{name}");
    }
    // Coloured by the field: each vertex shows the colour of its label.
    let by_field = dir.path().join("field");
    let out = transfer(
        &a,
        &b,
        &gt,
        s(&field),
        &[
            "-o",
            s(&out_path),
            "--colors",
            s(&by_field),
            "--color-by",
            "field",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let labels_b: Vec<Option<i64>> = std::fs::read_to_string(&out_path)
        .unwrap()
        .lines()
        .map(|l| Some(l.parse().unwrap()))
        .collect();
    assert_eq!(labels_b.len(), mesh_b.n_vertices());
    let (_, tgt_colors) =
        fm_mesh::io::read_mesh_with_colors(&by_field.join("tgt_colored.ply")).unwrap();
    assert_eq!(tgt_colors.unwrap(), label_colors(&labels_b));
    let (_, src_colors) =
        fm_mesh::io::read_mesh_with_colors(&by_field.join("src_colored.ply")).unwrap();
    assert_eq!(src_colors.unwrap().len(), n);
}

#[test]
fn bad_fields_exit_1_naming_file_and_line_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_tmp(&dir, "grid.off", &grid_off(None));
    let identity = write_tmp(&dir, "id.txt", &lines(&(0..16).collect::<Vec<_>>()));
    let out_path = dir.path().join("never.txt");
    let colors = dir.path().join("never_colors");
    let fifteen: String = (0..15).map(|i| format!("{i}\n")).collect();
    // The values 0..16 one a line, line `bad + 1` replaced by `text`.
    let with_bad_line = |bad: usize, text: &str| -> String {
        (0..16)
            .map(|i| {
                if i == bad {
                    format!("{text}\n")
                } else {
                    format!("{i}\n")
                }
            })
            .collect()
    };
    let ragged = with_bad_line(6, "1 2");
    let word = with_bad_line(9, "ten");
    let cases = [
        ("fifteen.txt", fifteen, vec!["fifteen.txt", "15 rows", "16"]),
        ("ragged.txt", ragged, vec!["ragged.txt:7"]),
        ("word.txt", word, vec!["word.txt:10", "ten"]),
    ];
    for (name, text, needles) in cases {
        let field = write_tmp(&dir, name, &text);
        let to_files = ["-o", s(&out_path), "--colors", s(&colors)];
        let out = transfer(s(&mesh), s(&mesh), s(&identity), s(&field), &to_files);
        assert_fails_naming(&out, 1, name, &needles);
        assert!(
            !out_path.exists() && !colors.exists(),
            "{name}: nothing is written"
        );
    }
    let floats = write_tmp(
        &dir,
        "floats.txt",
        &lines(&(0..16).map(|i| i as f64 + 0.5).collect::<Vec<_>>()),
    );
    let labels = ["--kind", "labels"];
    let out = transfer(s(&mesh), s(&mesh), s(&identity), s(&floats), &labels);
    assert_fails_naming(&out, 1, "floats.txt", &["floats.txt:1"]);
    // --json needs -o (usage error), and help has an example.
    let field = write_tmp(&dir, "ok.txt", &fifteen_plus_one());
    let out = transfer(s(&mesh), s(&mesh), s(&identity), s(&field), &["--json"]);
    assert_eq!(out.status.code(), Some(2));
    assert_help_mentions(&["transfer"], &["Example"]);
}

fn fifteen_plus_one() -> String {
    (0..16).map(|i| format!("{i}\n")).collect()
}
