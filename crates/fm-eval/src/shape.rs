//! [`EvalShape`]: a mesh prepared for evaluation, with the geometry the
//! metrics need computed on demand and cached (lumped areas, the cotan
//! stiffness, the heat-method factorization), so every method evaluated on
//! the same mesh shares them.
//!
//! Like `fm_match::Shape`, it works on the *processed* mesh (unreferenced
//! vertices dropped, centered, unit area) and converts the user's original
//! ids to processed ones. It never computes an eigenbasis.

use crate::EvalError;
use fm_mesh::geodesic::{dijkstra_pairs, HeatGeodesics, HeatOptions};
use fm_mesh::laplacian::cotan_laplacian;
use fm_mesh::preprocess::{preprocess, PreprocessOptions, Preprocessed};
use fm_mesh::{Laplacian, TriMesh};
use std::sync::{Arc, Mutex, OnceLock};

/// How geodesic distances are computed.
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

/// A mesh ready for evaluation (see the module documentation).
#[derive(Debug)]
pub struct EvalShape {
    prep: Preprocessed,
    /// `n_original` entries: the processed vertex standing for each
    /// original vertex (itself if kept, else the nearest kept one).
    processed_of_original: Vec<usize>,
    vertex_areas: OnceLock<Vec<f64>>,
    cotan: OnceLock<Laplacian>,
    heat: Mutex<Vec<(HeatOptions, Arc<HeatGeodesics>)>>,
}

impl EvalShape {
    /// Preprocess `mesh` as matching does (default [`PreprocessOptions`]:
    /// drop unreferenced vertices, center, unit area).
    pub fn new(mesh: &TriMesh) -> Result<EvalShape, EvalError> {
        let prep = preprocess(mesh, &PreprocessOptions::default())?;
        Self::from_preprocessed(prep, mesh)
    }

    /// Reuse the preprocessing of a matching [`fm_match::Shape`] (same
    /// processed ids as its maps).
    pub fn from_match_shape(shape: &fm_match::Shape) -> EvalShape {
        EvalShape {
            prep: shape.prep.clone(),
            processed_of_original: shape.processed_of_original().to_vec(),
            vertex_areas: OnceLock::new(),
            cotan: OnceLock::new(),
            heat: Mutex::new(Vec::new()),
        }
    }

    /// From a recorded preprocessing of `original` (the mesh it came from).
    pub fn from_preprocessed(
        prep: Preprocessed,
        original: &TriMesh,
    ) -> Result<EvalShape, EvalError> {
        let processed_of_original = prep.original_to_processed_nearest(original)?;
        Ok(EvalShape {
            prep,
            processed_of_original,
            vertex_areas: OnceLock::new(),
            cotan: OnceLock::new(),
            heat: Mutex::new(Vec::new()),
        })
    }

    /// The processed mesh (n vertices; centered, total area 1).
    pub fn mesh(&self) -> &TriMesh {
        &self.prep.mesh
    }

    /// Number n of processed vertices.
    pub fn n_vertices(&self) -> usize {
        self.prep.mesh.n_vertices()
    }

    /// Number of vertices of the user's mesh.
    pub fn n_original(&self) -> usize {
        self.prep.n_original
    }

    /// The recorded preprocessing.
    pub fn preprocessed(&self) -> &Preprocessed {
        &self.prep
    }

    /// n entries: the original id of each processed vertex.
    pub fn original_ids(&self) -> &[usize] {
        &self.prep.original_ids
    }

    /// `n_original` entries: the processed vertex standing for each original
    /// vertex (itself if kept, else the nearest kept vertex).
    pub fn processed_of_original(&self) -> &[usize] {
        &self.processed_of_original
    }

    /// Total surface area of the processed mesh (1 up to rounding).
    pub fn area(&self) -> f64 {
        self.vertex_areas().iter().sum()
    }

    /// Lumped (barycentric) vertex areas, n entries: a third of the area of
    /// the faces around each vertex.
    pub fn vertex_areas(&self) -> &[f64] {
        self.vertex_areas
            .get_or_init(|| fm_mesh::geometry::vertex_areas(&self.prep.mesh))
    }

