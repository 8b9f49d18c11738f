//! Per-face gradients of vertex functions, their rotation in the tangent
//! plane, and the orientation-aware operator `g -> <n x grad f, grad g>`
//! (Ren, Poulenard, Wonka & Ovsjanikov 2018, "Continuous and
//! orientation-preserving correspondences via functional maps").
//!
//! A vertex function is interpolated linearly on each triangle, so its
//! gradient is one vector per face: with `e_k` the edge opposite corner `k`
//! (running counter-clockwise seen from the face's normal side) and `n` the
//! unit normal, the hat function of corner `k` has gradient
//! `n x e_k / (2 area)`.
//!
//! Orientation: the normal of face `[a, b, c]` is `(b - a) x (c - a)`
//! normalized, so it follows the face's winding. `n x v` rotates a tangent
//! vector by +90 degrees about that normal; reversing every face's winding
//! (or mirroring the mesh) flips the sign of every rotated field, which is
//! what makes [`orientation_weak_form`] orientation-aware.

use crate::vec3::{cross, dot, norm, sub};
use crate::{MeshError, TriMesh};

/// The gradients of the three hat functions of each face, #F by 3 by 3:
/// `hat_gradients(mesh)[f][k]` is the gradient on face `f` of the linear
/// function that is 1 at corner `k` (vertex `faces[f][k]`) and 0 at the two
/// others. The three sum to zero. Faces of zero area get zero gradients.
pub fn hat_gradients(mesh: &TriMesh) -> Vec<[[f64; 3]; 3]> {
    let v = mesh.vertices();
    mesh.faces()
        .iter()
        .map(|f| {
            let p = [v[f[0]], v[f[1]], v[f[2]]];
            let twice_normal = cross(sub(p[1], p[0]), sub(p[2], p[0]));
            let twice_area_sq = dot(twice_normal, twice_normal);
            if twice_area_sq.is_nan() || twice_area_sq <= 0.0 {
                return [[0.0; 3]; 3];
            }
            // n x e_k / (2 area) = (2 area n) x e_k / (2 area)^2.
            std::array::from_fn(|k| {
                let e = sub(p[(k + 2) % 3], p[(k + 1) % 3]);
                let g = cross(twice_normal, e);
                [
                    g[0] / twice_area_sq,
                    g[1] / twice_area_sq,
                    g[2] / twice_area_sq,
                ]
            })
        })
        .collect()
}

/// The gradient of the piecewise-linear interpolant of `f` (#V values) on
/// each face, #F by 3 (tangent to the face; zero on zero-area faces).
///
/// Errors: `f` does not have one value per vertex, or a value is not finite.
pub fn face_gradients(mesh: &TriMesh, f: &[f64]) -> Result<Vec<[f64; 3]>, MeshError> {
    check_vertex_function(mesh, f, "face_gradients")?;
    Ok(mesh
        .faces()
        .iter()
        .zip(hat_gradients(mesh))
        .map(|(face, hats)| {
            let mut g = [0.0; 3];
            for (k, hat) in hats.iter().enumerate() {
                for d in 0..3 {
                    g[d] += f[face[k]] * hat[d];
                }
            }
            g
        })
        .collect())
}

/// `n_f x field[f]` for each face `f` (#F by 3): a tangent field rotated by
/// +90 degrees about each face's unit normal (which follows the winding).
/// Zero on zero-area faces.
///
/// Errors: `field` does not have one vector per face.
pub fn rotate_in_faces(mesh: &TriMesh, field: &[[f64; 3]]) -> Result<Vec<[f64; 3]>, MeshError> {
    if field.len() != mesh.n_faces() {
        return Err(MeshError::InvalidArgument(format!(
            "rotate_in_faces: the field has {} vectors but the mesh has {} faces (one per face)",
            field.len(),
            mesh.n_faces()
        )));
    }
    Ok(crate::geometry::face_normals(mesh)
        .iter()
        .zip(field)
        .map(|(&n, &x)| cross(n, x))
        .collect())
}

/// The Galerkin form of `g -> <X, grad g>` for a per-face tangent field `X`
/// (#F by 3), as triplets `(i, j, value)`: entry `(i, j)` is
/// `sum over faces F containing i and j of area_F / 3 * <X_F, grad hat_j>`,
/// that is `integral of hat_i <X, grad hat_j>` exactly (the hats are linear
/// and X constant on each face). For `X = n x grad f` (see
/// [`rotate_in_faces`], [`face_gradients`]) on a closed oriented mesh, the
/// matrix is exactly antisymmetric: the normal component of a rotated
/// gradient is continuous across edges, so `integral of <X, grad (hat_i
/// hat_j)>` vanishes. In a basis `Phi` (A-orthonormal, #V by k), `Phi^T M
/// Phi` is the operator in the basis (`fm_spectral::orientation`).
///
/// Repeated `(i, j)` pairs are not merged (sum them, as sparse assembly does).
/// Errors: `field` does not have one vector per face.
pub fn orientation_weak_form(
    mesh: &TriMesh,
    field: &[[f64; 3]],
) -> Result<Vec<(usize, usize, f64)>, MeshError> {
    if field.len() != mesh.n_faces() {
        return Err(MeshError::InvalidArgument(format!(
            "orientation_weak_form: the field has {} vectors but the mesh has {} faces",
            field.len(),
            mesh.n_faces()
        )));
    }
    let areas = crate::geometry::face_areas(mesh);
    let mut triplets = Vec::with_capacity(9 * mesh.n_faces());
    for (((face, hats), x), area) in mesh
        .faces()
        .iter()
        .zip(hat_gradients(mesh))
        .zip(field)
        .zip(areas)
    {
        for (kj, hat) in hats.iter().enumerate() {
            let value = area / 3.0 * dot(*x, *hat);
            for &i in face {
                triplets.push((i, face[kj], value));
            }
        }
    }
    Ok(triplets)
}

