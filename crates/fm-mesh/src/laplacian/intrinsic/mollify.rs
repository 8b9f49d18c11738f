//! Intrinsic mollification (Sharp & Crane 2020, section 4.5).
//!
//! Zero-area and near-degenerate faces have undefined or huge cotangents.
//! Adding one small length `epsilon` to *every* edge makes each triangle
//! satisfy the strict triangle inequality by at least `delta` while changing
//! well-shaped triangles only at the order of `delta`.

/// Lengthen every edge by the smallest `epsilon >= 0` such that each face
/// satisfies `l_j + l_k - l_i >= delta` for all its corners, with
/// `delta = mollify_factor * mean edge length` (over distinct edges, as
/// geometry-central counts them). Returns `epsilon`.
///
/// `edge_lengths`: one per distinct edge; `face_edges[f][k]`: edge ids of face
/// `f`'s sides.
pub(crate) fn mollify(
    edge_lengths: &mut [f64],
    face_edges: &[[usize; 3]],
    mollify_factor: f64,
) -> f64 {
    if edge_lengths.is_empty() {
        return 0.0;
    }
    let mean_length = edge_lengths.iter().sum::<f64>() / edge_lengths.len() as f64;
    let delta = mollify_factor * mean_length;
    let mut epsilon = 0.0_f64;
    for sides in face_edges {
        let l = sides.map(|e| edge_lengths[e]);
        for k in 0..3 {
            let slack = l[(k + 1) % 3] + l[(k + 2) % 3] - l[k];
            epsilon = epsilon.max(delta - slack);
        }
    }
    for length in edge_lengths.iter_mut() {
        *length += epsilon;
    }
    epsilon
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn well_shaped_triangles_are_untouched() {
        let mut lengths = vec![1.0, 1.0, 1.0];
        let epsilon = mollify(&mut lengths, &[[0, 1, 2]], 1e-5);
        assert_eq!(epsilon, 0.0);
        assert_eq!(lengths, vec![1.0, 1.0, 1.0]);
    }

    #[test]
    fn a_collinear_triangle_gets_exactly_delta_of_slack() {
        // Lengths 1, 1, 2: a flat triangle with zero slack at the long side.
        let mut lengths = vec![1.0, 1.0, 2.0];
        let factor = 1e-3;
        let epsilon = mollify(&mut lengths, &[[0, 1, 2]], factor);
        let delta = factor * 4.0 / 3.0;
        assert!((epsilon - delta).abs() < 1e-15, "{epsilon} vs {delta}");
        let slack = lengths[0] + lengths[1] - lengths[2];
        assert!((slack - delta).abs() < 1e-14);
    }
}
