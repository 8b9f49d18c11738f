//! Initial pointwise maps, both directions (docs/algorithm.md section 6):
//!
//! - [`from_landmarks`]: the paper's default: a small (5 x 5) functional map
//!   fitted from whole-shape and landmark-localized WKS descriptors by
//!   descriptor preservation, Laplacian commutativity and descriptor
//!   commutativity (pyFM's `FunctionalMapping.fit`: its energy, its fixed
//!   first column and its L-BFGS-B stopping point, see [`FitSolver`]), then
//!   each pointwise map by the orthogonal-coupling nearest neighbour;
//! - [`from_wks`]: the same fit without landmarks, with a larger map;
//! - [`from_map`]: a user's map, the missing direction derived;
//! - [`gt_blur`]: for evaluation only, the ground truth through a k x k
//!   functional map.
//!
//! All vertex ids here are processed ids of the [`Shape`]s.

mod fit;

use crate::lbfgs::LbfgsOptions;
use crate::MatchError;
use fit::fit_fmap;
use fm_mesh::vertex_map::check_map;
use fm_spectral::basis::Basis;
use fm_spectral::knn::nearest_neighbors_3d;
use fm_spectral::maps::{fmap_from_p2p, p2p_from_fmap};
use fm_spectral::Shape;
use ndarray::Array2;
use std::sync::Arc;

/// Pointwise maps in both directions between S1 (source) and S2 (target).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InitialMaps {
    /// n1 entries: for each vertex of S1, its vertex on S2.
    pub p2p_12: Vec<usize>,
    /// n2 entries: for each vertex of S2, its vertex on S1.
    pub p2p_21: Vec<usize>,
}

/// Which spectral descriptor the fits use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DescriptorKind {
    /// Wave kernel signature (pyFM's `auto_WKS`, scaled).
    Wks,
    /// Heat kernel signature (pyFM's `auto_HKS`, scaled).
    Hks,
}

/// The descriptor-based functional-map fit (pyFM `FunctionalMapping`:
/// `preprocess` then `fit`). The energy, for C (k x k), is
///
/// `w_descr/2 ||C D1 - D2||^2 + w_lap/2 sum_ij C_ij^2 (mu1_j - mu2_i)^2 / Z + w_dcomm/2 sum_d ||C O1_d - O2_d C||^2`,
///
/// with D the projected descriptors (k x p; each descriptor first divided by
/// its area-weighted L2 norm), mu the eigenvalues, Z the sum of the squared
/// eigenvalue differences, O_d = Phi^T A diag(d) Phi the multiplication
/// operator of descriptor d in the basis. As in pyFM, the first column of C
/// is not a variable: `C[:, 0] = (s sqrt(area_2 / area_1), 0, .., 0)` with
/// `s = sign(phi1_0(0) phi2_0(0))`, the constant function to the constant
/// function (with the basis' own signs).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FitOptions {
    /// Size k of the fitted map (k x k).
    pub fmap_size: usize,
    /// Number of eigenpairs the descriptors are computed from; `None` uses
    /// `fmap_size`, as pyFM does (its descriptors use the first k1 pairs).
    pub descriptor_k: Option<usize>,
    /// WKS or HKS.
    pub descriptor: DescriptorKind,
    /// Scales (energies / times) per descriptor family.
    pub n_descr: usize,
    /// Keep every `subsample_step`-th descriptor column.
    pub subsample_step: usize,
    /// Weight of descriptor preservation.
    pub w_descr: f64,
    /// Weight of Laplacian commutativity.
    pub w_lap: f64,
    /// Weight of descriptor-operator commutativity.
    pub w_dcomm: f64,
    /// Weight of orientation-operator commutativity (Ren et al. 2018; pyFM's
    /// `w_orient`): `w_orient/2 sum_d ||C O1_d - s O2_d C||^2` with the
    /// orientation operators of the descriptors
    /// (`fm_spectral::orientation`); 0 (the paper's init) is off.
    #[serde(default)]
    pub w_orient: f64,
    /// `s = -1`: fit an orientation-reversing map (pyFM's `orient_reversing`).
    #[serde(default)]
    pub orient_reversing: bool,
    /// How the energy is minimized.
    pub solver: FitSolver,
}

/// The minimizer of the [`FitOptions`] energy.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FitSolver {
    /// pyFM's: L-BFGS-B (no bounds) from C = 0 but its fixed first column,
    /// stopped by scipy's default tests (`LbfgsOptions::default()`). Those
    /// stop short of the minimizer (|C - C*| ~ 1e-5), which moves ~0.1% of
    /// the vertices of the pointwise maps; this reproduces the reference's
    /// initial maps.
    Lbfgs(LbfgsOptions),
    /// The exact minimizer of the same (convex quadratic) energy, first
    /// column fixed too: no tolerance to choose, independent of the start.
    Exact,
}

