//! Smooth Shells (Eisenberger et al. 2020) as a smoothness energy ("Ours w/
//! Shells", docs/algorithm.md section 5, energy 5, the seed's section 1.2.1).
//!
//! The deformation is restricted to the first K basis functions of S2:
//! `Y = X_2 + Phi_2 D`, D (K x 3), and
//!
//! `E(Y) = min_R E_arap(R, Y) + mu ||Y - Pi_21 X_1||^2_{A_2}`
//!
//! (ARAP smoothness of the deformed shape, area-weighted coupling; `E_arap`
//! as in the module `rigid`). For fixed rotations the minimizer over D
//! solves the K x K system
//! `(Phi_2^T (W_2 + mu A_2) Phi_2) D = Phi_2^T (b(R) - W_2 X_2 + mu A_2 (Pi_21 X_1 - X_2))`,
//! whose matrix depends on S2 only: computed and Cholesky-factored once, at
//! construction (with the eigenbasis it is `Lambda + mu I`, but any basis
//! works). The reference code has no Smooth Shells (its call is commented
//! out); the seed's original-work extras (projected coordinates, features,
//! normals) are left out.
//!
//! One solve = `local_global_iterations` of: rotations from the guess, then
//! the K x K solve. The first guess is the projection of `Pi_21 X_1` on the
//! deformation space, `X_2 + Phi_2 Phi_2^T A_2 (Pi_21 X_1 - X_2)` (or of
//! `y_prev` with `warm_start`), so that the guess is a feasible point and the
//! energy cannot increase from it.

use super::registry::EnergyParams;
use super::rigid::{ArapCore, Rotation};
use super::{check_laplacian, EnergyDomain, SmoothInput, SmoothParams, SmoothnessEnergy};
use crate::check;
use crate::EnergyError;
use faer::linalg::solvers::{Llt, Solve};
use faer::Side;
use fm_mesh::linalg::{faer_sparse_view, faer_view, to_ndarray};
use fm_mesh::{Laplacian, TriMesh};
use ndarray::{Array2, ArrayView2};

/// Smooth Shells' default K (our choice: neither the seed nor the reference
/// code gives it).
pub const SHELLS_DEFAULT_K: usize = 50;

/// Smooth Shells' own parameters.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShellsParams {
    /// Number K of basis functions of the deformation space (>= 1, at most
    /// the basis size).
    pub k: usize,
    /// Local/global iterations per solve (>= 1).
    pub local_global_iterations: usize,
    /// Start the local step from `y_prev` when the input carries one.
    pub warm_start: bool,
}

impl Default for ShellsParams {
    fn default() -> Self {
        ShellsParams {
            k: SHELLS_DEFAULT_K,
            local_global_iterations: 1,
            warm_start: false,
        }
    }
}

impl EnergyParams for ShellsParams {
    const NAME: &'static str = "shells";
    const SUMMARY: &'static str = "Smooth Shells (Eisenberger et al. 2020)";
    const LEGACY_KEYS: &'static [(&'static str, &'static str)] = &[
        ("shells_k", "k"),
        ("local_global_iterations", "local_global_iterations"),
        ("warm_start", "warm_start"),
    ];

    /// Smooth Shells is not in the reference code: the seed's section 5
    /// (smooth 1, coupling 1e-3, `gamma` from 0.1 to 1), K = 50.
    fn reference() -> SmoothParams {
        SmoothParams {
            couple_weight: 1e-3,
            ..SmoothParams::paper_base(ShellsParams::default())
        }
    }

    fn validate(&self) -> Result<(), EnergyError> {
        if self.k == 0 || self.local_global_iterations == 0 {
            return Err(EnergyError::InvalidParameter(format!(
                "shells.k = {} and shells.local_global_iterations = {} must be >= 1",
                self.k, self.local_global_iterations
            )));
        }
        Ok(())
    }

    fn basis_size(&self) -> usize {
        self.k
    }

    fn with_basis_size(&self, k: usize) -> Self {
        ShellsParams {
            k: self.k.min(k),
            ..self.clone()
        }
    }

    fn build(
        &self,
        params: &SmoothParams,
        domain: &EnergyDomain<'_>,
    ) -> Result<Box<dyn SmoothnessEnergy>, EnergyError> {
        let basis = domain.basis.ok_or_else(|| {
            EnergyError::InvalidParameter(
                "make_energy: Smooth Shells needs the basis of S2 (basis_2 was None)".into(),
            )
        })?;
        let phi = basis.truncated(self.k)?;
        Ok(Box::new(ShellsEnergy::new(
            domain.mesh,
            domain.laplacian,
            phi,
            params.mu()?,
            self.local_global_iterations,
            self.warm_start,
        )?))
    }
}

