//! Writing then reading gives back the same mesh (bit-identical coordinates,
//! same faces, same colours) in every format and encoding.

mod io_common;

use fm_mesh::io::{read_mesh, read_mesh_with_colors, write_mesh, write_ply, PlyEncoding};
use fm_mesh::TriMesh;
use io_common::{assert_same_mesh, colors, shared_data, torus};
use std::path::Path;

fn round_trip(mesh: &TriMesh, colors: Option<&[[u8; 3]]>, name: &str) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    write_mesh(&path, mesh, colors).unwrap();
    let (back, back_colors) = read_mesh_with_colors(&path).unwrap();
    assert_same_mesh(mesh, &back);
    assert_eq!(back_colors.as_deref(), colors, "{name}: colours");
}

fn round_trip_ply(mesh: &TriMesh, colors: Option<&[[u8; 3]]>, encoding: PlyEncoding) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mesh.ply");
    write_ply(&path, mesh, colors, encoding).unwrap();
    let (back, back_colors) = read_mesh_with_colors(&path).unwrap();
    assert_same_mesh(mesh, &back);
    assert_eq!(back_colors.as_deref(), colors, "{encoding:?}: colours");
}

#[test]
fn generated_mesh_round_trips_through_every_format() {
    let mesh = torus(9, 7);
    let rgb = colors(mesh.n_vertices());
    for name in ["mesh.off", "mesh.obj", "mesh.ply", "MESH.OFF"] {
        round_trip(&mesh, None, name);
        round_trip(&mesh, Some(&rgb), name);
    }
    for encoding in [
        PlyEncoding::Ascii,
        PlyEncoding::BinaryLittleEndian,
        PlyEncoding::BinaryBigEndian,
    ] {
        round_trip_ply(&mesh, None, encoding);
        round_trip_ply(&mesh, Some(&rgb), encoding);
    }
}

#[test]
fn default_ply_encoding_is_binary_little_endian() {
    let mesh = torus(4, 3);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.ply");
    write_mesh(&path, &mesh, None).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert!(bytes.starts_with(b"ply\nformat binary_little_endian 1.0\n"));
    // Header + 3 doubles per vertex + (1 + 3 x 4) bytes per face.
    let header_end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    assert_eq!(
        bytes.len() - header_end,
        mesh.n_vertices() * 24 + mesh.n_faces() * 13
    );
}

#[test]
fn real_faust_mesh_round_trips_through_every_format() {
    let original = read_mesh(&shared_data("faust_r/tr_reg_000.off")).unwrap();
    assert_eq!(original.n_vertices(), 4999);
    assert_eq!(original.n_faces(), 9994);
    for name in ["tr_reg_000.off", "tr_reg_000.obj", "tr_reg_000.ply"] {
        round_trip(&original, None, name);
    }
    round_trip_ply(&original, None, PlyEncoding::Ascii);
    round_trip_ply(&original, None, PlyEncoding::BinaryBigEndian);
}

#[test]
fn real_cat_mesh_reads_with_its_7207_vertices() {
    let path = shared_data("lion_cat/cat-00.off");
    let (mesh, colors) = read_mesh_with_colors(&path).unwrap();
    assert_eq!(mesh.n_vertices(), 7207);
    assert_eq!(mesh.n_faces(), 14410);
    assert!(colors.is_none());
    // The first vertex line of the file, parsed to the nearest f64.
    let first: Vec<f64> = [
        "1.3579000000000001e-02",
        "2.1537700000000001e-01",
        "-1.7089099999999999e-01",
    ]
    .iter()
    .map(|t| t.parse().unwrap())
    .collect();
    assert_eq!(mesh.vertices()[0].to_vec(), first);
}

#[test]
fn bundled_fixture_pair_reads() {
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/pair"));
    let a = read_mesh(&dir.join("creature_a.off")).unwrap();
    let b = read_mesh(&dir.join("creature_b.off")).unwrap();
    assert_eq!(a.n_vertices(), 2636);
    assert_eq!(b.n_vertices(), 2636);
    assert_eq!(a.n_faces(), b.n_faces());
}