impl Default for FitSolver {
    fn default() -> Self {
        FitSolver::Lbfgs(LbfgsOptions::default())
    }
}

/// Options of [`from_landmarks`]; the defaults are the reference's
/// initialization (WKS + landmark WKS, n_descr 100, subsample_step 5,
/// w_descr 1, w_lap 1e-2, w_dcomm 1e-1, a 5 x 5 map, pyFM's L-BFGS-B).
/// With shapes built on the intrinsic-Delaunay Laplacian (as the reference's
/// `process(intrinsic=True)`), the maps equal the reference's initial maps on
/// the shared FAUST_r and lion -> cat pairs; on the cotan Laplacian they
/// differ on 0.1-0.2% of the FAUST_r vertices and much more on TOSCA and
/// lion -> cat, where the 5 x 5 fit is ill-conditioned.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LandmarkInitOptions {
    /// The fit.
    pub fit: FitOptions,
    /// Fewer distinct landmark pairs than this is an error. Three is the
    /// least that can fix the orientation of a symmetric shape.
    pub min_landmarks: usize,
}

impl Default for LandmarkInitOptions {
    fn default() -> Self {
        LandmarkInitOptions {
            fit: FitOptions {
                fmap_size: 5,
                descriptor_k: None,
                descriptor: DescriptorKind::Wks,
                n_descr: 100,
                subsample_step: 5,
                w_descr: 1.0,
                w_lap: 1e-2,
                w_dcomm: 1e-1,
                w_orient: 0.0,
                orient_reversing: false,
                solver: FitSolver::default(),
            },
            min_landmarks: 3,
        }
    }
}

/// Options of [`from_wks`]: pyFM's example fit (a 35 x 35 map; WKS,
/// n_descr 100, subsample_step 5, w_descr 1, w_lap 1e-2, w_dcomm 1e-1).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WksInitOptions {
    /// The fit.
    pub fit: FitOptions,
}

impl Default for WksInitOptions {
    fn default() -> Self {
        WksInitOptions {
            fit: FitOptions {
                fmap_size: 35,
                ..LandmarkInitOptions::default().fit
            },
        }
    }
}

/// The initial maps from landmark pairs.
///
/// `landmarks`: `(S1 vertex, S2 vertex)` pairs, processed ids. Fits C_12
/// (k x k) from S1's descriptors to S2's, `p2p_21 = NN(Phi_1 C_12^T, Phi_2)`
/// (n2 entries), and symmetrically C_21 with the roles swapped for
/// `p2p_12` (n1 entries).
///
/// Errors: fewer than `opts.min_landmarks` distinct pairs, a vertex id out
/// of range (naming the pair), a map size above a basis size.
pub fn from_landmarks(
    shape_1: &Shape,
    shape_2: &Shape,
    landmarks: &[(usize, usize)],
    opts: &LandmarkInitOptions,
) -> Result<InitialMaps, MatchError> {
    check_landmarks(
        landmarks,
        shape_1.n_vertices(),
        shape_2.n_vertices(),
        opts.min_landmarks,
    )?;
    // Keep the user's order (the descriptor columns follow it), without repeats.
    let mut seen = std::collections::HashSet::new();
    let ordered: Vec<(usize, usize)> = landmarks
        .iter()
        .copied()
        .filter(|p| seen.insert(*p))
        .collect();
    let l1: Vec<usize> = ordered.iter().map(|p| p.0).collect();
    let l2: Vec<usize> = ordered.iter().map(|p| p.1).collect();
    let (c_12, c_21) = rayon::join(
        || fit_fmap(shape_1, shape_2, Some((&l1, &l2)), &opts.fit),
        || fit_fmap(shape_2, shape_1, Some((&l2, &l1)), &opts.fit),
    );
    maps_from_fmaps(shape_1, shape_2, &c_12?, &c_21?)
}

/// Check landmark pair number `pair`, `(S1 vertex, S2 vertex)`, against
/// shapes of `n_1` and `n_2` vertices (an id out of range names the pair).
pub(crate) fn check_landmark_pair(
    pair: usize,
    (v1, v2): (usize, usize),
    n_1: usize,
    n_2: usize,
) -> Result<(), MatchError> {
    for (shape, vertex, n_vertices) in [("source", v1, n_1), ("target", v2, n_2)] {
        if vertex >= n_vertices {
            return Err(MatchError::LandmarkOutOfRange {
                pair,
                shape,
                vertex,
                n_vertices,
            });
        }
    }
    Ok(())
}