/// Smooth Shells on S2 with a K-dimensional deformation space, its K x K
/// matrix factored once.
pub struct ShellsEnergy {
    core: ArapCore,
    n: usize,
    rest: Array2<f64>,
    phi: Array2<f64>,
    mass: Vec<f64>,
    /// `W_2 X_2` (n2 x 3).
    stiff_rest: Array2<f64>,
    mu: f64,
    iterations: usize,
    warm_start: bool,
    system: Llt<f64>,
    coefficients: Option<Array2<f64>>,
}

impl ShellsEnergy {
    /// `mesh_2`: S2 (n2 vertices); `laplacian_2`: its `W_2` (CSC) and `A_2`;
    /// `phi`: n2 x K, the first K basis functions (A-orthonormal expected by
    /// the starting projection only); `mu > 0`; `iterations >= 1`.
    pub fn new(
        mesh_2: &TriMesh,
        laplacian_2: &Laplacian,
        phi: ArrayView2<f64>,
        mu: f64,
        iterations: usize,
        warm_start: bool,
    ) -> Result<Self, EnergyError> {
        let n = check_laplacian(
            "ShellsEnergy: laplacian_2",
            laplacian_2,
            Some(mesh_2.n_vertices()),
        )?;
        check::shape("ShellsEnergy: phi (n2 x K)", &phi, Some(n), None)?;
        check::finite("ShellsEnergy: phi", &phi)?;
        check::positive("ShellsEnergy: mu", mu)?;
        if phi.ncols() == 0 || iterations == 0 {
            return Err(EnergyError::InvalidParameter(format!(
                "ShellsEnergy: K = {} and local_global_iterations = {iterations} must both be >= 1",
                phi.ncols()
            )));
        }
        let w = faer_sparse_view(&laplacian_2.stiffness);
        let phi_f = faer_view(&phi);
        // Phi^T (W + mu A) Phi, K x K.
        let w_phi = w * phi_f;
        let mut a_phi = phi.to_owned();
        for (mut row, &a) in a_phi.rows_mut().into_iter().zip(&laplacian_2.mass) {
            row *= mu * a;
        }
        let a_phi_view = a_phi.view();
        let matrix = phi_f.transpose() * (w_phi + faer_view(&a_phi_view));
        let system = matrix.llt(Side::Lower).map_err(|e| {
            EnergyError::Numerical(format!(
                "ShellsEnergy: Phi^T (W_2 + mu A_2) Phi is not positive definite ({e:?}); \
                 are the basis columns independent?"
            ))
        })?;
        let rest = mesh_2.vertex_view().to_owned();
        let rest_view = rest.view();
        let stiff_rest = to_ndarray((w * faer_view(&rest_view)).as_ref());
        Ok(ShellsEnergy {
            core: ArapCore::new(mesh_2.vertex_view(), &laplacian_2.stiffness),
            n,
            stiff_rest,
            rest,
            phi: phi.to_owned(),
            mass: laplacian_2.mass.clone(),
            mu,
            iterations,
            warm_start,
            system,
            coefficients: None,
        })
    }

    /// `mu = couple_weight / smooth_weight`.
    pub fn mu(&self) -> f64 {
        self.mu
    }

    /// K, the size of the deformation space.
    pub fn k(&self) -> usize {
        self.phi.ncols()
    }

