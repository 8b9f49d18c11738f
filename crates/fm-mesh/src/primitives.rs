//! Generated meshes whose geometry is known in closed form: spheres, a
//! torus, planar grids and a tetrahedron, for tests, examples and benches.
//!
//! Every generator documents its vertex count, its vertex numbering (tests
//! build vertex maps from it) and its orientation. All faces are
//! counter-clockwise seen from outside: the face normals of the closed
//! surfaces point away from the enclosed volume, those of the planar meshes
//! along `+z`.
//!
//! | generator | vertices | faces | closed | Euler characteristic |
//! | --- | --- | --- | --- | --- |
//! | [`icosphere`], [`icosphere_flat_subdivided`] | `10 * 4^s + 2` | `20 * 4^s` | yes | 2 |
//! | [`octasphere`] | `4^(s + 1) + 2` | `8 * 4^s` | yes | 2 |
//! | [`uv_sphere`] | `n_lon * (n_lat - 1) + 2` | `2 * n_lon * (n_lat - 1)` | yes | 2 |
//! | [`torus`] | `n_major * n_minor` | `2 * n_major * n_minor` | yes | 0 |
//! | [`grid`], [`triangular_lattice`] | `nx * ny` | `2 * (nx - 1) * (ny - 1)` | no: one boundary loop of `2 (nx + ny) - 4` vertices | 1 |
//! | [`tetrahedron`] | 4 | 4 | yes | 2 |
//!
//! Sizes outside what a generator can build (too few vertices for a surface,
//! non-finite or empty extents, more subdivisions than fit in memory) are
//! [`MeshError::InvalidArgument`] errors.

use crate::subdivide::split_at_midpoints;
use crate::{MeshError, TriMesh};
use std::f64::consts::{PI, TAU};

/// The most subdivisions [`icosphere`] and [`octasphere`] build: 10 * 4^10 + 2
/// (about ten million) vertices for the icosphere.
pub const MAX_SUBDIVISIONS: usize = 10;

/// The unit icosphere: the regular icosahedron inscribed in the unit sphere,
/// each triangle split into four `subdivisions` times, every new (edge
/// midpoint) vertex projected onto the sphere as it is made.
///
/// `10 * 4^subdivisions + 2` vertices, all of norm 1 (12, 42, 162, 642,
/// 2562, ...), `20 * 4^subdivisions` nearly equilateral faces, closed, genus
/// 0, normals outward. Numbering: the 12 icosahedron vertices first, then each
/// level's midpoints in order of creation (faces in order, edges `ab`, `bc`,
/// `ca` of each face), so the vertices of a coarser icosphere are a prefix of
/// a finer one.
pub fn icosphere(subdivisions: usize) -> Result<TriMesh, MeshError> {
    subdivided_icosahedron(subdivisions, true)
}

/// The icosahedron subdivided `subdivisions` times with straight-edge
/// midpoints, and only then projected onto the unit sphere.
///
/// The same counts, faces and vertex numbering as [`icosphere`], and the same
/// vertex positions up to one subdivision; from two subdivisions on, the
/// triangles near the icosahedron's vertices are smaller than those near its
/// face centres (the projection of a flat, uniform subdivision is not
/// uniform on the sphere).
pub fn icosphere_flat_subdivided(subdivisions: usize) -> Result<TriMesh, MeshError> {
    subdivided_icosahedron(subdivisions, false)
}

