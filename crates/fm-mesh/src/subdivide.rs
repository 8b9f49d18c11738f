//! Midpoint subdivision: every triangle split into four at its edge
//! midpoints (1 -> 4), the original vertices kept, first and unchanged.
//!
//! This is how tests and benches build large meshes with known ground
//! truth from the shared ones: vertex `i < n` of the subdivided mesh *is*
//! vertex `i` of the input, so every vertex-id ground truth (`.vts` files,
//! identity maps, landmarks) carries over unchanged. The surface does not
//! move (the new vertices lie on the old edges), so areas, the embedding
//! and the topology (components, boundary loops, Euler characteristic) are
//! those of the input.
//!
//! Numbering of one level: the `n` input vertices, then one vertex per
//! distinct undirected edge, in order of first use (faces in order, edges
//! `ab`, `bc`, `ca` of each face). Face `[a, b, c]` becomes, in this order,
//! `[a, ab, ca]`, `[b, bc, ab]`, `[c, ca, bc]`, `[ab, bc, ca]` (same
//! orientation). An edge shared by several faces (non-manifold) gets one
//! midpoint shared by all of them.

use crate::{MeshError, TriMesh};
use std::collections::HashMap;

/// The largest mesh [`midpoint_subdivide`] builds: `2^31` faces (about a
/// billion vertices, some 100 GB): beyond it the caller asked for a typo.
pub const MAX_SUBDIVIDED_FACES: usize = 1 << 31;

/// `mesh` subdivided `levels` times (see the module documentation):
/// `4^levels * #F` faces; one level adds one vertex per edge, so
/// `#V' = #V + #E` (a closed mesh: `#V' = #V + 3 #F / 2`). `levels = 0`
/// returns a copy.
///
/// Errors: [`MeshError::InvalidArgument`] when the result would have more
/// than [`MAX_SUBDIVIDED_FACES`] faces.
pub fn midpoint_subdivide(mesh: &TriMesh, levels: usize) -> Result<TriMesh, MeshError> {
    let n_faces = u32::try_from(levels)
        .ok()
        .and_then(|l| 4usize.checked_pow(l))
        .and_then(|factor| factor.checked_mul(mesh.n_faces()))
        .filter(|&f| f <= MAX_SUBDIVIDED_FACES);
    if n_faces.is_none() {
        return Err(MeshError::InvalidArgument(format!(
            "midpoint_subdivide: {levels} levels of a mesh with {} faces would make more than \
             {MAX_SUBDIVIDED_FACES} faces (each level multiplies them by 4); ask for fewer levels",
            mesh.n_faces()
        )));
    }
    let mut vertices = mesh.vertices().to_vec();
    let mut faces = mesh.faces().to_vec();
    for _ in 0..levels {
        faces = split_at_midpoints(&mut vertices, &faces, |m| m);
    }
    TriMesh::new(vertices, faces)
}

/// One level of 1 -> 4 splitting of `faces` over `vertices` (#V by 3,
/// extended in place by one vertex per distinct edge, numbered as in the
/// module documentation); `place` maps each straight midpoint to the new
/// vertex's position (the identity for [`midpoint_subdivide`]; the
/// primitives project onto a sphere). Returns the `4 #F` finer faces.
pub(crate) fn split_at_midpoints(
    vertices: &mut Vec<[f64; 3]>,
    faces: &[[usize; 3]],
    place: impl Fn([f64; 3]) -> [f64; 3],
) -> Vec<[usize; 3]> {
    // A manifold mesh has about 3 #F / 2 edges.
    let mut midpoints: HashMap<(usize, usize), usize> = HashMap::with_capacity(faces.len() * 3 / 2);
    vertices.reserve(faces.len() * 3 / 2);
    let mut midpoint = |a: usize, b: usize, v: &mut Vec<[f64; 3]>| {
        *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
            v.push(place(std::array::from_fn(|d| 0.5 * (v[a][d] + v[b][d]))));
            v.len() - 1
        })
    };
    let mut finer = Vec::with_capacity(4 * faces.len());
    for &[a, b, c] in faces {
        let ab = midpoint(a, b, vertices);
        let bc = midpoint(b, c, vertices);
        let ca = midpoint(c, a, vertices);
        finer.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
    }
    finer
}
