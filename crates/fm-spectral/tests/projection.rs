//! Projection onto triangles, against geometry and brute force.

use fm_mesh::primitives::{grid, Diagonals};
use fm_mesh::TriMesh;
use fm_spectral::knn::squared_distance;
use fm_spectral::maps::PrecisePointMap;
use fm_spectral::projection::{
    precise_map_from_embeddings, project_point_to_triangle, project_to_mesh, FaceSearch,
    PreciseOptions,
};
use fm_spectral::SpectralError;
use fm_test_support::Rng;
use ndarray::Array2;

/// A bumpy height-field grid of (m+1)^2 vertices over [0,1]^2, plus one
/// unreferenced vertex floating above it.
fn bumpy_grid(rng: &mut Rng, m: usize, with_loose_vertex: bool) -> TriMesh {
    let flat = grid(m + 1, m + 1, [0.0; 2], [1.0; 2], Diagonals::Uniform).unwrap();
    let (mut vertices, faces) = flat.into_parts();
    for p in &mut vertices {
        p[2] = 0.15 * (rng.uniform() - 0.5);
    }
    if with_loose_vertex {
        vertices.push([0.5, 0.5, 0.3]);
    }
    TriMesh::new(vertices, faces).unwrap()
}

fn point_of(map: &PrecisePointMap, j: usize, coords: &[Vec<f64>]) -> Vec<f64> {
    let d = coords[0].len();
    let mut p = vec![0.0; d];
    for k in 0..3 {
        for (pc, c) in p.iter_mut().zip(&coords[map.faces_vertices[j][k]]) {
            *pc += map.weights[j][k] * c;
        }
    }
    p
}

fn check_weights(map: &PrecisePointMap) {
    for w in &map.weights {
        assert!(w.iter().all(|&x| x >= 0.0), "{w:?}");
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{w:?}");
    }
}

