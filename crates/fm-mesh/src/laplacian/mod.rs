//! Discrete Laplace-Beltrami operators: a stiffness matrix `W` (#V by #V,
//! symmetric positive semi-definite, rows summing to 0) and a lumped mass
//! `A` (#V diagonal). The generalized eigenproblem `W phi = lambda A phi`
//! gives the spectral basis (see `fm-spectral`).

mod cotan;
pub mod intrinsic;

pub use cotan::cotan_laplacian;

use crate::{MeshError, TriMesh};
use sprs::CsMat;

/// Which discretization to build.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub enum LaplacianKind {
    /// The cotangent Laplacian of the mesh as given.
    Cotan,
    /// The intrinsic-Delaunay "tufted" Laplacian of Sharp & Crane 2020 (robust
    /// on non-manifold and poorly triangulated meshes), mollified by 1e-5 of
    /// the mean edge length (the default: as accurate as cotan on clean
    /// meshes, and it keeps working on damaged ones; `docs/robustness.md`).
    #[default]
    Intrinsic,
}

impl LaplacianKind {
    /// The name used on the command line and in JSON (`cotan`, `intrinsic`).
    pub fn name(self) -> &'static str {
        match self {
            LaplacianKind::Cotan => "cotan",
            LaplacianKind::Intrinsic => "intrinsic",
        }
    }
}

impl std::str::FromStr for LaplacianKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "cotan" => Ok(LaplacianKind::Cotan),
            "intrinsic" | "robust" => Ok(LaplacianKind::Intrinsic),
            other => Err(format!(
                "unknown Laplacian '{other}' (expected 'cotan' or 'intrinsic')"
            )),
        }
    }
}

/// A stiffness / mass pair.
#[derive(Debug, Clone)]
pub struct Laplacian {
    /// `W`, #V by #V, CSC, symmetric positive semi-definite, rows sum to 0,
    /// `W_ij = -(cot a_ij + cot b_ij) / 2` on each edge ij.
    pub stiffness: CsMat<f64>,
    /// Diagonal of the lumped mass `A`, #V; sums to the surface area.
    pub mass: Vec<f64>,
    /// Which discretization this is.
    pub kind: LaplacianKind,
}

/// Build the Laplacian of `kind` for `mesh`.
pub fn laplacian(mesh: &TriMesh, kind: LaplacianKind) -> Result<Laplacian, MeshError> {
    match kind {
        LaplacianKind::Cotan => Ok(cotan_laplacian(mesh)),
        LaplacianKind::Intrinsic => {
            intrinsic::intrinsic_laplacian(mesh, intrinsic::DEFAULT_MOLLIFY_FACTOR)
        }
    }
}

/// Assemble a symmetric #V by #V CSC matrix from per-edge off-diagonal
/// weights `(i, j, w_ij)` (i != j, each undirected edge once or several times,
/// summed): `W_ij = W_ji = -w_ij`, `W_ii = sum_j w_ij`.
pub(crate) fn assemble_stiffness(
    n: usize,
    edge_weights: impl Iterator<Item = (usize, usize, f64)>,
) -> CsMat<f64> {
    let mut tri = sprs::TriMat::new((n, n));
    let mut diag = vec![0.0; n];
    for (i, j, w) in edge_weights {
        tri.add_triplet(i, j, -w);
        tri.add_triplet(j, i, -w);
        diag[i] += w;
        diag[j] += w;
    }
    for (i, d) in diag.into_iter().enumerate() {
        tri.add_triplet(i, i, d);
    }
    // to_csc sums duplicate triplets and sorts row indices.
    tri.to_csc()
}
