//! Functional-map updates: single, weighted bijective, orthogonalization.

mod common;

use common::{max_abs_diff, random_basis, Rng};
use fm_energies::fmap_update::{
    fmap_bijective, fmap_bijective_pair, fmap_single, orthogonalize, try_orthogonalize,
};
use fm_energies::EnergyError;
use ndarray::{Array2, ArrayView2};

fn mass(rng: &mut Rng, n: usize) -> Vec<f64> {
    (0..n).map(|_| 0.02 * (1.5 + rng.symmetric())).collect()
}

/// `sum_j a_j ||a[j] - b[j]||^2`.
fn a_norm_sq(a: &Array2<f64>, b: &Array2<f64>, mass: &[f64]) -> f64 {
    (0..a.nrows())
        .map(|j| {
            mass[j]
                * (0..a.ncols())
                    .map(|c| (a[[j, c]] - b[[j, c]]).powi(2))
                    .sum::<f64>()
        })
        .sum()
}

/// Two random shapes' bases and masses, and the maps between them.
struct Problem {
    mass_1: Vec<f64>,
    mass_2: Vec<f64>,
    /// n1 x k1 and n2 x k2, A-orthonormal.
    phi_1: Array2<f64>,
    phi_2: Array2<f64>,
    /// n1 entries into S2, n2 entries into S1.
    p2p_12: Vec<usize>,
    p2p_21: Vec<usize>,
}

impl Problem {
    /// Random masses and bases for `(n1, n2)` vertices and `(k1, k2)`
    /// columns; the maps are drawn by the caller (`maps(rng, n1, n2)`).
    fn random(
        rng: &mut Rng,
        (n1, n2): (usize, usize),
        ks: (usize, usize),
        maps: impl FnOnce(&mut Rng) -> (Vec<usize>, Vec<usize>),
    ) -> Problem {
        let masses = (mass(rng, n1), mass(rng, n2));
        Problem::with_masses(rng, masses, ks, maps)
    }

    /// Random bases of `(k1, k2)` columns for the masses, then the maps.
    fn with_masses(
        rng: &mut Rng,
        (mass_1, mass_2): (Vec<f64>, Vec<f64>),
        (k1, k2): (usize, usize),
        maps: impl FnOnce(&mut Rng) -> (Vec<usize>, Vec<usize>),
    ) -> Problem {
        let phi_1 = random_basis(rng, &mass_1, k1);
        let phi_2 = random_basis(rng, &mass_2, k2);
        let (p2p_12, p2p_21) = maps(rng);
        Problem {
            mass_1,
            mass_2,
            phi_1,
            phi_2,
            p2p_12,
            p2p_21,
        }
    }

    fn bases(&self) -> (ArrayView2<'_, f64>, ArrayView2<'_, f64>) {
        (self.phi_1.view(), self.phi_2.view())
    }

    fn masses(&self) -> (&[f64], &[f64]) {
        (&self.mass_1, &self.mass_2)
    }

    fn single(&self) -> Array2<f64> {
        fmap_single(
            &self.p2p_21,
            self.phi_1.view(),
            self.phi_2.view(),
            &self.mass_2,
        )
        .unwrap()
    }

    fn bijective(&self, w: f64) -> Result<Array2<f64>, EnergyError> {
        let maps = (&self.p2p_12[..], &self.p2p_21[..]);
        fmap_bijective(maps, self.bases(), self.masses(), w)
    }

    /// The objective of the weighted bijective update at `c`.
    fn bijective_objective(&self, c: &Array2<f64>, w: f64) -> f64 {
        let pulled_1 = common::gather(&self.phi_1, &self.p2p_21);
        let pulled_2 = common::gather(&self.phi_2, &self.p2p_12);
        a_norm_sq(&self.phi_2.dot(c), &pulled_1, &self.mass_2)
            + w * a_norm_sq(&pulled_2.dot(c), &self.phi_1, &self.mass_1)
    }
}

/// Maps with every entry drawn uniformly: `(p2p_12, p2p_21)`.
fn random_maps(rng: &mut Rng, n1: usize, n2: usize) -> (Vec<usize>, Vec<usize>) {
    let p2p_21 = rng.map(n2, n1);
    (rng.map(n1, n2), p2p_21)
}

