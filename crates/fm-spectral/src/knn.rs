//! Exact nearest neighbours between two point sets of the same run-time
//! dimension: the pointwise-map update of every solver (ALGORITHM.md §2).
//!
//! "Exact" has one precise meaning here: the answer for query `j` is the row
//! `i` of `emb_1` minimizing [`squared_distance`]`(emb_1[i], emb_2[j])` (the
//! sequential f64 sum of squared coordinate differences), ties going to the
//! smallest `i`. Every mode returns exactly that answer, bit for bit.
//!
//! How:
//! - `d <= 3`: a kd-tree (kiddo), followed by an inclusive radius query that
//!   collects every tie (kiddo itself breaks ties arbitrarily).
//! - otherwise: blocked brute force through GEMM,
//!   `||x||^2 - 2 x.y + ||y||^2`, in f64 or f32. The expansion suffers from
//!   cancellation, so each approximate distance `G` carries a rigorous
//!   rounding bound `b` (standard `gamma_n` bounds of Higham, *Accuracy and
//!   Stability of Numerical Algorithms* §3.1, valid for any summation order
//!   and with FMA; for f32 also the rounding of the inputs to f32). A row can
//!   be the exact answer only if `G - b <= min (G + b)`; those few candidates
//!   are re-ranked with [`squared_distance`]. Memory is
//!   `O(tile_rows * BLOCK_ROWS)` per thread, never `O(n1 * n2)`.

use crate::SpectralError;
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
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

/// Tuning of [`nearest_neighbors_with`]; results never depend on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KnnOptions {
    /// Arithmetic of the GEMM pass (ignored by the kd-tree path, `d <= 3`).
    pub precision: Precision,
    /// Query rows per GEMM tile (and per parallel task); 0 means the default.
    pub tile_rows: usize,
}

/// Default number of query rows per tile.
pub const DEFAULT_TILE_ROWS: usize = 256;

/// Rows of `emb_1` per GEMM block: a `BLOCK_ROWS x tile_rows` block of dot
/// products stays within a few MB.
const BLOCK_ROWS: usize = 2048;

/// At most this dimension goes through the kd-tree.
const KD_TREE_MAX_DIM: usize = 3;

