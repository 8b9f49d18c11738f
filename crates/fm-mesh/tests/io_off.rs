//! OFF reading: the header variants, comments, colours and polygons found in
//! real files.

use fm_mesh::io::parse_off;
use fm_mesh::MeshError;
use std::path::Path;

fn off(text: &str) -> Result<fm_mesh::io::MeshWithColors, MeshError> {
    parse_off(text.as_bytes(), Path::new("mesh.off")).map(|f| (f.mesh, f.colors))
}

#[test]
fn comments_blank_lines_and_counts_on_the_header_line() {
    let text = "# made by hand\n\nOFF 4 2 0   # counts here\n\n0 0 0 # v0\n1 0 0\n# between\n0.5 1 0\n\n1 1 1\n3 0 1 2\n# a face comment\n3 1 3 2 # trailing\n";
    let (mesh, colors) = off(text).unwrap();
    assert_eq!(
        mesh.vertices(),
        &[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 1.0, 0.0],
            [1.0, 1.0, 1.0]
        ]
    );
    assert_eq!(mesh.faces(), &[[0, 1, 2], [1, 3, 2]]);
    assert!(colors.is_none());
}

#[test]
fn counts_on_a_later_line_and_edge_count_optional() {
    let text = "OFF\n# comment before counts\n\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    let (mesh, _) = off(text).unwrap();
    assert_eq!(mesh.n_vertices(), 3);
    assert_eq!(mesh.faces(), &[[0, 1, 2]]);
}

#[test]
fn counts_without_the_keyword() {
    let (mesh, _) = off("3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").unwrap();
    assert_eq!(mesh.n_faces(), 1);
}

#[test]
fn crlf_line_endings_and_latin1_comment() {
    let mut bytes =
        b"OFF\r\n# cr\xe9\xe9 par un outil\r\n3 1 0\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n"
            .to_vec();
    let mesh = parse_off(&bytes[..], Path::new("m.off")).unwrap().mesh;
    assert_eq!(mesh.vertices()[1], [1.0, 0.0, 0.0]);
    // Outside a comment the same byte is not text: a located error, no panic.
    bytes[4] = 0xe9;
    let err = parse_off(&bytes[..], Path::new("m.off")).unwrap_err();
    assert!(matches!(err, MeshError::Parse { line: 1, .. }), "{err}");
}

#[test]
fn coff_colours_are_bytes_or_unit_interval_values_scaled_to_bytes() {
    let cases = [
        // Bytes, with alpha.
        (
            "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 128 0 255\n0 1 0 1 2 3 0\n3 0 1 2\n",
            [[255, 0, 0], [0, 128, 0], [1, 2, 3]],
        ),
        // Unit interval: round(0.5 * 255) = 128, round(0.2 * 255) = 51,
        // round(0.4 * 255) = 102.
        (
            "COFF\n3 1 0\n0 0 0 1.0 0 0 1\n1 0 0 0 0.5 0 1\n0 1 0 0.2 0.4 1 1\n3 0 1 2\n",
            [[255, 0, 0], [0, 128, 0], [51, 102, 255]],
        ),
    ];
    for (text, expected) in cases {
        let (_, colors) = off(text).unwrap();
        assert_eq!(colors.unwrap(), expected, "{text}");
    }
}

#[test]
fn normals_are_skipped_and_colours_after_them_kept() {
    let text = "CNOFF\n3 1 0\n0 0 0  0 0 1  10 20 30\n1 0 0  0 0 1  40 50 60\n0 1 0  0 0 1  70 80 90\n3 0 1 2\n";
    let (mesh, colors) = off(text).unwrap();
    assert_eq!(mesh.vertices()[1], [1.0, 0.0, 0.0]);
    assert_eq!(colors.unwrap()[2], [70, 80, 90]);
    let (mesh, colors) =
        off("NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n").unwrap();
    assert_eq!(mesh.n_vertices(), 3);
    assert!(colors.is_none());
}

#[test]
fn polygons_become_triangle_fans_and_face_colours_are_ignored() {
    let text = "OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 2 0\n4 0 1 2 3 255 0 0\n5 0 1 2 4 3\n";
    let (mesh, _) = off(text).unwrap();
    assert_eq!(
        mesh.faces(),
        &[[0, 1, 2], [0, 2, 3], [0, 1, 2], [0, 2, 4], [0, 4, 3]]
    );
}

#[test]
fn unsupported_variants_are_named() {
    let binary = off("OFF BINARY\n3 1 0\n").unwrap_err().to_string();
    assert!(binary.contains("binary OFF is not supported"), "{binary}");
    let four_d = off("4OFF\n3 1 0\n").unwrap_err().to_string();
    assert!(four_d.contains("4-D"), "{four_d}");
    let n_d = off("nOFF\n3\n3 1 0\n").unwrap_err().to_string();
    assert!(n_d.contains("n-D"), "{n_d}");
    let other = off("PLY\n3 1 0\n").unwrap_err().to_string();
    assert_eq!(
        other,
        "mesh.off:1: expected an OFF header ('OFF', 'COFF', 'NOFF', ...), found 'PLY'"
    );
}
