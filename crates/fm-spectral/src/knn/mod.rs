//! Exact nearest neighbours between two point sets of the same run-time
//! dimension: the pointwise-map update of every solver (docs/algorithm.md section 2).
//!
//! "Exact" has one precise meaning here: the answer for query `j` is the row
//! `i` of `emb_1` minimizing [`squared_distance`]`(emb_1[i], emb_2[j])` (the
//! sequential f64 sum of squared coordinate differences), ties going to the
//! smallest `i`. Every strategy returns exactly that answer, bit for bit.
//!
//! How ([`Strategy`]):
//! - `d <= 3`: a kd-tree (kiddo), followed by an inclusive radius query that
//!   collects every tie (kiddo itself breaks ties arbitrarily).
//! - brute force (`brute`): blocked GEMM, `||x||^2 - 2 x.y + ||y||^2` in f64
//!   or f32 with a rigorous rounding bound per distance, then exact f64
//!   re-ranking of the few rows the bound cannot separate.
//! - cluster-pruned (`pruned`, the default for large inputs): both point
//!   sets are split into balls of 16 rows (`cluster`); each query ball
//!   scans, with the same rounding bounds and re-ranking, only the data
//!   balls that the triangle inequality cannot exclude, through a register
//!   kernel on the rows in place (`kernel`). Embeddings of surface meshes
//!   have intrinsic dimension 2 whatever d is, so few balls survive; on
//!   data where pruning cannot pay (uniform noise, embeddings that do not
//!   match), [`Strategy::Auto`] notices early and uses brute force.
//!
//! The f32 paths and the scalar loops are compiled for AVX-512 / AVX2 with
//! run-time detection (`simd`); no variant changes a computed bit that a
//! bound relies on.
//!
//! Memory is `O((n1 + n2) d)` plus `O(tile * block)` per thread, never
//! `O(n1 * n2)`.

mod brute;
mod cluster;
mod kernel;
mod pruned;
mod simd;

pub(crate) use brute::within_reach;

use crate::SpectralError;
use kiddo::immutable::float::kdtree::ImmutableKdTree;
use kiddo::SquaredEuclidean;
use ndarray::ArrayView2;
use rayon::prelude::*;

/// Arithmetic of the approximate GEMM pass. Both give the same (exact) result.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    /// f64 GEMM; almost never more than one candidate to re-rank.
    F64,
    /// f32 GEMM (about twice the throughput) with a wider rigorous bound,
    /// then exact f64 re-ranking of the candidates. Falls back to f64 when a
    /// value does not fit comfortably in f32.
    F32Rerank,
}

/// Which search runs. All give the same (exact) result; only speed differs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Strategy {
    /// The kd-tree for `d <= 3`, otherwise every query against every row.
    BruteForce,
    /// Cluster-pruned GEMM for every `d` and size (values above ~1e100 in
    /// magnitude, where the pruning bounds could overflow, use brute force).
    Pruned,
    /// The kd-tree for `d <= 3`; brute force for small inputs
    /// (`n1 < 2000` or `n2 < 512`); otherwise cluster-pruned, switching the
    /// remaining queries to brute force when a sample of query clusters shows
    /// that pruning skips less than 40% of the rows.
    Auto,
}

/// Tuning of [`nearest_neighbors_with`]; results never depend on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KnnOptions {
    /// Arithmetic of the GEMM pass (ignored by the kd-tree path, `d <= 3`).
    pub precision: Precision,
    /// Query rows per GEMM tile of the brute force (and per parallel task);
    /// 0 means the default.
    pub tile_rows: usize,
    /// Which search runs.
    pub strategy: Strategy,
    /// Largest number of rows per cluster of the pruned search (data and
    /// query clusters); 0 chooses from the sizes.
    pub cluster_rows: usize,
}

/// Default number of query rows per tile.
pub const DEFAULT_TILE_ROWS: usize = 256;

/// At most this dimension goes through the kd-tree.
const KD_TREE_MAX_DIM: usize = 3;

/// [`Strategy::Auto`] uses brute force below these sizes: clustering and
/// the smaller GEMMs would not pay.
const AUTO_MIN_ROWS_1: usize = 2000;
const AUTO_MIN_QUERIES: usize = 512;

impl Default for KnnOptions {
    fn default() -> Self {
        KnnOptions {
            precision: Precision::F32Rerank,
            tile_rows: DEFAULT_TILE_ROWS,
            strategy: Strategy::Auto,
            cluster_rows: 0,
        }
    }
}