impl Default for KnnOptions {
    fn default() -> Self {
        KnnOptions {
            precision: Precision::F32Rerank,
            tile_rows: DEFAULT_TILE_ROWS,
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
    Ok(nearest_neighbors_with_distances(emb_1, emb_2, options)?.0)
}

/// [`nearest_neighbors_with`], also returning for each row j of `emb_2` its
/// [`squared_distance`] to the chosen row of `emb_1` (both vectors have n2
/// entries).
pub fn nearest_neighbors_with_distances(
    emb_1: ArrayView2<'_, f64>,
    emb_2: ArrayView2<'_, f64>,
    options: &KnnOptions,
) -> Result<(Vec<usize>, Vec<f64>), SpectralError> {
    check_embeddings(&emb_1, &emb_2, "nearest_neighbors")?;
    let d = emb_1.ncols();
    if emb_2.nrows() == 0 {
        return Ok((Vec::new(), Vec::new()));
    }
    if d <= KD_TREE_MAX_DIM {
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
    Ok(gemm_nearest(&rows_1, &rows_2, options))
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

    fn sq_norms(&self) -> Vec<f64> {
        (0..self.nrows)
            .map(|i| self.row(i).iter().map(|v| v * v).sum())
            .collect()
    }

    fn max_abs(&self) -> f64 {
        self.data.iter().fold(0.0f64, |m, v| m.max(v.abs()))
    }
}

/// Rounding model of the GEMM expansion: with `G = nx + nq - 2 dot` computed
/// in this precision, `|G - F| <= kappa (nx + nq) + gamma_direct |G| + eta`
/// where F is [`squared_distance`] (see [`ErrorModel::bound`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ErrorModel {
    kappa: f64,
    gamma_direct: f64,
    eta: f64,
}

/// Unit roundoff of f64.
const U64: f64 = f64::EPSILON / 2.0;

/// Lanes of the hand-unrolled scans (lets LLVM vectorize the min / compare).
const LANES: usize = 8;

/// `min_x shift[x] - 2 dots[x]`.
#[inline]
fn min_shifted<T: GemmScalar>(dots: &[T], shift: &[f64]) -> f64 {
    let mut acc = [f64::INFINITY; LANES];
    let mut d_chunks = dots.chunks_exact(LANES);
    let mut s_chunks = shift.chunks_exact(LANES);
    for (d, s) in (&mut d_chunks).zip(&mut s_chunks) {
        for k in 0..LANES {
            let v = s[k] - 2.0 * d[k].to_f64();
            acc[k] = if v < acc[k] { v } else { acc[k] };
        }
    }
    let mut m = acc
        .iter()
        .fold(f64::INFINITY, |m, &v| if v < m { v } else { m });
    for (d, s) in d_chunks.remainder().iter().zip(s_chunks.remainder()) {
        let v = s - 2.0 * d.to_f64();
        if v < m {
            m = v;
        }
    }
    m
}

/// Push `offset + x` for every x with `shift[x] - 2 dots[x] <= threshold`
/// (ascending x).
#[inline]
fn push_at_most<T: GemmScalar>(
    dots: &[T],
    shift: &[f64],
    threshold: f64,
    offset: usize,
    out: &mut Vec<u32>,
) {
    let mut d_chunks = dots.chunks_exact(LANES);
    let mut s_chunks = shift.chunks_exact(LANES);
    let mut base = 0;
    for (d, s) in (&mut d_chunks).zip(&mut s_chunks) {
        let mut v = [0.0; LANES];
        let mut hit = false;
        for k in 0..LANES {
            v[k] = s[k] - 2.0 * d[k].to_f64();
            hit |= v[k] <= threshold;
        }
        if hit {
            for (k, &vk) in v.iter().enumerate() {
                if vk <= threshold {
                    out.push((offset + base + k) as u32);
                }
            }
        }
        base += LANES;
    }
    for (k, (d, s)) in d_chunks
        .remainder()
        .iter()
        .zip(s_chunks.remainder())
        .enumerate()
    {
        if s - 2.0 * d.to_f64() <= threshold {
            out.push((offset + base + k) as u32);
        }
    }
}

/// Higham's `gamma_n = n u / (1 - n u)`.
fn gamma(n: usize, unit_roundoff: f64) -> f64 {
    let nu = n as f64 * unit_roundoff;
    nu / (1.0 - nu)
}

impl ErrorModel {
    pub(crate) fn new(d: usize, precision: Precision) -> Self {
        let u64_ = f64::EPSILON / 2.0;
        // The direct definition F differs from the real distance R by at
        // most gamma_{d+2} R (all terms nonnegative).
        let gamma_direct = gamma(d + 2, u64_);
        // Norms in f64 (gamma_d each), the final two additions (4u on a
        // magnitude <= 2(nx + nq)).
        let f64_tail = gamma(d, u64_) + 5.0 * u64_;
        let kappa_real = match precision {
            // dot product: 2 gamma_d |x||y| <= gamma_d (nx + nq).
            Precision::F64 => gamma(d, u64_) + f64_tail,
            Precision::F32Rerank => {
                let u32_ = f32::EPSILON as f64 / 2.0;
                // Inputs rounded to f32: 2 |x'.y' - x.y| <= (2u + u^2)(nx + nq);
                // f32 dot of the rounded inputs: gamma_d (1 + u)^2 (nx + nq).
                (2.0 * u32_ + u32_ * u32_) + gamma(d, u32_) * (1.0 + u32_) * (1.0 + u32_) + f64_tail
            }
        };
        // Underflow (subnormal products and roundings) is absolute, not
        // relative; `eta` covers it with a wide margin.
        let eta = match precision {
            Precision::F64 => (d + 4) as f64 * f64::MIN_POSITIVE * 4.0,
            Precision::F32Rerank => (d + 4) as f64 * (f32::MIN_POSITIVE as f64) * 4.0,
        };
        ErrorModel {
            // kappa bounds |G - R|; converting it to a bound on |G - F| needs
            // the (1 + gamma_direct) factor, and 2% covers the second-order
            // terms dropped above.
            kappa: kappa_real * (1.0 + gamma_direct) * 1.02,
            gamma_direct: gamma_direct * 1.02,
            eta,
        }
    }

    /// A bound on `|G - F|` for one pair (`norms = nx + nq`).
    #[inline]
    pub(crate) fn bound(&self, approx: f64, norms: f64) -> f64 {
        self.kappa * norms + self.gamma_direct * approx.abs() + self.eta
    }

    /// A pair has `F >= approx - bound`.
    #[inline]
    fn lower(&self, approx: f64, norms: f64) -> f64 {
        approx - self.bound(approx, norms)
    }

    /// The coefficient `k` of the linear bound `|G - F| <= k (nx + nq) + eta`
    /// used by the fast scan: `|G| <= 2 (nx + nq)` (up to the dot product's
    /// own rounding), and `16 u` absorbs the rounding of the scan's own few
    /// operations on magnitudes `<= 4 (nx + nq)`.
    fn linear_kappa(&self) -> f64 {
        self.kappa + 2.01 * self.gamma_direct + 16.0 * f64::EPSILON
    }
}

/// Whether f32 is safe for these values: squares and products of the
/// largest value must neither overflow nor come close.
fn fits_f32(max_abs_1: f64, max_abs_2: f64) -> bool {
    max_abs_1 < 1e15 && max_abs_2 < 1e15
}

/// The GEMM pass, generic over the arithmetic.
trait GemmScalar: faer::traits::ComplexField + Copy + Send + Sync + 'static {
    fn from_f64(v: f64) -> Self;
    fn to_f64(self) -> f64;
}

impl GemmScalar for f64 {
    #[inline]
    fn from_f64(v: f64) -> Self {
        v
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
}

impl GemmScalar for f32 {
    #[inline]
    fn from_f64(v: f64) -> Self {
        v as f32
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self as f64
    }
}

/// `dots[x, q] = emb_1[block_start + x] . queries[q]` into a column-major
/// `block_len x n_queries` buffer (one contiguous column per query).
fn gemm_block<T: GemmScalar>(
    data_1: &[T],
    d: usize,
    block_start: usize,
    block_len: usize,
    queries: &[T],
    n_queries: usize,
    dots: &mut [T],
) {
    let lhs = MatRef::from_row_major_slice(
        &data_1[block_start * d..(block_start + block_len) * d],
        block_len,
        d,
    );
    // queries is n_queries x d row-major = d x n_queries column-major.
    let rhs = MatRef::from_column_major_slice(queries, d, n_queries);
    let dst = MatMut::from_column_major_slice_mut(
        &mut dots[..block_len * n_queries],
        block_len,
        n_queries,
    );
    matmul(dst, Accum::Replace, lhs, rhs, T::one_impl(), Par::Seq);
}

/// The tiled GEMM nearest-neighbour search; inputs validated, d >= 1.
fn gemm_nearest(
    rows_1: &RowMatrix,
    rows_2: &RowMatrix,
    options: &KnnOptions,
) -> (Vec<usize>, Vec<f64>) {
    let precision = match options.precision {
        Precision::F32Rerank if fits_f32(rows_1.max_abs(), rows_2.max_abs()) => {
            Precision::F32Rerank
        }
        _ => Precision::F64,
    };
    match precision {
        Precision::F64 => gemm_nearest_typed::<f64>(rows_1, rows_2, options, precision),
        Precision::F32Rerank => gemm_nearest_typed::<f32>(rows_1, rows_2, options, precision),
    }
}

fn gemm_nearest_typed<T: GemmScalar>(
    rows_1: &RowMatrix,
    rows_2: &RowMatrix,
    options: &KnnOptions,
    precision: Precision,
) -> (Vec<usize>, Vec<f64>) {
    let d = rows_1.ncols;
    let n1 = rows_1.nrows;
    let n2 = rows_2.nrows;
    let tile_rows = if options.tile_rows == 0 {
        DEFAULT_TILE_ROWS
    } else {
        options.tile_rows
    };
    let model = ErrorModel::new(d, precision);
    let norms_1 = rows_1.sq_norms();
    let norms_2 = rows_2.sq_norms();
    let data_1: Vec<T> = rows_1.data.iter().map(|&v| T::from_f64(v)).collect();
    let block_rows = BLOCK_ROWS.min(n1);
    let kappa = model.linear_kappa();
    let shift_lo_all: Vec<f64> = norms_1.iter().map(|&nx| (1.0 - kappa) * nx).collect();
    let shift_hi_all: Vec<f64> = norms_1.iter().map(|&nx| (1.0 + kappa) * nx).collect();

    let mut p2p = vec![0usize; n2];
    let mut dist = vec![0.0f64; n2];
    p2p.par_chunks_mut(tile_rows)
        .zip(dist.par_chunks_mut(tile_rows))
        .enumerate()
        .for_each(|(tile, (p2p_tile, dist_tile))| {
            let q_start = tile * tile_rows;
            let n_q = p2p_tile.len();
            let queries: Vec<T> = rows_2.data[q_start * d..(q_start + n_q) * d]
                .iter()
                .map(|&v| T::from_f64(v))
                .collect();
            let mut dots = vec![T::from_f64(0.0); block_rows * n_q];
            // Per query: the smallest upper bound of F so far, and the rows
            // whose lower bound was below it when they were scanned (a
            // superset of the final candidates, re-ranked exactly below).
            let mut best_upper = vec![f64::INFINITY; n_q];
            let mut candidates: Vec<Vec<u32>> = vec![Vec::new(); n_q];
            let mut block_start = 0;
            while block_start < n1 {
                let block_len = block_rows.min(n1 - block_start);
                gemm_block(&data_1, d, block_start, block_len, &queries, n_q, &mut dots);
                let block = block_start..block_start + block_len;
                let shift_lo = &shift_lo_all[block.clone()];
                let shift_hi = &shift_hi_all[block];
                for q in 0..n_q {
                    let nq = norms_2[q_start + q];
                    let column = &dots[q * block_len..(q + 1) * block_len];
                    // Upper bound of F over this block: min_x (1 + k) nx - 2 dot,
                    // plus the query's share, rounded upward.
                    let v = min_shifted(column, shift_hi) + (1.0 + kappa) * nq + model.eta;
                    let upper = v + 4.0 * U64 * v.abs();
                    if upper < best_upper[q] {
                        best_upper[q] = upper;
                    }
                    let u = best_upper[q];
                    // Rows with (1 - k) nx - 2 dot <= threshold may have F <= u.
                    let threshold = u - (1.0 - kappa) * nq + model.eta + 4.0 * U64 * (u.abs() + nq);
                    push_at_most(column, shift_lo, threshold, block_start, &mut candidates[q]);
                }
                block_start += block_len;
            }
            for q in 0..n_q {
                let query = rows_2.row(q_start + q);
                let mut best = (f64::INFINITY, usize::MAX);
                // Candidates are in ascending index order, so a strict `<`
                // keeps the smallest index among ties.
                for &x in &candidates[q] {
                    let x = x as usize;
                    let f = squared_distance(rows_1.row(x), query);
                    if f < best.0 {
                        best = (f, x);
                    }
                }
                p2p_tile[q] = best.1;
                dist_tile[q] = best.0;
            }
        });
    (p2p, dist)
}

/// For each row j of `emb_2`, every row i of `emb_1` that may satisfy
/// `sqrt(squared_distance(emb_1[i], emb_2[j])) <= reach_of_query[j] + reach_of_row[i]`,
/// with a rigorous lower bound of its [`squared_distance`] (clamped at 0):
/// a superset of the exact answer (rows within the rounding bound also come
/// back), ascending in i. Inputs must be validated.
pub(crate) fn within_reach(
    rows_1: &RowMatrix,
    rows_2: &RowMatrix,
    reach_of_query: &[f64],
    reach_of_row: &[f64],
) -> Vec<Vec<(u32, f64)>> {
    let d = rows_1.ncols;
    let n1 = rows_1.nrows;
    let model = ErrorModel::new(d, Precision::F64);
    let norms_1 = rows_1.sq_norms();
    let norms_2 = rows_2.sq_norms();
    let block_rows = BLOCK_ROWS.min(n1);
    let tile_rows = DEFAULT_TILE_ROWS;
    let mut out: Vec<Vec<(u32, f64)>> = vec![Vec::new(); rows_2.nrows];
    out.par_chunks_mut(tile_rows)
        .enumerate()
        .for_each(|(tile, out_tile)| {
            let q_start = tile * tile_rows;
            let n_q = out_tile.len();
            let queries = &rows_2.data[q_start * d..(q_start + n_q) * d];
            let mut dots = vec![0.0f64; block_rows * n_q];
            let mut block_start = 0;
            while block_start < n1 {
                let block_len = block_rows.min(n1 - block_start);
                gemm_block(
                    &rows_1.data,
                    d,
                    block_start,
                    block_len,
                    queries,
                    n_q,
                    &mut dots,
                );
                let block = block_start..block_start + block_len;
                for (q, found) in out_tile.iter_mut().enumerate() {
                    let nq = norms_2[q_start + q];
                    let reach_q = reach_of_query[q_start + q];
                    let column = &dots[q * block_len..(q + 1) * block_len];
                    for (x, ((&dot, &nx), &reach_x)) in column
                        .iter()
                        .zip(&norms_1[block.clone()])
                        .zip(&reach_of_row[block.clone()])
                        .enumerate()
                    {
                        let lower = model.lower(nx + nq - 2.0 * dot, nx + nq);
                        let r = reach_q + reach_x;
                        // (1 + 4u) covers the rounding of r * r.
                        if lower <= r * r * (1.0 + 4.0 * U64) {
                            found.push(((block_start + x) as u32, lower.max(0.0)));
                        }
                    }
                }
                block_start += block_len;
            }
        });
    out
}
