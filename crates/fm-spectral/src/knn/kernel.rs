//! The inner loop of the pruned search: one query ball (at most [`LANES`]
//! queries) against one data ball, read in place.
//!
//! A general GEMM would need the surviving data balls gathered and packed
//! for every query ball, which costs as much as the few dot products per
//! row; instead the queries are stored transposed (`d x LANES`) and each
//! step multiplies [`ROWS`] contiguous data rows by them, the accumulators
//! staying in registers. The two scans of the brute force's rounding bounds
//! ([`ScanBounds`]) then run across the queries of a row.
//!
//! Every function here is `#[inline(always)]`: they are compiled into the
//! AVX-512 / AVX2 + FMA variants of their caller (`Context::search_ball` in
//! [`super::pruned`]), which uses FMA there (`FUSED`); the dot products stay
//! within the same rounding bound either way.

use super::brute::{GemmScalar, ScanBounds};

/// Queries per tile: the vector width of the accumulators.
pub(super) const LANES: usize = 16;

/// Data rows per kernel step; data balls are padded to a multiple.
pub(super) const ROWS: usize = 4;

/// Row id of the padding rows (never a real row: `n1 < 2^32 - 1`).
pub(super) const PAD_ID: u32 = u32::MAX;

/// One query ball: its rows transposed, squared norms and running bounds.
pub(super) struct QueryTile<T> {
    /// `transposed[k * LANES + l]` = coordinate k of query l (zero for
    /// `l >= n_q`).
    pub(super) transposed: Vec<T>,
    pub(super) norms: [f64; LANES],
    /// Upper bound of each query's exact minimum F so far.
    pub(super) best_upper: [f64; LANES],
    pub(super) n_q: usize,
}

impl<T: GemmScalar> Default for QueryTile<T> {
    fn default() -> Self {
        QueryTile {
            transposed: Vec::new(),
            norms: [0.0; LANES],
            best_upper: [f64::INFINITY; LANES],
            n_q: 0,
        }
    }
}

impl<T: GemmScalar> QueryTile<T> {
    /// Load `rows` (at most [`LANES`], each of length d) with squared norms
    /// `norms`; bounds start at infinity.
    pub(super) fn load<'a>(&mut self, d: usize, rows: impl Iterator<Item = (&'a [f64], f64)>) {
        self.transposed.clear();
        self.transposed.resize(d * LANES, T::from_f64(0.0));
        self.norms = [0.0; LANES];
        self.best_upper = [f64::INFINITY; LANES];
        self.n_q = 0;
        for (l, (row, norm)) in rows.enumerate() {
            for (k, &v) in row.iter().enumerate() {
                self.transposed[k * LANES + l] = T::from_f64(v);
            }
            self.norms[l] = norm;
            self.n_q = l + 1;
        }
    }

    /// The largest bound over the tile's queries.
    pub(super) fn worst_upper(&self) -> f64 {
        self.best_upper[..self.n_q]
            .iter()
            .fold(0.0f64, |m, &u| m.max(u))
    }
}

/// `dots[r * LANES + l]` = data row r . query l for the rows of `data`
/// (`rows * d` values, rows a multiple of [`ROWS`]).
#[inline(always)]
fn dot_rows<T: GemmScalar, const FUSED: bool>(
    data: &[T],
    d: usize,
    transposed: &[T],
    dots: &mut [T],
) {
    let zero = T::from_f64(0.0);
    let transposed = &transposed[..d * LANES];
    for (step, out) in data
        .chunks_exact(ROWS * d)
        .zip(dots.chunks_exact_mut(ROWS * LANES))
    {
        let mut acc = [[zero; LANES]; ROWS];
        let rows: [&[T]; ROWS] = std::array::from_fn(|i| &step[i * d..(i + 1) * d]);
        for (k, q) in transposed.chunks_exact(LANES).enumerate() {
            let q: &[T; LANES] = q.try_into().expect("chunks of LANES");
            for i in 0..ROWS {
                let x = rows[i][k];
                for l in 0..LANES {
                    acc[i][l] = if FUSED {
                        x.fused_mul_add(q[l], acc[i][l])
                    } else {
                        acc[i][l] + x * q[l]
                    };
                }
            }
        }
        for (o, a) in out.chunks_exact_mut(LANES).zip(&acc) {
            o.copy_from_slice(a);
        }
    }
}

