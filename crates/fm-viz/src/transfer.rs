//! Moving per-vertex fields from the source S1 to the target S2 along a
//! pointwise map.
//!
//! With the target-to-source map `p2p_21` (n2 entries) the transfer is the
//! exact pull-back `f_2 = Pi_21 f_1`: target vertex j takes the value of
//! source vertex `p2p_21[j]` ([`transfer_field`], [`transfer_labels`]).
//!
//! With only the source-to-target map `p2p_12` (n1 entries, the CLI's
//! `src_to_tgt.txt`) values are pushed forward ([`push_field`],
//! [`push_labels`]): target vertex j gathers the source vertices `i` with
//! `p2p_12[i] = j` and takes their mean (continuous fields) or their most
//! frequent label (ties to the smallest id). Target vertices that no
//! source vertex hits get, by [`Unhit`], either the value of the nearest hit
//! vertex along the target's edges (shortest path over edge lengths, so
//! parts that touch in space but not on the surface do not mix) or "missing"
//! (NaN, `None`).

use crate::{check_len, check_map, VizError};
use fm_mesh::topology::vertex_adjacency;
use fm_mesh::TriMesh;
use ndarray::{Array2, ArrayView2};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// What a target vertex that no source vertex maps to gets when a field is
/// pushed along `p2p_12`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Unhit {
    /// The value of the nearest hit target vertex along the mesh edges
    /// ([`nearest_hit`]); missing only when no vertex of its connected
    /// component is hit.
    #[default]
    NearestHit,
    /// NaN for continuous fields, `None` for labels.
    Missing,
}

/// Pull a field back along `p2p_21`: row j of the result is row
/// `p2p_21[j]` of `field_src` (`f_2 = Pi_21 f_1`). `field_src`: n1 x d;
/// `p2p_21`: n2 entries, each `< n1`. Returns n2 x d.
pub fn transfer_field(
    field_src: ArrayView2<'_, f64>,
    p2p_21: &[usize],
) -> Result<Array2<f64>, VizError> {
    check_map(
        p2p_21,
        field_src.nrows(),
        "transfer_field: p2p_21",
        "source",
    )?;
    let mut out = Array2::<f64>::zeros((p2p_21.len(), field_src.ncols()));
    for (mut row, &i) in out.rows_mut().into_iter().zip(p2p_21) {
        row.assign(&field_src.row(i));
    }
    Ok(out)
}

/// [`transfer_field`] for a partial map: `p2p_21` has n2 entries, `None`
/// where a target vertex has no match; those rows are NaN. Returns n2 x d.
pub fn transfer_field_masked(
    field_src: ArrayView2<'_, f64>,
    p2p_21: &[Option<usize>],
) -> Result<Array2<f64>, VizError> {
    let n1 = field_src.nrows();
    let mut out = Array2::<f64>::from_elem((p2p_21.len(), field_src.ncols()), f64::NAN);
    for (entry, (mut row, &i)) in out.rows_mut().into_iter().zip(p2p_21).enumerate() {
        if let Some(i) = i {
            if i >= n1 {
                return Err(VizError::IndexOutOfRange {
                    what: "transfer_field_masked: p2p_21".into(),
                    entry,
                    index: i,
                    role: "source",
                    n_vertices: n1,
                });
            }
            row.assign(&field_src.row(i));
        }
    }
    Ok(out)
}

/// Pull labels back along `p2p_21`: `labels_src[p2p_21[j]]` for each target
/// vertex j. `labels_src`: n1 entries; `p2p_21`: n2 entries `< n1`.
pub fn transfer_labels(labels_src: &[i64], p2p_21: &[usize]) -> Result<Vec<i64>, VizError> {
    check_map(
        p2p_21,
        labels_src.len(),
        "transfer_labels: p2p_21",
        "source",
    )?;
    Ok(p2p_21.iter().map(|&i| labels_src[i]).collect())
}

/// `n_tgt` flags: whether some source vertex maps to each target vertex
/// under `p2p_12` (n1 entries `< n_tgt`).
pub fn hit_mask(p2p_12: &[usize], n_tgt: usize) -> Result<Vec<bool>, VizError> {
    check_map(p2p_12, n_tgt, "hit_mask: p2p_12", "target")?;
    let mut hit = vec![false; n_tgt];
    for &j in p2p_12 {
        hit[j] = true;
    }
    Ok(hit)
}

/// For each vertex of `mesh` (#V), the nearest vertex with `hit` set,
/// measured by shortest paths along the edges (Euclidean edge lengths):
/// itself when hit, `None` when no vertex of its connected component is
/// (unreferenced vertices included). `hit`: #V flags. Ties go to the
/// smaller vertex id. A multi-source Dijkstra, `O(E log V)`.
pub fn nearest_hit(mesh: &TriMesh, hit: &[bool]) -> Result<Vec<Option<usize>>, VizError> {
    let n = mesh.n_vertices();
    check_len(hit.len(), n, "nearest_hit: hit", "one flag per vertex")?;
    let adjacency = vertex_adjacency(mesh);
    let points = mesh.vertices();
    let mut distance = vec![f64::INFINITY; n];
    let mut nearest: Vec<Option<usize>> = vec![None; n];
    let mut heap = BinaryHeap::new();
    for v in (0..n).filter(|&v| hit[v]) {
        distance[v] = 0.0;
        nearest[v] = Some(v);
        heap.push(Frontier {
            distance: 0.0,
            source: v,
            vertex: v,
        });
    }
    while let Some(Frontier {
        distance: d,
        source,
        vertex,
    }) = heap.pop()
    {
        if d > distance[vertex] || nearest[vertex] != Some(source) {
            continue;
        }
        for &w in &adjacency[vertex] {
            let step = edge_length(points[vertex], points[w]);
            let candidate = d + step;
            let better = candidate < distance[w]
                || (candidate == distance[w] && nearest[w].is_some_and(|s| source < s));
            if better {
                distance[w] = candidate;
                nearest[w] = Some(source);
                heap.push(Frontier {
                    distance: candidate,
                    source,
                    vertex: w,
                });
            }
        }
    }
    Ok(nearest)
}

