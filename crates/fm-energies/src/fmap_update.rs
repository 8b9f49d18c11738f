//! Functional-map updates from pointwise maps (docs/algorithm.md section 3).
//!
//! Direction: `C_12` (k2 x k1) transfers coefficients from S1 to S2 and comes
//! from `p2p_21` (n2 entries, vertex of S1 for each vertex of S2). Each
//! update exists for vertex maps (`&[usize]`) and, with the `_point_map(s)`
//! suffix, for either form of `fm_spectral::maps::PointMap` (vertex or
//! vertex-to-point).

use crate::check;
use crate::EnergyError;
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use fm_mesh::linalg::{faer_view, to_ndarray};
use fm_spectral::maps::PointMap;
use ndarray::{Array2, ArrayView2};

fn check_basis(what: &str, phi: &ArrayView2<f64>, mass: &[f64]) -> Result<(), EnergyError> {
    check::len(
        &format!("{what}: mass (one entry per basis row)"),
        mass,
        phi.nrows(),
    )?;
    check::mass(what, mass)?;
    if phi.ncols() == 0 {
        return Err(EnergyError::InvalidParameter(format!(
            "{what}: the basis has no column (k must be >= 1)"
        )));
    }
    Ok(())
}

/// `C_12 = Phi_2^T A_2 Pi_21 Phi_1` (k2 x k1).
///
/// - `p2p_21`: n2 entries, vertex of S1 for each vertex of S2;
/// - `phi_1`: n1 x k1, `phi_2`: n2 x k2 (A-orthonormal bases, truncated);
/// - `mass_2`: A_2, n2 entries.
pub fn fmap_single(
    p2p_21: &[usize],
    phi_1: ArrayView2<f64>,
    phi_2: ArrayView2<f64>,
    mass_2: &[f64],
) -> Result<Array2<f64>, EnergyError> {
    check_basis("fmap_single: phi_2 / mass_2", &phi_2, mass_2)?;
    check::map("fmap_single: p2p_21", p2p_21, phi_2.nrows(), phi_1.nrows())?;
    // A_2 Pi_21 Phi_1 (n2 x k1): the pulled-back basis, area-weighted.
    let pulled = check::scale_rows(check::gather_rows(phi_1, p2p_21), mass_2);
    Ok(check::matmul_tn(phi_2, pulled.view()))
}

/// The weighted bijective update (docs/algorithm.md section 3), returns `C_12` (k2 x k1):
///
/// `C_12 = (I + w Phi_2^pb^T A_1 Phi_2^pb)^-1 (Phi_2^T A_2 Phi_1^pb + w Phi_2^pb^T A_1 Phi_1)`
///
/// with `Phi_1^pb = Pi_21 Phi_1` (n2 x k1) and `Phi_2^pb = Pi_12 Phi_2`
/// (n1 x k2). It minimizes
/// `||Phi_2 C - Pi_21 Phi_1||^2_{A_2} + w ||Pi_12 Phi_2 C - Phi_1||^2_{A_1}`
/// (using `Phi_2^T A_2 Phi_2 = I`), a k2 x k2 SPD solve (dense Cholesky).
///
/// - `p2p_12`: n1 entries (vertex of S2 for each vertex of S1);
/// - `p2p_21`: n2 entries (vertex of S1 for each vertex of S2);
/// - `phi_1`: n1 x k1, `phi_2`: n2 x k2; `mass_1`: n1, `mass_2`: n2;
/// - `w = bij_weight / couple_weight` >= 0 (0 gives [`fmap_single`]).
pub fn fmap_bijective(
    (p2p_12, p2p_21): (&[usize], &[usize]),
    (phi_1, phi_2): (ArrayView2<f64>, ArrayView2<f64>),
    (mass_1, mass_2): (&[f64], &[f64]),
    w: f64,
) -> Result<Array2<f64>, EnergyError> {
    let what = "fmap_bijective";
    check_bijective(what, (phi_1, phi_2), (mass_1, mass_2), w, || {
        check_vertex_maps(what, (p2p_12, p2p_21), (phi_1.nrows(), phi_2.nrows()))
    })?;
    let pulled_1 = check::gather_rows(phi_1, p2p_21);
    let pulled_2 = check::gather_rows(phi_2, p2p_12);
    bijective_from_pullbacks((pulled_1, pulled_2), (phi_1, phi_2), (mass_1, mass_2), w)
}

