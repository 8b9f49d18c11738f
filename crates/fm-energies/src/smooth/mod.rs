//! Smoothness energies for the primal variable `Y_21` (ALGORITHM.md section 5).
//!
//! `Y_21` (n2 x 3) holds the positions on S1 that S2's vertices should map
//! to: a smoothed version of `Pi_21 X_1` (the S1 positions that `p2p_21`
//! assigns to S2's vertices). Each energy's domain is S2: it is built once
//! per shape and direction by [`make_energy`] (which computes every
//! factorization that does not change), then [`SmoothnessEnergy::solve`] is
//! called at each outer step with the current maps.
//!
//! All five energies are "smoothness + mu * coupling" with
//! `mu = couple_weight / smooth_weight` (the reference divides the same way;
//! nICP's reference code writes it as `(smooth / couple) * stiffness + data`,
//! which has the same minimizer). [`SmoothnessEnergy::energy`] returns that
//! value, i.e. the weighted energy divided by `smooth_weight`.
//!
//! | kind | energy of `Y` (n2 x 3) | system, factored |
//! |---|---|---|
//! | [`dirichlet`] | `tr(Y^T W_2 Y) + mu ||Y - Pi_21 X_1||^2_{A_2}` | `W_2 + mu A_2`, once |
//! | [`rhm`] | Dirichlet `+ beta ||Pi_12 Y - X_1||^2_{A_1}` | `+ beta Pi_12^T A_1 Pi_12` (diagonal): numeric refactor per solve |
//! | [`arap`] | `min_R E_arap(R, Y) + mu ||Y - Pi_21 X_1||^2` | `W_2 + mu I`, once |
//! | [`nicp`] | `min_{D: [X_2 1] D = Y} stiff(D) + mu data(Y)` | 4n2 x 4n2, once |
//! | [`shells`] | ARAP `+ mu ||Y - Pi_21 X_1||^2_{A_2}`, `Y = X_2 + Phi_2 D` | K x K dense, once |

pub mod arap;
pub mod dirichlet;
pub(crate) mod linear;
pub mod nicp;
pub mod rhm;
pub(crate) mod rigid;
pub mod shells;

use crate::check;
use crate::EnergyError;
use fm_mesh::{Laplacian, TriMesh};
use ndarray::{Array2, ArrayView2};

pub use arap::ArapEnergy;
pub use dirichlet::DirichletEnergy;
pub use nicp::NicpEnergy;
pub use rhm::RhmEnergy;
pub use shells::ShellsEnergy;

/// What a smoothness solve for `Y_21` (positions on S1 for S2's vertices,
/// n2 x 3) needs besides its domain S2.
#[derive(Debug, Clone, Copy)]
pub struct SmoothInput<'a> {
    /// n2 entries: for each vertex of S2 its vertex on S1.
    pub p2p_21: &'a [usize],
    /// n1 entries: for each vertex of S1 its vertex on S2 (read by RHM only;
    /// the others accept an empty slice).
    pub p2p_12: &'a [usize],
    /// `X_1`, S1's vertex positions, n1 x 3.
    pub points_1: ArrayView2<'a, f64>,
    /// `A_1`, S1's lumped mass, n1 entries (read by RHM only; the others accept an empty slice).
    pub mass_1: &'a [f64],
    /// The previous `Y_21` (n2 x 3), read by ARAP and Shells when
    /// [`SmoothParams::warm_start`] is set; ignored otherwise.
    pub y_prev: Option<ArrayView2<'a, f64>>,
}

