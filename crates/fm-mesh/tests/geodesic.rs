//! Geodesic distances against exact distances on surfaces where they are
//! known (a plane, a sphere), and the properties of a distance.

use fm_mesh::geodesic::{dijkstra, dijkstra_pairs, HeatGeodesics, HeatOptions};
use fm_mesh::primitives::{self, icosphere, triangular_lattice, Diagonals};
use fm_mesh::vec3::{cross, distance, dot, norm, sub};
use fm_mesh::{MeshError, TriMesh};

/// `n x n` vertices on `[-1, 1]^2` (z = 0), each square split along the
/// same diagonal direction (from its lower-left to its upper-right corner).
fn grid(n: usize) -> TriMesh {
    primitives::grid(n, n, [-1.0; 2], [1.0; 2], Diagonals::Uniform).unwrap()
}

/// The angle between unit vectors `a` and `b` (atan2 form: accurate also
/// for nearly equal vectors, where acos of the dot product is not).
fn great_circle(a: [f64; 3], b: [f64; 3]) -> f64 {
    norm(cross(a, b)).atan2(dot(a, b))
}

fn on_mesh(robust: bool) -> HeatOptions {
    HeatOptions {
        t_coef: 1.0,
        robust,
    }
}

/// An equilateral triangular lattice of `n x n` vertices with spacing
/// `2 / (n - 1)` (odd rows shifted by half a spacing), and its bounding box
/// `[x_min, x_max, y_min, y_max]`.
fn lattice(n: usize) -> (TriMesh, [f64; 4]) {
    let h = 2.0 / (n - 1) as f64;
    let row = h * 0.75f64.sqrt();
    let bounds = [0.5 * h, 2.0, 0.0, row * (n - 1) as f64];
    (triangular_lattice(n, n, h, row).unwrap(), bounds)
}

/// Worst and mean relative error of `d` against the Euclidean distance to
/// `source`, over the vertices at least 0.25 from the source and from the
/// bounding box (the heat method smooths the distance's cone tip at the
/// source, and its natural boundary conditions bend the level sets near
/// the boundary).
fn plane_errors(mesh: &TriMesh, bounds: [f64; 4], source: usize, d: &[f64]) -> (f64, f64) {
    let c = mesh.vertices()[source];
    let (mut worst, mut sum, mut count) = (0.0f64, 0.0, 0);
    for (i, p) in mesh.vertices().iter().enumerate() {
        let exact = distance(*p, c);
        let from_boundary = (p[0] - bounds[0])
            .min(bounds[1] - p[0])
            .min(p[1] - bounds[2])
            .min(bounds[3] - p[1]);
        if exact < 0.25 || from_boundary < 0.25 {
            continue;
        }
        let e = (d[i] - exact).abs() / exact;
        worst = worst.max(e);
        sum += e;
        count += 1;
    }
    assert!(count > 100, "{count} vertices checked");
    (worst, sum / count as f64)
}

#[test]
fn plane_heat_distances_are_euclidean_within_a_few_percent() {
    // The equilateral lattice: the discretization is nearly isotropic
    // (measured: worst 2.2%, mean 1.1%).
    let n = 41;
    let (mesh, bounds) = lattice(n);
    let center = (n / 2) * n + n / 2;
    for robust in [false, true] {
        let heat = HeatGeodesics::new(&mesh, &on_mesh(robust)).unwrap();
        let d = heat.distances_from(&[center]).unwrap();
        assert!(
            d[center].abs() < 1e-12,
            "distance at the source: {}",
            d[center]
        );
        let (worst, mean) = plane_errors(&mesh, bounds, center, &d);
        assert!(
            worst < 0.03 && mean < 0.015,
            "robust {robust}: worst {worst}, mean {mean}"
        );
    }
    // The right-triangle grid: its cotan Laplacian is the 5-point stencil
    // (the diagonals get weight 0), whose short-time heat kernel is
    // anisotropic, so distances along the axes come out about 4% short
    // (measured: worst 5.5%, mean 1.7%; both shrink as the grid is refined).
    let mesh = grid(n);
    let heat = HeatGeodesics::new(&mesh, &on_mesh(false)).unwrap();
    let d = heat.distances_from(&[center]).unwrap();
    let (worst, mean) = plane_errors(&mesh, [-1.0, 1.0, -1.0, 1.0], center, &d);
    assert!(
        worst < 0.06 && mean < 0.02,
        "grid: worst {worst}, mean {mean}"
    );
}

