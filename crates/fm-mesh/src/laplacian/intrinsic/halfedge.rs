//! An oriented, closed triangulation given by halfedges and edge lengths,
//! with the intrinsic edge flip.
//!
//! The tufted cover is a closed oriented surface even when the input mesh
//! is not, so plain halfedges suffice: halfedges `2e` and `2e + 1` are the two
//! sides of edge `e` (twins), and `next` walks around each face. Intrinsic
//! triangulations may contain self-edges and several edges between the same
//! two vertices, which this representation allows.

use crate::intrinsic_mesh::IntrinsicMesh;

pub(crate) struct HalfedgeTriangulation {
    pub n_vertices: usize,
    /// The next halfedge around the same face.
    pub next: Vec<usize>,
    /// The vertex each halfedge starts from.
    pub tail: Vec<usize>,
    /// The face each halfedge belongs to.
    pub face: Vec<usize>,
    /// One halfedge of each face.
    pub face_halfedge: Vec<usize>,
    /// Length of each edge.
    pub length: Vec<f64>,
}

/// Area of a triangle from its edge lengths (Kahan's stable form of
/// Heron's formula); 0 if the lengths violate the triangle inequality.
pub(crate) fn triangle_area(lengths: [f64; 3]) -> f64 {
    // Kahan's form needs a >= b >= c; a three-element sorting network (the
    // generic slice sort is slow for so few elements).
    let [mut a, mut b, mut c] = lengths;
    if a < b {
        std::mem::swap(&mut a, &mut b);
    }
    if b < c {
        std::mem::swap(&mut b, &mut c);
    }
    if a < b {
        std::mem::swap(&mut a, &mut b);
    }
    let p = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c));
    0.25 * p.max(0.0).sqrt()
}

impl HalfedgeTriangulation {
    pub fn n_edges(&self) -> usize {
        self.length.len()
    }

    pub fn n_faces(&self) -> usize {
        self.face_halfedge.len()
    }

    fn halfedge_length(&self, h: usize) -> f64 {
        self.length[h / 2]
    }

    /// Half the cotangent of the angle opposite halfedge `h` in its face.
    fn half_cotan(&self, h: usize) -> f64 {
        let h1 = self.next[h];
        let h2 = self.next[h1];
        let (l0, l1, l2) = (
            self.halfedge_length(h),
            self.halfedge_length(h1),
            self.halfedge_length(h2),
        );
        let area = triangle_area([l0, l1, l2]);
        (l1 * l1 + l2 * l2 - l0 * l0) / (8.0 * area)
    }

    /// The cotan weight `(cot a + cot b) / 2` of edge `e`; negative exactly
    /// when its two opposite angles sum to more than pi (not Delaunay).
    pub fn cotan_weight(&self, e: usize) -> f64 {
        self.half_cotan(2 * e) + self.half_cotan(2 * e + 1)
    }

    /// The four other edges of the two triangles on either side of `e`.
    pub fn quad_edges(&self, e: usize) -> [usize; 4] {
        let (ha, hb) = (2 * e, 2 * e + 1);
        let (ha2, hb2) = (self.next[ha], self.next[hb]);
        [ha2 / 2, self.next[ha2] / 2, hb2 / 2, self.next[hb2] / 2]
    }

    /// Replace edge `e` (diagonal a-b of the quad a c b d formed by its two
    /// triangles) by the other diagonal c-d, whose length comes from laying
    /// the two triangles out flat. Returns false, changing nothing, when the
    /// flip is impossible (both sides of `e` in one triangle) or would give
    /// a degenerate triangle, which only happens when the quad is not
    /// strictly convex.
    pub fn flip(&mut self, e: usize) -> bool {
        // Face A: ha1 (a -> b), ha2 (b -> c), ha3 (c -> a).
        // Face B: hb1 (b -> a), hb2 (a -> d), hb3 (d -> b).
        let (ha1, hb1) = (2 * e, 2 * e + 1);
        let (ha2, hb2) = (self.next[ha1], self.next[hb1]);
        let (ha3, hb3) = (self.next[ha2], self.next[hb2]);
        if ha2 == hb1 || hb2 == ha1 {
            return false;
        }
        let l_ab = self.length[e];
        let (l_bc, l_ca) = (self.halfedge_length(ha2), self.halfedge_length(ha3));
        let (l_ad, l_db) = (self.halfedge_length(hb2), self.halfedge_length(hb3));

        // a at the origin, b on the positive x axis, c above, d below.
        let area_a = triangle_area([l_ab, l_bc, l_ca]);
        let area_b = triangle_area([l_ab, l_ad, l_db]);
        let c = [
            (l_ab * l_ab + l_ca * l_ca - l_bc * l_bc) / (2.0 * l_ab),
            2.0 * area_a / l_ab,
        ];
        let d = [
            (l_ab * l_ab + l_ad * l_ad - l_db * l_db) / (2.0 * l_ab),
            -2.0 * area_b / l_ab,
        ];
        let l_cd = (c[0] - d[0]).hypot(c[1] - d[1]);
        if !l_cd.is_finite()
            || triangle_area([l_cd, l_db, l_bc]) <= 0.0
            || triangle_area([l_cd, l_ca, l_ad]) <= 0.0
        {
            return false;
        }

        let (vc, vd) = (self.tail[ha3], self.tail[hb3]);
        let (fa, fb) = (self.face[ha1], self.face[hb1]);
        // Face A becomes c -> d -> b, face B becomes d -> c -> a.
        self.next[ha1] = hb3;
        self.next[hb3] = ha2;
        self.next[ha2] = ha1;
        self.next[hb1] = ha3;
        self.next[ha3] = hb2;
        self.next[hb2] = hb1;
        self.tail[ha1] = vc;
        self.tail[hb1] = vd;
        self.face[hb3] = fa;
        self.face[ha3] = fb;
        self.face_halfedge[fa] = ha1;
        self.face_halfedge[fb] = hb1;
        self.length[e] = l_cd;
        true
    }

