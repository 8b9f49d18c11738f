//! The tufted cover of a triangle mesh (Sharp & Crane 2020, section 4.2).
//!
//! Every face is taken twice, once per orientation ("front" and "back"
//! sheets), and around every edge the copies are glued pairwise so that each
//! edge of the cover has exactly two triangles. Think of the surface of a
//! thin solid around the mesh: around a non-manifold edge the faces, sorted by
//! angle, split space into wedges, and the two face copies that face one
//! wedge are glued. A manifold interior edge thus glues front to front and
//! back to back (two copies of the surface), and a boundary edge glues a
//! face's front to its own back. The cover is closed, oriented and
//! edge-manifold whatever the input.

use super::edges::MeshEdges;
use super::halfedge::HalfedgeTriangulation;
use crate::vec3::{cross, dot, norm, scale, sub};
use crate::TriMesh;

/// Cover face of the front copy of face `f` (same corners as `f`).
fn front(f: usize) -> usize {
    2 * f
}

/// Cover face of the back copy of face `f`: corners `[f0, f2, f1]`, so its
/// side `2 - k` runs backwards along side `k` of `f`.
fn back(f: usize) -> usize {
    2 * f + 1
}

/// The tufted cover of `mesh`: `2 #F` faces (face `f`'s copies are cover faces
/// `2f` and `2f + 1`), `3 #F` edges, each with the length of the mesh edge it
/// covers (`edge_lengths`, one per edge of `edges`).
///
/// The cover's edges are numbered, and each edge's first halfedge (`2e`)
/// chosen, as geometry-central's `buildIntrinsicTuftedCover` numbers them,
/// because the flips visit edges in that order and, where several
/// triangulations are Delaunay (cocircular quads, e.g. isosceles trapezoids
/// across the mirror plane of a symmetric mesh), the order decides which one
/// comes out. geometry-central numbers the mesh edges by first appearance in
/// the face list; around each mesh edge it glues the face copies pairwise
/// (in its angular order), the first `k - 1` pairs becoming new edges
/// appended after all mesh edges and the last pair keeping the mesh edge's
/// number.
pub(crate) fn tufted_cover(
    mesh: &TriMesh,
    edges: &MeshEdges,
    edge_lengths: &[f64],
) -> HalfedgeTriangulation {
    let faces = mesh.faces();
    let positions = mesh.vertices();
    let n_faces = 2 * faces.len();
    // Corners of the cover faces; a "slot" 3F + k is the side of cover face F
    // from corner k to corner k + 1, until it gets its halfedge id.
    let corners: Vec<[usize; 3]> = faces
        .iter()
        .flat_map(|&[a, b, c]| [[a, b, c], [a, c, b]])
        .collect();
    let mut halfedge_of_slot = vec![usize::MAX; 3 * n_faces];
    let n_cover_edges = 3 * faces.len();
    let mut length = vec![0.0; n_cover_edges];

    // Sides of an edge are listed in face order, so `sides(e)[0]` is the
    // edge's first appearance in the face list.
    let first_slot = |e: usize| {
        let s = edges.sides(e)[0];
        3 * s.face + s.side
    };
    let mut by_appearance: Vec<usize> = (0..edges.endpoints.len()).collect();
    by_appearance.sort_unstable_by_key(|&e| first_slot(e));

    let mut next_new_edge = edges.endpoints.len();
    let mut pages: Vec<Page> = Vec::new();
    let mut siblings: Vec<usize> = Vec::new();
    for (mesh_edge_id, &e) in by_appearance.iter().enumerate() {
        let sides = edges.sides(e);
        let k = sides.len();
        // geometry-central's edge runs along its first side, u -> v.
        let (u, v) = (
            faces[sides[0].face][sides[0].side],
            faces[sides[0].face][(sides[0].side + 1) % 3],
        );
        // Its sibling cycle lists the sides first, last, ..., second, each
        // followed by its back copy; the edge's halfedge starts as the first.
        pages.clear();
        siblings.clear();
        for m in 0..k {
            let s = sides[if m == 0 { 0 } else { k - m }];
            let front_slot = 3 * front(s.face) + s.side;
            let back_slot = 3 * back(s.face) + (2 - s.side);
            let (slot_uv, slot_vu) = if faces[s.face][s.side] == u {
                (front_slot, back_slot)
            } else {
                (back_slot, front_slot)
            };
            pages.push(Page {
                slot_uv,
                slot_vu,
                apex: faces[s.face][(s.side + 2) % 3],
            });
            siblings.extend([front_slot, back_slot]);
        }
        let mut edge_halfedge = siblings[0];
        sort_around_edge(positions, u, v, &mut pages);
        // Face i's copy running v -> u is glued to face i + 1's copy running
        // u -> v (the two copies facing the wedge between the faces).
        for i in 0..k {
            let (a, b) = (pages[i].slot_vu, pages[(i + 1) % k].slot_uv);
            let (cover_edge, first, second) = if i + 1 < k {
                // A new edge, with halfedge `a`; the mesh edge keeps the first
                // of its remaining siblings, in cycle order from its halfedge.
                let at = siblings
                    .iter()
                    .position(|&h| h == edge_halfedge)
                    .unwrap_or(0);
                if let Some(&h) = siblings[at..]
                    .iter()
                    .chain(&siblings[..at])
                    .find(|&&h| h != a && h != b)
                {
                    edge_halfedge = h;
                }
                siblings.retain(|&h| h != a && h != b);
                next_new_edge += 1;
                (next_new_edge - 1, a, b)
            } else if edge_halfedge == b {
                (mesh_edge_id, b, a)
            } else {
                (mesh_edge_id, a, b)
            };
            halfedge_of_slot[first] = 2 * cover_edge;
            halfedge_of_slot[second] = 2 * cover_edge + 1;
            length[cover_edge] = edge_lengths[e];
        }
    }

    let n_halfedges = 3 * n_faces;
    let mut next = vec![0; n_halfedges];
    let mut tail = vec![0; n_halfedges];
    let mut face = vec![0; n_halfedges];
    let mut face_halfedge = vec![0; n_faces];
    for (f, corner) in corners.iter().enumerate() {
        for k in 0..3 {
            let h = halfedge_of_slot[3 * f + k];
            next[h] = halfedge_of_slot[3 * f + (k + 1) % 3];
            tail[h] = corner[k];
            face[h] = f;
        }
        face_halfedge[f] = halfedge_of_slot[3 * f];
    }
    HalfedgeTriangulation {
        n_vertices: mesh.n_vertices(),
        next,
        tail,
        face,
        face_halfedge,
        length,
    }
}