#[test]
fn plane_dijkstra_is_never_shorter_and_exact_along_the_axes() {
    let n = 21;
    let mesh = grid(n);
    let center = (n / 2) * n + n / 2;
    let d = dijkstra(&mesh, &[center]).unwrap();
    let c = mesh.vertices()[center];
    let mut strictly_longer = 0;
    for (i, p) in mesh.vertices().iter().enumerate() {
        let exact = distance(*p, c);
        assert!(d[i] >= exact - 1e-12, "vertex {i}: {} < {exact}", d[i]);
        if p[0] == c[0] || p[1] == c[1] {
            assert!((d[i] - exact).abs() < 1e-12, "axis vertex {i}");
        }
        if d[i] > exact * 1.01 {
            strictly_longer += 1;
        }
    }
    // Off the axes and the diagonal, edge paths zigzag.
    assert!(strictly_longer > n * n / 2, "{strictly_longer}");
}

#[test]
fn sphere_heat_matches_great_circles_and_dijkstra_is_longer() {
    let mesh = icosphere(4).unwrap();
    let v = mesh.vertices();
    // Edge paths lie on the inscribed polyhedron, whose radial projection
    // onto the sphere stretches lengths by at most 1 / r_min (r_min: the
    // smallest distance from the centre to a face's plane), so a Dijkstra
    // distance is at least r_min times the great-circle one.
    let r_min = mesh
        .faces()
        .iter()
        .map(|&[a, b, c]| {
            let (p, q, r) = (v[a], v[b], v[c]);
            let n = cross(sub(q, p), sub(r, p));
            dot(n, p).abs() / norm(n)
        })
        .fold(1.0f64, f64::min);
    assert!(r_min > 0.99 && r_min < 1.0);
    let heat = HeatGeodesics::new(&mesh, &on_mesh(true)).unwrap();
    let sources = [0, 17, 1000];
    let fields = heat.distances_from_each(&sources).unwrap();
    for (&s, d) in sources.iter().zip(&fields) {
        assert!(d[s].abs() < 1e-12);
        let graph = dijkstra(&mesh, &[s]).unwrap();
        let (mut worst, mut sum, mut count) = (0.0f64, 0.0, 0);
        for (i, p) in v.iter().enumerate() {
            let exact = great_circle(*p, v[s]);
            assert!(
                graph[i] >= r_min * exact - 1e-12,
                "Dijkstra {} < {exact}",
                graph[i]
            );
            assert!(graph[i] >= distance(*p, v[s]) - 1e-12);
            // Away from the source and from its antipode, where the
            // distance has a cone point and a cut point. Closer to the
            // source the heat method's smoothed tip makes the distance
            // short by a roughly constant amount (measured: up to 7.5%
            // relative within 0.5 rad, under 2.6% beyond).
            if exact > std::f64::consts::PI - 0.3 {
                continue;
            }
            if exact > 0.3 {
                sum += (d[i] - exact).abs() / exact;
                count += 1;
            }
            if exact > 0.5 {
                worst = worst.max((d[i] - exact).abs() / exact);
            }
        }
        let mean = sum / count as f64;
        assert!(
            worst < 0.03 && mean < 0.015,
            "source {s}: worst {worst}, mean {mean}"
        );
    }
}

#[test]
fn heat_distances_are_nearly_symmetric_and_metric() {
    let mesh = icosphere(3).unwrap();
    let heat = HeatGeodesics::new(&mesh, &on_mesh(true)).unwrap();
    let picks: Vec<usize> = (0..mesh.n_vertices()).step_by(37).collect();
    let fields = heat.distances_from_each(&picks).unwrap();
    for (a, da) in picks.iter().zip(&fields) {
        for (b, db) in picks.iter().zip(&fields) {
            let (ab, ba) = (da[*b], db[*a]);
            let scale = ab.max(ba);
            if scale > 0.3 {
                assert!(
                    (ab - ba).abs() < 0.03 * scale,
                    "d({a},{b}) = {ab}, d({b},{a}) = {ba}"
                );
            }
            // Triangle inequality through every third pick c, with slack
            // for the method's error.
            for (c, dc) in picks.iter().zip(&fields) {
                let through = da[*c] + dc[*b];
                assert!(
                    ab <= through + 0.03,
                    "d({a},{b}) = {ab} > {through} via {c}"
                );
            }
        }
    }
}

