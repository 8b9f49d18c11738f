//! Exact cluster-pruned nearest neighbours.
//!
//! Both point sets are covered by small balls ([`Clusters`]): data balls
//! `(c_p, R_p)` over `emb_1`, query balls `(c_q, R_q)` over `emb_2`. For a
//! query ball, the triangle inequality bounds the real distance of any of
//! its queries to any row of a data ball from below by
//! `LB = ||c_q - c_p|| - R_q - R_p`. The data balls overlapping the query
//! ball are scanned first, gathered into contiguous blocks, with the GEMM
//! and the rigorous rounding bounds of the brute force ([`super::brute`]),
//! which also give each query an upper bound `U_j` of its exact minimum.
//! A data ball with `LB > sqrt(max_j U_j)` (with a relative and an absolute
//! margin covering every rounding of `LB`, see
//! [`cluster::relative_margin`]) has `F > U_j` for every query of the ball
//! and every row: neither the answer nor a tie, so it is skipped; the others
//! are scanned block after block, the bound tightening as they go. The
//! surviving candidates are re-ranked with the defining
//! [`squared_distance`], ties to the smallest index, so the result is the
//! brute force's, bit for bit.
//!
//! A previous map (hint) seeds `U_j` with the exact distance to the hinted
//! row, which only tightens the bounds earlier.

use super::brute::{
    effective_precision, gemm_block, gemm_nearest, ErrorModel, GemmScalar, ScanBounds,
};
use super::cluster::{self, Clusters, Partition, ABSOLUTE_MARGIN};
use super::kernel::{ball_within_reach, scan_ball, QueryTile, LANES, PAD_ID, ROWS};
use super::simd::multiversion;
use super::{squared_distance, KnnOptions, Precision, RowMatrix, SearchMemory};
use rayon::prelude::*;

/// What to do when pruning turns out not to pay.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Fallback {
    /// Always prune (tests, explicit [`super::Strategy::Pruned`]).
    Never,
    /// Use brute force when the data balls overlap too much
    /// ([`MAX_OVERLAP`]), or, for the
    /// remaining queries, after a sample of query balls scanned more than
    /// [`MAX_SCANNED_FRACTION`] of the rows.
    WhenUnprofitable,
}

/// Above this fraction of scanned rows (a scanned row costs about 1.3 times
/// a row of the brute force, and the balls must be built) brute force is
/// faster.
const MAX_SCANNED_FRACTION: f64 = 0.5;

/// Data balls whose overlaps estimate how spread out the data is.
const OVERLAP_SAMPLE: usize = 32;

/// Above this mean fraction of overlapping data balls, every query ball
/// would scan most of them: brute force without building the query balls
/// (uniform random data: ~1; samples of a surface: 0.04 to 0.2, the raw
/// k = 60 eigenbasis of a 5K-vertex mesh: 0.45).
const MAX_OVERLAP: f64 = 0.4;

/// With [`Fallback::WhenUnprofitable`], one group of query balls in this
/// many is searched first, as a sample.
const SAMPLE_STRIDE: usize = 8;

/// Query balls per parallel task: their distances to all data-ball centers
/// come from one GEMM.
const GROUP_BALLS: usize = 8;

/// Values beyond this magnitude could overflow the squared distances of
/// the pruning bounds.
const MAX_SAFE_ABS: f64 = 1e100;

/// Whether the pruning bounds are free of overflow for these values.
pub(super) fn bounds_are_safe(rows_1: &RowMatrix, rows_2: &RowMatrix) -> bool {
    rows_1.max_abs() <= MAX_SAFE_ABS && rows_2.max_abs() <= MAX_SAFE_ABS
}

/// Rows per data ball and per query ball (at most [`LANES`]).
fn cluster_sizes(options: &KnnOptions) -> (usize, usize) {
    match options.cluster_rows {
        0 => (16, LANES),
        r => (r, r.min(LANES)),
    }
}

/// p2p and exact squared distances (n2 entries each) for validated inputs
/// with [`bounds_are_safe`]; `hint` has n2 entries below n1. The ball
/// partitions come from and go to `memory` (pruning only).
pub(super) fn pruned_nearest(
    rows_1: &RowMatrix,
    rows_2: &RowMatrix,
    hint: Option<&[usize]>,
    options: &KnnOptions,
    fallback: Fallback,
    memory: &mut SearchMemory,
) -> (Vec<usize>, Vec<f64>) {
    let precision = effective_precision(options.precision, rows_1, rows_2);
    match precision {
        Precision::F64 => {
            pruned_typed::<f64>(rows_1, rows_2, hint, options, fallback, precision, memory)
        }
        Precision::F32Rerank => {
            pruned_typed::<f32>(rows_1, rows_2, hint, options, fallback, precision, memory)
        }
    }
}

