//! Field transfer along maps: pull-back along p2p_21, push-forward along
//! p2p_12 (mean / majority vote, holes filled from the nearest hit vertex).

use fm_mesh::primitives::{self, Diagonals};
use fm_mesh::TriMesh;
use fm_test_support::permutation;
use fm_viz::transfer::{
    hit_mask, nearest_hit, push_field, push_labels, transfer_field, transfer_field_masked,
    transfer_labels, Unhit,
};
use fm_viz::VizError;
use ndarray::{array, Array2};

/// An n x n unit grid in the plane, vertex `i + n j` at `(i, j, 0)`,
/// 2 (n-1)^2 triangles.
fn grid(n: usize) -> TriMesh {
    let side = (n - 1) as f64;
    primitives::grid(n, n, [0.0; 2], [side; 2], Diagonals::Uniform).unwrap()
}

fn field(n: usize, d: usize) -> Array2<f64> {
    Array2::from_shape_fn((n, d), |(i, k)| {
        (i as f64 * 1.7 + k as f64 * 0.3).sin() * 10.0
    })
}

#[test]
fn identity_map_returns_the_field() {
    let f = field(30, 3);
    let identity: Vec<usize> = (0..30).collect();
    assert_eq!(transfer_field(f.view(), &identity).unwrap(), f);
    let mesh = grid(6);
    let f = field(36, 2);
    let identity: Vec<usize> = (0..36).collect();
    assert_eq!(
        push_field(f.view(), &identity, &mesh, Unhit::Missing).unwrap(),
        f
    );
    let labels: Vec<i64> = (0..36).map(|i| i % 5 - 2).collect();
    assert_eq!(transfer_labels(&labels, &identity).unwrap(), labels);
    let pushed = push_labels(&labels, &identity, &mesh, Unhit::Missing).unwrap();
    assert_eq!(pushed, labels.iter().map(|&l| Some(l)).collect::<Vec<_>>());
}

#[test]
fn permutation_map_permutes_the_field() {
    let n = 49;
    let f = field(n, 2);
    let perm = permutation(n, 7);
    // Pull-back: target j takes source perm[j].
    let pulled = transfer_field(f.view(), &perm).unwrap();
    for (j, &i) in perm.iter().enumerate() {
        assert_eq!(pulled.row(j), f.row(i));
    }
    // Push-forward along p2p_12 = perm: source i lands on target perm[i].
    let mesh = grid(7);
    let pushed = push_field(f.view(), &perm, &mesh, Unhit::NearestHit).unwrap();
    for (i, &j) in perm.iter().enumerate() {
        assert_eq!(pushed.row(j), f.row(i));
    }
    // Pushing along a bijection is pulling along its inverse.
    let mut inverse = vec![0; n];
    for (i, &j) in perm.iter().enumerate() {
        inverse[j] = i;
    }
    assert_eq!(pushed, transfer_field(f.view(), &inverse).unwrap());
    let labels: Vec<i64> = (0..n as i64).map(|i| i * 3 - 40).collect();
    let pushed = push_labels(&labels, &perm, &mesh, Unhit::Missing).unwrap();
    let pulled = transfer_labels(&labels, &inverse).unwrap();
    assert_eq!(pushed, pulled.into_iter().map(Some).collect::<Vec<_>>());
}

#[test]
fn masked_pull_back_leaves_unmatched_rows_nan() {
    let f = array![[1.0, 2.0], [3.0, 4.0]];
    let out = transfer_field_masked(f.view(), &[Some(1), None, Some(0)]).unwrap();
    assert_eq!(out.row(0), f.row(1));
    assert!(out.row(1).iter().all(|v| v.is_nan()));
    assert_eq!(out.row(2), f.row(0));
    assert!(matches!(
        transfer_field_masked(f.view(), &[Some(2)]),
        Err(VizError::IndexOutOfRange {
            entry: 0,
            index: 2,
            ..
        })
    ));
}

#[test]
fn push_averages_continuous_values_and_votes_labels() {
    let mesh = grid(2); // 4 vertices
    let f = array![[1.0], [2.0], [6.0], [10.0], [f64::NAN]];
    // Sources 0, 1, 2 -> target 3; 3 -> 0; 4 (NaN) -> 1; target 2 is a hole.
    let p2p_12 = [3, 3, 3, 0, 1];
    let out = push_field(f.view(), &p2p_12, &mesh, Unhit::Missing).unwrap();
    assert_eq!(out[[3, 0]], 3.0);
    assert_eq!(out[[0, 0]], 10.0);
    assert!(out[[1, 0]].is_nan(), "a NaN source value stays NaN");
    assert!(
        out[[2, 0]].is_nan(),
        "a hole is missing under Unhit::Missing"
    );
    let labels = [5, 2, 5, 7, 1];
    let out = push_labels(&labels, &p2p_12, &mesh, Unhit::Missing).unwrap();
    assert_eq!(out, vec![Some(7), Some(1), None, Some(5)]);
    // A tie goes to the smaller label.
    let out = push_labels(&[9, 4, 4, 9], &[0, 0, 0, 0], &mesh, Unhit::Missing).unwrap();
    assert_eq!(out[0], Some(4));
}

