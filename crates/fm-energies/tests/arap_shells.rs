//! ARAP and Smooth Shells: rigid invariance, monotone local/global steps,
//! optimality of the global step.

mod common;

use common::{
    assert_quadratic_minimum, bumpy_sphere, bumpy_with_cotan, gather, max_abs_diff, noisy_identity,
    noisy_nearest_map, points, random_basis, Rng,
};
use fm_energies::smooth::{ArapEnergy, ShellsEnergy, SmoothInput, SmoothnessEnergy};
use ndarray::{Array2, ArrayView2};

fn input<'a>(
    p2p_21: &'a [usize],
    x_1: &'a Array2<f64>,
    y_prev: Option<&'a Array2<f64>>,
) -> SmoothInput<'a> {
    SmoothInput {
        p2p_21,
        p2p_12: &[],
        points_1: x_1.view(),
        mass_1: &[],
        y_prev: y_prev.map(|y| y.view()),
    }
}

/// `x R^T + t` row by row, R a rotation about a generic axis.
fn rigidly_moved(x: &Array2<f64>) -> Array2<f64> {
    let (a, b) = (0.7f64, -1.1f64);
    let rz = ndarray::array![
        [a.cos(), -a.sin(), 0.0],
        [a.sin(), a.cos(), 0.0],
        [0.0, 0.0, 1.0]
    ];
    let rx = ndarray::array![
        [1.0, 0.0, 0.0],
        [0.0, b.cos(), -b.sin()],
        [0.0, b.sin(), b.cos()]
    ];
    let r = rz.dot(&rx);
    let mut y = x.dot(&r.t());
    for mut row in y.rows_mut() {
        row += &ndarray::array![0.3, -0.2, 1.5];
    }
    y
}

#[test]
fn arap_on_a_rigid_copy_returns_the_copy_with_zero_energy() {
    let (s2, lap) = bumpy_with_cotan(2, 0.2);
    let x_1 = rigidly_moved(&points(&s2));
    let identity: Vec<usize> = (0..s2.n_vertices()).collect();
    for mu in [1e-2, 1.0] {
        let mut arap = ArapEnergy::new(&s2, &lap, mu, 1, false).unwrap();
        let inp = input(&identity, &x_1, None);
        let y = arap.solve(&inp).unwrap();
        assert!(
            max_abs_diff(&y, &x_1) < 1e-9,
            "mu {mu}: {}",
            max_abs_diff(&y, &x_1)
        );
        assert!(arap.energy(&inp, y.view()).abs() < 1e-16);
        // The rest pose itself is not a zero of the coupled energy.
        assert!(arap.energy(&inp, points(&s2).view()) > 1e-3);
    }
}

#[test]
fn arap_solve_decreases_the_energy_and_solves_its_global_step() {
    let mut rng = Rng::new(30);
    let (s2, lap) = bumpy_with_cotan(2, 0.2);
    let s1 = bumpy_sphere(3, 0.1);
    let x_1 = rigidly_moved(&points(&s1));
    let p2p_21 = noisy_nearest_map(&mut rng, &s1, &s2, 0.2);
    let mu = 0.1;
    let mut arap = ArapEnergy::new(&s2, &lap, mu, 1, true).unwrap();
    let target = gather(&x_1, &p2p_21);
    let inp = input(&p2p_21, &x_1, None);
    let y = arap.solve(&inp).unwrap();
    let (e_target, e_y) = (
        arap.energy(&inp, target.view()),
        arap.energy(&inp, y.view()),
    );
    assert!(e_y < e_target, "{e_y} !< {e_target}");
    // The global step is exact for the rotations of the guess (Pi_21 X_1):
    // E(R, .) is a convex quadratic minimized at y.
    let rotations = arap.rotations(target.view()).unwrap();
    let energy = |y: ArrayView2<f64>| arap.energy_with_rotations(&inp, &rotations, y).unwrap();
    assert_quadratic_minimum(&mut rng, &y, energy, &[1e-1, 1e-3], 5);
    // Warm-started iterations keep decreasing the energy.
    let mut previous = y;
    let mut e_prev = e_y;
    for _ in 0..5 {
        let inp = input(&p2p_21, &x_1, Some(&previous));
        let next = arap.solve(&inp).unwrap();
        let e_next = arap.energy(&inp, next.view());
        assert!(e_next <= e_prev * (1.0 + 1e-12), "{e_next} > {e_prev}");
        e_prev = e_next;
        previous = next;
    }
    // Rotations are proper: det = 1, R^T R = I.
    for r in arap.rotations(previous.view()).unwrap() {
        let m = Array2::from_shape_fn((3, 3), |(a, b)| r[a][b]);
        assert!(max_abs_diff(&m.t().dot(&m), &Array2::eye(3)) < 1e-10);
        let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
            - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
            + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
        assert!((det - 1.0).abs() < 1e-10);
    }
}