#[test]
fn fmap_single_matches_the_dense_formula_and_fm_spectral() {
    let mut rng = Rng::new(10);
    let (n1, n2, k1, k2) = (40, 33, 7, 5);
    let mass_2 = mass(&mut rng, n2);
    let phi_1 = rng.matrix(n1, k1);
    let phi_2 = rng.matrix(n2, k2);
    let p2p_21 = rng.map(n2, n1);
    let c = fmap_single(&p2p_21, phi_1.view(), phi_2.view(), &mass_2).unwrap();
    assert_eq!(c.dim(), (k2, k1));
    let mut pi = Array2::<f64>::zeros((n2, n1));
    for (j, &i) in p2p_21.iter().enumerate() {
        pi[[j, i]] = 1.0;
    }
    let a_2 = Array2::from_diag(&ndarray::Array1::from(mass_2.clone()));
    let dense = phi_2.t().dot(&a_2).dot(&pi).dot(&phi_1);
    assert!(max_abs_diff(&c, &dense) < 1e-12);
    let other =
        fm_spectral::maps::fmap_from_p2p(&p2p_21, phi_1.view(), phi_2.view(), &mass_2).unwrap();
    assert!(max_abs_diff(&c, &other) < 1e-12);
    // Bad maps are errors.
    assert!(matches!(
        fmap_single(&p2p_21[1..], phi_1.view(), phi_2.view(), &mass_2),
        Err(EnergyError::ShapeMismatch(_))
    ));
    let mut bad = p2p_21.clone();
    bad[3] = n1;
    assert!(matches!(
        fmap_single(&bad, phi_1.view(), phi_2.view(), &mass_2),
        Err(EnergyError::IndexOutOfRange { position: 3, .. })
    ));
}

#[test]
fn bijective_with_zero_weight_is_the_single_update() {
    let mut rng = Rng::new(11);
    let (n1, n2, k) = (50, 45, 8);
    let p = Problem::random(&mut rng, (n1, n2), (k, k), |rng| random_maps(rng, n1, n2));
    let single = p.single();
    assert!(max_abs_diff(&single, &p.bijective(0.0).unwrap()) < 1e-12);
    // A positive weight changes it (the maps are not inverse of each other).
    assert!(max_abs_diff(&single, &p.bijective(1.0).unwrap()) > 1e-3);
    assert!(p.bijective(-1.0).is_err());
}

/// S1 is S2 with its vertices reordered (areas follow), the maps are the
/// permutation and its inverse: the bijective update returns the exact C,
/// which with full bases is orthogonal.
#[test]
fn bijective_update_recovers_a_permutation_exactly() {
    let mut rng = Rng::new(12);
    let n = 36;
    let mass_2 = mass(&mut rng, n);
    let p2p_21 = rng.permutation(n);
    let p2p_12 = fm_test_support::inverse_permutation(&p2p_21);
    // The permutation is an isometry of the masses: A_1[i] = A_2[p2p_12[i]].
    let mass_1: Vec<f64> = p2p_12.iter().map(|&j| mass_2[j]).collect();
    let p = Problem::with_masses(&mut rng, (mass_1, mass_2), (n, n), |_| (p2p_12, p2p_21));
    let exact = p.single();
    let ortho_error = max_abs_diff(&exact.t().dot(&exact), &Array2::eye(n));
    assert!(ortho_error < 1e-9, "C^T C - I: {ortho_error}");
    for w in [0.3, 1.0, 25.0] {
        let c = p.bijective(w).unwrap();
        assert!(max_abs_diff(&c, &exact) < 1e-9, "w = {w}");
        // The map transfers the basis exactly: Phi_2 C = Pi_21 Phi_1.
        let pulled = common::gather(&p.phi_1, &p.p2p_21);
        assert!(max_abs_diff(&p.phi_2.dot(&c), &pulled) < 1e-8);
    }
}

