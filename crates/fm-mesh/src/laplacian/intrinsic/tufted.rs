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
use crate::geometry::{cross, dot, norm, sub};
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
    let mut length = Vec::with_capacity(3 * faces.len());

    let mut around: Vec<Page> = Vec::new();
    for (e, (&[u, v], &edge_length)) in edges.endpoints.iter().zip(edge_lengths).enumerate() {
        let sides = edges.sides(e);
        let k = sides.len();
        // Exact ties in angle (duplicate faces) are broken as geometry-central
        // breaks them, so that duplicates are glued as robust_laplacian glues
        // them: it lists an edge's faces as first, last, ..., second (in face
        // order) and stably sorts them clockwise about the direction of the
        // first one's side.
        let first_runs_uv = faces[sides[0].face][sides[0].side] == u;
        around.clear();
        around.extend(sides.iter().enumerate().map(|(m, s)| {
            let front_slot = 3 * front(s.face) + s.side;
            let back_slot = 3 * back(s.face) + (2 - s.side);
            let listed = if m == 0 { 0 } else { k - m } as i64;
            let (slot_uv, slot_vu) = if faces[s.face][s.side] == u {
                (front_slot, back_slot)
            } else {
                (back_slot, front_slot)
            };
            Page {
                slot_uv,
                slot_vu,
                apex: faces[s.face][(s.side + 2) % 3],
                tie: if first_runs_uv { -listed } else { listed },
            }
        }));
        if k >= 3 {
            sort_around_edge(positions, u, v, &mut around);
        }
        // Going counter-clockwise around u -> v from face i to face i + 1 sweeps
        // one wedge: face i's copy running u -> v has its normal towards it,
        // and face i + 1's copy running v -> u too, so those two are glued.
        for i in 0..k {
            let cover_edge = length.len();
            halfedge_of_slot[around[i].slot_uv] = 2 * cover_edge;
            halfedge_of_slot[around[(i + 1) % k].slot_vu] = 2 * cover_edge + 1;
            length.push(edge_length);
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

/// One face around an edge, as the two slots of its copies.
struct Page {
    /// The slot of the copy whose side runs u -> v.
    slot_uv: usize,
    /// The slot of the copy whose side runs v -> u.
    slot_vu: usize,
    /// The face's vertex off the edge.
    apex: usize,
    /// Order among faces at exactly the same angle.
    tie: i64,
}

/// Sort the faces around edge u -> v counter-clockwise (right-handed about
/// u -> v) by the direction of their apex. Zero-area faces have no direction;
/// they get angle 0 (any place in the cycle gives a valid cover).
fn sort_around_edge(positions: &[[f64; 3]], u: usize, v: usize, around: &mut [Page]) {
    let d = sub(positions[v], positions[u]);
    let d_norm = norm(d);
    let axis = if d_norm > 0.0 {
        [d[0] / d_norm, d[1] / d_norm, d[2] / d_norm]
    } else {
        [1.0, 0.0, 0.0]
    };
    let helper = if axis[0].abs() > 0.9 {
        [0.0, 1.0, 0.0]
    } else {
        [1.0, 0.0, 0.0]
    };
    let x = cross(helper, axis);
    let y = cross(axis, x);
    let angle = |page: &Page| {
        let r = sub(positions[page.apex], positions[u]);
        let a = dot(y, r).atan2(dot(x, r));
        if a.is_finite() {
            a
        } else {
            0.0
        }
    };
    around.sort_by(|p, q| angle(p).total_cmp(&angle(q)).then(p.tie.cmp(&q.tie)));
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
