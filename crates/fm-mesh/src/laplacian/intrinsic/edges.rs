//! The undirected edges of a triangle mesh, with the faces around each.
//!
//! A non-manifold edge has any number of incident faces, so the incidence is
//! stored as a compressed list (one slice of sides per edge) rather than as
//! halfedge twins.

/// One side of a face: the side of face `face` from corner `side` to corner
/// `(side + 1) % 3`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct FaceSide {
    pub face: usize,
    pub side: usize,
}

/// Every distinct vertex pair joined by a face side.
pub(crate) struct MeshEdges {
    /// `endpoints[e] = [u, v]` with `u < v`.
    pub endpoints: Vec<[usize; 2]>,
    /// `face_edges[f][k]`: the edge of the side of face `f` from corner `k`
    /// to corner `(k + 1) % 3`.
    pub face_edges: Vec<[usize; 3]>,
    /// The sides of edge `e` are `sides[offsets[e]..offsets[e + 1]]`, in
    /// increasing face order.
    offsets: Vec<usize>,
    sides: Vec<FaceSide>,
}

impl MeshEdges {
    pub fn new(faces: &[[usize; 3]]) -> Self {
        // Sorting (pair, side index) groups the sides of each edge together and
        // orders them by face, so the result does not depend on hashing.
        let mut keyed: Vec<([usize; 2], usize)> = Vec::with_capacity(3 * faces.len());
        for (f, face) in faces.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (face[k], face[(k + 1) % 3]);
                keyed.push(([a.min(b), a.max(b)], 3 * f + k));
            }
        }
        keyed.sort_unstable();

        let mut endpoints = Vec::new();
        let mut face_edges = vec![[0; 3]; faces.len()];
        let mut offsets = Vec::new();
        let mut sides = Vec::with_capacity(keyed.len());
        for (i, &(pair, slot)) in keyed.iter().enumerate() {
            if i == 0 || keyed[i - 1].0 != pair {
                offsets.push(sides.len());
                endpoints.push(pair);
            }
            let (face, side) = (slot / 3, slot % 3);
            face_edges[face][side] = endpoints.len() - 1;
            sides.push(FaceSide { face, side });
        }
        offsets.push(sides.len());
        MeshEdges {
            endpoints,
            face_edges,
            offsets,
            sides,
        }
    }

    /// The face sides along edge `e` (1 on a boundary, 2 on a manifold
    /// interior edge, more on a non-manifold edge).
    pub fn sides(&self, e: usize) -> &[FaceSide] {
        &self.sides[self.offsets[e]..self.offsets[e + 1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_sides_of_shared_and_boundary_edges() {
        // Three faces around edge {0, 1}, plus their boundary edges.
        let faces = [[0, 1, 2], [1, 0, 3], [0, 1, 4]];
        let edges = MeshEdges::new(&faces);
        assert_eq!(edges.endpoints.len(), 7);
        let e01 = edges.face_edges[0][0];
        assert_eq!(edges.endpoints[e01], [0, 1]);
        assert_eq!(edges.sides(e01).len(), 3);
        assert_eq!(edges.face_edges[1][0], e01);
        assert_eq!(edges.face_edges[2][0], e01);
        let e12 = edges.face_edges[0][1];
        assert_eq!(edges.endpoints[e12], [1, 2]);
        assert_eq!(edges.sides(e12), &[FaceSide { face: 0, side: 1 }]);
    }
}