/// One face around an edge u -> v, as the two slots of its copies.
#[derive(Clone, Copy)]
struct Page {
    /// The slot of the copy whose side runs u -> v.
    slot_uv: usize,
    /// The slot of the copy whose side runs v -> u.
    slot_vu: usize,
    /// The face's vertex off the edge.
    apex: usize,
}

/// Sort the faces around edge u -> v clockwise about u -> v: by decreasing
/// counter-clockwise angle of their apex, measured exactly as
/// geometry-central measures it (its `buildTangentBasis` frame) and sorted as
/// its `std::sort` sorts these short lists (libstdc++ insertion sort), so that
/// the first face, which decides the edge numbering, is the same. A face
/// without a direction (zero area, or a zero-length edge) gets a NaN angle,
/// which never compares greater; any place in the cycle gives a valid cover.
fn sort_around_edge(positions: &[[f64; 3]], u: usize, v: usize, pages: &mut [Page]) {
    // Times the reciprocal of the length, as geometry-central normalizes.
    let normalized = |x: [f64; 3]| scale(x, 1.0 / norm(x));
    let axis = normalized(sub(positions[v], positions[u]));
    let helper = if dot([1.0, 0.0, 0.0], axis).abs() > 0.9 {
        [0.0, 1.0, 0.0]
    } else {
        [1.0, 0.0, 0.0]
    };
    let x = normalized(cross(helper, axis));
    let y = normalized(cross(axis, x));
    let angles: Vec<f64> = pages
        .iter()
        .map(|page| {
            let r = normalized(sub(positions[page.apex], positions[u]));
            dot(y, r).atan2(dot(x, r))
        })
        .collect();
    let mut order: Vec<usize> = (0..pages.len()).collect();
    let comes_before = |p: usize, q: usize| angles[p] > angles[q];
    // libstdc++'s __insertion_sort: an element larger than the first goes
    // straight to the front, others move left while larger than their
    // neighbour.
    for i in 1..order.len() {
        let item = order[i];
        if comes_before(item, order[0]) {
            order.copy_within(0..i, 1);
            order[0] = item;
        } else {
            let mut j = i;
            while comes_before(item, order[j - 1]) {
                order[j] = order[j - 1];
                j -= 1;
            }
            order[j] = item;
        }
    }
    let sorted: Vec<Page> = order.iter().map(|&i| pages[i]).collect();
    pages.copy_from_slice(&sorted);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_closed_oriented(t: &HalfedgeTriangulation) {
        let n_h = t.next.len();
        assert_eq!(n_h, 2 * t.n_edges());
        for h in 0..n_h {
            // Faces are triangles, and twins run in opposite directions.
            assert_eq!(t.next[t.next[t.next[h]]], h);
            assert_eq!(t.face[t.next[h]], t.face[h]);
            assert_eq!(t.tail[h ^ 1], t.tail[t.next[h]]);
            assert_ne!(t.face[h], usize::MAX);
        }
    }

    #[test]
    fn covers_of_boundary_manifold_and_nonmanifold_edges_are_closed() {
        let vertices = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 1.0, 0.0],
            [0.5, -1.0, 0.0],
            [0.5, 0.0, 1.0],
        ];
        // Single triangle, a two-triangle disk, and three pages on one edge.
        for faces in [
            vec![[0, 1, 2]],
            vec![[0, 1, 2], [1, 0, 3]],
            vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
        ] {
            let mesh = TriMesh::new(vertices.clone(), faces).unwrap();
            let edges = MeshEdges::new(mesh.faces());
            let lengths = vec![1.0; edges.endpoints.len()];
            let t = tufted_cover(&mesh, &edges, &lengths);
            assert_eq!(t.n_faces(), 2 * mesh.n_faces());
            assert_eq!(t.n_edges(), 3 * mesh.n_faces());
            check_closed_oriented(&t);
        }
    }

    #[test]
    fn edges_are_numbered_as_geometry_central_numbers_them() {
        // A unit square split along 1-2. Mesh edges by first appearance in
        // the face list: {0,1}, {1,2}, {2,0}, {1,3}, {3,2}; the interior edge
        // {1,2} needs a second cover edge, appended as edge 5.
        let vertices = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ];
        let mesh = TriMesh::new(vertices, vec![[0, 1, 2], [2, 1, 3]]).unwrap();
        let edges = MeshEdges::new(mesh.faces());
        let t = tufted_cover(&mesh, &edges, &vec![1.0; edges.endpoints.len()]);
        check_closed_oriented(&t);
        let ends = |e: usize| {
            let (a, b) = (t.tail[2 * e], t.tail[2 * e + 1]);
            [a.min(b), a.max(b)]
        };
        let all: Vec<[usize; 2]> = (0..t.n_edges()).map(ends).collect();
        assert_eq!(all, vec![[0, 1], [1, 2], [0, 2], [1, 3], [2, 3], [1, 2]]);
        // A boundary edge's first halfedge is its first side, in the front copy.
        assert_eq!((t.tail[0], t.face[0]), (0, front(0)));
        // About 1 -> 2, with geometry-central's frame (x = +z, y = (1, 1, 0) /
        // sqrt 2), face 1's apex (vertex 3) is at +90 degrees and face 0's
        // (vertex 0) at -90: sorted by decreasing angle, face 1 comes first,
        // so the first pair (face 1's copy running 2 -> 1, its front, and
        // face 0's running 1 -> 2, its front) is the new edge 5, with face
        // 1's side as its first halfedge, and edge 1 keeps the back copies.
        assert_eq!((t.face[10], t.face[11]), (front(1), front(0)));
        let mut back_faces = [t.face[2], t.face[3]];
        back_faces.sort();
        assert_eq!(back_faces, [back(0), back(1)]);
    }

    #[test]
    fn nonmanifold_edge_glues_the_copies_facing_each_wedge() {
        // Four pages around the x axis (edge 0 -> 1), listed out of angular
        // order: towards +y, -y, +z, -z. Counter-clockwise about +x they run
        // +y, +z, -y, -z.
        let vertices = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 1.0, 0.0],
            [0.5, -1.0, 0.0],
            [0.5, 0.0, 1.0],
            [0.5, 0.0, -1.0],
        ];
        let faces = vec![[0, 1, 2], [0, 1, 3], [0, 1, 4], [0, 1, 5]];
        let mesh = TriMesh::new(vertices, faces).unwrap();
        let edges = MeshEdges::new(mesh.faces());
        let t = tufted_cover(&mesh, &edges, &vec![1.0; edges.endpoints.len()]);
        check_closed_oriented(&t);
        // Cover faces glued across the cover edges over {0, 1}.
        let mut glued: Vec<[usize; 2]> = (0..t.n_edges())
            .filter(|&e| {
                let (a, b) = (t.tail[2 * e], t.tail[2 * e + 1]);
                a.min(b) == 0 && a.max(b) == 1
            })
            .map(|e| {
                let (f, g) = (t.face[2 * e], t.face[2 * e + 1]);
                [f.min(g), f.max(g)]
            })
            .collect();
        glued.sort();
        let mut pages: Vec<[usize; 2]> = glued.iter().map(|p| [p[0] / 2, p[1] / 2]).collect();
        pages.sort();
        // Angular neighbours only: never +y with -y (0, 1) or +z with -z (2, 3).
        assert_eq!(pages, vec![[0, 2], [0, 3], [1, 2], [1, 3]]);
        // In the wedge between +y and +z: face 0 (normal +z) shows its front,
        // face 2 (normal -y) its back: cover faces 0 and 5.
        assert!(glued.contains(&[front(0), back(2)]), "{glued:?}");
        // And between -z and +y: face 3 (normal +y) front, face 0 back.
        assert!(glued.contains(&[back(0), front(3)]), "{glued:?}");
    }
}
