//! The factory and the parameter presets.

mod common;

use common::{bumpy_sphere, bumpy_with_cotan, cotan, gather, noisy_identity, points, Rng};
use fm_energies::smooth::{
    make_energy, registry, RhmParams, ShellsParams, SmoothInput, SmoothParams, ENERGIES,
};
use fm_energies::EnergyError;
use ndarray::Array2;
use std::sync::Arc;

/// Where an energy's solve starts from the target `Pi_21 X_1` (n x 3) on a
/// self-map of the shape at `x` (n x 3): the target itself, or for Shells its
/// projection `x + Phi Phi^T A (target - x)` on the deformation space.
fn solve_start(
    params: &SmoothParams,
    basis: &fm_spectral::basis::Basis,
    x: &Array2<f64>,
    target: Array2<f64>,
    mass: &[f64],
) -> Array2<f64> {
    let Some(shells) = params.energy_params::<ShellsParams>() else {
        return target;
    };
    let mut offset = &target - x;
    for (mut row, &a) in offset.rows_mut().into_iter().zip(mass) {
        row *= a;
    }
    let phi = basis.truncated(shells.k).unwrap();
    x + &phi.dot(&phi.t().dot(&offset))
}

/// Every kind, both presets: builds, solves a noisy self-map of a 642-vertex
/// shape, and does not increase its energy from the starting point.
#[test]
fn every_kind_builds_and_decreases_its_energy() {
    let mut rng = Rng::new(50);
    let (s2, lap) = bumpy_with_cotan(3, 0.2);
    let n = s2.n_vertices();
    let basis = fm_spectral::eigen::dense_eigen(&lap, 60).unwrap();
    let x_1 = points(&s2);
    let p2p_21 = noisy_identity(&mut rng, n, 0.15);
    let p2p_12 = noisy_identity(&mut rng, n, 0.15);
    for entry in ENERGIES {
        for params in [entry.reference(), entry.paper()] {
            let mut energy = make_energy(&params, &s2, &lap, Some(&basis)).unwrap();
            assert_eq!(energy.name(), entry.name);
            let inp = SmoothInput {
                p2p_21: &p2p_21,
                p2p_12: &p2p_12,
                points_1: x_1.view(),
                mass_1: &lap.mass,
                y_prev: None,
            };
            let y = energy.solve(&inp).unwrap();
            assert_eq!(y.dim(), (n, 3));
            // Shells starts from the projection of Pi_21 X_1 on its space.
            let start = solve_start(&params, &basis, &x_1, gather(&x_1, &p2p_21), &lap.mass);
            let (e_start, e_y) = (
                energy.energy(&inp, start.view()),
                energy.energy(&inp, y.view()),
            );
            assert!(
                e_y.is_finite() && e_y <= e_start,
                "{} {params:?}: {e_y} > {e_start}",
                entry.name
            );
        }
    }
}

#[test]
fn presets_carry_the_documented_weights() {
    let reference = |name: &str| SmoothParams::reference(name).unwrap();
    let paper = |name: &str| SmoothParams::paper(name).unwrap();
    let mu = |p: SmoothParams| p.mu().unwrap();
    assert_eq!(mu(reference("dirichlet")), 1e3);
    assert_eq!(mu(reference("arap")), 1e-2);
    assert_eq!(mu(paper("arap")), 1e-1);
    assert_eq!(mu(paper("nicp")), 1e-2);
    assert_eq!(mu(paper("shells")), 1e-3);
    let rhm = reference("rhm");
    assert_eq!(rhm.energy_params::<RhmParams>().unwrap().bij_weight, 1e4);
    let nicp = reference("nicp");
    let nicp = nicp.energy_params::<fm_energies::smooth::NicpParams>();
    assert_eq!(nicp.unwrap().skew_weight, 1e3);
    assert_eq!(reference("dirichlet").sm_weight_range, [1e-2, 1.0]);
    assert_eq!(paper("dirichlet").sm_weight_range, [0.1, 1.0]);
    assert_eq!(SmoothParams::default(), reference("dirichlet"));
    // Shells is not in the reference code: both sets are the seed's.
    assert_eq!(reference("shells"), paper("shells"));
}

