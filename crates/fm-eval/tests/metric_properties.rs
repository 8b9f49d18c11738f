//! Metrics on meshes where the answer is known in closed form: plane grids
//! (straight geodesics), a latitude-longitude sphere (great circles, exact
//! rotations), permuted copies of a mesh (exact ground truth through `.vts`
//! files), stretches (known singular values).

use fm_eval::metrics::{
    bijectivity, conformal_distortion, coverage, geodesic_errors, identity_dirichlet_energy, mean,
    smoothness_ratio,
};
use fm_eval::{report, GeodesicMethod, GroundTruth, MetricOptions};
use fm_mesh::primitives::{self, Diagonals};
use fm_mesh::TriMesh;
use fm_spectral::{Shape, ShapeOptions};
use std::f64::consts::PI;

/// An `n x n` vertex grid of spacing `h` in the xy plane, vertex `i + n j` at
/// `(i h, j h, 0)`, each square split along its diagonal.
fn grid(n: usize, h: f64) -> TriMesh {
    let side = (n - 1) as f64 * h;
    primitives::grid(n, n, [0.0; 2], [side; 2], Diagonals::Uniform).unwrap()
}

/// A latitude-longitude sphere of radius `r`: `n_lon` vertices on each of
/// `n_lat - 1` rings, plus the two poles. A rotation about z by `2 pi k /
/// n_lon` maps it onto itself; [`rotate_ids`] gives that vertex map.
fn uv_sphere(n_lon: usize, n_lat: usize, r: f64) -> TriMesh {
    let (vertices, faces) = primitives::uv_sphere(n_lon, n_lat).unwrap().into_parts();
    let vertices = vertices.into_iter().map(|p| p.map(|x| r * x)).collect();
    TriMesh::new(vertices, faces).unwrap()
}

/// The vertex map of the rotation by `steps` longitude steps about z.
fn rotate_ids(n_lon: usize, n_lat: usize, steps: usize) -> Vec<usize> {
    let n = 2 + n_lon * (n_lat - 1);
    (0..n)
        .map(|v| {
            if v == 0 || v == n - 1 {
                v
            } else {
                let (ring, k) = ((v - 1) / n_lon, (v - 1) % n_lon);
                1 + ring * n_lon + (k + steps) % n_lon
            }
        })
        .collect()
}

/// `mesh` with its vertices renumbered: new vertex `j` is old vertex
/// `perm[j]`. Returns the new mesh and `old_to_new` (the inverse of `perm`).
fn permuted(mesh: &TriMesh, perm: &[usize]) -> (TriMesh, Vec<usize>) {
    (
        fm_test_support::permuted(mesh, perm),
        fm_test_support::inverse_permutation(perm),
    )
}

fn heat() -> GeodesicMethod {
    GeodesicMethod::default()
}

#[test]
fn the_ground_truth_of_a_permuted_copy_scores_zero_and_full_coverage() {
    let a = uv_sphere(24, 12, 1.3);
    let perm = fm_test_support::permutation(a.n_vertices(), 7);
    let (b, old_to_new) = permuted(&a, &perm);
    let (src, tgt) = (
        Shape::new(a.clone(), &ShapeOptions::default()).unwrap(),
        Shape::new(b.clone(), &ShapeOptions::default()).unwrap(),
    );
    let gt = GroundTruth::from_map(&old_to_new, a.n_vertices(), b.n_vertices()).unwrap();
    for geodesics in [heat(), GeodesicMethod::Dijkstra] {
        let opts = MetricOptions {
            geodesics,
            ..MetricOptions::default()
        };
        let m = report::evaluate(&src, &tgt, &old_to_new, Some(&perm), &gt, &opts).unwrap();
        assert!(m.accuracy.abs() < 1e-9, "{m:?}");
        assert!(m.bijectivity.unwrap().abs() < 1e-9, "{m:?}");
        assert!((m.coverage - 100.0).abs() < 1e-9);
        assert!((m.smoothness_ratio - 1.0).abs() < 1e-9);
        assert!((m.conformal - 1.0).abs() < 1e-9);
        assert_eq!(m.conformal_collapsed_fraction, 0.0);
        assert_eq!(m.n_gt_points, a.n_vertices());
        // The curve of a perfect map is at 1 from the first threshold on.
        assert!(m.curve.unwrap().fraction.iter().all(|&f| f == 1.0));
    }
}

