//! The ARAP energy of Sorkine & Alexa 2007, shared by [`super::arap`] and
//! [`super::shells`]: local step (best per-vertex rotations), right-hand side
//! of the global step, and the energy for given rotations.
//!
//! With the undirected edges ij of S2 (weights `w_ij = -W_ij`), rest edges
//! `e_ij = x_i - x_j` and deformed edges `e'_ij = y_i - y_j`:
//!
//! `E_arap(R, Y) = sum_ij (w_ij / 2) (||e'_ij - R_i e_ij||^2 + ||e'_ij - R_j e_ij||^2)`
//!
//! (each directed half-edge once, halved), which expands to
//! `tr(Y^T W Y) - 2 tr(Y^T b(R)) + const` with
//! `b(R)_i = sum_j (w_ij / 2) (R_i + R_j) e_ij`: the normalization under which
//! the reference's global step `(W + mu I) Y = b(R) + mu Pi X` is exactly the
//! minimizer of `E_arap + mu ||Y - Pi X||^2`.
//!
//! The cotan weights are negative across edges opposite obtuse angles, so
//! `E_arap` (unlike `tr(Y^T W Y)`, W being PSD) can be slightly negative on
//! real meshes; the local and global steps still minimize it exactly.

use super::dirichlet::weighted_sq_distance;
use super::SmoothInput;
use crate::{check, EnergyError};
use fm_mesh::vec3::{cross, dot, norm, norm_squared, sub};
use ndarray::{Array2, ArrayView2};
use rayon::prelude::*;
use sprs::CsMat;

/// A rotation, row-major (`r[row][col]`).
pub type Rotation = [[f64; 3]; 3];

pub(crate) struct ArapCore {
    rest: Array2<f64>,
    edges: Vec<(usize, usize, f64)>,
}

fn row3(a: &ArrayView2<f64>, i: usize) -> [f64; 3] {
    [a[[i, 0]], a[[i, 1]], a[[i, 2]]]
}

/// `R e`.
fn apply(r: &Rotation, e: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|k| dot(r[k], e))
}

impl ArapCore {
    /// `rest`: S2's positions (n x 3); `stiffness`: W_2 (n x n, CSC).
    pub(crate) fn new(rest: ArrayView2<f64>, stiffness: &CsMat<f64>) -> Self {
        ArapCore {
            rest: rest.to_owned(),
            edges: super::linear::stiffness_edges(stiffness),
        }
    }

    /// The rotations minimizing `E_arap(., y)`: `R_i` maximizes
    /// `tr(R_i S_i)`, `S_i = sum_j w_ij e_ij e'_ij^T`, by the SVD
    /// `S_i = U Sigma V^T`, `R_i = V U^T`, with the sign of U's column of
    /// smallest singular value flipped when `det < 0` (no reflections).
    /// `y`: n x 3.
    pub(crate) fn rotations(&self, y: ArrayView2<f64>) -> Vec<Rotation> {
        let n = self.rest.nrows();
        let rest = self.rest.view();
        let mut cov = vec![[[0.0; 3]; 3]; n];
        for &(i, j, w) in &self.edges {
            let e = sub(row3(&rest, i), row3(&rest, j));
            let ep = sub(row3(&y, i), row3(&y, j));
            for r in 0..3 {
                for c in 0..3 {
                    let v = w * e[r] * ep[c];
                    cov[i][r][c] += v;
                    cov[j][r][c] += v;
                }
            }
        }
        cov.par_iter().map(best_rotation).collect()
    }

    /// `b(R)` (n x 3), the right-hand side of the global step.
    pub(crate) fn rhs(&self, rotations: &[Rotation]) -> Array2<f64> {
        let rest = self.rest.view();
        let mut b = Array2::zeros(self.rest.dim());
        for &(i, j, w) in &self.edges {
            let e = sub(row3(&rest, i), row3(&rest, j));
            let ri = apply(&rotations[i], e);
            let rj = apply(&rotations[j], e);
            for k in 0..3 {
                let v = 0.5 * w * (ri[k] + rj[k]);
                b[[i, k]] += v;
                b[[j, k]] -= v;
            }
        }
        b
    }

