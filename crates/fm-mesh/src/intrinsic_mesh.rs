//! A triangulation known by its edge lengths only.
//!
//! Both the extrinsic mesh and the intrinsic-Delaunay triangulation of
//! [`crate::laplacian::intrinsic`] are described by faces plus per-face edge
//! lengths; every intrinsic computation (cotan Laplacian, heat-method
//! gradients and divergences) is written once against this type.

use crate::laplacian::{assemble_stiffness, Laplacian, LaplacianKind};
use crate::vec3::distance;
use crate::TriMesh;

/// Faces over `n_vertices` vertices, each with the lengths of its three edges.
///
/// `lengths[f][k]` is the length of the edge of face `f` *opposite* corner
/// `k`, i.e. between `faces[f][(k + 1) % 3]` and `faces[f][(k + 2) % 3]`.
/// Faces may repeat vertex triples (the tufted cover of a non-manifold mesh
/// does); they satisfy the triangle inequality up to rounding.
#[derive(Debug, Clone, PartialEq)]
pub struct IntrinsicMesh {
    /// Number of vertices (the mesh's vertices; intrinsic flips add none).
    pub n_vertices: usize,
    /// Triangles, #F by 3 vertex ids.
    pub faces: Vec<[usize; 3]>,
    /// Edge lengths, #F by 3, `lengths[f][k]` opposite corner `k`.
    pub lengths: Vec<[f64; 3]>,
}

impl IntrinsicMesh {
    /// The mesh as it is, with its Euclidean edge lengths.
    pub fn from_mesh(mesh: &TriMesh) -> Self {
        let v = mesh.vertices();
        let lengths = mesh
            .faces()
            .iter()
            .map(|&f| std::array::from_fn(|k| distance(v[f[(k + 1) % 3]], v[f[(k + 2) % 3]])))
            .collect();
        IntrinsicMesh {
            n_vertices: mesh.n_vertices(),
            faces: mesh.faces().to_vec(),
            lengths,
        }
    }

    /// Area of face `f` by Heron's formula (stable form); 0 for degenerate faces.
    pub fn face_area(&self, f: usize) -> f64 {
        let mut l = self.lengths[f];
        l.sort_by(|a, b| b.total_cmp(a));
        let [a, b, c] = l;
        let p = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c));
        0.25 * p.max(0.0).sqrt()
    }

    /// Cotangent of the angle at corner `k` of face `f` (law of cosines);
    /// 0 for degenerate faces.
    pub fn corner_cotan(&self, f: usize, k: usize) -> f64 {
        let area = self.face_area(f);
        if area <= 0.0 {
            return 0.0;
        }
        let l = self.lengths[f];
        let (a, b, c) = (l[k], l[(k + 1) % 3], l[(k + 2) % 3]);
        // cot = (b^2 + c^2 - a^2) / (4 area)
        (b * b + c * c - a * a) / (4.0 * area)
    }

    /// The cotangent Laplacian of this triangulation: stiffness from the
    /// corner cotangents, lumped mass a third of each face's area.
    pub fn cotan_laplacian(&self, kind: LaplacianKind) -> Laplacian {
        let weights = (0..self.faces.len()).flat_map(|f| {
            (0..3).map(move |k| {
                let face = self.faces[f];
                (
                    face[(k + 1) % 3],
                    face[(k + 2) % 3],
                    0.5 * self.corner_cotan(f, k),
                )
            })
        });
        let stiffness = assemble_stiffness(self.n_vertices, weights);
        let mut mass = vec![0.0; self.n_vertices];
        for (f, face) in self.faces.iter().enumerate() {
            let a = self.face_area(f) / 3.0;
            for &i in face {
                mass[i] += a;
            }
        }
        Laplacian {
            stiffness,
            mass,
            kind,
        }
    }

    /// Mean edge length over face corners (each interior edge counted twice).
    pub fn mean_edge_length(&self) -> f64 {
        let total: f64 = self.lengths.iter().flatten().sum();
        total / (3 * self.lengths.len()).max(1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laplacian::cotan_laplacian;

    #[test]
    fn from_mesh_laplacian_equals_the_extrinsic_cotan_laplacian() {
        // Triangles of many shapes: thin ones at the poles, wider ones at
        // the equator, so the cotangent weights all differ.
        let mesh = crate::primitives::uv_sphere(5, 4).unwrap();
        let a = cotan_laplacian(&mesh);
        let b = IntrinsicMesh::from_mesh(&mesh).cotan_laplacian(LaplacianKind::Cotan);
        let (da, db) = (a.stiffness.to_dense(), b.stiffness.to_dense());
        for (x, y) in da.iter().zip(db.iter()) {
            assert!((x - y).abs() < 1e-12, "{x} vs {y}");
        }
        for (x, y) in a.mass.iter().zip(&b.mass) {
            assert!((x - y).abs() < 1e-12);
        }
    }
}
