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
use std::cmp::Ordering;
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

/// A candidate for the next sample: max-heap by distance, the smallest
/// vertex id first on a tie.
#[derive(Clone, Copy, PartialEq)]
struct Far {
    dist: f64,
    vertex: usize,
}

impl Eq for Far {}

impl Ord for Far {
    fn cmp(&self, other: &Self) -> Ordering {
        self.dist
            .total_cmp(&other.dist)
            .then_with(|| other.vertex.cmp(&self.vertex))
    }
}

impl PartialOrd for Far {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

struct Sampler<'g> {
    graph: &'g EdgeGraph,
    dist: Vec<f64>,
    nearest: Vec<usize>,
    vertices: Vec<usize>,
    near_heap: BinaryHeap<Entry>,
    far_heap: BinaryHeap<Far>,
    /// Vertices below this id all have a finite distance (the scan for
    /// vertices no sample reaches yet starts here).
    unreached_cursor: usize,
}

impl Sampler<'_> {
    /// Make `s` the next sample and update the distances it improves.
    fn add(&mut self, s: usize) {
        let index = self.vertices.len();
        self.vertices.push(s);
        self.dist[s] = 0.0;
        self.nearest[s] = index;
        self.near_heap.push(Entry {
            dist: 0.0,
            vertex: s,
        });
        while let Some(Entry { dist, vertex }) = self.near_heap.pop() {
            if dist > self.dist[vertex] {
                continue;
            }
            let range = self.graph.offsets[vertex]..self.graph.offsets[vertex + 1];
            for (&next, &length) in self.graph.neighbors[range.clone()]
                .iter()
                .zip(&self.graph.lengths[range])
            {
                let candidate = dist + length;
                if candidate < self.dist[next] {
                    self.dist[next] = candidate;
                    self.nearest[next] = index;
                    self.near_heap.push(Entry {
                        dist: candidate,
                        vertex: next,
                    });
                    self.far_heap.push(Far {
                        dist: candidate,
                        vertex: next,
                    });
                }
            }
        }
        // Stale entries pile up; rebuild when they dominate.
        let n = self.dist.len();
        if self.far_heap.len() > 4 * n + 1024 {
            self.far_heap = (0..n)
                .filter(|&v| self.dist[v] > 0.0 && self.dist[v].is_finite())
                .map(|v| Far {
                    dist: self.dist[v],
                    vertex: v,
                })
                .collect();
        }
    }

    /// The vertex farthest from every sample, `None` when every vertex is
    /// at distance 0 (a sample or a duplicate of one). Vertices no sample
    /// reaches come first (lowest id), so every component gets a sample.
    fn farthest(&mut self) -> Option<usize> {
        while self.unreached_cursor < self.dist.len() {
            if self.dist[self.unreached_cursor].is_infinite() {
                return Some(self.unreached_cursor);
            }
            self.unreached_cursor += 1;
        }
        while let Some(&Far { dist, vertex }) = self.far_heap.peek() {
            if dist == self.dist[vertex] && dist > 0.0 {
                return Some(vertex);
            }
            self.far_heap.pop();
        }
        None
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
    let mut sampler = Sampler {
        graph: &graph,
        dist: vec![f64::INFINITY; n],
        nearest: vec![usize::MAX; n],
        vertices: Vec::with_capacity(n_samples.min(n)),
        near_heap: BinaryHeap::new(),
        far_heap: BinaryHeap::new(),
        unreached_cursor: 0,
    };
    let wanted = n_samples.min(n);
    if seeds.is_empty() {
        // The vertex farthest from vertex 0, through the sampler's own
        // search (then forgotten).
        sampler.add(0);
        let first = (0..n)
            .filter(|&v| sampler.dist[v].is_finite())
            .max_by(|&a, &b| {
                sampler.dist[a]
                    .total_cmp(&sampler.dist[b])
                    .then_with(|| b.cmp(&a))
            })
            .unwrap_or(0);
        sampler.dist.fill(f64::INFINITY);
        sampler.nearest.fill(usize::MAX);
        sampler.vertices.clear();
        sampler.far_heap.clear();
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
