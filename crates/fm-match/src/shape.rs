//! A shape ready for matching: the user's mesh, its recorded preprocessing
//! (coincident vertices welded, collapsed and duplicate faces, unreferenced
//! vertices and other components dropped, centered, unit area), its Laplacian and
//! its spectral basis, computed once and shared by every initialization and
//! solver run.
//!
//! Everything downstream works on *processed* vertex ids; [`Shape`] converts
//! maps and vertex ids between those and the user's original ids.

use crate::MatchError;
use fm_mesh::preprocess::{preprocess, PreprocessOptions, Preprocessed};
use fm_mesh::{laplacian, Laplacian, LaplacianKind, TriMesh};
use fm_spectral::basis::Basis;
use fm_spectral::eigen::{eigen_basis, EigenOptions};
use ndarray::ArrayView2;
use std::time::Instant;

/// How to build a [`Shape`].
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeOptions {
    /// Intrinsic-Delaunay (default: robust on damaged and poorly
    /// triangulated meshes, see `docs/robustness.md`) or cotangent Laplacian.
    pub laplacian: LaplacianKind,
    /// Size K of the spectral basis (default 200, as the reference). Every
    /// k of a solver schedule must be <= K.
    pub n_eigen: usize,
    /// The clean-up before anything is computed (default: drop unreferenced
    /// vertices, center, scale to unit area).
    pub preprocess: PreprocessOptions,
    /// Eigensolver parameters.
    pub eigen: EigenOptions,
}

impl Default for ShapeOptions {
    fn default() -> Self {
        ShapeOptions {
            laplacian: LaplacianKind::Intrinsic,
            n_eigen: 200,
            preprocess: PreprocessOptions::default(),
            eigen: EigenOptions::default(),
        }
    }
}

/// Wall seconds of each stage of [`Shape::new`].
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct ShapeTimings {
    pub preprocess: f64,
    pub laplacian: f64,
    pub basis: f64,
}

/// A mesh with everything matching needs, computed once.
#[derive(Debug, Clone)]
pub struct Shape {
    /// The mesh as the user gave it (original vertex ids).
    pub original: TriMesh,
    /// The processed mesh (`prep.mesh`, n vertices) and the record mapping
    /// it back to `original`.
    pub prep: Preprocessed,
    /// Stiffness W (n x n) and lumped mass A (n) of the processed mesh.
    pub laplacian: Laplacian,
    /// The first K eigenpairs of `W phi = lambda A phi`, Phi n x K,
    /// A-orthonormal.
    pub basis: Basis,
    /// Seconds spent in each stage.
    pub timings: ShapeTimings,
    /// `n_original` entries: the processed vertex standing for each original
    /// vertex (itself if kept, else the nearest kept one).
    nearest_processed: Vec<usize>,
}

impl Shape {
    /// Preprocess `mesh`, build its Laplacian and a basis of `opts.n_eigen`
    /// functions.
    ///
    /// Errors: a degenerate mesh (zero area), a basis size of 0 or larger
    /// than the processed mesh's vertex count, eigensolver failures.
    pub fn new(mesh: TriMesh, opts: &ShapeOptions) -> Result<Shape, MatchError> {
        let t0 = Instant::now();
        let prep = preprocess(&mesh, &opts.preprocess)?;
        let nearest_processed = prep.original_to_processed_nearest(&mesh)?;
        let t1 = Instant::now();
        let n = prep.mesh.n_vertices();
        if opts.n_eigen == 0 {
            return Err(MatchError::InvalidArgument(
                "the basis size K (n_eigen) must be at least 1".into(),
            ));
        }
        if opts.n_eigen > n {
            return Err(MatchError::InvalidArgument(format!(
                "a basis of K={} functions was asked for but the mesh has only n={n} vertices \
                 (after preprocessing); K must be <= n, so lower -k/--n-eigen",
                opts.n_eigen
            )));
        }
        let lap = laplacian(&prep.mesh, opts.laplacian)?;
        let t2 = Instant::now();
        let basis = eigen_basis(&lap, opts.n_eigen, &opts.eigen)?;
        let t3 = Instant::now();
        Ok(Shape {
            original: mesh,
            prep,
            laplacian: lap,
            basis,
            timings: ShapeTimings {
                preprocess: (t1 - t0).as_secs_f64(),
                laplacian: (t2 - t1).as_secs_f64(),
                basis: (t3 - t2).as_secs_f64(),
            },
            nearest_processed,
        })
    }

