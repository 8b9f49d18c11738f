//! Broken input gives a typed error naming the file, the line (text) and the
//! element; hard-but-valid input is read exactly as written.

mod io_common;

use fm_mesh::io::{
    parse_obj, parse_off, parse_ply, read_mesh, write_mesh, write_ply, MeshFile, MeshWithColors,
    PlyEncoding,
};
use fm_mesh::MeshError;
use std::path::Path;

fn off(text: &str) -> Result<MeshWithColors, MeshError> {
    parse_off(text.as_bytes(), Path::new("mesh.off")).map(|f| (f.mesh, f.colors))
}
fn obj(text: &str) -> Result<MeshWithColors, MeshError> {
    parse_obj(text.as_bytes(), Path::new("mesh.obj")).map(|f| (f.mesh, f.colors))
}
fn ply(bytes: &[u8]) -> Result<MeshWithColors, MeshError> {
    parse_ply(bytes, Path::new("mesh.ply")).map(|f| (f.mesh, f.colors))
}

const TRIANGLE_PLY_HEADER: &str = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";

/// The source error inside the AtLine / InFile location wrappers.
fn inner(error: &MeshError) -> &MeshError {
    match error {
        MeshError::AtLine { source, .. } | MeshError::InFile { source, .. } => source,
        other => other,
    }
}

/// A binary little-endian PLY of a small torus, and the offset where its
/// face records start.
fn binary_torus() -> (Vec<u8>, usize, usize) {
    let mesh = io_common::torus(5, 4);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.ply");
    write_ply(&path, &mesh, None, PlyEncoding::BinaryLittleEndian).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let header_end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    (bytes, header_end + 24 * mesh.n_vertices(), mesh.n_faces())
}

#[test]
fn truncated_vertices() {
    let err = off("OFF\n4 1 0\n0 0 0\n1 0 0\n").unwrap_err();
    assert!(
        matches!(err, MeshError::Truncated { line: Some(4), .. }),
        "{err:?}"
    );
    assert_eq!(
        err.to_string(),
        "mesh.off:4: truncated file: the header (line 2) declares 4 vertices, but the file ends after 2"
    );
    let ascii_ply = format!("{TRIANGLE_PLY_HEADER}0 0 0\n1 0 0\n");
    let err = ply(ascii_ply.as_bytes()).unwrap_err();
    assert!(matches!(err, MeshError::Truncated { .. }), "{err:?}");
}

#[test]
fn truncated_faces() {
    let err = off("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").unwrap_err();
    assert!(
        matches!(err, MeshError::Truncated { line: Some(6), .. }),
        "{err:?}"
    );
    assert!(err
        .to_string()
        .contains("declares 2 faces, but the file ends after 1"));
}

