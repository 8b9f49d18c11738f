//! The functional-map updates with an orientation penalty (Ren, Poulenard,
//! Wonka & Ovsjanikov 2018):
//!
//! `E(C) = data(C) + weight * sum_d ||C O_1d - s O_2d C||_F^2`,
//!
//! with `data(C)` the energy of [`crate::fmap_update::fmap_single`] or of
//! the weighted bijective update, `(O_1d, O_2d)` the orientation operators of
//! corresponding descriptors (`fm_spectral::orientation`) and `s = +1`
//! (orientation-preserving maps) or `-1` (orientation-reversing ones).
//!
//! ## Normal equations
//!
//! Both data energies are `tr(C^T S C) - 2 tr(C^T R) + const` with `S = I`
//! (single) or `S = I + w Phi_2^T H_2 Phi_2` (bijective) and `R` their
//! right-hand side, so with `N_1 = sum O_1 O_1^T`, `M_2 = sum O_2^T O_2` the
//! minimizer solves
//!
//! `S C + weight (C N_1 + M_2 C - s sum_d (O_2 C O_1^T + O_2^T C O_1)) = R`.
//!
//! The cross terms couple every entry of C with every other (the Kronecker
//! operator `O_1 (x) O_2` per descriptor), so unlike the unpenalized updates
//! there is no per-row (or per-column) closed form, and it is not a single
//! Sylvester equation either: the solve is conjugate gradients on the
//! k2 k1 unknowns (the operator is symmetric positive definite: S is, the
//! penalty is a sum of squares), warm-started from the unpenalized `C`
//! (`S^-1 R`), each iteration a few k x k products.
//!
//! The penalty acts on the leading `k_o x k_o` block of C (`k_o` the
//! operators' size, when below k): orientation is a low-frequency property,
//! and the cost per iteration stays bounded. Since `S` acts on the columns
//! of C one at a time, only the first `k_o` columns are unknowns; the
//! others keep their unpenalized values.

use crate::EnergyError;
use faer::linalg::solvers::Solve;
use faer::Side;
use fm_mesh::linalg::{faer_view, to_ndarray};
use ndarray::{s, Array2, ArrayView2};

/// The orientation penalty of a functional-map update.
///
/// `ops_1[d]` (k_o1 x k_o1) and `ops_2[d]` (k_o2 x k_o2) are the operators
/// of descriptor d on S1 and S2; for the update of `C_12` (k2 x k1) the
/// leading `min(k1, k_o1)` and `min(k2, k_o2)` blocks are used.
#[derive(Debug, Clone, Copy)]
pub struct OrientationPenalty<'a> {
    /// Operators on S1, one per descriptor.
    pub ops_1: &'a [Array2<f64>],
    /// Operators on S2, same descriptors in the same order.
    pub ops_2: &'a [Array2<f64>],
    /// The penalty weight (>= 0; 0 is the unpenalized update).
    pub weight: f64,
    /// Ask for orientation-reversing maps (`s = -1`).
    pub reversing: bool,
    /// Conjugate-gradient iterations at most.
    pub max_iterations: usize,
    /// Stop when the residual norm falls below this fraction of the
    /// right-hand side's.
    pub tolerance: f64,
}

