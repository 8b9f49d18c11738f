//! Properties of edges, boundaries, manifoldness, components and adjacency.

use fm_mesh::primitives::{self, icosphere_flat_subdivided, tetrahedron, Diagonals};
use fm_mesh::topology::{
    boundary_curves, boundary_edges, boundary_loops, connected_components, duplicate_faces,
    edge_lengths, edges, euler_characteristic, mean_edge_length, non_manifold_edges,
    non_manifold_vertices, unreferenced_vertices, vertex_adjacency,
};
use fm_mesh::TriMesh;
use std::collections::HashSet;

fn cube() -> TriMesh {
    let v: Vec<[f64; 3]> = (0..8)
        .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
        .collect();
    // Quads (outward, counter-clockwise), each split in two.
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let f = quads
        .iter()
        .flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]])
        .collect();
    TriMesh::new(v, f).unwrap()
}

/// An n x n grid of vertices spaced 1 apart on `[0, n - 1]^2`, vertex
/// `i + n j` at `(i, j, 0)`, counter-clockwise faces.
fn grid(n: usize) -> TriMesh {
    let side = (n - 1) as f64;
    primitives::grid(n, n, [0.0; 2], [side; 2], Diagonals::Uniform).unwrap()
}

fn directed_face_edges(mesh: &TriMesh) -> HashSet<(usize, usize)> {
    mesh.faces()
        .iter()
        .flat_map(|f| (0..3).map(move |k| (f[k], f[(k + 1) % 3])))
        .collect()
}

/// Each consecutive pair (cyclically) of `lp` is a boundary edge, used once.
fn assert_is_boundary_loop(mesh: &TriMesh, lp: &[usize]) {
    let boundary: HashSet<[usize; 2]> = boundary_edges(mesh).into_iter().collect();
    let distinct: HashSet<usize> = lp.iter().copied().collect();
    assert_eq!(distinct.len(), lp.len(), "loop repeats a vertex: {lp:?}");
    for k in 0..lp.len() {
        let (a, b) = (lp[k], lp[(k + 1) % lp.len()]);
        assert!(
            boundary.contains(&[a.min(b), a.max(b)]),
            "{a}-{b} of loop {lp:?} is not a boundary edge"
        );
    }
}

#[test]
fn closed_surfaces_have_euler_characteristic_two_and_two_faces_per_edge() {
    let meshes = [
        tetrahedron(),
        cube(),
        icosphere_flat_subdivided(0).unwrap(),
        icosphere_flat_subdivided(1).unwrap(),
        icosphere_flat_subdivided(3).unwrap(),
    ];
    for mesh in &meshes {
        let e = edges(mesh);
        let chi = mesh.n_vertices() as i64 - e.len() as i64 + mesh.n_faces() as i64;
        assert_eq!(chi, 2);
        assert_eq!(euler_characteristic(mesh), 2);
        assert!(e.iter().all(|edge| edge.faces.len() == 2));
        assert!(boundary_loops(mesh).is_empty());
        assert!(boundary_edges(mesh).is_empty());
        assert!(non_manifold_edges(mesh).is_empty());
        assert!(non_manifold_vertices(mesh).is_empty());
        assert_eq!(connected_components(mesh).count, 1);
    }
}

#[test]
fn edges_are_sorted_unique_and_name_their_faces_and_opposite_vertices() {
    for mesh in [cube(), icosphere_flat_subdivided(2).unwrap(), grid(5)] {
        let e = edges(&mesh);
        for w in e.windows(2) {
            assert!(w[0].vertices < w[1].vertices, "edges not strictly sorted");
        }
        let mut sides = 0;
        for edge in &e {
            let [a, b] = edge.vertices;
            assert!(a < b);
            assert_eq!(edge.faces.len(), edge.opposite.len());
            assert!(edge.faces.windows(2).all(|w| w[0] < w[1]));
            for (&f, &o) in edge.faces.iter().zip(&edge.opposite) {
                let face = mesh.faces()[f];
                assert!(face.contains(&a) && face.contains(&b) && face.contains(&o));
                assert!(o != a && o != b);
            }
            sides += edge.faces.len();
        }
        // Every face has three edges, each listed exactly once.
        assert_eq!(sides, 3 * mesh.n_faces());
    }
}