/// All-pairs shortest paths over the edge graph (Floyd-Warshall), for
/// small meshes only.
fn graph_distances(mesh: &TriMesh) -> Vec<Vec<f64>> {
    let n = mesh.n_vertices();
    let v = mesh.vertices();
    let mut d = vec![vec![f64::INFINITY; n]; n];
    for (i, row) in d.iter_mut().enumerate() {
        row[i] = 0.0;
    }
    for f in mesh.faces() {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            let l = ((v[a][0] - v[b][0]).powi(2)
                + (v[a][1] - v[b][1]).powi(2)
                + (v[a][2] - v[b][2]).powi(2))
            .sqrt();
            d[a][b] = d[a][b].min(l);
            d[b][a] = d[b][a].min(l);
        }
    }
    for k in 0..n {
        for i in 0..n {
            for j in 0..n {
                if d[i][k] + d[k][j] < d[i][j] {
                    d[i][j] = d[i][k] + d[k][j];
                }
            }
        }
    }
    d
}

#[test]
fn nearest_hit_is_the_closest_hit_vertex_along_the_edges() {
    let mesh = grid(8);
    let n = mesh.n_vertices();
    let hit: Vec<bool> = (0..n).map(|v| [3usize, 17, 40, 62].contains(&v)).collect();
    let nearest = nearest_hit(&mesh, &hit).unwrap();
    let d = graph_distances(&mesh);
    for v in 0..n {
        let s = nearest[v].expect("the grid is connected");
        assert!(hit[s]);
        let best = (0..n)
            .filter(|&h| hit[h])
            .map(|h| d[v][h])
            .fold(f64::INFINITY, f64::min);
        assert!(
            (d[v][s] - best).abs() < 1e-12,
            "vertex {v}: took {s} at {} but {best} exists",
            d[v][s]
        );
        if hit[v] {
            assert_eq!(s, v);
        }
    }
}

#[test]
fn holes_take_the_value_of_the_nearest_hit_vertex() {
    let mesh = grid(5); // a row is 5 vertices, ids j * 5 + i
    let n = mesh.n_vertices();
    // Every source vertex lands on target 0 or 24 (opposite corners).
    let p2p_12: Vec<usize> = (0..n).map(|i| if i % 5 < 2 { 0 } else { 24 }).collect();
    let f = Array2::from_shape_fn((n, 1), |(i, _)| if i % 5 < 2 { -1.0 } else { 1.0 });
    let out = push_field(f.view(), &p2p_12, &mesh, Unhit::NearestHit).unwrap();
    let d = graph_distances(&mesh);
    for j in 0..n {
        let value = out[[j, 0]];
        if (d[j][0] - d[j][24]).abs() < 1e-9 {
            // Equidistant (up to rounding along different paths): either.
            assert!(value == -1.0 || value == 1.0, "target vertex {j}: {value}");
        } else {
            let expected = if d[j][0] < d[j][24] { -1.0 } else { 1.0 };
            assert_eq!(value, expected, "target vertex {j}");
        }
    }
    let labels: Vec<i64> = (0..n).map(|i| if i % 5 < 2 { 3 } else { 8 }).collect();
    let out = push_labels(&labels, &p2p_12, &mesh, Unhit::NearestHit).unwrap();
    assert_eq!(out[1], Some(3));
    assert_eq!(out[23], Some(8));
}

#[test]
fn a_component_without_hits_stays_missing() {
    // Two separate triangles (the unit right triangle and a copy 5 along
    // x); only the first is hit.
    let (corners, face) = fm_mesh::primitives::right_triangle().into_parts();
    let shifted = corners.iter().map(|p| [p[0] + 5.0, p[1], p[2]]);
    let vertices = corners.iter().copied().chain(shifted).collect();
    let mesh = TriMesh::new(vertices, vec![face[0], face[0].map(|v| v + 3)]).unwrap();
    let hit = hit_mask(&[0, 0], 6).unwrap();
    let nearest = nearest_hit(&mesh, &hit).unwrap();
    assert_eq!(&nearest[..3], &[Some(0), Some(0), Some(0)]);
    assert_eq!(&nearest[3..], &[None, None, None]);
    let out = push_field(
        array![[2.0], [4.0]].view(),
        &[0, 0],
        &mesh,
        Unhit::NearestHit,
    )
    .unwrap();
    assert_eq!(out[[2, 0]], 3.0);
    assert!(out[[4, 0]].is_nan());
}

#[test]
fn bad_maps_are_typed_errors() {
    let mesh = grid(3);
    let f = field(9, 1);
    assert!(matches!(
        transfer_field(f.view(), &[0, 9]),
        Err(VizError::IndexOutOfRange {
            entry: 1,
            index: 9,
            n_vertices: 9,
            ..
        })
    ));
    assert!(matches!(
        push_field(f.view(), &[0; 8], &mesh, Unhit::Missing),
        Err(VizError::WrongLength {
            found: 8,
            expected: 9,
            ..
        })
    ));
    let mut p2p_12 = vec![0; 9];
    p2p_12[4] = 9;
    assert!(matches!(
        push_field(f.view(), &p2p_12, &mesh, Unhit::Missing),
        Err(VizError::IndexOutOfRange {
            entry: 4,
            index: 9,
            ..
        })
    ));
    assert!(push_labels(&[1; 9], &p2p_12, &mesh, Unhit::Missing).is_err());
    assert!(transfer_labels(&[1, 2], &[2]).is_err());
    assert!(nearest_hit(&mesh, &[true; 4]).is_err());
}
