//! [`Shape`]: the one shape type of matching and evaluation. A user's mesh,
//! its recorded preprocessing (coincident vertices welded, collapsed and
//! duplicate faces, unreferenced vertices and debris dropped, centered, unit
//! area) and every quantity computed from the processed mesh on first
//! request and cached: the Laplacian (of the kind chosen at construction),
//! the spectral basis (grown when a larger one is asked for), the cotan
//! stiffness and lumped areas of the metrics, the heat-method
//! factorizations of the geodesics.
//!
//! Everything downstream works on *processed* vertex ids; [`Shape`]
//! converts maps and vertex ids between those and the user's original ids.
//! A `&Shape` is shared across threads (rayon): each quantity is computed
//! once, by the first thread that needs it, while the others wait.

use crate::basis::Basis;
use crate::eigen::{eigen_basis, EigenOptions};
use crate::SpectralError;
use fm_mesh::geodesic::{dijkstra_pairs, GeodesicMethod, HeatGeodesics, HeatOptions};
use fm_mesh::preprocess::{preprocess, PreprocessOptions, Preprocessed};
use fm_mesh::{laplacian, Laplacian, LaplacianKind, TriMesh, VertexMap, VertexMapError};
use ndarray::ArrayView2;
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};
use std::time::Instant;

/// How a [`Shape`] is built and what its quantities are computed with.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeOptions {
    /// The Laplacian of [`Shape::laplacian`] and of the basis:
    /// intrinsic Delaunay (default: robust on damaged and poorly
    /// triangulated meshes, see `docs/robustness.md`) or cotangent.
    pub laplacian: LaplacianKind,
    /// The clean-up before anything is computed (default: weld coincident
    /// vertices, drop collapsed and duplicate faces, unreferenced vertices
    /// and debris, center, scale to unit area).
    pub preprocess: PreprocessOptions,
    /// Eigensolver parameters of [`Shape::basis`].
    pub eigen: EigenOptions,
}

impl Default for ShapeOptions {
    fn default() -> Self {
        ShapeOptions {
            laplacian: LaplacianKind::Intrinsic,
            preprocess: PreprocessOptions::default(),
            eigen: EigenOptions::default(),
        }
    }
}

/// Wall seconds spent on each quantity of a [`Shape`] (0 until computed;
/// the basis: its last computation).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ShapeTimings {
    pub preprocess: f64,
    pub laplacian: f64,
    pub basis: f64,
}

/// A mesh with everything matching and evaluation need, each computed once
/// on demand (see the module documentation).
#[derive(Debug)]
pub struct Shape {
    /// The mesh as the user gave it (original vertex ids).
    original: TriMesh,
    /// The processed mesh (`prep.mesh`, n vertices) and the record mapping
    /// it back to `original`.
    prep: Preprocessed,
    /// `n_original` entries: the processed vertex standing for each original
    /// vertex (itself if kept, else the nearest kept one).
    processed_of_original: Vec<usize>,
    laplacian_kind: LaplacianKind,
    eigen: EigenOptions,
    laplacian: OnceLock<Laplacian>,
    /// The cotan Laplacian when `laplacian_kind` is not cotan.
    cotan: OnceLock<Laplacian>,
    vertex_areas: OnceLock<Vec<f64>>,
    /// The largest basis computed so far.
    basis: Mutex<Option<Arc<Basis>>>,
    /// The basis was given with the operators ([`Shape::with_operators`]):
    /// it cannot be grown.
    basis_fixed: bool,
    heat: Mutex<Vec<(HeatOptions, Arc<HeatGeodesics>)>>,
    /// Held while the Laplacian is computed, so that it is computed once.
    laplacian_lock: Mutex<()>,
    timings: Mutex<ShapeTimings>,
}

/// Lock `mutex`, whatever a panicking holder left (the data is only ever
/// replaced whole, never left half-written).
fn lock<T>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    mutex.lock().unwrap_or_else(|e| e.into_inner())
}

