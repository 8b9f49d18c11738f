//! Shortest paths along the edges of the mesh (Dijkstra, binary heap), with
//! Euclidean edge lengths.

use super::{check_pairs, check_vertices, PairsBySource};
use crate::vec3::distance;
use crate::{MeshError, TriMesh};
use rayon::prelude::*;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Edge-graph distance from every vertex to the nearest of `sources`, #V.
///
/// `sources`: vertex ids (any number, repeats allowed). Vertices that no
/// edge path joins to a source get `f64::INFINITY` (so all of them do when
/// `sources` is empty). An id `>= #V` is a [`MeshError::VertexOutOfRange`].
pub fn dijkstra(mesh: &TriMesh, sources: &[usize]) -> Result<Vec<f64>, MeshError> {
    check_vertices(sources.iter().copied(), mesh.n_vertices(), "source")?;
    let graph = EdgeGraph::new(mesh);
    let mut search = Search::new(graph.n_vertices());
    search.run(&graph, sources, None);
    Ok(search.dist)
}

/// Edge-graph distance for each `(source, target)` pair, one entry per pair
/// in the order given (`f64::INFINITY` when no edge path joins them).
///
/// Each distinct source is searched once, in parallel over sources, and each
/// search stops as soon as all of that source's targets are settled.
pub fn dijkstra_pairs(mesh: &TriMesh, pairs: &[(usize, usize)]) -> Result<Vec<f64>, MeshError> {
    check_pairs(pairs, mesh.n_vertices())?;
    let graph = EdgeGraph::new(mesh);
    let grouped = PairsBySource::new(pairs);
    let per_source: Vec<Vec<(usize, f64)>> = (0..grouped.sources.len())
        .into_par_iter()
        .map_init(
            || Search::new(graph.n_vertices()),
            |search, k| {
                let targets = grouped.targets_of(k);
                search.run(&graph, &[grouped.sources[k]], Some(targets));
                targets.iter().map(|&(i, t)| (i, search.dist[t])).collect()
            },
        )
        .collect();
    let mut out = vec![f64::INFINITY; pairs.len()];
    for (i, d) in per_source.into_iter().flatten() {
        out[i] = d;
    }
    Ok(out)
}

/// The undirected edge graph in compressed-row form: the neighbours of
/// vertex `v` are `neighbors[offsets[v]..offsets[v + 1]]`, with the lengths
/// of the edges to them alongside. Each edge shared by several faces appears
/// once per direction.
struct EdgeGraph {
    offsets: Vec<usize>,
    neighbors: Vec<usize>,
    lengths: Vec<f64>,
}

impl EdgeGraph {
    fn new(mesh: &TriMesh) -> Self {
        let n = mesh.n_vertices();
        let mut directed: Vec<(usize, usize)> = Vec::with_capacity(6 * mesh.n_faces());
        for f in mesh.faces() {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                directed.push((a, b));
                directed.push((b, a));
            }
        }
        directed.sort_unstable();
        directed.dedup();
        let mut offsets = vec![0usize; n + 1];
        for &(a, _) in &directed {
            offsets[a + 1] += 1;
        }
        for v in 0..n {
            offsets[v + 1] += offsets[v];
        }
        let v = mesh.vertices();
        let neighbors: Vec<usize> = directed.iter().map(|&(_, b)| b).collect();
        let lengths = directed
            .iter()
            .map(|&(a, b)| distance(v[a], v[b]))
            .collect();
        EdgeGraph {
            offsets,
            neighbors,
            lengths,
        }
    }

    fn n_vertices(&self) -> usize {
        self.offsets.len() - 1
    }
}

