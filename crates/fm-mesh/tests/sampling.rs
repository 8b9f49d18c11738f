//! Farthest-point sampling and radius-bounded distances against plain
//! Dijkstra on the same edge graph.

use fm_mesh::geodesic::{dijkstra, distances_within, farthest_point_sampling};
use fm_mesh::primitives::{self, icosphere, torus, Diagonals};
use fm_mesh::{MeshError, TriMesh};
use std::collections::HashSet;

fn grid(n: usize) -> TriMesh {
    primitives::grid(n, n, [-1.0; 2], [1.0; 2], Diagonals::Alternating).unwrap()
}

/// Two disjoint copies of a small grid (the second shifted far away).
fn two_islands() -> TriMesh {
    let a = grid(6);
    let n = a.n_vertices();
    let mut v = a.vertices().to_vec();
    v.extend(a.vertices().iter().map(|p| [p[0] + 10.0, p[1], p[2]]));
    let mut f = a.faces().to_vec();
    f.extend(a.faces().iter().map(|t| t.map(|i| i + n)));
    TriMesh::new(v, f).unwrap()
}

#[test]
fn distances_are_those_of_dijkstra_from_all_samples() {
    for mesh in [
        grid(20),
        icosphere(3).unwrap(),
        torus(24, 9, 1.0, 0.35).unwrap(),
    ] {
        let fps = farthest_point_sampling(&mesh, 40, &[]).unwrap();
        assert_eq!(fps.vertices.len(), 40);
        let distinct: HashSet<usize> = fps.vertices.iter().copied().collect();
        assert_eq!(distinct.len(), 40, "samples repeat");
        let expected = dijkstra(&mesh, &fps.vertices).unwrap();
        for (v, (&d, &e)) in fps.distance.iter().zip(&expected).enumerate() {
            assert!(
                (d - e).abs() <= 1e-12 * e.max(1.0),
                "vertex {v}: {d} vs {e}"
            );
        }
        let max = expected.iter().copied().fold(0.0, f64::max);
        assert!((fps.covering_radius - max).abs() <= 1e-12 * max);
        // Each vertex's cell is a sample at its distance.
        for v in 0..mesh.n_vertices() {
            let s = fps.vertices[fps.nearest[v]];
            let from_s = dijkstra(&mesh, &[s]).unwrap()[v];
            assert!((from_s - fps.distance[v]).abs() <= 1e-12 * from_s.max(1.0));
        }
    }
}

#[test]
fn each_sample_is_the_farthest_from_the_previous_ones() {
    let mesh = torus(20, 8, 1.0, 0.4).unwrap();
    let fps = farthest_point_sampling(&mesh, 12, &[]).unwrap();
    // The first is the vertex farthest from vertex 0.
    let from_0 = dijkstra(&mesh, &[0]).unwrap();
    let far = from_0.iter().copied().fold(0.0, f64::max);
    assert_eq!(from_0[fps.vertices[0]], far);
    for i in 1..fps.vertices.len() {
        let d = dijkstra(&mesh, &fps.vertices[..i]).unwrap();
        let max = d.iter().copied().fold(0.0, f64::max);
        assert_eq!(d[fps.vertices[i]], max, "sample {i}");
        // Ties go to the smallest id.
        let first = d.iter().position(|&x| x == max).unwrap();
        assert_eq!(fps.vertices[i], first, "sample {i}");
    }
}

#[test]
fn more_samples_cover_more_tightly_and_seeds_come_first() {
    let mesh = icosphere(3).unwrap();
    let radii: Vec<f64> = [5, 20, 80, 320]
        .iter()
        .map(|&m| {
            farthest_point_sampling(&mesh, m, &[])
                .unwrap()
                .covering_radius
        })
        .collect();
    assert!(radii.windows(2).all(|w| w[1] < w[0]), "{radii:?}");
    let seeded = farthest_point_sampling(&mesh, 10, &[7, 3, 7]).unwrap();
    assert_eq!(&seeded.vertices[..2], &[7, 3]);
    assert_eq!(seeded.vertices.len(), 10);
    // Asking for every vertex gives every vertex; more is clamped.
    let all = farthest_point_sampling(&mesh, mesh.n_vertices() + 5, &[]).unwrap();
    assert_eq!(all.vertices.len(), mesh.n_vertices());
    assert_eq!(all.covering_radius, 0.0);
}

#[test]
fn every_component_gets_a_sample() {
    let mesh = two_islands();
    let half = mesh.n_vertices() / 2;
    let fps = farthest_point_sampling(&mesh, 2, &[]).unwrap();
    let sides: HashSet<bool> = fps.vertices.iter().map(|&v| v < half).collect();
    assert_eq!(sides.len(), 2, "{:?}", fps.vertices);
    assert!(fps.covering_radius.is_finite());
    // One sample leaves the other island unreached.
    let one = farthest_point_sampling(&mesh, 1, &[0]).unwrap();
    assert_eq!(one.covering_radius, f64::INFINITY);
    assert_eq!(one.nearest[half], usize::MAX);
}

#[test]
fn local_distances_are_dijkstra_within_the_radius() {
    let mesh = grid(25);
    let sources = [0, 312, 624, 100];
    let radius = 0.37;
    let local = distances_within(&mesh, &sources, radius).unwrap();
    for (s, list) in sources.iter().zip(&local) {
        let full = dijkstra(&mesh, &[*s]).unwrap();
        let expected: HashSet<usize> = (0..mesh.n_vertices())
            .filter(|&v| full[v] <= radius)
            .collect();
        let got: HashSet<usize> = list.iter().map(|p| p.0).collect();
        assert_eq!(got, expected, "source {s}");
        assert_eq!(list[0], (*s, 0.0));
        for &(v, d) in list {
            assert!((d - full[v]).abs() <= 1e-12, "source {s} vertex {v}");
        }
        assert!(list.windows(2).all(|w| w[0].1 <= w[1].1), "ascending");
    }
    // Radius 0: the source alone.
    let zero = distances_within(&mesh, &[5], 0.0).unwrap();
    assert_eq!(zero, vec![vec![(5, 0.0)]]);
}

#[test]
fn bad_arguments_are_errors() {
    let mesh = grid(4);
    assert!(matches!(
        farthest_point_sampling(&mesh, 0, &[]),
        Err(MeshError::InvalidArgument(_))
    ));
    assert!(matches!(
        farthest_point_sampling(&mesh, 3, &[99]),
        Err(MeshError::VertexOutOfRange { .. })
    ));
    assert!(matches!(
        distances_within(&mesh, &[99], 1.0),
        Err(MeshError::VertexOutOfRange { .. })
    ));
    for radius in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            distances_within(&mesh, &[0], radius),
            Err(MeshError::InvalidArgument(_))
        ));
    }
}
