//! Accuracy: the geodesic error of a map against ground truth.

use crate::EvalError;
use fm_mesh::geodesic::GeodesicMethod;
use fm_mesh::vertex_map::check_map;
use fm_spectral::Shape;

/// Per ground-truth pair `(a, b)` (processed SRC vertex a <-> processed TGT
/// vertex b), the error `100 * d_TGT(p2p_12[a], b) / sqrt(area_TGT)`, one
/// entry per pair in order. The heat method is sourced at `b` (the
/// reference's convention). `p2p_12`: n_src entries, a TGT vertex for each
/// SRC vertex.
pub fn geodesic_errors(
    tgt: &Shape,
    p2p_12: &[usize],
    gt_pairs: &[(usize, usize)],
    method: &GeodesicMethod,
) -> Result<Vec<f64>, EvalError> {
    Ok(geodesic_errors_many(tgt, &[p2p_12], gt_pairs, method)?
        .pop()
        .unwrap_or_default())
}

/// [`geodesic_errors`] for several maps of the same pair at once: every
/// distinct ground-truth vertex is solved once for all maps. Returns one
/// error list per map.
pub fn geodesic_errors_many(
    tgt: &Shape,
    maps_12: &[&[usize]],
    gt_pairs: &[(usize, usize)],
    method: &GeodesicMethod,
) -> Result<Vec<Vec<f64>>, EvalError> {
    let n_tgt = tgt.n_vertices();
    let mut queries = Vec::with_capacity(maps_12.len() * gt_pairs.len());
    for (m, p2p_12) in maps_12.iter().enumerate() {
        for (k, &(a, _)) in gt_pairs.iter().enumerate() {
            if a >= p2p_12.len() {
                return Err(EvalError::InvalidMap {
                    what: format!("ground-truth pair {k}"),
                    message: format!(
                        "source vertex {a} is outside the map being evaluated ({} entries)",
                        p2p_12.len()
                    ),
                });
            }
        }
        check_map(
            &format!("map {m} (source to target)"),
            p2p_12,
            p2p_12.len(),
            n_tgt,
        )?;
        queries.extend(gt_pairs.iter().map(|&(a, b)| (b, p2p_12[a])));
    }
    super::scaled_distances(tgt, &queries, gt_pairs.len(), maps_12.len(), method)
}

/// The accuracy: the mean of [`geodesic_errors`] (x100, unit-area units).
pub fn accuracy(
    tgt: &Shape,
    p2p_12: &[usize],
    gt_pairs: &[(usize, usize)],
    method: &GeodesicMethod,
) -> Result<f64, EvalError> {
    Ok(super::mean(&geodesic_errors(
        tgt, p2p_12, gt_pairs, method,
    )?))
}