#[test]
fn the_registry_lists_each_energy_once_with_its_own_presets() {
    let names: Vec<&str> = registry::names().collect();
    assert_eq!(names, ["dirichlet", "rhm", "arap", "nicp", "shells"]);
    assert_eq!(
        registry::names_hint(),
        "dirichlet, rhm, arap, nicp or shells"
    );
    for entry in ENERGIES {
        for params in [entry.reference(), entry.paper()] {
            assert_eq!(params.kind(), entry.name);
            params.validate().unwrap();
        }
        assert!(!entry.summary.is_empty());
        assert!(std::ptr::eq(registry::find(entry.name).unwrap(), entry));
    }
    let e = registry::find("harmonic").unwrap_err().to_string();
    assert!(
        e.contains("harmonic") && e.contains("dirichlet, rhm, arap, nicp or shells"),
        "{e}"
    );
}

#[test]
fn params_round_trip_through_serde_json_and_toml() {
    for entry in ENERGIES {
        for params in [entry.reference(), entry.paper()] {
            let json = serde_json::to_string(&params).unwrap();
            assert!(
                json.starts_with(&format!("{{\"kind\":\"{}\"", entry.name)),
                "{json}"
            );
            let back: SmoothParams = serde_json::from_str(&json).unwrap();
            assert_eq!(back, params);
            let text = toml::to_string(&params).unwrap();
            let back: SmoothParams = toml::from_str(&text).unwrap();
            assert_eq!(back, params, "{text}");
        }
    }
    // The energy's own parameters are its table.
    let rhm = toml::to_string(&SmoothParams::reference("rhm").unwrap()).unwrap();
    assert!(
        rhm.contains("[rhm]") && rhm.contains("bij_weight = 10000.0"),
        "{rhm}"
    );
}

/// A `[smooth]` table from TOML text (as a configuration file holds it).
fn smooth_table(text: &str) -> Result<SmoothParams, fm_energies::EnergyError> {
    SmoothParams::from_table(&toml::from_str(text).unwrap(), None)
}

#[test]
fn tables_fill_missing_keys_from_the_reference_and_read_earlier_flat_keys() {
    // Only the kind: the energy's reference.
    assert_eq!(
        smooth_table("kind = 'nicp'").unwrap(),
        SmoothParams::reference("nicp").unwrap()
    );
    let rhm = smooth_table("kind = 'rhm'\nsmooth_weight = 2\n[rhm]\nbij_weight = 5").unwrap();
    assert_eq!(rhm.smooth_weight, 2.0);
    assert_eq!(rhm.energy_params::<RhmParams>().unwrap().bij_weight, 5.0);
    // Earlier configurations: flat, prefixed keys for every energy at once.
    let old = "kind = 'shells'\nrhm_bij_weight = 0.0\nnicp_skew_weight = 7.0\nshells_k = 12\n\
               local_global_iterations = 3\nwarm_start = true\nnicp_area_weighted = false";
    let shells = smooth_table(old).unwrap();
    let own = shells.energy_params::<ShellsParams>().unwrap();
    assert_eq!(
        (own.k, own.local_global_iterations, own.warm_start),
        (12, 3, true)
    );
    let rhm = smooth_table("kind = 'rhm'\nrhm_bij_weight = 3.0").unwrap();
    assert_eq!(rhm.energy_params::<RhmParams>().unwrap().bij_weight, 3.0);
}

