//! Per-face and per-vertex geometric quantities.

use crate::vec3::{cross, distance, dot, norm, normalized, sub};
use crate::TriMesh;

/// Area of each triangle, #F.
pub fn face_areas(mesh: &TriMesh) -> Vec<f64> {
    let v = mesh.vertices();
    mesh.faces()
        .iter()
        .map(|&[a, b, c]| 0.5 * norm(cross(sub(v[b], v[a]), sub(v[c], v[a]))))
        .collect()
}

/// Unit normal of each triangle, #F by 3 (zero for zero-area faces).
pub fn face_normals(mesh: &TriMesh) -> Vec<[f64; 3]> {
    let v = mesh.vertices();
    mesh.faces()
        .iter()
        .map(|&[a, b, c]| normalized(cross(sub(v[b], v[a]), sub(v[c], v[a]))).unwrap_or([0.0; 3]))
        .collect()
}

/// Lumped (barycentric) vertex areas, #V: a third of the area of the faces
/// around each vertex. They sum to the surface area; unreferenced vertices get 0.
pub fn vertex_areas(mesh: &TriMesh) -> Vec<f64> {
    let mut areas = vec![0.0; mesh.n_vertices()];
    for (f, area) in mesh.faces().iter().zip(face_areas(mesh)) {
        for &i in f {
            areas[i] += area / 3.0;
        }
    }
    areas
}

/// Total surface area.
pub fn total_area(mesh: &TriMesh) -> f64 {
    face_areas(mesh).iter().sum()
}

/// Default `rel_tol` of [`zero_area_faces`]: a face counts as degenerate when
/// its area is at most `1e-12` times the mean face area. Rounding makes an
/// exactly collinear face come out around `1e-16` relative, far below; any
/// face a user would call a triangle is far above.
pub const DEFAULT_ZERO_AREA_REL_TOL: f64 = 1e-12;

/// Faces whose area is at most `rel_tol` times the mean face area, ascending
/// (use [`DEFAULT_ZERO_AREA_REL_TOL`] unless you have a reason). Relative, so
/// the answer does not depend on the mesh's scale; if every face has zero
/// area, every face is listed.
pub fn zero_area_faces(mesh: &TriMesh, rel_tol: f64) -> Vec<usize> {
    let areas = face_areas(mesh);
    let mean = areas.iter().sum::<f64>() / areas.len() as f64;
    let threshold = rel_tol * mean;
    areas
        .iter()
        .enumerate()
        .filter(|&(_, &a)| a <= threshold)
        .map(|(f, _)| f)
        .collect()
}

/// Interior angle (radians) at each corner, #F by 3: `angles[f][k]` is the
/// angle at vertex `faces[f][k]`. Computed as `atan2(|u x w|, u . w)`, which
/// stays accurate for needle triangles; the three angles of a
/// non-degenerate face sum to pi. A corner whose two edges have zero length
/// gets angle 0.
pub fn corner_angles(mesh: &TriMesh) -> Vec<[f64; 3]> {
    let v = mesh.vertices();
    mesh.faces()
        .iter()
        .map(|f| {
            std::array::from_fn(|k| {
                let p = v[f[k]];
                let u = sub(v[f[(k + 1) % 3]], p);
                let w = sub(v[f[(k + 2) % 3]], p);
                norm(cross(u, w)).atan2(dot(u, w))
            })
        })
        .collect()
}

/// Axis-aligned bounding box of the vertex positions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundingBox {
    /// Smallest x, y, z.
    pub min: [f64; 3],
    /// Largest x, y, z.
    pub max: [f64; 3],
}

impl BoundingBox {
    /// Length of the box diagonal.
    pub fn diagonal(&self) -> f64 {
        distance(self.max, self.min)
    }

    /// Midpoint of the box.
    pub fn center(&self) -> [f64; 3] {
        std::array::from_fn(|d| 0.5 * self.min[d] + 0.5 * self.max[d])
    }
}

/// Bounding box of all vertices (unreferenced ones included: they are part of
/// the data the user gave).
pub fn bounding_box(mesh: &TriMesh) -> BoundingBox {
    let mut min = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    for p in mesh.vertices() {
        for d in 0..3 {
            min[d] = min[d].min(p[d]);
            max[d] = max[d].max(p[d]);
        }
    }
    BoundingBox { min, max }
}

/// Area-weighted centroid `sum_i a_i x_i / sum_i a_i` with `a_i` the lumped
/// vertex areas ([`vertex_areas`]); the same point as the area centroid of
/// the surface's vertices in pyFM (`center_mass`). Unreferenced vertices have
/// weight 0. If the total area is 0, the plain mean of the referenced
/// vertices is returned instead.
pub fn area_weighted_centroid(mesh: &TriMesh) -> [f64; 3] {
    let v = mesh.vertices();
    // Sum offsets from a nearby point: a mesh far from the origin would
    // otherwise lose digits to the large common offset.
    let reference = bounding_box(mesh).center();
    let weights = vertex_areas(mesh);
    let total: f64 = weights.iter().sum();
    let mut weights = weights;
    if total <= 0.0 || !total.is_finite() {
        weights = vec![0.0; v.len()];
        for f in mesh.faces() {
            for &i in f {
                weights[i] = 1.0;
            }
        }
    }
    let total: f64 = weights.iter().sum();
    let mut acc = [0.0; 3];
    for (p, &w) in v.iter().zip(&weights) {
        for d in 0..3 {
            acc[d] += w * (p[d] - reference[d]);
        }
    }
    std::array::from_fn(|d| reference[d] + acc[d] / total)
}
