//! Pointwise <-> functional map conversions, against dense naive formulas.

use fm_spectral::maps::{
    compose_p2p, fmap_from_p2p, fmap_from_point_map, p2p_from_fmap, pull_back_gram, pull_back_p2p,
    validate_p2p, PointMap, PrecisePointMap,
};
use fm_spectral::SpectralError;
use fm_test_support::Rng;
use ndarray::{s, Array2};

/// A random n x k basis, A-orthonormal for the diagonal mass (modified
/// Gram-Schmidt in the A inner product, twice for accuracy).
fn a_orthonormal_basis(rng: &mut Rng, mass: &[f64], k: usize) -> Array2<f64> {
    let n = mass.len();
    let mut phi = Array2::from_shape_fn((n, k), |_| rng.uniform() - 0.5);
    let a_dot = |x: &Array2<f64>, i: usize, j: usize| -> f64 {
        (0..n).map(|r| mass[r] * x[[r, i]] * x[[r, j]]).sum()
    };
    for _ in 0..2 {
        for j in 0..k {
            for i in 0..j {
                let c = a_dot(&phi, i, j);
                for r in 0..n {
                    phi[[r, j]] -= c * phi[[r, i]];
                }
            }
            let norm = a_dot(&phi, j, j).sqrt();
            for r in 0..n {
                phi[[r, j]] /= norm;
            }
        }
    }
    phi
}

fn random_mass(rng: &mut Rng, n: usize) -> Vec<f64> {
    (0..n).map(|_| 0.5 + rng.uniform()).collect()
}

/// Phi_2^T diag(mass_2) Pi Phi_1 with a dense Pi (tiny sizes only).
fn dense_fmap(
    pi: &Array2<f64>,
    phi_1: &Array2<f64>,
    phi_2: &Array2<f64>,
    mass_2: &[f64],
) -> Array2<f64> {
    let mut a_pi = pi.clone();
    for (mut row, &a) in a_pi.rows_mut().into_iter().zip(mass_2) {
        row *= a;
    }
    phi_2.t().dot(&a_pi.dot(phi_1))
}

fn dense_pi(p2p_21: &[usize], n1: usize) -> Array2<f64> {
    let mut pi = Array2::zeros((p2p_21.len(), n1));
    for (j, &i) in p2p_21.iter().enumerate() {
        pi[[j, i]] = 1.0;
    }
    pi
}