/// The minimum over all faces of the point-triangle distance.
fn brute_force(point: &[f64], coords: &[Vec<f64>], faces: &[[usize; 3]]) -> f64 {
    faces
        .iter()
        .map(|&[a, b, c]| project_point_to_triangle(point, &coords[a], &coords[b], &coords[c]).1)
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn triangle_projection_is_orthogonal_inside_and_clamps_outside() {
    let (a, b, c) = ([0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]);
    // Above the interior: drop the z coordinate.
    let (w, d) = project_point_to_triangle(&[0.5, 0.25, 3.0], &a, &b, &c);
    assert!((d - 9.0).abs() < 1e-12);
    assert!((w[1] - 0.25).abs() < 1e-12 && (w[2] - 0.125).abs() < 1e-12);
    // Beyond the hypotenuse: clamps onto the edge bc at its closest point.
    let (w, d) = project_point_to_triangle(&[2.0, 2.0, 1.0], &a, &b, &c);
    assert!((w[0]).abs() < 1e-12 && (w[1] - 0.5).abs() < 1e-12 && (w[2] - 0.5).abs() < 1e-12);
    assert!((d - (2.0 + 1.0)).abs() < 1e-12);
    // Beyond a vertex: clamps onto it.
    let (w, d) = project_point_to_triangle(&[-1.0, -2.0, 0.5], &a, &b, &c);
    assert_eq!(w, [1.0, 0.0, 0.0]);
    assert!((d - 5.25).abs() < 1e-12);
    let (w, _) = project_point_to_triangle(&[3.0, -1.0, 0.0], &a, &b, &c);
    assert!((w[1] - 1.0).abs() < 1e-12);
    // A degenerate (collinear) triangle behaves as its longest segment.
    let (w, d) = project_point_to_triangle(&[1.0, 1.0, 0.0], &a, &[1.0, 0.0, 0.0], &b);
    assert!((d - 1.0).abs() < 1e-12);
    let x = w[1] * 1.0 + w[2] * 2.0;
    assert!((x - 1.0).abs() < 1e-12);
}

#[test]
fn triangle_projection_beats_dense_sampling_in_high_dimension() {
    let mut rng = Rng::new(1);
    for _ in 0..50 {
        let d = 1 + rng.below(9);
        let v: Vec<Vec<f64>> = (0..4)
            .map(|_| (0..d).map(|_| rng.uniform() * 2.0 - 1.0).collect())
            .collect();
        let (w, dist) = project_point_to_triangle(&v[3], &v[0], &v[1], &v[2]);
        assert!(w.iter().all(|&x| x >= 0.0) && (w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        let p: Vec<f64> = (0..d)
            .map(|k| w[0] * v[0][k] + w[1] * v[1][k] + w[2] * v[2][k])
            .collect();
        assert!((squared_distance(&p, &v[3]) - dist).abs() < 1e-12);
        let steps = 60;
        for i in 0..=steps {
            for j in 0..=(steps - i) {
                let (s, t) = (i as f64 / steps as f64, j as f64 / steps as f64);
                let q: Vec<f64> = (0..d)
                    .map(|k| (1.0 - s - t) * v[0][k] + s * v[1][k] + t * v[2][k])
                    .collect();
                assert!(dist <= squared_distance(&q, &v[3]) + 1e-12);
            }
        }
    }
}

#[test]
fn points_on_the_mesh_project_to_themselves() {
    let mut rng = Rng::new(2);
    let mesh = bumpy_grid(&mut rng, 12, false);
    let coords: Vec<Vec<f64>> = mesh.vertices().iter().map(|p| p.to_vec()).collect();
    let mut points = coords.clone();
    for _ in 0..200 {
        let [a, b, c] = mesh.faces()[rng.below(mesh.n_faces())];
        let (s, t) = (rng.uniform(), rng.uniform());
        let (s, t) = if s + t > 1.0 {
            (1.0 - s, 1.0 - t)
        } else {
            (s, t)
        };
        points.push(
            (0..3)
                .map(|k| (1.0 - s - t) * coords[a][k] + s * coords[b][k] + t * coords[c][k])
                .collect(),
        );
    }
    let flat: Vec<f64> = points.iter().flatten().copied().collect();
    let points_arr = Array2::from_shape_vec((points.len(), 3), flat).unwrap();
    let map = project_to_mesh(&mesh, points_arr.view()).unwrap();
    check_weights(&map);
    for (j, p) in points.iter().enumerate() {
        assert!(
            squared_distance(&point_of(&map, j, &coords), p) < 1e-24,
            "point {j}"
        );
    }
    // Vertices come back as (essentially) one-hot weights on themselves.
    for v in 0..mesh.n_vertices() {
        assert_eq!(map.to_vertex_map()[v], v);
    }
}

#[test]
fn random_queries_match_brute_force_over_all_triangles() {
    let mut rng = Rng::new(3);
    let mesh = bumpy_grid(&mut rng, 10, true);
    let coords: Vec<Vec<f64>> = mesh.vertices().iter().map(|p| p.to_vec()).collect();
    let n_q = 400;
    let queries = Array2::from_shape_fn((n_q, 3), |(j, k)| {
        // Include queries right next to the loose vertex (nearest vertex on no face).
        if j < 20 {
            [0.5, 0.5, 0.29][k] + 0.01 * rng.uniform()
        } else {
            rng.uniform() * 1.6 - 0.3
        }
    });
    let map = project_to_mesh(&mesh, queries.view()).unwrap();
    check_weights(&map);
    assert_eq!(map.n_rows(), n_q);
    for j in 0..n_q {
        let q = queries.row(j).to_vec();
        let got = squared_distance(&point_of(&map, j, &coords), &q);
        let expected = brute_force(&q, &coords, mesh.faces());
        assert!(
            (got - expected).abs() <= 1e-12 * (1.0 + expected),
            "query {j}: {got} vs {expected}"
        );
    }
}

#[test]
fn embedding_projection_exact_matches_brute_force() {
    let mut rng = Rng::new(4);
    let mesh = bumpy_grid(&mut rng, 8, false);
    let n1 = mesh.n_vertices();
    let mut ring_worse_total = 0;
    for d in [2usize, 3, 6, 40] {
        // A smooth embedding (the coordinates plus smooth functions), mildly noisy.
        let emb_1 = Array2::from_shape_fn((n1, d), |(v, k)| {
            let p = mesh.vertices()[v];
            ((k + 1) as f64 * p[0]).sin() + ((k as f64 + 0.5) * p[1]).cos() + 0.05 * rng.uniform()
        });
        let n2 = 150;
        let emb_2 = Array2::from_shape_fn((n2, d), |(_, _)| rng.uniform() * 2.0 - 0.5);
        let coords: Vec<Vec<f64>> = emb_1.rows().into_iter().map(|r| r.to_vec()).collect();
        let exact = precise_map_from_embeddings(
            emb_1.view(),
            mesh.faces(),
            emb_2.view(),
            None,
            &PreciseOptions::default(),
        )
        .unwrap();
        let ring = precise_map_from_embeddings(
            emb_1.view(),
            mesh.faces(),
            emb_2.view(),
            None,
            &PreciseOptions {
                search: FaceSearch::OneRing,
                ..Default::default()
            },
        )
        .unwrap();
        check_weights(&exact);
        check_weights(&ring);
        let mut ring_worse = 0;
        for j in 0..n2 {
            let q = emb_2.row(j).to_vec();
            let expected = brute_force(&q, &coords, mesh.faces());
            let got = squared_distance(&point_of(&exact, j, &coords), &q);
            assert!(
                (got - expected).abs() <= 1e-10 * (1.0 + expected),
                "d {d} row {j}: {got} vs {expected}"
            );
            let got_ring = squared_distance(&point_of(&ring, j, &coords), &q);
            assert!(got_ring >= expected - 1e-10 * (1.0 + expected));
            if got_ring > expected * (1.0 + 1e-9) + 1e-12 {
                ring_worse += 1;
            }
        }
        eprintln!("d = {d}: the one-ring search is worse on {ring_worse} of {n2} rows");
        ring_worse_total += ring_worse;
    }
    // The data make the one-ring heuristic miss: the exact search is tested.
    assert!(ring_worse_total > 0);
}

#[test]
fn embedding_rows_of_the_mesh_map_to_their_vertices() {
    let mut rng = Rng::new(5);
    let mesh = bumpy_grid(&mut rng, 6, false);
    let n1 = mesh.n_vertices();
    let emb_1 = Array2::from_shape_fn((n1, 5), |_| rng.uniform());
    let p2p: Vec<usize> = (0..n1).rev().collect();
    let emb_2 = Array2::from_shape_fn((n1, 5), |(j, k)| emb_1[[p2p[j], k]]);
    for search in [FaceSearch::Exact, FaceSearch::OneRing] {
        let map = precise_map_from_embeddings(
            emb_1.view(),
            mesh.faces(),
            emb_2.view(),
            Some(&p2p),
            &PreciseOptions {
                search,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(map.to_vertex_map(), p2p);
    }
}

#[test]
fn bad_input_is_a_typed_error() {
    let mut rng = Rng::new(6);
    let mesh = bumpy_grid(&mut rng, 3, false);
    let wrong = Array2::<f64>::zeros((4, 2));
    assert!(matches!(
        project_to_mesh(&mesh, wrong.view()),
        Err(SpectralError::ShapeMismatch(_))
    ));
    let mut nan = Array2::<f64>::zeros((4, 3));
    nan[[1, 2]] = f64::NAN;
    assert!(project_to_mesh(&mesh, nan.view()).is_err());
    let emb = Array2::<f64>::zeros((16, 4));
    assert!(matches!(
        precise_map_from_embeddings(
            emb.view(),
            &[[0, 1, 99]],
            emb.view(),
            None,
            &PreciseOptions::default()
        ),
        Err(SpectralError::IndexOutOfRange { index: 99, .. })
    ));
    assert!(precise_map_from_embeddings(
        emb.view(),
        &[],
        emb.view(),
        None,
        &PreciseOptions::default()
    )
    .is_err());
    assert!(matches!(
        precise_map_from_embeddings(
            emb.view(),
            mesh.faces(),
            emb.view(),
            Some(&[0; 3]),
            &PreciseOptions::default()
        ),
        Err(SpectralError::ShapeMismatch(_))
    ));
}
