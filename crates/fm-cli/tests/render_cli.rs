//! `fm render` through the real binary: image size and layout, colours that
//! follow the map, and bad maps that exit 1 naming file and line, writing
//! nothing.

mod common;

use common::{assert_fails_naming, assert_help_mentions, fm, repo, s, stderr, write_tmp};
use fm_viz::read_png;
use std::process::Output;

/// Run `fm render SRC TGT --map MAP -o PNG` followed by `extra`.
fn render(src: &str, tgt: &str, map: &str, png: &str, extra: &[&str]) -> Output {
    let mut args = vec!["render", src, tgt, "--map", map, "-o", png];
    args.extend(extra);
    fm(&args)
}

/// A square of two triangles facing +z, with a bump so vertex colours differ.
const SQUARE: &str =
    "OFF\n5 4 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 0.2\n3 0 1 4\n3 1 2 4\n3 2 3 4\n3 3 0 4\n";

#[test]
fn the_identity_map_draws_two_identical_halves_and_a_wrong_map_does_not() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_tmp(&dir, "square.off", SQUARE);
    let identity = write_tmp(&dir, "id.txt", "0\n1\n2\n3\n4\n");
    let swapped = write_tmp(&dir, "swap.txt", "2\n3\n0\n1\n4\n");
    let png = dir.path().join("id.png");
    let size = ["--size", "200x100"];
    let out = render(s(&mesh), s(&mesh), s(&identity), s(&png), &size);
    assert!(out.status.success(), "{}", stderr(&out));
    let image = read_png(&png).unwrap();
    assert_eq!((image.width(), image.height()), (200, 100));
    let mut painted = 0;
    for y in 0..100 {
        for x in 0..100 {
            let (left, right) = (image.get(x, y).unwrap(), image.get(x + 100, y).unwrap());
            assert_eq!(left, right, "pixel ({x}, {y})");
            painted += usize::from(left != [255, 255, 255]);
        }
    }
    assert!(
        painted > 2000,
        "the square fills much of its cell: {painted}"
    );
    assert_eq!(
        image.get(0, 0),
        Some([255, 255, 255]),
        "background is white"
    );

    let png_swapped = dir.path().join("swap.png");
    let out = render(s(&mesh), s(&mesh), s(&swapped), s(&png_swapped), &size);
    assert!(out.status.success(), "{}", stderr(&out));
    let image = read_png(&png_swapped).unwrap();
    let differing = (0..100)
        .flat_map(|y| (0..100).map(move |x| (x, y)))
        .filter(|&(x, y)| image.get(x, y) != image.get(x + 100, y))
        .count();
    assert!(
        differing > 1000,
        "a rotated map must change the target's colours: {differing}"
    );
}

#[test]
fn unreached_target_vertices_are_counted_and_grey() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_tmp(&dir, "square.off", SQUARE);
    // Everything goes to vertex 0: targets 1..=4 are reached by nothing.
    let collapse = write_tmp(&dir, "collapse.txt", "0\n0\n0\n0\n0\n");
    let png = dir.path().join("c.png");
    let small = ["--json", "--size", "120x60"];
    let out = render(s(&mesh), s(&mesh), s(&collapse), s(&png), &small);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["tgt_unreached"], 4);
    assert_eq!(v["views"], serde_json::json!(["front"]));
    assert_eq!(v["width"], 120);
    // The target's triangle (1, 2, 4) has only unreached vertices: grey,
    // shaded, r = g = b. The cell is 60 x 60, the unit square spans pixels
    // 3..57; (0.85, 0.5) lies in that triangle.
    let image = read_png(&png).unwrap();
    let grey = image.get(60 + 3 + 46, 57 - 27).unwrap();
    assert!(
        grey[0] == grey[1] && grey[1] == grey[2] && grey[0] < 200 && grey[0] > 60,
        "{grey:?}"
    );
    // The same spot on the source is coloured by position (not grey).
    let src = image.get(3 + 46, 57 - 27).unwrap();
    assert!(src[0] != src[2], "{src:?}");
    // With a map back that is the identity, nothing is unreached.
    let identity = write_tmp(&dir, "id.txt", "0\n1\n2\n3\n4\n");
    let back = ["--map-back", s(&identity), "--json"];
    let out = render(s(&mesh), s(&mesh), s(&collapse), s(&png), &back);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["tgt_unreached"], 0);
}

#[test]
fn views_and_size_set_the_grid() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("grid.png");
    let out = render(
        &repo("fixtures/pair/creature_a.off"),
        &repo("fixtures/pair/creature_b.off"),
        &repo("fixtures/pair/gt_a_to_b.txt"),
        s(&png),
        &["--views", "front,back,30:45", "--size", "300x450"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let image = read_png(&png).unwrap();
    assert_eq!((image.width(), image.height()), (300, 450));
    // Each of the 3 x 2 cells shows a mesh at its centre and white corners.
    for row in 0..3 {
        for col in 0..2 {
            let (x0, y0) = (col * 150, row * 150);
            assert_ne!(
                image.get(x0 + 75, y0 + 75),
                Some([255, 255, 255]),
                "cell ({row}, {col})"
            );
            assert_eq!(
                image.get(x0, y0),
                Some([255, 255, 255]),
                "cell ({row}, {col}) corner"
            );
        }
    }
}

#[test]
fn bad_maps_exit_1_naming_file_and_line_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_tmp(&dir, "square.off", SQUARE);
    let png = dir.path().join("never.png");
    let cases = [
        ("short.txt", "0\n1\n2\n", vec!["short.txt", "3"]),
        ("range.txt", "0\n1\n5\n3\n4\n", vec!["range.txt:3", "5"]),
        (
            "word.txt",
            "0\n1\n2\nthree\n4\n",
            vec!["word.txt:4", "three"],
        ),
    ];
    for (name, text, needles) in cases {
        let map = write_tmp(&dir, name, text);
        let out = render(s(&mesh), s(&mesh), s(&map), s(&png), &[]);
        assert_fails_naming(&out, 1, name, &needles);
        assert!(!png.exists(), "{name}: nothing is written");
    }
    // A bad map back is checked too.
    let good = write_tmp(&dir, "good.txt", "0\n1\n2\n3\n4\n");
    let bad_back = write_tmp(&dir, "back.txt", "0\n1\n2\n3\n9\n");
    let back = ["--map-back", s(&bad_back)];
    let out = render(s(&mesh), s(&mesh), s(&good), s(&png), &back);
    assert_fails_naming(&out, 1, "bad map back", &["back.txt:5"]);
    assert!(!png.exists());
}

#[test]
fn usage_errors_exit_2_and_help_has_an_example() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_tmp(&dir, "square.off", SQUARE);
    let map = write_tmp(&dir, "id.txt", "0\n1\n2\n3\n4\n");
    let png = dir.path().join("x.png");
    for extra in [
        ["--views", "sideways"],
        ["--size", "0x10"],
        ["--size", "big"],
    ] {
        let out = render(s(&mesh), s(&mesh), s(&map), s(&png), &extra);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {}", stderr(&out));
    }
    assert_eq!(
        fm(&["render", s(&mesh), s(&mesh), "-o", s(&png)])
            .status
            .code(),
        Some(2)
    );
    assert!(!png.exists());
    assert_help_mentions(&["render"], &["Example", "fm render", "grey"]);
}