/// The squared Euclidean distance that defines "nearest": the sequential f64
/// sum over coordinates of `(a[k] - b[k])^2`. `a` and `b` have equal lengths.
#[inline]
pub fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = 0.0;
    for (x, y) in a.iter().zip(b) {
        let diff = x - y;
        acc += diff * diff;
    }
    acc
}

/// p2p_21 from embeddings: for each row j of `emb_2` (n2 x d) the index of
/// the nearest row of `emb_1` (n1 x d), ties to the smallest index.
/// The result has n2 entries (a vertex of S1 for each vertex of S2).
///
/// Errors: different column counts, `emb_1` without rows, zero columns,
/// non-finite values.
pub fn nearest_neighbors(
    emb_1: ArrayView2<'_, f64>,
    emb_2: ArrayView2<'_, f64>,
) -> Result<Vec<usize>, SpectralError> {
    nearest_neighbors_with(emb_1, emb_2, &KnnOptions::default())
}

/// [`nearest_neighbors`] with explicit [`KnnOptions`] (same result for every
/// option value).
pub fn nearest_neighbors_with(
    emb_1: ArrayView2<'_, f64>,
    emb_2: ArrayView2<'_, f64>,
    options: &KnnOptions,
) -> Result<Vec<usize>, SpectralError> {
    Ok(search(emb_1, emb_2, None, options)?.0)
}

/// [`nearest_neighbors_with`] given a guess: `prev_p2p_21` (n2 entries, a row
/// of `emb_1` for each row of `emb_2`, e.g. the previous iteration's map).
/// The result is the same exact p2p_21 whatever the guess; a good guess only
/// tightens the pruning bounds from the start.
///
/// Errors: those of [`nearest_neighbors`]; a guess whose length is not n2
/// ([`SpectralError::ShapeMismatch`]) or with an entry `>= n1`
/// ([`SpectralError::IndexOutOfRange`]).
pub fn nearest_neighbors_with_hint(
    emb_1: ArrayView2<'_, f64>,
    emb_2: ArrayView2<'_, f64>,
    prev_p2p_21: Option<&[usize]>,
    options: &KnnOptions,
) -> Result<Vec<usize>, SpectralError> {
    Ok(search(emb_1, emb_2, prev_p2p_21, options)?.0)
}

/// What a search leaves for the next one on similar point sets (the ball
/// partitions of the pruned search, for the same numbers of rows and
/// columns): a solver that calls [`nearest_neighbors_with_memory`] on
/// embeddings that move a little from one iteration to the next skips most
/// of the partitioning. Results never depend on it. Memory `O(n1 + n2)`.
#[derive(Debug, Clone, Default)]
pub struct SearchMemory {
    data: Option<cluster::Partition>,
    queries: Option<cluster::Partition>,
}

impl SearchMemory {
    /// An empty memory (the first search partitions from scratch).
    pub fn new() -> Self {
        Self::default()
    }
}

/// [`nearest_neighbors_with_hint`] that reuses, and updates, the ball
/// partitions kept in `memory` (same exact p2p_21, n2 entries, whatever
/// the memory holds; a partition is rebuilt when the sizes differ or its
/// balls have become loose).
pub fn nearest_neighbors_with_memory(
    emb_1: ArrayView2<'_, f64>,
    emb_2: ArrayView2<'_, f64>,
    prev_p2p_21: Option<&[usize]>,
    options: &KnnOptions,
    memory: &mut SearchMemory,
) -> Result<Vec<usize>, SpectralError> {
    Ok(search_with(emb_1, emb_2, prev_p2p_21, options, memory)?.0)
}

/// [`nearest_neighbors_with`], also returning for each row j of `emb_2` its
/// [`squared_distance`] to the chosen row of `emb_1` (both vectors have n2
/// entries).
pub fn nearest_neighbors_with_distances(
    emb_1: ArrayView2<'_, f64>,
    emb_2: ArrayView2<'_, f64>,
    options: &KnnOptions,
) -> Result<(Vec<usize>, Vec<f64>), SpectralError> {
    search(emb_1, emb_2, None, options)
}

/// [`search_with`] without a memory.
fn search(
    emb_1: ArrayView2<'_, f64>,
    emb_2: ArrayView2<'_, f64>,
    hint: Option<&[usize]>,
    options: &KnnOptions,
) -> Result<(Vec<usize>, Vec<f64>), SpectralError> {
    search_with(emb_1, emb_2, hint, options, &mut SearchMemory::default())
}