/// Check landmark pairs `(S1 vertex, S2 vertex)` against shapes of `n_1`
/// and `n_2` vertices (an id out of range names the pair), and that at
/// least `min_landmarks` (and 1) of them are distinct.
pub fn check_landmarks(
    landmarks: &[(usize, usize)],
    n_1: usize,
    n_2: usize,
    min_landmarks: usize,
) -> Result<(), MatchError> {
    for (pair, &landmark) in landmarks.iter().enumerate() {
        check_landmark_pair(pair, landmark, n_1, n_2)?;
    }
    let mut distinct = landmarks.to_vec();
    distinct.sort_unstable();
    distinct.dedup();
    let needed = min_landmarks.max(1);
    if distinct.len() < needed {
        return Err(MatchError::TooFewLandmarks {
            given: distinct.len(),
            needed,
        });
    }
    Ok(())
}

/// The initial maps from whole-shape descriptors only (no landmarks): the
/// fit of [`from_landmarks`] with a larger map. Weak on non-isometric pairs
/// (the seed's Table 5).
pub fn from_wks(
    shape_1: &Shape,
    shape_2: &Shape,
    opts: &WksInitOptions,
) -> Result<InitialMaps, MatchError> {
    let (c_12, c_21) = rayon::join(
        || fit_fmap(shape_1, shape_2, None, &opts.fit),
        || fit_fmap(shape_2, shape_1, None, &opts.fit),
    );
    maps_from_fmaps(shape_1, shape_2, &c_12?, &c_21?)
}

/// How [`from_map`] derives a direction the user did not give.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DeriveMissing {
    /// Nearest image in 3-D: for a missing `p2p_21`, each vertex j of S2
    /// takes the vertex i of S1 whose image `X_2[p2p_12[i]]` is nearest to
    /// `X_2[j]` (the exact inverse where the given map is onto; ties to the
    /// smallest i).
    NearestImage,
    /// Spectral: from the k x k functional map of the given map, the
    /// bijectivity nearest neighbour: for a missing `p2p_21`,
    /// `C_21 = Phi_1^T A_1 Pi_12 Phi_2` and `p2p_21 = NN(Phi_1 C_21, Phi_2)`.
    Spectral { k: usize },
}

/// The initial maps from a user's map in one or both directions.
///
/// `p2p_12`: n1 entries (vertex of S2 for each vertex of S1); `p2p_21`: n2
/// entries (vertex of S1 for each vertex of S2); processed ids. A missing
/// direction is derived from the other as `derive` says.
///
/// Errors: neither map given, a wrong length or an id out of range (naming
/// the map and the entry), a spectral k above a basis size.
pub fn from_map(
    shape_1: &Shape,
    shape_2: &Shape,
    p2p_12: Option<&[usize]>,
    p2p_21: Option<&[usize]>,
    derive: DeriveMissing,
) -> Result<InitialMaps, MatchError> {
    let (n1, n2) = (shape_1.n_vertices(), shape_2.n_vertices());
    if let Some(m) = p2p_12 {
        check_map("p2p_12 (source to target)", m, n1, n2)?;
    }
    if let Some(m) = p2p_21 {
        check_map("p2p_21 (target to source)", m, n2, n1)?;
    }
    match (p2p_12, p2p_21) {
        (Some(a), Some(b)) => Ok(InitialMaps {
            p2p_12: a.to_vec(),
            p2p_21: b.to_vec(),
        }),
        (Some(a), None) => Ok(InitialMaps {
            p2p_21: derive_inverse(shape_1, shape_2, a, derive)?,
            p2p_12: a.to_vec(),
        }),
        (None, Some(b)) => Ok(InitialMaps {
            p2p_12: derive_inverse(shape_2, shape_1, b, derive)?,
            p2p_21: b.to_vec(),
        }),
        (None, None) => Err(MatchError::InvalidArgument(
            "from_map: give at least one of p2p_12 and p2p_21".into(),
        )),
    }
}

