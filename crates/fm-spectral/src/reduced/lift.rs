//! A dense pointwise map from a reduced one: for each vertex of the query
//! shape, the nearest vertex of the other shape in the lifted embedding,
//! searched only where the reduced map says the answer is.
//!
//! The queries of one cell (the vertices nearest to sample j) share their
//! candidates: the vertices of the other shape in the cells of the images,
//! under the reduced map, of sample j and of the samples of the cells
//! touching cell j, and in `rings` rings of cells around those images. A
//! smooth map sends a vertex of cell j between the images of the samples
//! around it, within a cell of them: the answer of the unrestricted search
//! lies there. The restriction is what makes the cost about `n_a c`
//! distance evaluations for `c` candidates (a few dozen cells) instead of
//! `n_a n_b`. Memory: the embeddings plus one candidate set per thread.

use super::ReducedSpace;
use crate::knn::{nearest_neighbors_with, KnnOptions};
use crate::SpectralError;
use ndarray::{Array2, ArrayView2};
use rayon::prelude::*;

/// Tuning of [`lift_map`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiftOptions {
    /// Rings of neighbouring cells added around the image cells. Default 1.
    pub rings: usize,
    /// The exact nearest-neighbour search inside each candidate set.
    pub knn: KnnOptions,
}

impl Default for LiftOptions {
    fn default() -> Self {
        LiftOptions {
            rings: 1,
            knn: KnnOptions::default(),
        }
    }
}

/// `p2p_ab` for every vertex of shape a (n_a entries, each a vertex of b)
/// from the reduced map `p2p_ab_samples` (m_a entries: for each sample of
/// `space_a`, a sample index of `space_b`) and the dense embeddings `emb_a`
/// (n_a x d, the queries) and `emb_b` (n_b x d, the searched rows): for
/// each query the nearest candidate (module documentation), exactly, ties
/// to the smallest id.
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
    check(space_a, space_b, p2p_ab_samples, emb_a, emb_b)?;
    let (m_a, m_b) = (space_a.n_samples(), space_b.n_samples());
    let members_a = cell_members(&space_a.cells, m_a);
    let members_b = cell_members(&space_b.cells, m_b);
    let per_cell: Vec<Result<Vec<(usize, usize)>, SpectralError>> = (0..m_a)
        .into_par_iter()
        .map(|j| {
            let queries = &members_a[j];
            let images: Vec<usize> = std::iter::once(j)
                .chain(space_a.cell_neighbors[j].iter().copied())
                .map(|s| p2p_ab_samples[s])
                .collect();
            let cells = with_rings(space_b, images, opts.rings);
            let mut rows: Vec<usize> = cells
                .iter()
                .flat_map(|&c| members_b[c].iter().copied())
                .collect();
            rows.sort_unstable();
            let best = nearest(emb_b, &rows, emb_a, queries, &opts.knn)?;
            Ok(queries
                .iter()
                .zip(best)
                .map(|(&x, c)| (x, rows[c]))
                .collect())
        })
        .collect();
    let mut p2p = vec![0usize; space_a.n_vertices()];
    for cell in per_cell {
        for (x, y) in cell? {
            p2p[x] = y;
        }
    }
    Ok(p2p)
}

fn check(
    space_a: &ReducedSpace,
    space_b: &ReducedSpace,
    p2p_ab_samples: &[usize],
    emb_a: ArrayView2<'_, f64>,
    emb_b: ArrayView2<'_, f64>,
) -> Result<(), SpectralError> {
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
    Ok(())
}

/// The vertices of each cell, ascending.
fn cell_members(cells: &[usize], m: usize) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new(); m];
    for (v, &c) in cells.iter().enumerate() {
        out[c].push(v);
    }
    out
}

/// `cells` (sample indices of `space`) and `rings` rings of neighbouring
/// cells around them, ascending, without repeats.
fn with_rings(space: &ReducedSpace, mut cells: Vec<usize>, rings: usize) -> Vec<usize> {
    cells.sort_unstable();
    cells.dedup();
    let mut frontier = cells.clone();
    for _ in 0..rings {
        let mut next: Vec<usize> = frontier
            .iter()
            .flat_map(|&c| space.cell_neighbors[c].iter().copied())
            .filter(|c| cells.binary_search(c).is_err())
            .collect();
        next.sort_unstable();
        next.dedup();
        cells.extend_from_slice(&next);
        cells.sort_unstable();
        frontier = next;
    }
    cells
}

/// For each of `queries` (rows of `emb_a`), the position in `rows` of its
/// nearest row of `emb_b`.
fn nearest(
    emb_b: ArrayView2<'_, f64>,
    rows: &[usize],
    emb_a: ArrayView2<'_, f64>,
    queries: &[usize],
    knn: &KnnOptions,
) -> Result<Vec<usize>, SpectralError> {
    let gather = |emb: ArrayView2<'_, f64>, rows: &[usize]| {
        Array2::from_shape_fn((rows.len(), emb.ncols()), |(r, d)| emb[[rows[r], d]])
    };
    let (data, query) = (gather(emb_b, rows), gather(emb_a, queries));
    nearest_neighbors_with(data.view(), query.view(), knn)
}
