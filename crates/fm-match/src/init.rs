//! Initial pointwise maps, both directions (ALGORITHM.md section 6):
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

use crate::lbfgs::{self, LbfgsOptions};
use crate::shape::{check_map, Shape};
use crate::MatchError;
use faer::linalg::solvers::Solve;
use fm_spectral::descriptors::{hks_auto, hks_landmarks_auto, wks_auto, wks_landmarks_auto};
use fm_spectral::knn::nearest_neighbors_3d;
use fm_spectral::maps::{fmap_from_p2p, p2p_from_fmap};
use fm_spectral::orientation::{orientation_operators, outward_sign};
use ndarray::{s, Array2, ArrayView2, Axis};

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
    for (pair, &(v1, v2)) in landmarks.iter().enumerate() {
        for (shape, vertex, n_vertices) in [
            ("source", v1, shape_1.n_vertices()),
            ("target", v2, shape_2.n_vertices()),
        ] {
            if vertex >= n_vertices {
                return Err(MatchError::LandmarkOutOfRange {
                    pair,
                    shape,
                    vertex,
                    n_vertices,
                });
            }
        }
    }
    let mut distinct = landmarks.to_vec();
    distinct.sort_unstable();
    distinct.dedup();
    let needed = opts.min_landmarks.max(1);
    if distinct.len() < needed {
        return Err(MatchError::TooFewLandmarks {
            given: distinct.len(),
            needed,
        });
    }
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
/// `gt_p2p_21`: n2 entries; `gt_p2p_12`: n1 entries (processed ids); at least
/// one. `C_12` from `gt_p2p_21` gives `p2p_21 = NN(Phi_1 C_12^T, Phi_2)`,
/// `C_21` from `gt_p2p_12` gives `p2p_12`; a missing direction uses the
/// transpose of the other's functional map.
pub fn gt_blur(
    shape_1: &Shape,
    shape_2: &Shape,
    gt_p2p_21: Option<&[usize]>,
    gt_p2p_12: Option<&[usize]>,
    k: usize,
) -> Result<InitialMaps, MatchError> {
    let (n1, n2) = (shape_1.n_vertices(), shape_2.n_vertices());
    check_k(shape_1, shape_2, k)?;
    let phi_1 = shape_1.basis.truncated(k)?;
    let phi_2 = shape_2.basis.truncated(k)?;
    let c_12 = match gt_p2p_21 {
        Some(m) => {
            check_map("gt_p2p_21", m, n2, n1)?;
            Some(fmap_from_p2p(m, phi_1, phi_2, shape_2.mass())?)
        }
        None => None,
    };
    let c_21 = match gt_p2p_12 {
        Some(m) => {
            check_map("gt_p2p_12", m, n1, n2)?;
            Some(fmap_from_p2p(m, phi_2, phi_1, shape_1.mass())?)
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

fn check_k(shape_1: &Shape, shape_2: &Shape, k: usize) -> Result<(), MatchError> {
    if k == 0 {
        return Err(MatchError::InvalidArgument(
            "the functional map size k must be at least 1".into(),
        ));
    }
    for (shape, which) in [(shape_1, " of the source"), (shape_2, " of the target")] {
        if k > shape.basis_size() {
            return Err(MatchError::BasisTooSmall {
                k,
                basis_k: shape.basis_size(),
                which: which.into(),
            });
        }
    }
    Ok(())
}

/// `p2p_21` from C_12 and `p2p_12` from C_21, both by the orthogonal-coupling
/// nearest neighbour.
fn maps_from_fmaps(
    shape_1: &Shape,
    shape_2: &Shape,
    c_12: &Array2<f64>,
    c_21: &Array2<f64>,
) -> Result<InitialMaps, MatchError> {
    let phi_1 = shape_1.basis.vectors.view();
    let phi_2 = shape_2.basis.vectors.view();
    let (p2p_21, p2p_12) = rayon::join(
        || p2p_from_fmap(c_12.view(), phi_1, phi_2),
        || p2p_from_fmap(c_21.view(), phi_2, phi_1),
    );
    Ok(InitialMaps {
        p2p_12: p2p_12?,
        p2p_21: p2p_21?,
    })
}

/// From `p2p_ab` (n_a entries into b), a map `p2p_ba` (n_b entries into a).
fn derive_inverse(
    shape_a: &Shape,
    shape_b: &Shape,
    p2p_ab: &[usize],
    derive: DeriveMissing,
) -> Result<Vec<usize>, MatchError> {
    match derive {
        DeriveMissing::NearestImage => {
            let x_b = shape_b.mesh().vertices();
            let images: Vec<[f64; 3]> = p2p_ab.iter().map(|&j| x_b[j]).collect();
            Ok(nearest_neighbors_3d(&images, x_b)?)
        }
        DeriveMissing::Spectral { k } => {
            check_k(shape_a, shape_b, k)?;
            let phi_a = shape_a.basis.truncated(k)?;
            let phi_b = shape_b.basis.truncated(k)?;
            // C_ab = Phi_a^T A_a Pi_ab Phi_b (k x k) transfers functions from
            // b to a; p2p_ba = NN(Phi_a C_ab, Phi_b) = p2p_from_fmap(C_ab^T).
            let c_ab = fmap_from_p2p(p2p_ab, phi_b, phi_a, shape_a.mass())?;
            Ok(p2p_from_fmap(c_ab.t(), phi_a, phi_b)?)
        }
    }
}

/// The descriptors of one shape for the fit (n x p, before normalization):
/// whole-shape, then one group per landmark, pyFM's column order.
fn shape_descriptors(
    shape: &Shape,
    landmarks: Option<&[usize]>,
    fit: &FitOptions,
    descriptor_k: usize,
) -> Result<Array2<f64>, MatchError> {
    let evals = shape.basis.eigenvalues_truncated(descriptor_k)?;
    let vecs = shape.basis.truncated(descriptor_k)?;
    let whole = match fit.descriptor {
        DescriptorKind::Wks => wks_auto(evals, vecs, fit.n_descr)?,
        DescriptorKind::Hks => hks_auto(evals, vecs, fit.n_descr)?,
    };
    let all = match landmarks {
        None => whole,
        Some(l) => {
            let local = match fit.descriptor {
                DescriptorKind::Wks => wks_landmarks_auto(evals, vecs, l, fit.n_descr)?,
                DescriptorKind::Hks => hks_landmarks_auto(evals, vecs, l, fit.n_descr)?,
            };
            ndarray::concatenate(Axis(1), &[whole.view(), local.view()])
                .expect("both descriptor blocks have n rows")
        }
    };
    let step = fit.subsample_step.max(1);
    let keep: Vec<usize> = (0..all.ncols()).step_by(step).collect();
    Ok(all.select(Axis(1), &keep))
}

/// Divide each column by its area-weighted L2 norm `sqrt(sum_x A_x d(x)^2)`;
/// columns that vanish on either shape are dropped from both.
fn normalize_descriptor_pair(
    d1: Array2<f64>,
    mass_1: &[f64],
    d2: Array2<f64>,
    mass_2: &[f64],
) -> (Array2<f64>, Array2<f64>) {
    let norms = |d: &Array2<f64>, mass: &[f64]| -> Vec<f64> {
        d.columns()
            .into_iter()
            .map(|c| {
                c.iter()
                    .zip(mass)
                    .map(|(v, a)| a * v * v)
                    .sum::<f64>()
                    .sqrt()
            })
            .collect()
    };
    let (n1, n2) = (norms(&d1, mass_1), norms(&d2, mass_2));
    let keep: Vec<usize> = (0..d1.ncols())
        .filter(|&c| n1[c] > 1e-300 && n2[c] > 1e-300 && n1[c].is_finite() && n2[c].is_finite())
        .collect();
    let scale = |d: Array2<f64>, norms: &[f64]| -> Array2<f64> {
        let mut out = d.select(Axis(1), &keep);
        for (mut col, &c) in out.columns_mut().into_iter().zip(&keep) {
            col /= norms[c];
        }
        out
    };
    (scale(d1, &n1), scale(d2, &n2))
}

/// `Phi^T A diag(d) Phi` (k x k) for one descriptor column `d`.
fn multiplication_operator(
    phi: ArrayView2<'_, f64>,
    mass: &[f64],
    d: ArrayView2<'_, f64>,
) -> Array2<f64> {
    let mut weighted = phi.to_owned();
    for ((mut row, &a), &v) in weighted.rows_mut().into_iter().zip(mass).zip(d.iter()) {
        row *= a * v;
    }
    phi.t().dot(&weighted)
}

/// The energy of [`FitOptions`] for C_12 (k x k), with pyFM's constraint on
/// its first column (the constant functions correspond: `C[:, 0] =
/// (c0, 0, .., 0)`, fixed).
struct FitProblem {
    k: usize,
    w_descr: f64,
    w_lap: f64,
    w_dcomm: f64,
    /// Projected descriptors of S1 (k x p).
    d1: Array2<f64>,
    /// Projected descriptors of S2 (k x p).
    d2: Array2<f64>,
    /// Normalized squared eigenvalue differences, `[i, j] = (mu1_j - mu2_i)^2 / Z`.
    ev_sqdiff: Array2<f64>,
    /// `(O1_d, O2_d)` per descriptor, k x k each.
    ops: Vec<(Array2<f64>, Array2<f64>)>,
    /// Weight of the orientation commutativity.
    w_orient: f64,
    /// `(O1_d, s O2_d)`: orientation operators per descriptor, the sign of
    /// the requested orientation folded into the S2 one.
    orient_ops: Vec<(Array2<f64>, Array2<f64>)>,
    /// `C[0, 0]`: `sign(phi1_0(0) phi2_0(0)) sqrt(area_2 / area_1)`, pyFM's
    /// map of the constant function whatever the signs of the first
    /// eigenvectors.
    c00: f64,
}

impl FitProblem {
    /// The start of the optimization and the value of the fixed column:
    /// zeros but `C[0, 0] = c00` (pyFM's `get_x0(optinit="zeros")`).
    fn x0(&self) -> Array2<f64> {
        let mut c = Array2::<f64>::zeros((self.k, self.k));
        c[[0, 0]] = self.c00;
        c
    }

    /// The energy at C and its gradient with the first column zeroed
    /// (pyFM's `energy_func_std` and `grad_energy_std`, term by term, so
    /// that the relative-decrease stopping test sees the same values).
    fn energy_and_gradient(&self, c: ArrayView2<'_, f64>) -> (f64, Array2<f64>) {
        let mut energy = 0.0;
        let mut grad = Array2::<f64>::zeros((self.k, self.k));
        if self.w_descr > 0.0 {
            let residual = c.dot(&self.d1) - &self.d2;
            energy += self.w_descr * 0.5 * residual.iter().map(|v| v * v).sum::<f64>();
            grad.scaled_add(self.w_descr, &residual.dot(&self.d1.t()));
        }
        if self.w_lap > 0.0 {
            let weighted = &c * &self.ev_sqdiff;
            energy += self.w_lap * 0.5 * (&weighted * &c).sum();
            grad.scaled_add(self.w_lap, &weighted);
        }
        for (w, ops) in [(self.w_dcomm, &self.ops), (self.w_orient, &self.orient_ops)] {
            if w > 0.0 {
                let mut comm = 0.0;
                for (o1, o2) in ops {
                    // R = O2 C - C O1; E = |R|^2 / 2; dE/dC = O2^T R - R O1^T.
                    let r = o2.dot(&c) - c.dot(o1);
                    comm += 0.5 * r.iter().map(|v| v * v).sum::<f64>();
                    grad.scaled_add(w, &(o2.t().dot(&r) - r.dot(&o1.t())));
                }
                energy += w * comm;
            }
        }
        grad.column_mut(0).fill(0.0);
        (energy, grad)
    }

    /// pyFM's solver: L-BFGS(-B, without bounds) from [`FitProblem::x0`].
    fn solve_lbfgs(&self, opts: &LbfgsOptions) -> Result<Array2<f64>, MatchError> {
        let k = self.k;
        let x0 = self.x0();
        let fg = |x: &[f64], g: &mut [f64]| {
            let c = ArrayView2::from_shape((k, k), x).expect("k x k row-major");
            let (e, grad) = self.energy_and_gradient(c);
            g.copy_from_slice(grad.as_slice().expect("a fresh array is contiguous"));
            e
        };
        let result = lbfgs::minimize(fg, x0.as_slice().expect("contiguous"), opts);
        if result.x.iter().any(|v| !v.is_finite()) || !result.f.is_finite() {
            return Err(MatchError::Spectral(fm_spectral::SpectralError::Numerical(
                "the initial functional-map fit diverged (degenerate descriptors?)".into(),
            )));
        }
        Ok(Array2::from_shape_vec((k, k), result.x).expect("k^2 values"))
    }

    /// The linear part of the gradient, `G(C)`: the full gradient (first
    /// column included) is `G(C) - w_descr D2 D1^T`.
    fn apply(&self, c: &Array2<f64>) -> Array2<f64> {
        let mut out = c.dot(&self.d1).dot(&self.d1.t()) * self.w_descr;
        out.zip_mut_with(&(c * &self.ev_sqdiff), |o, v| *o += self.w_lap * v);
        for (w, ops) in [(self.w_dcomm, &self.ops), (self.w_orient, &self.orient_ops)] {
            if w > 0.0 {
                for (o1, o2) in ops {
                    let r = o2.dot(c) - c.dot(o1);
                    out.scaled_add(w, &(o2.t().dot(&r) - r.dot(&o1.t())));
                }
            }
        }
        out
    }

    /// The exact minimizer over the free columns 1..k (the energy is a convex
    /// quadratic): dense normal equations for small k, conjugate gradients
    /// otherwise.
    fn solve_exact(&self) -> Result<Array2<f64>, MatchError> {
        let k = self.k;
        let fixed = self.x0();
        // Right-hand side on the free entries: w_descr D2 D1^T - G(fixed).
        let mut rhs = self.d2.dot(&self.d1.t()) * self.w_descr - self.apply(&fixed);
        rhs.column_mut(0).fill(0.0);
        let free: Vec<usize> = (0..k * k).filter(|i| i % k != 0).collect();
        let apply_free = |p: &Array2<f64>| {
            let mut out = self.apply(p);
            out.column_mut(0).fill(0.0);
            out
        };
        let unit = |entry: usize| {
            let mut e = Array2::<f64>::zeros((k, k));
            e[[entry / k, entry % k]] = 1.0;
            e
        };
        let nf = free.len();
        let free_part = if nf <= 144 {
            let mut g = faer::Mat::<f64>::zeros(nf, nf);
            for (col, &entry) in free.iter().enumerate() {
                let ge = apply_free(&unit(entry));
                for (row, &r) in free.iter().enumerate() {
                    g[(row, col)] = ge[[r / k, r % k]];
                }
            }
            let b = faer::Mat::<f64>::from_fn(nf, 1, |i, _| rhs[[free[i] / k, free[i] % k]]);
            // G is symmetric positive semi-definite; a tiny ridge keeps the
            // solve well posed when a direction is unconstrained.
            let scale = (0..nf)
                .map(|i| g[(i, i)].abs())
                .fold(0.0, f64::max)
                .max(1e-300);
            for i in 0..nf {
                g[(i, i)] += 1e-12 * scale;
            }
            let x = g.partial_piv_lu().solve(&b);
            let mut c = Array2::<f64>::zeros((k, k));
            for (i, &entry) in free.iter().enumerate() {
                c[[entry / k, entry % k]] = x[(i, 0)];
            }
            c
        } else {
            let mut diag = Array2::<f64>::zeros((k, k));
            for &entry in &free {
                let d = apply_free(&unit(entry))[[entry / k, entry % k]];
                diag[[entry / k, entry % k]] = if d > 0.0 { 1.0 / d } else { 1.0 };
            }
            conjugate_gradients(apply_free, &rhs, &diag, (20 * nf).max(100))
        };
        let c = free_part + fixed;
        if c.iter().any(|v| !v.is_finite()) {
            return Err(MatchError::Spectral(fm_spectral::SpectralError::Numerical(
                "the initial functional-map fit is singular (degenerate descriptors?)".into(),
            )));
        }
        Ok(c)
    }
}

/// Jacobi-preconditioned conjugate gradients for `G(x) = rhs` (G symmetric
/// positive semi-definite on the entries where `inv_diag` is nonzero).
fn conjugate_gradients(
    apply: impl Fn(&Array2<f64>) -> Array2<f64>,
    rhs: &Array2<f64>,
    inv_diag: &Array2<f64>,
    max_iterations: usize,
) -> Array2<f64> {
    let mut x = Array2::<f64>::zeros(rhs.raw_dim());
    let mut r = rhs.clone();
    let mut z = &r * inv_diag;
    let mut p = z.clone();
    let mut rz: f64 = (&r * &z).sum();
    let r0 = r.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
    for _ in 0..max_iterations {
        let gp = apply(&p);
        let pgp = (&p * &gp).sum();
        if pgp <= 0.0 {
            break;
        }
        let alpha = rz / pgp;
        x.scaled_add(alpha, &p);
        r.scaled_add(-alpha, &gp);
        if r.iter().map(|v| v * v).sum::<f64>().sqrt() <= 1e-12 * r0 {
            break;
        }
        z = &r * inv_diag;
        let rz_new = (&r * &z).sum();
        p = &z + &(&p * (rz_new / rz));
        rz = rz_new;
    }
    x
}

/// Fit C_12 (k x k) from the descriptors of `shape_1` to those of
/// `shape_2`; `landmarks` = (ids on shape_1, ids on shape_2), same length.
fn fit_fmap(
    shape_1: &Shape,
    shape_2: &Shape,
    landmarks: Option<(&[usize], &[usize])>,
    fit: &FitOptions,
) -> Result<Array2<f64>, MatchError> {
    let problem = fit_problem(shape_1, shape_2, landmarks, fit)?;
    match &fit.solver {
        FitSolver::Lbfgs(opts) => problem.solve_lbfgs(opts),
        FitSolver::Exact => problem.solve_exact(),
    }
}

fn fit_problem(
    shape_1: &Shape,
    shape_2: &Shape,
    landmarks: Option<(&[usize], &[usize])>,
    fit: &FitOptions,
) -> Result<FitProblem, MatchError> {
    let k = fit.fmap_size;
    check_k(shape_1, shape_2, k)?;
    let descriptor_k = fit.descriptor_k.unwrap_or(k);
    check_k(shape_1, shape_2, descriptor_k)?;
    if descriptor_k < 2 {
        return Err(MatchError::InvalidArgument(
            "descriptors need at least 2 eigenpairs (fmap_size or descriptor_k >= 2)".into(),
        ));
    }
    if fit.n_descr == 0 {
        return Err(MatchError::InvalidArgument(
            "n_descr must be at least 1".into(),
        ));
    }
    let raw_1 = shape_descriptors(shape_1, landmarks.map(|l| l.0), fit, descriptor_k)?;
    let raw_2 = shape_descriptors(shape_2, landmarks.map(|l| l.1), fit, descriptor_k)?;
    let (d1, d2) = normalize_descriptor_pair(raw_1, shape_1.mass(), raw_2, shape_2.mass());
    if d1.ncols() == 0 {
        return Err(MatchError::Spectral(fm_spectral::SpectralError::Numerical(
            "every descriptor vanishes; cannot fit an initial functional map".into(),
        )));
    }
    let phi_1 = shape_1.basis.truncated(k)?;
    let phi_2 = shape_2.basis.truncated(k)?;
    let red_1 = shape_1.basis.project(d1.view(), shape_1.mass(), k)?;
    let red_2 = shape_2.basis.project(d2.view(), shape_2.mass(), k)?;
    let mu_1 = shape_1.basis.eigenvalues_truncated(k)?;
    let mu_2 = shape_2.basis.eigenvalues_truncated(k)?;
    let mut ev_sqdiff = Array2::from_shape_fn((k, k), |(i, j)| (mu_1[j] - mu_2[i]).powi(2));
    let total = ev_sqdiff.sum();
    if total > 0.0 {
        ev_sqdiff /= total;
    }
    let ops = if fit.w_dcomm > 0.0 {
        (0..d1.ncols())
            .map(|c| {
                (
                    multiplication_operator(phi_1, shape_1.mass(), d1.slice(s![.., c..c + 1])),
                    multiplication_operator(phi_2, shape_2.mass(), d2.slice(s![.., c..c + 1])),
                )
            })
            .collect()
    } else {
        Vec::new()
    };
    let orient_ops = if fit.w_orient > 0.0 {
        let s = if fit.orient_reversing { -1.0 } else { 1.0 };
        let (o1, o2) = rayon::join(
            || {
                orientation_operators(
                    shape_1.mesh(),
                    phi_1,
                    d1.view(),
                    outward_sign(shape_1.mesh()),
                )
            },
            || {
                orientation_operators(
                    shape_2.mesh(),
                    phi_2,
                    d2.view(),
                    outward_sign(shape_2.mesh()),
                )
            },
        );
        // Each pair scaled to a mean squared singular value of 1 (as the
        // refinement's operators, `crate::guidance::OrientationOps`): the
        // raw operators grow with the descriptors' gradients, so an
        // unscaled weight would mean something different on every pair.
        o1?.into_iter()
            .zip(o2?)
            .map(|(a, b)| {
                let sq = |o: &Array2<f64>| o.iter().map(|v| v * v).sum::<f64>();
                let scale = ((sq(&a) + sq(&b)) / (2.0 * k as f64)).sqrt();
                if scale > 0.0 && scale.is_finite() {
                    (a / scale, b * (s / scale))
                } else {
                    (a, b * s)
                }
            })
            .collect()
    } else {
        Vec::new()
    };
    let area = |shape: &Shape| shape.mass().iter().sum::<f64>();
    let sign = (phi_1[[0, 0]] * phi_2[[0, 0]]).signum();
    Ok(FitProblem {
        k,
        w_descr: fit.w_descr,
        w_lap: fit.w_lap,
        w_dcomm: fit.w_dcomm,
        d1: red_1,
        d2: red_2,
        ev_sqdiff,
        ops,
        w_orient: fit.w_orient,
        orient_ops,
        c00: sign * (area(shape_2) / area(shape_1)).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random_matrix(rows: usize, cols: usize, seed: u64) -> Array2<f64> {
        let mut state = seed;
        Array2::from_shape_fn((rows, cols), |_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        })
    }

    fn random_sym(k: usize, seed: u64) -> Array2<f64> {
        let a = random_matrix(k, k, seed);
        &a + &a.t()
    }

    fn problem(k: usize) -> FitProblem {
        let d1 = random_matrix(k, 3 * k, 1);
        let d2 = random_matrix(k, 3 * k, 2);
        let ev = Array2::from_shape_fn((k, k), |(i, j)| ((i as f64) - (j as f64)).powi(2) / 10.0);
        FitProblem {
            k,
            w_descr: 1.0,
            w_lap: 1e-2,
            w_dcomm: 1e-1,
            d1,
            d2,
            ev_sqdiff: ev,
            ops: (0..4)
                .map(|s| (random_sym(k, 10 + s), random_sym(k, 100 + s)))
                .collect(),
            w_orient: 0.3,
            orient_ops: (0..2)
                .map(|s| (random_sym(k, 50 + s), random_sym(k, 150 + s)))
                .collect(),
            c00: -1.0,
        }
    }

    fn grad_norm(p: &FitProblem, c: &Array2<f64>) -> f64 {
        let (_, g) = p.energy_and_gradient(c.view());
        g.iter().map(|v| v * v).sum::<f64>().sqrt()
    }

    #[test]
    fn the_gradient_matches_finite_differences_off_the_first_column() {
        let p = problem(5);
        let c = random_matrix(5, 5, 77);
        let (_, g) = p.energy_and_gradient(c.view());
        let h = 1e-6;
        for i in 0..5 {
            for j in 0..5 {
                let mut plus = c.clone();
                plus[[i, j]] += h;
                let mut minus = c.clone();
                minus[[i, j]] -= h;
                let fd = (p.energy_and_gradient(plus.view()).0
                    - p.energy_and_gradient(minus.view()).0)
                    / (2.0 * h);
                let expected = if j == 0 { 0.0 } else { fd };
                assert!(
                    (g[[i, j]] - expected).abs() < 1e-6 * fd.abs().max(1.0),
                    "[{i},{j}]: {} vs {expected}",
                    g[[i, j]]
                );
            }
        }
    }

    #[test]
    fn the_exact_fit_zeroes_the_free_gradient_and_keeps_the_first_column() {
        for k in [5, 14] {
            // 20 free unknowns take the dense path, 182 the conjugate gradients.
            let p = problem(k);
            let c = p.solve_exact().unwrap();
            assert_eq!(c[[0, 0]], -1.0, "k={k}");
            assert!(c.column(0).iter().skip(1).all(|&v| v == 0.0), "k={k}");
            let g = grad_norm(&p, &c);
            let scale = grad_norm(&p, &p.x0());
            assert!(g <= 1e-8 * scale, "k={k}: gradient {g} vs {scale} at x0");
            let e0 = p.energy_and_gradient(c.view()).0;
            for s in 0..5 {
                let mut dc = random_matrix(k, k, 1000 + s) * 1e-3;
                dc.column_mut(0).fill(0.0);
                assert!(
                    p.energy_and_gradient((&c + &dc).view()).0 >= e0 - 1e-12,
                    "k={k}"
                );
            }
        }
    }

    #[test]
    fn lbfgs_stops_near_the_exact_fit() {
        for k in [5, 14] {
            let p = problem(k);
            let exact = p.solve_exact().unwrap();
            let lbfgs = p.solve_lbfgs(&LbfgsOptions::default()).unwrap();
            assert_eq!(lbfgs[[0, 0]], -1.0);
            assert!(lbfgs.column(0).iter().skip(1).all(|&v| v == 0.0));
            let gap = (&lbfgs - &exact).iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let size = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(gap < 1e-2 * size, "k={k}: |C_lbfgs - C_exact| = {gap}");
            // Tight tolerances reach the exact minimizer.
            let tight = LbfgsOptions {
                factr: 0.0,
                pgtol: 1e-13,
                ..Default::default()
            };
            let lbfgs = p.solve_lbfgs(&tight).unwrap();
            let gap = (&lbfgs - &exact).iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(gap < 1e-8 * size, "k={k}: tight gap {gap}");
        }
    }
}
