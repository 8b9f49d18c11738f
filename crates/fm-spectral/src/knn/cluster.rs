//! Small balls covering a point set, for the cluster-pruned search.
//!
//! A balanced binary partition: each node is split at the median of its
//! points' projections on an approximate principal axis (the direction
//! between two far-apart points of a sample of the node, refined by a
//! power-iteration step), whole leaves to the left, until every leaf has
//! `leaf_rows` points (the last one fewer). On samples of a surface
//! (intrinsic dimension 2, whatever the ambient dimension) the leaves are
//! compact patches, so their bounding balls are small. Each leaf keeps its
//! mean as center and a rigorous upper bound of the real Euclidean distance
//! from the center to any of its points.
//!
//! Only the bounds are rigorous; the tree itself (f32 coordinates, means,
//! axes, medians) may use any rounding: a worse split only weakens pruning,
//! never exactness.

use super::simd::multiversion;
use super::RowMatrix;

/// Power-iteration steps refining each split axis.
const POWER_STEPS: usize = 1;

/// Rows of a node that estimate its split axis.
const AXIS_SAMPLE: usize = 32;

/// Nodes larger than this split their two halves in parallel.
const PARALLEL_ROWS: usize = 4096;

/// Bound of the relative error of a distance computed in f64 by any
/// summation order, in `d` dimensions, with a wide margin (`gamma_{d+2}` of
/// the sum and the subtractions, the square root and the final
/// multiplications are below `16 (d + 4) u`; `1e-9` dominates in practice
/// and costs nothing in pruning).
pub(super) fn relative_margin(d: usize) -> f64 {
    1e-9 + 16.0 * (d as f64 + 4.0) * f64::EPSILON
}

/// Absolute margin of a distance: gradual underflow loses at most
/// `2^-1075` per operation on the squared distance, far below `1e-150^2`
/// for any realistic dimension.
pub(super) const ABSOLUTE_MARGIN: f64 = 1e-150;

/// The leaves of the partition of one point set (n rows, d columns).
pub(super) struct Clusters {
    /// Every row of the point set, cluster after cluster.
    order: Vec<u32>,
    /// Cluster c holds `order[starts[c]..starts[c + 1]]`.
    starts: Vec<usize>,
    /// Centers, one row of d per cluster.
    centers: Vec<f64>,
    /// `radii[c]` >= the real distance from center c to any of its points.
    radii: Vec<f64>,
    d: usize,
}

impl Clusters {
    /// Partition the rows of `rows` (at least one) into clusters of
    /// exactly `leaf_rows` rows, except the last one (fewer).
    pub(super) fn build(rows: &RowMatrix, leaf_rows: usize) -> Self {
        let leaf_rows = leaf_rows.max(1);
        let mut order: Vec<u32> = (0..rows.nrows as u32).collect();
        let sizes = split(&Guide::new(rows), &mut order, leaf_rows);
        let mut starts = Vec::with_capacity(sizes.len() + 1);
        starts.push(0);
        for s in &sizes {
            starts.push(starts.last().copied().unwrap_or(0) + s);
        }
        Self::from_partition(rows, order, starts)
    }

    /// [`Clusters::build`], or the partition remembered in `memory` when it
    /// covers the same rows with the same leaf size and its balls are still
    /// nearly as tight (relative to the spread of the rows) as when it was
    /// built: the point sets of consecutive solver iterations move little,
    /// and centers and radii cost one pass over the rows where the
    /// partition costs several. Only the pruning depends on the partition,
    /// never the answers. A new partition replaces the remembered one.
    pub(super) fn build_reusing(
        rows: &RowMatrix,
        leaf_rows: usize,
        memory: &mut Option<Partition>,
    ) -> Self {
        let leaf_rows = leaf_rows.max(1);
        if let Some(m) = memory.as_mut() {
            if m.nrows == rows.nrows && m.leaf_rows == leaf_rows {
                let clusters = Self::from_partition(rows, m.order.clone(), m.starts.clone());
                let tightness = clusters.tightness(rows);
                // With other columns (the next spectral size) the tightness
                // itself shifts, so only a partition that is no looser than
                // its reference is kept, and becomes the reference of the
                // new width (never a looser one: no drift).
                let same_width = m.ncols == rows.ncols;
                let slack = if same_width { REUSE_SLACK } else { 1.0 };
                if tightness <= slack * m.tightness {
                    if !same_width {
                        m.ncols = rows.ncols;
                        m.tightness = tightness;
                    }
                    return clusters;
                }
            }
        }
        let clusters = Self::build(rows, leaf_rows);
        *memory = Some(Partition {
            order: clusters.order.clone(),
            starts: clusters.starts.clone(),
            nrows: rows.nrows,
            ncols: rows.ncols,
            leaf_rows,
            tightness: clusters.tightness(rows),
        });
        clusters
    }

