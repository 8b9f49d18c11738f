//! The Dirichlet energy with coupling ("Ours w/ D", docs/algorithm.md section 5, energy 1):
//!
//! `E(Y) = tr(Y^T W_2 Y) + mu ||Y - Pi_21 X_1||^2_{A_2}`,
//! minimized by `(W_2 + mu A_2) Y = mu A_2 Pi_21 X_1`,
//! `mu = couple_weight / smooth_weight`.
//!
//! The matrix depends on S2 only: it is factored (sparse Cholesky) once, at
//! construction; each solve is a triangular solve with 3 right-hand sides.

use super::linear::{self, csc_triplets};
use super::registry::EnergyParams;
use super::{check_laplacian, EnergyDomain, SmoothInput, SmoothParams, SmoothnessEnergy};
use crate::check;
use crate::EnergyError;
use fm_mesh::linalg::SpdFactor;
use fm_mesh::Laplacian;
use ndarray::{Array2, ArrayView2};
use sprs::CsMat;

/// The Dirichlet energy has no parameters of its own: only the shared
/// weights (`mu = couple_weight / smooth_weight`).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DirichletParams {}

impl EnergyParams for DirichletParams {
    const NAME: &'static str = "dirichlet";
    const SUMMARY: &'static str = "Dirichlet energy (\"Ours w/ D\")";
    /// The reference's Dirichlet preset keeps the orthogonal coupling.
    const PRESET_ORTH_COUPLE: f64 = 1.0;

    /// smoothFM v1 `zoomout_dirichlet.yml`: smooth 1e-3, couple 1 (mu = 1e3),
    /// `gamma` from 1e-2 to 1.
    fn reference() -> SmoothParams {
        SmoothParams {
            smooth_weight: 1e-3,
            sm_weight_range: [1e-2, 1.0],
            ..SmoothParams::reference_base(DirichletParams {})
        }
    }

    /// The seed's section 5: "the Dirichlet energy was weighted by 1 for
    /// all", `gamma` from 0.1 to 1; the coupling (1e3) is the reference's mu,
    /// which the seed does not give.
    fn paper() -> SmoothParams {
        SmoothParams {
            couple_weight: 1e3,
            ..SmoothParams::paper_base(DirichletParams {})
        }
    }

    fn build(
        &self,
        params: &SmoothParams,
        domain: &EnergyDomain<'_>,
    ) -> Result<Box<dyn SmoothnessEnergy>, EnergyError> {
        Ok(Box::new(DirichletEnergy::new(
            domain.laplacian,
            params.mu()?,
        )?))
    }
}

/// `tr(Y^T W Y)` for `y` n x c (W n x n CSC).
pub(crate) fn dirichlet_value(stiffness: &CsMat<f64>, y: ArrayView2<f64>) -> f64 {
    let mut total = 0.0;
    for (col, column) in stiffness.outer_iterator().enumerate() {
        let y_col = y.row(col);
        for (row, &w) in column.iter() {
            let y_row = y.row(row);
            let dot: f64 = y_row.iter().zip(y_col.iter()).map(|(a, b)| a * b).sum();
            total += w * dot;
        }
    }
    total
}

/// `sum_j weights[j] ||a[j] - b[j]||^2`.
pub(crate) fn weighted_sq_distance(a: ArrayView2<f64>, b: ArrayView2<f64>, weights: &[f64]) -> f64 {
    a.rows()
        .into_iter()
        .zip(b.rows())
        .zip(weights)
        .map(|((ra, rb), &w)| {
            let sq: f64 = ra
                .iter()
                .zip(rb.iter())
                .map(|(x, y)| (x - y) * (x - y))
                .sum();
            w * sq
        })
        .sum()
}

/// The Dirichlet energy on S2, with `W_2 + mu A_2` factored once.
pub struct DirichletEnergy {
    stiffness: CsMat<f64>,
    mass: Vec<f64>,
    mu: f64,
    system: SpdFactor,
}

impl DirichletEnergy {
    /// `laplacian_2`: S2's `W_2` (n2 x n2, CSC) and `A_2` (n2); `mu > 0`.
    /// Factors `W_2 + mu A_2`.
    pub fn new(laplacian_2: &Laplacian, mu: f64) -> Result<Self, EnergyError> {
        check_laplacian("DirichletEnergy: laplacian_2", laplacian_2, None)?;
        check::positive("DirichletEnergy: mu", mu)?;
        let n = laplacian_2.mass.len();
        let mass = laplacian_2.mass.clone();
        let triplets = csc_triplets(&laplacian_2.stiffness)
            .chain(mass.iter().enumerate().map(|(j, &a)| (j, j, mu * a)));
        let system = linear::factor("Dirichlet system W_2 + mu A_2", n, triplets)?;
        Ok(DirichletEnergy {
            stiffness: laplacian_2.stiffness.clone(),
            mass,
            mu,
            system,
        })
    }

    /// `mu = couple_weight / smooth_weight`.
    pub fn mu(&self) -> f64 {
        self.mu
    }

    fn try_energy(&self, input: &SmoothInput, y_21: ArrayView2<f64>) -> Result<f64, EnergyError> {
        let n2 = self.mass.len();
        input.check_coupling("DirichletEnergy::energy", n2)?;
        check::shape(
            "DirichletEnergy::energy: y_21 (n2 x 3)",
            &y_21,
            Some(n2),
            Some(3),
        )?;
        let target = input.coupled_target();
        Ok(dirichlet_value(&self.stiffness, y_21)
            + self.mu * weighted_sq_distance(y_21, target.view(), &self.mass))
    }
}

impl SmoothnessEnergy for DirichletEnergy {
    fn name(&self) -> &'static str {
        "dirichlet"
    }

    /// `Y_21 = (W_2 + mu A_2)^-1 mu A_2 Pi_21 X_1` (n2 x 3).
    fn solve(&mut self, input: &SmoothInput) -> Result<Array2<f64>, EnergyError> {
        input.check_coupling("DirichletEnergy::solve", self.mass.len())?;
        let mut rhs = check::scale_rows(input.coupled_target(), &self.mass);
        rhs *= self.mu;
        linear::solve(&self.system, rhs.view())
    }

    /// `tr(Y^T W_2 Y) + mu ||Y - Pi_21 X_1||^2_{A_2}` (NaN on bad input).
    fn energy(&self, input: &SmoothInput, y_21: ArrayView2<f64>) -> f64 {
        self.try_energy(input, y_21).unwrap_or(f64::NAN)
    }
}