impl Shape {
    /// Preprocess `mesh` as `opts.preprocess` says; nothing else is
    /// computed yet.
    ///
    /// Errors: a mesh the preprocessing cannot handle (zero total area).
    pub fn new(mesh: TriMesh, opts: &ShapeOptions) -> Result<Shape, SpectralError> {
        let t = Instant::now();
        let prep = preprocess(&mesh, &opts.preprocess)?;
        let processed_of_original = prep.original_to_processed_nearest(&mesh)?;
        let shape = Shape {
            original: mesh,
            prep,
            processed_of_original,
            laplacian_kind: opts.laplacian,
            eigen: opts.eigen.clone(),
            laplacian: OnceLock::new(),
            cotan: OnceLock::new(),
            vertex_areas: OnceLock::new(),
            basis: Mutex::new(None),
            basis_fixed: false,
            heat: Mutex::new(Vec::new()),
            laplacian_lock: Mutex::new(()),
            timings: Mutex::new(ShapeTimings::default()),
        };
        lock(&shape.timings).preprocess = t.elapsed().as_secs_f64();
        Ok(shape)
    }

    /// A shape whose operators are given rather than computed from its
    /// mesh: `mesh` taken as it is (no preprocessing; original ids are its
    /// vertex ids), `laplacian` (W n x n, A n entries) and a `basis` (n x
    /// K, A-orthonormal) that stays this shape's basis (a larger one cannot
    /// be computed: [`Shape::basis`] errs above K). The reduced problem of
    /// a large mesh is such a shape (`fm_spectral::reduced`): its mesh
    /// joins the samples, its Laplacian and basis are the Galerkin ones.
    ///
    /// Errors: operators whose sizes are not the mesh's vertex count.
    pub fn with_operators(
        mesh: TriMesh,
        laplacian: Laplacian,
        basis: Basis,
        eigen: &EigenOptions,
    ) -> Result<Shape, SpectralError> {
        let n = mesh.n_vertices();
        if laplacian.mass.len() != n || laplacian.stiffness.rows() != n || basis.n() != n {
            return Err(SpectralError::ShapeMismatch(format!(
                "Shape::with_operators: a mesh of {n} vertices with a Laplacian of {} and a                  basis of {} rows",
                laplacian.mass.len(),
                basis.n()
            )));
        }
        let as_given = PreprocessOptions {
            center: false,
            unit_area: false,
            ..PreprocessOptions::keep_everything()
        };
        let mut shape = Shape::new(
            mesh,
            &ShapeOptions {
                laplacian: laplacian.kind,
                preprocess: as_given,
                eigen: eigen.clone(),
            },
        )?;
        shape.laplacian = OnceLock::from(laplacian);
        shape.basis = Mutex::new(Some(Arc::new(basis)));
        shape.basis_fixed = true;
        Ok(shape)
    }

    /// The mesh as the user gave it (original ids).
    pub fn original(&self) -> &TriMesh {
        &self.original
    }

    /// The processed mesh (n vertices): centered, unit area.
    pub fn mesh(&self) -> &TriMesh {
        &self.prep.mesh
    }

    /// The recorded preprocessing.
    pub fn preprocessed(&self) -> &Preprocessed {
        &self.prep
    }

    /// Number of vertices n of the processed mesh.
    pub fn n_vertices(&self) -> usize {
        self.prep.mesh.n_vertices()
    }

    /// Number of vertices of the user's original mesh.
    pub fn n_original(&self) -> usize {
        self.prep.n_original
    }