    /// The cotangent Laplacian of the processed mesh as given (not the
    /// intrinsic one): stiffness W (n x n) and lumped mass.
    pub fn cotan(&self) -> &Laplacian {
        self.cotan.get_or_init(|| cotan_laplacian(&self.prep.mesh))
    }

    /// The heat-method solver for `opts`, factored on first use and cached.
    pub fn heat(&self, opts: &HeatOptions) -> Result<Arc<HeatGeodesics>, EvalError> {
        {
            let cache = self.heat.lock().unwrap_or_else(|e| e.into_inner());
            if let Some((_, solver)) = cache.iter().find(|(o, _)| o == opts) {
                return Ok(Arc::clone(solver));
            }
        }
        // Factor outside the lock: two threads may both factor, which is
        // only wasted work, never a wrong answer.
        let solver = Arc::new(HeatGeodesics::new(&self.prep.mesh, opts)?);
        let mut cache = self.heat.lock().unwrap_or_else(|e| e.into_inner());
        cache.push((*opts, Arc::clone(&solver)));
        Ok(solver)
    }

    /// Geodesic distance for each `(source, target)` pair of processed
    /// vertices, one entry per pair; with the heat method the heat is
    /// sourced at the pair's first vertex. Units: those of the processed
    /// mesh (unit area). Unreachable pairs are `f64::INFINITY`.
    pub fn distances_at(
        &self,
        pairs: &[(usize, usize)],
        method: &GeodesicMethod,
    ) -> Result<Vec<f64>, EvalError> {
        match method {
            GeodesicMethod::Heat(opts) => Ok(self.heat(opts)?.distances_at(pairs)?),
            GeodesicMethod::Dijkstra => Ok(dijkstra_pairs(&self.prep.mesh, pairs)?),
        }
    }

    /// A map given in original ids (`n_original` entries, each an original
    /// vertex of `image`) on the processed meshes: n entries, each a
    /// processed vertex of `image`. `what` names the map in errors.
    pub fn map_from_original(
        &self,
        map_original: &[usize],
        image: &EvalShape,
        what: &str,
    ) -> Result<Vec<usize>, EvalError> {
        check_vertex_map(what, map_original, self.n_original(), image.n_original())?;
        Ok(self
            .prep
            .original_ids
            .iter()
            .map(|&o| image.processed_of_original[map_original[o]])
            .collect())
    }

    /// Ground-truth pairs (original ids, SRC = self, TGT = `tgt`) in
    /// processed ids; a dropped vertex is represented by its nearest kept
    /// vertex.
    pub fn pairs_to_processed(
        &self,
        pairs: &[(usize, usize)],
        tgt: &EvalShape,
    ) -> Result<Vec<(usize, usize)>, EvalError> {
        pairs
            .iter()
            .enumerate()
            .map(|(k, &(a, b))| {
                match (
                    self.processed_of_original.get(a),
                    tgt.processed_of_original.get(b),
                ) {
                    (Some(&pa), Some(&pb)) => Ok((pa, pb)),
                    _ => Err(EvalError::InvalidMap {
                        what: "ground truth".into(),
                        message: format!(
                            "pair {k} ({a}, {b}) is out of range for meshes of {} and {} vertices",
                            self.n_original(),
                            tgt.n_original()
                        ),
                    }),
                }
            })
            .collect()
    }
}

/// Check that `map` has `n_domain` entries, each `< n_image`.
pub(crate) fn check_vertex_map(
    what: &str,
    map: &[usize],
    n_domain: usize,
    n_image: usize,
) -> Result<(), EvalError> {
    if map.len() != n_domain {
        return Err(EvalError::InvalidMap {
            what: what.into(),
            message: format!(
                "{} entries, but its domain has {n_domain} vertices (one entry per vertex)",
                map.len()
            ),
        });
    }
    if let Some((i, &v)) = map.iter().enumerate().find(|(_, &v)| v >= n_image) {
        return Err(EvalError::InvalidMap {
            what: what.into(),
            message: format!(
                "entry {i} is vertex {v}, out of range (the image mesh has {n_image} vertices; ids are 0-based)"
            ),
        });
    }
    Ok(())
}
