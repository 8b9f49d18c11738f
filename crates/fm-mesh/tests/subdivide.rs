//! Midpoint subdivision: counts, topology, geometry and the original ids.

use fm_mesh::geometry::{face_areas, face_normals, total_area};
use fm_mesh::primitives::{grid, icosphere, torus, Diagonals};
use fm_mesh::subdivide::midpoint_subdivide;
use fm_mesh::topology::{
    boundary_loops, connected_components, edges, euler_characteristic, n_edges, non_manifold_edges,
};
use fm_mesh::{MeshError, TriMesh};

fn faust_r() -> TriMesh {
    fm_test_support::shared_mesh("data/faust_r/tr_reg_041.off")
}

/// Three triangles on the edge (0, 1) (non-manifold), and a separate one.
fn fan_and_island() -> TriMesh {
    let (mut v, mut f) = fm_test_support::three_pages().into_parts();
    v.extend([[5.0, 0.0, 0.0], [6.0, 0.0, 0.0], [5.0, 1.0, 0.0]]);
    f.push([5, 6, 7]);
    TriMesh::new(v, f).unwrap()
}

/// Each of [`test_meshes`] with its midpoint subdivision of `levels` levels:
/// `(name, mesh, fine)`.
fn subdivided_test_meshes(levels: usize) -> Vec<(&'static str, TriMesh, TriMesh)> {
    test_meshes()
        .into_iter()
        .map(|(name, mesh)| {
            let fine = midpoint_subdivide(&mesh, levels).unwrap();
            (name, mesh, fine)
        })
        .collect()
}

fn test_meshes() -> Vec<(&'static str, TriMesh)> {
    vec![
        ("icosphere", icosphere(2).unwrap()),
        ("torus", torus(12, 7, 1.0, 0.3).unwrap()),
        (
            "grid",
            grid(6, 4, [0.0, 0.0], [2.0, 1.0], Diagonals::Alternating).unwrap(),
        ),
        ("fan_and_island", fan_and_island()),
        ("faust_r", faust_r()),
    ]
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|d| (a[d] - b[d]).powi(2)).sum::<f64>().sqrt()
}

#[test]
fn one_level_adds_a_vertex_per_edge_and_four_faces_per_face() {
    for (name, mesh, fine) in subdivided_test_meshes(1) {
        assert_eq!(
            fine.n_vertices(),
            mesh.n_vertices() + n_edges(&mesh),
            "{name}"
        );
        assert_eq!(fine.n_faces(), 4 * mesh.n_faces(), "{name}");
        // Every old edge is split in two, and each face adds 3 inner edges.
        assert_eq!(
            n_edges(&fine),
            2 * n_edges(&mesh) + 3 * mesh.n_faces(),
            "{name}"
        );
    }
}

#[test]
fn topology_is_preserved() {
    for (name, mesh, fine) in subdivided_test_meshes(2) {
        assert_eq!(
            euler_characteristic(&fine),
            euler_characteristic(&mesh),
            "{name}"
        );
        assert_eq!(
            connected_components(&fine).count,
            connected_components(&mesh).count,
            "{name}"
        );
        let (loops, fine_loops) = (boundary_loops(&mesh), boundary_loops(&fine));
        assert_eq!(fine_loops.len(), loops.len(), "{name}");
        let total = |l: &[Vec<usize>]| l.iter().map(Vec::len).sum::<usize>();
        // Two levels: every boundary edge becomes four.
        assert_eq!(total(&fine_loops), 4 * total(&loops), "{name}");
        // A non-manifold edge becomes two non-manifold halves, sharing one midpoint.
        assert_eq!(
            non_manifold_edges(&fine).len(),
            4 * non_manifold_edges(&mesh).len(),
            "{name}"
        );
    }
}

#[test]
fn original_vertices_come_first_and_do_not_move() {
    for (name, mesh, fine) in subdivided_test_meshes(2) {
        assert_eq!(
            &fine.vertices()[..mesh.n_vertices()],
            mesh.vertices(),
            "{name}"
        );
    }
}

#[test]
fn new_vertices_are_the_midpoints_of_the_old_edges() {
    for (name, mesh, fine) in subdivided_test_meshes(1) {
        let v = mesh.vertices();
        let mut expected: Vec<[f64; 3]> = edges(&mesh)
            .iter()
            .map(|e| {
                let [a, b] = e.vertices;
                std::array::from_fn(|d| 0.5 * (v[a][d] + v[b][d]))
            })
            .collect();
        let mut got = fine.vertices()[mesh.n_vertices()..].to_vec();
        let key = |p: &[f64; 3]| p.map(f64::to_bits);
        expected.sort_by_key(key);
        got.sort_by_key(key);
        assert_eq!(got, expected, "{name}");
    }
}

#[test]
fn each_face_splits_into_four_quarters_of_the_same_orientation() {
    for (name, mesh, fine) in subdivided_test_meshes(1) {
        let (areas, fine_areas) = (face_areas(&mesh), face_areas(&fine));
        let (normals, fine_normals) = (face_normals(&mesh), face_normals(&fine));
        for (f, &area) in areas.iter().enumerate() {
            for child in 4 * f..4 * f + 4 {
                assert!(
                    (fine_areas[child] - area / 4.0).abs() <= 1e-12 * area.max(1e-300),
                    "{name}: face {f} child {child}: {} vs {}",
                    fine_areas[child],
                    area / 4.0
                );
                assert!(
                    dist(fine_normals[child], normals[f]) < 1e-9,
                    "{name}: face {f} child {child} flips or tilts its normal"
                );
            }
            // The corner children keep the parent's corners.
            for (corner, &parent_vertex) in mesh.faces()[f].iter().enumerate() {
                assert_eq!(fine.faces()[4 * f + corner][0], parent_vertex, "{name}");
            }
        }
        let (a, b) = (total_area(&mesh), total_area(&fine));
        assert!((a - b).abs() <= 1e-12 * a, "{name}: area {a} -> {b}");
    }
}

#[test]
fn levels_compose() {
    let mesh = torus(9, 5, 1.0, 0.4).unwrap();
    let twice = midpoint_subdivide(&midpoint_subdivide(&mesh, 1).unwrap(), 1).unwrap();
    assert_eq!(midpoint_subdivide(&mesh, 2).unwrap(), twice);
    assert_eq!(midpoint_subdivide(&mesh, 0).unwrap(), mesh);
}

#[test]
fn faust_r_grows_to_the_sizes_the_benches_use() {
    // A closed genus-0 surface: #V' = #V + 3 #F / 2 = 4 #V - 6.
    let mesh = faust_r();
    assert_eq!(euler_characteristic(&mesh), 2);
    let mut n = mesh.n_vertices();
    for levels in 1..=2 {
        n = 4 * n - 6;
        let fine = midpoint_subdivide(&mesh, levels).unwrap();
        assert_eq!(fine.n_vertices(), n, "levels {levels}");
    }
}

#[test]
fn too_many_levels_is_an_error_not_an_allocation() {
    for levels in [20, 64, usize::MAX] {
        match midpoint_subdivide(&icosphere(0).unwrap(), levels) {
            Err(MeshError::InvalidArgument(message)) => {
                assert!(message.contains("fewer levels"), "{message}")
            }
            other => panic!("{levels} levels: {other:?}"),
        }
    }
}
