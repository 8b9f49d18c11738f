//! PLY reading of files written by hand (not by our writer): both binary
//! byte orders, the property types and names other tools use.

use fm_mesh::io::{parse_ply, read_mesh_with_colors, MeshWithColors};
use fm_mesh::MeshError;
use std::path::Path;

fn ply(bytes: &[u8]) -> Result<MeshWithColors, MeshError> {
    parse_ply(bytes, Path::new("mesh.ply")).map(|f| (f.mesh, f.colors))
}

const SQUARE: [[f32; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [1.5, 0.0, 0.0],
    [1.5, 1.0, 0.25],
    [0.0, 1.0, -2.0],
];

#[test]
fn big_endian_float_coordinates_uchar_colours_uint_quad() {
    let mut bytes = b"ply\nformat binary_big_endian 1.0\ncomment by hand\nelement vertex 4\n\
property float x\nproperty float y\nproperty float z\nproperty float nx\n\
property uchar red\nproperty uchar green\nproperty uchar blue\n\
element face 1\nproperty list uchar uint vertex_indices\nend_header\n"
        .to_vec();
    for (i, p) in SQUARE.iter().enumerate() {
        for c in p {
            bytes.extend(c.to_be_bytes());
        }
        bytes.extend(7.5f32.to_be_bytes()); // nx, skipped
        bytes.extend([10 * i as u8, 200, 255 - i as u8]);
    }
    bytes.push(4);
    for v in [0u32, 1, 2, 3] {
        bytes.extend(v.to_be_bytes());
    }
    let (mesh, colors) = ply(&bytes).unwrap();
    let expected: Vec<[f64; 3]> = SQUARE.iter().map(|p| p.map(f64::from)).collect();
    assert_eq!(mesh.vertices(), &expected[..]);
    assert_eq!(mesh.faces(), &[[0, 1, 2], [0, 2, 3]]);
    assert_eq!(
        colors.unwrap(),
        vec![
            [0, 200, 255],
            [10, 200, 254],
            [20, 200, 253],
            [30, 200, 252]
        ]
    );
}

#[test]
fn little_endian_double_vertex_index_int_counts_and_extra_element() {
    let mut bytes = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\n\
property double x\nproperty double y\nproperty double z\n\
element face 1\nproperty list int int vertex_index\nproperty uchar flags\n\
element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n"
        .to_vec();
    let points = [[0.1f64, 0.2, 0.3], [1.0, 0.0, 0.0], [0.0, 1.0, 1e-300]];
    for p in &points {
        for c in p {
            bytes.extend(c.to_le_bytes());
        }
    }
    bytes.extend(3i32.to_le_bytes());
    for v in [2i32, 0, 1] {
        bytes.extend(v.to_le_bytes());
    }
    bytes.push(9); // flags
    bytes.extend(0i32.to_le_bytes());
    bytes.extend(1i32.to_le_bytes());
    let (mesh, colors) = ply(&bytes).unwrap();
    assert_eq!(mesh.vertices(), &points[..]);
    assert_eq!(mesh.faces(), &[[2, 0, 1]]);
    assert!(colors.is_none());
}

#[test]
fn ascii_with_comments_extra_properties_and_float_colours() {
    let text = "ply\nformat ascii 1.0\ncomment hello\nobj_info test\nelement vertex 3\n\
property float32 x\nproperty float32 y\nproperty float32 z\nproperty float red\nproperty float green\nproperty float blue\nproperty float quality\n\
element face 2\nproperty list uint8 int32 vertex_indices\nend_header\n\
0 0 0 1 0 0.5 3\n1 0 0 0 1 0 3\n0 1 0 0 0 1 3\n3 0 1 2\n3 2 1 0\n";
    let (mesh, colors) = ply(text.as_bytes()).unwrap();
    assert_eq!(mesh.vertices()[1], [1.0, 0.0, 0.0]);
    // Duplicate (reversed) faces are hard-but-valid input: kept.
    assert_eq!(mesh.faces(), &[[0, 1, 2], [2, 1, 0]]);
    assert_eq!(
        colors.unwrap(),
        vec![[255, 0, 128], [0, 255, 0], [0, 0, 255]]
    );
}

#[test]
fn ascii_element_errors_name_the_line() {
    let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 zero\n0 1 0\n3 0 1 2\n";
    let err = ply(text.as_bytes()).unwrap_err();
    assert!(matches!(err, MeshError::Parse { line: 11, .. }), "{err}");
    assert!(
        err.to_string().starts_with("mesh.ply:11: vertex 1:"),
        "{err}"
    );
}

#[test]
fn header_problems_are_explained() {
    let cases: [(&str, &str); 5] = [
        ("ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n3 0 1 2\n", "no 'element vertex'"),
        ("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n", "no scalar property 'z'"),
        ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar float vertex_indices\nend_header\n", "must be integers"),
        ("ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n", "vertices must come first"),
        ("ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement junk 4000000000\nend_header\n", "no properties"),
    ];
    for (text, needle) in cases {
        let message = ply(text.as_bytes()).unwrap_err().to_string();
        assert!(message.contains(needle), "{needle}: {message}");
        assert!(message.starts_with("mesh.ply"), "{message}");
    }
    let not_ply = ply(b"OFF\n3 1 0\n").unwrap_err().to_string();
    assert!(not_ply.contains("not a PLY file"), "{not_ply}");
    let bad_format = ply(b"ply\nformat ebcdic 1.0\nend_header\n").unwrap_err();
    assert!(
        matches!(bad_format, MeshError::Parse { line: 2, .. }),
        "{bad_format}"
    );
}

#[test]
fn errors_from_read_mesh_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.PLY");
    std::fs::write(&path, b"ply\nformat ascii 1.0\nend_header\n").unwrap();
    let message = read_mesh_with_colors(&path).unwrap_err().to_string();
    assert!(
        message.starts_with(&path.display().to_string()),
        "{message}"
    );
}