    /// Processed vertex positions X, n x 3.
    pub fn points(&self) -> ArrayView2<'_, f64> {
        self.prep.mesh.vertex_view()
    }

    /// The kind of [`Shape::laplacian`].
    pub fn laplacian_kind(&self) -> LaplacianKind {
        self.laplacian_kind
    }

    /// Seconds spent so far on each quantity.
    pub fn timings(&self) -> ShapeTimings {
        *lock(&self.timings)
    }

    /// Stiffness W (n x n) and lumped mass A (n entries) of the processed
    /// mesh, of the kind chosen at construction; computed on first use.
    pub fn laplacian(&self) -> Result<&Laplacian, SpectralError> {
        if let Some(l) = self.laplacian.get() {
            return Ok(l);
        }
        let _computing = lock(&self.laplacian_lock);
        if let Some(l) = self.laplacian.get() {
            return Ok(l);
        }
        let t = Instant::now();
        let l = laplacian(&self.prep.mesh, self.laplacian_kind)?;
        lock(&self.timings).laplacian = t.elapsed().as_secs_f64();
        Ok(self.laplacian.get_or_init(|| l))
    }

    /// Lumped mass A of [`Shape::laplacian`], n entries (sum 1 after
    /// unit-area scaling).
    pub fn mass(&self) -> Result<&[f64], SpectralError> {
        Ok(&self.laplacian()?.mass)
    }

    /// A basis of at least `k` functions: the first K >= k eigenpairs of
    /// `W phi = lambda A phi` (Phi n x K, A-orthonormal). The first call
    /// computes k pairs; a later call with a larger k computes that many
    /// and replaces the cached basis, a smaller one returns the cached
    /// basis (truncate it with [`Basis::truncated`]). Ask for the largest K
    /// first: eigenvectors computed for different K agree only to rounding,
    /// so maps are reproducible bit for bit for a given K.
    ///
    /// Errors: `k == 0`, `k > n`, eigensolver failures.
    pub fn basis(&self, k: usize) -> Result<Arc<Basis>, SpectralError> {
        if k == 0 {
            return Err(SpectralError::InvalidSize(
                "asked for a basis of k = 0 functions; k must be at least 1".into(),
            ));
        }
        let mut cached = lock(&self.basis);
        if let Some(b) = cached.as_ref().filter(|b| b.k() >= k) {
            return Ok(Arc::clone(b));
        }
        if self.basis_fixed {
            return Err(SpectralError::InvalidSize(format!(
                "asked for a basis of {k} functions from a shape whose basis was given with                  {} (Shape::with_operators); build it with a larger basis",
                cached.as_ref().map_or(0, |b| b.k())
            )));
        }
        let lap = self.laplacian()?;
        let t = Instant::now();
        let basis = Arc::new(eigen_basis(lap, k, &self.eigen)?);
        lock(&self.timings).basis = t.elapsed().as_secs_f64();
        *cached = Some(Arc::clone(&basis));
        Ok(basis)
    }

    /// Use `basis` (n x K, A-orthonormal for [`Shape::mass`], e.g. computed
    /// elsewhere) as this shape's basis, replacing any computed one. Error
    /// when its row count is not the processed vertex count.
    pub fn set_basis(&self, basis: Basis) -> Result<(), SpectralError> {
        if basis.n() != self.n_vertices() {
            return Err(SpectralError::ShapeMismatch(format!(
                "Shape::set_basis: the basis has {} rows but the shape {} vertices (after \
                 preprocessing)",
                basis.n(),
                self.n_vertices()
            )));
        }
        *lock(&self.basis) = Some(Arc::new(basis));
        Ok(())
    }

    /// The largest basis computed so far, if any (never computes).
    pub fn computed_basis(&self) -> Option<Arc<Basis>> {
        lock(&self.basis).clone()
    }

    /// The cotangent Laplacian of the processed mesh as given (the
    /// metrics' smoothness): [`Shape::laplacian`] itself when that is the
    /// cotan one.
    pub fn cotan(&self) -> &Laplacian {
        if self.laplacian_kind == LaplacianKind::Cotan {
            if let Ok(l) = self.laplacian() {
                return l;
            }
        }
        self.cotan
            .get_or_init(|| fm_mesh::laplacian::cotan_laplacian(&self.prep.mesh))
    }

    /// Lumped (barycentric) vertex areas of the processed mesh, n entries: a
    /// third of the area of the faces around each vertex.
    pub fn vertex_areas(&self) -> &[f64] {
        self.vertex_areas
            .get_or_init(|| fm_mesh::geometry::vertex_areas(&self.prep.mesh))
    }

    /// Total surface area of the processed mesh (1 up to rounding).
    pub fn area(&self) -> f64 {
        self.vertex_areas().iter().sum()
    }

    /// The heat-method solver for `opts`, factored on first use and cached.
    pub fn heat(&self, opts: &HeatOptions) -> Result<Arc<HeatGeodesics>, SpectralError> {
        {
            let cache = lock(&self.heat);
            if let Some((_, solver)) = cache.iter().find(|(o, _)| o == opts) {
                return Ok(Arc::clone(solver));
            }
        }
        // Factor outside the lock (geodesics of several shapes run in
        // parallel): two threads may both factor, which is only wasted
        // work, never a wrong answer.
        let solver = Arc::new(HeatGeodesics::new(&self.prep.mesh, opts)?);
        let mut cache = lock(&self.heat);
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
    ) -> Result<Vec<f64>, SpectralError> {
        match method {
            GeodesicMethod::Heat(opts) => Ok(self.heat(opts)?.distances_at(pairs)?),
            GeodesicMethod::Dijkstra => Ok(dijkstra_pairs(&self.prep.mesh, pairs)?),
        }
    }

    /// n entries: the original vertex id of each processed vertex.
    pub fn original_ids(&self) -> &[usize] {
        &self.prep.original_ids
    }

    /// `n_original` entries: for each original vertex, the processed vertex
    /// that stands for it (itself if kept, else the nearest kept vertex).
    pub fn processed_of_original(&self) -> &[usize] {
        &self.processed_of_original
    }

    /// The processed id standing for original vertex `original` (see
    /// [`Shape::processed_of_original`]); `None` if out of range.
    pub fn processed_vertex(&self, original: usize) -> Option<usize> {
        self.processed_of_original.get(original).copied()
    }

    /// A map computed on processed meshes, in original ids.
    ///
    /// `p2p_to_other`: n entries (this shape's processed vertices), each a
    /// processed vertex of `other`. Returns `n_original` entries, one per
    /// original vertex of this shape, each an original vertex of `other`
    /// (`n_to = other.n_original()`); dropped vertices take the image of
    /// their nearest kept vertex.
    pub fn map_to_original(
        &self,
        p2p_to_other: &[usize],
        other: &Shape,
    ) -> Result<VertexMap, VertexMapError> {
        fm_mesh::vertex_map::check_map(
            "map (processed ids)",
            p2p_to_other,
            self.n_vertices(),
            other.n_vertices(),
        )?;
        let to = self
            .processed_of_original
            .iter()
            .map(|&p| other.prep.original_ids[p2p_to_other[p]])
            .collect();
        VertexMap::with_sizes(
            "map (original ids)",
            to,
            self.n_original(),
            other.n_original(),
        )
    }

    /// A map given in original ids, on the processed meshes.
    ///
    /// `map_original`: `n_original` entries (one per original vertex of this
    /// shape), each an original vertex of `other`; `what` names it in
    /// errors. Returns n entries (this shape's processed vertices), each a
    /// processed vertex of `other` (targets that preprocessing dropped go to
    /// their nearest kept vertex).
    pub fn map_from_original(
        &self,
        map_original: &[usize],
        other: &Shape,
        what: &str,
    ) -> Result<VertexMap, VertexMapError> {
        fm_mesh::vertex_map::check_map(what, map_original, self.n_original(), other.n_original())?;
        let to = self
            .prep
            .original_ids
            .iter()
            .map(|&o| other.processed_of_original[map_original[o]])
            .collect();
        VertexMap::with_sizes(what, to, self.n_vertices(), other.n_vertices())
    }

    /// Vertex pairs `(a, b)` in original ids (a of this shape, b of `other`,
    /// e.g. ground truth or landmarks) in processed ids: a dropped vertex is
    /// represented by its nearest kept vertex. `what` names them in errors.
    pub fn pairs_to_processed(
        &self,
        pairs: &[(usize, usize)],
        other: &Shape,
        what: &str,
    ) -> Result<Vec<(usize, usize)>, SpectralError> {
        pairs
            .iter()
            .enumerate()
            .map(
                |(k, &(a, b))| match (self.processed_vertex(a), other.processed_vertex(b)) {
                    (Some(pa), Some(pb)) => Ok((pa, pb)),
                    (None, _) => Err(SpectralError::IndexOutOfRange {
                        what: format!("{what}: pair {k} ({a}, {b}), first vertex"),
                        index: a,
                        n_vertices: self.n_original(),
                    }),
                    (_, None) => Err(SpectralError::IndexOutOfRange {
                        what: format!("{what}: pair {k} ({a}, {b}), second vertex"),
                        index: b,
                        n_vertices: other.n_original(),
                    }),
                },
            )
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fm_mesh::primitives;

    #[test]
    fn quantities_are_computed_once_and_the_basis_grows() {
        let cotan = ShapeOptions {
            laplacian: LaplacianKind::Cotan,
            ..ShapeOptions::default()
        };
        let shape = Shape::new(primitives::uv_sphere(8, 12).unwrap(), &cotan).unwrap();
        assert!(shape.computed_basis().is_none());
        let small = shape.basis(6).unwrap();
        assert_eq!(small.k(), 6);
        // A smaller request returns the cached basis itself.
        assert!(Arc::ptr_eq(&shape.basis(4).unwrap(), &small));
        let large = shape.basis(12).unwrap();
        assert_eq!(large.k(), 12);
        assert!(Arc::ptr_eq(&shape.computed_basis().unwrap(), &large));
        // The grown basis spans the small one: the same eigenvalues.
        for j in 0..6 {
            assert!((small.eigenvalues[j] - large.eigenvalues[j]).abs() < 1e-8);
        }
        assert!(std::ptr::eq(
            shape.laplacian().unwrap(),
            shape.laplacian().unwrap()
        ));
        // Cotan shapes reuse their Laplacian as the metrics' stiffness;
        // intrinsic ones compute the cotan one apart.
        assert!(std::ptr::eq(shape.cotan(), shape.laplacian().unwrap()));
        let intrinsic = Shape::new(
            primitives::uv_sphere(8, 12).unwrap(),
            &ShapeOptions::default(),
        )
        .unwrap();
        assert_eq!(intrinsic.laplacian_kind(), LaplacianKind::Intrinsic);
        assert!(!std::ptr::eq(
            intrinsic.cotan(),
            intrinsic.laplacian().unwrap()
        ));
        assert_eq!(intrinsic.cotan().mass, shape.laplacian().unwrap().mass);
        assert!((shape.area() - 1.0).abs() < 1e-12);
        assert!(shape.basis(0).is_err());
        assert!(shape.basis(shape.n_vertices() + 1).is_err());
    }

    #[test]
    fn maps_round_trip_through_original_ids() {
        // A mesh with an unreferenced vertex (the last), dropped by
        // preprocessing and represented by its nearest kept vertex.
        let base = primitives::uv_sphere(4, 6).unwrap();
        let mut vertices = base.vertices().to_vec();
        let near = vertices[3];
        vertices.push([near[0] * 1.001, near[1], near[2]]);
        let mesh = TriMesh::new(vertices, base.faces().to_vec()).unwrap();
        let shape = Shape::new(mesh, &ShapeOptions::default()).unwrap();
        let n = shape.n_vertices();
        assert_eq!(shape.n_original(), n + 1);
        assert_eq!(shape.processed_vertex(n), Some(3));
        let identity: Vec<usize> = (0..n).collect();
        let original = shape.map_to_original(&identity, &shape).unwrap();
        assert_eq!((original.n_from(), original.n_to()), (n + 1, n + 1));
        assert_eq!(original[n], 3, "the dropped vertex maps as its stand-in");
        let back = shape
            .map_from_original(original.as_slice(), &shape, "map")
            .unwrap();
        assert_eq!(back.as_slice(), identity.as_slice());
        assert!(shape.map_to_original(&identity[1..], &shape).is_err());
        let pairs = shape
            .pairs_to_processed(&[(n, 0), (1, 2)], &shape, "pairs")
            .unwrap();
        assert_eq!(pairs, vec![(3, 0), (1, 2)]);
        assert!(shape
            .pairs_to_processed(&[(0, n + 1)], &shape, "pairs")
            .is_err());
    }
}