#[test]
fn edge_lengths_of_the_unit_cube() {
    let mesh = cube();
    let e = edges(&mesh);
    assert_eq!(e.len(), 18);
    let lengths = edge_lengths(&mesh, &e);
    let sides = lengths.iter().filter(|&&l| (l - 1.0).abs() < 1e-15).count();
    let diagonals = lengths
        .iter()
        .filter(|&&l| (l - 2f64.sqrt()).abs() < 1e-15)
        .count();
    assert_eq!((sides, diagonals), (12, 6));
    let expected = (12.0 + 6.0 * 2f64.sqrt()) / 18.0;
    assert!((mean_edge_length(&mesh) - expected).abs() < 1e-15);
}

#[test]
fn single_triangle_has_one_loop_of_its_three_vertices_in_face_order() {
    // The face [0, 1, 2], and the same triangle with the face turned over.
    let mesh = fm_mesh::primitives::right_triangle();
    let flipped = TriMesh::new(mesh.vertices().to_vec(), vec![[0, 2, 1]]).unwrap();
    for (mesh, cycle) in [(&mesh, [0, 1, 2]), (&flipped, [0, 2, 1])] {
        let loops = boundary_loops(mesh);
        assert_eq!(loops.len(), 1);
        let lp = &loops[0];
        assert_eq!(lp.len(), 3);
        // Some rotation of the face's own cycle.
        let start = lp.iter().position(|&v| v == 0).unwrap();
        let rotated: Vec<usize> = (0..3).map(|k| lp[(start + k) % 3]).collect();
        assert_eq!(rotated, cycle);
    }
    assert_eq!(euler_characteristic(&mesh), 1);
}

#[test]
fn square_grid_has_one_ordered_loop_around_its_border() {
    for n in 2..=7 {
        let mesh = grid(n);
        let loops = boundary_loops(&mesh);
        assert_eq!(loops.len(), 1, "n = {n}");
        let lp = &loops[0];
        assert_eq!(lp.len(), 4 * (n - 1), "n = {n}");
        assert_is_boundary_loop(&mesh, lp);
        let on_border = |v: usize| {
            let (i, j) = (v / n, v % n);
            i == 0 || j == 0 || i == n - 1 || j == n - 1
        };
        assert!(lp.iter().all(|&v| on_border(v)));
        // The loop runs the way the faces traverse their boundary edges.
        let directed = directed_face_edges(&mesh);
        for k in 0..lp.len() {
            assert!(directed.contains(&(lp[k], lp[(k + 1) % lp.len()])));
        }
        assert_eq!(euler_characteristic(&mesh), 1);
        assert!(non_manifold_vertices(&mesh).is_empty());
        assert!(boundary_curves(&mesh).open_chains.is_empty());
    }
}

#[test]
fn three_faces_on_one_edge_make_one_non_manifold_edge() {
    // Two triangles sharing edge 0-1, and a third on the same edge.
    let mesh = fm_test_support::three_pages();
    assert_eq!(non_manifold_edges(&mesh), vec![[0, 1]]);
    let e = edges(&mesh);
    let nm: Vec<_> = e.iter().filter(|e| e.faces.len() > 2).collect();
    assert_eq!(nm.len(), 1);
    assert_eq!(nm[0].opposite, vec![2, 3, 4]);
    assert_eq!(non_manifold_vertices(&mesh), vec![0, 1]);
    // The boundary walk terminates and uses each of the 6 boundary edges once.
    let curves = boundary_curves(&mesh);
    let mut used: Vec<[usize; 2]> = Vec::new();
    for lp in &curves.loops {
        for k in 0..lp.len() {
            let (a, b) = (lp[k], lp[(k + 1) % lp.len()]);
            used.push([a.min(b), a.max(b)]);
        }
    }
    for ch in &curves.open_chains {
        for w in ch.windows(2) {
            used.push([w[0].min(w[1]), w[0].max(w[1])]);
        }
    }
    used.sort();
    assert_eq!(used, boundary_edges(&mesh));
    assert_eq!(used.len(), 6);
}

#[test]
fn bowtie_vertex_is_non_manifold_and_splits_two_loops() {
    // Two triangles touching only at vertex 2.
    let mesh = TriMesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 1.0, 0.0],
            [0.0, 2.0, 0.0],
            [1.0, 2.0, 0.0],
        ],
        vec![[0, 1, 2], [2, 4, 3]],
    )
    .unwrap();
    assert_eq!(non_manifold_vertices(&mesh), vec![2]);
    assert!(non_manifold_edges(&mesh).is_empty());
    let loops = boundary_loops(&mesh);
    assert_eq!(loops.len(), 2);
    for lp in &loops {
        assert_eq!(lp.len(), 3);
        assert!(lp.contains(&2));
        assert_is_boundary_loop(&mesh, lp);
    }
    assert_eq!(connected_components(&mesh).count, 1);
}