/// The weighted bijective update from the pulled-back bases
/// `Phi_1^pb = Pi_21 Phi_1` (n2 x k1) and `Phi_2^pb = Pi_12 Phi_2` (n1 x k2).
fn bijective_from_pullbacks(
    (pulled_1, pulled_2): (Array2<f64>, Array2<f64>),
    (phi_1, phi_2): (ArrayView2<f64>, ArrayView2<f64>),
    (mass_1, mass_2): (&[f64], &[f64]),
    w: f64,
) -> Result<Array2<f64>, EnergyError> {
    // Right-hand side, k2 x k1.
    let weighted_1 = check::scale_rows(pulled_1, mass_2);
    let mut rhs = check::matmul_tn(phi_2, weighted_1.view());
    let weighted_2 = check::scale_rows(pulled_2.clone(), mass_1);
    rhs.scaled_add(w, &check::matmul_tn(weighted_2.view(), phi_1));
    let gram = check::matmul_tn(weighted_2.view(), pulled_2.view());
    let c_12 = spd_solve(gram, w, rhs)?;
    check::finite("fmap_bijective: C_12", &c_12.view())?;
    Ok(c_12)
}

/// Both weighted bijective updates at once: `(C_12, C_21)` (k2 x k1 and
/// k1 x k2), each equal to [`fmap_bijective`] for its direction.
///
/// The two updates share their cross products: with
/// `X = Phi_2^T A_2 Pi_21 Phi_1` and `Y = (Pi_12 Phi_2)^T A_1 Phi_1`
/// (k2 x k1), `C_12` solves `(I + w Phi_2^T H_2 Phi_2) C_12 = X + w Y` and
/// `C_21` solves `(I + w Phi_1^T H_1 Phi_1) C_21 = Y^T + w X^T`, where
/// `H_2 = Pi_12^T A_1 Pi_12` is diagonal (entry j: the area of S1 that
/// `p2p_12` sends to j) and `H_1` likewise. Four `n k^2` products instead of
/// the six of two separate calls, and no pulled-back copy of a basis for
/// the `H` terms.
///
/// Arguments as [`fmap_bijective`].
pub fn fmap_bijective_pair(
    (p2p_12, p2p_21): (&[usize], &[usize]),
    (phi_1, phi_2): (ArrayView2<f64>, ArrayView2<f64>),
    (mass_1, mass_2): (&[f64], &[f64]),
    w: f64,
) -> Result<(Array2<f64>, Array2<f64>), EnergyError> {
    let (maps, bases, masses) = ((p2p_12, p2p_21), (phi_1, phi_2), (mass_1, mass_2));
    check_bijective_inputs(maps, bases, masses, w)?;
    let [(s_12, rhs_12), (s_21, rhs_21)] = bijective_pair_systems(maps, bases, masses, w);
    let c_12 = cholesky_solve(s_12, rhs_12)?;
    check::finite("fmap_bijective_pair: C_12", &c_12.view())?;
    let c_21 = cholesky_solve(s_21, rhs_21)?;
    check::finite("fmap_bijective_pair: C_21", &c_21.view())?;
    Ok((c_12, c_21))
}

/// The checks of [`fmap_bijective_pair`]'s inputs.
pub(crate) fn check_bijective_inputs(
    (p2p_12, p2p_21): (&[usize], &[usize]),
    (phi_1, phi_2): (ArrayView2<f64>, ArrayView2<f64>),
    (mass_1, mass_2): (&[f64], &[f64]),
    w: f64,
) -> Result<(), EnergyError> {
    let what = "fmap_bijective_pair";
    check_bijective(what, (phi_1, phi_2), (mass_1, mass_2), w, || {
        check_vertex_maps(what, (p2p_12, p2p_21), (phi_1.nrows(), phi_2.nrows()))
    })
}

