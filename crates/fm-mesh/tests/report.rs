//! The mesh report and the geometric measures it relies on.

use fm_mesh::geometry::{
    area_weighted_centroid, bounding_box, corner_angles, face_areas, total_area, vertex_areas,
    zero_area_faces, DEFAULT_ZERO_AREA_REL_TOL,
};
use fm_mesh::primitives::{self, octasphere};
use fm_mesh::report::MeshReport;
use fm_mesh::TriMesh;
use std::f64::consts::{PI, TAU};

/// A torus of revolution, `n` x `m` quads split in two: closed, genus 1.
fn torus(n: usize, m: usize) -> TriMesh {
    primitives::torus(n, m, 2.0, 0.7).unwrap()
}

/// A triangulated open cylinder (two boundary loops).
fn cylinder(n: usize, rows: usize) -> TriMesh {
    let mut v = Vec::new();
    for i in 0..=rows {
        for j in 0..n {
            let a = TAU * j as f64 / n as f64;
            v.push([a.cos(), a.sin(), i as f64 * 0.3]);
        }
    }
    let id = |i: usize, j: usize| i * n + (j % n);
    let mut f = Vec::new();
    for i in 0..rows {
        for j in 0..n {
            f.push([id(i, j), id(i, j + 1), id(i + 1, j + 1)]);
            f.push([id(i, j), id(i + 1, j + 1), id(i + 1, j)]);
        }
    }
    TriMesh::new(v, f).unwrap()
}

#[test]
fn clean_closed_surfaces_have_no_warnings_and_the_right_genus() {
    let r = MeshReport::of(&octasphere(0).unwrap());
    assert!(r.warnings().is_empty(), "{:?}", r.warnings());
    assert!(r.is_closed && r.is_manifold);
    assert_eq!((r.n_vertices, r.n_faces, r.n_edges), (6, 8, 12));
    assert_eq!(r.euler_characteristic, 2);
    assert_eq!(r.genus(), Some(0));
    // Regular octahedron of circumradius 1: 8 equilateral faces of side sqrt 2.
    assert!((r.area - 8.0 * 3f64.sqrt() / 4.0 * 2.0).abs() < 1e-14);
    assert!((r.mean_edge_length - 2f64.sqrt()).abs() < 1e-15);
    assert_eq!(r.bbox_min, [-1.0; 3]);
    assert_eq!(r.bbox_max, [1.0; 3]);

    let r = MeshReport::of(&torus(12, 8));
    assert!(r.warnings().is_empty(), "{:?}", r.warnings());
    assert_eq!(r.euler_characteristic, 0);
    assert_eq!(r.genus(), Some(1));
}

#[test]
fn open_cylinder_reports_two_boundary_loops() {
    let r = MeshReport::of(&cylinder(10, 4));
    assert!(!r.is_closed && r.is_manifold);
    assert_eq!(r.n_boundary_loops, 2);
    assert_eq!(r.n_boundary_edges, 20);
    assert_eq!(r.euler_characteristic, 0);
    assert_eq!(r.genus(), Some(0));
    let w = r.warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("20 boundary edges in 2 loops"), "{w:?}");
}

#[test]
fn unusual_properties_are_each_counted_and_explained() {
    // Three octahedra, an unused vertex, a duplicate face, and a zero-area
    // face on three collinear new vertices.
    let (mut v, mut f) = octasphere(0).unwrap().into_parts();
    for copy in 1..3 {
        let (v2, f2) = octasphere(0).unwrap().into_parts();
        let base = v.len();
        v.extend(v2.iter().map(|p| [p[0] + 4.0 * copy as f64, p[1], p[2]]));
        f.extend(f2.iter().map(|t| t.map(|i| i + base)));
    }
    v.push([50.0, 50.0, 50.0]); // unused
    f.push([2, 0, 4]); // duplicate of face 0
    let base = v.len();
    v.extend([[0.0, 5.0, 0.0], [1.0, 5.0, 0.0], [2.0, 5.0, 0.0]]);
    f.push([base, base + 1, base + 2]); // collinear
    let mesh = TriMesh::new(v, f).unwrap();
    let r = MeshReport::of(&mesh);
    assert_eq!(r.n_components, 4);
    assert_eq!(r.n_unreferenced_vertices, 1);
    assert_eq!(r.n_duplicate_faces, 1);
    assert_eq!(r.n_degenerate_faces, 1);
    assert_eq!(r.n_non_manifold_edges, 3);
    assert!(!r.is_manifold && !r.is_closed);
    assert_eq!(r.genus(), None);
    let w = r.warnings().join("\n");
    for needle in [
        "4 connected components (3 small ones with 15 vertices: debris)",
        "1 vertex is used by no face",
        "3 edges are shared by more than two faces",
        "1 face has zero area",
        "1 face repeats",
        "surface is open",
    ] {
        assert!(w.contains(needle), "missing {needle:?} in\n{w}");
    }
}

