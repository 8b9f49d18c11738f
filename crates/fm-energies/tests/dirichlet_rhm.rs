//! Dirichlet and RHM energies against dense references and optimality.

mod common;

use common::{bumpy_sphere, cotan, dense, gather, max_abs, max_abs_diff, points, Rng};
use faer::linalg::solvers::Solve;
use fm_energies::smooth::{DirichletEnergy, RhmEnergy, SmoothInput, SmoothnessEnergy};
use fm_energies::EnergyError;
use ndarray::Array2;

fn to_faer(a: &Array2<f64>) -> faer::Mat<f64> {
    faer::Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[[i, j]])
}

fn from_faer(m: &faer::Mat<f64>) -> Array2<f64> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)])
}

fn input<'a>(
    p2p_21: &'a [usize],
    p2p_12: &'a [usize],
    x_1: &'a Array2<f64>,
    mass_1: &'a [f64],
) -> SmoothInput<'a> {
    SmoothInput {
        p2p_21,
        p2p_12,
        points_1: x_1.view(),
        mass_1,
        y_prev: None,
    }
}

/// S1: a bumpy sphere of 642 vertices; S2: another of 162; a random map.
struct Pair {
    x_1: Array2<f64>,
    mass_1: Vec<f64>,
    lap_2: fm_mesh::Laplacian,
    p2p_21: Vec<usize>,
    p2p_12: Vec<usize>,
}

fn pair(seed: u64) -> Pair {
    let mut rng = Rng::new(seed);
    let s1 = bumpy_sphere(3, 0.2);
    let s2 = bumpy_sphere(2, 0.1);
    let lap_1 = cotan(&s1);
    Pair {
        x_1: points(&s1),
        mass_1: lap_1.mass,
        lap_2: cotan(&s2),
        p2p_21: rng.map(s2.n_vertices(), s1.n_vertices()),
        p2p_12: rng.map(s1.n_vertices(), s2.n_vertices()),
    }
}

#[test]
fn dirichlet_solve_equals_a_dense_solve() {
    let p = pair(20);
    for mu in [1e3, 1.0, 1e-2] {
        let mut energy = DirichletEnergy::new(&p.lap_2, mu).unwrap();
        let inp = input(&p.p2p_21, &p.p2p_12, &p.x_1, &p.mass_1);
        let y = energy.solve(&inp).unwrap();
        let n2 = p.lap_2.mass.len();
        let mut matrix = dense(&p.lap_2.stiffness);
        let mut rhs = gather(&p.x_1, &p.p2p_21);
        for j in 0..n2 {
            matrix[(j, j)] += mu * p.lap_2.mass[j];
            for c in 0..3 {
                rhs[[j, c]] *= mu * p.lap_2.mass[j];
            }
        }
        let reference = from_faer(&matrix.partial_piv_lu().solve(to_faer(&rhs)));
        let err = max_abs_diff(&y, &reference);
        assert!(err < 1e-9 * max_abs(&reference).max(1.0), "mu {mu}: {err}");
    }
}

/// The gradient of `tr(Y^T W Y) + mu ||Y - T||_A^2` is `2 (W Y + mu A (Y - T))`.
fn dirichlet_gradient(
    lap: &fm_mesh::Laplacian,
    mu: f64,
    y: &Array2<f64>,
    target: &Array2<f64>,
) -> Array2<f64> {
    let w = dense(&lap.stiffness);
    let wy = from_faer(&(&w * to_faer(y)));
    let mut g = wy;
    for j in 0..y.nrows() {
        for c in 0..3 {
            g[[j, c]] += mu * lap.mass[j] * (y[[j, c]] - target[[j, c]]);
        }
    }
    g * 2.0
}

#[test]
fn dirichlet_solution_is_optimal() {
    let p = pair(21);
    let mut rng = Rng::new(210);
    let mu = 10.0;
    let mut energy = DirichletEnergy::new(&p.lap_2, mu).unwrap();
    let inp = input(&p.p2p_21, &p.p2p_12, &p.x_1, &p.mass_1);
    let y = energy.solve(&inp).unwrap();
    let target = gather(&p.x_1, &p.p2p_21);
    let e_star = energy.energy(&inp, y.view());
    assert!(e_star < energy.energy(&inp, target.view()));
    let gradient = dirichlet_gradient(&p.lap_2, mu, &y, &target);
    let scale = max_abs(&dirichlet_gradient(&p.lap_2, mu, &target, &target));
    assert!(
        max_abs(&gradient) < 1e-10 * scale,
        "gradient {} vs {scale}",
        max_abs(&gradient)
    );
    for eps in [1e-1, 1e-4] {
        for _ in 0..5 {
            let delta = rng.matrix(y.nrows(), 3) * eps;
            assert!(energy.energy(&inp, (&y + &delta).view()) >= e_star);
            assert!(energy.energy(&inp, (&y - &delta).view()) >= e_star);
        }
    }
}

