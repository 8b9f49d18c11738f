//! Well-spread vertex samples and local distances, both on the edge graph:
//! the building blocks of the reduced problems of large meshes
//! (`fm_spectral::reduced`).
//!
//! - [`farthest_point_sampling`]: geodesic farthest-point sampling (each new
//!   sample is the vertex farthest from all the previous ones), with each
//!   vertex's nearest sample (its cell) and the covering radius;
//! - [`distances_within`]: for each source, every vertex within a radius and
//!   its distance (a radius-bounded Dijkstra, cost proportional to what it
//!   visits, not to the mesh).
//!
//! Cost of the sampling: each new sample runs a Dijkstra that only visits
//! the vertices it brings closer, so m samples cost about `n log m`
//! relaxations in total (a vertex gets closer each time a sample lands
//! within its current distance), not `m n`.

use super::check_vertices;
use super::dijkstra::{EdgeGraph, Entry};
use crate::{MeshError, TriMesh};
use rayon::prelude::*;
use std::collections::BinaryHeap;

/// The result of [`farthest_point_sampling`].
#[derive(Debug, Clone, PartialEq)]
pub struct FarthestPoints {
    /// The m sampled vertex ids, distinct, in the order they were picked
    /// (the seeds first).
    pub vertices: Vec<usize>,
    /// #V entries: for each vertex, the position in `vertices` of its
    /// nearest sample (edge-graph distance; the earliest sample on a tie);
    /// `usize::MAX` for a vertex no sample reaches (another component).
    pub nearest: Vec<usize>,
    /// #V entries: the edge-graph distance of each vertex to its nearest
    /// sample (`f64::INFINITY` when none reaches it).
    pub distance: Vec<f64>,
    /// The largest entry of `distance`: every vertex is within this
    /// distance of a sample (`f64::INFINITY` if some component has none).
    pub covering_radius: f64,
}

/// Vertices per block of the running maximum of the distances.
const BLOCK: usize = 512;

struct Sampler<'g> {
    graph: &'g EdgeGraph,
    dist: Vec<f64>,
    nearest: Vec<usize>,
    vertices: Vec<usize>,
    heap: BinaryHeap<Entry>,
    /// The largest distance in each block of [`BLOCK`] consecutive
    /// vertices, valid unless the block is in `dirty`.
    block_max: Vec<f64>,
    dirty: Vec<usize>,
    is_dirty: Vec<bool>,
}

impl Sampler<'_> {
    fn new(graph: &EdgeGraph, n: usize, capacity: usize) -> Sampler<'_> {
        let blocks = n.div_ceil(BLOCK);
        Sampler {
            graph,
            dist: vec![f64::INFINITY; n],
            nearest: vec![usize::MAX; n],
            vertices: Vec::with_capacity(capacity),
            heap: BinaryHeap::new(),
            block_max: vec![f64::INFINITY; blocks],
            dirty: Vec::new(),
            is_dirty: vec![false; blocks],
        }
    }

    fn touch(&mut self, v: usize) {
        let b = v / BLOCK;
        if !self.is_dirty[b] {
            self.is_dirty[b] = true;
            self.dirty.push(b);
        }
    }

    /// Make `s` the next sample and update the distances it improves (a
    /// Dijkstra that expands only the vertices it brings closer: any vertex
    /// it improves has a shortest path from `s` whose vertices all improve).
    fn add(&mut self, s: usize) {
        let index = self.vertices.len();
        self.vertices.push(s);
        self.dist[s] = 0.0;
        self.nearest[s] = index;
        self.touch(s);
        self.heap.push(Entry {
            dist: 0.0,
            vertex: s,
        });
        while let Some(Entry { dist, vertex }) = self.heap.pop() {
            if dist > self.dist[vertex] {
                continue;
            }
            let range = self.graph.offsets[vertex]..self.graph.offsets[vertex + 1];
            for p in range {
                let (next, candidate) = (self.graph.neighbors[p], dist + self.graph.lengths[p]);
                if candidate < self.dist[next] {
                    self.dist[next] = candidate;
                    self.nearest[next] = index;
                    self.touch(next);
                    self.heap.push(Entry {
                        dist: candidate,
                        vertex: next,
                    });
                }
            }
        }
    }

    /// The vertex farthest from every sample (the smallest id on a tie;
    /// vertices no sample reaches, at infinity, first), `None` when every
    /// vertex is at distance 0 (a sample or a duplicate of one).
    fn farthest(&mut self) -> Option<usize> {
        let n = self.dist.len();
        for b in self.dirty.drain(..) {
            self.is_dirty[b] = false;
            let range = b * BLOCK..((b + 1) * BLOCK).min(n);
            self.block_max[b] = self.dist[range].iter().copied().fold(0.0, f64::max);
        }
        let (mut best, mut best_block) = (0.0, None);
        for (b, &m) in self.block_max.iter().enumerate() {
            if m > best {
                (best, best_block) = (m, Some(b));
            }
        }
        let b = best_block?;
        let start = b * BLOCK;
        self.dist[start..((b + 1) * BLOCK).min(n)]
            .iter()
            .position(|&d| d == best)
            .map(|i| start + i)
    }
}