/// With unrelated maps and truncated bases, the result minimizes the
/// weighted bijective objective: random perturbations never decrease it.
#[test]
fn bijective_update_minimizes_its_objective() {
    let mut rng = Rng::new(13);
    let (n1, n2, k) = (60, 52, 9);
    let p = Problem::random(&mut rng, (n1, n2), (k, k), |rng| random_maps(rng, n1, n2));
    let w = 0.8;
    let c = p.bijective(w).unwrap();
    let f = |c: &Array2<f64>| p.bijective_objective(c, w);
    let best = f(&c);
    for eps in [1e-1, 1e-3] {
        for _ in 0..10 {
            let delta = rng.matrix(k, k) * eps;
            let (plus, minus) = (f(&(&c + &delta)), f(&(&c - &delta)));
            assert!(
                plus >= best && minus >= best,
                "eps {eps}: {plus} / {minus} < {best}"
            );
            // Zero gradient: the first-order change cancels.
            assert!((plus - minus).abs() <= 1e-8 * (plus + minus - 2.0 * best).abs() + 1e-14);
        }
    }
}

/// The joint update of both directions equals two separate updates, with
/// different basis sizes (so a swapped or transposed product shows).
#[test]
fn bijective_pair_equals_two_separate_updates() {
    let mut rng = Rng::new(21);
    let (n1, n2, k1, k2) = (70, 55, 7, 5);
    // Maps that miss many vertices, so the hit-row shortcut matters.
    let p = Problem::random(&mut rng, (n1, n2), (k1, k2), |rng| {
        let p2p_21 = rng.map(n2, n1 / 3);
        (rng.map(n1, n2 / 2), p2p_21)
    });
    let maps = (&p.p2p_12[..], &p.p2p_21[..]);
    for w in [0.0, 0.8, 3.0] {
        let (c_12, c_21) = fmap_bijective_pair(maps, p.bases(), p.masses(), w).unwrap();
        let expected_12 = p.bijective(w).unwrap();
        // The other direction: S2 and S1 swap roles.
        let (bases_21, masses_21) = (
            (p.phi_2.view(), p.phi_1.view()),
            (&p.mass_2[..], &p.mass_1[..]),
        );
        let expected_21 = fmap_bijective((maps.1, maps.0), bases_21, masses_21, w).unwrap();
        assert_eq!(c_12.dim(), (k2, k1));
        assert_eq!(c_21.dim(), (k1, k2));
        assert!(max_abs_diff(&c_12, &expected_12) < 1e-12, "w {w}");
        assert!(max_abs_diff(&c_21, &expected_21) < 1e-12, "w {w}");
    }
    let bad: Vec<usize> = vec![n1; n2];
    assert!(matches!(
        fmap_bijective_pair((&p.p2p_12, &bad), p.bases(), p.masses(), 1.0),
        Err(EnergyError::IndexOutOfRange { .. })
    ));
}

#[test]
fn orthogonalize_gives_the_nearest_orthogonal_matrix() {
    let mut rng = Rng::new(14);
    let k = 6;
    let c = rng.matrix(k, k);
    let q = orthogonalize(c.view());
    assert!(max_abs_diff(&q.t().dot(&q), &Array2::eye(k)) < 1e-12);
    let dist = |m: &Array2<f64>| common::sq_dist(m, &c);
    let d_q = dist(&q);
    for _ in 0..200 {
        // Random orthogonal candidates: Q factors of random matrices, and
        // small perturbations of the answer, re-orthogonalized.
        let far = orthogonalize(rng.matrix(k, k).view());
        let near = orthogonalize((&q + &(rng.matrix(k, k) * 1e-3)).view());
        assert!(dist(&far) >= d_q && dist(&near) >= d_q);
    }
    // Rectangular: orthonormal rows (k2 < k1).
    let wide = rng.matrix(3, 5);
    let q = orthogonalize(wide.view());
    assert_eq!(q.dim(), (3, 5));
    assert!(max_abs_diff(&q.dot(&q.t()), &Array2::eye(3)) < 1e-12);
    // An orthogonal input is a fixed point.
    let r = orthogonalize(rng.matrix(4, 4).view());
    assert!(max_abs_diff(&orthogonalize(r.view()), &r) < 1e-12);
    // Non-finite input: NaN output, error from the checked version.
    let mut bad = c.clone();
    bad[[0, 0]] = f64::NAN;
    assert!(orthogonalize(bad.view()).iter().all(|v| v.is_nan()));
    assert!(try_orthogonalize(bad.view()).is_err());
}