#[test]
fn multi_source_distance_is_the_nearest_source_distance() {
    let mesh = icosphere(4).unwrap();
    let heat = HeatGeodesics::new(&mesh, &on_mesh(true)).unwrap();
    // Original icosahedron vertices: 0 and 3 antipodal, 5 at 1.1 rad from 0.
    for sources in [vec![0, 3], vec![0, 5], vec![0, 3, 5]] {
        let joint = heat.distances_from(&sources).unwrap();
        let each = heat.distances_from_each(&sources).unwrap();
        let graph = dijkstra(&mesh, &sources).unwrap();
        let graph_each: Vec<Vec<f64>> = sources
            .iter()
            .map(|&s| dijkstra(&mesh, &[s]).unwrap())
            .collect();
        let (mut worst, mut sum) = (0.0f64, 0.0);
        for i in 0..mesh.n_vertices() {
            let nearest = each.iter().map(|d| d[i]).fold(f64::INFINITY, f64::min);
            let dev = (joint[i] - nearest).abs();
            worst = worst.max(dev);
            sum += dev;
            let graph_nearest = graph_each
                .iter()
                .map(|d| d[i])
                .fold(f64::INFINITY, f64::min);
            assert_eq!(graph[i], graph_nearest);
        }
        // The joint field is not exactly the minimum of the single ones:
        // the heat method smooths the ridges where two sources are equally
        // far, and the shift is the mean over the sources, so each is only
        // near 0. Measured on the unit sphere (distances up to pi): worst
        // 0.078 and mean 0.020 for [0, 5], both halving with each
        // subdivision; 0.002 / 0.0002 for the symmetric [0, 3].
        let mean = sum / mesh.n_vertices() as f64;
        assert!(
            worst < 0.1 && mean < 0.03,
            "sources {sources:?}: worst {worst}, mean {mean}"
        );
    }
}

#[test]
fn distances_at_equals_the_entries_of_the_full_fields() {
    let mesh = icosphere(3).unwrap();
    let heat = HeatGeodesics::new(&mesh, &on_mesh(false)).unwrap();
    // Repeated sources, more than one block of them, in scrambled order.
    let n = mesh.n_vertices();
    let pairs: Vec<(usize, usize)> = (0..200)
        .map(|k| ((k * 7919) % 45, (k * 104729) % n))
        .collect();
    let at = heat.distances_at(&pairs).unwrap();
    let sources: Vec<usize> = pairs.iter().map(|p| p.0).collect();
    let fields = heat.distances_from_each(&sources).unwrap();
    let by_dijkstra = dijkstra_pairs(&mesh, &pairs).unwrap();
    for (k, &(s, t)) in pairs.iter().enumerate() {
        let full = fields[k][t];
        assert!(
            (at[k] - full).abs() <= 1e-10 * (1.0 + full.abs()),
            "pair {k}: {} vs {full}",
            at[k]
        );
        let graph = dijkstra(&mesh, &[s]).unwrap()[t];
        assert_eq!(by_dijkstra[k], graph);
    }
}

#[test]
fn other_components_and_unreferenced_vertices_are_unreachable() {
    // Two grids side by side (disjoint vertex sets) plus one unreferenced vertex.
    let a = grid(6);
    let (mut v, mut f) = a.clone().into_parts();
    let offset = v.len();
    let (vb, fb) = a.into_parts();
    v.extend(vb.iter().map(|p| [p[0] + 5.0, p[1], p[2]]));
    f.extend(
        fb.iter()
            .map(|t| [t[0] + offset, t[1] + offset, t[2] + offset]),
    );
    v.push([0.0, 0.0, 3.0]);
    let lonely = v.len() - 1;
    let mesh = TriMesh::new(v, f).unwrap();
    for robust in [false, true] {
        let heat = HeatGeodesics::new(&mesh, &on_mesh(robust)).unwrap();
        let d = heat.distances_from(&[0]).unwrap();
        let g = dijkstra(&mesh, &[0]).unwrap();
        for i in 0..mesh.n_vertices() {
            if i < offset {
                assert!(d[i].is_finite() && g[i].is_finite());
            } else {
                assert_eq!(d[i], f64::INFINITY, "vertex {i}");
                assert_eq!(g[i], f64::INFINITY, "vertex {i}");
            }
        }
        // Sources in both components: each component measured from its own.
        let both = heat.distances_from(&[0, offset]).unwrap();
        for i in 0..offset {
            assert!((both[i] - d[i]).abs() < 1e-9);
            assert!((both[i + offset] - d[i]).abs() < 1e-9);
        }
        assert_eq!(both[lonely], f64::INFINITY);
        let at = heat
            .distances_at(&[(1, offset + 1), (lonely, lonely), (lonely, 0)])
            .unwrap();
        assert_eq!(at, vec![f64::INFINITY, 0.0, f64::INFINITY]);
        let gp = dijkstra_pairs(&mesh, &[(1, offset + 1), (lonely, lonely), (lonely, 0)]).unwrap();
        assert_eq!(gp, vec![f64::INFINITY, 0.0, f64::INFINITY]);
    }
}