    /// The processed mesh (n vertices): centered, unit area.
    pub fn mesh(&self) -> &TriMesh {
        &self.prep.mesh
    }

    /// Number of vertices n of the processed mesh.
    pub fn n_vertices(&self) -> usize {
        self.prep.mesh.n_vertices()
    }

    /// Number of vertices of the user's original mesh.
    pub fn n_original(&self) -> usize {
        self.original.n_vertices()
    }

    /// Processed vertex positions X, n x 3.
    pub fn points(&self) -> ArrayView2<'_, f64> {
        self.prep.mesh.vertex_view()
    }

    /// Lumped mass A, n entries (sum 1 after unit-area scaling).
    pub fn mass(&self) -> &[f64] {
        &self.laplacian.mass
    }

    /// The basis size K.
    pub fn basis_size(&self) -> usize {
        self.basis.k()
    }

    /// n entries: the original vertex id of each processed vertex.
    pub fn original_ids(&self) -> &[usize] {
        &self.prep.original_ids
    }

    /// `n_original` entries: for each original vertex, the processed vertex
    /// that stands for it (itself if kept, else the nearest kept vertex).
    pub fn processed_of_original(&self) -> &[usize] {
        &self.nearest_processed
    }

    /// The processed id standing for original vertex `original` (see
    /// [`Shape::processed_of_original`]); `None` if out of range.
    pub fn processed_vertex(&self, original: usize) -> Option<usize> {
        self.nearest_processed.get(original).copied()
    }

    /// Express a map computed on processed meshes in original ids.
    ///
    /// `p2p_to_other`: n entries (this shape's processed vertices), each a
    /// processed vertex of `other`. Returns `n_original` entries, one per
    /// original vertex of this shape, each an original vertex id of
    /// `other`; dropped vertices take the image of their nearest kept vertex.
    pub fn map_to_original(
        &self,
        p2p_to_other: &[usize],
        other: &Shape,
    ) -> Result<Vec<usize>, MatchError> {
        check_map("map", p2p_to_other, self.n_vertices(), other.n_vertices())?;
        Ok(self
            .nearest_processed
            .iter()
            .map(|&p| other.prep.original_ids[p2p_to_other[p]])
            .collect())
    }

    /// Express a map given in original ids on the processed meshes.
    ///
    /// `map_original`: `n_original` entries (one per original vertex of this
    /// shape), each an original vertex id of `other`. Returns n entries (this
    /// shape's processed vertices), each a processed vertex of `other`
    /// (targets that preprocessing dropped go to their nearest kept vertex).
    /// `what` names the map in errors.
    pub fn map_from_original(
        &self,
        map_original: &[usize],
        other: &Shape,
        what: &str,
    ) -> Result<Vec<usize>, MatchError> {
        check_map(what, map_original, self.n_original(), other.n_original())?;
        Ok(self
            .prep
            .original_ids
            .iter()
            .map(|&o| other.nearest_processed[map_original[o]])
            .collect())
    }
}

/// Check that `map` has `n_domain` entries, each `< n_image`.
pub(crate) fn check_map(
    what: &str,
    map: &[usize],
    n_domain: usize,
    n_image: usize,
) -> Result<(), MatchError> {
    if map.len() != n_domain {
        return Err(MatchError::MapLength {
            what: what.to_string(),
            len: map.len(),
            expected: n_domain,
        });
    }
    if let Some((position, &index)) = map.iter().enumerate().find(|(_, &v)| v >= n_image) {
        return Err(MatchError::MapIndexOutOfRange {
            what: what.to_string(),
            position,
            index,
            n_vertices: n_image,
        });
    }
    Ok(())
}
