//! Coverage: how much of the target a map reaches.

use crate::EvalError;
use fm_mesh::vertex_map::check_map;
use fm_spectral::Shape;

/// `100 * sum of a_v over the distinct TGT vertices v hit by p2p_12 / total
/// area`, with `a_v` the lumped (barycentric: face area / 3) vertex areas of
/// the TGT triangulation. `p2p_12`: one TGT vertex per SRC vertex. In
/// `[0, 100]`; 100 for an onto map.
pub fn coverage(tgt: &Shape, p2p_12: &[usize]) -> Result<f64, EvalError> {
    let areas = tgt.vertex_areas();
    check_map("map (source to target)", p2p_12, p2p_12.len(), areas.len())?;
    let mut hit = vec![false; areas.len()];
    for &v in p2p_12 {
        hit[v] = true;
    }
    let covered: f64 = areas
        .iter()
        .zip(&hit)
        .filter(|(_, &h)| h)
        .map(|(a, _)| a)
        .sum();
    Ok(100.0 * covered / areas.iter().sum::<f64>())
}
