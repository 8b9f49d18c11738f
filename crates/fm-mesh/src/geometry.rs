//! Per-face and per-vertex geometric quantities.

use crate::TriMesh;

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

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
        .map(|&[a, b, c]| {
            let n = cross(sub(v[b], v[a]), sub(v[c], v[a]));
            let l = norm(n);
            if l > 0.0 {
                [n[0] / l, n[1] / l, n[2] / l]
            } else {
                [0.0; 3]
            }
        })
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
