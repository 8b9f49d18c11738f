//! What is unusual about a valid mesh, measured once and explained in words.
//!
//! [`crate::TriMesh`] accepts "hard but valid" input (several components,
//! boundaries, non-manifold edges, degenerate or duplicate faces, unused
//! vertices); [`MeshReport`] counts each of these so callers can warn or
//! refuse, and [`crate::preprocess`] can repair some of them.

use crate::geometry::{
    bounding_box, corner_angles, face_areas, total_area, zero_area_faces, BoundingBox,
    DEFAULT_ZERO_AREA_REL_TOL,
};
use crate::preprocess::DEFAULT_WELD_TOLERANCE;
use crate::spatial::clusters_within;
use crate::topology::{
    boundary_curves, connected_components, duplicate_faces, edge_lengths, edges,
    non_manifold_vertices, unreferenced_vertices,
};
use crate::TriMesh;

/// A face with a corner below this angle (1 degree, in radians) is a sliver.
pub const SLIVER_ANGLE: f64 = std::f64::consts::PI / 180.0;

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
    /// Vertices within [`DEFAULT_WELD_TOLERANCE`] of the bounding-box
    /// diagonal of a lower-numbered vertex: what preprocessing welds.
    pub n_coincident_vertices: usize,
    /// Of those, the ones on a boundary edge: copies along an unwelded seam.
    pub n_seam_vertices: usize,
    /// Faces with two corners on one point (within the weld tolerance):
    /// collapsed to a line or a point.
    pub n_collapsed_faces: usize,
    /// Components other than the largest (by area), and their vertices:
    /// floating debris.
    pub n_debris_components: usize,
    pub n_debris_vertices: usize,
    /// Faces of non-zero area with a corner below [`SLIVER_ANGLE`]: needles
    /// (largest angle at most 120 degrees) and caps (above).
    pub n_needles: usize,
    pub n_caps: usize,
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
        let bbox = bounding_box(mesh);
        let BoundingBox { min, max } = bbox;
        let cluster = clusters_within(mesh.vertices(), DEFAULT_WELD_TOLERANCE * bbox.diagonal());
        let mut on_boundary = vec![false; mesh.n_vertices()];
        for e in all_edges.iter().filter(|e| e.faces.len() == 1) {
            on_boundary[e.vertices[0]] = true;
            on_boundary[e.vertices[1]] = true;
        }
        let coincident: Vec<usize> = (0..mesh.n_vertices())
            .filter(|&v| cluster[v] != v)
            .collect();
        let n_collapsed_faces = mesh
            .faces()
            .iter()
            .filter(|f| {
                let [a, b, c] = f.map(|v| cluster[v]);
                a == b || b == c || a == c
            })
            .count();
        let components = connected_components(mesh);
        let (n_debris_components, n_debris_vertices) = debris(mesh, &components);
        let areas = face_areas(mesh);
        let mean_area = areas.iter().sum::<f64>() / areas.len() as f64;
        let (mut n_needles, mut n_caps) = (0, 0);
        for (angles, &area) in corner_angles(mesh).iter().zip(&areas) {
            let smallest = angles.iter().copied().fold(f64::INFINITY, f64::min);
            if area > DEFAULT_ZERO_AREA_REL_TOL * mean_area && smallest < SLIVER_ANGLE {
                if angles
                    .iter()
                    .any(|&a| a > 2.0 * std::f64::consts::FRAC_PI_3)
                {
                    n_caps += 1;
                } else {
                    n_needles += 1;
                }
            }
        }
        MeshReport {
            n_vertices: mesh.n_vertices(),
            n_faces: mesh.n_faces(),
            n_edges: all_edges.len(),
            n_components: components.count,
            n_boundary_loops: boundary_curves(mesh).loops.len(),
            n_boundary_edges,
            n_non_manifold_edges,
            n_non_manifold_vertices,
            n_degenerate_faces: zero_area_faces(mesh, DEFAULT_ZERO_AREA_REL_TOL).len(),
            n_duplicate_faces: duplicate_faces(mesh).len(),
            n_unreferenced_vertices,
            n_coincident_vertices: coincident.len(),
            n_seam_vertices: coincident.iter().filter(|&&v| on_boundary[v]).count(),
            n_collapsed_faces,
            n_debris_components,
            n_debris_vertices,
            n_needles,
            n_caps,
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
        if self.n_coincident_vertices > 0 {
            out.push(format!(
                "{} on the point of a lower-numbered vertex ({} of them on a boundary: unwelded seams); fm match welds those on a boundary or on a collapsed face (each takes the match of the vertex it is welded to) and keeps the others apart (a self-contact of an intact surface)",
                plural(self.n_coincident_vertices, "vertex lies", "vertices lie"),
                self.n_seam_vertices
            ));
        }
        if self.n_collapsed_faces > 0 {
            out.push(format!(
                "{} collapsed (two corners on one point); fm match drops them after welding",
                plural(self.n_collapsed_faces, "face is", "faces are")
            ));
        }
        if self.n_components > 1 {
            out.push(format!(
                "{} ({} small ones with {} vertices: debris); fm match matches the largest (by area) and gives the others' vertices the match of their nearest matched vertex",
                plural(
                    self.n_components,
                    "connected component",
                    "connected components"
                ),
                self.n_debris_components,
                self.n_debris_vertices
            ));
        }
        if self.n_needles + self.n_caps > 0 {
            out.push(format!(
                "{} and {} (slivers: a corner below 1 degree); the default intrinsic Laplacian handles them, the cotangent one gets huge weights there",
                plural(self.n_needles, "needle triangle", "needle triangles"),
                plural(self.n_caps, "cap triangle", "cap triangles")
            ));
        }
        if self.n_unreferenced_vertices > 0 {
            out.push(format!(
                "{} used by no face (they get no area; fm match drops them and gives them the match of their nearest matched vertex)",
                plural(
                    self.n_unreferenced_vertices,
                    "vertex is",
                    "vertices are"
                )
            ));
        }
        if self.n_non_manifold_edges > 0 {
            out.push(format!(
                "{} shared by more than two faces (non-manifold; the default intrinsic Laplacian handles them, the cotangent one is unreliable there)",
                plural(self.n_non_manifold_edges, "edge is", "edges are")
            ));
        }
        if self.n_non_manifold_vertices > 0 {
            out.push(format!(
                "{} whose faces do not form a single fan (non-manifold; the default intrinsic Laplacian handles them)",
                plural(self.n_non_manifold_vertices, "vertex", "vertices")
            ));
        }
        if self.n_degenerate_faces > 0 {
            out.push(format!(
                "{} zero area (degenerate; collapsed ones are welded away, the default intrinsic Laplacian mollifies the rest)",
                plural(self.n_degenerate_faces, "face has", "faces have")
            ));
        }
        if self.n_duplicate_faces > 0 {
            out.push(format!(
                "{} the same vertices as an earlier face (duplicates double the area and weights there; fm match drops them)",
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

/// Components other than the largest (as preprocessing chooses it), and
/// their vertex count.
fn debris(mesh: &TriMesh, components: &crate::topology::Components) -> (usize, usize) {
    if components.count < 2 {
        return (0, 0);
    }
    let (best, n_vertices) = crate::preprocess::largest_component(mesh, components);
    (
        components.count - 1,
        n_vertices.iter().sum::<usize>() - n_vertices[best],
    )
}