/// A heap entry: tentative distance of a vertex (min-heap by distance).
#[derive(Clone, Copy, PartialEq)]
struct Entry {
    dist: f64,
    vertex: usize,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        // Reversed: BinaryHeap is a max-heap. Distances are finite sums of
        // non-negative lengths, so total_cmp orders them as numbers.
        other
            .dist
            .total_cmp(&self.dist)
            .then_with(|| other.vertex.cmp(&self.vertex))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Buffers of one search, reused across sources (one per worker thread).
struct Search {
    dist: Vec<f64>,
    settled: Vec<bool>,
    /// `is_target[v] == stamp` marks the targets of the current search.
    is_target: Vec<u32>,
    stamp: u32,
    heap: BinaryHeap<Entry>,
}

impl Search {
    fn new(n: usize) -> Self {
        Search {
            dist: vec![f64::INFINITY; n],
            settled: vec![false; n],
            is_target: vec![0; n],
            stamp: 0,
            heap: BinaryHeap::new(),
        }
    }

    /// Fill `dist` with the distances to the nearest of `sources`. With
    /// `targets` (`(pair index, vertex)` entries), stop once every target
    /// vertex is settled: only the targets' entries are then final.
    fn run(&mut self, graph: &EdgeGraph, sources: &[usize], targets: Option<&[(usize, usize)]>) {
        self.dist.fill(f64::INFINITY);
        self.settled.fill(false);
        self.heap.clear();
        let mut remaining = usize::MAX;
        if let Some(targets) = targets {
            self.stamp = self.stamp.wrapping_add(1);
            if self.stamp == 0 {
                self.is_target.fill(0);
                self.stamp = 1;
            }
            remaining = 0;
            for &(_, t) in targets {
                if self.is_target[t] != self.stamp {
                    self.is_target[t] = self.stamp;
                    remaining += 1;
                }
            }
        }
        for &s in sources {
            self.dist[s] = 0.0;
            self.heap.push(Entry {
                dist: 0.0,
                vertex: s,
            });
        }
        while remaining > 0 {
            let Some(Entry { dist, vertex }) = self.heap.pop() else {
                break;
            };
            if self.settled[vertex] {
                continue;
            }
            self.settled[vertex] = true;
            if targets.is_some() && self.is_target[vertex] == self.stamp {
                remaining -= 1;
            }
            let range = graph.offsets[vertex]..graph.offsets[vertex + 1];
            for (&next, &length) in graph.neighbors[range.clone()]
                .iter()
                .zip(&graph.lengths[range])
            {
                let candidate = dist + length;
                if candidate < self.dist[next] {
                    self.dist[next] = candidate;
                    self.heap.push(Entry {
                        dist: candidate,
                        vertex: next,
                    });
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two triangles sharing edge 1-2, plus an isolated vertex 4.
    fn kite() -> TriMesh {
        TriMesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [1.0, 1.0, 0.0],
                [5.0, 5.0, 5.0],
            ],
            vec![[0, 1, 2], [1, 3, 2]],
        )
        .unwrap()
    }

    #[test]
    fn distances_follow_edges() {
        let d = dijkstra(&kite(), &[0]).unwrap();
        assert_eq!(d[0], 0.0);
        assert!((d[1] - 1.0).abs() < 1e-15);
        assert!((d[2] - 1.0).abs() < 1e-15);
        // 0 -> 1 -> 3 (the diagonal 1-2 does not help)
        assert!((d[3] - 2.0).abs() < 1e-15);
        assert_eq!(d[4], f64::INFINITY);
    }

    #[test]
    fn early_stop_gives_the_same_target_distances() {
        let mesh = kite();
        let full = dijkstra(&mesh, &[3]).unwrap();
        let pairs = [(3, 0), (3, 3), (0, 3), (3, 4), (2, 1)];
        let d = dijkstra_pairs(&mesh, &pairs).unwrap();
        assert_eq!(d[0], full[0]);
        assert_eq!(d[1], 0.0);
        assert_eq!(d[2], full[0]);
        assert_eq!(d[3], f64::INFINITY);
        assert!((d[4] - 2f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn empty_sources_reach_nothing() {
        let d = dijkstra(&kite(), &[]).unwrap();
        assert!(d.iter().all(|x| x.is_infinite()));
        assert!(dijkstra_pairs(&kite(), &[]).unwrap().is_empty());
    }
}
