//! As-rigid-as-possible (Sorkine & Alexa 2007) with coupling ("Ours w/
//! ARAP", docs/algorithm.md section 5, energy 3):
//!
//! `E(Y) = min_R E_arap(R, Y) + mu ||Y - Pi_21 X_1||^2`, with the rest pose S2
//! and `E_arap` as in the reference (cotan weights; see the module `rigid`
//! for its exact normalization). The coupling is unweighted (identity mass),
//! as in docs/algorithm.md and the reference (`W1 + couple_weight * sparse.eye`).
//!
//! One solve = `local_global_iterations` (reference: 1) of: rotations `R`
//! from the guess (local step), then the global step
//! `(W_2 + mu I) Y = b(R) + mu Pi_21 X_1`, whose matrix is factored once, at
//! construction. The first guess is `Pi_21 X_1` (the reference's
//! `target_verts`), or `y_prev` with `warm_start`. Each iteration cannot
//! increase `E` (local and global steps are exact minimizations), so
//! `energy(solve()) <= energy(guess)`.

use super::linear::{self, csc_triplets};
use super::registry::EnergyParams;
use super::rigid::ArapCore;
pub use super::rigid::Rotation;
use super::{check_laplacian, EnergyDomain, SmoothInput, SmoothParams, SmoothnessEnergy};
use crate::check;
use crate::EnergyError;
use fm_mesh::linalg::SpdFactor;
use fm_mesh::{Laplacian, TriMesh};
use ndarray::{Array2, ArrayView2};

/// ARAP's own parameters.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ArapParams {
    /// Local/global iterations per solve (>= 1); the reference does 1
    /// (`method_params.nit: 1`).
    pub local_global_iterations: usize,
    /// Start the local step (rotations) from `y_prev` when the input
    /// carries one, instead of from `Pi_21 X_1` as the reference does.
    pub warm_start: bool,
}

impl Default for ArapParams {
    fn default() -> Self {
        ArapParams {
            local_global_iterations: 1,
            warm_start: false,
        }
    }
}

impl EnergyParams for ArapParams {
    const NAME: &'static str = "arap";
    const SUMMARY: &'static str = "as-rigid-as-possible (Sorkine & Alexa 2007)";
    const LEGACY_KEYS: &'static [(&'static str, &'static str)] = &[
        ("local_global_iterations", "local_global_iterations"),
        ("warm_start", "warm_start"),
    ];

    /// smoothFM v1 `zoomout_arap.yml`: smooth 1e2, couple 1 (mu = 1e-2), one
    /// local/global iteration, `gamma` from 0.15 to 1.5.
    fn reference() -> SmoothParams {
        SmoothParams {
            smooth_weight: 1e2,
            ..SmoothParams::reference_base(ArapParams::default())
        }
    }

    /// The seed's section 5: smooth 1, coupling 1e-1, `gamma` from 0.1 to 1.
    fn paper() -> SmoothParams {
        SmoothParams {
            couple_weight: 1e-1,
            ..SmoothParams::paper_base(ArapParams::default())
        }
    }

    fn validate(&self) -> Result<(), EnergyError> {
        if self.local_global_iterations == 0 {
            return Err(EnergyError::InvalidParameter(
                "arap.local_global_iterations = 0: must be >= 1".into(),
            ));
        }
        Ok(())
    }

    fn build(
        &self,
        params: &SmoothParams,
        domain: &EnergyDomain<'_>,
    ) -> Result<Box<dyn SmoothnessEnergy>, EnergyError> {
        Ok(Box::new(ArapEnergy::new(
            domain.mesh,
            domain.laplacian,
            params.mu()?,
            self.local_global_iterations,
            self.warm_start,
        )?))
    }
}

/// ARAP with coupling on S2, `W_2 + mu I` factored once.
pub struct ArapEnergy {
    core: ArapCore,
    n: usize,
    mu: f64,
    iterations: usize,
    warm_start: bool,
    system: SpdFactor,
}

impl ArapEnergy {
    /// `mesh_2`: S2 (rest pose, n2 vertices); `laplacian_2`: its `W_2`
    /// (cotan weights, n2 x n2 CSC); `mu > 0`; `iterations >= 1` local/global
    /// steps per solve; `warm_start`: start from `y_prev` when given.
    pub fn new(
        mesh_2: &TriMesh,
        laplacian_2: &Laplacian,
        mu: f64,
        iterations: usize,
        warm_start: bool,
    ) -> Result<Self, EnergyError> {
        let n = check_laplacian(
            "ArapEnergy: laplacian_2",
            laplacian_2,
            Some(mesh_2.n_vertices()),
        )?;
        check::positive("ArapEnergy: mu", mu)?;
        if iterations == 0 {
            return Err(EnergyError::InvalidParameter(
                "ArapEnergy: local_global_iterations must be >= 1".into(),
            ));
        }
        let triplets = csc_triplets(&laplacian_2.stiffness).chain((0..n).map(|j| (j, j, mu)));
        let system = linear::factor("ARAP global step W_2 + mu I", n, triplets)?;
        Ok(ArapEnergy {
            core: ArapCore::new(mesh_2.vertex_view(), &laplacian_2.stiffness),
            n,
            mu,
            iterations,
            warm_start,
            system,
        })
    }

    /// `mu = couple_weight / smooth_weight`.
    pub fn mu(&self) -> f64 {
        self.mu
    }

    /// The local step: the rotations (one per vertex of S2) minimizing
    /// `E_arap(., y)`, `y` n2 x 3. Errors on a wrong shape.
    pub fn rotations(&self, y: ArrayView2<f64>) -> Result<Vec<Rotation>, EnergyError> {
        self.core.checked_rotations("ArapEnergy", y)
    }

    /// `E_arap(R, y) + mu ||y - Pi_21 X_1||^2` for given rotations (n2 of
    /// them): the quadratic the global step minimizes exactly.
    pub fn energy_with_rotations(
        &self,
        input: &SmoothInput,
        rotations: &[Rotation],
        y_21: ArrayView2<f64>,
    ) -> Result<f64, EnergyError> {
        let ones = vec![1.0; self.n];
        self.core
            .coupled_energy("ArapEnergy", input, (rotations, y_21), self.mu, &ones)
    }

    fn try_energy(&self, input: &SmoothInput, y_21: ArrayView2<f64>) -> Result<f64, EnergyError> {
        let rotations = self.rotations(y_21)?;
        self.energy_with_rotations(input, &rotations, y_21)
    }
}

impl SmoothnessEnergy for ArapEnergy {
    fn name(&self) -> &'static str {
        "arap"
    }

    fn solve(&mut self, input: &SmoothInput) -> Result<Array2<f64>, EnergyError> {
        input.check_coupling("ArapEnergy::solve", self.n)?;
        let target = input.coupled_target();
        let mut guess = match input.checked_y_prev("ArapEnergy::solve", self.n)? {
            Some(y) if self.warm_start => y.to_owned(),
            _ => target.clone(),
        };
        for _ in 0..self.iterations {
            let rotations = self.core.rotations(guess.view());
            let mut rhs = self.core.rhs(&rotations);
            rhs.scaled_add(self.mu, &target);
            guess = linear::solve(&self.system, rhs.view())?;
        }
        Ok(guess)
    }

    /// `min_R E_arap(R, Y) + mu ||Y - Pi_21 X_1||^2` (NaN on bad input).
    fn energy(&self, input: &SmoothInput, y_21: ArrayView2<f64>) -> f64 {
        self.try_energy(input, y_21).unwrap_or(f64::NAN)
    }
}