impl OrientationPenalty<'_> {
    /// The same penalty for the other direction (`C_21`: the roles of the
    /// shapes swapped).
    pub fn swapped(&self) -> Self {
        OrientationPenalty {
            ops_1: self.ops_2,
            ops_2: self.ops_1,
            ..*self
        }
    }

    fn check(&self) -> Result<(), EnergyError> {
        crate::check::weight("OrientationPenalty.weight", self.weight)?;
        if self.ops_1.len() != self.ops_2.len() {
            return Err(EnergyError::ShapeMismatch(format!(
                "OrientationPenalty: {} operators on S1 but {} on S2 (one pair per descriptor)",
                self.ops_1.len(),
                self.ops_2.len()
            )));
        }
        for (d, (o1, o2)) in self.ops_1.iter().zip(self.ops_2).enumerate() {
            let sizes = [o1.nrows(), o1.ncols(), o2.nrows(), o2.ncols()];
            if o1.nrows() != o1.ncols() || o2.nrows() != o2.ncols() {
                return Err(EnergyError::ShapeMismatch(format!(
                    "OrientationPenalty: operator pair {d} is not square ({sizes:?})"
                )));
            }
            if o1.nrows() != self.ops_1[0].nrows() || o2.nrows() != self.ops_2[0].nrows() {
                return Err(EnergyError::ShapeMismatch(format!(
                    "OrientationPenalty: operator pair {d} differs in size from pair 0"
                )));
            }
            crate::check::finite("OrientationPenalty: operator", &o1.view())?;
            crate::check::finite("OrientationPenalty: operator", &o2.view())?;
        }
        Ok(())
    }
}

/// The orientation term alone at `c` (k2 x k1): `weight * sum_d ||C_b O_1d -
/// s O_2d C_b||^2` on the leading block `C_b` (as the penalized updates
/// minimize it).
pub fn orientation_energy(
    c: ArrayView2<'_, f64>,
    penalty: &OrientationPenalty<'_>,
) -> Result<f64, EnergyError> {
    penalty.check()?;
    let Some(block) = Block::new(c.dim(), penalty) else {
        return Ok(0.0);
    };
    let cb = c.slice(s![..block.k2, ..block.k1]);
    let sign = if penalty.reversing { -1.0 } else { 1.0 };
    let mut total = 0.0;
    for (o1, o2) in block.ops(penalty) {
        let r = cb.dot(&o1) - o2.dot(&cb) * sign;
        total += r.iter().map(|v| v * v).sum::<f64>();
    }
    Ok(penalty.weight * total)
}

/// The leading block the penalty acts on.
struct Block {
    k1: usize,
    k2: usize,
}

impl Block {
    fn new((k2, k1): (usize, usize), penalty: &OrientationPenalty<'_>) -> Option<Block> {
        let (o1, o2) = (penalty.ops_1.first()?, penalty.ops_2.first()?);
        let block = Block {
            k1: k1.min(o1.nrows()),
            k2: k2.min(o2.nrows()),
        };
        (block.k1 > 0 && block.k2 > 0 && penalty.weight > 0.0).then_some(block)
    }

    fn ops<'p>(
        &self,
        penalty: &OrientationPenalty<'p>,
    ) -> impl Iterator<Item = (ArrayView2<'p, f64>, ArrayView2<'p, f64>)> {
        let (k1, k2) = (self.k1, self.k2);
        penalty
            .ops_1
            .iter()
            .zip(penalty.ops_2)
            .map(move |(o1, o2)| (o1.slice(s![..k1, ..k1]), o2.slice(s![..k2, ..k2])))
    }
}