#[test]
fn a_shift_along_a_plane_grid_has_error_equal_to_the_shift() {
    let (n, h, shift) = (81, 0.05, 24);
    let mesh = grid(n, h);
    let shape = Shape::new(mesh.clone(), &ShapeOptions::default()).unwrap();
    let side = (n - 1) as f64 * h;
    // x -> x + shift * h along the x axis, where it stays on the grid.
    let p2p_12: Vec<usize> = (0..n * n)
        .map(|v| {
            let (i, j) = (v % n, v / n);
            (i + shift).min(n - 1) + n * j
        })
        .collect();
    // Ground truth: the identity, on interior points whose shifted image is
    // interior too (the heat method is least accurate near a boundary).
    let margin = 12;
    let pairs: Vec<(usize, usize)> = (0..n * n)
        .filter(|&v| {
            let (i, j) = (v % n, v / n);
            i >= margin && i + shift + margin < n && j >= margin && j + margin < n
        })
        .map(|v| (v, v))
        .collect();
    let expected = 100.0 * shift as f64 * h / side;
    let exact = geodesic_errors(&shape, &p2p_12, &pairs, &GeodesicMethod::Dijkstra).unwrap();
    for e in &exact {
        assert!((e - expected).abs() < 1e-9 * expected, "{e} vs {expected}");
    }
    // The heat method (t = h^2) reads 2-3% short here, as it does against
    // exact distances on any mesh of this resolution.
    let approx = geodesic_errors(&shape, &p2p_12, &pairs, &heat()).unwrap();
    for e in &approx {
        assert!(
            (e - expected).abs() < 0.05 * expected,
            "heat {e} vs {expected}"
        );
    }
    assert!((mean(&approx) - expected).abs() < 0.04 * expected);
    // The shift reaches exactly the columns i >= shift.
    let areas = shape.vertex_areas();
    let reached: f64 = (0..n * n)
        .filter(|v| v % n >= shift)
        .map(|v| areas[v])
        .sum();
    let expected_coverage = 100.0 * reached / shape.area();
    assert!((coverage(&shape, &p2p_12).unwrap() - expected_coverage).abs() < 1e-9);
    assert!(expected_coverage < 80.0);
}

#[test]
fn a_rotated_sphere_has_the_great_circle_error_at_every_point() {
    let (n_lon, n_lat, steps) = (48, 24, 12);
    let mesh = uv_sphere(n_lon, n_lat, 2.0);
    let shape = Shape::new(mesh.clone(), &ShapeOptions::default()).unwrap();
    let p2p_12 = rotate_ids(n_lon, n_lat, steps);
    let theta = 2.0 * PI * steps as f64 / n_lon as f64;
    let radius = 1.0 / (4.0 * PI).sqrt(); // after unit-area scaling (up to discretization)
    let pairs: Vec<(usize, usize)> = (0..mesh.n_vertices()).map(|v| (v, v)).collect();
    let errors = geodesic_errors(&shape, &p2p_12, &pairs, &heat()).unwrap();
    let points = shape.mesh().vertices();
    let r_mesh = (points[0][0].powi(2) + points[0][1].powi(2) + points[0][2].powi(2)).sqrt();
    assert!((r_mesh - radius).abs() < 0.02 * radius);
    // Away from the poles (where the latitude-longitude triangles are
    // slivers) every point is within the heat method's accuracy of its
    // great-circle distance; overall the mean is within 4% (it reads 2-3%
    // short at this resolution).
    let mut expected_all = Vec::new();
    for (v, e) in errors.iter().enumerate() {
        let (p, q) = (points[v], points[p2p_12[v]]);
        let cos = fm_mesh::vec3::dot(p, q) / (r_mesh * r_mesh);
        let expected = 100.0 * r_mesh * cos.clamp(-1.0, 1.0).acos();
        expected_all.push(expected);
        if p[2].abs() < 0.7 * r_mesh {
            assert!(
                (e - expected).abs() < 0.1 * expected,
                "vertex {v}: heat error {e} vs great circle {expected}"
            );
        }
    }
    let (ours, exact) = (mean(&errors), mean(&expected_all));
    assert!((ours - exact).abs() < 0.04 * exact, "{ours} vs {exact}");
    // On the equator ring the error is theta * R.
    let equator: Vec<usize> = (0..n_lon)
        .map(|k| 1 + (n_lat / 2 - 1) * n_lon + k)
        .collect();
    let on_equator = mean(&equator.iter().map(|&v| errors[v]).collect::<Vec<_>>());
    let expected = 100.0 * theta * r_mesh;
    assert!(
        (on_equator - expected).abs() < 0.05 * expected,
        "{on_equator} vs {expected}"
    );
    // A rotation is a bijection: the inverse rotation undoes it exactly.
    let back = rotate_ids(n_lon, n_lat, n_lon - steps);
    assert!(bijectivity(&shape, &p2p_12, &back, &heat()).unwrap().abs() < 1e-9);
    assert!(bijectivity(&shape, &p2p_12, &p2p_12, &heat()).unwrap() > 1.0);
}

