//! HKS / WKS: integrals, limits and sign invariance on a synthetic
//! A-orthonormal basis (no eigensolver needed).

use fm_spectral::descriptors::{
    hks, hks_auto, hks_auto_times, hks_landmarks, hks_landmarks_auto, wks, wks_auto,
    wks_auto_energies, wks_landmarks, wks_landmarks_auto,
};
use fm_spectral::SpectralError;
use fm_test_support::Rng;
use ndarray::{s, Array2};

/// mass (n), eigenvalues (k, ascending, first 0) and an A-orthonormal basis.
fn synthetic_basis(rng: &mut Rng, n: usize, k: usize) -> (Vec<f64>, Vec<f64>, Array2<f64>) {
    let mass: Vec<f64> = (0..n).map(|_| (0.5 + rng.uniform()) / n as f64).collect();
    let mut phi = Array2::from_shape_fn((n, k), |_| rng.uniform() - 0.5);
    for _ in 0..2 {
        for j in 0..k {
            for i in 0..j {
                let c: f64 = (0..n).map(|r| mass[r] * phi[[r, i]] * phi[[r, j]]).sum();
                for r in 0..n {
                    phi[[r, j]] -= c * phi[[r, i]];
                }
            }
            let norm: f64 = (0..n)
                .map(|r| mass[r] * phi[[r, j]] * phi[[r, j]])
                .sum::<f64>()
                .sqrt();
            for r in 0..n {
                phi[[r, j]] /= norm;
            }
        }
    }
    let mut eigenvalues = vec![0.0];
    for i in 1..k {
        eigenvalues.push(eigenvalues[i - 1] + 1.0 + 5.0 * rng.uniform());
    }
    (mass, eigenvalues, phi)
}

fn integrate(mass: &[f64], column: ndarray::ArrayView1<'_, f64>) -> f64 {
    mass.iter().zip(column).map(|(a, v)| a * v).sum()
}

fn flip_signs(rng: &mut Rng, phi: &Array2<f64>) -> Array2<f64> {
    let mut flipped = phi.clone();
    for mut col in flipped.columns_mut() {
        if rng.uniform() < 0.5 {
            col *= -1.0;
        }
    }
    flipped
}