/// Minimize `tr(C^T S C) - 2 tr(C^T R) + penalty(C)` over C (k2 x k1):
/// `s_matrix` is S (k2 x k2, symmetric positive definite; `None` for the
/// identity), `rhs` is R (k2 x k1). Returns C and the number of
/// conjugate-gradient iterations taken.
///
/// Errors: shapes that do not agree, a non-finite input, S not positive
/// definite.
pub fn penalized_solve(
    s_matrix: Option<ArrayView2<'_, f64>>,
    rhs: ArrayView2<'_, f64>,
    penalty: &OrientationPenalty<'_>,
) -> Result<(Array2<f64>, usize), EnergyError> {
    penalty.check()?;
    let (k2, k1) = rhs.dim();
    crate::check::finite("penalized_solve: R", &rhs)?;
    // The unpenalized solution S^-1 R: the answer off the block's columns,
    // and the warm start on them.
    let mut c = match s_matrix {
        None => rhs.to_owned(),
        Some(s_mat) => {
            crate::check::shape("penalized_solve: S (k2 x k2)", &s_mat, Some(k2), Some(k2))?;
            crate::check::finite("penalized_solve: S", &s_mat)?;
            let llt = faer_view(&s_mat).llt(Side::Lower).map_err(|_| {
                EnergyError::Numerical(
                    "penalized_solve: S is not positive definite (Cholesky failed)".into(),
                )
            })?;
            let rhs_f = faer_view(&rhs);
            to_ndarray(llt.solve(rhs_f).as_ref())
        }
    };
    let Some(block) = Block::new((k2, k1), penalty) else {
        return Ok((c, 0));
    };
    let sign = if penalty.reversing { -1.0 } else { 1.0 };
    let ops: Vec<_> = block.ops(penalty).collect();
    let n_1: Array2<f64> = ops
        .iter()
        .fold(Array2::zeros((block.k1, block.k1)), |acc, (o1, _)| {
            acc + o1.dot(&o1.t())
        });
    let m_2: Array2<f64> = ops
        .iter()
        .fold(Array2::zeros((block.k2, block.k2)), |acc, (_, o2)| {
            acc + o2.t().dot(o2)
        });
    let cols = block.k1;
    // The operator on the unknown columns X = C[:, ..cols] (k2 x cols).
    let apply = |x: &Array2<f64>| -> Array2<f64> {
        let mut out = match s_matrix {
            None => x.clone(),
            Some(s_mat) => s_mat.dot(x),
        };
        let xb = x.slice(s![..block.k2, ..]);
        let mut pen = xb.dot(&n_1) + m_2.dot(&xb);
        for (o1, o2) in &ops {
            let cross = o2.dot(&xb).dot(&o1.t()) + o2.t().dot(&xb).dot(o1);
            pen.scaled_add(-sign, &cross);
        }
        out.slice_mut(s![..block.k2, ..])
            .scaled_add(penalty.weight, &pen);
        out
    };
    let b = rhs.slice(s![.., ..cols]).to_owned();
    let mut x = c.slice(s![.., ..cols]).to_owned();
    let mut r = &b - &apply(&x);
    let b_norm = b.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
    let mut p = r.clone();
    let mut rr: f64 = r.iter().map(|v| v * v).sum();
    let mut iterations = 0;
    while iterations < penalty.max_iterations && rr.sqrt() > penalty.tolerance * b_norm {
        let ap = apply(&p);
        let pap: f64 = (&p * &ap).sum();
        // Not positive (or NaN): the direction carries no curvature.
        if pap.is_nan() || pap <= 0.0 {
            break;
        }
        let alpha = rr / pap;
        x.scaled_add(alpha, &p);
        r.scaled_add(-alpha, &ap);
        let rr_new: f64 = r.iter().map(|v| v * v).sum();
        p = &r + &(&p * (rr_new / rr));
        rr = rr_new;
        iterations += 1;
    }
    c.slice_mut(s![.., ..cols]).assign(&x);
    crate::check::finite("penalized_solve: C", &c.view())?;
    Ok((c, iterations))
}

/// [`crate::fmap_update::fmap_single`] with the orientation penalty:
/// `C_12` (k2 x k1) minimizing `||C - Phi_2^T A_2 Pi_21 Phi_1||^2 +
/// penalty`, and the conjugate-gradient iterations taken. Arguments as
/// `fmap_single`; `penalty` as S1 -> S2.
pub fn fmap_single_oriented(
    p2p_21: &[usize],
    phi_1: ArrayView2<'_, f64>,
    phi_2: ArrayView2<'_, f64>,
    mass_2: &[f64],
    penalty: &OrientationPenalty<'_>,
) -> Result<(Array2<f64>, usize), EnergyError> {
    let rhs = crate::fmap_update::fmap_single(p2p_21, phi_1, phi_2, mass_2)?;
    penalized_solve(None, rhs.view(), penalty)
}

/// `(C_12, C_21)`.
pub type FmapPair = (Array2<f64>, Array2<f64>);