#[test]
fn many_fans_around_one_vertex_terminate_with_one_loop_each() {
    // k triangles sharing only vertex 0: a pathological boundary vertex.
    let k = 50;
    let mut v = vec![[0.0, 0.0, 0.0]];
    let mut f = Vec::new();
    for i in 0..k {
        let a = i as f64 * std::f64::consts::TAU / k as f64;
        let b = a + 0.5 * std::f64::consts::TAU / k as f64;
        v.push([a.cos(), a.sin(), 0.0]);
        v.push([b.cos(), b.sin(), 0.0]);
        f.push([0, 2 * i + 1, 2 * i + 2]);
    }
    let mesh = TriMesh::new(v, f).unwrap();
    let loops = boundary_loops(&mesh);
    assert_eq!(loops.len(), k);
    for lp in &loops {
        assert_eq!(lp.len(), 3);
        assert_is_boundary_loop(&mesh, lp);
    }
    assert_eq!(non_manifold_vertices(&mesh), vec![0]);
}

#[test]
fn two_disjoint_tetrahedra_are_two_components() {
    let a = tetrahedron();
    let (mut v, mut f) = a.clone().into_parts();
    let (v2, f2) = a.into_parts();
    v.extend(v2.iter().map(|p| [p[0] + 5.0, p[1], p[2]]));
    f.extend(f2.iter().map(|t| t.map(|i| i + 4)));
    let mesh = TriMesh::new(v, f).unwrap();
    let c = connected_components(&mesh);
    assert_eq!(c.count, 2);
    assert_eq!(c.vertex_label, vec![0, 0, 0, 0, 1, 1, 1, 1]);
    assert_eq!(c.face_label, vec![0, 0, 0, 0, 1, 1, 1, 1]);
    for (face, &label) in mesh.faces().iter().zip(&c.face_label) {
        assert!(face.iter().all(|&v| c.vertex_label[v] == label));
    }
    assert_eq!(euler_characteristic(&mesh), 4);
}

#[test]
fn unreferenced_vertex_is_detected_and_labelled_none() {
    let (mut v, mut f) = tetrahedron().into_parts();
    // Insert an unused vertex in the middle of the id range.
    v.insert(2, [9.0, 9.0, 9.0]);
    for t in &mut f {
        *t = t.map(|i| if i >= 2 { i + 1 } else { i });
    }
    let mesh = TriMesh::new(v, f).unwrap();
    assert_eq!(unreferenced_vertices(&mesh), vec![2]);
    let c = connected_components(&mesh);
    assert_eq!(c.count, 1);
    assert_eq!(c.vertex_label[2], usize::MAX);
    assert!(vertex_adjacency(&mesh)[2].is_empty());
    // The unused vertex is no part of the surface.
    assert_eq!(euler_characteristic(&mesh), 2);
}

#[test]
fn duplicate_face_is_detected_whatever_its_orientation() {
    let (v, mut f) = tetrahedron().into_parts();
    assert!(duplicate_faces(&TriMesh::new(v.clone(), f.clone()).unwrap()).is_empty());
    f.push([1, 0, 2]); // face 0 = [0, 2, 1], reversed
    f.push([3, 1, 0]); // face 1 = [0, 1, 3], rotated and reversed
    let mesh = TriMesh::new(v, f).unwrap();
    assert_eq!(duplicate_faces(&mesh), vec![4, 5]);
    // The doubled edges now carry more than two faces.
    assert!(!non_manifold_edges(&mesh).is_empty());
}

#[test]
fn adjacency_is_sorted_symmetric_and_matches_the_edges() {
    for mesh in [icosphere_flat_subdivided(2).unwrap(), grid(6), cube()] {
        let adj = vertex_adjacency(&mesh);
        assert_eq!(adj.len(), mesh.n_vertices());
        let e = edges(&mesh);
        assert_eq!(adj.iter().map(Vec::len).sum::<usize>(), 2 * e.len());
        for (v, list) in adj.iter().enumerate() {
            assert!(list.windows(2).all(|w| w[0] < w[1]));
            for &w in list {
                assert!(adj[w].binary_search(&v).is_ok());
            }
        }
        for edge in &e {
            let [a, b] = edge.vertices;
            assert!(adj[a].binary_search(&b).is_ok());
        }
    }
    // The 12 original icosahedron vertices keep valence 5, the rest have 6.
    let adj = vertex_adjacency(&icosphere_flat_subdivided(2).unwrap());
    assert!(adj[..12].iter().all(|l| l.len() == 5));
    assert!(adj[12..].iter().all(|l| l.len() == 6));
}