/// With the full basis (K = n2) the deformation space is everything: the
/// solve is the unrestricted global step, so the gradient of the fixed-
/// rotation energy vanishes in every direction, and a rigid copy is
/// reproduced exactly.
#[test]
fn shells_with_the_full_basis_is_unrestricted_arap_with_area_coupling() {
    let mut rng = Rng::new(31);
    let (s2, lap) = bumpy_with_cotan(2, 0.2);
    let n2 = s2.n_vertices();
    let phi = random_basis(&mut rng, &lap.mass, n2);
    let mu = 0.5;
    let mut shells = ShellsEnergy::new(&s2, &lap, phi.view(), mu, 1, false).unwrap();
    // Rigid copy.
    let x_1 = rigidly_moved(&points(&s2));
    let identity: Vec<usize> = (0..n2).collect();
    let inp = input(&identity, &x_1, None);
    let y = shells.solve(&inp).unwrap();
    assert!(max_abs_diff(&y, &x_1) < 1e-8, "{}", max_abs_diff(&y, &x_1));
    assert!(shells.energy(&inp, y.view()).abs() < 1e-14);
    // Random map: zero gradient in all directions at fixed rotations.
    let p2p_21 = rng.map(n2, n2);
    let inp = input(&p2p_21, &x_1, None);
    let y = shells.solve(&inp).unwrap();
    let target = gather(&x_1, &p2p_21);
    assert!(shells.energy(&inp, y.view()) < shells.energy(&inp, target.view()));
    let rotations = shells.rotations(target.view()).unwrap();
    let energy = |y: ArrayView2<f64>| shells.energy_with_rotations(&inp, &rotations, y).unwrap();
    assert_quadratic_minimum(&mut rng, &y, energy, &[1e-3], 5);
}

/// With a truncated basis the solution stays in `X_2 + span(Phi)`, does not
/// increase the energy from the projected guess, and is optimal along the
/// deformation space for the guess's rotations.
#[test]
fn shells_with_a_truncated_basis_is_optimal_in_its_space() {
    let mut rng = Rng::new(32);
    let (s2, lap) = bumpy_with_cotan(2, 0.2);
    let n2 = s2.n_vertices();
    let k = 20;
    let basis = fm_spectral::eigen::dense_eigen(&lap, k).unwrap();
    let phi = basis.vectors.clone();
    let mu = 1e-1;
    let mut shells = ShellsEnergy::new(&s2, &lap, phi.view(), mu, 1, false).unwrap();
    let x_1 = rigidly_moved(&points(&bumpy_sphere(2, 0.3)));
    let p2p_21 = noisy_identity(&mut rng, n2, 0.3);
    let inp = input(&p2p_21, &x_1, None);
    let y = shells.solve(&inp).unwrap();
    let d = shells.coefficients().unwrap().to_owned();
    assert_eq!(d.dim(), (k, 3));
    assert!(max_abs_diff(&y, &shells.deformed(d.view()).unwrap()) < 1e-12);
    // The projected guess X_2 + Phi Phi^T A (Pi X - X_2).
    let x_2 = points(&s2);
    let target = gather(&x_1, &p2p_21);
    let mut offset = &target - &x_2;
    for (mut row, &a) in offset.rows_mut().into_iter().zip(&lap.mass) {
        row *= a;
    }
    let d_guess = phi.t().dot(&offset);
    let guess = shells.deformed(d_guess.view()).unwrap();
    assert!(shells.energy(&inp, y.view()) <= shells.energy(&inp, guess.view()));
    let rotations = shells.rotations(guess.view()).unwrap();
    // Along the deformation space: the energy of X_2 + Phi D as a function of D.
    let energy = |d: ArrayView2<f64>| {
        let y = shells.deformed(d).unwrap();
        shells
            .energy_with_rotations(&inp, &rotations, y.view())
            .unwrap()
    };
    assert_quadratic_minimum(&mut rng, &d, energy, &[1e-2], 5);
}