/// Scan one data ball (`data`: rows x d in the GEMM arithmetic, rows a
/// multiple of [`ROWS`]; `shift_lo`, `shift_hi`, `ids` per row, padding rows
/// with infinite shifts and [`PAD_ID`]) for the tile's queries: tighten
/// `tile.best_upper` and push `(lane, row id)` for every row that may have
/// `F <= best_upper` (the brute force's test, per query).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn scan_ball<T: GemmScalar, const FUSED: bool>(
    data: &[T],
    shift_lo: &[f64],
    shift_hi: &[f64],
    ids: &[u32],
    d: usize,
    tile: &mut QueryTile<T>,
    scan: &ScanBounds,
    dots: &mut Vec<T>,
    out: &mut Vec<(u32, u32)>,
) {
    let rows = ids.len();
    dots.resize(rows * LANES, T::from_f64(0.0));
    let dots = &mut dots[..rows * LANES];
    dot_rows::<T, FUSED>(&data[..rows * d], d, &tile.transposed, dots);

    let mut min_hi = [f64::INFINITY; LANES];
    for (row, &s) in dots.chunks_exact(LANES).zip(&shift_hi[..rows]) {
        for l in 0..LANES {
            let v = s - 2.0 * row[l].to_f64();
            min_hi[l] = if v < min_hi[l] { v } else { min_hi[l] };
        }
    }
    let mut threshold = [f64::NEG_INFINITY; LANES];
    for l in 0..tile.n_q {
        let upper = scan.upper(min_hi[l], tile.norms[l]);
        if upper < tile.best_upper[l] {
            tile.best_upper[l] = upper;
        }
        threshold[l] = scan.threshold(tile.best_upper[l], tile.norms[l]);
    }
    for ((row, &s), &id) in dots.chunks_exact(LANES).zip(&shift_lo[..rows]).zip(ids) {
        let mut v = [0.0; LANES];
        let mut hit = false;
        for l in 0..LANES {
            v[l] = s - 2.0 * row[l].to_f64();
            hit |= v[l] <= threshold[l];
        }
        if hit && id != PAD_ID {
            for l in 0..LANES {
                if v[l] <= threshold[l] {
                    out.push((l as u32, id));
                }
            }
        }
    }
}

/// Whether a data ball (center `center` in the GEMM arithmetic, d values,
/// with `center_shift_lo` = the scan's low shift of its squared norm, and
/// `radius` >= the real distance from the center to any of its rows) may
/// hold a row within `reach[l]` (real distance) of some query l of the
/// tile, as the brute force's test [`ScanBounds::threshold`] on the center
/// with `u = ((radius + reach) (1 + rel))^2`: when it fails, the real
/// distance from query l to the center exceeds `radius + reach[l]`, hence
/// to every row of the ball exceeds `reach[l]`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn ball_within_reach<T: GemmScalar, const FUSED: bool>(
    center: &[T],
    center_shift_lo: f64,
    radius: f64,
    tile: &QueryTile<T>,
    reach: &[f64; LANES],
    rel: f64,
    scan: &ScanBounds,
) -> bool {
    let zero = T::from_f64(0.0);
    let mut acc = [zero; LANES];
    for (&x, q) in center.iter().zip(tile.transposed.chunks_exact(LANES)) {
        let q: &[T; LANES] = q.try_into().expect("chunks of LANES");
        for l in 0..LANES {
            acc[l] = if FUSED {
                x.fused_mul_add(q[l], acc[l])
            } else {
                acc[l] + x * q[l]
            };
        }
    }
    (0..tile.n_q).any(|l| {
        if !reach[l].is_finite() {
            return true;
        }
        let r = (radius + reach[l]) * (1.0 + rel);
        let threshold = scan.threshold(r * r, tile.norms[l]);
        center_shift_lo - 2.0 * acc[l].to_f64() <= threshold
    })
}