/// Geodesic farthest-point sampling of `n_samples` vertices of `mesh`
/// (edge-graph distances, Euclidean edge lengths).
///
/// The samples start with `seeds` (in order, repeats ignored); without
/// seeds the first sample is the vertex farthest from vertex 0 (the
/// smallest id on a tie), as the reference picks its landmarks. Each
/// further sample is the vertex farthest from all samples so far (the
/// smallest id on a tie); a vertex no sample reaches yet (another
/// connected component) is taken first. Deterministic.
///
/// Returns `min(n_samples, #V)` samples, fewer only when every vertex is
/// already at distance 0 of a sample (duplicate vertices joined by
/// zero-length edges are never sampled twice).
///
/// Errors: `n_samples == 0`, a seed `>= #V`.
pub fn farthest_point_sampling(
    mesh: &TriMesh,
    n_samples: usize,
    seeds: &[usize],
) -> Result<FarthestPoints, MeshError> {
    if n_samples == 0 {
        return Err(MeshError::InvalidArgument(
            "farthest_point_sampling: asked for 0 samples; ask for at least 1".into(),
        ));
    }
    let n = mesh.n_vertices();
    check_vertices(seeds.iter().copied(), n, "seed")?;
    let graph = EdgeGraph::new(mesh);
    let wanted = n_samples.min(n);
    let mut sampler = Sampler::new(&graph, n, wanted);
    if seeds.is_empty() {
        // The vertex farthest from vertex 0, through the sampler's own
        // search (then forgotten).
        sampler.add(0);
        let mut first = 0;
        for (v, &d) in sampler.dist.iter().enumerate() {
            if d.is_finite() && d > sampler.dist[first] {
                first = v;
            }
        }
        sampler = Sampler::new(&graph, n, wanted);
        sampler.add(first);
    } else {
        for &s in seeds {
            if sampler.vertices.len() < wanted && !sampler.vertices.contains(&s) {
                sampler.add(s);
            }
        }
    }
    while sampler.vertices.len() < wanted {
        match sampler.farthest() {
            Some(v) => sampler.add(v),
            None => break,
        }
    }
    let covering_radius = sampler.dist.iter().copied().fold(0.0, f64::max);
    Ok(FarthestPoints {
        vertices: sampler.vertices,
        nearest: sampler.nearest,
        distance: sampler.dist,
        covering_radius,
    })
}

/// For each of `sources`, every vertex within edge-graph distance `radius`
/// (inclusive) and its distance: entry `s` lists `(vertex, distance)` pairs
/// of source `sources[s]`, in the order the search settled them (ascending
/// distance, the source itself first).
///
/// Each search visits only what lies within the radius, so the cost is the
/// total size of the output (times a log), whatever #V is; the sources run
/// in parallel.
///
/// Errors: a source `>= #V`, a radius that is negative or not finite.
pub fn distances_within(
    mesh: &TriMesh,
    sources: &[usize],
    radius: f64,
) -> Result<Vec<Vec<(usize, f64)>>, MeshError> {
    let n = mesh.n_vertices();
    check_vertices(sources.iter().copied(), n, "source")?;
    if !(radius.is_finite() && radius >= 0.0) {
        return Err(MeshError::InvalidArgument(format!(
            "distances_within: the radius is {radius}; it must be a finite number >= 0"
        )));
    }
    let graph = EdgeGraph::new(mesh);
    Ok(sources
        .par_iter()
        .map_init(
            || LocalSearch {
                dist: vec![f64::INFINITY; n],
                touched: Vec::new(),
                heap: BinaryHeap::new(),
            },
            |search, &s| search.run(&graph, s, radius),
        )
        .collect())
}

/// The buffers of one radius-bounded search, reset only where touched.
struct LocalSearch {
    dist: Vec<f64>,
    touched: Vec<usize>,
    heap: BinaryHeap<Entry>,
}

impl LocalSearch {
    fn run(&mut self, graph: &EdgeGraph, source: usize, radius: f64) -> Vec<(usize, f64)> {
        let mut settled = Vec::new();
        self.dist[source] = 0.0;
        self.touched.push(source);
        self.heap.push(Entry {
            dist: 0.0,
            vertex: source,
        });
        while let Some(Entry { dist, vertex }) = self.heap.pop() {
            if dist > self.dist[vertex] {
                continue;
            }
            settled.push((vertex, dist));
            let range = graph.offsets[vertex]..graph.offsets[vertex + 1];
            for (&next, &length) in graph.neighbors[range.clone()]
                .iter()
                .zip(&graph.lengths[range])
            {
                let candidate = dist + length;
                if candidate <= radius && candidate < self.dist[next] {
                    if self.dist[next].is_infinite() {
                        self.touched.push(next);
                    }
                    self.dist[next] = candidate;
                    self.heap.push(Entry {
                        dist: candidate,
                        vertex: next,
                    });
                }
            }
        }
        for &v in &self.touched {
            self.dist[v] = f64::INFINITY;
        }
        self.touched.clear();
        settled
    }
}