/// The balls of one point set with their centers' squared norms.
struct Balls {
    clusters: Clusters,
    center_norms: Vec<f64>,
}

impl Balls {
    /// The balls of `rows`, reusing the partition in `memory` when it still
    /// fits (see [`Clusters::build_reusing`]).
    fn new(rows: &RowMatrix, max_rows: usize, memory: &mut Option<Partition>) -> Self {
        let clusters = Clusters::build_reusing(rows, max_rows, memory);
        let center_norms = (0..clusters.len())
            .map(|c| cluster::dot(clusters.center(c), clusters.center(c)))
            .collect();
        Balls {
            clusters,
            center_norms,
        }
    }
}

impl Balls {
    /// The mean, over up to [`OVERLAP_SAMPLE`] evenly spread balls, of the
    /// fraction of balls that intersect it (by the computed center distances
    /// and radii; an estimate, not a bound).
    fn overlap(&self) -> f64 {
        let clusters = &self.clusters;
        let n = clusters.len();
        let sample = n.min(OVERLAP_SAMPLE);
        let hits: usize = (0..sample)
            .map(|k| k * n / sample)
            .map(|p| {
                (0..n)
                    .filter(|&q| {
                        let reach = clusters.radius(p) + clusters.radius(q);
                        cluster::dist2(clusters.center(p), clusters.center(q)) <= reach * reach
                    })
                    .count()
            })
            .sum();
        hits as f64 / (sample * n) as f64
    }
}

/// `emb_1` in ball order, in the GEMM's arithmetic, with what the scan
/// needs; each ball padded to a multiple of [`ROWS`] rows (padding rows:
/// zeros, infinite shifts, [`PAD_ID`]).
struct DataIndex<T> {
    balls: Balls,
    /// Padded rows, row-major.
    data: Vec<T>,
    /// Original row of each padded position.
    ids: Vec<u32>,
    shift_lo: Vec<f64>,
    shift_hi: Vec<f64>,
    /// First padded position of each ball, and one past the last ball.
    starts: Vec<usize>,
    /// Ball centers in the GEMM arithmetic (one row of d each) and the
    /// scan's low shifts of their squared norms.
    centers: Vec<T>,
    center_shift_lo: Vec<f64>,
    d: usize,
}

impl<T: GemmScalar> DataIndex<T> {
    fn new(rows_1: &RowMatrix, balls: Balls, scan: &ScanBounds) -> Self {
        let d = rows_1.ncols;
        let norms_1 = rows_1.sq_norms();
        let (lo_1, hi_1) = scan.shifts(&norms_1);
        let n_balls = balls.clusters.len();
        let padded = rows_1.nrows + n_balls * (ROWS - 1);
        let centers = balls
            .clusters
            .centers()
            .iter()
            .map(|&v| T::from_f64(v))
            .collect();
        let center_shift_lo = scan.shifts(&balls.center_norms).0;
        let mut index = DataIndex {
            data: Vec::with_capacity(padded * d),
            ids: Vec::with_capacity(padded),
            shift_lo: Vec::with_capacity(padded),
            shift_hi: Vec::with_capacity(padded),
            starts: Vec::with_capacity(n_balls + 1),
            centers,
            center_shift_lo,
            balls,
            d,
        };
        for p in 0..n_balls {
            index.starts.push(index.ids.len());
            let members = index.balls.clusters.members(p);
            for &i in members {
                let i = i as usize;
                index
                    .data
                    .extend(rows_1.row(i).iter().map(|&v| T::from_f64(v)));
                index.ids.push(i as u32);
                index.shift_lo.push(lo_1[i]);
                index.shift_hi.push(hi_1[i]);
            }
            for _ in 0..members.len().next_multiple_of(ROWS) - members.len() {
                index.data.extend(std::iter::repeat_n(T::from_f64(0.0), d));
                index.ids.push(PAD_ID);
                index.shift_lo.push(f64::INFINITY);
                index.shift_hi.push(f64::INFINITY);
            }
        }
        index.starts.push(index.ids.len());
        index
    }
}

/// The answers of a group of query balls.
struct GroupAnswer {
    /// (query row, nearest row of emb_1, its squared distance).
    answers: Vec<(u32, u32, f64)>,
    /// Sum over queries of the rows scanned for them.
    work: f64,
}