fn random_precise_map(
    rng: &mut Rng,
    n_rows: usize,
    n_target: usize,
) -> fm_spectral::maps::PrecisePointMap {
    let mut faces_vertices = Vec::new();
    let mut weights = Vec::new();
    for _ in 0..n_rows {
        faces_vertices.push([
            rng.below(n_target),
            rng.below(n_target),
            rng.below(n_target),
        ]);
        let raw = [
            rng.symmetric() + 1.0,
            rng.symmetric() + 1.0,
            rng.symmetric() + 1.0,
        ];
        let s: f64 = raw.iter().sum();
        weights.push(raw.map(|v| v / s));
    }
    fm_spectral::maps::PrecisePointMap {
        faces_vertices,
        weights,
    }
}

#[test]
fn point_map_updates_agree_with_vertex_maps_and_the_dense_formula() {
    use fm_energies::fmap_update::{fmap_bijective_point_maps, fmap_single_point_map};
    use fm_spectral::maps::PointMap;
    let mut rng = Rng::new(15);
    let (n1, n2, k) = (45, 38, 7);
    let p = Problem::random(&mut rng, (n1, n2), (k, k), |rng| random_maps(rng, n1, n2));
    let (phi_1, phi_2) = (&p.phi_1, &p.phi_2);
    let (mass_1, mass_2) = (&p.mass_1, &p.mass_2);
    let (v21, v12) = (
        PointMap::Vertex(p.p2p_21.clone()),
        PointMap::Vertex(p.p2p_12.clone()),
    );
    let w = 0.6;
    let single = fmap_single_point_map(&v21, phi_1.view(), phi_2.view(), mass_2).unwrap();
    assert!(max_abs_diff(&p.single(), &single) < 1e-13);
    let bij_pm = fmap_bijective_point_maps((&v12, &v21), p.bases(), p.masses(), w).unwrap();
    assert!(max_abs_diff(&p.bijective(w).unwrap(), &bij_pm) < 1e-13);
    // Genuine vertex-to-point maps: the single update is Phi_2^T A_2 Pi_21 Phi_1
    // with the sparse Pi_21, and the bijective one minimizes its objective.
    let (p21, p12) = (
        PointMap::Precise(random_precise_map(&mut rng, n2, n1)),
        PointMap::Precise(random_precise_map(&mut rng, n1, n2)),
    );
    let pi_21 = common::dense(&p21.to_sparse(n1).unwrap());
    let pi_21 = Array2::from_shape_fn((n2, n1), |(i, j)| pi_21[(i, j)]);
    let a_2 = Array2::from_diag(&ndarray::Array1::from(mass_2.clone()));
    let expected = phi_2.t().dot(&a_2).dot(&pi_21).dot(phi_1);
    let c = fmap_single_point_map(&p21, phi_1.view(), phi_2.view(), mass_2).unwrap();
    assert!(max_abs_diff(&c, &expected) < 1e-12);
    let c = fmap_bijective_point_maps((&p12, &p21), p.bases(), p.masses(), w).unwrap();
    let f = |c: &Array2<f64>| {
        let pulled_1 = p21.pull_back(phi_1.view()).unwrap();
        let pulled_2 = p12.pull_back(phi_2.view()).unwrap();
        a_norm_sq(&phi_2.dot(c), &pulled_1, mass_2) + w * a_norm_sq(&pulled_2.dot(c), phi_1, mass_1)
    };
    let best = f(&c);
    for _ in 0..10 {
        let delta = rng.matrix(k, k) * 1e-2;
        assert!(f(&(&c + &delta)) >= best && f(&(&c - &delta)) >= best);
    }
    // Rows that do not fit are errors.
    assert!(fmap_single_point_map(&v12, phi_1.view(), phi_2.view(), mass_2).is_err());
}
