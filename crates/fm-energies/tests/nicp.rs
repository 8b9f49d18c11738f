//! Non-rigid ICP: exactness on the shape itself, optimality of the normal
//! equations, and the energy of positions.

mod common;

use common::{
    assert_quadratic_minimum, bumpy_sphere, bumpy_with_cotan, gather, max_abs_diff,
    noisy_nearest_map, points, Rng,
};
use fm_energies::smooth::{NicpEnergy, SmoothInput, SmoothnessEnergy};
use ndarray::{Array2, ArrayView2};

fn input<'a>(p2p_21: &'a [usize], x_1: &'a Array2<f64>) -> SmoothInput<'a> {
    SmoothInput {
        p2p_21,
        p2p_12: &[],
        points_1: x_1.view(),
        mass_1: &[],
        y_prev: None,
    }
}

#[test]
fn nicp_with_the_identity_onto_the_shape_itself_returns_the_shape() {
    let (s2, lap) = bumpy_with_cotan(2, 0.2);
    let x = points(&s2);
    let identity: Vec<usize> = (0..s2.n_vertices()).collect();
    for (mu, skew, area) in [(1.0, 1e3, false), (1e-2, 1.0, true)] {
        let weights = if area {
            lap.mass.clone()
        } else {
            vec![1.0; s2.n_vertices()]
        };
        let mut nicp = NicpEnergy::new(&s2, &lap, mu, skew, weights).unwrap();
        let inp = input(&identity, &x);
        let y = nicp.solve(&inp).unwrap();
        assert!(
            max_abs_diff(&y, &x) < 1e-8,
            "mu {mu}: {}",
            max_abs_diff(&y, &x)
        );
        // The transforms are the identity [I; 0].
        let d = nicp.transforms().unwrap().to_owned();
        for j in 0..s2.n_vertices() {
            for k in 0..4 {
                for c in 0..3 {
                    let expected = if k == c { 1.0 } else { 0.0 };
                    assert!(
                        (d[[4 * j + k, c]] - expected).abs() < 1e-6,
                        "vertex {j} row {k} col {c}"
                    );
                }
            }
        }
        assert!(nicp.energy(&inp, y.view()).abs() < 1e-12);
    }
}

#[test]
fn nicp_solution_is_optimal_and_its_energy_of_positions_is_consistent() {
    let mut rng = Rng::new(40);
    let (s2, lap) = bumpy_with_cotan(2, 0.2);
    let s1 = bumpy_sphere(3, 0.3);
    let x_1 = points(&s1);
    let n2 = s2.n_vertices();
    let p2p_21 = noisy_nearest_map(&mut rng, &s1, &s2, 0.2);
    let mut nicp = NicpEnergy::new(&s2, &lap, 1.0, 10.0, vec![1.0; n2]).unwrap();
    let inp = input(&p2p_21, &x_1);
    let y = nicp.solve(&inp).unwrap();
    let d = nicp.transforms().unwrap().to_owned();
    let e_star = nicp.energy_of_transforms(&inp, d.view()).unwrap();
    let energy = |d: ArrayView2<f64>| nicp.energy_of_transforms(&inp, d).unwrap();
    assert_quadratic_minimum(&mut rng, &d, energy, &[1e-1, 1e-3], 5);
    // energy(Y) is the least E(D) over the transforms through Y: at the
    // optimum it equals E(D*), elsewhere it is what solve beat.
    let e_y = nicp.energy(&inp, y.view());
    assert!(
        (e_y - e_star).abs() < 1e-8 * e_star.max(1e-12),
        "{e_y} vs {e_star}"
    );
    let target = gather(&x_1, &p2p_21);
    assert!(nicp.energy(&inp, target.view()) > e_y);
    for _ in 0..5 {
        let delta = rng.matrix(n2, 3) * 1e-2;
        assert!(nicp.energy(&inp, (&y + &delta).view()) >= e_y);
    }
    // The least-stiffness transforms through a position set pass through it.
    let through = nicp.transforms_through(target.view()).unwrap();
    assert!(max_abs_diff(&nicp.apply(through.view()).unwrap(), &target) < 1e-10);
}
