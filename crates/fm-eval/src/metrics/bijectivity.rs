//! Bijectivity: how far the round trip SRC -> TGT -> SRC lands from home.

use crate::EvalError;
use fm_mesh::geodesic::GeodesicMethod;
use fm_mesh::vertex_map::check_map;
use fm_spectral::Shape;

/// For each SRC vertex x, `100 * d_SRC(x, p2p_21[p2p_12[x]]) / sqrt(area_SRC)`
/// (n_src entries), heat sourced at x. `p2p_12`: n_src entries (TGT vertex
/// of each SRC vertex); `p2p_21`: n_tgt entries (SRC vertex of each TGT
/// vertex).
pub fn bijectivity_errors(
    src: &Shape,
    p2p_12: &[usize],
    p2p_21: &[usize],
    method: &GeodesicMethod,
) -> Result<Vec<f64>, EvalError> {
    Ok(bijectivity_errors_many(src, &[(p2p_12, p2p_21)], method)?
        .pop()
        .unwrap_or_default())
}

/// [`bijectivity_errors`] for several map pairs `(p2p_12, p2p_21)` at once
/// (each SRC vertex solved once for all).
pub fn bijectivity_errors_many(
    src: &Shape,
    maps: &[(&[usize], &[usize])],
    method: &GeodesicMethod,
) -> Result<Vec<Vec<f64>>, EvalError> {
    let n_src = src.n_vertices();
    let mut queries = Vec::with_capacity(maps.len() * n_src);
    for (m, (p2p_12, p2p_21)) in maps.iter().enumerate() {
        check_map(
            &format!("map {m} (source to target)"),
            p2p_12,
            n_src,
            p2p_21.len(),
        )?;
        check_map(
            &format!("map {m} (target to source)"),
            p2p_21,
            p2p_21.len(),
            n_src,
        )?;
        queries.extend((0..n_src).map(|x| (x, p2p_21[p2p_12[x]])));
    }
    super::scaled_distances(src, &queries, n_src, maps.len(), method)
}

/// The bijectivity: the mean of [`bijectivity_errors`].
pub fn bijectivity(
    src: &Shape,
    p2p_12: &[usize],
    p2p_21: &[usize],
    method: &GeodesicMethod,
) -> Result<f64, EvalError> {
    Ok(super::mean(&bijectivity_errors(
        src, p2p_12, p2p_21, method,
    )?))
}
