//! Non-rigid ICP (Amberg et al. 2007) as a smoothness energy ("Ours w/
//! nICP", docs/algorithm.md section 5, energy 4, the seed's eq. 1).
//!
//! The unknowns are per-vertex affine transforms `D_j` (4 x 3) of S2, stacked
//! in `D` (4 n2 x 3, rows `4j..4j+4` for vertex j); the deformed vertex is
//! `y_j = [x_j 1] D_j`, i.e. `Y = [X_2 1] o D`. The energy is
//!
//! `E(D) = sum_ij w_ij ||G (D_i - D_j)||_F^2 + mu sum_j a_j ||[x_j 1] D_j - (Pi_21 X_1)_j||^2`
//!
//! with the cotan weights `w_ij = -W_ij` of S2 (the seed: cotan is more
//! stable than the original graph Laplacian), `G = diag(1, 1, 1, gamma)`
//! (`gamma` = skew weight, Amberg's translation weight), `mu = couple_weight
//! / smooth_weight`, data weights `a_j` = 1 (reference) or `A_2[j]`
//! (`nicp_area_weighted`, the seed's eq. 1). The stiffness equals
//! `sum_k g_k^2 d_k^T W d_k` over the 12 scalar fields `d_k` of D, so its
//! matrix is `W ⊗ G^2`; the normal equations
//! `(W ⊗ G^2 + mu diag_j(a_j x~_j x~_j^T)) D = mu [a_j x~_j t_j^T]_j`
//! form a sparse SPD 4 n2 x 4 n2 system whose matrix does not depend on the
//! map: it is factored once, at construction.
//!
//! Difference from the reference (`stiffness_matrix_cotan`): its incidence
//! matrix holds `w_ij` itself, so `||M G D||^2` weighs the edges by
//! `w_ij^2`; we follow docs/algorithm.md (`w_ij`), the weights of the Dirichlet
//! energy. Landmarks, border skipping, normals and the inner
//! correspondence updates of the original are left out, as in the seed.
//!
//! `energy(Y)` takes positions, not transforms: it is
//! `min_{D : [X_2 1] o D = Y} E(D)`, the energy that `solve` minimizes over
//! Y. That constrained minimum is an SPD 3 n2 x 3 n2 solve (D restricted per
//! vertex to the affine family through `y_j`), factored on the first call.
//! Both systems are singular when S2 is planar (the out-of-plane rows of the
//! transforms are then free): they return a [`EnergyError::Numerical`].

use super::dirichlet::weighted_sq_distance;
use super::linear;
use super::registry::EnergyParams;
use super::{check_laplacian, EnergyDomain, SmoothInput, SmoothParams, SmoothnessEnergy};
use crate::check;
use crate::EnergyError;
use fm_mesh::linalg::SpdFactor;
use fm_mesh::{Laplacian, TriMesh};
use ndarray::{Array2, ArrayView2};
use sprs::CsMat;
use std::sync::OnceLock;

/// nICP's own parameters.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NicpParams {
    /// The weight `gamma` of the translation row: the stiffness is
    /// `sum_ij w_ij ||G (D_i - D_j)||_F^2`, `G = diag(1, 1, 1, gamma)`
    /// (Amberg et al.), so translation differences weigh `gamma^2`. > 0;
    /// 1e3 in the reference.
    pub skew_weight: f64,
    /// Weight the data term by S2's vertex areas `A_2` (the seed's eq. 1
    /// writes `||D o X - Pi X||^2_A`) instead of uniformly (the reference
    /// code, whose tuned weights assume it).
    pub area_weighted: bool,
}

impl Default for NicpParams {
    fn default() -> Self {
        NicpParams {
            skew_weight: 1e3,
            area_weighted: false,
        }
    }
}