    /// The coefficients D (K x 3) found by the last `solve` (None before).
    pub fn coefficients(&self) -> Option<ArrayView2<'_, f64>> {
        self.coefficients.as_ref().map(|d| d.view())
    }

    /// `X_2 + Phi_2 D` (n2 x 3) for coefficients `d` (K x 3).
    pub fn deformed(&self, d: ArrayView2<f64>) -> Result<Array2<f64>, EnergyError> {
        check::shape(
            "ShellsEnergy::deformed: D (K x 3)",
            &d,
            Some(self.k()),
            Some(3),
        )?;
        Ok(&self.rest + &check::matmul(self.phi.view(), d))
    }

    /// The local step: rotations (one per vertex of S2) minimizing `E_arap(., y)`, y n2 x 3.
    pub fn rotations(&self, y: ArrayView2<f64>) -> Result<Vec<Rotation>, EnergyError> {
        self.core.checked_rotations("ShellsEnergy", y)
    }

    /// `E_arap(R, y) + mu ||y - Pi_21 X_1||^2_{A_2}` for given rotations.
    pub fn energy_with_rotations(
        &self,
        input: &SmoothInput,
        rotations: &[Rotation],
        y_21: ArrayView2<f64>,
    ) -> Result<f64, EnergyError> {
        self.core.coupled_energy(
            "ShellsEnergy",
            input,
            (rotations, y_21),
            self.mu,
            &self.mass,
        )
    }

    /// The point of the deformation space nearest (in the A_2 norm, for an
    /// A-orthonormal basis) to `y`: `X_2 + Phi Phi^T A_2 (y - X_2)`; returns its D.
    fn project(&self, y: ArrayView2<f64>) -> Array2<f64> {
        let offset = check::scale_rows(&y - &self.rest, &self.mass);
        check::matmul_tn(self.phi.view(), offset.view())
    }

    fn try_energy(&self, input: &SmoothInput, y_21: ArrayView2<f64>) -> Result<f64, EnergyError> {
        let rotations = self.rotations(y_21)?;
        self.energy_with_rotations(input, &rotations, y_21)
    }
}

impl SmoothnessEnergy for ShellsEnergy {
    fn name(&self) -> &'static str {
        "shells"
    }

    /// Local/global iterations in the deformation space; keeps D (see
    /// [`ShellsEnergy::coefficients`]) and returns `Y_21 = X_2 + Phi_2 D` (n2 x 3).
    fn solve(&mut self, input: &SmoothInput) -> Result<Array2<f64>, EnergyError> {
        input.check_coupling("ShellsEnergy::solve", self.n)?;
        let target = input.coupled_target();
        let start = match input.checked_y_prev("ShellsEnergy::solve", self.n)? {
            Some(y) if self.warm_start => self.project(y),
            _ => self.project(target.view()),
        };
        let mut d = start;
        let mut y = self.deformed(d.view())?;
        // mu A_2 (Pi_21 X_1 - X_2) - W_2 X_2: the part of the rhs fixed within a solve.
        let mut fixed = check::scale_rows(&target - &self.rest, &self.mass);
        fixed *= self.mu;
        fixed -= &self.stiff_rest;
        for _ in 0..self.iterations {
            let rotations = self.core.rotations(y.view());
            let rhs = self.core.rhs(&rotations) + &fixed;
            let projected = check::matmul_tn(self.phi.view(), rhs.view());
            let projected_view = projected.view();
            d = to_ndarray(self.system.solve(faer_view(&projected_view)).as_ref());
            check::finite("ShellsEnergy::solve: D", &d.view())?;
            y = self.deformed(d.view())?;
        }
        self.coefficients = Some(d);
        Ok(y)
    }

    /// `min_R E_arap(R, Y) + mu ||Y - Pi_21 X_1||^2_{A_2}` (NaN on bad input).
    fn energy(&self, input: &SmoothInput, y_21: ArrayView2<f64>) -> f64 {
        self.try_energy(input, y_21).unwrap_or(f64::NAN)
    }
}