/// The checks every weighted bijective update makes, in this order: each
/// basis against its mass, then the two maps (`check_maps`, which knows their
/// form), then the weight `w`. `what` names the caller in the messages.
fn check_bijective(
    what: &str,
    (phi_1, phi_2): (ArrayView2<f64>, ArrayView2<f64>),
    (mass_1, mass_2): (&[f64], &[f64]),
    w: f64,
    check_maps: impl FnOnce() -> Result<(), EnergyError>,
) -> Result<(), EnergyError> {
    check_basis(&format!("{what}: phi_1 / mass_1"), &phi_1, mass_1)?;
    check_basis(&format!("{what}: phi_2 / mass_2"), &phi_2, mass_2)?;
    check_maps()?;
    check::weight(&format!("{what}: w (bij_weight / couple_weight)"), w)
}

/// `p2p_12` (n1 entries into S2) and `p2p_21` (n2 entries into S1) for
/// shapes of `(n1, n2)` vertices (`p2p_21` checked first).
fn check_vertex_maps(
    what: &str,
    (p2p_12, p2p_21): (&[usize], &[usize]),
    (n1, n2): (usize, usize),
) -> Result<(), EnergyError> {
    check::map(&format!("{what}: p2p_21"), p2p_21, n2, n1)?;
    check::map(&format!("{what}: p2p_12"), p2p_12, n1, n2)
}

/// The normal equations `S C = R` of both weighted bijective updates,
/// `[(S_12, R_12), (S_21, R_21)]` (see [`fmap_bijective_pair`]):
/// `S_12 = I + w Phi_2^T H_2 Phi_2` (k2 x k2), `R_12 = X + w Y` (k2 x k1),
/// and symmetrically for `C_21`. The caller has checked the inputs.
pub(crate) fn bijective_pair_systems(
    (p2p_12, p2p_21): (&[usize], &[usize]),
    (phi_1, phi_2): (ArrayView2<f64>, ArrayView2<f64>),
    (mass_1, mass_2): (&[f64], &[f64]),
    w: f64,
) -> [(Array2<f64>, Array2<f64>); 2] {
    let ((x, h_gram_2), (y, h_gram_1)) = rayon::join(
        || {
            let pulled_1 = check::scale_rows(check::gather_rows(phi_1, p2p_21), mass_2);
            (
                check::matmul_tn(phi_2, pulled_1.view()),
                hit_gram(phi_2, p2p_12, mass_1),
            )
        },
        || {
            let pulled_2 = check::scale_rows(check::gather_rows(phi_2, p2p_12), mass_1);
            (
                check::matmul_tn(pulled_2.view(), phi_1),
                hit_gram(phi_1, p2p_21, mass_2),
            )
        },
    );
    let mut rhs_12 = x.clone();
    rhs_12.scaled_add(w, &y);
    let mut rhs_21 = y.t().to_owned();
    rhs_21.scaled_add(w, &x.t());
    [
        (identity_plus(h_gram_2, w), rhs_12),
        (identity_plus(h_gram_1, w), rhs_21),
    ]
}

/// `Phi_b^T H Phi_b` (k x k) with `H = Pi_ab^T A_a Pi_ab` diagonal
/// ([`fm_spectral::maps::pull_back_gram`]); the caller has checked the ids
/// and the masses.
fn hit_gram(phi_b: ArrayView2<f64>, p2p_ab: &[usize], mass_a: &[f64]) -> Array2<f64> {
    fm_spectral::maps::pull_back_gram(p2p_ab, phi_b, mass_a).expect("ids and masses checked")
}

/// `I + w gram` (SPD for a PSD `gram` and `w >= 0`).
fn identity_plus(gram: Array2<f64>, w: f64) -> Array2<f64> {
    let mut lhs = gram;
    lhs *= w;
    for i in 0..lhs.nrows() {
        lhs[[i, i]] += 1.0;
    }
    lhs
}

/// `(I + w gram)^-1 rhs` for a PSD `gram`.
fn spd_solve(gram: Array2<f64>, w: f64, rhs: Array2<f64>) -> Result<Array2<f64>, EnergyError> {
    cholesky_solve(identity_plus(gram, w), rhs)
}