fn max_rel_diff(a: &Array2<f64>, b: &Array2<f64>) -> f64 {
    assert_eq!(a.dim(), b.dim());
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

#[test]
fn hks_integrates_to_the_heat_trace() {
    let mut rng = Rng::new(1);
    let (mass, ev, phi) = synthetic_basis(&mut rng, 80, 15);
    let times = [1e-9, 1e-3, 0.05, 0.3, 2.0];
    let d = hks(&ev, phi.view(), &times, false).unwrap();
    assert_eq!(d.dim(), (80, times.len()));
    for (s, &t) in times.iter().enumerate() {
        let trace: f64 = ev.iter().map(|l| (-t * l).exp()).sum();
        assert!((integrate(&mass, d.column(s)) - trace).abs() < 1e-10 * trace);
    }
    // t -> 0: the HKS tends to sum_i phi_i(x)^2.
    let sum_sq: Vec<f64> = phi
        .rows()
        .into_iter()
        .map(|r| r.iter().map(|v| v * v).sum())
        .collect();
    for (x, &expected) in sum_sq.iter().enumerate() {
        assert!((d[[x, 0]] - expected).abs() < 1e-6 * expected);
    }
    // Scaled: every column integrates to one.
    let scaled = hks(&ev, phi.view(), &times, true).unwrap();
    for s in 0..times.len() {
        assert!((integrate(&mass, scaled.column(s)) - 1.0).abs() < 1e-10);
    }
}

#[test]
fn wks_skips_the_zero_eigenvalue_and_integrates_to_one_when_scaled() {
    let mut rng = Rng::new(2);
    let (mass, ev, phi) = synthetic_basis(&mut rng, 70, 12);
    let (energies, sigma) = wks_auto_energies(&ev, 9).unwrap();
    let d = wks(&ev, phi.view(), &energies, sigma, true).unwrap();
    assert!(d.iter().all(|v| v.is_finite()));
    for s in 0..energies.len() {
        assert!((integrate(&mass, d.column(s)) - 1.0).abs() < 1e-10);
    }
    // Same as the WKS of the basis without its constant eigenpair.
    let without = wks(&ev[1..], phi.slice(s![.., 1..]), &energies, sigma, true).unwrap();
    assert!(max_rel_diff(&d, &without) < 1e-14);
    assert_eq!(wks_auto(&ev, phi.view(), 9).unwrap(), d);
}

#[test]
fn descriptors_do_not_depend_on_eigenvector_signs() {
    let mut rng = Rng::new(3);
    let (_, ev, phi) = synthetic_basis(&mut rng, 60, 10);
    let flipped = flip_signs(&mut rng, &phi);
    let landmarks = [3, 17, 42];
    let pairs = [
        (
            hks_auto(&ev, phi.view(), 6).unwrap(),
            hks_auto(&ev, flipped.view(), 6).unwrap(),
        ),
        (
            wks_auto(&ev, phi.view(), 7).unwrap(),
            wks_auto(&ev, flipped.view(), 7).unwrap(),
        ),
        (
            hks_landmarks_auto(&ev, phi.view(), &landmarks, 4).unwrap(),
            hks_landmarks_auto(&ev, flipped.view(), &landmarks, 4).unwrap(),
        ),
        (
            wks_landmarks_auto(&ev, phi.view(), &landmarks, 5).unwrap(),
            wks_landmarks_auto(&ev, flipped.view(), &landmarks, 5).unwrap(),
        ),
    ];
    for (a, b) in pairs {
        assert!(max_rel_diff(&a, &b) < 1e-13);
    }
}

#[test]
fn landmark_descriptors_follow_the_formula_and_column_order() {
    let mut rng = Rng::new(4);
    let (_, ev, phi) = synthetic_basis(&mut rng, 50, 9);
    let landmarks = [7, 0, 31];
    let times = [0.01, 0.1, 0.5];
    let d = hks_landmarks(&ev, phi.view(), &landmarks, &times, false).unwrap();
    assert_eq!(d.dim(), (50, landmarks.len() * times.len()));
    for (li, &l) in landmarks.iter().enumerate() {
        for (s, &t) in times.iter().enumerate() {
            for x in [0, 13, 49] {
                let expected: f64 = (0..ev.len())
                    .map(|i| (-t * ev[i]).exp() * phi[[l, i]] * phi[[x, i]])
                    .sum();
                assert!((d[[x, li * times.len() + s]] - expected).abs() < 1e-12);
            }
        }
    }
    // At the landmark itself it is the whole-shape HKS there.
    let whole = hks(&ev, phi.view(), &times, false).unwrap();
    for (li, &l) in landmarks.iter().enumerate() {
        for s in 0..times.len() {
            assert!((d[[l, li * times.len() + s]] - whole[[l, s]]).abs() < 1e-12);
        }
    }
    // WKS landmark version: same structure, filter on log-eigenvalues.
    let energies = [0.5, 1.5];
    let sigma = 0.7;
    let w = wks_landmarks(&ev, phi.view(), &landmarks, &energies, sigma, false).unwrap();
    for (li, &l) in landmarks.iter().enumerate() {
        for (s, &e) in energies.iter().enumerate() {
            let expected: f64 = (1..ev.len())
                .map(|i| {
                    let diff = e - ev[i].ln();
                    (-diff * diff / (2.0 * sigma * sigma)).exp() * phi[[l, i]] * phi[[20, i]]
                })
                .sum();
            assert!((w[[20, li * energies.len() + s]] - expected).abs() < 1e-12);
        }
    }
}

#[test]
fn automatic_scales_follow_pyfm() {
    let ev = [0.0, 2.0, 5.0, 40.0];
    let times = hks_auto_times(&ev, 5).unwrap();
    let ln10 = 10f64.ln();
    assert!((times[0] - 4.0 * ln10 / 40.0).abs() < 1e-15);
    assert!((times[4] - 4.0 * ln10 / 2.0).abs() < 1e-14);
    for w in times.windows(3) {
        assert!((w[1] / w[0] - w[2] / w[1]).abs() < 1e-12);
    }
    let (energies, sigma) = wks_auto_energies(&ev, 10).unwrap();
    let (e_min, e_max) = (2f64.ln(), 40f64.ln());
    assert!((sigma - 7.0 * (e_max - e_min) / 10.0).abs() < 1e-15);
    assert!((energies[0] - (e_min + 2.0 * sigma)).abs() < 1e-14);
    assert!((energies[9] - (e_max - 2.0 * sigma)).abs() < 1e-14);
}

#[test]
fn bad_input_is_a_typed_error() {
    let mut rng = Rng::new(5);
    let (_, ev, phi) = synthetic_basis(&mut rng, 20, 5);
    assert!(matches!(
        hks_landmarks(&ev, phi.view(), &[2, 20], &[0.1], true),
        Err(SpectralError::IndexOutOfRange {
            index: 20,
            n_vertices: 20,
            ..
        })
    ));
    assert!(matches!(
        wks_landmarks_auto(&ev, phi.view(), &[25], 4),
        Err(SpectralError::IndexOutOfRange { index: 25, .. })
    ));
    assert!(matches!(
        hks(&ev[..4], phi.view(), &[0.1], true),
        Err(SpectralError::ShapeMismatch(_))
    ));
    assert!(wks(&ev, phi.view(), &[1.0], 0.0, true).is_err());
    assert!(hks_auto(&[0.0, 0.0], phi.slice(s![.., ..2]), 3).is_err());
    assert!(hks(&ev, phi.view(), &[], true).is_err());
}