impl SmoothInput<'_> {
    /// Check `p2p_21` (n2 entries below n1) and `points_1` (n1 x 3); returns n1.
    pub(crate) fn check_coupling(&self, what: &str, n2: usize) -> Result<usize, EnergyError> {
        check::shape(
            &format!("{what}: points_1 (X_1, n1 x 3)"),
            &self.points_1,
            None,
            Some(3),
        )?;
        let n1 = self.points_1.nrows();
        check::map(&format!("{what}: p2p_21"), self.p2p_21, n2, n1)?;
        check::finite(&format!("{what}: points_1"), &self.points_1)?;
        Ok(n1)
    }

    /// Also check `p2p_12` (n1 entries below n2) and `mass_1` (n1).
    pub(crate) fn check_bijective(&self, what: &str, n2: usize) -> Result<usize, EnergyError> {
        let n1 = self.check_coupling(what, n2)?;
        check::map(&format!("{what}: p2p_12"), self.p2p_12, n1, n2)?;
        check::len(&format!("{what}: mass_1 (A_1, n1)"), self.mass_1, n1)?;
        check::mass(&format!("{what}: mass_1"), self.mass_1)?;
        Ok(n1)
    }

    /// `y_prev` when given (checked n2 x 3).
    pub(crate) fn checked_y_prev(
        &self,
        what: &str,
        n2: usize,
    ) -> Result<Option<ArrayView2<'_, f64>>, EnergyError> {
        if let Some(y) = self.y_prev {
            check::shape(&format!("{what}: y_prev (n2 x 3)"), &y, Some(n2), Some(3))?;
            check::finite(&format!("{what}: y_prev"), &y)?;
        }
        Ok(self.y_prev)
    }

    /// `Pi_21 X_1` (n2 x 3), the coupling target (indices checked by the caller).
    pub(crate) fn coupled_target(&self) -> Array2<f64> {
        check::gather_rows(self.points_1, self.p2p_21)
    }
}

/// A smoothness energy whose domain is S2, minimized for `Y_21`.
///
/// `energy` returns NaN when its input does not fit (wrong shapes or maps);
/// `solve` returns the error instead.
pub trait SmoothnessEnergy: Send {
    /// The energy's name (`"dirichlet"`, `"rhm"`, `"arap"`, `"nicp"`, `"shells"`).
    fn name(&self) -> &'static str;
    /// Minimize this energy for `Y_21` given the current maps; returns `Y_21` (n2 x 3).
    fn solve(&mut self, input: &SmoothInput) -> Result<Array2<f64>, EnergyError>;
    /// The energy's value at `y_21` (n2 x 3): what `solve` decreases.
    fn energy(&self, input: &SmoothInput, y_21: ArrayView2<f64>) -> f64;
}

/// Which smoothness energy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SmoothKind {
    /// Dirichlet energy ("Ours w/ D").
    Dirichlet,
    /// Reversible harmonic maps (Ezuz et al. 2019).
    Rhm,
    /// As-rigid-as-possible (Sorkine & Alexa 2007).
    Arap,
    /// Non-rigid ICP (Amberg et al. 2007).
    Nicp,
    /// Smooth Shells (Eisenberger et al. 2020).
    Shells,
}

impl SmoothKind {
    /// All kinds, in the seed's order.
    pub const ALL: [SmoothKind; 5] = [
        SmoothKind::Dirichlet,
        SmoothKind::Rhm,
        SmoothKind::Arap,
        SmoothKind::Nicp,
        SmoothKind::Shells,
    ];

    /// The name used in configuration files and logs.
    pub fn name(self) -> &'static str {
        match self {
            SmoothKind::Dirichlet => "dirichlet",
            SmoothKind::Rhm => "rhm",
            SmoothKind::Arap => "arap",
            SmoothKind::Nicp => "nicp",
            SmoothKind::Shells => "shells",
        }
    }
}

impl std::str::FromStr for SmoothKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        SmoothKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| format!("unknown smoothness energy '{s}' (expected dirichlet, rhm, arap, nicp or shells)"))
    }
}

fn one() -> usize {
    1
}

/// Parameters of a smoothness energy (and of its primal block).
///
/// Weights enter as `mu = couple_weight / smooth_weight` (and
/// `beta = rhm_bij_weight / smooth_weight` for RHM). Two sets of defaults:
/// [`SmoothParams::reference`] (the authors' code, smoothFM v1
/// `DiscreteOpt/utils/params/zoomout_*.yml`, = ALGORITHM.md's table) and
/// [`SmoothParams::paper`] (the seed's section 5). `Default` is
/// `reference(Dirichlet)`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SmoothParams {
    /// Which energy.
    pub kind: SmoothKind,
    /// Weight of the smoothness term (> 0).
    pub smooth_weight: f64,
    /// Weight of the coupling `||Y - Pi_21 X_1||^2` (> 0); also the weight of
    /// the primal nearest-neighbour block ([`crate::spectral::primal_block`]).
    pub couple_weight: f64,
    /// RHM's bijectivity weight (`beta * smooth_weight`), >= 0; other kinds ignore it.
    pub rhm_bij_weight: f64,
    /// nICP's weight `gamma` of the translation row: the stiffness is
    /// `sum_ij w_ij ||G (D_i - D_j)||_F^2`, `G = diag(1, 1, 1, gamma)` (Amberg
    /// et al.), so the translation differences are weighted `gamma^2`. > 0.
    pub nicp_skew_weight: f64,
    /// Smooth Shells' number of basis functions K (<= the basis size). >= 1.
    pub shells_k: usize,
    /// Range `[start, end]` of the smoothness factor `gamma_t`, geometric over
    /// the nit+1 spectral sizes (read by the solver for the primal block;
    /// not by the energies).
    pub sm_weight_range: [f64; 2],
    /// Normalize the primal block by `sum_j A_2[j] ||Y_21[j]||^2` (read by the solver).
    pub normalize_terms: bool,
    /// Local/global iterations per solve (ARAP and Shells). The reference
    /// does 1 (`method_params.nit: 1`).
    #[serde(default = "one")]
    pub local_global_iterations: usize,
    /// ARAP / Shells: start the local step (rotations) from `y_prev` when the
    /// input carries one, instead of from `Pi_21 X_1` as the reference does.
    #[serde(default)]
    pub warm_start: bool,
    /// nICP: weight the data term by S2's vertex areas `A_2` (the seed's eq. 1
    /// writes `||D o X - Pi X||^2_A`) instead of uniformly (the reference
    /// code, whose tuned weights assume it). Default false.
    #[serde(default)]
    pub nicp_area_weighted: bool,
}

