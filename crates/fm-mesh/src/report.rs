//! What is unusual about a valid mesh, measured once and explained in words.
//!
//! [`crate::TriMesh`] accepts "hard but valid" input (several components,
//! boundaries, non-manifold edges, degenerate or duplicate faces, unused
//! vertices); [`MeshReport`] counts each of these so callers can warn or
//! refuse, and [`crate::preprocess`] can repair some of them.

use crate::geometry::{
    bounding_box, total_area, zero_area_faces, BoundingBox, DEFAULT_ZERO_AREA_REL_TOL,
};
use crate::topology::{
    boundary_curves, connected_components, duplicate_faces, edge_lengths, edges,
    non_manifold_vertices, unreferenced_vertices,
};
use crate::TriMesh;

/// Counts and measures of one mesh. Formatting (text, JSON) is the caller's.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshReport {
    /// Vertices, including unreferenced ones.
    pub n_vertices: usize,
    /// Triangles.
    pub n_faces: usize,
    /// Unique undirected edges.
    pub n_edges: usize,
    /// Connected components (through faces; unreferenced vertices excluded).
    pub n_components: usize,
    /// Closed boundary loops ([`crate::topology::boundary_loops`]).
    pub n_boundary_loops: usize,
    /// Edges with exactly one face.
    pub n_boundary_edges: usize,
    /// Edges with more than two faces.
    pub n_non_manifold_edges: usize,
    /// Vertices whose faces are not a single fan.
    pub n_non_manifold_vertices: usize,
    /// Faces of zero area ([`crate::geometry::zero_area_faces`] with
    /// [`DEFAULT_ZERO_AREA_REL_TOL`]).
    pub n_degenerate_faces: usize,
    /// Faces repeating the vertex set of an earlier face.
    pub n_duplicate_faces: usize,
    /// Vertices used by no face.
    pub n_unreferenced_vertices: usize,
    /// Total surface area.
    pub area: f64,
    /// Mean length of the unique edges.
    pub mean_edge_length: f64,
    /// Bounding-box corner with the smallest coordinates.
    pub bbox_min: [f64; 3],
    /// Bounding-box corner with the largest coordinates.
    pub bbox_max: [f64; 3],
    /// `V - E + F` over referenced vertices.
    pub euler_characteristic: i64,
    /// No non-manifold edge and no non-manifold vertex.
    pub is_manifold: bool,
    /// No boundary edge.
    pub is_closed: bool,
}

impl MeshReport {
    /// Measure `mesh` (linear time and memory in its size).
    pub fn of(mesh: &TriMesh) -> MeshReport {
        let all_edges = edges(mesh);
        let n_boundary_edges = all_edges.iter().filter(|e| e.faces.len() == 1).count();
        let n_non_manifold_edges = all_edges.iter().filter(|e| e.faces.len() > 2).count();
        let total_length: f64 = edge_lengths(mesh, &all_edges).iter().sum();
        let n_non_manifold_vertices = non_manifold_vertices(mesh).len();
        let n_unreferenced_vertices = unreferenced_vertices(mesh).len();
        // Same as topology::euler_characteristic, without rebuilding the edges.
        let euler_characteristic = (mesh.n_vertices() - n_unreferenced_vertices) as i64
            - all_edges.len() as i64
            + mesh.n_faces() as i64;
        let BoundingBox { min, max } = bounding_box(mesh);
        MeshReport {
            n_vertices: mesh.n_vertices(),
            n_faces: mesh.n_faces(),
            n_edges: all_edges.len(),
            n_components: connected_components(mesh).count,
            n_boundary_loops: boundary_curves(mesh).loops.len(),
            n_boundary_edges,
            n_non_manifold_edges,
            n_non_manifold_vertices,
            n_degenerate_faces: zero_area_faces(mesh, DEFAULT_ZERO_AREA_REL_TOL).len(),
            n_duplicate_faces: duplicate_faces(mesh).len(),
            n_unreferenced_vertices,
            area: total_area(mesh),
            mean_edge_length: total_length / all_edges.len() as f64,
            bbox_min: min,
            bbox_max: max,
            euler_characteristic,
            is_manifold: n_non_manifold_edges == 0 && n_non_manifold_vertices == 0,
            is_closed: n_boundary_edges == 0,
        }
    }

    /// Total genus over all components, `(2c - b - chi) / 2`, for a
    /// manifold mesh (assumed orientable); `None` if the mesh is not
    /// manifold or the count is not a whole non-negative number (a
    /// non-orientable surface).
    pub fn genus(&self) -> Option<i64> {
        if !self.is_manifold {
            return None;
        }
        let twice =
            2 * self.n_components as i64 - self.n_boundary_loops as i64 - self.euler_characteristic;
        (twice >= 0 && twice % 2 == 0).then_some(twice / 2)
    }

    /// One sentence per unusual property, saying what it means for matching
    /// and what to do; empty for a clean, closed, connected manifold.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        let plural = |n: usize, one: &str, many: &str| {
            if n == 1 {
                format!("1 {one}")
            } else {
                format!("{n} {many}")
            }
        };
        if self.n_components > 1 {
            out.push(format!(
                "{} (matching assumes one; consider --largest-component)",
                plural(
                    self.n_components,
                    "connected component",
                    "connected components"
                )
            ));
        }
        if self.n_unreferenced_vertices > 0 {
            out.push(format!(
                "{} used by no face (they get no area and an arbitrary match; they are dropped by default preprocessing)",
                plural(
                    self.n_unreferenced_vertices,
                    "vertex is",
                    "vertices are"
                )
            ));
        }
        if self.n_non_manifold_edges > 0 {
            out.push(format!(
                "{} shared by more than two faces (non-manifold; the cotangent Laplacian is unreliable there, consider the intrinsic Laplacian)",
                plural(self.n_non_manifold_edges, "edge is", "edges are")
            ));
        }
        if self.n_non_manifold_vertices > 0 {
            out.push(format!(
                "{} whose faces do not form a single fan (non-manifold; consider the intrinsic Laplacian)",
                plural(self.n_non_manifold_vertices, "vertex", "vertices")
            ));
        }
        if self.n_degenerate_faces > 0 {
            out.push(format!(
                "{} zero area (degenerate; the cotangent Laplacian ignores them, the intrinsic Laplacian handles them better)",
                plural(self.n_degenerate_faces, "face has", "faces have")
            ));
        }
        if self.n_duplicate_faces > 0 {
            out.push(format!(
                "{} the same vertices as an earlier face (duplicates double the area and weights there; remove them)",
                plural(self.n_duplicate_faces, "face repeats", "faces repeat")
            ));
        }
        if !self.is_closed {
            out.push(format!(
                "the surface is open: {} in {} (partial shapes match less reliably near the boundary)",
                plural(self.n_boundary_edges, "boundary edge", "boundary edges"),
                plural(self.n_boundary_loops, "loop", "loops")
            ));
        }
        if self.area <= 0.0 || !self.area.is_finite() {
            out.push(format!(
                "the total area is {} (the mesh is degenerate and cannot be scaled to unit area)",
                self.area
            ));
        }
        out
    }
}
