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

fn sub3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn apply(r: &Rotation, e: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|k| r[k][0] * e[0] + r[k][1] * e[1] + r[k][2] * e[2])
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
            let e = sub3(row3(&rest, i), row3(&rest, j));
            let ep = sub3(row3(&y, i), row3(&y, j));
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
            let e = sub3(row3(&rest, i), row3(&rest, j));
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

    /// `E_arap(R, y)` for the given rotations; `y`: n x 3.
    pub(crate) fn energy(&self, rotations: &[Rotation], y: ArrayView2<f64>) -> f64 {
        let rest = self.rest.view();
        self.edges
            .iter()
            .map(|&(i, j, w)| {
                let e = sub3(row3(&rest, i), row3(&rest, j));
                let ep = sub3(row3(&y, i), row3(&y, j));
                let di = sub3(ep, apply(&rotations[i], e));
                let dj = sub3(ep, apply(&rotations[j], e));
                let sq = |d: [f64; 3]| d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                0.5 * w * (sq(di) + sq(dj))
            })
            .sum()
    }
}

/// The rotation maximizing `tr(R S)`.
fn best_rotation(s: &Rotation) -> Rotation {
    let m = faer::Mat::<f64>::from_fn(3, 3, |r, c| s[r][c]);
    let Ok(svd) = m.svd() else {
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    };
    let (u, v) = (svd.U(), svd.V());
    let sigma = svd.S().column_vector();
    let r_of = |flip: Option<usize>| -> Rotation {
        std::array::from_fn(|a| {
            std::array::from_fn(|b| {
                (0..3)
                    .map(|k| {
                        let sign = if flip == Some(k) { -1.0 } else { 1.0 };
                        sign * v[(a, k)] * u[(b, k)]
                    })
                    .sum()
            })
        })
    };
    let r = r_of(None);
    if det3(&r) >= 0.0 {
        return r;
    }
    let smallest = (0..3)
        .min_by(|&a, &b| sigma[a].total_cmp(&sigma[b]))
        .unwrap_or(2);
    r_of(Some(smallest))
}

fn det3(r: &Rotation) -> f64 {
    r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
        - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0])
}