    /// [`ArapCore::rotations`] with `y` checked (n x 3); `who` names the
    /// energy in the error.
    pub(crate) fn checked_rotations(
        &self,
        who: &str,
        y: ArrayView2<f64>,
    ) -> Result<Vec<Rotation>, EnergyError> {
        let n = self.rest.nrows();
        check::shape(
            &format!("{who}::rotations: y (n2 x 3)"),
            &y,
            Some(n),
            Some(3),
        )?;
        Ok(self.rotations(y))
    }

    /// `E_arap(R, y_21) + mu sum_j weights[j] ||y_21[j] - (Pi_21 X_1)[j]||^2`
    /// for given rotations (n of them), the inputs checked; `who` names the
    /// energy in the errors.
    pub(crate) fn coupled_energy(
        &self,
        who: &str,
        input: &SmoothInput,
        (rotations, y_21): (&[Rotation], ArrayView2<f64>),
        mu: f64,
        weights: &[f64],
    ) -> Result<f64, EnergyError> {
        let n = self.rest.nrows();
        input.check_coupling(&format!("{who}::energy_with_rotations"), n)?;
        check::shape(&format!("{who}: y_21 (n2 x 3)"), &y_21, Some(n), Some(3))?;
        if rotations.len() != n {
            return Err(EnergyError::ShapeMismatch(format!(
                "{who}::energy_with_rotations: {} rotations for n2 = {n} vertices",
                rotations.len()
            )));
        }
        let target = input.coupled_target();
        Ok(self.energy(rotations, y_21) + mu * weighted_sq_distance(y_21, target.view(), weights))
    }

    /// `E_arap(R, y)` for the given rotations; `y`: n x 3.
    pub(crate) fn energy(&self, rotations: &[Rotation], y: ArrayView2<f64>) -> f64 {
        let rest = self.rest.view();
        self.edges
            .iter()
            .map(|&(i, j, w)| {
                let e = sub(row3(&rest, i), row3(&rest, j));
                let ep = sub(row3(&y, i), row3(&y, j));
                let di = sub(ep, apply(&rotations[i], e));
                let dj = sub(ep, apply(&rotations[j], e));
                0.5 * w * (norm_squared(di) + norm_squared(dj))
            })
            .sum()
    }
}

/// The rotation maximizing `tr(R S)`: `R = V U^T` for the SVD
/// `S = U Sigma V^T` with the sign of the smallest singular value carried
/// by Sigma so that `det U = det V = 1` (Kabsch / Umeyama).
///
/// A dedicated 3 x 3 SVD (McAdams et al. 2011, "Computing the singular
/// value decomposition of 3 x 3 matrices"): cyclic Jacobi on the symmetric
/// `S^T S` gives V, the columns of `S V` are orthogonal, and their
/// Gram-Schmidt orthonormalization (the third column a cross product) gives
/// U with `det U = 1`. No allocation and no general-purpose SVD: this runs
/// once per vertex in every ARAP local step. A rank-deficient S (flat or
/// collinear neighbourhoods) has several maximizers; one of them is
/// returned, the identity for `S = 0`.
fn best_rotation(s: &Rotation) -> Rotation {
    let (u, v) = svd3_rotations(s);
    std::array::from_fn(|a| std::array::from_fn(|b| (0..3).map(|k| v[a][k] * u[b][k]).sum()))
}

