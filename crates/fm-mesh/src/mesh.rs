//! The validated triangle mesh type.

use crate::MeshError;
use ndarray::ArrayView2;

/// A triangle mesh: `n` vertices with f64 coordinates and `m` triangles.
///
/// Construction ([`TriMesh::new`]) guarantees: at least one vertex and one face,
/// every coordinate finite, every face index `< n`, no face using a vertex twice.
/// It does *not* require the mesh to be manifold, connected, free of boundaries,
/// of zero-area or duplicate faces, or every vertex to be referenced: such
/// "hard but valid" input is accepted as is and reported by
/// [`crate::report::MeshReport`].
#[derive(Debug, Clone, PartialEq)]
pub struct TriMesh {
    vertices: Vec<[f64; 3]>,
    faces: Vec<[usize; 3]>,
}

/// The first non-finite coordinate of `vertices` (#V by 3), as an error
/// naming its vertex and axis.
fn check_finite(vertices: &[[f64; 3]]) -> Result<(), MeshError> {
    for (vertex, p) in vertices.iter().enumerate() {
        for (axis, &value) in p.iter().enumerate() {
            if !value.is_finite() {
                return Err(MeshError::NonFiniteCoordinate {
                    vertex,
                    axis,
                    value,
                });
            }
        }
    }
    Ok(())
}

impl TriMesh {
    /// Build a mesh from `vertices` (#V by 3 positions) and `faces` (#F by 3
    /// 0-based vertex ids, counter-clockwise seen from outside).
    pub fn new(vertices: Vec<[f64; 3]>, faces: Vec<[usize; 3]>) -> Result<Self, MeshError> {
        if vertices.is_empty() {
            return Err(MeshError::NoVertices);
        }
        if faces.is_empty() {
            return Err(MeshError::NoFaces);
        }
        check_finite(&vertices)?;
        let n = vertices.len();
        for (face, f) in faces.iter().enumerate() {
            for &index in f {
                if index >= n {
                    return Err(MeshError::FaceIndexOutOfRange {
                        face,
                        index: index as i64,
                        n_vertices: n,
                    });
                }
            }
            let [a, b, c] = *f;
            if a == b || a == c || b == c {
                let vertex = if a == b || a == c { a } else { b };
                return Err(MeshError::RepeatedFaceVertex {
                    face,
                    vertex,
                    a,
                    b,
                    c,
                });
            }
        }
        Ok(TriMesh { vertices, faces })
    }

    /// Number of vertices `n`.
    pub fn n_vertices(&self) -> usize {
        self.vertices.len()
    }

    /// Number of triangles `m`.
    pub fn n_faces(&self) -> usize {
        self.faces.len()
    }

    /// Vertex positions, #V by 3.
    pub fn vertices(&self) -> &[[f64; 3]] {
        &self.vertices
    }

    /// Triangles, #F by 3 vertex ids.
    pub fn faces(&self) -> &[[usize; 3]] {
        &self.faces
    }

    /// Vertex positions as an `n x 3` row-major ndarray view (no copy).
    pub fn vertex_view(&self) -> ArrayView2<'_, f64> {
        ArrayView2::from_shape((self.vertices.len(), 3), self.vertices.as_flattened())
            .expect("n x 3 layout of [f64; 3] rows")
    }

    /// Replace the vertex positions (same count, all finite); faces are kept.
    pub fn set_vertices(&mut self, vertices: Vec<[f64; 3]>) -> Result<(), MeshError> {
        if vertices.len() != self.vertices.len() {
            return Err(MeshError::InvalidArgument(format!(
                "set_vertices: got {} positions for a mesh of {} vertices",
                vertices.len(),
                self.vertices.len()
            )));
        }
        check_finite(&vertices)?;
        self.vertices = vertices;
        Ok(())
    }

    /// Split into the owned vertex and face arrays.
    pub fn into_parts(self) -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
        (self.vertices, self.faces)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri() -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
        (
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0, 1, 2]],
        )
    }

    #[test]
    fn accepts_a_triangle_and_views_it() {
        let (v, f) = tri();
        let m = TriMesh::new(v, f).unwrap();
        assert_eq!(m.n_vertices(), 3);
        assert_eq!(m.vertex_view()[[1, 0]], 1.0);
        assert_eq!(m.vertex_view()[[2, 1]], 1.0);
    }

    #[test]
    fn rejects_nan_coordinate() {
        let (mut v, f) = tri();
        v[1][2] = f64::NAN;
        let e = TriMesh::new(v, f).unwrap_err();
        assert!(matches!(
            e,
            MeshError::NonFiniteCoordinate {
                vertex: 1,
                axis: 2,
                ..
            }
        ));
    }

    #[test]
    fn rejects_out_of_range_face() {
        let (v, _) = tri();
        let e = TriMesh::new(v, vec![[0, 1, 3]]).unwrap_err();
        assert!(matches!(
            e,
            MeshError::FaceIndexOutOfRange {
                face: 0,
                index: 3,
                ..
            }
        ));
        assert!(e.to_string().contains("face 0"));
    }

    #[test]
    fn rejects_repeated_vertex_and_empty() {
        let (v, _) = tri();
        assert!(matches!(
            TriMesh::new(v.clone(), vec![[0, 1, 1]]),
            Err(MeshError::RepeatedFaceVertex { vertex: 1, .. })
        ));
        assert!(matches!(TriMesh::new(v, vec![]), Err(MeshError::NoFaces)));
        assert!(matches!(
            TriMesh::new(vec![], vec![[0, 1, 2]]),
            Err(MeshError::NoVertices)
        ));
    }
}
