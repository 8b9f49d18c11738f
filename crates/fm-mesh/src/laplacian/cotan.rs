use super::{assemble_stiffness, Laplacian, LaplacianKind};
use crate::geometry::vertex_areas;
use crate::vec3::{cross, dot, norm, sub};
use crate::TriMesh;

/// The cotangent Laplacian of `mesh`: stiffness `W` (#V by #V) with
/// `W_ij = -(cot a + cot b)/2` for the angles opposite edge ij, and the
/// lumped barycentric mass (#V).
///
/// Zero-area faces contribute nothing (their cotangents are undefined);
/// non-manifold edges sum the contributions of all their faces.
pub fn cotan_laplacian(mesh: &TriMesh) -> Laplacian {
    let v = mesh.vertices();
    let weights = mesh.faces().iter().flat_map(move |&[a, b, c]| {
        let corners = [(a, b, c), (b, c, a), (c, a, b)];
        corners.into_iter().filter_map(move |(o, i, j)| {
            // Angle at o, opposite edge ij.
            let e1 = sub(v[i], v[o]);
            let e2 = sub(v[j], v[o]);
            let sin = norm(cross(e1, e2));
            if sin <= f64::MIN_POSITIVE {
                return None;
            }
            Some((i, j, 0.5 * dot(e1, e2) / sin))
        })
    });
    Laplacian {
        stiffness: assemble_stiffness(mesh.n_vertices(), weights),
        mass: vertex_areas(mesh),
        kind: LaplacianKind::Cotan,
    }
}
