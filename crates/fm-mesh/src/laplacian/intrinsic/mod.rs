//! The intrinsic-Delaunay ("tufted") Laplacian of Sharp & Crane 2020, "A
//! Laplacian for Nonmanifold Triangle Meshes", as the `robust_laplacian`
//! package builds it (`mesh_laplacian(verts, faces, mollify_factor=1e-5)`,
//! i.e. geometry-central's `buildTuftedLaplacian`):
//!
//! 1. mollify (`mollify.rs`) the edge lengths, so zero-area faces become thin
//!    but valid triangles;
//! 2. build the tufted cover (`tufted.rs`): every face twice, glued into a
//!    closed, oriented, edge-manifold surface even when the mesh has
//!    boundaries or non-manifold edges;
//! 3. flip (`flip.rs`) its edges intrinsically (lengths only, vertices fixed)
//!    until it is Delaunay: every cotan weight is then non-negative. Where
//!    several triangulations are Delaunay (cocircular points, common on
//!    mirror-symmetric meshes, whose isosceles trapezoids across the mirror
//!    plane are cyclic), the one found depends on the order of the flips; the
//!    cover numbers its edges as geometry-central does and the flips visit
//!    them in the same queue order, so that the same one is found;
//! 4. take the cotan Laplacian of the result and halve it (stiffness and
//!    mass), because the cover is a double cover.
//!
//! On a closed manifold mesh the cover is two copies of the mesh, so the
//! result is the intrinsic-Delaunay Laplacian of the mesh itself; on a mesh
//! that is already Delaunay (and needs no mollification) it is the cotan
//! Laplacian.

mod edges;
mod flip;
mod halfedge;
mod mollify;
mod tufted;

use super::{assemble_stiffness, Laplacian, LaplacianKind};
use crate::intrinsic_mesh::IntrinsicMesh;
use crate::{MeshError, TriMesh};
use halfedge::triangle_area;

/// Mollification of edge lengths, as a fraction of the mean edge length
/// (the default of the `robust_laplacian` package).
pub const DEFAULT_MOLLIFY_FACTOR: f64 = 1e-5;

/// An edge is flipped when its cotan weight `(cot a + cot b) / 2` is below
/// minus this. Cotan weights are scale free, so this is an absolute bound on
/// how negative a weight of the result can be. It is geometry-central's
/// (`flipToDelaunay`'s `delaunayEPS`), so that edges with weights between
/// `-1e-6` and 0 stay unflipped there and here alike: on nearly cocircular
/// quads either diagonal is Delaunay, and the lumped masses depend on which
/// one is kept.
pub const DELAUNAY_TOLERANCE: f64 = 1e-6;

/// Flip budget per edge of the cover. Delaunay flipping of real meshes needs
/// far fewer flips than edges; the budget exists to turn a numerical cycle
/// into [`MeshError::IntrinsicFlipLimit`] rather than a hang.
const MAX_FLIPS_PER_EDGE: usize = 100;