/// Validation and the choice of [`Strategy`].
fn search_with(
    emb_1: ArrayView2<'_, f64>,
    emb_2: ArrayView2<'_, f64>,
    hint: Option<&[usize]>,
    options: &KnnOptions,
    memory: &mut SearchMemory,
) -> Result<(Vec<usize>, Vec<f64>), SpectralError> {
    check_embeddings(&emb_1, &emb_2, "nearest_neighbors")?;
    let (n1, n2, d) = (emb_1.nrows(), emb_2.nrows(), emb_1.ncols());
    if let Some(hint) = hint {
        if hint.len() != n2 {
            return Err(SpectralError::ShapeMismatch(format!(
                "nearest_neighbors_with_hint: prev_p2p_21 has {} entries but emb_2 has {n2} rows \
                 (one row of emb_1 for each row of emb_2)",
                hint.len()
            )));
        }
        crate::maps::validate_p2p(hint, n1, "nearest_neighbors_with_hint: prev_p2p_21")?;
    }
    if n2 == 0 {
        return Ok((Vec::new(), Vec::new()));
    }
    let kd_tree = d <= KD_TREE_MAX_DIM && options.strategy != Strategy::Pruned;
    if kd_tree {
        let pad = |e: &ArrayView2<'_, f64>| -> Vec<[f64; 3]> {
            e.rows()
                .into_iter()
                .map(|r| {
                    let mut p = [0.0; 3];
                    for (k, &v) in r.iter().enumerate() {
                        p[k] = v;
                    }
                    p
                })
                .collect()
        };
        // Zero padding adds exact zeros after the real terms, so the kd-tree
        // distances equal `squared_distance` on the original rows.
        return nearest_3d_impl(&pad(&emb_1), &pad(&emb_2));
    }
    let rows_1 = RowMatrix::from_view(&emb_1);
    let rows_2 = RowMatrix::from_view(&emb_2);
    let mode = match options.strategy {
        Strategy::BruteForce => None,
        Strategy::Auto if n1 < AUTO_MIN_ROWS_1 || n2 < AUTO_MIN_QUERIES => None,
        Strategy::Auto => Some(pruned::Fallback::WhenUnprofitable),
        Strategy::Pruned => Some(pruned::Fallback::Never),
    };
    Ok(match mode {
        Some(fallback) if pruned::bounds_are_safe(&rows_1, &rows_2) => {
            pruned::pruned_nearest(&rows_1, &rows_2, hint, options, fallback, memory)
        }
        _ => brute::gemm_nearest(&rows_1, &rows_2, options),
    })
}

/// p2p from 3-D points: for each query the index of the nearest point of
/// `points_1` (exact, ties to the smallest index), through a kd-tree.
///
/// Errors: `points_1` empty while there are queries, non-finite coordinates.
pub fn nearest_neighbors_3d(
    points_1: &[[f64; 3]],
    queries: &[[f64; 3]],
) -> Result<Vec<usize>, SpectralError> {
    check_points_3d(points_1, queries)?;
    Ok(nearest_3d_impl(points_1, queries)?.0)
}

fn check_points_3d(points_1: &[[f64; 3]], queries: &[[f64; 3]]) -> Result<(), SpectralError> {
    if points_1.is_empty() && !queries.is_empty() {
        return Err(SpectralError::InvalidSize(
            "nearest_neighbors_3d: the searched point set is empty".into(),
        ));
    }
    for (what, set) in [("points_1", points_1), ("queries", queries)] {
        if let Some(i) = set.iter().position(|p| p.iter().any(|v| !v.is_finite())) {
            return Err(SpectralError::Numerical(format!(
                "nearest_neighbors_3d: {what} row {i} has a non-finite coordinate {:?}",
                set[i]
            )));
        }
    }
    Ok(())
}