#[test]
fn bad_tables_are_errors_that_name_the_key() {
    let message = |text: &str| smooth_table(text).unwrap_err().to_string();
    let e = message("kind = 'harmonic'");
    assert!(e.contains("harmonic") && e.contains("shells"), "{e}");
    assert!(message("smooth_weight = 1").contains("kind"));
    let e = message("kind = 'rhm'\nsmoth_weight = 1");
    assert!(e.contains("smoth_weight"), "{e}");
    let e = message("kind = 'rhm'\n[rhm]\nbij = 1");
    assert!(e.contains("rhm.bij") && e.contains("bij_weight"), "{e}");
    let e = message("kind = 'rhm'\n[nicp]\nskew_weight = 1");
    assert!(
        e.contains("[smooth.nicp]") && e.contains("kind = \"rhm\""),
        "{e}"
    );
    let e = message("kind = 'rhm'\n[rhm]\nbij_weight = 'big'");
    assert!(e.contains("rhm"), "{e}");
    assert!(message("kind = 'rhm'\nsm_weight_range = [1]").contains("sm_weight_range"));
}

#[test]
fn make_energy_rejects_bad_parameters() {
    let (s2, lap) = bumpy_with_cotan(1, 0.2);
    let bad_weight = SmoothParams {
        smooth_weight: 0.0,
        ..SmoothParams::default()
    };
    assert!(matches!(
        make_energy(&bad_weight, &s2, &lap, None),
        Err(EnergyError::InvalidParameter(_))
    ));
    let shells = SmoothParams::reference("shells").unwrap();
    assert!(matches!(
        make_energy(&shells, &s2, &lap, None),
        Err(EnergyError::InvalidParameter(_))
    ));
    let basis = fm_spectral::eigen::dense_eigen(&lap, 10).unwrap();
    let too_big = SmoothParams {
        energy: Arc::new(ShellsParams {
            k: 11,
            ..ShellsParams::default()
        }),
        ..shells
    };
    assert!(matches!(
        make_energy(&too_big, &s2, &lap, Some(&basis)),
        Err(EnergyError::Spectral(_))
    ));
    // A Laplacian of another mesh.
    let other = cotan(&bumpy_sphere(2, 0.2));
    let arap = SmoothParams::reference("arap").unwrap();
    assert!(matches!(
        make_energy(&arap, &s2, &other, None),
        Err(EnergyError::ShapeMismatch(_))
    ));
}

/// A real scan (FAUST_r, ~5000 vertices, obtuse triangles hence some
/// negative cotan weights), preprocessed: every kind decreases its energy
/// from `Pi_21 X_1` (Shells: from its projected start) on a noisy self-map.
#[test]
fn every_kind_decreases_its_energy_on_a_real_mesh() {
    use fm_mesh::preprocess::{preprocess, PreprocessOptions};
    let raw = fm_test_support::shared_mesh("data/faust_r/tr_reg_000.off");
    let mesh = preprocess(&raw, &PreprocessOptions::default())
        .unwrap()
        .mesh;
    let lap = cotan(&mesh);
    let n = mesh.n_vertices();
    let basis = fm_spectral::eigen::eigen_basis(&lap, 50, &Default::default()).unwrap();
    let mut rng = Rng::new(51);
    let x = points(&mesh);
    let p2p = noisy_identity(&mut rng, n, 0.1);
    let start_target = gather(&x, &p2p);
    for entry in ENERGIES {
        let params = entry.reference();
        let mut energy = make_energy(&params, &mesh, &lap, Some(&basis)).unwrap();
        let inp = SmoothInput {
            p2p_21: &p2p,
            p2p_12: &p2p,
            points_1: x.view(),
            mass_1: &lap.mass,
            y_prev: None,
        };
        let y = energy.solve(&inp).unwrap();
        let start = solve_start(&params, &basis, &x, start_target.clone(), &lap.mass);
        let (e_start, e_y) = (
            energy.energy(&inp, start.view()),
            energy.energy(&inp, y.view()),
        );
        assert!(
            e_y.is_finite() && e_y < e_start,
            "{}: {e_y} !< {e_start}",
            entry.name
        );
    }
}