impl EnergyParams for NicpParams {
    const NAME: &'static str = "nicp";
    const SUMMARY: &'static str = "non-rigid ICP (Amberg et al. 2007)";
    const LEGACY_KEYS: &'static [(&'static str, &'static str)] = &[
        ("nicp_skew_weight", "skew_weight"),
        ("nicp_area_weighted", "area_weighted"),
    ];

    /// smoothFM v1 `zoomout_nicp.yml`: smooth 1, couple 1, skew 1e3, cotan
    /// stiffness, uniform data term, `gamma` from 0.15 to 1.5.
    fn reference() -> SmoothParams {
        SmoothParams::reference_base(NicpParams::default())
    }

    /// The seed's section 5: coupling 1e-2, `gamma` from 0.1 to 1 (skew 1e3
    /// from the reference: the seed does not give it).
    fn paper() -> SmoothParams {
        SmoothParams {
            couple_weight: 1e-2,
            ..SmoothParams::paper_base(NicpParams::default())
        }
    }

    fn validate(&self) -> Result<(), EnergyError> {
        check::positive("nicp.skew_weight", self.skew_weight)
    }

    fn build(
        &self,
        params: &SmoothParams,
        domain: &EnergyDomain<'_>,
    ) -> Result<Box<dyn SmoothnessEnergy>, EnergyError> {
        let data_weights = if self.area_weighted {
            domain.laplacian.mass.clone()
        } else {
            vec![1.0; domain.mesh.n_vertices()]
        };
        Ok(Box::new(NicpEnergy::new(
            domain.mesh,
            domain.laplacian,
            params.mu()?,
            self.skew_weight,
            data_weights,
        )?))
    }
}

/// Non-rigid ICP on S2, its 4 n2 x 4 n2 normal equations factored once.
pub struct NicpEnergy {
    n: usize,
    /// `[x_j 1]` per vertex of S2.
    homogeneous: Vec<[f64; 4]>,
    stiffness: CsMat<f64>,
    /// `g_k^2` for the four rows of a transform.
    row_weights: [f64; 4],
    mu: f64,
    data_weights: Vec<f64>,
    system: SpdFactor,
    constrained: OnceLock<Result<SpdFactor, String>>,
    transforms: Option<Array2<f64>>,
}

impl NicpEnergy {
    /// `mesh_2`: S2 (n2 vertices, the undeformed positions); `laplacian_2`:
    /// its cotan `W_2` (n2 x n2, CSC); `mu > 0`; `skew_weight > 0` (gamma);
    /// `data_weights`: n2 entries >= 0 (1 for the reference, `A_2` for the seed).
    pub fn new(
        mesh_2: &TriMesh,
        laplacian_2: &Laplacian,
        mu: f64,
        skew_weight: f64,
        data_weights: Vec<f64>,
    ) -> Result<Self, EnergyError> {
        let n = check_laplacian(
            "NicpEnergy: laplacian_2",
            laplacian_2,
            Some(mesh_2.n_vertices()),
        )?;
        check::positive("NicpEnergy: mu", mu)?;
        check::positive("NicpEnergy: skew_weight", skew_weight)?;
        check::len("NicpEnergy: data_weights (n2)", &data_weights, n)?;
        check::mass("NicpEnergy: data_weights", &data_weights)?;
        let homogeneous: Vec<[f64; 4]> = mesh_2
            .vertices()
            .iter()
            .map(|p| [p[0], p[1], p[2], 1.0])
            .collect();
        let row_weights = [1.0, 1.0, 1.0, skew_weight * skew_weight];
        let stiffness = laplacian_2.stiffness.clone();
        let mut triplets = Vec::with_capacity(4 * stiffness.nnz() + 16 * n);
        for (col, column) in stiffness.outer_iterator().enumerate() {
            for (row, &w) in column.iter() {
                for (k, &g2) in row_weights.iter().enumerate() {
                    triplets.push((4 * row + k, 4 * col + k, w * g2));
                }
            }
        }
        for (j, (x, &a)) in homogeneous.iter().zip(&data_weights).enumerate() {
            for r in 0..4 {
                for c in 0..4 {
                    triplets.push((4 * j + r, 4 * j + c, mu * a * x[r] * x[c]));
                }
            }
        }
        let system = linear::factor(
            "nICP normal equations (W_2 ⊗ G^2 + mu data); is S2 planar?",
            4 * n,
            triplets,
        )?;
        Ok(NicpEnergy {
            n,
            homogeneous,
            stiffness,
            row_weights,
            mu,
            data_weights,
            system,
            constrained: OnceLock::new(),
            transforms: None,
        })
    }