/// The signed volume enclosed by the mesh, `sum over faces of
/// a . (b x c) / 6`: positive when the faces wind counter-clockwise seen
/// from outside (normals point out), negative when they point in. Exact for
/// closed meshes (and independent of the origin); for open meshes it
/// depends on the origin, so center the mesh first.
pub fn signed_volume(mesh: &TriMesh) -> f64 {
    let v = mesh.vertices();
    mesh.faces()
        .iter()
        .map(|&[a, b, c]| dot(v[a], cross(v[b], v[c])) / 6.0)
        .sum()
}

/// Mean length of the per-face vectors of `field`, weighted by face area
/// (0 for an empty or zero-area mesh). Used to normalize fields.
pub fn mean_field_length(mesh: &TriMesh, field: &[[f64; 3]]) -> f64 {
    let areas = crate::geometry::face_areas(mesh);
    let total: f64 = areas.iter().sum();
    if total.is_nan() || total <= 0.0 {
        return 0.0;
    }
    field
        .iter()
        .zip(&areas)
        .map(|(x, a)| a * norm(*x))
        .sum::<f64>()
        / total
}

fn check_vertex_function(mesh: &TriMesh, f: &[f64], what: &str) -> Result<(), MeshError> {
    if f.len() != mesh.n_vertices() {
        return Err(MeshError::InvalidArgument(format!(
            "{what}: the function has {} values but the mesh has {} vertices (one per vertex)",
            f.len(),
            mesh.n_vertices()
        )));
    }
    if let Some((vertex, value)) = f.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(MeshError::InvalidArgument(format!(
            "{what}: the value at vertex {vertex} is {value} (every value must be finite)"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::{grid, icosphere, Diagonals};

    fn plane(n: usize) -> TriMesh {
        grid(n, n, [0.0, 0.0], [1.0, 1.0], Diagonals::Alternating).unwrap()
    }

    #[test]
    fn gradients_of_linear_functions_are_exact_on_a_plane() {
        // z = 0 plane; f = 2x - 3y has gradient (2, -3, 0) on every face.
        let mesh = plane(5);
        let f: Vec<f64> = mesh
            .vertices()
            .iter()
            .map(|p| 2.0 * p[0] - 3.0 * p[1])
            .collect();
        for g in face_gradients(&mesh, &f).unwrap() {
            assert!(
                (g[0] - 2.0).abs() < 1e-12 && (g[1] + 3.0).abs() < 1e-12,
                "{g:?}"
            );
            assert!(g[2].abs() < 1e-12);
        }
        // Hats sum to the constant function: their gradients sum to zero.
        for hats in hat_gradients(&mesh) {
            for ((a, b), c) in hats[0].iter().zip(&hats[1]).zip(&hats[2]) {
                assert!((a + b + c).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn rotation_is_a_quarter_turn_about_the_winding_normal() {
        let mesh = plane(3);
        let normals = crate::geometry::face_normals(&mesh);
        let field = vec![[1.0, 0.0, 0.0]; mesh.n_faces()];
        let rotated = rotate_in_faces(&mesh, &field).unwrap();
        for (r, n) in rotated.iter().zip(&normals) {
            // n = +z (grid faces up): z x x = y.
            assert!(n[2] > 0.99);
            assert!((r[1] - 1.0).abs() < 1e-12 && r[0].abs() < 1e-12);
        }
    }

    #[test]
    fn the_weak_form_is_antisymmetric_on_a_closed_surface() {
        let mesh = icosphere(2).unwrap();
        let f: Vec<f64> = mesh
            .vertices()
            .iter()
            .map(|p| p[0] * p[0] + 0.3 * p[1] - p[2] * p[0])
            .collect();
        let x = rotate_in_faces(&mesh, &face_gradients(&mesh, &f).unwrap()).unwrap();
        let n = mesh.n_vertices();
        let mut m = vec![0.0; n * n];
        for (i, j, v) in orientation_weak_form(&mesh, &x).unwrap() {
            m[i * n + j] += v;
        }
        let scale = m.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(scale > 1e-3);
        for i in 0..n {
            for j in 0..n {
                assert!(
                    (m[i * n + j] + m[j * n + i]).abs() < 1e-12 * scale,
                    "({i},{j})"
                );
            }
        }
    }

    #[test]
    fn signed_volume_is_positive_outward_and_flips_with_the_winding() {
        let mesh = icosphere(3).unwrap();
        let v = signed_volume(&mesh);
        assert!((v - 4.0 / 3.0 * std::f64::consts::PI).abs() < 0.05, "{v}");
        let (vertices, faces) = mesh.into_parts();
        let flipped =
            TriMesh::new(vertices, faces.iter().map(|f| [f[0], f[2], f[1]]).collect()).unwrap();
        assert!((signed_volume(&flipped) + v).abs() < 1e-12);
    }

    #[test]
    fn wrong_sizes_are_errors() {
        let mesh = plane(3);
        assert!(face_gradients(&mesh, &[0.0; 3]).is_err());
        let mut f = vec![0.0; mesh.n_vertices()];
        f[2] = f64::NAN;
        assert!(face_gradients(&mesh, &f)
            .unwrap_err()
            .to_string()
            .contains("vertex 2"));
        assert!(rotate_in_faces(&mesh, &[[0.0; 3]]).is_err());
        assert!(orientation_weak_form(&mesh, &[[0.0; 3]]).is_err());
    }
}