#[test]
fn invalid_ids_are_errors_naming_the_vertex() {
    let mesh = grid(5);
    let n = mesh.n_vertices();
    let heat = HeatGeodesics::new(&mesh, &HeatOptions::default()).unwrap();
    let is_out_of_range = |e: MeshError, want: usize| {
        assert!(
            matches!(e, MeshError::VertexOutOfRange { vertex, n_vertices, .. } if vertex == want && n_vertices == n),
            "{e}"
        );
    };
    is_out_of_range(heat.distances_from(&[0, n]).unwrap_err(), n);
    is_out_of_range(heat.distances_from_each(&[n + 3]).unwrap_err(), n + 3);
    is_out_of_range(heat.distances_at(&[(0, 1), (2, n + 1)]).unwrap_err(), n + 1);
    is_out_of_range(dijkstra(&mesh, &[n + 2]).unwrap_err(), n + 2);
    let e = dijkstra_pairs(&mesh, &[(n, 0)]).unwrap_err();
    assert!(e.to_string().contains(&format!("source vertex {n}")), "{e}");
}

#[test]
fn time_step_is_the_squared_mean_edge_length() {
    // A right isosceles triangle: legs 1, hypotenuse sqrt(2).
    let mesh = fm_mesh::primitives::right_triangle();
    let h = (2.0 + 2f64.sqrt()) / 3.0;
    let opts = HeatOptions {
        t_coef: 2.0,
        robust: false,
    };
    let heat = HeatGeodesics::new(&mesh, &opts).unwrap();
    assert!((heat.time_step() - 2.0 * h * h).abs() < 1e-14);
    // Within one triangle the distance from a corner is the edge length
    // only approximately, but it grows from the source.
    let d = heat.distances_from(&[0]).unwrap();
    assert!(d[0].abs() < 1e-14 && d[1] > 0.0 && d[2] > 0.0);
}

#[test]
fn robust_heat_crosses_a_non_manifold_spine() {
    // Three square pages [0, 1] x [0, 1] glued along their common edge (the
    // spine x = 0), each an m x m grid: every spine edge has three faces.
    let m = 16;
    let h = 1.0 / m as f64;
    let directions = [
        [1.0, 0.0],
        [-0.5, 0.75f64.sqrt()],
        [-0.5, -(0.75f64.sqrt())],
    ];
    let mut v = Vec::new();
    for j in 0..=m {
        v.push([0.0, j as f64 * h, 0.0]);
    }
    let mut f = Vec::new();
    let mut vertex_at = Vec::new(); // per page: (i, j) -> vertex id, i = distance index from the spine
    for d in directions {
        let mut ids = vec![vec![0usize; m + 1]; m + 1];
        for (j, id) in ids[0].iter_mut().enumerate() {
            *id = j;
        }
        for (i, column) in ids.iter_mut().enumerate().skip(1) {
            for (j, id) in column.iter_mut().enumerate() {
                let a = i as f64 * h;
                *id = v.len();
                v.push([a * d[0], j as f64 * h, a * d[1]]);
            }
        }
        for i in 0..m {
            for j in 0..m {
                let (p, q, r, s) = (ids[i][j], ids[i + 1][j], ids[i + 1][j + 1], ids[i][j + 1]);
                f.push([p, q, r]);
                f.push([p, r, s]);
            }
        }
        vertex_at.push(ids);
    }
    let mesh = TriMesh::new(v, f).unwrap();
    let heat = HeatGeodesics::new(&mesh, &on_mesh(true)).unwrap();
    // Source on page 0, a quarter from the spine, low.
    let source = vertex_at[0][m / 4][m / 4];
    let d = heat.distances_from(&[source]).unwrap();
    let graph = dijkstra(&mesh, &[source]).unwrap();
    let (a0, y0) = (0.25, 0.25);
    let mut worst: f64 = 0.0;
    let range = m / 4..=3 * m / 4;
    for page in &vertex_at[1..] {
        for (i, column) in page.iter().enumerate().filter(|(i, _)| range.contains(i)) {
            for (j, &vertex) in column.iter().enumerate().filter(|(j, _)| range.contains(j)) {
                // Unfold the two pages into one plane across the spine.
                let (b, y) = (i as f64 * h, j as f64 * h);
                let exact = ((a0 + b).powi(2) + (y - y0).powi(2)).sqrt();
                assert!(graph[vertex] >= exact - 1e-12);
                worst = worst.max((d[vertex] - exact).abs() / exact);
            }
        }
    }
    // Measured: 4.2%, the heat method's usual error 8-20 edges from the
    // source (the same without `robust`: this mesh is Delaunay already).
    assert!(
        worst < 0.06,
        "worst relative error across the spine {worst}"
    );
}
