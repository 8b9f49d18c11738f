//! A dense pointwise map from a reduced one: for each vertex of the query
//! shape, the nearest vertex of the other shape in the lifted embedding,
//! searched only where the reduced map says the answer is.

use super::ReducedSpace;
use crate::knn::{nearest_neighbors_with, KnnOptions};
use crate::SpectralError;
use ndarray::{Array2, ArrayView2};
use rayon::prelude::*;

/// Tuning of [`lift_map`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiftOptions {
    /// Rings of neighbouring cells added around the image cells (0: the
    /// image cells alone). Default 1.
    pub neighbor_rings: usize,
    /// The exact nearest-neighbour search inside each candidate set.
    pub knn: KnnOptions,
}

impl Default for LiftOptions {
    fn default() -> Self {
        LiftOptions {
            neighbor_rings: 1,
            knn: KnnOptions::default(),
        }
    }
}

/// `p2p_ab` for every vertex of shape a (n_a entries, each a vertex of b)
/// from the reduced map `p2p_ab_samples` (m_a entries: for each sample of
/// `space_a`, a sample index of `space_b`) and the dense embeddings `emb_a`
/// (n_a x d, the queries) and `emb_b` (n_b x d, the searched rows).
///
/// Vertex x of a, in the cell of sample j, gets the row of `emb_b` nearest
/// to `emb_a[x]` (exact, ties to the smallest id) among the candidates of
/// its cell: the vertices of b in the cells of the images of every sample
/// whose local function covers a vertex of cell j, and in
/// `opts.neighbor_rings` rings of cells around them. Memory is that of the
/// embeddings plus one candidate set per thread, never n_a x n_b.
///
/// Errors: sizes that do not fit the two reduced spaces, a sample index
/// out of range, non-finite embeddings.
pub fn lift_map(
    space_a: &ReducedSpace,
    space_b: &ReducedSpace,
    p2p_ab_samples: &[usize],
    emb_a: ArrayView2<'_, f64>,
    emb_b: ArrayView2<'_, f64>,
    opts: &LiftOptions,
) -> Result<Vec<usize>, SpectralError> {
    let (n_a, n_b) = (space_a.n_vertices(), space_b.n_vertices());
    let (m_a, m_b) = (space_a.n_samples(), space_b.n_samples());
    if p2p_ab_samples.len() != m_a {
        return Err(SpectralError::ShapeMismatch(format!(
            "lift_map: the reduced map has {} entries but the query shape has {m_a} samples",
            p2p_ab_samples.len()
        )));
    }
    if let Some((position, &index)) = p2p_ab_samples.iter().enumerate().find(|(_, &s)| s >= m_b) {
        return Err(SpectralError::IndexOutOfRange {
            what: format!("lift_map: reduced map entry {position}"),
            index,
            n_vertices: m_b,
        });
    }
    if emb_a.nrows() != n_a || emb_b.nrows() != n_b || emb_a.ncols() != emb_b.ncols() {
        return Err(SpectralError::ShapeMismatch(format!(
            "lift_map: embeddings of {} x {} (queries) and {} x {} (searched) for shapes of \
             {n_a} and {n_b} vertices; they must be n_a x d and n_b x d",
            emb_a.nrows(),
            emb_a.ncols(),
            emb_b.nrows(),
            emb_b.ncols()
        )));
    }
    let members_a = cell_members(&space_a.cells, m_a);
    let members_b = cell_members(&space_b.cells, m_b);
    let per_cell: Vec<Result<Vec<(usize, usize)>, SpectralError>> = (0..m_a)
        .into_par_iter()
        .map(|j| {
            let queries = &members_a[j];
            let candidates =
                candidates_of_cell(space_a, space_b, p2p_ab_samples, queries, &members_b, opts);
            let data = gather(emb_b, &candidates);
            let query_rows = gather(emb_a, queries);
            let local = nearest_neighbors_with(data.view(), query_rows.view(), &opts.knn)?;
            Ok(queries
                .iter()
                .zip(local)
                .map(|(&x, c)| (x, candidates[c]))
                .collect())
        })
        .collect();
    let mut p2p = vec![0usize; n_a];
    for cell in per_cell {
        for (x, y) in cell? {
            p2p[x] = y;
        }
    }
    Ok(p2p)
}

/// The vertices of each cell, ascending.
fn cell_members(cells: &[usize], m: usize) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new(); m];
    for (v, &c) in cells.iter().enumerate() {
        out[c].push(v);
    }
    out
}

/// The candidate vertices of b (ascending) for the queries of one cell of a.
fn candidates_of_cell(
    space_a: &ReducedSpace,
    space_b: &ReducedSpace,
    p2p_ab_samples: &[usize],
    queries: &[usize],
    members_b: &[Vec<usize>],
    opts: &LiftOptions,
) -> Vec<usize> {
    let mut cells: Vec<usize> = Vec::new();
    for &x in queries {
        if let Some(row) = space_a.interpolation.outer_view(x) {
            cells.extend(row.indices().iter().map(|&j| p2p_ab_samples[j]));
        }
    }
    cells.sort_unstable();
    cells.dedup();
    let mut frontier = cells.clone();
    for _ in 0..opts.neighbor_rings {
        let mut next: Vec<usize> = frontier
            .iter()
            .flat_map(|&c| space_b.cell_neighbors[c].iter().copied())
            .collect();
        next.sort_unstable();
        next.dedup();
        next.retain(|c| cells.binary_search(c).is_err());
        cells.extend_from_slice(&next);
        cells.sort_unstable();
        frontier = next;
    }
    let mut out: Vec<usize> = cells
        .iter()
        .flat_map(|&c| members_b[c].iter().copied())
        .collect();
    out.sort_unstable();
    out
}

fn gather(emb: ArrayView2<'_, f64>, rows: &[usize]) -> Array2<f64> {
    Array2::from_shape_fn((rows.len(), emb.ncols()), |(r, d)| emb[[rows[r], d]])
}
