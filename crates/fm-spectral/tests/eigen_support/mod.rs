//! Meshes and checks shared by the eigensolver tests.
#![allow(dead_code)]

use fm_mesh::primitives::{self, Diagonals};
use fm_mesh::{Laplacian, TriMesh};
use ndarray::{Array2, ArrayView2};

/// The icosahedron subdivided `levels` times, projected on the unit sphere
/// (10 * 4^levels + 2 vertices), shifted by `offset`.
pub fn icosphere(levels: usize, offset: [f64; 3]) -> TriMesh {
    let (v, f) = primitives::icosphere(levels).unwrap().into_parts();
    let v = v
        .into_iter()
        .map(|p| fm_mesh::vec3::add(p, offset))
        .collect();
    TriMesh::new(v, f).unwrap()
}

/// A regular grid over `[0, a] x [0, b]` with `nx x ny` cells, each cell
/// split along alternating diagonals (so the mesh has no preferred direction).
pub fn grid(a: f64, b: f64, nx: usize, ny: usize) -> TriMesh {
    primitives::grid(nx + 1, ny + 1, [0.0; 2], [a, b], Diagonals::Alternating).unwrap()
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
    normalize(&fm_test_support::shared_mesh(rel))
}