/// Push a continuous field forward along `p2p_12`: target vertex j gets the
/// mean of the rows `i` of `field_src` with `p2p_12[i] = j` (a NaN among them
/// gives NaN); a vertex no source vertex hits gets what `unhit` says.
/// `field_src`: n1 x d; `p2p_12`: n1 entries `< n2`; `tgt`: the target mesh
/// (n2 vertices, its edges give "nearest"). Returns n2 x d.
pub fn push_field(
    field_src: ArrayView2<'_, f64>,
    p2p_12: &[usize],
    tgt: &TriMesh,
    unhit: Unhit,
) -> Result<Array2<f64>, VizError> {
    let n2 = tgt.n_vertices();
    check_len(
        p2p_12.len(),
        field_src.nrows(),
        "push_field: p2p_12",
        "one entry per source vertex (row of the field)",
    )?;
    check_map(p2p_12, n2, "push_field: p2p_12", "target")?;
    let mut out = Array2::<f64>::zeros((n2, field_src.ncols()));
    let mut counts = vec![0usize; n2];
    for (row, &j) in field_src.rows().into_iter().zip(p2p_12) {
        let mut target = out.row_mut(j);
        target += &row;
        counts[j] += 1;
    }
    for (mut row, &count) in out.rows_mut().into_iter().zip(&counts) {
        if count > 0 {
            row /= count as f64;
        }
    }
    let hit: Vec<bool> = counts.iter().map(|&c| c > 0).collect();
    let fill = fill_sources(tgt, &hit, unhit)?;
    for (j, source) in fill.iter().enumerate() {
        if hit[j] {
            continue;
        }
        match source {
            Some(s) => {
                let value = out.row(*s).to_owned();
                out.row_mut(j).assign(&value);
            }
            None => out.row_mut(j).fill(f64::NAN),
        }
    }
    Ok(out)
}

/// Push labels forward along `p2p_12`: target vertex j gets the most
/// frequent label among the source vertices `i` with `p2p_12[i] = j` (ties
/// to the smallest label); a vertex no source vertex hits gets what `unhit`
/// says (`None` when missing). `labels_src`: n1 entries; `p2p_12`: n1
/// entries `< n2`; `tgt`: the target mesh. Returns n2 entries.
pub fn push_labels(
    labels_src: &[i64],
    p2p_12: &[usize],
    tgt: &TriMesh,
    unhit: Unhit,
) -> Result<Vec<Option<i64>>, VizError> {
    let n2 = tgt.n_vertices();
    check_len(
        p2p_12.len(),
        labels_src.len(),
        "push_labels: p2p_12",
        "one entry per source vertex (label)",
    )?;
    check_map(p2p_12, n2, "push_labels: p2p_12", "target")?;
    let mut votes: Vec<(usize, i64)> = p2p_12
        .iter()
        .copied()
        .zip(labels_src.iter().copied())
        .collect();
    votes.sort_unstable();
    let mut out: Vec<Option<i64>> = vec![None; n2];
    let mut start = 0;
    while start < votes.len() {
        let j = votes[start].0;
        let mut end = start;
        let mut best: Option<(usize, i64)> = None;
        while end < votes.len() && votes[end].0 == j {
            let label = votes[end].1;
            let run_start = end;
            while end < votes.len() && votes[end] == (j, label) {
                end += 1;
            }
            let count = end - run_start;
            // Labels come ascending: only a strictly larger count wins, so
            // ties keep the smaller label.
            if best.is_none_or(|(c, _)| count > c) {
                best = Some((count, label));
            }
        }
        out[j] = best.map(|(_, label)| label);
        start = end;
    }
    let hit: Vec<bool> = out.iter().map(Option::is_some).collect();
    let fill = fill_sources(tgt, &hit, unhit)?;
    Ok((0..n2)
        .map(|j| {
            if hit[j] {
                out[j]
            } else {
                fill[j].and_then(|s| out[s])
            }
        })
        .collect())
}

/// Where each unhit target vertex takes its value from (`None`: missing).
fn fill_sources(tgt: &TriMesh, hit: &[bool], unhit: Unhit) -> Result<Vec<Option<usize>>, VizError> {
    match unhit {
        Unhit::NearestHit => nearest_hit(tgt, hit),
        Unhit::Missing => Ok(vec![None; hit.len()]),
    }
}

fn edge_length(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// A heap entry of [`nearest_hit`], popped smallest distance first (then
/// smallest source, then vertex, for a deterministic result).
#[derive(Debug, Clone, Copy)]
struct Frontier {
    distance: f64,
    source: usize,
    vertex: usize,
}

impl Ord for Frontier {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .distance
            .total_cmp(&self.distance)
            .then_with(|| other.source.cmp(&self.source))
            .then_with(|| other.vertex.cmp(&self.vertex))
    }
}

impl PartialOrd for Frontier {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl PartialEq for Frontier {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Frontier {}