fn subdivided_icosahedron(
    subdivisions: usize,
    project_each_level: bool,
) -> Result<TriMesh, MeshError> {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let vertices = vec![
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let faces = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    subdivided_on_sphere(
        "icosphere",
        vertices,
        faces,
        subdivisions,
        project_each_level,
    )
}

/// The regular octahedron with vertices `(+-1, 0, 0)`, `(0, +-1, 0)`,
/// `(0, 0, +-1)` (in that order), each triangle split into four
/// `subdivisions` times, every new (edge midpoint) vertex projected onto the
/// unit sphere as it is made.
///
/// `4^(subdivisions + 1) + 2` vertices (6, 18, 66, 258, ...), all of norm 1,
/// `8 * 4^subdivisions` faces, closed, genus 0, normals outward; the
/// numbering follows [`icosphere`]'s rule. `octasphere(0)` is the octahedron.
/// Its triangles are less uniform than the icosphere's (the 6 octahedron
/// vertices have 4 neighbours, the others 6).
pub fn octasphere(subdivisions: usize) -> Result<TriMesh, MeshError> {
    let vertices = vec![
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ];
    let faces = vec![
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    subdivided_on_sphere("octasphere", vertices, faces, subdivisions, true)
}

/// Midpoint (1-to-4) subdivision of a polyhedron inscribed in a sphere
/// centred at the origin, projected onto the unit sphere at each level or
/// once at the end.
fn subdivided_on_sphere(
    name: &str,
    mut v: Vec<[f64; 3]>,
    mut f: Vec<[usize; 3]>,
    subdivisions: usize,
    project_each_level: bool,
) -> Result<TriMesh, MeshError> {
    if subdivisions > MAX_SUBDIVISIONS {
        return Err(MeshError::InvalidArgument(format!(
            "{name}: {subdivisions} subdivisions asked for, at most {MAX_SUBDIVISIONS} are built (4^s times the base faces)"
        )));
    }
    let unit = |p: [f64; 3]| {
        let r = crate::vec3::norm(p);
        p.map(|x| x / r)
    };
    if project_each_level {
        for p in &mut v {
            *p = unit(*p);
        }
    }
    // Euler: a closed genus-0 triangulation with F faces has F / 2 + 2 vertices.
    v.reserve((f.len() << (2 * subdivisions)) / 2 + 2 - v.len());
    for _ in 0..subdivisions {
        f = split_at_midpoints(&mut v, &f, |m| if project_each_level { unit(m) } else { m });
    }
    if !project_each_level {
        for p in &mut v {
            *p = unit(*p);
        }
    }
    TriMesh::new(v, f)
}

/// The unit latitude-longitude sphere, poles on the z axis.
///
/// `n_lon >= 3` vertices on each of the `n_lat - 1 >= 1` rings of colatitude
/// `theta = pi * ring / n_lat`, plus the two poles: `n_lon * (n_lat - 1) + 2`
/// vertices of norm 1. Numbering: vertex 0 is the north pole `(0, 0, 1)`,
/// vertex `1 + (ring - 1) * n_lon + k` is at longitude `phi = 2 pi k / n_lon`,
/// `(sin theta cos phi, sin theta sin phi, cos theta)`, and the last vertex is
/// the south pole. A rotation about z by `2 pi / n_lon` maps the mesh onto
/// itself (`k -> k + 1`). Faces, by longitude `k`: the north cap triangle,
/// the band quads (split along the diagonal from `(ring, k)` to
/// `(ring + 1, k + 1)`) from north to south, the south cap triangle; closed,
/// genus 0, normals outward.
pub fn uv_sphere(n_lon: usize, n_lat: usize) -> Result<TriMesh, MeshError> {
    if n_lon < 3 || n_lat < 2 {
        return Err(MeshError::InvalidArgument(format!(
            "uv_sphere: {n_lon} longitudes and {n_lat} latitude bands asked for; a sphere needs at least 3 longitudes and 2 bands"
        )));
    }
    let mut vertices = Vec::with_capacity(n_lon * (n_lat - 1) + 2);
    vertices.push([0.0, 0.0, 1.0]);
    for ring in 1..n_lat {
        let theta = PI * ring as f64 / n_lat as f64;
        for k in 0..n_lon {
            let phi = TAU * k as f64 / n_lon as f64;
            vertices.push([
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            ]);
        }
    }
    let south = vertices.len();
    vertices.push([0.0, 0.0, -1.0]);
    let at = |ring: usize, k: usize| 1 + (ring - 1) * n_lon + k % n_lon;
    let mut faces = Vec::with_capacity(2 * n_lon * (n_lat - 1));
    for k in 0..n_lon {
        faces.push([0, at(1, k), at(1, k + 1)]);
        for ring in 1..n_lat - 1 {
            faces.push([at(ring, k), at(ring + 1, k), at(ring + 1, k + 1)]);
            faces.push([at(ring, k), at(ring + 1, k + 1), at(ring, k + 1)]);
        }
        faces.push([south, at(n_lat - 1, k + 1), at(n_lat - 1, k)]);
    }
    TriMesh::new(vertices, faces)
}

/// A torus of revolution about the z axis: the circle of radius
/// `minor_radius` centred at distance `major_radius` from the axis, swept
/// around it.
///
/// `n_major >= 3` steps around the axis (angle `u = 2 pi i / n_major`) times
/// `n_minor >= 3` steps around the tube (angle `w = 2 pi j / n_minor`):
/// vertex `i * n_minor + j` is at `((R + r cos w) cos u, (R + r cos w) sin u,
/// r sin w)`. Each quad `(i, j)-(i + 1, j + 1)` is split along that diagonal:
/// `2 * n_major * n_minor` faces, closed, genus 1 (Euler characteristic 0),
/// normals outward; area `4 pi^2 R r` in the limit. Needs `0 < r < R`.
pub fn torus(
    n_major: usize,
    n_minor: usize,
    major_radius: f64,
    minor_radius: f64,
) -> Result<TriMesh, MeshError> {
    if n_major < 3 || n_minor < 3 {
        return Err(MeshError::InvalidArgument(format!(
            "torus: {n_major} x {n_minor} steps asked for; a torus needs at least 3 steps around the axis and around the tube"
        )));
    }
    if !(minor_radius > 0.0 && major_radius > minor_radius && major_radius.is_finite()) {
        return Err(MeshError::InvalidArgument(format!(
            "torus: radii R = {major_radius}, r = {minor_radius}; a torus without self-intersection needs finite 0 < r < R"
        )));
    }
    let mut vertices = Vec::with_capacity(n_major * n_minor);
    for i in 0..n_major {
        for j in 0..n_minor {
            let u = TAU * i as f64 / n_major as f64;
            let w = TAU * j as f64 / n_minor as f64;
            let rho = major_radius + minor_radius * w.cos();
            vertices.push([rho * u.cos(), rho * u.sin(), minor_radius * w.sin()]);
        }
    }
    let id = |i: usize, j: usize| (i % n_major) * n_minor + j % n_minor;
    let mut faces = Vec::with_capacity(2 * n_major * n_minor);
    for i in 0..n_major {
        for j in 0..n_minor {
            faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            faces.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    TriMesh::new(vertices, faces)
}

/// Which diagonal splits each square cell of a [`grid`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Diagonals {
    /// Every cell along the diagonal from its lower-left to its upper-right
    /// corner (the mesh is anisotropic along that direction).
    Uniform,
    /// Cell `(i, j)` along the lower-left to upper-right diagonal when `i + j`
    /// is even, along the other one when it is odd (a checkerboard: no
    /// preferred direction).
    Alternating,
}

/// A planar grid of `nx x ny` vertices (`nx, ny >= 2`) spanning the rectangle
/// `[min[0], max[0]] x [min[1], max[1]]` of the plane z = 0.
///
/// Vertex `i + nx * j` is at `(min[0] + (max[0] - min[0]) * i / (nx - 1),
/// min[1] + (max[1] - min[1]) * j / (ny - 1), 0)` (x varies fastest). Each of
/// the `(nx - 1) (ny - 1)` cells, in the same order, gives two faces split as
/// `diagonals` says; normals along `+z`. Open: one boundary loop through the
/// `2 (nx + ny) - 4` border vertices, Euler characteristic 1.
pub fn grid(
    nx: usize,
    ny: usize,
    min: [f64; 2],
    max: [f64; 2],
    diagonals: Diagonals,
) -> Result<TriMesh, MeshError> {
    if nx < 2 || ny < 2 {
        return Err(MeshError::InvalidArgument(format!(
            "grid: {nx} x {ny} vertices asked for; a grid needs at least 2 x 2"
        )));
    }
    if !(0..2).all(|d| min[d].is_finite() && max[d].is_finite() && min[d] < max[d]) {
        return Err(MeshError::InvalidArgument(format!(
            "grid: rectangle from {min:?} to {max:?}; each side needs finite bounds with min < max"
        )));
    }
    let coord =
        |d: usize, i: usize, n: usize| min[d] + (max[d] - min[d]) * i as f64 / (n - 1) as f64;
    let mut vertices = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            vertices.push([coord(0, i, nx), coord(1, j, ny), 0.0]);
        }
    }
    let id = |i: usize, j: usize| j * nx + i;
    let mut faces = Vec::with_capacity(2 * (nx - 1) * (ny - 1));
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let (p, q, r, s) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if diagonals == Diagonals::Alternating && (i + j) % 2 == 1 {
                faces.extend([[p, q, s], [q, r, s]]);
            } else {
                faces.extend([[p, q, r], [p, r, s]]);
            }
        }
    }
    TriMesh::new(vertices, faces)
}