fn pruned_typed<T: GemmScalar>(
    rows_1: &RowMatrix,
    rows_2: &RowMatrix,
    hint: Option<&[usize]>,
    options: &KnnOptions,
    fallback: Fallback,
    precision: Precision,
    memory: &mut SearchMemory,
) -> (Vec<usize>, Vec<f64>) {
    let d = rows_1.ncols;
    let (n1, n2) = (rows_1.nrows, rows_2.nrows);
    let (data_rows, query_rows) = cluster_sizes(options);
    let data_balls = Balls::new(rows_1, data_rows, &mut memory.data);
    if fallback == Fallback::WhenUnprofitable && data_balls.overlap() > MAX_OVERLAP {
        // Balls that overlap each other are scanned together whatever the
        // queries: the data is too spread out (high intrinsic dimension).
        return gemm_nearest(rows_1, rows_2, options);
    }
    let query_balls = Balls::new(rows_2, query_rows, &mut memory.queries);
    let scan = ScanBounds::new(&ErrorModel::new(d, precision));
    let norms_2 = rows_2.sq_norms();
    let index = DataIndex::<T>::new(rows_1, data_balls, &scan);
    let ctx = Context {
        index: &index,
        queries: &query_balls,
        rows_1,
        rows_2,
        norms_2: &norms_2,
        hint,
        scan,
        centers: ErrorModel::new(d, Precision::F64),
        rel: cluster::relative_margin(d),
    };

    let n_groups = query_balls.clusters.len().div_ceil(GROUP_BALLS);
    let search = |groups: &[usize]| -> Vec<GroupAnswer> {
        groups
            .par_iter()
            .map_init(Scratch::<T>::default, |scratch, &g| {
                ctx.search_group(g, scratch)
            })
            .collect()
    };
    let mut p2p = vec![0usize; n2];
    let mut dist = vec![0.0f64; n2];
    let mut write = |answers: &[GroupAnswer]| {
        for group in answers {
            for &(j, i, f) in &group.answers {
                p2p[j as usize] = i as usize;
                dist[j as usize] = f;
            }
        }
    };
    // With a fallback, a strided sample of groups goes first (their answers
    // are kept) and decides how the others are searched.
    let sampling = fallback == Fallback::WhenUnprofitable && n_groups >= 2 * SAMPLE_STRIDE;
    let (first, rest): (Vec<usize>, Vec<usize>) =
        (0..n_groups).partition(|&g| !sampling || g % SAMPLE_STRIDE == 0);
    let answered = search(&first);
    write(&answered);
    if rest.is_empty() {
        return (p2p, dist);
    }
    let work: f64 = answered.iter().map(|a| a.work).sum();
    let sampled_queries: usize = answered.iter().map(|a| a.answers.len()).sum();
    if work <= MAX_SCANNED_FRACTION * (n1 * sampled_queries) as f64 {
        write(&search(&rest));
        return (p2p, dist);
    }
    let rest_rows: Vec<u32> = rest
        .iter()
        .flat_map(|&g| ctx.group_balls(g))
        .flat_map(|c| query_balls.clusters.members(c).iter().copied())
        .collect();
    let mut rest_matrix = RowMatrix {
        data: Vec::with_capacity(rest_rows.len() * d),
        nrows: rest_rows.len(),
        ncols: d,
    };
    for &j in &rest_rows {
        rest_matrix.data.extend_from_slice(rows_2.row(j as usize));
    }
    let (rest_p2p, rest_dist) = gemm_nearest(rows_1, &rest_matrix, options);
    for ((&j, i), f) in rest_rows.iter().zip(rest_p2p).zip(rest_dist) {
        p2p[j as usize] = i;
        dist[j as usize] = f;
    }
    (p2p, dist)
}

/// What every group's search reads.
struct Context<'a, T> {
    index: &'a DataIndex<T>,
    queries: &'a Balls,
    rows_1: &'a RowMatrix,
    rows_2: &'a RowMatrix,
    norms_2: &'a [f64],
    hint: Option<&'a [usize]>,
    scan: ScanBounds,
    /// Rounding model of the f64 GEMM between ball centers.
    centers: ErrorModel,
    /// [`cluster::relative_margin`] of d.
    rel: f64,
}

/// Buffers reused from group to group by one thread.
struct Scratch<T> {
    center_dots: Vec<f64>,
    group_centers: Vec<f64>,
    lower: Vec<f64>,
    live: Vec<(f64, u32)>,
    tile: QueryTile<T>,
    /// (lane of the query in the tile, row of emb_1).
    candidates: Vec<(u32, u32)>,
    dots: Vec<T>,
}

impl<T: GemmScalar> Default for Scratch<T> {
    fn default() -> Self {
        Scratch {
            center_dots: Vec::new(),
            group_centers: Vec::new(),
            lower: Vec::new(),
            live: Vec::new(),
            tile: QueryTile::default(),
            candidates: Vec::new(),
            dots: Vec::new(),
        }
    }
}