/// `(U, V)`, both rotations (row-major, singular vectors as columns), with
/// `S = U diag(sigma) V^T`, `|sigma_1| >= |sigma_2| >= |sigma_3|` and only
/// `sigma_3` possibly negative.
fn svd3_rotations(s: &Rotation) -> (Rotation, Rotation) {
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    // B = S^T S, diagonalized by Jacobi rotations accumulated into V.
    let mut b: Rotation =
        std::array::from_fn(|r| std::array::from_fn(|c| (0..3).map(|k| s[k][r] * s[k][c]).sum()));
    let mut v = identity;
    let scale = b[0][0] + b[1][1] + b[2][2];
    if !(scale.is_finite() && scale > 0.0) {
        return (identity, identity);
    }
    for _sweep in 0..32 {
        let off = b[0][1] * b[0][1] + b[0][2] * b[0][2] + b[1][2] * b[1][2];
        if off <= (1e-17 * scale) * (1e-17 * scale) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if b[p][q] == 0.0 {
                continue;
            }
            // The rotation J in the (p, q) plane zeroing b[p][q] in J^T B J.
            let theta = (b[q][q] - b[p][p]) / (2.0 * b[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let c = 1.0 / (t * t + 1.0).sqrt();
            let sn = t * c;
            for row in b.iter_mut() {
                let (bkp, bkq) = (row[p], row[q]);
                row[p] = c * bkp - sn * bkq;
                row[q] = sn * bkp + c * bkq;
            }
            let (row_p, row_q) = (b[p], b[q]);
            b[p] = std::array::from_fn(|k| c * row_p[k] - sn * row_q[k]);
            b[q] = std::array::from_fn(|k| sn * row_p[k] + c * row_q[k]);
            for row in v.iter_mut() {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - sn * vq;
                row[q] = sn * vp + c * vq;
            }
        }
    }
    // Columns by decreasing eigenvalue (sigma^2), then det V = +1.
    let mut order = [0, 1, 2];
    order.sort_by(|&x, &y| b[y][y].total_cmp(&b[x][x]));
    let mut v: Rotation = std::array::from_fn(|r| std::array::from_fn(|c| v[r][order[c]]));
    if det3(&v) < 0.0 {
        for row in v.iter_mut() {
            row[2] = -row[2];
        }
    }
    // The columns of S V are sigma_k u_k.
    let sv: [[f64; 3]; 3] = std::array::from_fn(|col| {
        std::array::from_fn(|r| (0..3).map(|k| s[r][k] * v[k][col]).sum())
    });
    let tiny = 1e-150;
    let n0 = norm(sv[0]);
    let u0 = if n0 > tiny {
        sv[0].map(|x| x / n0)
    } else {
        [1.0, 0.0, 0.0]
    };
    let proj = dot(u0, sv[1]);
    let mut w = std::array::from_fn(|k| sv[1][k] - proj * u0[k]);
    if norm(w) <= tiny.max(1e-12 * n0) {
        // sigma_2 = 0: any unit vector orthogonal to u0.
        let axis = if u0[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        w = cross(u0, axis);
    }
    let nw = norm(w);
    let u1 = w.map(|x| x / nw);
    let u2 = cross(u0, u1);
    let u: Rotation = std::array::from_fn(|r| [u0[r], u1[r], u2[r]]);
    (u, v)
}

fn det3(r: &Rotation) -> f64 {
    r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
        - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0])
}

#[cfg(test)]
mod tests {
    use super::*;

    use fm_mesh::rng::SplitMix64 as Rng;

    /// A 3 x 3 matrix of entries uniform in [-1, 1).
    fn random_matrix(rng: &mut Rng) -> Rotation {
        std::array::from_fn(|_| std::array::from_fn(|_| rng.symmetric()))
    }

    fn trace_rs(r: &Rotation, s: &Rotation) -> f64 {
        (0..3)
            .map(|a| (0..3).map(|b| r[a][b] * s[b][a]).sum::<f64>())
            .sum()
    }

    fn assert_rotation(r: &Rotation) {
        for a in 0..3 {
            for b in 0..3 {
                let g: f64 = (0..3).map(|k| r[k][a] * r[k][b]).sum();
                let expected = if a == b { 1.0 } else { 0.0 };
                assert!((g - expected).abs() < 1e-12, "R^T R = {g} at ({a}, {b})");
            }
        }
        assert!((det3(r) - 1.0).abs() < 1e-12);
    }