#[test]
fn rhm_with_zero_beta_is_dirichlet() {
    let p = pair(22);
    let mu = 3.0;
    let mut dirichlet = DirichletEnergy::new(&p.lap_2, mu).unwrap();
    let mut rhm = RhmEnergy::new(&p.lap_2, mu, 0.0).unwrap();
    let inp = input(&p.p2p_21, &p.p2p_12, &p.x_1, &p.mass_1);
    let (y_d, y_r) = (dirichlet.solve(&inp).unwrap(), rhm.solve(&inp).unwrap());
    assert!(max_abs_diff(&y_d, &y_r) < 1e-12);
    assert!((dirichlet.energy(&inp, y_d.view()) - rhm.energy(&inp, y_r.view())).abs() < 1e-12);
}

/// The RHM solve equals the dense solve of the full formula (with the
/// explicit product `Pi_12^T A_1 Pi_12`), and refactoring for new maps
/// (same symbolic analysis) stays exact.
#[test]
fn rhm_solve_equals_a_dense_solve_for_successive_maps() {
    let p = pair(23);
    let mut rng = Rng::new(230);
    let (mu, beta) = (1.0, 50.0);
    let mut rhm = RhmEnergy::new(&p.lap_2, mu, beta).unwrap();
    let (n1, n2) = (p.x_1.nrows(), p.lap_2.mass.len());
    for round in 0..3 {
        let p2p_21 = rng.map(n2, n1);
        let p2p_12 = rng.map(n1, n2);
        let inp = input(&p2p_21, &p2p_12, &p.x_1, &p.mass_1);
        let y = rhm.solve(&inp).unwrap();
        let mut pi_12 = faer::Mat::<f64>::zeros(n1, n2);
        for (i, &j) in p2p_12.iter().enumerate() {
            pi_12[(i, j)] = 1.0;
        }
        let a_1 = faer::Mat::<f64>::from_fn(n1, n1, |i, j| if i == j { p.mass_1[i] } else { 0.0 });
        let a_2 =
            faer::Mat::<f64>::from_fn(n2, n2, |i, j| if i == j { p.lap_2.mass[i] } else { 0.0 });
        let matrix =
            dense(&p.lap_2.stiffness) + &a_2 * mu + pi_12.transpose() * &a_1 * &pi_12 * beta;
        let x_1 = to_faer(&p.x_1);
        let rhs =
            &a_2 * to_faer(&gather(&p.x_1, &p2p_21)) * mu + pi_12.transpose() * &a_1 * &x_1 * beta;
        let reference = from_faer(&matrix.partial_piv_lu().solve(&rhs));
        let err = max_abs_diff(&y, &reference);
        assert!(
            err < 1e-9 * max_abs(&reference).max(1.0),
            "round {round}: {err}"
        );
        // First-order optimality through the energy: symmetric differences cancel.
        let e_star = rhm.energy(&inp, y.view());
        for _ in 0..4 {
            let delta = rng.matrix(n2, 3) * 1e-3;
            let plus = rhm.energy(&inp, (&y + &delta).view());
            let minus = rhm.energy(&inp, (&y - &delta).view());
            assert!(plus >= e_star && minus >= e_star);
            assert!((plus - minus).abs() < 1e-6 * (plus + minus - 2.0 * e_star));
        }
        assert!(e_star <= rhm.energy(&inp, gather(&p.x_1, &p2p_21).view()));
    }
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let p = pair(24);
    let mut energy = DirichletEnergy::new(&p.lap_2, 1.0).unwrap();
    let short = &p.p2p_21[1..];
    let inp = input(short, &p.p2p_12, &p.x_1, &p.mass_1);
    assert!(matches!(
        energy.solve(&inp),
        Err(EnergyError::ShapeMismatch(_))
    ));
    assert!(energy
        .energy(&inp, Array2::zeros((p.p2p_21.len(), 3)).view())
        .is_nan());
    let mut rhm = RhmEnergy::new(&p.lap_2, 1.0, 1.0).unwrap();
    let mut bad_12 = p.p2p_12.clone();
    bad_12[0] = p.lap_2.mass.len();
    let inp = input(&p.p2p_21, &bad_12, &p.x_1, &p.mass_1);
    assert!(matches!(
        rhm.solve(&inp),
        Err(EnergyError::IndexOutOfRange { .. })
    ));
    assert!(DirichletEnergy::new(&p.lap_2, 0.0).is_err());
    assert!(RhmEnergy::new(&p.lap_2, 1.0, f64::NAN).is_err());
}