fn max_abs_diff(a: &Array2<f64>, b: &Array2<f64>) -> f64 {
    assert_eq!(a.dim(), b.dim());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn identity_map_gives_identity_fmap() {
    let mut rng = Rng::new(1);
    let mass = random_mass(&mut rng, 60);
    let phi = a_orthonormal_basis(&mut rng, &mass, 12);
    let identity: Vec<usize> = (0..60).collect();
    let c = fmap_from_p2p(&identity, phi.view(), phi.view(), &mass).unwrap();
    assert!(max_abs_diff(&c, &Array2::eye(12)) < 1e-12);
}

#[test]
fn direction_and_shape_on_an_asymmetric_pair() {
    let mut rng = Rng::new(2);
    let (n1, n2, k1, k2) = (40, 25, 7, 5);
    let mass_2 = random_mass(&mut rng, n2);
    let phi_1 = Array2::from_shape_fn((n1, k1), |_| rng.uniform() - 0.5);
    let phi_2 = Array2::from_shape_fn((n2, k2), |_| rng.uniform() - 0.5);
    // An injective map S2 -> S1 (the first n2 entries of a permutation).
    let p2p_21: Vec<usize> = rng.permutation(n1)[..n2].to_vec();
    let c_12 = fmap_from_p2p(&p2p_21, phi_1.view(), phi_2.view(), &mass_2).unwrap();
    assert_eq!(c_12.dim(), (k2, k1));
    let expected = dense_fmap(&dense_pi(&p2p_21, n1), &phi_1, &phi_2, &mass_2);
    assert!(max_abs_diff(&c_12, &expected) < 1e-12);
    // Swapping the roles of the bases must be rejected, not silently accepted.
    assert!(fmap_from_p2p(&p2p_21, phi_2.view(), phi_1.view(), &mass_2).is_err());
}

#[test]
fn complete_basis_round_trip_recovers_a_permutation() {
    let mut rng = Rng::new(3);
    let n = 30;
    let p2p_21 = rng.permutation(n);
    let mass_2 = random_mass(&mut rng, n);
    // The permutation is an isometry of the masses: A_1[p2p_21[j]] = A_2[j].
    let p2p_12 = fm_test_support::inverse_permutation(&p2p_21);
    let mass_1: Vec<f64> = p2p_12.iter().map(|&j| mass_2[j]).collect();
    let phi_1 = a_orthonormal_basis(&mut rng, &mass_1, n);
    let phi_2 = a_orthonormal_basis(&mut rng, &mass_2, n);
    let c_12 = fmap_from_p2p(&p2p_21, phi_1.view(), phi_2.view(), &mass_2).unwrap();
    let recovered = p2p_from_fmap(c_12.view(), phi_1.view(), phi_2.view()).unwrap();
    assert_eq!(recovered, p2p_21);
}

#[test]
fn p2p_from_fmap_uses_the_first_columns_and_checks_sizes() {
    let mut rng = Rng::new(4);
    let phi_1 = Array2::from_shape_fn((20, 6), |_| rng.uniform());
    let phi_2 = Array2::from_shape_fn((15, 8), |_| rng.uniform());
    let c_12 = Array2::from_shape_fn((4, 3), |_| rng.uniform());
    let got = p2p_from_fmap(c_12.view(), phi_1.view(), phi_2.view()).unwrap();
    let emb_1 = phi_1.slice(s![.., ..3]).dot(&c_12.t());
    let emb_2 = phi_2.slice(s![.., ..4]).to_owned();
    let expected = fm_spectral::knn::nearest_neighbors(emb_1.view(), emb_2.view()).unwrap();
    assert_eq!(got, expected);
    let too_big = Array2::<f64>::zeros((9, 3));
    assert!(matches!(
        p2p_from_fmap(too_big.view(), phi_1.view(), phi_2.view()),
        Err(SpectralError::InvalidSize(_))
    ));
}

#[test]
fn one_hot_precise_map_equals_vertex_map() {
    let mut rng = Rng::new(5);
    let (n1, n2) = (30, 22);
    let p2p_21: Vec<usize> = (0..n2).map(|_| rng.below(n1)).collect();
    let f_1 = Array2::from_shape_fn((n1, 4), |_| rng.uniform());
    let vertex = PointMap::Vertex(p2p_21.clone());
    // Spread the one-hot weight over different slots, other slots elsewhere.
    let precise = PointMap::Precise(PrecisePointMap {
        faces_vertices: p2p_21
            .iter()
            .enumerate()
            .map(|(j, &i)| match j % 3 {
                0 => [i, (i + 1) % n1, (i + 2) % n1],
                1 => [(i + 1) % n1, i, (i + 2) % n1],
                _ => [(i + 1) % n1, (i + 2) % n1, i],
            })
            .collect(),
        weights: (0..n2)
            .map(|j| {
                let mut w = [0.0; 3];
                w[j % 3] = 1.0;
                w
            })
            .collect(),
    });
    assert_eq!(
        vertex.pull_back(f_1.view()).unwrap(),
        precise.pull_back(f_1.view()).unwrap()
    );
    let a = vertex.to_sparse(n1).unwrap().to_dense();
    let b = precise.to_sparse(n1).unwrap().to_dense();
    assert_eq!(a, b);
    assert_eq!(a, dense_pi(&p2p_21, n1));
    let mass_2 = random_mass(&mut rng, n2);
    let phi_2 = Array2::from_shape_fn((n2, 3), |_| rng.uniform());
    let c_v = fmap_from_point_map(&vertex, f_1.view(), phi_2.view(), &mass_2).unwrap();
    let c_p = fmap_from_point_map(&precise, f_1.view(), phi_2.view(), &mass_2).unwrap();
    assert!(max_abs_diff(&c_v, &c_p) < 1e-14);
    if let PointMap::Precise(map) = &precise {
        assert_eq!(map.to_vertex_map(), p2p_21);
    }
}

#[test]
fn precise_fmap_matches_dense_sparse_matrix() {
    let mut rng = Rng::new(6);
    let (n1, n2, k1, k2) = (18, 12, 5, 4);
    let map = PrecisePointMap {
        faces_vertices: (0..n2)
            .map(|_| {
                let p = rng.permutation(n1);
                [p[0], p[1], p[2]]
            })
            .collect(),
        weights: (0..n2)
            .map(|_| {
                let (a, b) = (rng.uniform(), rng.uniform());
                let (s, t) = if a + b > 1.0 {
                    (1.0 - a, 1.0 - b)
                } else {
                    (a, b)
                };
                [1.0 - s - t, s, t]
            })
            .collect(),
    };
    let map = PointMap::Precise(map);
    let phi_1 = Array2::from_shape_fn((n1, k1), |_| rng.uniform() - 0.5);
    let phi_2 = Array2::from_shape_fn((n2, k2), |_| rng.uniform() - 0.5);
    let mass_2 = random_mass(&mut rng, n2);
    let pi = map.to_sparse(n1).unwrap();
    assert!(pi.is_csc());
    let pi = pi.to_dense();
    // Each row of Pi sums to one.
    for row in pi.rows() {
        assert!((row.sum() - 1.0).abs() < 1e-14);
    }
    let expected = dense_fmap(&pi, &phi_1, &phi_2, &mass_2);
    let got = fmap_from_point_map(&map, phi_1.view(), phi_2.view(), &mass_2).unwrap();
    assert!(max_abs_diff(&got, &expected) < 1e-13);
    assert!(max_abs_diff(&map.pull_back(phi_1.view()).unwrap(), &pi.dot(&phi_1)) < 1e-14);
}

#[test]
fn composition_and_validation() {
    let p2p_21 = vec![4, 0, 2];
    let p2p_32 = vec![2, 2, 1, 0];
    assert_eq!(compose_p2p(&p2p_21, &p2p_32).unwrap(), vec![2, 2, 0, 4]);
    assert!(matches!(
        compose_p2p(&p2p_21, &[0, 3]),
        Err(SpectralError::IndexOutOfRange {
            index: 3,
            n_vertices: 3,
            ..
        })
    ));
    assert!(validate_p2p(&[0, 1, 4], 5, "p2p_21").is_ok());
    let err = validate_p2p(&[0, 7, 1], 5, "p2p_21").unwrap_err();
    assert!(err.to_string().contains("p2p_21 (entry 1)"), "{err}");
    let mass = vec![1.0; 3];
    let phi = Array2::<f64>::zeros((3, 2));
    assert!(matches!(
        fmap_from_p2p(&[0, 1, 9], phi.view(), phi.view(), &mass),
        Err(SpectralError::IndexOutOfRange { index: 9, .. })
    ));
    assert!(matches!(
        fmap_from_p2p(&[0, 1, 2], phi.view(), phi.view(), &mass[..2]),
        Err(SpectralError::ShapeMismatch(_))
    ));
    let bad = PointMap::Precise(PrecisePointMap {
        faces_vertices: vec![[0, 1, 5]],
        weights: vec![[0.2, 0.3, 0.5]],
    });
    assert!(bad.pull_back(phi.view()).is_err());
    assert!(bad.to_sparse(3).is_err());
}

/// The vertex-map pull-back and its weighted Gram matrix equal the dense
/// `Pi_21 f_1` and `(Pi_21 f_1)^T diag(w) (Pi_21 f_1)`, also for a map that
/// misses vertices, on a column-strided view (a truncated basis); bad ids,
/// lengths and weights are errors.
#[test]
fn pull_back_and_its_gram_match_the_dense_formulas() {
    let mut rng = Rng::new(23);
    let (n1, n2, d) = (40, 55, 9);
    let full = Array2::from_shape_fn((n1, d + 3), |_| rng.uniform() - 0.5);
    let f_1 = full.slice(s![.., ..d]);
    // Only the first 15 vertices of S1 are hit.
    let p2p_21: Vec<usize> = (0..n2).map(|_| rng.below(15)).collect();
    let weights: Vec<f64> = (0..n2).map(|_| rng.uniform()).collect();
    let dense = dense_pi(&p2p_21, n1).dot(&f_1);
    let pulled = pull_back_p2p(&p2p_21, f_1).unwrap();
    assert_eq!(pulled, dense);
    assert_eq!(
        PointMap::Vertex(p2p_21.clone()).pull_back(f_1).unwrap(),
        dense
    );
    let weighted = Array2::from_shape_fn((n2, d), |(j, c)| weights[j] * dense[[j, c]]);
    let expected = dense.t().dot(&weighted);
    let gram = pull_back_gram(&p2p_21, f_1, &weights).unwrap();
    assert!(max_abs_diff(&gram, &expected) < 1e-12);

    let mut bad = p2p_21.clone();
    bad[7] = n1;
    assert!(matches!(
        pull_back_p2p(&bad, f_1),
        Err(SpectralError::IndexOutOfRange { .. })
    ));
    assert!(matches!(
        pull_back_gram(&bad, f_1, &weights),
        Err(SpectralError::IndexOutOfRange { .. })
    ));
    assert!(matches!(
        pull_back_gram(&p2p_21, f_1, &weights[1..]),
        Err(SpectralError::ShapeMismatch(_))
    ));
    let mut negative = weights.clone();
    negative[3] = -1.0;
    assert!(matches!(
        pull_back_gram(&p2p_21, f_1, &negative),
        Err(SpectralError::Numerical(_))
    ));
}