    /// `mu = couple_weight / smooth_weight`.
    pub fn mu(&self) -> f64 {
        self.mu
    }

    /// The transforms `D` (4 n2 x 3) found by the last `solve` (None before).
    pub fn transforms(&self) -> Option<ArrayView2<'_, f64>> {
        self.transforms.as_ref().map(|d| d.view())
    }

    /// `[X_2 1] o D`: the deformed positions (n2 x 3) of transforms `d` (4 n2 x 3).
    pub fn apply(&self, d: ArrayView2<f64>) -> Result<Array2<f64>, EnergyError> {
        check::shape(
            "NicpEnergy::apply: transforms (4 n2 x 3)",
            &d,
            Some(4 * self.n),
            Some(3),
        )?;
        Ok(Array2::from_shape_fn((self.n, 3), |(j, c)| {
            (0..4)
                .map(|k| self.homogeneous[j][k] * d[[4 * j + k, c]])
                .sum()
        }))
    }

    /// `sum_ij w_ij ||G (D_i - D_j)||_F^2` for transforms `d` (4 n2 x 3, checked by the caller).
    fn stiffness_value(&self, d: ArrayView2<f64>) -> f64 {
        let mut total = 0.0;
        for (col, column) in self.stiffness.outer_iterator().enumerate() {
            for (row, &w) in column.iter() {
                for (k, &g2) in self.row_weights.iter().enumerate() {
                    total += w * g2 * d.row(4 * row + k).dot(&d.row(4 * col + k));
                }
            }
        }
        total
    }

    /// `E(D)` of transforms `d` (4 n2 x 3), the quadratic the solve minimizes exactly.
    pub fn energy_of_transforms(
        &self,
        input: &SmoothInput,
        d: ArrayView2<f64>,
    ) -> Result<f64, EnergyError> {
        input.check_coupling("NicpEnergy::energy_of_transforms", self.n)?;
        let y = self.apply(d)?;
        let target = input.coupled_target();
        Ok(self.stiffness_value(d)
            + self.mu * weighted_sq_distance(y.view(), target.view(), &self.data_weights))
    }

    /// The constrained system: D_j = x~_j y_j^T / |x~_j|^2 + N_j Z_j, N_j an
    /// orthonormal basis (4 x 3) of x~_j's orthogonal complement.
    fn constrained_system(&self) -> Result<&SpdFactor, EnergyError> {
        self.constrained
            .get_or_init(|| {
                let bases: Vec<[[f64; 4]; 3]> =
                    self.homogeneous.iter().map(|x| null_basis(*x)).collect();
                let mut triplets = Vec::with_capacity(9 * self.stiffness.nnz());
                for (col, column) in self.stiffness.outer_iterator().enumerate() {
                    for (row, &w) in column.iter() {
                        for a in 0..3 {
                            for b in 0..3 {
                                let v = w * weighted_dot(
                                    &bases[row][a],
                                    &bases[col][b],
                                    &self.row_weights,
                                );
                                triplets.push((3 * row + a, 3 * col + b, v));
                            }
                        }
                    }
                }
                linear::factor(
                    "nICP constrained stiffness (energy of positions); is S2 planar?",
                    3 * self.n,
                    triplets,
                )
                .map_err(|e| e.to_string())
            })
            .as_ref()
            .map_err(|e| EnergyError::Numerical(e.clone()))
    }

    /// The transforms of least stiffness with `[X_2 1] o D = y` (y n2 x 3).
    pub fn transforms_through(&self, y: ArrayView2<f64>) -> Result<Array2<f64>, EnergyError> {
        check::shape(
            "NicpEnergy::transforms_through: y (n2 x 3)",
            &y,
            Some(self.n),
            Some(3),
        )?;
        let system = self.constrained_system()?;
        let bases: Vec<[[f64; 4]; 3]> = self.homogeneous.iter().map(|x| null_basis(*x)).collect();
        // Particular solution d0_j = x~_j y_j^T / |x~_j|^2.
        let mut d = Array2::zeros((4 * self.n, 3));
        for (j, x) in self.homogeneous.iter().enumerate() {
            let sq: f64 = x.iter().map(|v| v * v).sum();
            for k in 0..4 {
                for c in 0..3 {
                    d[[4 * j + k, c]] = x[k] * y[[j, c]] / sq;
                }
            }
        }
        // rhs = -N^T (W ⊗ G^2) d0.
        let mut rhs = Array2::zeros((3 * self.n, 3));
        for (col, column) in self.stiffness.outer_iterator().enumerate() {
            for (row, &w) in column.iter() {
                for (a, basis) in bases[row].iter().enumerate() {
                    for c in 0..3 {
                        let v: f64 = (0..4)
                            .map(|k| basis[k] * self.row_weights[k] * d[[4 * col + k, c]])
                            .sum();
                        rhs[[3 * row + a, c]] -= w * v;
                    }
                }
            }
        }
        let z = linear::solve(system, rhs.view())?;
        for (j, basis) in bases.iter().enumerate() {
            for (a, b) in basis.iter().enumerate() {
                for k in 0..4 {
                    for c in 0..3 {
                        d[[4 * j + k, c]] += b[k] * z[[3 * j + a, c]];
                    }
                }
            }
        }
        Ok(d)
    }

    fn try_energy(&self, input: &SmoothInput, y_21: ArrayView2<f64>) -> Result<f64, EnergyError> {
        input.check_coupling("NicpEnergy::energy", self.n)?;
        let d = self.transforms_through(y_21)?;
        let target = input.coupled_target();
        Ok(self.stiffness_value(d.view())
            + self.mu * weighted_sq_distance(y_21, target.view(), &self.data_weights))
    }
}