/// The ground truth blurred through a k x k functional map (evaluation
/// only, the reference's "gt-blur-k").
///
/// `gt_p2p_12`: n1 entries; `gt_p2p_21`: n2 entries (processed ids); at least
/// one. `C_12` from `gt_p2p_21` gives `p2p_21 = NN(Phi_1 C_12^T, Phi_2)`,
/// `C_21` from `gt_p2p_12` gives `p2p_12`; a missing direction uses the
/// transpose of the other's functional map.
pub fn gt_blur(
    shape_1: &Shape,
    shape_2: &Shape,
    gt_p2p_12: Option<&[usize]>,
    gt_p2p_21: Option<&[usize]>,
    k: usize,
) -> Result<InitialMaps, MatchError> {
    let (n1, n2) = (shape_1.n_vertices(), shape_2.n_vertices());
    let (basis_1, basis_2) = bases(shape_1, shape_2, k)?;
    let phi_1 = basis_1.truncated(k)?;
    let phi_2 = basis_2.truncated(k)?;
    let c_12 = match gt_p2p_21 {
        Some(m) => {
            check_map("gt_p2p_21", m, n2, n1)?;
            Some(fmap_from_p2p(m, phi_1, phi_2, shape_2.mass()?)?)
        }
        None => None,
    };
    let c_21 = match gt_p2p_12 {
        Some(m) => {
            check_map("gt_p2p_12", m, n1, n2)?;
            Some(fmap_from_p2p(m, phi_2, phi_1, shape_1.mass()?)?)
        }
        None => None,
    };
    let (c_12, c_21) = match (c_12, c_21) {
        (Some(a), Some(b)) => (a, b),
        (Some(a), None) => {
            let b = a.t().to_owned();
            (a, b)
        }
        (None, Some(b)) => (b.t().to_owned(), b),
        (None, None) => {
            return Err(MatchError::InvalidArgument(
                "gt_blur: give at least one ground-truth direction".into(),
            ))
        }
    };
    maps_from_fmaps(shape_1, shape_2, &c_12, &c_21)
}

/// The bases of both shapes with at least `k` functions each (computed on
/// first use, see [`Shape::basis`]). Errors: `k == 0`, or `k` above a vertex
/// count (no basis is that large).
pub(crate) fn bases(
    shape_1: &Shape,
    shape_2: &Shape,
    k: usize,
) -> Result<(Arc<Basis>, Arc<Basis>), MatchError> {
    if k == 0 {
        return Err(MatchError::InvalidArgument(
            "the functional map size k must be at least 1".into(),
        ));
    }
    for (shape, which) in [(shape_1, " of the source"), (shape_2, " of the target")] {
        if k > shape.n_vertices() {
            return Err(MatchError::BasisTooSmall {
                k,
                basis_k: shape.n_vertices(),
                which: which.into(),
            });
        }
    }
    Ok((shape_1.basis(k)?, shape_2.basis(k)?))
}

/// `p2p_21` from C_12 and `p2p_12` from C_21, both by the orthogonal-coupling
/// nearest neighbour.
fn maps_from_fmaps(
    shape_1: &Shape,
    shape_2: &Shape,
    c_12: &Array2<f64>,
    c_21: &Array2<f64>,
) -> Result<InitialMaps, MatchError> {
    let k = c_12.nrows().max(c_12.ncols());
    let (basis_1, basis_2) = bases(shape_1, shape_2, k)?;
    let phi_1 = basis_1.vectors.view();
    let phi_2 = basis_2.vectors.view();
    let (p2p_21, p2p_12) = rayon::join(
        || p2p_from_fmap(c_12.view(), phi_1, phi_2),
        || p2p_from_fmap(c_21.view(), phi_2, phi_1),
    );
    Ok(InitialMaps {
        p2p_12: p2p_12?,
        p2p_21: p2p_21?,
    })
}

/// From `p2p_12` (n1 entries, vertices of S2), a map `p2p_21` (n2 entries,
/// vertices of S1) as `derive` says. Callers with the other direction pass
/// the shapes swapped.
fn derive_inverse(
    shape_1: &Shape,
    shape_2: &Shape,
    p2p_12: &[usize],
    derive: DeriveMissing,
) -> Result<Vec<usize>, MatchError> {
    match derive {
        DeriveMissing::NearestImage => {
            let x_2 = shape_2.mesh().vertices();
            let images: Vec<[f64; 3]> = p2p_12.iter().map(|&j| x_2[j]).collect();
            Ok(nearest_neighbors_3d(&images, x_2)?)
        }
        DeriveMissing::Spectral { k } => {
            let (basis_1, basis_2) = bases(shape_1, shape_2, k)?;
            let phi_1 = basis_1.truncated(k)?;
            let phi_2 = basis_2.truncated(k)?;
            // C_21 = Phi_1^T A_1 Pi_12 Phi_2 (k x k) transfers functions from
            // S2 to S1; p2p_21 = NN(Phi_1 C_21, Phi_2) = p2p_from_fmap(C_21^T).
            let c_21 = fmap_from_p2p(p2p_12, phi_2, phi_1, shape_1.mass()?)?;
            Ok(p2p_from_fmap(c_21.t(), phi_1, phi_2)?)
        }
    }
}