/// The shared validation of two embeddings (`what` names the caller).
pub(crate) fn check_embeddings(
    emb_1: &ArrayView2<'_, f64>,
    emb_2: &ArrayView2<'_, f64>,
    what: &str,
) -> Result<(), SpectralError> {
    if emb_1.ncols() != emb_2.ncols() {
        return Err(SpectralError::ShapeMismatch(format!(
            "{what}: emb_1 has {} columns but emb_2 has {} (both must be n x d with the same d)",
            emb_1.ncols(),
            emb_2.ncols()
        )));
    }
    if emb_1.nrows() == 0 {
        return Err(SpectralError::InvalidSize(format!(
            "{what}: emb_1 has no rows, there is nothing to match to"
        )));
    }
    if emb_1.ncols() == 0 {
        return Err(SpectralError::InvalidSize(format!(
            "{what}: the embeddings have zero columns"
        )));
    }
    for (name, e) in [("emb_1", emb_1), ("emb_2", emb_2)] {
        if e.as_slice().is_some_and(all_finite) {
            continue;
        }
        if let Some(((row, col), v)) = e.indexed_iter().find(|(_, v)| !v.is_finite()) {
            return Err(SpectralError::Numerical(format!(
                "{what}: {name}[{row}, {col}] is {v} (embeddings must be finite)"
            )));
        }
    }
    if emb_1.nrows() > u32::MAX as usize {
        return Err(SpectralError::InvalidSize(format!(
            "{what}: emb_1 has {} rows, more than 2^32 - 1",
            emb_1.nrows()
        )));
    }
    Ok(())
}

/// Whether every value is finite (a fast path of [`check_embeddings`]):
/// an integer test of the exponent bits, which vectorizes.
fn all_finite(values: &[f64]) -> bool {
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    let mut bad = 0u64;
    for v in values {
        bad |= ((v.to_bits() & EXPONENT) == EXPONENT) as u64;
    }
    bad == 0
}

/// Exact 3-D nearest neighbours with distances; inputs already validated.
fn nearest_3d_impl(
    points_1: &[[f64; 3]],
    queries: &[[f64; 3]],
) -> Result<(Vec<usize>, Vec<f64>), SpectralError> {
    if points_1.len() > u32::MAX as usize {
        return Err(SpectralError::InvalidSize(format!(
            "nearest_neighbors_3d: {} points, more than 2^32 - 1",
            points_1.len()
        )));
    }
    if queries.is_empty() {
        return Ok((Vec::new(), Vec::new()));
    }
    let tree: ImmutableKdTree<f64, u32, 3, 32> = ImmutableKdTree::new_from_slice(points_1);
    let results: Vec<(usize, f64)> = queries
        .par_iter()
        .map(|q| {
            let first = tree.nearest_one::<SquaredEuclidean>(q);
            // The tree's pruning sums per-axis terms in another order than
            // the point distance, so widen the radius by a few ulps to be
            // sure every tie (and the true minimum) comes back.
            let radius = first.distance * (1.0 + 8.0 * f64::EPSILON) + f64::MIN_POSITIVE;
            let mut best = (first.distance, first.item as usize);
            for nb in tree.within_unsorted::<SquaredEuclidean>(q, radius) {
                let i = nb.item as usize;
                let dist = squared_distance(&points_1[i], q);
                if dist < best.0 || (dist == best.0 && i < best.1) {
                    best = (dist, i);
                }
            }
            (best.1, best.0)
        })
        .collect();
    Ok(results.into_iter().unzip())
}

/// A dense row-major copy of an embedding, with f64 squared row norms.
pub(crate) struct RowMatrix {
    pub(crate) data: Vec<f64>,
    pub(crate) nrows: usize,
    pub(crate) ncols: usize,
}

impl RowMatrix {
    pub(crate) fn from_view(view: &ArrayView2<'_, f64>) -> Self {
        let data = match view.as_slice() {
            Some(s) => s.to_vec(),
            None => view.iter().copied().collect(),
        };
        RowMatrix {
            data,
            nrows: view.nrows(),
            ncols: view.ncols(),
        }
    }

    #[inline]
    pub(crate) fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.ncols..(i + 1) * self.ncols]
    }

    /// Squared row norms, summed in any order (the rounding bounds of the
    /// GEMM passes hold for every order).
    pub(crate) fn sq_norms(&self) -> Vec<f64> {
        cluster::squared_norms(self)
    }

    /// The largest magnitude of the (finite) values: for those the bits
    /// without the sign order like the magnitudes, and an integer maximum
    /// vectorizes where `f64::max` does not.
    pub(crate) fn max_abs(&self) -> f64 {
        let largest = self
            .data
            .iter()
            .map(|v| v.to_bits() & !(1u64 << 63))
            .fold(0u64, u64::max);
        f64::from_bits(largest)
    }
}