fn weighted_dot(a: &[f64; 4], b: &[f64; 4], w: &[f64; 4]) -> f64 {
    (0..4).map(|k| a[k] * w[k] * b[k]).sum()
}

/// An orthonormal basis of the complement of `x` in R^4 (x != 0): the
/// columns `k != m` of the Householder reflector sending `x` to a multiple
/// of `e_m`, m the largest entry of `x`.
fn null_basis(x: [f64; 4]) -> [[f64; 4]; 3] {
    let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    let v: [f64; 4] = std::array::from_fn(|k| x[k] / norm);
    let m = (0..4)
        .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
        .unwrap_or(3);
    let s = if v[m] >= 0.0 { 1.0 } else { -1.0 };
    let mut u = v;
    u[m] += s;
    let uu: f64 = u.iter().map(|t| t * t).sum();
    let mut out = [[0.0; 4]; 3];
    for (slot, k) in (0..4).filter(|&k| k != m).enumerate() {
        out[slot] = std::array::from_fn(|r| f64::from(u8::from(r == k)) - 2.0 * u[r] * u[k] / uu);
    }
    out
}

impl SmoothnessEnergy for NicpEnergy {
    fn name(&self) -> &'static str {
        "nicp"
    }

    /// Solve the normal equations for D (kept, see [`NicpEnergy::transforms`]);
    /// returns `Y_21 = [X_2 1] o D` (n2 x 3).
    fn solve(&mut self, input: &SmoothInput) -> Result<Array2<f64>, EnergyError> {
        input.check_coupling("NicpEnergy::solve", self.n)?;
        let target = input.coupled_target();
        let mut rhs = Array2::zeros((4 * self.n, 3));
        for (j, (x, &a)) in self.homogeneous.iter().zip(&self.data_weights).enumerate() {
            for k in 0..4 {
                for c in 0..3 {
                    rhs[[4 * j + k, c]] = self.mu * a * x[k] * target[[j, c]];
                }
            }
        }
        let d = linear::solve(&self.system, rhs.view())?;
        let y = self.apply(d.view())?;
        self.transforms = Some(d);
        Ok(y)
    }

    /// `min_{D : [X_2 1] o D = Y} E(D)` (NaN on bad input or a planar S2).
    fn energy(&self, input: &SmoothInput, y_21: ArrayView2<f64>) -> f64 {
        self.try_energy(input, y_21).unwrap_or(f64::NAN)
    }
}