    /// Mean ball radius over the root-mean-square distance of the rows to
    /// their mean (0 when all rows are equal): how well the partition fits.
    fn tightness(&self, rows: &RowMatrix) -> f64 {
        let spread = root_mean_square_spread(rows);
        let mean_radius = self.radii.iter().sum::<f64>() / self.radii.len().max(1) as f64;
        if spread > 0.0 {
            mean_radius / spread
        } else {
            0.0
        }
    }

    /// The clusters `order[starts[c]..starts[c + 1]]` with their centers
    /// and radii computed from `rows`.
    fn from_partition(rows: &RowMatrix, order: Vec<u32>, starts: Vec<usize>) -> Self {
        let d = rows.ncols;
        let sizes: Vec<usize> = starts.windows(2).map(|w| w[1] - w[0]).collect();
        let rel = relative_margin(d);
        let mut centers = vec![0.0; sizes.len() * d];
        let mut radii = vec![0.0; sizes.len()];
        for (c, (center, radius)) in centers.chunks_mut(d).zip(radii.iter_mut()).enumerate() {
            let members = &order[starts[c]..starts[c + 1]];
            mean_into(rows, members, center);
            let max_sq = max_dist2(rows, members, center);
            *radius = max_sq.sqrt() * (1.0 + rel) + ABSOLUTE_MARGIN;
        }
        Clusters {
            order,
            starts,
            centers,
            radii,
            d,
        }
    }

    /// Number of clusters.
    pub(super) fn len(&self) -> usize {
        self.radii.len()
    }

    /// The rows of cluster `c`.
    pub(super) fn members(&self, c: usize) -> &[u32] {
        &self.order[self.starts[c]..self.starts[c + 1]]
    }

    /// The center of cluster `c` (d values).
    pub(super) fn center(&self, c: usize) -> &[f64] {
        &self.centers[c * self.d..(c + 1) * self.d]
    }

    /// An upper bound of the real distance from the center of `c` to any
    /// of its rows.
    pub(super) fn radius(&self, c: usize) -> f64 {
        self.radii[c]
    }

    /// All centers, one row of d per cluster.
    pub(super) fn centers(&self) -> &[f64] {
        &self.centers
    }

    /// All radii (see [`Clusters::radius`]).
    pub(super) fn radii(&self) -> &[f64] {
        &self.radii
    }
}

/// A reused partition may have balls up to this factor looser (relative
/// to the spread) than when it was built before it is rebuilt.
const REUSE_SLACK: f64 = 1.25;

/// A partition of the rows of a point set, remembered by a
/// [`super::SearchMemory`] for the next search.
#[derive(Debug, Clone)]
pub(super) struct Partition {
    order: Vec<u32>,
    starts: Vec<usize>,
    nrows: usize,
    ncols: usize,
    leaf_rows: usize,
    /// [`Clusters::tightness`] when it was built.
    tightness: f64,
}

/// Rows of the sample that estimates the spread of a point set.
const SPREAD_SAMPLE: usize = 512;

multiversion! {
    /// `sqrt(mean_i |x_i - mean|^2)` over an evenly spread sample of at
    /// most about [`SPREAD_SAMPLE`] rows (a normalizer of the radii only).
    fn root_mean_square_spread(rows: &RowMatrix) -> f64 {
        let d = rows.ncols.max(1);
        let stride = rows.nrows.div_ceil(SPREAD_SAMPLE).max(1);
        let sample = || rows.data.chunks_exact(d).step_by(stride);
        let n = sample().count().max(1) as f64;
        let mut mean = vec![0.0; rows.ncols];
        for row in sample() {
            for (m, x) in mean.iter_mut().zip(row) {
                *m += x;
            }
        }
        mean.iter_mut().for_each(|m| *m /= n);
        let total: f64 = sample().map(|row| dist2(row, &mean)).sum();
        (total / n).sqrt()
    }
}

/// The coordinates the partition is computed from: the rows in f32 (the
/// partition needs no precision, and the passes over the rows of every
/// level of the tree, which dominate its cost, read half the bytes at twice
/// the vector width).
struct Guide {
    data: Vec<f32>,
    ncols: usize,
}

