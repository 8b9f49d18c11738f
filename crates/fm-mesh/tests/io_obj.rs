//! OBJ reading: the file's vertex order survives, all references forms and
//! groups are understood.

use fm_mesh::io::{parse_obj, write_mesh, MeshWithColors};
use fm_mesh::{MeshError, TriMesh};
use std::path::Path;

mod io_common;

fn obj(text: &str) -> Result<MeshWithColors, MeshError> {
    parse_obj(text.as_bytes(), Path::new("mesh.obj")).map(|f| (f.mesh, f.colors))
}

#[test]
fn vertex_order_and_unreferenced_vertices_are_kept() {
    // Faces use the vertices out of order and vertex 3 (1-based 4) is unused:
    // a renumbering reader would change the ids ground truth refers to.
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 9 9 9\nv 1 1 0\nf 5 3 2\nf 3 1 2\n";
    let (mesh, _) = obj(text).unwrap();
    assert_eq!(mesh.n_vertices(), 5);
    assert_eq!(mesh.vertices()[3], [9.0, 9.0, 9.0]);
    assert_eq!(mesh.faces(), &[[4, 2, 1], [2, 0, 1]]);
}

#[test]
fn slash_forms_and_relative_indices() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n\
                f 1/1/1 2/2/1 3/3/1\nf 2//1 4//1 3//1\nf -3/2 -1/1 -2/3\n";
    let (mesh, _) = obj(text).unwrap();
    assert_eq!(mesh.faces(), &[[0, 1, 2], [1, 3, 2], [1, 3, 2]]);
}

#[test]
fn objects_and_groups_merge_into_one_mesh() {
    let text = "o first\ng a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\ns 1\nf 1 2 3\n\
                o second\nv 5 0 0\nv 6 0 0\nv 5 1 0\ng b\nf 4 5 6\nl 1 4\np 2\n";
    let (mesh, _) = obj(text).unwrap();
    assert_eq!(mesh.n_vertices(), 6);
    assert_eq!(mesh.faces(), &[[0, 1, 2], [3, 4, 5]]);
}

#[test]
fn polygons_become_fans_continuations_and_comments() {
    let text = "# header\nv 0 0 0 # origin\nv 1 0 0\nv 1 1 0\nv 0 1 0 1.0\nf 1 2 \\\n 3 4\n";
    let (mesh, _) = obj(text).unwrap();
    assert_eq!(mesh.faces(), &[[0, 1, 2], [0, 2, 3]]);
    // The homogeneous weight is not a colour and not a coordinate.
    assert_eq!(mesh.vertices()[3], [0.0, 1.0, 0.0]);
}

#[test]
fn forward_references_are_checked_at_the_end() {
    let (mesh, _) = obj("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap();
    assert_eq!(mesh.faces(), &[[0, 1, 2]]);
    let err = obj("v 0 0 0\nf 1 2 4\nv 1 0 0\nv 0 1 0\n").unwrap_err();
    assert_eq!(
        err.to_string(),
        "mesh.obj:2: face 0: vertex 4 does not exist (the file defines 3 vertices; OBJ indices are 1-based)"
    );
}

#[test]
fn index_zero_and_too_negative_are_errors() {
    let zero = obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n").unwrap_err();
    assert!(matches!(zero, MeshError::Parse { line: 4, .. }), "{zero}");
    assert!(zero.to_string().contains("start at 1"));
    let back = obj("v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n").unwrap_err();
    assert!(matches!(back, MeshError::Parse { line: 3, .. }), "{back}");
    assert!(back.to_string().contains("-3"));
}

#[test]
fn vertex_colours_unit_interval_or_bytes() {
    let unit = "v 0 0 0 1 0 0\nv 1 0 0 0 0.5 0\nv 0 1 0 0 0 1\nf 1 2 3\n";
    assert_eq!(
        obj(unit).unwrap().1.unwrap(),
        vec![[255, 0, 0], [0, 128, 0], [0, 0, 255]]
    );
    let bytes = "v 0 0 0 255 0 0\nv 1 0 0 0 128 0\nv 0 1 0 0 0 7\nf 1 2 3\n";
    assert_eq!(
        obj(bytes).unwrap().1.unwrap(),
        vec![[255, 0, 0], [0, 128, 0], [0, 0, 7]]
    );
    // Colours on only some vertices are not a per-vertex colouring.
    let partial = "v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    assert!(obj(partial).unwrap().1.is_none());
}

/// Renumber the vertices in order of first use by the faces, the one order in
/// which tobj's single-index output coincides with the file's.
fn first_use_order(mesh: &TriMesh) -> TriMesh {
    let mut new_id = vec![usize::MAX; mesh.n_vertices()];
    let mut vertices = Vec::new();
    let faces = mesh
        .faces()
        .iter()
        .map(|f| {
            f.map(|v| {
                if new_id[v] == usize::MAX {
                    new_id[v] = vertices.len();
                    vertices.push(mesh.vertices()[v]);
                }
                new_id[v]
            })
        })
        .collect();
    TriMesh::new(vertices, faces).unwrap()
}

#[test]
fn agrees_with_tobj_where_tobj_keeps_the_order() {
    let mesh = first_use_order(&io_common::torus(6, 5));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("torus.obj");
    write_mesh(&path, &mesh, None).unwrap();
    let (ours, _) = fm_mesh::io::read_mesh_with_colors(&path).unwrap();
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ..Default::default()
    };
    let (models, _) = tobj::load_obj(&path, &options).unwrap();
    assert_eq!(models.len(), 1);
    let theirs = &models[0].mesh;
    let their_faces: Vec<[usize; 3]> = theirs
        .indices
        .chunks(3)
        .map(|t| [t[0] as usize, t[1] as usize, t[2] as usize])
        .collect();
    assert_eq!(ours.faces(), &their_faces[..]);
    assert_eq!(theirs.positions.len(), 3 * ours.n_vertices());
    for (p, q) in ours.vertices().iter().zip(theirs.positions.chunks(3)) {
        for axis in 0..3 {
            // tobj stores f32 unless its `use_f64` feature is on.
            assert_eq!(f64::from(p[axis] as f32), f64::from(q[axis]));
        }
    }
}