#[test]
fn zero_area_faces_are_found_at_any_scale() {
    for s in [1e-6, 1.0, 1e6] {
        let v = vec![
            [0.0, 0.0, 0.0],
            [s, 0.0, 0.0],
            [0.0, s, 0.0],
            [2.0 * s, 0.0, 0.0],
            [0.5 * s, 1e-9 * s, 0.0],
        ];
        // Face 1 is exactly collinear, face 2 a very thin but real sliver.
        let f = vec![[0, 1, 2], [0, 1, 3], [0, 3, 4]];
        let mesh = TriMesh::new(v, f).unwrap();
        assert_eq!(
            zero_area_faces(&mesh, DEFAULT_ZERO_AREA_REL_TOL),
            vec![1],
            "scale {s}"
        );
        assert_eq!(zero_area_faces(&mesh, 1e-3), vec![1, 2]);
    }
}

#[test]
fn corner_angles_sum_to_pi_and_match_known_triangles() {
    for mesh in [torus(9, 7), cylinder(7, 3), octasphere(0).unwrap()] {
        for (f, a) in corner_angles(&mesh).iter().enumerate() {
            assert!((a.iter().sum::<f64>() - PI).abs() < 1e-12, "face {f}");
            assert!(a.iter().all(|&x| x > 0.0));
        }
    }
    let right = TriMesh::new(
        vec![[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.0, 4.0, 0.0]],
        vec![[0, 1, 2]],
    )
    .unwrap();
    let a = corner_angles(&right)[0];
    assert!((a[0] - PI / 2.0).abs() < 1e-15);
    assert!((a[1] - (4.0f64 / 3.0).atan()).abs() < 1e-15);
    assert!((a[2] - (3.0f64 / 4.0).atan()).abs() < 1e-15);
}

#[test]
fn centroid_is_the_vertex_area_weighted_mean_and_moves_with_the_mesh() {
    let mesh = torus(10, 6);
    let c = area_weighted_centroid(&mesh);
    // The torus is symmetric about the origin.
    assert!(c.iter().all(|x| x.abs() < 1e-12), "{c:?}");
    // An irregular mesh: the cylinder with its top ring squeezed.
    let (mut v, f) = cylinder(9, 3).into_parts();
    for p in v.iter_mut().skip(27) {
        *p = [0.3 * p[0] + 0.2, 0.3 * p[1], p[2] + 0.5];
    }
    let mesh = TriMesh::new(v.clone(), f.clone()).unwrap();
    let a = vertex_areas(&mesh);
    let total: f64 = a.iter().sum();
    assert!((total - total_area(&mesh)).abs() < 1e-12);
    let expected: [f64; 3] =
        std::array::from_fn(|d| v.iter().zip(&a).map(|(p, w)| w * p[d]).sum::<f64>() / total);
    let c = area_weighted_centroid(&mesh);
    for d in 0..3 {
        assert!((c[d] - expected[d]).abs() < 1e-12);
    }
    let t = [1e3, -2e3, 5e2];
    let moved = TriMesh::new(
        v.iter()
            .map(|p| std::array::from_fn(|d| p[d] + t[d]))
            .collect(),
        f,
    )
    .unwrap();
    let cm = area_weighted_centroid(&moved);
    for d in 0..3 {
        assert!((cm[d] - (c[d] + t[d])).abs() < 1e-9);
    }
    let b = bounding_box(&moved);
    for (d, x) in cm.iter().enumerate() {
        assert!(b.min[d] <= *x && *x <= b.max[d]);
    }
}

#[test]
fn faust_scan_report_is_self_consistent() {
    let mesh = fm_test_support::shared_mesh("data/faust_r/tr_reg_000.off");
    let r = MeshReport::of(&mesh);
    assert_eq!(r.n_vertices, 4999);
    assert_eq!(r.n_components, 1);
    assert_eq!(r.n_unreferenced_vertices, 0);
    assert_eq!(
        r.euler_characteristic,
        r.n_vertices as i64 - r.n_edges as i64 + r.n_faces as i64
    );
    assert_eq!(r.is_closed, r.n_boundary_edges == 0);
    assert_eq!(r.is_closed, r.n_boundary_loops == 0);
    if r.is_manifold {
        // Each face has 3 edge sides; interior edges take 2, boundary edges 1.
        assert_eq!(3 * r.n_faces, 2 * r.n_edges - r.n_boundary_edges);
        // chi = 2c - 2g - b with a whole genus g >= 0.
        let g = r.genus().expect("a manifold with a whole genus");
        assert!(g >= 0);
        assert_eq!(
            r.euler_characteristic,
            2 * r.n_components as i64 - 2 * g - r.n_boundary_loops as i64
        );
    }
    let areas = face_areas(&mesh);
    assert!((r.area - areas.iter().sum::<f64>()).abs() < 1e-12 * r.area);
    assert!(r.mean_edge_length > 0.0 && r.mean_edge_length < (r.bbox_max[1] - r.bbox_min[1]));
    eprintln!("{r:?}\n{:?}", r.warnings());
}