impl Guide {
    /// `rows / max |rows|` in f32 (the scaling keeps any finite values
    /// clear of f32 overflow and underflow), each row zero-padded to a
    /// multiple of [`LANES_32`] (the zeros change no dot product and spare
    /// the vector loops a scalar remainder).
    fn new(rows: &RowMatrix) -> Self {
        let d = rows.ncols;
        let largest = rows.max_abs();
        let scale = if largest > 0.0 { 1.0 / largest } else { 1.0 };
        let ncols = d.next_multiple_of(LANES_32);
        let mut data = vec![0.0f32; rows.nrows * ncols];
        for (out, row) in data.chunks_exact_mut(ncols).zip(rows.data.chunks_exact(d)) {
            for (o, &v) in out.iter_mut().zip(row) {
                *o = (v * scale) as f32;
            }
        }
        Guide { data, ncols }
    }

    #[inline(always)]
    fn row(&self, i: usize) -> &[f32] {
        &self.data[i * self.ncols..(i + 1) * self.ncols]
    }
}

/// Sizes of the leaves of `idx` (which gets reordered leaf after leaf):
/// `leaf_rows` each, except the last one.
fn split(guide: &Guide, idx: &mut [u32], leaf_rows: usize) -> Vec<usize> {
    let m = idx.len();
    if m <= leaf_rows {
        return vec![m];
    }
    // Whole leaves on the left, so that only the last leaf is partial.
    let mid = leaf_rows * m.div_ceil(leaf_rows).div_ceil(2);
    if let Some(axis) = split_axis(guide, idx) {
        let mut keyed: Vec<u64> = Vec::with_capacity(m);
        project(guide, idx, &axis, &mut keyed);
        // Deterministic: the selection is a pure function of its input.
        keyed.select_nth_unstable(mid);
        for (slot, &key) in idx.iter_mut().zip(&keyed) {
            *slot = key as u32;
        }
    }
    // (Without an axis all rows are equal: any split gives balls of radius 0.)
    let (left, right) = idx.split_at_mut(mid);
    let (mut a, b) = if m > PARALLEL_ROWS {
        rayon::join(
            || split(guide, left, leaf_rows),
            || split(guide, right, leaf_rows),
        )
    } else {
        (
            split(guide, left, leaf_rows),
            split(guide, right, leaf_rows),
        )
    };
    a.extend(b);
    a
}

/// An approximate principal axis of the rows `idx`, `None` when they are
/// all equal. Estimated on an evenly spread subset of at most
/// [`AXIS_SAMPLE`] rows: the projection of every row on it is the only
/// full pass over the node.
fn split_axis(guide: &Guide, idx: &[u32]) -> Option<Vec<f32>> {
    let d = guide.ncols;
    let sample: Vec<u32> = if idx.len() <= AXIS_SAMPLE {
        idx.to_vec()
    } else {
        (0..AXIS_SAMPLE)
            .map(|k| idx[k * idx.len() / AXIS_SAMPLE])
            .collect()
    };
    let mut mean = vec![0.0; d];
    guide_mean(guide, &sample, &mut mean);
    let (a, _) = farthest(guide, &sample, &mean);
    let (b, spread) = farthest(guide, &sample, guide.row(a));
    let mut axis: Vec<f32> = if spread > 0.0 {
        guide
            .row(b)
            .iter()
            .zip(guide.row(a))
            .map(|(y, x)| y - x)
            .collect()
    } else {
        // The sample has only equal rows: any other row gives a direction.
        let first = guide.row(idx[0] as usize);
        let other = idx.iter().find(|&&i| guide.row(i as usize) != first)?;
        guide
            .row(*other as usize)
            .iter()
            .zip(first)
            .map(|(y, x)| y - x)
            .collect()
    };
    for _ in 0..POWER_STEPS {
        let mut next = vec![0.0; d];
        power_step(guide, &sample, &mean, &axis, &mut next);
        let norm = dot32(&next, &next).sqrt();
        if !(norm > 0.0 && norm.is_finite()) {
            break;
        }
        axis = next.iter().map(|v| v / norm).collect();
    }
    Some(axis)
}

multiversion! {
    /// The row of `idx` farthest from `p` (the first on ties) and its
    /// squared distance.
    fn farthest(guide: &Guide, idx: &[u32], p: &[f32]) -> (usize, f32) {
        let mut best = (idx[0] as usize, -1.0);
        for &i in idx {
            let dist = dist2_32(guide.row(i as usize), p);
            if dist > best.1 {
                best = (i as usize, dist);
            }
        }
        best
    }
}

multiversion! {
    /// For every row i of `idx`, `x . axis` as an order-preserving u32 in
    /// the high half of a u64 and i in the low half (integer keys select
    /// much faster than float comparisons), into `out`.
    fn project(guide: &Guide, idx: &[u32], axis: &[f32], out: &mut Vec<u64>) {
        out.reserve(idx.len());
        for &i in idx {
            let bits = dot32(guide.row(i as usize), axis).to_bits();
            // Flip all bits of negatives and the sign bit of positives: the
            // unsigned order is then the numeric order (NaN cannot occur).
            let ordered = if bits >> 31 == 1 { !bits } else { bits | 0x8000_0000 };
            out.push(((ordered as u64) << 32) | i as u64);
        }
    }
}