    /// The rotation from the general SVD (faer), for comparison.
    fn reference_rotation(s: &Rotation) -> Rotation {
        let m = faer::Mat::<f64>::from_fn(3, 3, |r, c| s[r][c]);
        let svd = m.svd().unwrap();
        let (u, v) = (svd.U(), svd.V());
        let mut r: Rotation = std::array::from_fn(|a| {
            std::array::from_fn(|b| (0..3).map(|k| v[(a, k)] * u[(b, k)]).sum())
        });
        if det3(&r) < 0.0 {
            // Singular values come sorted decreasing: flip the last pair.
            r = std::array::from_fn(|a| {
                std::array::from_fn(|b| {
                    (0..3)
                        .map(|k| if k == 2 { -1.0 } else { 1.0 } * v[(a, k)] * u[(b, k)])
                        .sum()
                })
            });
        }
        r
    }

    /// A rotation from a unit quaternion-like random vector.
    fn random_rotation(rng: &mut Rng) -> Rotation {
        let q = [
            rng.symmetric(),
            rng.symmetric(),
            rng.symmetric(),
            rng.symmetric(),
        ];
        let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        let [w, x, y, z] = q.map(|v| v / n);
        [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ]
    }

    #[test]
    fn best_rotation_maximizes_the_trace_and_matches_the_general_svd() {
        let mut rng = Rng::new(9);
        for case in 0..2000 {
            let s = random_matrix(&mut rng);
            let r = best_rotation(&s);
            assert_rotation(&r);
            let best = trace_rs(&r, &s);
            let expected = reference_rotation(&s);
            assert!(
                (best - trace_rs(&expected, &s)).abs() < 1e-12,
                "case {case}: {best} vs {}",
                trace_rs(&expected, &s)
            );
            for a in 0..3 {
                for b in 0..3 {
                    assert!((r[a][b] - expected[a][b]).abs() < 1e-8, "case {case}");
                }
            }
            for _ in 0..5 {
                let other = random_rotation(&mut rng);
                assert!(trace_rs(&other, &s) <= best + 1e-12, "case {case}");
            }
        }
    }

    #[test]
    fn best_rotation_recovers_a_rotation_and_handles_degenerate_covariances() {
        let mut rng = Rng::new(17);
        // S = sum_j e_j e'_j^T with e'_j = R e_j: the best rotation is R
        // (tr(R S) maximal), also for flat neighbourhoods (rank-2 S).
        for flat in [false, true] {
            for _ in 0..200 {
                let rot = random_rotation(&mut rng);
                let mut s = [[0.0; 3]; 3];
                for _ in 0..6 {
                    let e = [
                        rng.symmetric(),
                        rng.symmetric(),
                        if flat { 0.0 } else { rng.symmetric() },
                    ];
                    let ep = apply(&rot, e);
                    for a in 0..3 {
                        for b in 0..3 {
                            s[a][b] += e[a] * ep[b];
                        }
                    }
                }
                let r = best_rotation(&s);
                assert_rotation(&r);
                for a in 0..3 {
                    for b in 0..3 {
                        assert!((r[a][b] - rot[a][b]).abs() < 1e-8, "flat {flat}");
                    }
                }
            }
        }
        // Zero, rank-one and reflecting covariances still give rotations.
        let reflect = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]];
        let rank_one = [[2.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]];
        for s in [[[0.0; 3]; 3], rank_one, reflect] {
            let r = best_rotation(&s);
            assert_rotation(&r);
            for _ in 0..50 {
                let other = random_rotation(&mut rng);
                assert!(trace_rs(&other, &s) <= trace_rs(&r, &s) + 1e-12);
            }
        }
        let nan = [[f64::NAN; 3]; 3];
        assert_rotation(&best_rotation(&nan));
    }
}