#[test]
fn binary_ply_truncated_mid_element() {
    let (bytes, faces_start, n_faces) = binary_torus();
    assert!(ply(&bytes).is_ok());
    // Inside the faces: enough bytes remain to pass the size check of the
    // header (1 byte per face list at least), so the decoder hits the end.
    let mid_face = faces_start + 13 * (n_faces / 2) + 6;
    let err = ply(&bytes[..mid_face]).unwrap_err();
    assert!(
        matches!(err, MeshError::Truncated { line: None, .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains("face elements"), "{err}");
    // Inside a vertex: caught by the size check before decoding.
    let err = ply(&bytes[..faces_start - 30]).unwrap_err();
    assert!(
        matches!(err, MeshError::Truncated { line: None, .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains("bytes follow"), "{err}");
}

#[test]
fn non_numeric_tokens() {
    let err = off("OFF\n3 1 0\n0 0 0\n1 abc 0\n0 1 0\n3 0 1 2\n").unwrap_err();
    assert_eq!(
        err.to_string(),
        "mesh.off:4: vertex 1: expected 3 coordinates, found 'abc'"
    );
    let err = off("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 one 2\n").unwrap_err();
    assert_eq!(
        err.to_string(),
        "mesh.off:6: face 0: expected a vertex index, found 'one'"
    );
    let err = off("OFF\nthree 1 0\n").unwrap_err();
    assert!(matches!(err, MeshError::Parse { line: 2, .. }), "{err:?}");
    let err = obj("v 0 0 0\nv 1 0 x\n").unwrap_err();
    assert_eq!(
        err.to_string(),
        "mesh.obj:2: vertex 1: expected 3 coordinates, found 'x'"
    );
    let err = obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 c\n").unwrap_err();
    assert!(matches!(err, MeshError::Parse { line: 4, .. }), "{err:?}");
    let err =
        ply(format!("{TRIANGLE_PLY_HEADER}0 0 0\n1 0 0\n0 1 0\n3 0 1 x\n").as_bytes()).unwrap_err();
    assert!(matches!(err, MeshError::Parse { line: 13, .. }), "{err:?}");
}

/// The error (under its file and line wrappers) names coordinate y of vertex 2.
fn y_of_vertex_2_is_not_finite(err: &MeshError) -> bool {
    matches!(
        inner(err),
        MeshError::NonFiniteCoordinate {
            vertex: 2,
            axis: 1,
            ..
        }
    )
}

#[test]
fn nan_and_infinite_coordinates() {
    for bad in ["nan", "inf", "-Infinity", "NaN"] {
        let err = off(&format!("OFF\n3 1 0\n0 0 0\n1 0 0\n0 {bad} 0\n3 0 1 2\n")).unwrap_err();
        assert!(matches!(err, MeshError::AtLine { line: 5, .. }), "{err:?}");
        assert!(y_of_vertex_2_is_not_finite(&err), "{err:?}");
        assert!(err.to_string().contains("finite"), "{err}");
    }
    let err = obj("v 0 0 0\nv 1 0 inf\nv 0 1 0\nf 1 2 3\n").unwrap_err();
    assert!(matches!(err, MeshError::AtLine { line: 2, .. }), "{err:?}");
    // Binary: no line, the vertex is named.
    let mut bytes = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
    for v in [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, f64::NAN, 0.0] {
        bytes.extend(f64::to_le_bytes(v));
    }
    bytes.push(3);
    for i in [0i32, 1, 2] {
        bytes.extend(i.to_le_bytes());
    }
    let err = ply(&bytes).unwrap_err();
    assert!(matches!(err, MeshError::InFile { .. }), "{err:?}");
    assert!(y_of_vertex_2_is_not_finite(&err), "{err:?}");
    assert!(err.to_string().starts_with("mesh.ply: vertex 2"), "{err}");
}

#[test]
fn face_index_out_of_range() {
    let err = off("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n").unwrap_err();
    assert!(matches!(err, MeshError::AtLine { line: 6, .. }), "{err:?}");
    assert!(matches!(
        inner(&err),
        MeshError::FaceIndexOutOfRange {
            face: 0,
            index: 3,
            n_vertices: 3
        }
    ));
    let err = obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n").unwrap_err();
    assert!(matches!(err, MeshError::Parse { line: 4, .. }), "{err:?}");
    let err = ply(format!("{TRIANGLE_PLY_HEADER}0 0 0\n1 0 0\n0 1 0\n3 0 1 99\n").as_bytes())
        .unwrap_err();
    assert!(matches!(err, MeshError::AtLine { line: 13, .. }), "{err:?}");
    assert!(matches!(
        inner(&err),
        MeshError::FaceIndexOutOfRange { index: 99, .. }
    ));
}

#[test]
fn negative_index() {
    let err = off("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n").unwrap_err();
    assert!(
        matches!(
            inner(&err),
            MeshError::FaceIndexOutOfRange { index: -1, .. }
        ),
        "{err:?}"
    );
    let err = ply(format!("{TRIANGLE_PLY_HEADER}0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n").as_bytes())
        .unwrap_err();
    assert!(
        matches!(
            inner(&err),
            MeshError::FaceIndexOutOfRange { index: -1, .. }
        ),
        "{err:?}"
    );
    // In OBJ negative ids are relative (valid); too far back is the error.
    assert!(obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n").is_ok());
    assert!(obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 -2 -1\n").is_err());
}

#[test]
fn empty_file() {
    let err = off("").unwrap_err();
    assert!(
        err.to_string().starts_with("mesh.off: the file is empty"),
        "{err}"
    );
    let err = off("\n# only a comment\n\n").unwrap_err();
    assert!(err.to_string().contains("empty"), "{err}");
    let err = obj("").unwrap_err();
    assert!(matches!(inner(&err), MeshError::NoVertices), "{err:?}");
    assert!(err.to_string().starts_with("mesh.obj:"), "{err}");
    let err = ply(b"").unwrap_err();
    assert!(err.to_string().contains("empty"), "{err}");
}

#[test]
fn header_only_zero_vertices() {
    let err = off("OFF\n0 0 0\n").unwrap_err();
    assert!(matches!(err, MeshError::InFile { .. }), "{err:?}");
    assert!(matches!(inner(&err), MeshError::NoVertices));
    let err = off("OFF\n").unwrap_err();
    assert!(matches!(err, MeshError::Truncated { .. }), "{err:?}");
    let err = ply(b"ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n").unwrap_err();
    assert!(matches!(inner(&err), MeshError::NoVertices), "{err:?}");
}

#[test]
fn no_faces_point_cloud() {
    let err = off("OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n").unwrap_err();
    assert!(matches!(inner(&err), MeshError::NoFaces), "{err:?}");
    assert!(err.to_string().contains("point cloud"));
    let err = obj("v 0 0 0\nv 1 0 0\n").unwrap_err();
    assert!(matches!(inner(&err), MeshError::NoFaces), "{err:?}");
    let err = ply(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n").unwrap_err();
    assert!(matches!(inner(&err), MeshError::NoFaces), "{err:?}");
}

#[test]
fn polygon_with_fewer_than_three_vertices() {
    for face in ["2 0 1", "1 0", "0"] {
        let err = off(&format!("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n{face}\n")).unwrap_err();
        assert!(matches!(err, MeshError::Parse { line: 6, .. }), "{err:?}");
        assert!(err.to_string().contains("at least 3"), "{err}");
    }
    let err = obj("v 0 0 0\nv 1 0 0\nf 1 2\n").unwrap_err();
    assert!(matches!(err, MeshError::Parse { line: 3, .. }), "{err:?}");
    let err =
        ply(format!("{TRIANGLE_PLY_HEADER}0 0 0\n1 0 0\n0 1 0\n2 0 1\n").as_bytes()).unwrap_err();
    assert!(err.to_string().contains("at least 3"), "{err}");
}

#[test]
fn face_declaring_more_vertices_than_listed() {
    let err = off("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n5 0 1 2\n").unwrap_err();
    assert_eq!(
        err.to_string(),
        "mesh.off:6: face 0: declares 5 vertices but lists only 3"
    );
}

/// A square 0 1 2 3 (two triangles) plus a collapsed face on each format's
/// line: the collapsed one is left out, recorded, and nothing else moves.
fn assert_square_with_one_dropped(file: &MeshFile, face: usize, line: Option<usize>) {
    assert_eq!(
        file.mesh.n_vertices(),
        5,
        "every vertex kept, ids unchanged"
    );
    assert_eq!(file.mesh.faces(), &[[0, 1, 2], [0, 2, 3]]);
    assert_eq!(file.dropped.n_triangles, 1);
    let first = file.dropped.first.expect("the dropped face is recorded");
    assert_eq!((first.face, first.line), (face, line));
    assert_eq!(first.corners, [1, 4, 4]);
    let warnings = file.warnings();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("1 face triangle(s) that use a vertex twice")
            && warnings[0].contains(&format!("face {face}")),
        "{warnings:?}"
    );
}

const SQUARE: [&str; 5] = ["0 0 0", "1 0 0", "1 1 0", "0 1 0", "2 2 0"];

#[test]
fn off_face_with_a_repeated_vertex_is_dropped_and_recorded() {
    let text = format!(
        "OFF\n5 3 0\n{}\n3 0 1 2\n3 1 4 4\n3 0 2 3\n",
        SQUARE.join("\n")
    );
    let file = parse_off(text.as_bytes(), Path::new("mesh.off")).unwrap();
    assert_square_with_one_dropped(&file, 1, Some(9));
}

#[test]
fn obj_face_with_a_repeated_vertex_is_dropped_and_recorded() {
    let vertices: String = SQUARE.iter().map(|v| format!("v {v}\n")).collect();
    // 1-based and negative references to the same vertex are the same vertex.
    let text = format!("{vertices}f 1 2 3\nf 2 5 -1\nf 1 3 4\n");
    let file = parse_obj(text.as_bytes(), Path::new("mesh.obj")).unwrap();
    assert_square_with_one_dropped(&file, 1, Some(7));
}

#[test]
fn ply_face_with_a_repeated_vertex_is_dropped_and_recorded() {
    let header = "element vertex 5\nproperty float x\nproperty float y\nproperty float z\nelement face 3\nproperty list uchar int vertex_indices\nend_header\n";
    let ascii = format!(
        "ply\nformat ascii 1.0\n{header}{}\n3 0 1 2\n3 1 4 4\n3 0 2 3\n",
        SQUARE.join("\n")
    );
    let file = parse_ply(ascii.as_bytes(), Path::new("mesh.ply")).unwrap();
    assert_square_with_one_dropped(&file, 1, Some(16));
    let mut binary = format!("ply\nformat binary_little_endian 1.0\n{header}").into_bytes();
    for v in SQUARE {
        for c in v.split(' ') {
            binary.extend(c.parse::<f32>().unwrap().to_le_bytes());
        }
    }
    for face in [[0i32, 1, 2], [1, 4, 4], [0, 2, 3]] {
        binary.push(3);
        face.iter().for_each(|i| binary.extend(i.to_le_bytes()));
    }
    let file = parse_ply(&binary, Path::new("mesh.ply")).unwrap();
    assert_square_with_one_dropped(&file, 1, None);
}

#[test]
fn polygon_fan_keeps_the_triangles_that_are_triangles() {
    // `4 0 1 1 2`: the fan (0 1 1), (0 1 2): the first is a segment, the
    // second the face the quad really is. `5 0 2 0 3 3`: nothing left of it.
    let text = "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 1 2\n5 0 2 0 3 3\n";
    let file = parse_off(text.as_bytes(), Path::new("mesh.off")).unwrap();
    assert_eq!(file.mesh.faces(), &[[0, 1, 2]]);
    assert_eq!(file.dropped.n_triangles, 4);
    assert_eq!(file.dropped.first.unwrap().corners, [0, 1, 1]);
}

#[test]
fn a_file_of_only_repeated_vertex_faces_is_a_clear_error() {
    let err = off("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 1\n3 2 2 2\n").unwrap_err();
    let message = err.to_string();
    assert!(
        message.contains("every face uses a vertex twice") && message.contains("line 6"),
        "{message}"
    );
}

#[test]
fn a_clean_file_has_no_warning() {
    let file = parse_off(
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n".as_bytes(),
        Path::new("mesh.off"),
    )
    .unwrap();
    assert_eq!(file.dropped, fm_mesh::io::DroppedFaces::default());
    assert!(file.warnings().is_empty());
}

#[test]
fn hard_but_valid_input_is_read_as_is() {
    // Vertex 4 unreferenced; face 1 duplicates face 0; face 2 has zero area
    // (collinear 0, 1, 5); edge 0-1 is shared by three faces (non-manifold).
    let vertices = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [7.0, 7.0, 7.0],
        [2.0, 0.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let faces = [[0, 1, 2], [0, 1, 2], [0, 1, 5], [1, 0, 3], [0, 1, 6]];
    let mesh = fm_mesh::TriMesh::new(vertices.to_vec(), faces.to_vec()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for name in ["hard.off", "hard.obj", "hard.ply"] {
        let path = dir.path().join(name);
        write_mesh(&path, &mesh, None).unwrap();
        let back = read_mesh(&path).unwrap();
        assert_eq!(back.vertices(), &vertices[..], "{name}");
        assert_eq!(back.faces(), &faces[..], "{name}");
    }
}

#[test]
fn unsupported_extension_and_missing_file() {
    let err = read_mesh(Path::new("shape.stl")).unwrap_err();
    assert!(
        matches!(err, MeshError::UnsupportedFormat { .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains(".off, .obj or .ply"));
    assert!(matches!(
        read_mesh(Path::new("no_extension")),
        Err(MeshError::UnsupportedFormat { .. })
    ));
    let err = read_mesh(Path::new("/nonexistent/dir/shape.off")).unwrap_err();
    assert!(matches!(err, MeshError::Io { .. }), "{err:?}");
    assert!(
        err.to_string().starts_with("/nonexistent/dir/shape.off: "),
        "{err}"
    );
}

#[test]
fn colour_count_must_match_vertices() {
    let mesh = io_common::torus(4, 3);
    let dir = tempfile::tempdir().unwrap();
    for name in ["c.off", "c.obj", "c.ply"] {
        let path = dir.path().join(name);
        let err = write_mesh(&path, &mesh, Some(&[[1, 2, 3]; 5])).unwrap_err();
        assert!(
            matches!(
                err,
                MeshError::ColorCountMismatch {
                    n_colors: 5,
                    n_vertices: 12
                }
            ),
            "{err:?}"
        );
        assert!(!path.exists());
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