#[test]
fn vts_composition_recovers_a_vertex_permutation() {
    let a = grid(9, 0.1);
    let perm = fm_test_support::permutation(a.n_vertices(), 11);
    let (b, old_to_new) = permuted(&a, &perm);
    // A template of 60 points on A (repeats allowed); B's file lists the
    // same points in B's numbering.
    let template: Vec<usize> = fm_test_support::permutation(a.n_vertices(), 5)
        .into_iter()
        .chain(0..10)
        .take(60)
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, ids: &[usize]| {
        let path = dir.path().join(name);
        let text: String = ids.iter().map(|i| format!("{}\n", i + 1)).collect();
        std::fs::write(&path, text).unwrap();
        path
    };
    let a_vts = write("A.vts", &template);
    let b_vts = write(
        "B.vts",
        &template.iter().map(|&v| old_to_new[v]).collect::<Vec<_>>(),
    );
    let gt = GroundTruth::read_vts(&a_vts, &b_vts, a.n_vertices(), b.n_vertices()).unwrap();
    assert_eq!(gt.len(), 60);
    for &(x, y) in gt.as_pairs() {
        assert_eq!(y, old_to_new[x]);
    }
    let (src, tgt) = (
        Shape::new(a.clone(), &ShapeOptions::default()).unwrap(),
        Shape::new(b.clone(), &ShapeOptions::default()).unwrap(),
    );
    let opts = MetricOptions {
        geodesics: GeodesicMethod::Dijkstra,
        ..MetricOptions::default()
    };
    let right = report::evaluate(&src, &tgt, &old_to_new, None, &gt, &opts).unwrap();
    assert_eq!(right.accuracy, 0.0);
    // Identity ids are wrong on the permuted copy.
    let ids: Vec<usize> = (0..a.n_vertices()).collect();
    let wrong = report::evaluate(&src, &tgt, &ids, None, &gt, &opts).unwrap();
    assert!(wrong.accuracy > 1.0, "{wrong:?}");
}

#[test]
fn smoothness_of_the_identity_is_one_and_of_a_collapse_is_zero() {
    for mesh in [uv_sphere(16, 8, 0.7), grid(7, 0.3)] {
        let shape = Shape::new(mesh.clone(), &ShapeOptions::default()).unwrap();
        let ids: Vec<usize> = (0..mesh.n_vertices()).collect();
        assert!((smoothness_ratio(&shape, &shape, &ids).unwrap() - 1.0).abs() < 1e-12);
        let constant = vec![3; mesh.n_vertices()];
        assert!(smoothness_ratio(&shape, &shape, &constant).unwrap().abs() < 1e-12);
        let only = 100.0 * shape.vertex_areas()[3] / shape.area();
        assert!((coverage(&shape, &constant).unwrap() - only).abs() < 1e-9);
    }
    // Twice the area on a closed surface (the reference's 2.000).
    let sphere = Shape::new(uv_sphere(32, 16, 5.0), &ShapeOptions::default()).unwrap();
    assert!((identity_dirichlet_energy(&sphere) - 2.0).abs() < 1e-9);
}

