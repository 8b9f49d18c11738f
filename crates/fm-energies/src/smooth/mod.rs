//! Smoothness energies for the primal variable `Y_21` (docs/algorithm.md section 5).
//!
//! `Y_21` (n2 x 3) holds the positions on S1 that S2's vertices should map
//! to: a smoothed version of `Pi_21 X_1` (the S1 positions that `p2p_21`
//! assigns to S2's vertices). Each energy's domain is S2: it is built once
//! per shape and direction by [`make_energy`] (which computes every
//! factorization that does not change), then [`SmoothnessEnergy::solve`] is
//! called at each outer step with the current maps.
//!
//! Which energy, and its parameters, is [`SmoothParams::energy`]: any
//! [`EnergyParams`] type (`RhmParams`, ..., or a user's own). The
//! [`registry`] lists the energies known by name to configurations,
//! presets and the CLI; adding one is a new file plus one line there.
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
mod params;
pub mod registry;
pub mod rhm;
pub(crate) mod rigid;
pub mod shells;

use crate::check;
use crate::EnergyError;
use fm_mesh::{Laplacian, TriMesh};
use ndarray::{Array2, ArrayView2};

pub use arap::{ArapEnergy, ArapParams};
pub use dirichlet::{DirichletEnergy, DirichletParams};
pub use nicp::{NicpEnergy, NicpParams};
pub use params::SmoothParams;
pub use registry::{EnergyFactory, EnergyParams, ENERGIES};
pub use rhm::{RhmEnergy, RhmParams};
pub use shells::{ShellsEnergy, ShellsParams, SHELLS_DEFAULT_K};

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
    /// The previous `Y_21` (n2 x 3), read by ARAP and Shells when their
    /// `warm_start` parameter is set; ignored otherwise.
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
    /// The energy's name ([`EnergyParams::NAME`]: `"dirichlet"`, `"rhm"`, ...).
    fn name(&self) -> &'static str;
    /// Minimize this energy for `Y_21` given the current maps; returns `Y_21` (n2 x 3).
    fn solve(&mut self, input: &SmoothInput) -> Result<Array2<f64>, EnergyError>;
    /// The energy's value at `y_21` (n2 x 3): what `solve` decreases.
    fn energy(&self, input: &SmoothInput, y_21: ArrayView2<f64>) -> f64;
}

/// What an energy is built on: its domain S2.
#[derive(Clone, Copy)]
pub struct EnergyDomain<'a> {
    /// S2 after preprocessing (n2 vertices): its positions `X_2` are ARAP's
    /// rest pose, nICP's source and Shells' base.
    pub mesh: &'a TriMesh,
    /// S2's stiffness `W_2` (n2 x n2, CSC) and mass `A_2` (n2).
    pub laplacian: &'a Laplacian,
    /// S2's basis (n2 x K', A-orthonormal), for energies that read one
    /// (Shells); `None` when the caller has none.
    pub basis: Option<&'a fm_spectral::basis::Basis>,
}

/// Build the energy of `params` whose domain is S2.
///
/// - `mesh_2`: S2 after preprocessing;
/// - `laplacian_2`: S2's stiffness `W_2` (n2 x n2, CSC) and mass `A_2` (n2);
/// - `basis_2`: S2's basis (n2 x K', A-orthonormal), required by energies
///   that read one (Shells).
///
/// Checks `params` ([`SmoothParams::validate`]); factorizations whose matrix
/// does not change are computed here, once.
pub fn make_energy(
    params: &SmoothParams,
    mesh_2: &TriMesh,
    laplacian_2: &Laplacian,
    basis_2: Option<&fm_spectral::basis::Basis>,
) -> Result<Box<dyn SmoothnessEnergy>, EnergyError> {
    params.validate()?;
    let domain = EnergyDomain {
        mesh: mesh_2,
        laplacian: laplacian_2,
        basis: basis_2,
    };
    params.energy.build(params, &domain)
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
