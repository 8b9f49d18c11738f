//! Blocked brute force through GEMM and the rigorous rounding model shared
//! with the cluster-pruned search ([`super::pruned`]).
//!
//! `||x||^2 - 2 x.y + ||y||^2` in f64 or f32 suffers from cancellation, so
//! each approximate distance `G` carries a rigorous bound `b` on `|G - F|`
//! (F the defining [`squared_distance`]; standard `gamma_n` bounds of Higham,
//! *Accuracy and Stability of Numerical Algorithms* §3.1, valid for any
//! summation order and with FMA; for f32 also the rounding of the inputs to
//! f32). A row can be the exact answer only if `G - b <= min (G + b)`; those
//! few candidates are re-ranked with [`squared_distance`].

use super::simd::multiversion;
use super::{KnnOptions, Precision, RowMatrix, DEFAULT_TILE_ROWS};
use crate::knn::squared_distance;
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use rayon::prelude::*;

/// Rows of `emb_1` per GEMM block: a `BLOCK_ROWS x tile_rows` block of dot
/// products (512 KB in f32) stays in the L2 cache for the two scans.
const BLOCK_ROWS: usize = 512;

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
pub(super) const U64: f64 = f64::EPSILON / 2.0;

/// Lanes of the hand-unrolled scans (lets LLVM vectorize the min / compare).
const LANES: usize = 8;

multiversion! {
    /// `min_x shift[x] - 2 dots[x]`.
    pub(super) fn min_shifted<T: GemmScalar>(dots: &[T], shift: &[f64]) -> f64 {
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
}

multiversion! {
    /// Push `offset + x` for every x with `shift[x] - 2 dots[x] <= threshold`
    /// (ascending x).
    pub(super) fn push_at_most<T: GemmScalar>(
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
}

/// Higham's `gamma_n = n u / (1 - n u)`.
pub(super) fn gamma(n: usize, unit_roundoff: f64) -> f64 {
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
    pub(super) fn lower(&self, approx: f64, norms: f64) -> f64 {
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

/// The fast scan of one query's column of dot products `dots[x]`, with
/// `kappa` the linear coefficient of [`ErrorModel`]: `(1 - kappa) nx - 2 dot`
/// and `(1 + kappa) nx - 2 dot` (the "shifted" values) plus the query's share
/// bracket F for row x.
#[derive(Debug, Clone, Copy)]
pub(super) struct ScanBounds {
    kappa: f64,
    eta: f64,
}

impl ScanBounds {
    pub(super) fn new(model: &ErrorModel) -> Self {
        ScanBounds {
            kappa: model.linear_kappa(),
            eta: model.eta,
        }
    }

    /// `((1 - kappa) nx, (1 + kappa) nx)` for every squared row norm.
    pub(super) fn shifts(&self, norms: &[f64]) -> (Vec<f64>, Vec<f64>) {
        (
            norms.iter().map(|&nx| (1.0 - self.kappa) * nx).collect(),
            norms.iter().map(|&nx| (1.0 + self.kappa) * nx).collect(),
        )
    }

    /// An upper bound of min F over a block from `min_hi = min_x (1 + kappa)
    /// nx - 2 dot` and the query's squared norm `nq`, rounded upward.
    #[inline(always)]
    pub(super) fn upper(&self, min_hi: f64, nq: f64) -> f64 {
        let v = min_hi + (1.0 + self.kappa) * nq + self.eta;
        v + 4.0 * U64 * v.abs()
    }

    /// Rows with `(1 - kappa) nx - 2 dot <= threshold(u, nq)` may have
    /// `F <= u`; all others have `F > u`.
    #[inline(always)]
    pub(super) fn threshold(&self, u: f64, nq: f64) -> f64 {
        u - (1.0 - self.kappa) * nq + self.eta + 4.0 * U64 * (u.abs() + nq)
    }
}

/// Whether f32 is safe for these values: squares and products of the
/// largest value must neither overflow nor come close.
fn fits_f32(max_abs_1: f64, max_abs_2: f64) -> bool {
    max_abs_1 < 1e15 && max_abs_2 < 1e15
}

/// The GEMM pass, generic over the arithmetic.
pub(super) trait GemmScalar:
    faer::traits::ComplexField
    + Copy
    + Send
    + Sync
    + 'static
    + std::ops::Add<Output = Self>
    + std::ops::Mul<Output = Self>
{
    fn from_f64(v: f64) -> Self;
    fn to_f64(self) -> f64;
    /// `self * a + b` with one rounding (only call where FMA is native).
    fn fused_mul_add(self, a: Self, b: Self) -> Self;
}

impl GemmScalar for f64 {
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn fused_mul_add(self, a: Self, b: Self) -> Self {
        self.mul_add(a, b)
    }
}

impl GemmScalar for f32 {
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn fused_mul_add(self, a: Self, b: Self) -> Self {
        self.mul_add(a, b)
    }
}

/// `dots[x, q] = emb_1[block_start + x] . queries[q]` into a column-major
/// `block_len x n_queries` buffer (one contiguous column per query).
pub(super) fn gemm_block<T: GemmScalar>(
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

/// `wanted`, unless f32 cannot hold the values safely.
pub(super) fn effective_precision(
    wanted: Precision,
    rows_1: &RowMatrix,
    rows_2: &RowMatrix,
) -> Precision {
    match wanted {
        Precision::F32Rerank if fits_f32(rows_1.max_abs(), rows_2.max_abs()) => {
            Precision::F32Rerank
        }
        _ => Precision::F64,
    }
}

/// The tiled GEMM nearest-neighbour search; inputs validated, d >= 1.
pub(super) fn gemm_nearest(
    rows_1: &RowMatrix,
    rows_2: &RowMatrix,
    options: &KnnOptions,
) -> (Vec<usize>, Vec<f64>) {
    let precision = effective_precision(options.precision, rows_1, rows_2);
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
    let scan = ScanBounds::new(&model);
    let (shift_lo_all, shift_hi_all) = scan.shifts(&norms_1);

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
                    let upper = scan.upper(min_shifted(column, shift_hi), nq);
                    if upper < best_upper[q] {
                        best_upper[q] = upper;
                    }
                    let threshold = scan.threshold(best_upper[q], nq);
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