/// The tufted, mollified, intrinsic-Delaunay triangulation of `mesh`.
///
/// Returns the **double cover**: `2 #F` triangles over the same `#V`
/// vertices (`n_vertices` = `mesh.n_vertices()`), given by corners and
/// per-face edge lengths ([`IntrinsicMesh`], `lengths[f][k]` opposite corner
/// `k`). Every vertex of the mesh keeps its index; unreferenced vertices stay
/// unreferenced. The cover is a closed surface covering each point of the
/// mesh exactly twice, so every integrated quantity on it (total area, lumped
/// mass, cotan stiffness, the divergence of a vector field) is **twice** that
/// of the surface: halve them, e.g. with [`tufted_laplacian`], or use them in
/// ratios where the factor cancels (the heat method: the heat step and the
/// Poisson step both scale by 2, so distances are unchanged).
///
/// After flips, a triangle may use a vertex twice (a self-edge, e.g. across
/// an obtuse boundary corner) and two triangles may share the same three
/// vertices; per-face formulas on edge lengths handle both.
///
/// `mollify_factor` (default [`DEFAULT_MOLLIFY_FACTOR`]) sets `delta =
/// mollify_factor * mean edge length`; every edge is lengthened by the
/// smallest `epsilon >= 0` giving each triangle a triangle-inequality slack of
/// `delta`. With `0` the lengths are used as they are.
///
/// Errors: [`MeshError::InvalidArgument`] for a negative or non-finite
/// `mollify_factor`; [`MeshError::DegenerateIntrinsicFace`] if a face is still
/// degenerate after mollification (with `mollify_factor = 0`, or when every
/// edge has length 0 so that `delta` is 0 too);
/// [`MeshError::IntrinsicFlipLimit`] if flipping does not finish within 100
/// flips per cover edge.
pub fn intrinsic_delaunay(mesh: &TriMesh, mollify_factor: f64) -> Result<IntrinsicMesh, MeshError> {
    if !(mollify_factor.is_finite() && mollify_factor >= 0.0) {
        return Err(MeshError::InvalidArgument(format!(
            "mollify_factor must be a finite number >= 0 (default {DEFAULT_MOLLIFY_FACTOR}), got {mollify_factor}"
        )));
    }
    let edges = edges::MeshEdges::new(mesh.faces());
    let positions = mesh.vertices();
    let mut edge_lengths: Vec<f64> = edges
        .endpoints
        .iter()
        .map(|&[u, v]| crate::vec3::distance(positions[u], positions[v]))
        .collect();
    if mollify_factor > 0.0 {
        mollify::mollify(&mut edge_lengths, &edges.face_edges, mollify_factor);
    }
    for (face, sides) in edges.face_edges.iter().enumerate() {
        let lengths = sides.map(|e| edge_lengths[e]);
        let area = triangle_area(lengths);
        if area <= 0.0 || !area.is_finite() {
            return Err(MeshError::DegenerateIntrinsicFace {
                face,
                lengths,
                mollify_factor,
            });
        }
    }

    let mut cover = tufted::tufted_cover(mesh, &edges, &edge_lengths);
    let max_flips = MAX_FLIPS_PER_EDGE.saturating_mul(cover.n_edges());
    flip::flip_to_delaunay(&mut cover, DELAUNAY_TOLERANCE, max_flips)?;
    Ok(cover.to_intrinsic_mesh())
}

/// The Laplacian of the surface a tufted double cover (from
/// [`intrinsic_delaunay`]) covers: the cotan stiffness (#V by #V) and lumped
/// mass (#V) of `cover`, both halved; the same as
/// `cover.cotan_laplacian(..)` halved, computing each face's area once.
/// `kind` is [`LaplacianKind::Intrinsic`].
pub fn tufted_laplacian(cover: &IntrinsicMesh) -> Laplacian {
    let n = cover.n_vertices;
    let mut mass = vec![0.0; n];
    let mut weights = Vec::with_capacity(3 * cover.faces.len());
    for (face, l) in cover.faces.iter().zip(&cover.lengths) {
        let area = triangle_area(*l);
        if area <= 0.0 {
            continue;
        }
        for k in 0..3 {
            let (a, b, c) = (l[k], l[(k + 1) % 3], l[(k + 2) % 3]);
            // Half of cot(corner k) / 2: the double cover's halving included.
            let weight = 0.25 * (b * b + c * c - a * a) / (4.0 * area);
            weights.push((face[(k + 1) % 3], face[(k + 2) % 3], weight));
            mass[face[k]] += 0.5 * area / 3.0;
        }
    }
    Laplacian {
        stiffness: assemble_stiffness(n, weights.into_iter()),
        mass,
        kind: LaplacianKind::Intrinsic,
    }
}

/// The intrinsic-Delaunay Laplacian of the tufted cover of `mesh`
/// (`robust_laplacian.mesh_laplacian(verts, faces, mollify_factor)`):
/// stiffness `W` (#V by #V, CSC, symmetric, rows summing to 0, off-diagonals
/// `<= DELAUNAY_TOLERANCE`, so positive semi-definite) and lumped mass (#V,
/// summing to the mollified surface area). Works on meshes with boundaries,
/// non-manifold edges and vertices, several components and zero-area faces.
///
/// Unreferenced vertices get an empty row and zero mass, as in
/// [`super::cotan_laplacian`] (robust_laplacian instead puts 1 on the
/// diagonal and a tiny mass); remove them first (see `preprocess`).
/// Errors: as [`intrinsic_delaunay`].
pub fn intrinsic_laplacian(mesh: &TriMesh, mollify_factor: f64) -> Result<Laplacian, MeshError> {
    Ok(tufted_laplacian(&intrinsic_delaunay(mesh, mollify_factor)?))
}
