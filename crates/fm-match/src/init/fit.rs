//! The descriptor fit of the initial functional map (pyFM's
//! `FunctionalMapping.fit`): the descriptors, the energy of
//! [`super::FitOptions`] and its two minimizers (pyFM's L-BFGS-B, and the
//! exact minimizer of the quadratic).

use super::{bases, DescriptorKind, FitOptions, FitSolver};
use crate::lbfgs::{self, LbfgsOptions};
use crate::MatchError;
use faer::linalg::solvers::Solve;
use fm_spectral::descriptors::{hks_auto, hks_landmarks_auto, wks_auto, wks_landmarks_auto};
use fm_spectral::orientation::{orientation_operators, outward_sign};
use fm_spectral::Shape;
use ndarray::{s, Array2, ArrayView2, Axis};

/// The descriptors of one shape for the fit (n x p, before normalization):
/// whole-shape, then one group per landmark, pyFM's column order.
fn shape_descriptors(
    shape: &Shape,
    landmarks: Option<&[usize]>,
    fit: &FitOptions,
    descriptor_k: usize,
) -> Result<Array2<f64>, MatchError> {
    let basis = shape.basis(descriptor_k)?;
    let evals = basis.eigenvalues_truncated(descriptor_k)?;
    let vecs = basis.truncated(descriptor_k)?;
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
pub(super) fn fit_fmap(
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
    let descriptor_k = fit.descriptor_k.unwrap_or(k);
    let (basis_1, basis_2) = bases(shape_1, shape_2, k.max(descriptor_k))?;
    let (mass_1, mass_2) = (shape_1.mass()?, shape_2.mass()?);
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
    let (d1, d2) = normalize_descriptor_pair(raw_1, mass_1, raw_2, mass_2);
    if d1.ncols() == 0 {
        return Err(MatchError::Spectral(fm_spectral::SpectralError::Numerical(
            "every descriptor vanishes; cannot fit an initial functional map".into(),
        )));
    }
    let phi_1 = basis_1.truncated(k)?;
    let phi_2 = basis_2.truncated(k)?;
    let red_1 = basis_1.project(d1.view(), mass_1, k)?;
    let red_2 = basis_2.project(d2.view(), mass_2, k)?;
    let mu_1 = basis_1.eigenvalues_truncated(k)?;
    let mu_2 = basis_2.eigenvalues_truncated(k)?;
    let mut ev_sqdiff = Array2::from_shape_fn((k, k), |(i, j)| (mu_1[j] - mu_2[i]).powi(2));
    let total = ev_sqdiff.sum();
    if total > 0.0 {
        ev_sqdiff /= total;
    }
    let ops = if fit.w_dcomm > 0.0 {
        (0..d1.ncols())
            .map(|c| {
                (
                    multiplication_operator(phi_1, mass_1, d1.slice(s![.., c..c + 1])),
                    multiplication_operator(phi_2, mass_2, d2.slice(s![.., c..c + 1])),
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
    let area = |mass: &[f64]| mass.iter().sum::<f64>();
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
        c00: sign * (area(mass_2) / area(mass_1)).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use fm_test_support::random_matrix;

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
            // (The orientation terms of `problem` worsen the conditioning:
            // the gradient tolerance reaches C to ~1e-9 relative.)
            assert!(gap < 1e-7 * size, "k={k}: tight gap {gap}");
        }
    }
}
