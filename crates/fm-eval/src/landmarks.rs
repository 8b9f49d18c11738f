//! Landmarks for evaluation runs: geodesic farthest-point sampling over the
//! source's ground-truth points, each with its ground-truth partner
//! (`shared/reference/NOTES.md`, "Landmarks (vts cases)").

use crate::EvalError;
use fm_mesh::geodesic::dijkstra;
use fm_mesh::TriMesh;

/// Choose `n` ground-truth pairs by farthest-point sampling of their source
/// vertices, with edge-graph Dijkstra distances on `src_mesh`.
///
/// `gt_pairs`: `(SRC vertex, TGT vertex)` pairs in the ids of `src_mesh`.
/// The first pick is the pair whose SRC vertex is farthest from SRC vertex
/// 0; each next one maximizes the distance to the nearest pick so far. Ties
/// go to the first pair in order. Returns the indices of the chosen pairs
/// (at most `n`; fewer only when there are fewer pairs).
pub fn farthest_point_landmarks(
    src_mesh: &TriMesh,
    gt_pairs: &[(usize, usize)],
    n: usize,
) -> Result<Vec<usize>, EvalError> {
    if gt_pairs.is_empty() || n == 0 {
        return Ok(Vec::new());
    }
    let from_zero = dijkstra(src_mesh, &[0])?;
    let first = argmax_first(gt_pairs.iter().map(|&(a, _)| from_zero[a]));
    let mut chosen = vec![first];
    let mut nearest_pick = vec![f64::INFINITY; gt_pairs.len()];
    while chosen.len() < n.min(gt_pairs.len()) {
        let last = gt_pairs[*chosen.last().expect("non-empty")].0;
        let from_last = dijkstra(src_mesh, &[last])?;
        for (d, &(a, _)) in nearest_pick.iter_mut().zip(gt_pairs) {
            *d = d.min(from_last[a]);
        }
        chosen.push(argmax_first(nearest_pick.iter().copied()));
    }
    Ok(chosen)
}

/// Index of the largest value, the first one on ties (NaN never wins).
fn argmax_first(values: impl Iterator<Item = f64>) -> usize {
    let mut best = (f64::NEG_INFINITY, 0);
    for (i, v) in values.enumerate() {
        if v > best.0 {
            best = (v, i);
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picks_spread_out_points_on_a_strip() {
        // A strip of 6 squares along x: vertices (i, 0) and (i, 1), i = 0..=6.
        let mut vertices = Vec::new();
        for i in 0..=6 {
            vertices.push([i as f64, 0.0, 0.0]);
            vertices.push([i as f64, 1.0, 0.0]);
        }
        let mut faces = Vec::new();
        for i in 0..6 {
            let (a, b, c, d) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
            faces.push([a, c, d]);
            faces.push([a, d, b]);
        }
        let mesh = TriMesh::new(vertices, faces).unwrap();
        // Pairs over the bottom row, listed twice (repeats must not win).
        let pairs: Vec<(usize, usize)> = (0..=6).chain(0..=6).map(|i| (2 * i, 0)).collect();
        let picks = farthest_point_landmarks(&mesh, &pairs, 3).unwrap();
        // Farthest from vertex 0 is x = 6 (pair 6), then x = 0 (pair 0),
        // then the middle x = 3 (pair 3), always the first of repeats.
        assert_eq!(picks, vec![6, 0, 3]);
        assert_eq!(
            farthest_point_landmarks(&mesh, &pairs[..2], 5)
                .unwrap()
                .len(),
            2
        );
    }
}
