//! Intrinsic edge flips to the Delaunay triangulation (Lawson's algorithm on
//! edge lengths; Fisher et al. 2007, Sharp & Crane 2020 section 4.3).
//!
//! An edge is flipped while its cotan weight is negative, i.e. its opposite
//! angles sum to more than pi. The flipped edge then has a positive weight,
//! and the algorithm terminates on any intrinsic triangulation (Indermitte et
//! al. 2001); the tolerance keeps rounding from flipping cocircular quads
//! back and forth, and the flip budget turns any numerical surprise into an
//! error instead of a hang.
//!
//! The queue is geometry-central's (`flipToDelaunay` in `simple_idt.cpp`):
//! first every edge in index order, then, after each flip, the four edges
//! of the new quad not yet queued, starting after the flipped edge's first
//! halfedge `2e` (which a flip keeps). Where several triangulations are
//! Delaunay the order decides which one is found, so with the cover's edges
//! numbered as geometry-central numbers them the result is the same.

use super::halfedge::HalfedgeTriangulation;
use crate::MeshError;
use std::collections::VecDeque;

/// Flip non-Delaunay edges (cotan weight `< -tolerance`) until none is left.
/// Returns the number of flips, or [`MeshError::IntrinsicFlipLimit`] after
/// `max_flips`.
pub(crate) fn flip_to_delaunay(
    triangulation: &mut HalfedgeTriangulation,
    tolerance: f64,
    max_flips: usize,
) -> Result<usize, MeshError> {
    let n_edges = triangulation.n_edges();
    let mut queue: VecDeque<usize> = (0..n_edges).collect();
    let mut in_queue = vec![true; n_edges];
    let mut n_flips = 0;
    while let Some(e) = queue.pop_front() {
        in_queue[e] = false;
        // `!(w >= -tol)` would also flip NaN weights; they cannot arise from
        // mollified (non-degenerate) triangles, and flipping them is no cure.
        if triangulation.cotan_weight(e) >= -tolerance || !triangulation.flip(e) {
            continue;
        }
        n_flips += 1;
        if n_flips > max_flips {
            return Err(MeshError::IntrinsicFlipLimit {
                flips: n_flips,
                edges: n_edges,
                limit: max_flips,
            });
        }
        for neighbour in triangulation.quad_edges(e) {
            if !in_queue[neighbour] {
                in_queue[neighbour] = true;
                queue.push_back(neighbour);
            }
        }
    }
    Ok(n_flips)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laplacian::intrinsic::{edges::MeshEdges, tufted::tufted_cover};
    use crate::TriMesh;

    /// A strip of triangles with 157 degree angles (base 1, height 0.1).
    fn skinny_cover() -> HalfedgeTriangulation {
        let mut vertices = Vec::new();
        let mut faces = Vec::new();
        for i in 0..8 {
            vertices.push([i as f64, 0.0, 0.0]);
            vertices.push([i as f64 + 0.5, 0.1, 0.0]);
        }
        for i in 0..7 {
            let (b0, t0, b1, t1) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
            faces.push([b0, b1, t0]);
            faces.push([b1, t1, t0]);
        }
        let mesh = TriMesh::new(vertices, faces).unwrap();
        let edges = MeshEdges::new(mesh.faces());
        let p = mesh.vertices();
        let lengths: Vec<f64> = edges
            .endpoints
            .iter()
            .map(|&[u, v]| crate::vec3::distance(p[u], p[v]))
            .collect();
        tufted_cover(&mesh, &edges, &lengths)
    }

    #[test]
    fn flips_until_every_weight_is_non_negative() {
        let mut cover = skinny_cover();
        assert!((0..cover.n_edges()).any(|e| cover.cotan_weight(e) < -1.0));
        let flips = flip_to_delaunay(&mut cover, 1e-9, 10_000).unwrap();
        assert!(flips > 0);
        assert!((0..cover.n_edges()).all(|e| cover.cotan_weight(e) >= -1e-9));
    }

    #[test]
    fn exceeding_the_flip_budget_is_an_error() {
        let mut cover = skinny_cover();
        let err = flip_to_delaunay(&mut cover, 1e-9, 1).unwrap_err();
        assert!(
            matches!(err, MeshError::IntrinsicFlipLimit { limit: 1, .. }),
            "{err}"
        );
    }
}