impl Default for SmoothParams {
    fn default() -> Self {
        SmoothParams::reference(SmoothKind::Dirichlet)
    }
}

impl SmoothParams {
    /// The authors' code (smoothFM v1, `zoomout_{dirichlet,rhm,arap,nicp}.yml`,
    /// ALGORITHM.md's presets table):
    ///
    /// | kind | smooth | couple | mu | other | sm_weight_range |
    /// |---|---|---|---|---|---|
    /// | Dirichlet | 1e-3 | 1 | 1e3 | | [1e-2, 1] |
    /// | RHM | 1 | 1 | 1 | bij 1e4 | [0.15, 1.5] |
    /// | ARAP | 1e2 | 1 | 1e-2 | 1 local/global iteration | [0.15, 1.5] |
    /// | nICP | 1 | 1 | 1 | skew 1e3, cotan, uniform data | [0.15, 1.5] |
    ///
    /// Smooth Shells is not in the reference code: `reference(Shells)` is
    /// [`SmoothParams::paper`]`(Shells)`. `normalize_terms` is on in all.
    pub fn reference(kind: SmoothKind) -> Self {
        let base = SmoothParams {
            kind,
            smooth_weight: 1.0,
            couple_weight: 1.0,
            rhm_bij_weight: 0.0,
            nicp_skew_weight: 1e3,
            shells_k: SHELLS_DEFAULT_K,
            sm_weight_range: [0.15, 1.5],
            normalize_terms: true,
            local_global_iterations: 1,
            warm_start: false,
            nicp_area_weighted: false,
        };
        match kind {
            SmoothKind::Dirichlet => SmoothParams {
                smooth_weight: 1e-3,
                sm_weight_range: [1e-2, 1.0],
                ..base
            },
            SmoothKind::Rhm => SmoothParams {
                rhm_bij_weight: 1e4,
                ..base
            },
            SmoothKind::Arap => SmoothParams {
                smooth_weight: 1e2,
                ..base
            },
            SmoothKind::Nicp => base,
            SmoothKind::Shells => SmoothParams::paper(SmoothKind::Shells),
        }
    }

    /// The seed's section 5: "the Dirichlet energy was weighted by 1 for all"
    /// (smooth_weight 1); coupling 1 and bijectivity 1e4 for RHM, coupling
    /// 1e-1 for ARAP, 1e-2 for nICP, 1e-3 for Shells; `gamma` from 1e-1 to 1
    /// (sm_weight_range [0.1, 1]).
    ///
    /// Not given by the seed, taken elsewhere: the Dirichlet coupling (1e3,
    /// the reference's mu), nICP's skew weight (1e3, reference), and Shells'
    /// K = 50 (our choice: neither the seed nor the reference code gives it).
    pub fn paper(kind: SmoothKind) -> Self {
        let base = SmoothParams {
            kind,
            smooth_weight: 1.0,
            couple_weight: 1.0,
            rhm_bij_weight: 0.0,
            nicp_skew_weight: 1e3,
            shells_k: SHELLS_DEFAULT_K,
            sm_weight_range: [0.1, 1.0],
            normalize_terms: true,
            local_global_iterations: 1,
            warm_start: false,
            nicp_area_weighted: false,
        };
        match kind {
            SmoothKind::Dirichlet => SmoothParams {
                couple_weight: 1e3,
                ..base
            },
            SmoothKind::Rhm => SmoothParams {
                rhm_bij_weight: 1e4,
                ..base
            },
            SmoothKind::Arap => SmoothParams {
                couple_weight: 1e-1,
                ..base
            },
            SmoothKind::Nicp => SmoothParams {
                couple_weight: 1e-2,
                ..base
            },
            SmoothKind::Shells => SmoothParams {
                couple_weight: 1e-3,
                ..base
            },
        }
    }