#[test]
fn conformal_distortion_of_similarities_is_one_and_of_a_stretch_its_ratio() {
    let src_mesh = grid(6, 0.2);
    let src = Shape::new(src_mesh.clone(), &ShapeOptions::default()).unwrap();
    let ids: Vec<usize> = (0..src_mesh.n_vertices()).collect();
    let moved = |f: &dyn Fn([f64; 3]) -> [f64; 3]| {
        let vertices = src_mesh.vertices().iter().map(|&p| f(p)).collect();
        Shape::new(
            TriMesh::new(vertices, src_mesh.faces().to_vec()).unwrap(),
            &ShapeOptions::default(),
        )
        .unwrap()
    };
    let identity = conformal_distortion(&src, &src, &ids).unwrap();
    assert!((identity.mean - 1.0).abs() < 1e-12 && (identity.median - 1.0).abs() < 1e-12);
    let (c, s) = (0.3f64.cos(), 0.3f64.sin());
    let similar = moved(&|p| {
        [
            7.0 * (c * p[0] - s * p[2]),
            7.0 * p[1],
            7.0 * (s * p[0] + c * p[2]),
        ]
    });
    let sim = conformal_distortion(&src, &similar, &ids).unwrap();
    assert!((sim.mean - 1.0).abs() < 1e-12, "{sim:?}");
    for ratio in [1.5, 3.0] {
        let stretched = moved(&|p| [ratio * p[0], p[1], p[2]]);
        let st = conformal_distortion(&src, &stretched, &ids).unwrap();
        assert!((st.mean - ratio).abs() < 1e-12, "{st:?}");
        assert!((st.median - ratio).abs() < 1e-12);
        assert!((st.mips_mean - 0.5 * (ratio + 1.0 / ratio)).abs() < 1e-12);
        assert_eq!(st.n_collapsed, 0);
    }
    // Collapsing every face to a point leaves nothing to average.
    let constant = vec![0; src_mesh.n_vertices()];
    let collapsed = conformal_distortion(&src, &src, &constant).unwrap();
    assert_eq!(collapsed.collapsed_area_fraction, 1.0);
    assert!(collapsed.mean.is_nan());
}

#[test]
fn maps_and_ground_truth_in_original_ids_survive_dropped_vertices() {
    // Vertex 0 of each file is used by no face: preprocessing drops it, and
    // the original ids of the others shift by one in the processed mesh.
    let with_stray = |mesh: &TriMesh, stray: [f64; 3]| {
        let mut vertices = vec![stray];
        vertices.extend_from_slice(mesh.vertices());
        let faces = mesh.faces().iter().map(|f| f.map(|v| v + 1)).collect();
        TriMesh::new(vertices, faces).unwrap()
    };
    let base = uv_sphere(16, 8, 1.0);
    let a = with_stray(&base, [0.0, 0.0, 1.01]);
    let perm = fm_test_support::permutation(base.n_vertices(), 3);
    let (b_inner, old_to_new) = permuted(&base, &perm);
    let b = with_stray(&b_inner, [0.0, 0.0, 1.01]);
    let (src, tgt) = (
        Shape::new(a.clone(), &ShapeOptions::default()).unwrap(),
        Shape::new(b.clone(), &ShapeOptions::default()).unwrap(),
    );
    assert_eq!(src.n_vertices() + 1, src.n_original());
    // In original ids: the stray vertex maps to the stray vertex, vertex
    // i + 1 to old_to_new[i] + 1.
    let map_12: Vec<usize> = std::iter::once(0)
        .chain(old_to_new.iter().map(|&j| j + 1))
        .collect();
    let gt = GroundTruth::from_map(&map_12, a.n_vertices(), b.n_vertices()).unwrap();
    let opts = MetricOptions {
        geodesics: GeodesicMethod::Dijkstra,
        ..MetricOptions::default()
    };
    let m = report::evaluate(&src, &tgt, &map_12, None, &gt, &opts).unwrap();
    assert_eq!(m.accuracy, 0.0);
    assert_eq!(m.n_gt_points, a.n_vertices());
    assert!((m.coverage - 100.0).abs() < 1e-9);
    // Off by one in original ids is wrong almost everywhere.
    let shifted: Vec<usize> = map_12.iter().map(|&j| (j + 1) % b.n_vertices()).collect();
    assert!(
        report::evaluate(&src, &tgt, &shifted, None, &gt, &opts)
            .unwrap()
            .accuracy
            > 1.0
    );
}