impl<T: GemmScalar> Context<'_, T> {
    /// The query balls of group `g`.
    fn group_balls(&self, g: usize) -> std::ops::Range<usize> {
        let n = self.queries.clusters.len();
        g * GROUP_BALLS..((g + 1) * GROUP_BALLS).min(n)
    }

    /// Exact nearest neighbours of the queries of the balls of group `g`.
    fn search_group(&self, g: usize, scratch: &mut Scratch<T>) -> GroupAnswer {
        let balls = self.group_balls(g);
        let data_balls = &self.index.balls;
        let k1 = data_balls.clusters.len();
        let d = self.index.d;
        // Dot products of the group's centers with every data center.
        scratch.group_centers.clear();
        for c in balls.clone() {
            scratch
                .group_centers
                .extend_from_slice(self.queries.clusters.center(c));
        }
        scratch.center_dots.resize(k1 * balls.len(), 0.0);
        gemm_block(
            data_balls.clusters.centers(),
            d,
            0,
            k1,
            &scratch.group_centers,
            balls.len(),
            &mut scratch.center_dots,
        );
        let mut out = GroupAnswer {
            answers: Vec::new(),
            work: 0.0,
        };
        for (local, c) in balls.enumerate() {
            scratch.lower.resize(k1, 0.0);
            lower_bounds(
                &scratch.center_dots[local * k1..(local + 1) * k1],
                &data_balls.center_norms,
                data_balls.clusters.radii(),
                self.queries.center_norms[c],
                self.queries.clusters.radius(c),
                self.centers,
                self.rel,
                &mut scratch.lower,
            );
            self.search_ball(c, scratch, &mut out);
        }
        out
    }

    /// Exact nearest neighbours of the queries of ball `c`, given the lower
    /// bounds `scratch.lower` of its distances to the data balls, with the
    /// widest vector extension available.
    fn search_ball(&self, c: usize, scratch: &mut Scratch<T>, out: &mut GroupAnswer) {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                // SAFETY: the CPU supports AVX-512F (checked above).
                return unsafe { self.search_ball_avx512(c, scratch, out) };
            }
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                // SAFETY: the CPU supports AVX2 and FMA (checked above).
                return unsafe { self.search_ball_avx2(c, scratch, out) };
            }
        }
        self.search_ball_impl::<false>(c, scratch, out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn search_ball_avx512(&self, c: usize, scratch: &mut Scratch<T>, out: &mut GroupAnswer) {
        self.search_ball_impl::<true>(c, scratch, out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn search_ball_avx2(&self, c: usize, scratch: &mut Scratch<T>, out: &mut GroupAnswer) {
        self.search_ball_impl::<true>(c, scratch, out)
    }

    /// [`Context::search_ball`]; `FUSED`: the dot products use FMA.
    #[inline(always)]
    fn search_ball_impl<const FUSED: bool>(
        &self,
        c: usize,
        scratch: &mut Scratch<T>,
        out: &mut GroupAnswer,
    ) {
        let index = self.index;
        let d = index.d;
        let queries_ids = self.queries.clusters.members(c);
        let n_q = queries_ids.len();
        let tile = &mut scratch.tile;
        tile.load(
            d,
            queries_ids
                .iter()
                .map(|&j| (self.rows_2.row(j as usize), self.norms_2[j as usize])),
        );
        scratch.candidates.clear();
        if let Some(hint) = self.hint {
            for (l, &j) in queries_ids.iter().enumerate() {
                let i = hint[j as usize];
                tile.best_upper[l] =
                    squared_distance(self.rows_1.row(i), self.rows_2.row(j as usize));
                // The hinted row is a candidate by itself: F(i) = U exactly.
                scratch.candidates.push((l as u32, i as u32));
            }
        }

        let mut scanned_rows = 0;
        // First the balls overlapping the query ball (or the closest one):
        // they hold most answers, and their bounds prune the rest.
        let reach = self.reach(tile.worst_upper());
        let live = &mut scratch.live;
        live.clear();
        live.extend(
            scratch
                .lower
                .iter()
                .enumerate()
                .filter(|&(_, &lb)| lb <= reach)
                .map(|(p, &lb)| (lb, p as u32)),
        );
        let first_reach = live
            .iter()
            .fold(f64::INFINITY, |m, &(lb, _)| m.min(lb))
            .max(0.0);
        for &(lb, p) in live.iter() {
            if lb <= first_reach {
                scanned_rows += self.scan_data_ball::<FUSED>(
                    p as usize,
                    tile,
                    &mut scratch.dots,
                    &mut scratch.candidates,
                );
            }
        }
        // Then the others by increasing lower bound, while it stays within
        // the reach of the tightening upper bounds.
        let mut reach = self.reach(tile.worst_upper());
        live.retain(|&(lb, _)| lb > first_reach && lb <= reach);
        live.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut lane_reach = self.lane_reach(tile);
        for &(lb, p) in live.iter() {
            if lb > reach {
                break;
            }
            let p = p as usize;
            // The ball-level bound used the whole query ball; the queries'
            // own distances to the center often exclude it too.
            if !ball_within_reach::<T, FUSED>(
                &index.centers[p * d..(p + 1) * d],
                index.center_shift_lo[p],
                index.balls.clusters.radius(p),
                tile,
                &lane_reach,
                self.rel,
                &self.scan,
            ) {
                continue;
            }
            scanned_rows +=
                self.scan_data_ball::<FUSED>(p, tile, &mut scratch.dots, &mut scratch.candidates);
            reach = self.reach(tile.worst_upper());
            lane_reach = self.lane_reach(tile);
        }
        out.work += (scanned_rows * n_q) as f64;

        // Candidates come in ball order, not index order: ties are broken
        // explicitly.
        let mut best = [(f64::INFINITY, u32::MAX); LANES];
        for &(l, x) in &scratch.candidates {
            let f = squared_distance(
                self.rows_1.row(x as usize),
                self.rows_2.row(queries_ids[l as usize] as usize),
            );
            let b = &mut best[l as usize];
            if f < b.0 || (f == b.0 && x < b.1) {
                *b = (f, x);
            }
        }
        out.answers
            .extend(queries_ids.iter().zip(&best).map(|(&j, &(f, x))| (j, x, f)));
    }

    /// [`scan_ball`] on data ball `p`; returns its (padded) row count.
    #[inline(always)]
    fn scan_data_ball<const FUSED: bool>(
        &self,
        p: usize,
        tile: &mut QueryTile<T>,
        dots: &mut Vec<T>,
        candidates: &mut Vec<(u32, u32)>,
    ) -> usize {
        let index = self.index;
        let d = index.d;
        let range = index.starts[p]..index.starts[p + 1];
        scan_ball::<T, FUSED>(
            &index.data[range.start * d..range.end * d],
            &index.shift_lo[range.clone()],
            &index.shift_hi[range.clone()],
            &index.ids[range.clone()],
            d,
            tile,
            &self.scan,
            dots,
            candidates,
        );
        range.len()
    }

    /// [`Context::reach`] of each query of the tile.
    #[inline(always)]
    fn lane_reach(&self, tile: &QueryTile<T>) -> [f64; LANES] {
        std::array::from_fn(|l| self.reach(tile.best_upper[l]))
    }

    /// A distance beyond which rows are neither the answer nor a tie for
    /// any query of a ball whose upper bounds are at most `worst_upper`: a
    /// row at real distance `r > reach` from query j has
    /// `F >= r^2 (1 - gamma) > U_j`.
    fn reach(&self, worst_upper: f64) -> f64 {
        if worst_upper.is_finite() {
            worst_upper.sqrt() * (1.0 + self.rel) + ABSOLUTE_MARGIN
        } else {
            f64::INFINITY
        }
    }
}

multiversion! {
    /// `out[p]` for every data ball p: at most the real distance between
    /// any point of the query ball (center norm `norm_q`, radius `radius_q`)
    /// and any point of data ball p whenever it is positive. `dots[p]` is
    /// the f64 GEMM dot product of the two centers; `model` bounds the
    /// error of `norm_p + norm_q - 2 dot` against the defining sum, and
    /// `rel` the gap between that sum and the real squared distance, the
    /// square root and the roundings of the final subtractions when the
    /// result is positive (see [`cluster::relative_margin`]).
    #[allow(clippy::too_many_arguments)]
    fn lower_bounds(
        dots: &[f64],
        center_norms: &[f64],
        radii: &[f64],
        norm_q: f64,
        radius_q: f64,
        model: ErrorModel,
        rel: f64,
        out: &mut [f64],
    ) {
        for (((o, &dot), &norm_p), &radius_p) in out.iter_mut().zip(dots).zip(center_norms).zip(radii) {
            let norms = norm_p + norm_q;
            let approx = norms - 2.0 * dot;
            let lower = model.lower(approx, norms).max(0.0);
            *o = lower.sqrt() * (1.0 - rel) - ABSOLUTE_MARGIN - radius_q - radius_p;
        }
    }
}
