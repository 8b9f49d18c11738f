//! The eigensolver against closed-form spectra of the continuous problem
//! (up to the mesh's discretization error) and on disconnected meshes.

mod eigen_support;

use eigen_support::*;
use fm_mesh::laplacian::cotan_laplacian;
use fm_spectral::eigen::{eigen_basis, EigenOptions};
use std::f64::consts::PI;

/// Unit sphere: eigenvalues l(l+1) with multiplicity 2l+1. The icosphere
/// keeps only the icosahedral symmetry, so each group splits slightly; its
/// 2l+1 members must stay within 1% of each other and within 1.5% of
/// l(l+1) (the discretization error of this mesh grows with l: 1.2% at
/// l = 5), and the next group must start clearly above (no member missing
/// or duplicated).
#[test]
fn unit_sphere_has_groups_of_2l_plus_1_at_l_l_plus_1() {
    let mesh = icosphere(4, [0.0; 3]);
    assert_eq!(mesh.n_vertices(), 2562);
    let lap = cotan_laplacian(&mesh);
    let area: f64 = lap.mass.iter().sum();
    assert!((area - 4.0 * PI).abs() < 0.01 * 4.0 * PI, "area {area}");
    // l = 0..5 are 36 values; 49 reaches l = 6 so that group 5's upper end
    // is checked against the start of group 6.
    let basis = eigen_basis(&lap, 49, &EigenOptions::default()).unwrap();
    let ev = &basis.eigenvalues;
    assert!(ev[0].abs() < 1e-8, "lambda_0 = {}", ev[0]);
    let mut start = 1;
    for l in 1..=5usize {
        let exact = (l * (l + 1)) as f64;
        let group = &ev[start..start + 2 * l + 1];
        let (lo, hi) = (group[0], group[2 * l]);
        assert!(
            (lo - exact).abs() < 0.015 * exact && (hi - exact).abs() < 0.015 * exact,
            "group l = {l}: [{lo}, {hi}] vs {exact}"
        );
        assert!(
            (hi - lo) < 0.01 * exact,
            "group l = {l} spread [{lo}, {hi}]"
        );
        let next = ev[start + 2 * l + 1];
        let next_exact = ((l + 1) * (l + 2)) as f64;
        assert!(
            next > 0.5 * (exact + next_exact),
            "the value after group l = {l} is {next}, expected near {next_exact}"
        );
        start += 2 * l + 1;
    }
    assert!(orthonormality_error(basis.vectors.view(), &lap.mass) < 1e-10);
    assert!(max_relative_residual(&lap, ev, basis.vectors.view()) < 1e-8);
}

/// Free (Neumann) rectangle [0, a] x [0, b]: eigenvalues
/// pi^2 (m^2 / a^2 + n^2 / b^2), m, n >= 0.
#[test]
fn neumann_rectangle_matches_separable_spectrum() {
    let (a, b) = (1.0, 0.7);
    let mesh = grid(a, b, 60, 42);
    let lap = cotan_laplacian(&mesh);
    let mut exact: Vec<f64> = (0..8)
        .flat_map(|m| (0..8).map(move |n| (m, n)))
        .map(|(m, n)| PI * PI * ((m * m) as f64 / (a * a) + (n * n) as f64 / (b * b)))
        .collect();
    exact.sort_by(f64::total_cmp);
    let k = 12;
    let basis = eigen_basis(&lap, k, &EigenOptions::default()).unwrap();
    assert!(basis.eigenvalues[0].abs() < 1e-8);
    for (j, (&got, &want)) in basis.eigenvalues.iter().zip(&exact).enumerate().skip(1) {
        assert!(
            (got - want).abs() < 0.02 * want,
            "eigenvalue {j}: {got} vs pi^2 (m^2/a^2 + n^2/b^2) = {want}"
        );
    }
    assert!(orthonormality_error(basis.vectors.view(), &lap.mass) < 1e-10);
}

/// Two disjoint spheres: the constants of each component are two
/// independent zero modes; the first nonzero eigenvalue (2 for unit
/// spheres) has multiplicity 3 + 3.
#[test]
fn two_disjoint_spheres_have_two_zero_eigenvalues() {
    let mesh = union(&icosphere(3, [0.0; 3]), &icosphere(3, [3.0, 0.0, 0.0]));
    let n1 = 642;
    let lap = cotan_laplacian(&mesh);
    let basis = eigen_basis(&lap, 10, &EigenOptions::default()).unwrap();
    let ev = &basis.eigenvalues;
    assert!(ev[0].abs() < 1e-8 && ev[1].abs() < 1e-8, "{:?}", &ev[..3]);
    for &x in &ev[2..8] {
        assert!((x - 2.0).abs() < 0.05, "expected ~2, got {x} in {ev:?}");
    }
    assert!(ev[8] > 5.0, "{ev:?}");
    // The zero modes are constant on each component.
    for j in 0..2 {
        let phi = basis.vectors.column(j);
        for range in [0..n1, n1..2 * n1] {
            let first = phi[range.start];
            for i in range {
                assert!(
                    (phi[i] - first).abs() < 1e-8,
                    "mode {j} varies inside a component"
                );
            }
        }
    }
    assert!(orthonormality_error(basis.vectors.view(), &lap.mass) < 1e-10);
}