    /// The faces with the per-face lengths of [`IntrinsicMesh`] (`lengths[f][k]`
    /// opposite corner `k`).
    pub fn to_intrinsic_mesh(&self) -> IntrinsicMesh {
        let mut faces = Vec::with_capacity(self.n_faces());
        let mut lengths = Vec::with_capacity(self.n_faces());
        for &h0 in &self.face_halfedge {
            let h1 = self.next[h0];
            let h2 = self.next[h1];
            faces.push([self.tail[h0], self.tail[h1], self.tail[h2]]);
            // Halfedge h1 runs from corner 1 to corner 2, so it is opposite corner 0.
            lengths.push([
                self.halfedge_length(h1),
                self.halfedge_length(h2),
                self.halfedge_length(h0),
            ]);
        }
        IntrinsicMesh {
            n_vertices: self.n_vertices,
            faces,
            lengths,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The two triangles a b c and b a d of the planar kite a=(0,0), b=(2,0),
    /// c=(1,h), d=(1,-h), glued along a-b. A flip reads and rewires only these
    /// two triangles, so the outer twins (halfedges 3, 5, 7, 9) stay unset.
    fn kite(h: f64) -> HalfedgeTriangulation {
        let side = (1.0 + h * h).sqrt();
        // Edges: 0 = a-b, 1 = b-c, 2 = c-a, 3 = a-d, 4 = d-b; halfedges 2e, 2e+1.
        // Face 0 (a b c): 0 (a->b), 2 (b->c), 4 (c->a).
        // Face 1 (b a d): 1 (b->a), 6 (a->d), 8 (d->b).
        let (a, b, c, d) = (0, 1, 2, 3);
        let mut next = vec![usize::MAX; 10];
        let mut tail = vec![usize::MAX; 10];
        let mut face = vec![usize::MAX; 10];
        for (f, loop_) in [[0, 2, 4], [1, 6, 8]].iter().enumerate() {
            for k in 0..3 {
                next[loop_[k]] = loop_[(k + 1) % 3];
                face[loop_[k]] = f;
            }
        }
        tail[0] = a;
        tail[2] = b;
        tail[4] = c;
        tail[1] = b;
        tail[6] = a;
        tail[8] = d;
        HalfedgeTriangulation {
            n_vertices: 4,
            next,
            tail,
            face,
            face_halfedge: vec![0, 1],
            length: vec![2.0, side, side, side, side],
        }
    }

    #[test]
    fn flipping_a_kite_gives_the_other_diagonal() {
        let h = 0.3;
        let mut t = kite(h);
        // The long diagonal faces two obtuse angles: not Delaunay.
        assert!(t.cotan_weight(0) < 0.0);
        assert!(t.flip(0));
        assert!((t.length[0] - 2.0 * h).abs() < 1e-14, "{}", t.length[0]);
        assert!(t.cotan_weight(0) > 0.0);
        let m = t.to_intrinsic_mesh();
        // Face 0 is now c d b, face 1 is d c a.
        assert_eq!(m.faces, vec![[2, 3, 1], [3, 2, 0]]);
        let side = (1.0 + h * h).sqrt();
        for f in 0..2 {
            let mut l = m.lengths[f];
            l.sort_by(f64::total_cmp);
            assert!((l[0] - 2.0 * h).abs() < 1e-14 && (l[1] - side).abs() < 1e-14);
            assert!((l[2] - side).abs() < 1e-14);
        }
        // The quad's area is kept.
        let area: f64 = (0..2).map(|f| m.face_area(f)).sum();
        assert!((area - 2.0 * h).abs() < 1e-14);
    }

    #[test]
    fn heron_handles_degenerate_and_invalid_lengths() {
        assert!((triangle_area([3.0, 4.0, 5.0]) - 6.0).abs() < 1e-14);
        assert_eq!(triangle_area([1.0, 1.0, 2.0]), 0.0);
        assert_eq!(triangle_area([1.0, 1.0, 3.0]), 0.0);
    }
}