/// A planar triangular lattice of `nx x ny` vertices (`nx, ny >= 2`): rows of
/// `nx` vertices `spacing` apart, `row_height` apart from each other, odd rows
/// shifted by half a spacing. Equilateral when `row_height = spacing *
/// sqrt(3) / 2`; obtuse (one angle near 180 degrees) when `row_height` is
/// much smaller than `spacing`.
///
/// Vertex `i + nx * j` is at `(spacing * (i + (j odd ? 0.5 : 0)),
/// row_height * j, 0)`. Each strip between rows `j` and `j + 1` is split into
/// `2 (nx - 1)` triangles with base `spacing` (the cell order of [`grid`]);
/// normals along `+z`. Open: one boundary loop through the `2 (nx + ny) - 4`
/// border vertices, Euler characteristic 1.
pub fn triangular_lattice(
    nx: usize,
    ny: usize,
    spacing: f64,
    row_height: f64,
) -> Result<TriMesh, MeshError> {
    if nx < 2 || ny < 2 {
        return Err(MeshError::InvalidArgument(format!(
            "triangular_lattice: {nx} x {ny} vertices asked for; a lattice needs at least 2 x 2"
        )));
    }
    if !(spacing > 0.0 && spacing.is_finite() && row_height > 0.0 && row_height.is_finite()) {
        return Err(MeshError::InvalidArgument(format!(
            "triangular_lattice: spacing {spacing} and row height {row_height}; both must be finite and positive"
        )));
    }
    let mut vertices = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        let shift = 0.5 * (j % 2) as f64;
        for i in 0..nx {
            vertices.push([spacing * (i as f64 + shift), row_height * j as f64, 0.0]);
        }
    }
    let id = |i: usize, j: usize| j * nx + i;
    let mut faces = Vec::with_capacity(2 * (nx - 1) * (ny - 1));
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            if j % 2 == 0 {
                faces.push([id(i, j), id(i + 1, j), id(i, j + 1)]);
                faces.push([id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
            } else {
                faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                faces.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
    }
    TriMesh::new(vertices, faces)
}

/// The unit right triangle: vertices `(0, 0, 0)`, `(1, 0, 0)`, `(0, 1, 0)`
/// (legs 1, hypotenuse sqrt(2)), the one face `[0, 1, 2]` with normal +z:
/// the smallest open surface, one boundary loop.
pub fn right_triangle() -> TriMesh {
    TriMesh::new(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        vec![[0, 1, 2]],
    )
    .expect("the triangle's constant vertices and face are valid")
}

/// The corner tetrahedron with vertices `(0, 0, 0)`, `(1, 0, 0)`, `(0, 1, 0)`,
/// `(0, 0, 1)` (in that order): the smallest closed surface, 4 faces, normals
/// outward.
pub fn tetrahedron() -> TriMesh {
    TriMesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ],
        vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
    )
    .expect("the tetrahedron's constant vertices and faces are valid")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{face_normals, total_area};
    use crate::topology::{
        boundary_loops, connected_components, euler_characteristic, non_manifold_edges,
    };
    use crate::vec3::{dot, sub};
    use std::collections::HashSet;

    fn closed_surfaces() -> Vec<(&'static str, TriMesh, i64)> {
        vec![
            ("icosphere(0)", icosphere(0).unwrap(), 2),
            ("icosphere(3)", icosphere(3).unwrap(), 2),
            (
                "icosphere_flat(2)",
                icosphere_flat_subdivided(2).unwrap(),
                2,
            ),
            ("uv_sphere(7, 5)", uv_sphere(7, 5).unwrap(), 2),
            ("uv_sphere(3, 2)", uv_sphere(3, 2).unwrap(), 2),
            ("torus(9, 5)", torus(9, 5, 2.0, 0.7).unwrap(), 0),
            ("tetrahedron", tetrahedron(), 2),
        ]
    }

    /// The closed surfaces are watertight with consistently oriented faces:
    /// every directed edge appears once, and its reverse once.
    #[test]
    fn closed_surfaces_are_oriented_manifolds_with_the_right_euler_characteristic() {
        for (name, mesh, chi) in closed_surfaces() {
            assert_eq!(euler_characteristic(&mesh), chi, "{name}");
            assert!(boundary_loops(&mesh).is_empty(), "{name}");
            assert!(non_manifold_edges(&mesh).is_empty(), "{name}");
            assert_eq!(connected_components(&mesh).count, 1, "{name}");
            let mut directed = HashSet::new();
            for f in mesh.faces() {
                for k in 0..3 {
                    assert!(
                        directed.insert((f[k], f[(k + 1) % 3])),
                        "{name}: edge twice in one direction"
                    );
                }
            }
            for &(a, b) in &directed {
                assert!(
                    directed.contains(&(b, a)),
                    "{name}: edge {a}-{b} has one side"
                );
            }
        }
    }

    /// Outward: each face normal points away from the nearest point of the
    /// sphere's centre (or the torus' core circle, or the tetrahedron's
    /// centroid).
    #[test]
    fn face_normals_point_outward() {
        for (name, mesh, _) in closed_surfaces() {
            let v = mesh.vertices();
            for (f, n) in mesh.faces().iter().zip(face_normals(&mesh)) {
                let c: [f64; 3] =
                    std::array::from_fn(|d| (v[f[0]][d] + v[f[1]][d] + v[f[2]][d]) / 3.0);
                let inside = if name.starts_with("torus") {
                    let rho = (c[0] * c[0] + c[1] * c[1]).sqrt();
                    [2.0 * c[0] / rho, 2.0 * c[1] / rho, 0.0]
                } else if name == "tetrahedron" {
                    [0.25; 3]
                } else {
                    [0.0; 3]
                };
                assert!(
                    dot(n, sub(c, inside)) > 0.0,
                    "{name}: face {f:?} faces inward"
                );
            }
        }
    }

    #[test]
    fn vertex_and_face_counts_follow_the_formulas() {
        for s in 0..4 {
            for mesh in [icosphere(s).unwrap(), icosphere_flat_subdivided(s).unwrap()] {
                assert_eq!(mesh.n_vertices(), 10 * 4usize.pow(s as u32) + 2);
                assert_eq!(mesh.n_faces(), 20 * 4usize.pow(s as u32));
            }
        }
        for s in 0..4 {
            let mesh = octasphere(s).unwrap();
            assert_eq!(mesh.n_vertices(), 4usize.pow(s as u32 + 1) + 2);
            assert_eq!(mesh.n_faces(), 8 * 4usize.pow(s as u32));
        }
        let uv = uv_sphere(8, 5).unwrap();
        assert_eq!((uv.n_vertices(), uv.n_faces()), (8 * 4 + 2, 2 * 8 * 4));
        let t = torus(6, 4, 1.0, 0.25).unwrap();
        assert_eq!((t.n_vertices(), t.n_faces()), (24, 48));
        for diagonals in [Diagonals::Uniform, Diagonals::Alternating] {
            let g = grid(5, 3, [0.0, 0.0], [1.0, 1.0], diagonals).unwrap();
            assert_eq!((g.n_vertices(), g.n_faces()), (15, 16));
        }
        let l = triangular_lattice(4, 6, 1.0, 0.8).unwrap();
        assert_eq!((l.n_vertices(), l.n_faces()), (24, 30));
    }

    /// Both icosphere variants share their vertices up to one subdivision
    /// and all their faces; a coarser icosphere is a prefix of a finer one.
    #[test]
    fn icospheres_share_faces_and_coarse_vertices() {
        let (fine, flat) = (icosphere(3).unwrap(), icosphere_flat_subdivided(3).unwrap());
        assert_eq!(fine.faces(), flat.faces());
        let coarse = icosphere(1).unwrap();
        for (p, q) in coarse.vertices().iter().zip(flat.vertices()) {
            assert!(sub(*p, *q).iter().all(|x| x.abs() < 1e-15));
        }
        assert_eq!(coarse.vertices(), &fine.vertices()[..coarse.n_vertices()]);
        let moved = fine
            .vertices()
            .iter()
            .zip(flat.vertices())
            .filter(|(p, q)| sub(**p, **q).iter().any(|x| x.abs() > 1e-6))
            .count();
        assert!(moved > 0, "from two subdivisions on the variants differ");
        for mesh in [&fine, &flat] {
            assert!(mesh
                .vertices()
                .iter()
                .all(|p| (dot(*p, *p) - 1.0).abs() < 1e-14));
        }
    }

    /// Inscribed polyhedra: the area grows towards 4 pi from below, with an
    /// error shrinking 3-4 times per subdivision (O(h^2)).
    #[test]
    fn sphere_areas_converge_to_4_pi() {
        let errors: Vec<f64> = (0..6)
            .map(|s| 4.0 * PI - total_area(&icosphere(s).unwrap()))
            .collect();
        for w in errors.windows(2) {
            assert!(w[1] > 0.0 && w[1] < w[0] / 3.0, "{errors:?}");
        }
        assert!(errors[5] < 1e-3 * 4.0 * PI, "{errors:?}");
        let octa_error = 4.0 * PI - total_area(&octasphere(5).unwrap());
        assert!(
            octa_error > 0.0 && octa_error < 1e-2 * 4.0 * PI,
            "{octa_error}"
        );
        let uv_error = 4.0 * PI - total_area(&uv_sphere(256, 128).unwrap());
        assert!(uv_error > 0.0 && uv_error < 1e-3 * 4.0 * PI, "{uv_error}");
        let torus_area = total_area(&torus(256, 128, 2.0, 0.5).unwrap());
        assert!((torus_area / (4.0 * PI * PI * 2.0 * 0.5) - 1.0).abs() < 1e-3);
    }

    #[test]
    fn uv_sphere_follows_its_numbering() {
        let (n_lon, n_lat) = (6, 4);
        let mesh = uv_sphere(n_lon, n_lat).unwrap();
        let v = mesh.vertices();
        assert_eq!(v[0], [0.0, 0.0, 1.0]);
        assert_eq!(v[v.len() - 1], [0.0, 0.0, -1.0]);
        for ring in 1..n_lat {
            for k in 0..n_lon {
                let p = v[1 + (ring - 1) * n_lon + k];
                let theta = PI * ring as f64 / n_lat as f64;
                assert!((p[2] - theta.cos()).abs() < 1e-15);
                let phi = p[1].atan2(p[0]).rem_euclid(TAU);
                assert!((phi - TAU * k as f64 / n_lon as f64).abs() < 1e-12);
            }
        }
    }

    /// The planar meshes: normals +z, vertex `i + nx j` where the formula
    /// puts it, total area of the rectangle (grid), one boundary loop through
    /// every border vertex.
    #[test]
    fn planar_meshes_face_up_and_have_one_boundary_loop() {
        let (nx, ny) = (6, 4);
        let meshes = [
            grid(nx, ny, [-1.0, 2.0], [1.5, 3.0], Diagonals::Uniform).unwrap(),
            grid(nx, ny, [-1.0, 2.0], [1.5, 3.0], Diagonals::Alternating).unwrap(),
            triangular_lattice(nx, ny, 0.5, 0.5 * 0.75f64.sqrt()).unwrap(),
            triangular_lattice(nx, ny, 1.0, 0.1).unwrap(),
        ];
        for (m, mesh) in meshes.iter().enumerate() {
            assert_eq!(euler_characteristic(mesh), 1);
            assert!(
                face_normals(mesh).iter().all(|n| n[2] > 0.999_999),
                "mesh {m}"
            );
            let loops = boundary_loops(mesh);
            assert_eq!(loops.len(), 1, "mesh {m}");
            assert_eq!(loops[0].len(), 2 * (nx + ny) - 4, "mesh {m}");
            let on_border = |k: usize| {
                let (i, j) = (k % nx, k / nx);
                i == 0 || j == 0 || i == nx - 1 || j == ny - 1
            };
            assert!(loops[0].iter().all(|&k| on_border(k)), "mesh {m}");
        }
        for mesh in &meshes[..2] {
            assert!((total_area(mesh) - 2.5).abs() < 1e-12);
            assert_eq!(mesh.vertices()[0], [-1.0, 2.0, 0.0]);
            assert_eq!(mesh.vertices()[nx + 1], [-0.5, 2.0 + 1.0 / 3.0, 0.0]);
            assert_eq!(mesh.vertices()[nx * ny - 1], [1.5, 3.0, 0.0]);
        }
        let uniform = &meshes[0];
        let alternating = &meshes[1];
        assert_eq!(uniform.faces()[0], [0, 1, nx + 1]);
        assert_ne!(
            uniform.faces()[2],
            alternating.faces()[2],
            "cell (1, 0) is split the other way"
        );
        let lattice = &meshes[2];
        assert_eq!(
            lattice.vertices()[nx + 1],
            [0.75, 0.5 * 0.75f64.sqrt(), 0.0]
        );
    }

    /// Equilateral when the row height is `sqrt(3) / 2` of the spacing.
    #[test]
    fn the_lattice_can_be_equilateral() {
        let mesh = triangular_lattice(5, 5, 2.0, 3f64.sqrt()).unwrap();
        let v = mesh.vertices();
        for f in mesh.faces() {
            for k in 0..3 {
                let e = sub(v[f[k]], v[f[(k + 1) % 3]]);
                assert!((dot(e, e).sqrt() - 2.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn impossible_sizes_are_errors_not_panics() {
        let bad = [
            icosphere(MAX_SUBDIVISIONS + 1).err(),
            octasphere(MAX_SUBDIVISIONS + 1).err(),
            uv_sphere(2, 5).err(),
            uv_sphere(5, 1).err(),
            torus(2, 5, 1.0, 0.5).err(),
            torus(5, 5, 0.5, 1.0).err(),
            torus(5, 5, f64::INFINITY, 1.0).err(),
            grid(1, 5, [0.0; 2], [1.0; 2], Diagonals::Uniform).err(),
            grid(3, 3, [0.0; 2], [0.0, 1.0], Diagonals::Uniform).err(),
            grid(3, 3, [0.0; 2], [f64::NAN, 1.0], Diagonals::Uniform).err(),
            triangular_lattice(3, 1, 1.0, 1.0).err(),
            triangular_lattice(3, 3, -1.0, 1.0).err(),
        ];
        for (k, e) in bad.into_iter().enumerate() {
            assert!(
                matches!(e, Some(MeshError::InvalidArgument(_))),
                "case {k}: {e:?}"
            );
        }
    }
}
