//! Reversible harmonic maps (Ezuz et al. 2019) as a smoothness energy
//! ("Ours w/ RHM", docs/algorithm.md section 5, energy 2):
//!
//! `E(Y) = tr(Y^T W_2 Y) + mu ||Y - Pi_21 X_1||^2_{A_2} + beta ||Pi_12 Y - X_1||^2_{A_1}`
//!
//! minimized by
//! `(W_2 + mu A_2 + beta Pi_12^T A_1 Pi_12) Y = mu A_2 Pi_21 X_1 + beta Pi_12^T A_1 X_1`,
//! `mu = couple_weight / smooth_weight`, `beta = bij_weight / smooth_weight`
//! (the reference's `solve_Y21_rhm` divides both by the smooth weight).
//!
//! `Pi_12` (n1 x n2) has one 1 per row, so `Pi_12^T A_1 Pi_12` is diagonal:
//! entry j is the total area of S1's vertices that `p2p_12` sends to j. The
//! matrix's pattern never changes: the symbolic Cholesky analysis is done
//! once, at construction, and each solve refactors numerically.
//!
//! The added term is `beta ||Pi_12 Y - X_1||^2_{A_1}` (docs/algorithm.md
//! section 5, energy 2). The method's original write-up prints `X_2` there,
//! a typo: its right-hand side `beta Pi_12^T A_1 X_1`, its explanation
//! (`Pi_12 Y_21 ~ X_1`) and the reference all use `X_1`, as here.

use super::dirichlet::{dirichlet_value, weighted_sq_distance};
use super::linear::{self, csc_triplets};
use super::registry::EnergyParams;
use super::{check_laplacian, EnergyDomain, SmoothInput, SmoothParams, SmoothnessEnergy};
use crate::check;
use crate::EnergyError;
use fm_mesh::linalg::SpdFactor;
use fm_mesh::Laplacian;
use ndarray::{Array2, ArrayView2};
use sprs::CsMat;

/// RHM's own parameter.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RhmParams {
    /// The bijectivity weight (`beta * smooth_weight`), >= 0; 1e4 in the
    /// reference and the seed.
    pub bij_weight: f64,
}

impl Default for RhmParams {
    fn default() -> Self {
        RhmParams { bij_weight: 1e4 }
    }
}

impl EnergyParams for RhmParams {
    const NAME: &'static str = "rhm";
    const SUMMARY: &'static str = "reversible harmonic maps (Ezuz et al. 2019)";
    const LEGACY_KEYS: &'static [(&'static str, &'static str)] =
        &[("rhm_bij_weight", "bij_weight")];

    /// smoothFM v1 `zoomout_rhm.yml`: smooth 1, couple 1, bijectivity 1e4,
    /// `gamma` from 0.15 to 1.5.
    fn reference() -> SmoothParams {
        SmoothParams::reference_base(RhmParams::default())
    }

    /// The seed's section 5: coupling 1, bijectivity 1e4, `gamma` from 0.1 to 1.
    fn paper() -> SmoothParams {
        SmoothParams::paper_base(RhmParams::default())
    }

    fn validate(&self) -> Result<(), EnergyError> {
        check::weight("rhm.bij_weight", self.bij_weight)
    }

    fn build(
        &self,
        params: &SmoothParams,
        domain: &EnergyDomain<'_>,
    ) -> Result<Box<dyn SmoothnessEnergy>, EnergyError> {
        let mu = params.mu()?;
        EnergyParams::validate(self)?;
        let beta = self.bij_weight / params.smooth_weight;
        Ok(Box::new(RhmEnergy::new(domain.laplacian, mu, beta)?))
    }
}

/// The RHM energy on S2: symbolic factorization once, numeric per solve.
pub struct RhmEnergy {
    stiffness: CsMat<f64>,
    mass: Vec<f64>,
    mu: f64,
    beta: f64,
    system: SpdFactor,
    /// The values of `W_2 + mu A_2` in the system's pattern order.
    base: Vec<f64>,
}

impl RhmEnergy {
    /// `laplacian_2`: S2's `W_2` (n2 x n2, CSC) and `A_2` (n2); `mu > 0`,
    /// `beta >= 0`. Analyzes (and factors) `W_2 + mu A_2`.
    pub fn new(laplacian_2: &Laplacian, mu: f64, beta: f64) -> Result<Self, EnergyError> {
        check_laplacian("RhmEnergy: laplacian_2", laplacian_2, None)?;
        check::positive("RhmEnergy: mu", mu)?;
        check::weight("RhmEnergy: beta", beta)?;
        let n = laplacian_2.mass.len();
        let mass = laplacian_2.mass.clone();
        let triplets = csc_triplets(&laplacian_2.stiffness)
            .chain(mass.iter().enumerate().map(|(j, &a)| (j, j, mu * a)));
        let system = linear::factor(
            "RHM system W_2 + mu A_2 + beta Pi_12^T A_1 Pi_12",
            n,
            triplets,
        )?;
        let base = system.values().to_vec();
        Ok(RhmEnergy {
            base,
            stiffness: laplacian_2.stiffness.clone(),
            mass,
            mu,
            beta,
            system,
        })
    }

    /// `mu = couple_weight / smooth_weight`.
    pub fn mu(&self) -> f64 {
        self.mu
    }

    /// `beta = bij_weight / smooth_weight`.
    pub fn beta(&self) -> f64 {
        self.beta
    }

    fn try_energy(&self, input: &SmoothInput, y_21: ArrayView2<f64>) -> Result<f64, EnergyError> {
        let n2 = self.mass.len();
        input.check_bijective("RhmEnergy::energy", n2)?;
        check::shape("RhmEnergy::energy: y_21 (n2 x 3)", &y_21, Some(n2), Some(3))?;
        let target = input.coupled_target();
        let round_trip = check::gather_rows(y_21, input.p2p_12);
        Ok(dirichlet_value(&self.stiffness, y_21)
            + self.mu * weighted_sq_distance(y_21, target.view(), &self.mass)
            + self.beta * weighted_sq_distance(round_trip.view(), input.points_1, input.mass_1))
    }
}

impl SmoothnessEnergy for RhmEnergy {
    fn name(&self) -> &'static str {
        "rhm"
    }

    /// Refactor with the diagonal `beta Pi_12^T A_1 Pi_12` of the current
    /// `p2p_12` and solve; returns `Y_21` (n2 x 3).
    fn solve(&mut self, input: &SmoothInput) -> Result<Array2<f64>, EnergyError> {
        let n2 = self.mass.len();
        input.check_bijective("RhmEnergy::solve", n2)?;
        let mut rhs = check::scale_rows(input.coupled_target(), &self.mass);
        rhs *= self.mu;
        let mut extra = vec![0.0; n2];
        for (i, &j) in input.p2p_12.iter().enumerate() {
            let a = self.beta * input.mass_1[i];
            extra[j] += a;
            for k in 0..3 {
                rhs[[j, k]] += a * input.points_1[[i, k]];
            }
        }
        linear::refactor_with_diagonal(&mut self.system, &self.base, &extra)?;
        linear::solve(&self.system, rhs.view())
    }

    /// `tr(Y^T W_2 Y) + mu ||Y - Pi_21 X_1||^2_{A_2} + beta ||Pi_12 Y - X_1||^2_{A_1}` (NaN on bad input).
    fn energy(&self, input: &SmoothInput, y_21: ArrayView2<f64>) -> f64 {
        self.try_energy(input, y_21).unwrap_or(f64::NAN)
    }
}
