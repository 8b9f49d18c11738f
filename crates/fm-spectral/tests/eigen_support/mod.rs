//! Meshes and checks shared by the eigensolver tests.
#![allow(dead_code)]

use fm_mesh::{Laplacian, TriMesh};
use ndarray::{Array2, ArrayView2};
use std::collections::HashMap;

/// The icosahedron subdivided `levels` times, projected on the unit sphere
/// (10 * 4^levels + 2 vertices), shifted by `offset`.
pub fn icosphere(levels: usize, offset: [f64; 3]) -> TriMesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<[f64; 3]> = vec![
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
    let mut f: Vec<[usize; 3]> = vec![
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
    let project = |p: [f64; 3]| {
        let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        [p[0] / r, p[1] / r, p[2] / r]
    };
    for p in v.iter_mut() {
        *p = project(*p);
    }
    for _ in 0..levels {
        let mut midpoints: HashMap<(usize, usize), usize> = HashMap::new();
        let mut mid = |a: usize, b: usize, v: &mut Vec<[f64; 3]>| {
            let key = (a.min(b), a.max(b));
            *midpoints.entry(key).or_insert_with(|| {
                let (p, q) = (v[a], v[b]);
                v.push(project([
                    0.5 * (p[0] + q[0]),
                    0.5 * (p[1] + q[1]),
                    0.5 * (p[2] + q[2]),
                ]));
                v.len() - 1
            })
        };
        let mut next = Vec::with_capacity(4 * f.len());
        for &[a, b, c] in &f {
            let ab = mid(a, b, &mut v);
            let bc = mid(b, c, &mut v);
            let ca = mid(c, a, &mut v);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = next;
    }
    let v = v
        .into_iter()
        .map(|p| [p[0] + offset[0], p[1] + offset[1], p[2] + offset[2]])
        .collect();
    TriMesh::new(v, f).unwrap()
}

/// A regular grid over `[0, a] x [0, b]` with `nx x ny` cells, each cell
/// split along alternating diagonals (so the mesh has no preferred direction).
pub fn grid(a: f64, b: f64, nx: usize, ny: usize) -> TriMesh {
    let mut v = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            v.push([a * i as f64 / nx as f64, b * j as f64 / ny as f64, 0.0]);
        }
    }
    let id = |i: usize, j: usize| j * (nx + 1) + i;
    let mut f = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let (p, q, r, s) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if (i + j).is_multiple_of(2) {
                f.extend([[p, q, r], [p, r, s]]);
            } else {
                f.extend([[p, q, s], [q, r, s]]);
            }
        }
    }
    TriMesh::new(v, f).unwrap()
}

/// Disjoint union of two meshes.
pub fn union(m1: &TriMesh, m2: &TriMesh) -> TriMesh {
    let n1 = m1.n_vertices();
    let mut v = m1.vertices().to_vec();
    v.extend_from_slice(m2.vertices());
    let mut f = m1.faces().to_vec();
    f.extend(m2.faces().iter().map(|&[a, b, c]| [a + n1, b + n1, c + n1]));
    TriMesh::new(v, f).unwrap()
}

/// `max |Phi^T A Phi - I|`.
pub fn orthonormality_error(vectors: ArrayView2<f64>, mass: &[f64]) -> f64 {
    let mut weighted = vectors.to_owned();
    for (mut row, &a) in weighted.rows_mut().into_iter().zip(mass) {
        row *= a;
    }
    let gram: Array2<f64> = vectors.t().dot(&weighted);
    let mut err = 0.0f64;
    for ((i, j), &g) in gram.indexed_iter() {
        let target = if i == j { 1.0 } else { 0.0 };
        err = err.max((g - target).abs());
    }
    err
}

/// Relative residual of each pair (see [`max_relative_residual`]).
pub fn relative_residuals(
    lap: &Laplacian,
    eigenvalues: &[f64],
    vectors: ArrayView2<f64>,
) -> Vec<f64> {
    (0..eigenvalues.len())
        .map(|j| {
            max_relative_residual(
                lap,
                &eigenvalues[j..j + 1],
                vectors.slice(ndarray::s![.., j..j + 1]),
            )
        })
        .collect()
}

/// The largest relative residual over the pairs:
/// `||W phi - lambda A phi||_2 / ((|lambda| + 1) ||A phi||_2)`.
pub fn max_relative_residual(
    lap: &Laplacian,
    eigenvalues: &[f64],
    vectors: ArrayView2<f64>,
) -> f64 {
    let n = lap.mass.len();
    let mut worst = 0.0f64;
    for (j, &lambda) in eigenvalues.iter().enumerate() {
        let phi = vectors.column(j);
        let mut r = vec![0.0; n];
        for (col, column) in lap.stiffness.outer_iterator().enumerate() {
            for (row, &w) in column.iter() {
                r[row] += w * phi[col];
            }
        }
        let mut rn = 0.0;
        let mut an = 0.0;
        for i in 0..n {
            let ap = lap.mass[i] * phi[i];
            rn += (r[i] - lambda * ap).powi(2);
            an += ap * ap;
        }
        worst = worst.max(rn.sqrt() / ((lambda.abs() + 1.0) * an.sqrt()));
    }
    worst
}

/// Scale a mesh to unit total area after centering (area-weighted centroid).
pub fn normalize(mesh: &TriMesh) -> TriMesh {
    let areas = fm_mesh::geometry::vertex_areas(mesh);
    let total: f64 = areas.iter().sum();
    let mut c = [0.0; 3];
    for (p, a) in mesh.vertices().iter().zip(&areas) {
        for d in 0..3 {
            c[d] += a * p[d] / total;
        }
    }
    let s = 1.0 / total.sqrt();
    let v = mesh
        .vertices()
        .iter()
        .map(|p| [(p[0] - c[0]) * s, (p[1] - c[1]) * s, (p[2] - c[2]) * s])
        .collect();
    TriMesh::new(v, mesh.faces().to_vec()).unwrap()
}

/// A shared-data mesh, centered and scaled to unit area.
pub fn shared_mesh(rel: &str) -> TriMesh {
    let path = shared(rel);
    let mesh = fm_mesh::io::read_mesh(std::path::Path::new(&path))
        .unwrap_or_else(|e| panic!("{path}: {e}"));
    normalize(&mesh)
}

/// Path of a file of the shared data folder.
pub fn shared(rel: &str) -> String {
    format!("{}/../../../shared/{rel}", env!("CARGO_MANIFEST_DIR"))
}
