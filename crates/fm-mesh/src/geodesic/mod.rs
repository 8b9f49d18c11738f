//! Geodesic distances between vertices of a triangle mesh.
//!
//! Two methods, for different jobs:
//! - [`HeatGeodesics`]: the heat method of Crane, Weischedel & Wardetzky
//!   (2013), as potpourri3d / geometry-central run it (time step
//!   `t = (mean edge length)^2`, intrinsic-Delaunay Laplacian by default).
//!   It approximates the true (smooth) geodesic distance, crossing faces;
//!   both linear systems are factored once, so many sources are cheap.
//! - [`dijkstra`] / [`dijkstra_pairs`]: shortest paths along the edges,
//!   with Euclidean edge lengths. Always `>=` the geodesic distance (a few %
//!   longer on typical meshes), exact along straight edge chains.
//!
//! Conventions shared by both: distances are in the units of the vertex
//! coordinates; a vertex that cannot be reached from any source (another
//! connected component, an unreferenced vertex) is at `f64::INFINITY`; a
//! vertex id outside the mesh is a [`MeshError::VertexOutOfRange`] error.

mod dijkstra;
mod heat;

pub use dijkstra::{dijkstra, dijkstra_pairs};
pub use heat::{HeatGeodesics, HeatOptions};

use crate::MeshError;

/// How geodesic distances are computed (by the metrics, and by
/// `fm_spectral::Shape::distances_at`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GeodesicMethod {
    /// The heat method (the reference's choice: potpourri3d defaults,
    /// `t = (mean edge length)^2` on the intrinsic-Delaunay triangulation).
    Heat(HeatOptions),
    /// Shortest paths along the edges (about 5% longer than heat on FAUST_r).
    Dijkstra,
}

impl Default for GeodesicMethod {
    fn default() -> Self {
        GeodesicMethod::Heat(HeatOptions::default())
    }
}

impl GeodesicMethod {
    /// `heat` or `dijkstra`.
    pub fn name(&self) -> &'static str {
        match self {
            GeodesicMethod::Heat(_) => "heat",
            GeodesicMethod::Dijkstra => "dijkstra",
        }
    }
}

impl std::str::FromStr for GeodesicMethod {
    type Err = String;
    /// `heat`, `heat-nonrobust` (the plain cotan Laplacian) or `dijkstra`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "heat" => Ok(GeodesicMethod::default()),
            "heat-nonrobust" => Ok(GeodesicMethod::Heat(HeatOptions {
                robust: false,
                ..HeatOptions::default()
            })),
            "dijkstra" => Ok(GeodesicMethod::Dijkstra),
            other => Err(format!(
                "unknown geodesic method '{other}' (expected 'heat' or 'dijkstra')"
            )),
        }
    }
}

/// Check that every id in `ids` is a vertex of a mesh with `n_vertices`
/// vertices; `role` ("source", "target") names the argument in the error.
fn check_vertices(
    ids: impl IntoIterator<Item = usize>,
    n_vertices: usize,
    role: &'static str,
) -> Result<(), MeshError> {
    for vertex in ids {
        if vertex >= n_vertices {
            return Err(MeshError::VertexOutOfRange {
                role,
                vertex,
                n_vertices,
            });
        }
    }
    Ok(())
}

/// Check both ends of every `(source, target)` pair.
fn check_pairs(pairs: &[(usize, usize)], n_vertices: usize) -> Result<(), MeshError> {
    check_vertices(pairs.iter().map(|p| p.0), n_vertices, "source")?;
    check_vertices(pairs.iter().map(|p| p.1), n_vertices, "target")
}

/// `(source, target)` pairs grouped by source, so that each distinct source
/// is solved once: the distinct sources ascending, and for source `k` the
/// entries `targets[offsets[k]..offsets[k + 1]]`, each `(pair index, target)`.
struct PairsBySource {
    sources: Vec<usize>,
    offsets: Vec<usize>,
    targets: Vec<(usize, usize)>,
}

impl PairsBySource {
    fn new(pairs: &[(usize, usize)]) -> Self {
        let mut order: Vec<usize> = (0..pairs.len()).collect();
        order.sort_by_key(|&i| pairs[i].0);
        let mut sources = Vec::new();
        let mut offsets = vec![0];
        let mut targets = Vec::with_capacity(pairs.len());
        for (pos, &i) in order.iter().enumerate() {
            let (source, target) = pairs[i];
            if sources.last() != Some(&source) {
                if pos > 0 {
                    offsets.push(pos);
                }
                sources.push(source);
            }
            targets.push((i, target));
        }
        offsets.push(order.len());
        if sources.is_empty() {
            offsets.truncate(1);
        }
        PairsBySource {
            sources,
            offsets,
            targets,
        }
    }

    /// The `(pair index, target)` entries of the `k`-th distinct source.
    fn targets_of(&self, k: usize) -> &[(usize, usize)] {
        &self.targets[self.offsets[k]..self.offsets[k + 1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_are_grouped_by_source_without_losing_any() {
        let pairs = [(3, 1), (0, 2), (3, 0), (1, 1), (0, 0)];
        let g = PairsBySource::new(&pairs);
        assert_eq!(g.sources, vec![0, 1, 3]);
        let mut seen = vec![false; pairs.len()];
        for (k, &s) in g.sources.iter().enumerate() {
            for &(i, t) in g.targets_of(k) {
                assert_eq!(pairs[i], (s, t));
                seen[i] = true;
            }
        }
        assert!(seen.iter().all(|&x| x));
        let empty = PairsBySource::new(&[]);
        assert!(empty.sources.is_empty());
        assert_eq!(empty.offsets, vec![0]);
    }

    #[test]
    fn out_of_range_ids_name_the_vertex_and_role() {
        let e = check_pairs(&[(0, 1), (2, 7)], 5).unwrap_err();
        assert!(matches!(
            e,
            MeshError::VertexOutOfRange {
                role: "target",
                vertex: 7,
                n_vertices: 5
            }
        ));
        assert!(e.to_string().contains("target vertex 7"));
    }
}