    /// `mu = couple_weight / smooth_weight`, after checking both are > 0.
    pub fn mu(&self) -> Result<f64, EnergyError> {
        check::positive("SmoothParams.smooth_weight", self.smooth_weight)?;
        check::positive("SmoothParams.couple_weight", self.couple_weight)?;
        Ok(self.couple_weight / self.smooth_weight)
    }
}

/// Smooth Shells' default K (our choice; see [`SmoothParams::paper`]).
pub const SHELLS_DEFAULT_K: usize = 50;

/// Build the energy whose domain is S2.
///
/// - `mesh_2`: S2 after preprocessing (its positions `X_2` are ARAP's rest
///   pose, nICP's source and Shells' base);
/// - `laplacian_2`: S2's stiffness `W_2` (n2 x n2, CSC) and mass `A_2` (n2);
/// - `basis_2`: S2's basis (n2 x K', A-orthonormal), required by Shells only.
///
/// Factorizations whose matrix does not change are computed here, once.
pub fn make_energy(
    params: &SmoothParams,
    mesh_2: &TriMesh,
    laplacian_2: &Laplacian,
    basis_2: Option<&fm_spectral::basis::Basis>,
) -> Result<Box<dyn SmoothnessEnergy>, EnergyError> {
    Ok(match params.kind {
        SmoothKind::Dirichlet => Box::new(DirichletEnergy::new(laplacian_2, params.mu()?)?),
        SmoothKind::Rhm => {
            check::weight("SmoothParams.rhm_bij_weight", params.rhm_bij_weight)?;
            let beta = params.rhm_bij_weight / params.smooth_weight;
            Box::new(RhmEnergy::new(laplacian_2, params.mu()?, beta)?)
        }
        SmoothKind::Arap => Box::new(ArapEnergy::new(
            mesh_2,
            laplacian_2,
            params.mu()?,
            params.local_global_iterations,
            params.warm_start,
        )?),
        SmoothKind::Nicp => {
            let data_weights = if params.nicp_area_weighted {
                laplacian_2.mass.clone()
            } else {
                vec![1.0; mesh_2.n_vertices()]
            };
            Box::new(NicpEnergy::new(
                mesh_2,
                laplacian_2,
                params.mu()?,
                params.nicp_skew_weight,
                data_weights,
            )?)
        }
        SmoothKind::Shells => {
            let basis = basis_2.ok_or_else(|| {
                EnergyError::InvalidParameter(
                    "make_energy: Smooth Shells needs the basis of S2 (basis_2 was None)".into(),
                )
            })?;
            let phi = basis.truncated(params.shells_k)?;
            Box::new(ShellsEnergy::new(
                mesh_2,
                laplacian_2,
                phi,
                params.mu()?,
                params.local_global_iterations,
                params.warm_start,
            )?)
        }
    })
}

/// Check that `laplacian` is n x n with n mass entries; returns the CSC stiffness.
pub(crate) fn check_laplacian(
    what: &str,
    laplacian: &Laplacian,
    n: Option<usize>,
) -> Result<usize, EnergyError> {
    let w = &laplacian.stiffness;
    let m = laplacian.mass.len();
    if w.rows() != w.cols() || w.rows() != m || n.is_some_and(|n| n != m) {
        return Err(EnergyError::ShapeMismatch(format!(
            "{what}: stiffness is {} x {} and mass has {m} entries{}; they must be n x n and n",
            w.rows(),
            w.cols(),
            n.map_or(String::new(), |n| format!(
                " but the mesh has n = {n} vertices"
            ))
        )));
    }
    if !w.is_csc() {
        return Err(EnergyError::InvalidParameter(format!(
            "{what}: the stiffness must be stored CSC (use fm_mesh::linalg::csc)"
        )));
    }
    check::mass(&format!("{what}: mass"), &laplacian.mass)?;
    Ok(m)
}