/// [`crate::fmap_update::fmap_bijective_pair`] with the orientation
/// penalty: `(C_12, C_21)` (k2 x k1, k1 x k2), each minimizing its
/// bijective energy plus the penalty (for `C_21` with the roles of the
/// operators swapped, [`OrientationPenalty::swapped`]), and the
/// conjugate-gradient iterations of both. Arguments as
/// `fmap_bijective_pair`: `maps` = `(p2p_12, p2p_21)`, `bases` =
/// `(phi_1, phi_2)`, `masses` = `(mass_1, mass_2)`; `penalty` as S1 -> S2.
pub fn fmap_bijective_pair_oriented(
    maps: (&[usize], &[usize]),
    bases: (ArrayView2<'_, f64>, ArrayView2<'_, f64>),
    masses: (&[f64], &[f64]),
    w: f64,
    penalty: &OrientationPenalty<'_>,
) -> Result<(FmapPair, usize), EnergyError> {
    crate::fmap_update::check_bijective_inputs(maps, bases, masses, w)?;
    let [(s_12, rhs_12), (s_21, rhs_21)] =
        crate::fmap_update::bijective_pair_systems(maps, bases, masses, w);
    let swapped = penalty.swapped();
    let (res_12, res_21) = rayon::join(
        || penalized_solve(Some(s_12.view()), rhs_12.view(), penalty),
        || penalized_solve(Some(s_21.view()), rhs_21.view(), &swapped),
    );
    let ((c_12, it_12), (c_21, it_21)) = (res_12?, res_21?);
    Ok(((c_12, c_21), it_12 + it_21))
}

#[cfg(test)]
mod tests {
    use super::*;
    use fm_test_support::random_matrix;

    fn antisymmetric(k: usize, seed: u64) -> Array2<f64> {
        let a = random_matrix(k, k, seed);
        &a - &a.t()
    }

    /// The full energy `tr(C^T S C) - 2 tr(C^T R) + penalty`.
    fn energy(
        c: &Array2<f64>,
        s_mat: Option<&Array2<f64>>,
        rhs: &Array2<f64>,
        pen: &OrientationPenalty,
    ) -> f64 {
        let sc = match s_mat {
            None => c.clone(),
            Some(s) => s.dot(c),
        };
        (c * &sc).sum() - 2.0 * (c * rhs).sum() + orientation_energy(c.view(), pen).unwrap()
    }