/// `lhs^-1 rhs` for an SPD `lhs`: Cholesky, with LU only if rounding broke it.
fn cholesky_solve(lhs: Array2<f64>, rhs: Array2<f64>) -> Result<Array2<f64>, EnergyError> {
    let lhs_view = lhs.view();
    let lhs_f = faer_view(&lhs_view);
    let rhs_view = rhs.view();
    let rhs_f = faer_view(&rhs_view);
    let solution: Mat<f64> = match lhs_f.llt(Side::Lower) {
        Ok(llt) => llt.solve(rhs_f),
        Err(_) => lhs_f.partial_piv_lu().solve(rhs_f),
    };
    Ok(to_ndarray(solution.as_ref()))
}

/// [`fmap_single`] for either form of `Pi_21` (vertex or vertex-to-point,
/// n2 rows into S1): `C_12 = Phi_2^T A_2 Pi_21 Phi_1` (k2 x k1).
pub fn fmap_single_point_map(
    map_21: &PointMap,
    phi_1: ArrayView2<f64>,
    phi_2: ArrayView2<f64>,
    mass_2: &[f64],
) -> Result<Array2<f64>, EnergyError> {
    check_basis("fmap_single_point_map: phi_2 / mass_2", &phi_2, mass_2)?;
    check_rows("fmap_single_point_map: map_21", map_21, phi_2.nrows())?;
    let pulled = check::scale_rows(map_21.pull_back(phi_1)?, mass_2);
    Ok(check::matmul_tn(phi_2, pulled.view()))
}

/// [`fmap_bijective`] for either form of the maps: `map_12` (n1 rows into
/// S2, `Pi_12`) and `map_21` (n2 rows into S1, `Pi_21`). Returns `C_12` (k2 x k1).
pub fn fmap_bijective_point_maps(
    (map_12, map_21): (&PointMap, &PointMap),
    (phi_1, phi_2): (ArrayView2<f64>, ArrayView2<f64>),
    (mass_1, mass_2): (&[f64], &[f64]),
    w: f64,
) -> Result<Array2<f64>, EnergyError> {
    let what = "fmap_bijective_point_maps";
    check_bijective(what, (phi_1, phi_2), (mass_1, mass_2), w, || {
        check_rows(&format!("{what}: map_21"), map_21, phi_2.nrows())?;
        check_rows(&format!("{what}: map_12"), map_12, phi_1.nrows())
    })?;
    let pulled_1 = map_21.pull_back(phi_1)?;
    let pulled_2 = map_12.pull_back(phi_2)?;
    bijective_from_pullbacks((pulled_1, pulled_2), (phi_1, phi_2), (mass_1, mass_2), w)
}

fn check_rows(what: &str, map: &PointMap, n: usize) -> Result<(), EnergyError> {
    if map.n_rows() != n {
        return Err(EnergyError::ShapeMismatch(format!(
            "{what}: has {} rows but its domain has {n} vertices",
            map.n_rows()
        )));
    }
    Ok(())
}

/// `U V^T` of the thin SVD `C = U S V^T`: the orthogonal (for rectangular C,
/// orthonormal-columns or -rows) matrix closest to `c` in Frobenius norm.
/// Same shape as `c`. Returns a matrix of NaN when the SVD fails (non-finite
/// input); [`try_orthogonalize`] says why.
pub fn orthogonalize(c: ArrayView2<f64>) -> Array2<f64> {
    try_orthogonalize(c).unwrap_or_else(|_| Array2::from_elem(c.dim(), f64::NAN))
}

/// [`orthogonalize`] with an error for non-finite input or a failed SVD.
pub fn try_orthogonalize(c: ArrayView2<f64>) -> Result<Array2<f64>, EnergyError> {
    check::finite("orthogonalize: C", &c)?;
    if c.is_empty() {
        return Ok(c.to_owned());
    }
    let svd = faer_view(&c)
        .thin_svd()
        .map_err(|e| EnergyError::Numerical(format!("orthogonalize: the SVD failed ({e:?})")))?;
    Ok(to_ndarray((svd.U() * svd.V().transpose()).as_ref()))
}