multiversion! {
    /// `next += ((x - mean) . axis) (x - mean)` over the rows of `idx`.
    fn power_step(guide: &Guide, idx: &[u32], mean: &[f32], axis: &[f32], next: &mut [f32]) {
        let shift = dot32(mean, axis);
        for &i in idx {
            let x = guide.row(i as usize);
            let p = dot32(x, axis) - shift;
            for ((n, v), m) in next.iter_mut().zip(x).zip(mean) {
                *n += p * (v - m);
            }
        }
    }
}

multiversion! {
    /// `out` = the mean of the guide rows `idx` (not empty).
    fn guide_mean(guide: &Guide, idx: &[u32], out: &mut [f32]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        for &i in idx {
            for (o, x) in out.iter_mut().zip(guide.row(i as usize)) {
                *o += x;
            }
        }
        let inv = 1.0 / idx.len() as f32;
        out.iter_mut().for_each(|v| *v *= inv);
    }
}

/// Lanes of the f32 reassociated sums.
const LANES_32: usize = 16;

/// f32 dot product of guide rows (lengths multiples of [`LANES_32`]) in
/// [`LANES_32`] partial sums. (The serial final sum is deliberate: a
/// pairwise one makes LLVM vectorize the loop at a quarter of the width.)
#[inline(always)]
fn dot32(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; LANES_32];
    for (x, y) in a.chunks_exact(LANES_32).zip(b.chunks_exact(LANES_32)) {
        for k in 0..LANES_32 {
            acc[k] += x[k] * y[k];
        }
    }
    acc.iter().sum()
}

/// f32 squared distance of guide rows (see [`dot32`]).
#[inline(always)]
fn dist2_32(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; LANES_32];
    for (x, y) in a.chunks_exact(LANES_32).zip(b.chunks_exact(LANES_32)) {
        for k in 0..LANES_32 {
            let diff = x[k] - y[k];
            acc[k] += diff * diff;
        }
    }
    acc.iter().sum()
}

multiversion! {
    /// `out` = the mean of the rows `idx` (not empty).
    fn mean_into(rows: &RowMatrix, idx: &[u32], out: &mut [f64]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        for &i in idx {
            for (o, x) in out.iter_mut().zip(rows.row(i as usize)) {
                *o += x;
            }
        }
        let inv = 1.0 / idx.len() as f64;
        out.iter_mut().for_each(|v| *v *= inv);
    }
}

multiversion! {
    /// `dot(row, row)` for every row of `rows`.
    pub(super) fn squared_norms(rows: &RowMatrix) -> Vec<f64> {
        let mut out = Vec::with_capacity(rows.nrows);
        for i in 0..rows.nrows {
            let row = rows.row(i);
            out.push(dot(row, row));
        }
        out
    }
}

multiversion! {
    /// The largest squared distance from `center` to a row of `idx`.
    fn max_dist2(rows: &RowMatrix, idx: &[u32], center: &[f64]) -> f64 {
        let mut largest = 0.0f64;
        for &i in idx {
            largest = largest.max(dist2(rows.row(i as usize), center));
        }
        largest
    }
}

/// Lanes of the reassociated sums below (lets LLVM vectorize them).
const LANES: usize = 8;

/// Dot product, summed in [`LANES`] interleaved partial sums.
#[inline(always)]
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; LANES];
    let mut a_chunks = a.chunks_exact(LANES);
    let mut b_chunks = b.chunks_exact(LANES);
    for (x, y) in (&mut a_chunks).zip(&mut b_chunks) {
        for k in 0..LANES {
            acc[k] += x[k] * y[k];
        }
    }
    let mut sum = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
    for (x, y) in a_chunks.remainder().iter().zip(b_chunks.remainder()) {
        sum += x * y;
    }
    sum
}

/// Squared distance summed in [`LANES`] partial sums: within
/// [`relative_margin`] of the real value (all terms are nonnegative), but
/// not the defining [`super::squared_distance`].
#[inline(always)]
pub(super) fn dist2(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; LANES];
    let mut a_chunks = a.chunks_exact(LANES);
    let mut b_chunks = b.chunks_exact(LANES);
    for (x, y) in (&mut a_chunks).zip(&mut b_chunks) {
        for k in 0..LANES {
            let diff = x[k] - y[k];
            acc[k] += diff * diff;
        }
    }
    let mut sum = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
    for (x, y) in a_chunks.remainder().iter().zip(b_chunks.remainder()) {
        let diff = x - y;
        sum += diff * diff;
    }
    sum
}