    /// Dense normal equations over every entry of C (k2 k1 unknowns), built
    /// from the energy's exact quadratic form: the reference solution.
    fn dense_solve(
        s_mat: Option<&Array2<f64>>,
        rhs: &Array2<f64>,
        pen: &OrientationPenalty,
    ) -> Array2<f64> {
        let (k2, k1) = rhs.dim();
        let n = k2 * k1;
        let unit = |e: usize| {
            let mut m = Array2::<f64>::zeros((k2, k1));
            m[[e / k1, e % k1]] = 1.0;
            m
        };
        let zero = Array2::<f64>::zeros((k2, k1));
        let quad = |a: &Array2<f64>| energy(a, s_mat, &zero, pen);
        // Hessian of the quadratic part by polarization, exact for quadratics.
        let mut h = faer::Mat::<f64>::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                let (ei, ej) = (unit(i), unit(j));
                let both = quad(&(&ei + &ej));
                h[(i, j)] = both - quad(&ei) - quad(&ej);
            }
        }
        let b = faer::Mat::<f64>::from_fn(n, 1, |i, _| 2.0 * rhs[[i / k1, i % k1]]);
        let x = h.partial_piv_lu().solve(&b);
        Array2::from_shape_fn((k2, k1), |(i, j)| x[(i * k1 + j, 0)])
    }

    #[test]
    fn conjugate_gradients_reach_the_dense_solution() {
        let (k2, k1) = (7, 6);
        let ops_1: Vec<_> = (0..3).map(|d| antisymmetric(4, 10 + d)).collect();
        let ops_2: Vec<_> = (0..3).map(|d| antisymmetric(5, 20 + d)).collect();
        let g = random_matrix(k2, k2, 3);
        let s_mat = Array2::<f64>::eye(k2) + g.t().dot(&g);
        let rhs = random_matrix(k2, k1, 4);
        for reversing in [false, true] {
            for s_opt in [None, Some(&s_mat)] {
                let pen = OrientationPenalty {
                    ops_1: &ops_1,
                    ops_2: &ops_2,
                    weight: 0.7,
                    reversing,
                    max_iterations: 500,
                    tolerance: 1e-13,
                };
                let (c, iterations) =
                    penalized_solve(s_opt.map(|s| s.view()), rhs.view(), &pen).unwrap();
                assert!(iterations > 0);
                let dense = dense_solve(s_opt, &rhs, &pen);
                let gap = (&c - &dense).iter().fold(0.0f64, |m, v| m.max(v.abs()));
                assert!(
                    gap < 1e-9,
                    "reversing {reversing}: |C_cg - C_dense| = {gap}"
                );
                // Columns beyond the operators' size keep the unpenalized values.
                let plain = match s_opt {
                    None => rhs.clone(),
                    Some(_) => {
                        penalized_solve(
                            s_opt.map(|s| s.view()),
                            rhs.view(),
                            &OrientationPenalty { weight: 0.0, ..pen },
                        )
                        .unwrap()
                        .0
                    }
                };
                for j in 4..k1 {
                    for i in 0..k2 {
                        assert!((c[[i, j]] - plain[[i, j]]).abs() < 1e-12);
                    }
                }
            }
        }
    }

    #[test]
    fn the_penalty_lowers_the_commutator_and_zero_weight_changes_nothing() {
        let k = 6;
        let ops: Vec<_> = (0..2).map(|d| antisymmetric(k, 40 + d)).collect();
        let rhs = random_matrix(k, k, 5);
        let pen = |weight: f64| OrientationPenalty {
            ops_1: &ops,
            ops_2: &ops,
            weight,
            reversing: false,
            max_iterations: 200,
            tolerance: 1e-12,
        };
        let (c0, it0) = penalized_solve(None, rhs.view(), &pen(0.0)).unwrap();
        assert_eq!(it0, 0);
        assert_eq!(c0, rhs);
        let comm = |c: &Array2<f64>| orientation_energy(c.view(), &pen(1.0)).unwrap();
        let (c1, _) = penalized_solve(None, rhs.view(), &pen(10.0)).unwrap();
        assert!(
            comm(&c1) < 0.2 * comm(&c0),
            "{} vs {}",
            comm(&c1),
            comm(&c0)
        );
        // The identity commutes with every operator: it is a fixed point.
        let eye = Array2::<f64>::eye(k);
        let (c_eye, _) = penalized_solve(None, eye.view(), &pen(10.0)).unwrap();
        assert!((&c_eye - &eye).iter().all(|v| v.abs() < 1e-10));
    }

    #[test]
    fn mismatched_inputs_are_errors() {
        let ops_1 = vec![antisymmetric(3, 1)];
        let ops_2 = vec![antisymmetric(3, 2), antisymmetric(3, 3)];
        let pen = OrientationPenalty {
            ops_1: &ops_1,
            ops_2: &ops_2,
            weight: 1.0,
            reversing: false,
            max_iterations: 10,
            tolerance: 1e-10,
        };
        let rhs = random_matrix(3, 3, 4);
        assert!(penalized_solve(None, rhs.view(), &pen).is_err());
        let pen = OrientationPenalty {
            ops_2: &ops_2[..1],
            ..pen
        };
        let not_spd = -Array2::<f64>::eye(3);
        assert!(penalized_solve(Some(not_spd.view()), rhs.view(), &pen).is_err());
        let wrong = Array2::<f64>::eye(4);
        assert!(penalized_solve(Some(wrong.view()), rhs.view(), &pen).is_err());
    }
}
