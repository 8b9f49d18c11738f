//! The factory and the parameter presets.

mod common;

use common::{bumpy_sphere, cotan, gather, noisy_identity, points, Rng};
use fm_energies::smooth::{make_energy, SmoothInput, SmoothKind, SmoothParams};
use fm_energies::EnergyError;

/// Every kind, both presets: builds, solves a noisy self-map of a 642-vertex
/// shape, and does not increase its energy from the starting point.
#[test]
fn every_kind_builds_and_decreases_its_energy() {
    let mut rng = Rng::new(50);
    let s2 = bumpy_sphere(3, 0.2);
    let lap = cotan(&s2);
    let n = s2.n_vertices();
    let basis = fm_spectral::eigen::dense_eigen(&lap, 60).unwrap();
    let x_1 = points(&s2);
    let p2p_21 = noisy_identity(&mut rng, n, 0.15);
    let p2p_12 = noisy_identity(&mut rng, n, 0.15);
    for kind in SmoothKind::ALL {
        for params in [SmoothParams::reference(kind), SmoothParams::paper(kind)] {
            let mut energy = make_energy(&params, &s2, &lap, Some(&basis)).unwrap();
            assert_eq!(energy.name(), kind.name());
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
            let start = if kind == SmoothKind::Shells {
                let target = gather(&x_1, &p2p_21);
                let mut offset = &target - &x_1;
                for (mut row, &a) in offset.rows_mut().into_iter().zip(&lap.mass) {
                    row *= a;
                }
                let phi = basis.truncated(params.shells_k).unwrap();
                &x_1 + &phi.dot(&phi.t().dot(&offset))
            } else {
                gather(&x_1, &p2p_21)
            };
            let (e_start, e_y) = (
                energy.energy(&inp, start.view()),
                energy.energy(&inp, y.view()),
            );
            assert!(
                e_y.is_finite() && e_y <= e_start,
                "{kind:?} {params:?}: {e_y} > {e_start}"
            );
        }
    }
}

#[test]
fn presets_carry_the_documented_weights() {
    let mu = |p: SmoothParams| p.mu().unwrap();
    assert_eq!(mu(SmoothParams::reference(SmoothKind::Dirichlet)), 1e3);
    assert_eq!(mu(SmoothParams::reference(SmoothKind::Arap)), 1e-2);
    assert_eq!(mu(SmoothParams::paper(SmoothKind::Arap)), 1e-1);
    assert_eq!(mu(SmoothParams::paper(SmoothKind::Nicp)), 1e-2);
    assert_eq!(mu(SmoothParams::paper(SmoothKind::Shells)), 1e-3);
    assert_eq!(SmoothParams::reference(SmoothKind::Rhm).rhm_bij_weight, 1e4);
    assert_eq!(
        SmoothParams::reference(SmoothKind::Nicp).nicp_skew_weight,
        1e3
    );
    assert_eq!(
        SmoothParams::reference(SmoothKind::Dirichlet).sm_weight_range,
        [1e-2, 1.0]
    );
    assert_eq!(
        SmoothParams::paper(SmoothKind::Dirichlet).sm_weight_range,
        [0.1, 1.0]
    );
    assert_eq!(
        SmoothParams::default(),
        SmoothParams::reference(SmoothKind::Dirichlet)
    );
}

#[test]
fn params_round_trip_through_serde_and_kinds_parse() {
    for kind in SmoothKind::ALL {
        let params = SmoothParams::reference(kind);
        let json = serde_json::to_string(&params).unwrap();
        assert!(json.contains(&format!("\"kind\":\"{}\"", kind.name())));
        let back: SmoothParams = serde_json::from_str(&json).unwrap();
        assert_eq!(back, params);
        assert_eq!(kind.name().parse::<SmoothKind>().unwrap(), kind);
    }
    assert!("harmonic".parse::<SmoothKind>().is_err());
}

#[test]
fn make_energy_rejects_bad_parameters() {
    let s2 = bumpy_sphere(1, 0.2);
    let lap = cotan(&s2);
    let bad_weight = SmoothParams {
        smooth_weight: 0.0,
        ..SmoothParams::reference(SmoothKind::Dirichlet)
    };
    assert!(matches!(
        make_energy(&bad_weight, &s2, &lap, None),
        Err(EnergyError::InvalidParameter(_))
    ));
    let shells = SmoothParams::reference(SmoothKind::Shells);
    assert!(matches!(
        make_energy(&shells, &s2, &lap, None),
        Err(EnergyError::InvalidParameter(_))
    ));
    let basis = fm_spectral::eigen::dense_eigen(&lap, 10).unwrap();
    let too_big = SmoothParams {
        shells_k: 11,
        ..shells
    };
    assert!(matches!(
        make_energy(&too_big, &s2, &lap, Some(&basis)),
        Err(EnergyError::Spectral(_))
    ));
    // A Laplacian of another mesh.
    let other = cotan(&bumpy_sphere(2, 0.2));
    let arap = SmoothParams::reference(SmoothKind::Arap);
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
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/faust_r/tr_reg_000.off"
    );
    let raw = fm_mesh::io::read_mesh(std::path::Path::new(path)).expect("shared FAUST_r data");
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
    for kind in SmoothKind::ALL {
        let params = SmoothParams::reference(kind);
        let mut energy = make_energy(&params, &mesh, &lap, Some(&basis)).unwrap();
        let inp = SmoothInput {
            p2p_21: &p2p,
            p2p_12: &p2p,
            points_1: x.view(),
            mass_1: &lap.mass,
            y_prev: None,
        };
        let y = energy.solve(&inp).unwrap();
        let start = if kind == SmoothKind::Shells {
            let mut offset = &start_target - &x;
            for (mut row, &a) in offset.rows_mut().into_iter().zip(&lap.mass) {
                row *= a;
            }
            let phi = basis.truncated(params.shells_k).unwrap();
            &x + &phi.dot(&phi.t().dot(&offset))
        } else {
            start_target.clone()
        };
        let (e_start, e_y) = (
            energy.energy(&inp, start.view()),
            energy.energy(&inp, y.view()),
        );
        assert!(
            e_y.is_finite() && e_y < e_start,
            "{kind:?}: {e_y} !< {e_start}"
        );
    }
}
