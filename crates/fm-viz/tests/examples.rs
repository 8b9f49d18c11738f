//! The crate's example runs its own code here (the example file is compiled
//! in as a module): on the bundled pair with no arguments, and on a
//! renumbered copy of a mesh, whose true map is known.

#[allow(dead_code)]
#[path = "../examples/transfer_texture.rs"]
mod transfer_texture;

use fm_mesh::io::{read_mesh_with_colors, write_mesh};
use fm_mesh::primitives::torus;
use fm_mesh::TriMesh;
use std::path::Path;

/// The renumbering `i -> (7 i + 3) mod n`, a bijection of 0..n when 7 does
/// not divide n.
fn stride_permutation(n: usize) -> Vec<usize> {
    assert_ne!(n % 7, 0, "7 must not divide {n}");
    (0..n).map(|i| (7 * i + 3) % n).collect()
}

/// Writes `mesh`, its copy with vertex `i` renumbered `perm[i]` and `perm`
/// itself (the true source-to-target map) into `dir`; their paths.
fn renumbered_pair(dir: &Path, mesh: &TriMesh, perm: &[usize]) -> [String; 3] {
    let mut vertices = vec![[0.0; 3]; mesh.n_vertices()];
    for (old, &new) in perm.iter().enumerate() {
        vertices[new] = mesh.vertices()[old];
    }
    let faces = mesh.faces().iter().map(|f| f.map(|i| perm[i])).collect();
    let copy = TriMesh::new(vertices, faces).unwrap();
    let paths = ["a.off", "b.off", "map_12.txt"].map(|f| dir.join(f));
    write_mesh(&paths[0], mesh, None).unwrap();
    write_mesh(&paths[1], &copy, None).unwrap();
    let ids: String = perm.iter().map(|i| format!("{i}\n")).collect();
    std::fs::write(&paths[2], ids).unwrap();
    paths.map(|p| p.to_str().unwrap().to_string())
}

/// Along a bijection the texture moves exactly: the target vertex a source
/// vertex maps to gets its very colour, and the files read back.
#[test]
fn transfer_texture_moves_the_colours_exactly_along_a_permutation() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = torus(16, 8, 1.0, 0.4).unwrap();
    let perm = stride_permutation(mesh.n_vertices());
    let [a, b, map_12] = renumbered_pair(dir.path(), &mesh, &perm);
    let out = dir.path().join("out").to_str().unwrap().to_string();
    let (src_ply, tgt_ply) = transfer_texture::run(&[out, a, b, map_12]).unwrap();
    let (src_read, src_colors) = read_mesh_with_colors(&src_ply).unwrap();
    let (tgt_read, tgt_colors) = read_mesh_with_colors(&tgt_ply).unwrap();
    let (src_colors, tgt_colors) = (src_colors.unwrap(), tgt_colors.unwrap());
    assert_eq!(src_read.n_vertices(), mesh.n_vertices());
    assert_eq!(tgt_read.n_vertices(), mesh.n_vertices());
    for (i, &j) in perm.iter().enumerate() {
        assert_eq!(src_colors[i], tgt_colors[j], "source vertex {i}");
    }
    // The checkerboard and the UV gradient both show: many distinct colours.
    let distinct: std::collections::HashSet<[u8; 3]> = src_colors.iter().copied().collect();
    assert!(distinct.len() > 20, "{} colours", distinct.len());
}

#[test]
fn transfer_texture_runs_on_the_bundled_pair() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap().to_string();
    let (src_ply, tgt_ply) = transfer_texture::run(&[out]).unwrap();
    let (tgt, colors) = read_mesh_with_colors(&tgt_ply).unwrap();
    assert_eq!(colors.unwrap().len(), tgt.n_vertices());
    assert!(src_ply.exists());
}

/// The UV plane is the one of the two longest bounding-box sides.
#[test]
fn planar_uv_uses_the_two_longest_sides() {
    let mesh = torus(12, 6, 1.0, 0.3).unwrap();
    let rotated: Vec<[f64; 3]> = mesh.vertices().iter().map(|p| [p[2], p[0], p[1]]).collect();
    let rotated = TriMesh::new(rotated, mesh.faces().to_vec()).unwrap();
    let uv = transfer_texture::planar_uv(&rotated);
    for (row, p) in uv.rows().into_iter().zip(mesh.vertices()) {
        let (u, v) = (row[0], row[1]);
        assert!(
            (u == p[0] && v == p[1]) || (u == p[1] && v == p[0]),
            "{u} {v} vs {p:?}"
        );
    }
}
