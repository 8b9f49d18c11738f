use super::*;

/// Reading `toml` fails with a message that contains `needle` (the key or
/// section at fault).
fn assert_config_error(toml: &str, needle: &str) {
    let e = SolverConfig::from_toml_str(toml).unwrap_err();
    assert!(e.to_string().contains(needle), "{toml}: {e}");
}

#[test]
fn every_preset_builds_and_validates() {
    for name in preset_names() {
        let c = SolverConfig::preset(name).unwrap();
        c.validate().unwrap();
        assert_eq!(&c.preset, name);
        assert_eq!(c.k_schedule().len(), c.nit + 1);
    }
}

#[test]
fn preset_values_match_the_reference_table() {
    let z = SolverConfig::preset("zoomout").unwrap();
    assert_eq!((z.k_init, z.step, z.nit, z.n_inner), (20, 5, 16, 1));
    assert_eq!(z.spectral.couple, 1.0);
    assert_eq!(z.spectral.orth_couple, 1.0);
    assert_eq!(z.fmap.update, FmapUpdateKind::Single);
    assert!(z.smooth.is_none());
    assert_eq!(z.k_schedule().last(), Some(&100));

    let d = SolverConfig::preset("dirichlet").unwrap();
    assert_eq!((d.k_init, d.step, d.nit, d.n_inner), (10, 5, 10, 5));
    assert_eq!(d.spectral.global_reweight, 0.25);
    assert!(d.spectral.normalize_terms);
    assert_eq!(d.spectral.orth_couple, 1.0);
    let sm = d.smooth.as_ref().unwrap();
    assert_eq!(sm.kind(), "dirichlet");
    assert_eq!(sm.smooth_weight, 1e-3);
    assert_eq!(sm.sm_weight_range, [1e-2, 1.0]);
    assert_eq!(
        d.k_schedule(),
        vec![10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60]
    );

    let r = SolverConfig::preset("rhm").unwrap();
    let bij = |c: &SolverConfig| {
        let sm = c.smooth.as_ref().unwrap();
        sm.energy_params::<fm_energies::smooth::RhmParams>()
            .unwrap()
            .bij_weight
    };
    assert_eq!(bij(&r), 1e4);
    assert_eq!(r.spectral.orth_couple, 0.0);
    let n = SolverConfig::preset("nicp").unwrap();
    let nicp = n.smooth.as_ref().unwrap();
    let nicp = nicp.energy_params::<fm_energies::smooth::NicpParams>();
    assert_eq!(nicp.unwrap().skew_weight, 1e3);
    let a = SolverConfig::preset("arap").unwrap();
    assert_eq!(a.smooth.as_ref().unwrap().smooth_weight, 1e2);
    let s = SolverConfig::preset("shells").unwrap();
    assert_eq!(s.smooth.as_ref().unwrap().couple_weight, 1e-3);
}

#[test]
fn unknown_preset_lists_the_valid_names() {
    let e = SolverConfig::preset("zoomin").unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("zoomin"), "{msg}");
    for name in preset_names() {
        assert!(msg.contains(name), "{msg}");
    }
}

#[test]
fn gamma_grows_geometrically_over_the_k_values() {
    let d = SolverConfig::preset("dirichlet").unwrap();
    let g = d.gamma_schedule();
    assert_eq!(g.len(), 11);
    assert!((g[0] - 1e-2).abs() < 1e-15);
    assert!((g[10] - 1.0).abs() < 1e-15);
    let ratio = g[1] / g[0];
    for w in g.windows(2) {
        assert!((w[1] / w[0] - ratio).abs() < 1e-12);
    }
    assert!((ratio - 10f64.powf(0.2)).abs() < 1e-12);
}

#[test]
fn k_max_gives_geometric_or_linear_schedules() {
    let mut c = SolverConfig::preset("zoomout").unwrap();
    c.k_init = 10;
    c.nit = 4;
    c.k_max = Some(160);
    c.log_space = true;
    assert_eq!(c.k_schedule(), vec![10, 20, 40, 80, 160]);
    c.log_space = false;
    assert_eq!(c.k_schedule(), vec![10, 47, 85, 122, 160]);
}

#[test]
fn toml_overrides_merge_on_the_named_preset() {
    let c = SolverConfig::from_toml_str(
        "preset = \"dirichlet\"\nnit = 8\n[smooth]\nsmooth_weight = 1e-2\n",
    )
    .unwrap();
    assert_eq!(c.nit, 8);
    assert_eq!(c.k_init, 10);
    let sm = c.smooth.unwrap();
    assert_eq!(sm.smooth_weight, 1e-2);
    // Untouched keys of the same table keep the preset's values.
    assert_eq!(sm.couple_weight, 1.0);
    assert_eq!(sm.sm_weight_range, [1e-2, 1.0]);

    let z = SolverConfig::preset("dirichlet")
        .unwrap()
        .with_toml("preset = 'zoomout'\n[spectral]\ncouple = 0\n")
        .unwrap();
    assert_eq!(z.preset, "zoomout");
    assert_eq!(z.spectral.couple, 0.0);
    assert!(z.smooth.is_none());
}

#[test]
fn unknown_keys_are_named() {
    let e = SolverConfig::from_toml_str("nitt = 3").unwrap_err();
    assert!(
        matches!(&e, MatchError::UnknownConfigKey { key, .. } if key == "nitt"),
        "{e}"
    );
    assert!(e.to_string().contains("nit"));
    let e = SolverConfig::from_toml_str("[smooth]\nsmoth_weight = 1").unwrap_err();
    assert!(
        matches!(&e, MatchError::UnknownConfigKey { key, .. } if key == "smooth.smoth_weight"),
        "{e}"
    );
    assert_config_error("[spectral]\nbij = 1", "spectral.bij");
}

#[test]
fn bad_values_and_syntax_are_errors() {
    assert!(SolverConfig::from_toml_str("nit = \"ten\"").is_err());
    assert!(SolverConfig::from_toml_str("nit = ").is_err());
    assert!(SolverConfig::from_toml_str("preset = 'nope'").is_err());
    assert!(SolverConfig::from_toml_str("n_inner = 0").is_err());
    assert_config_error("[smooth]\nsm_weight_range = [0.0, 1.0]", "sm_weight_range");
    assert_config_error("[spectral]\ncouple = -1", "spectral.couple");
    assert_config_error("spectral = 3", "spectral");
    // A smooth section on a preset without one must name its kind.
    assert_config_error("preset='zoomout'\n[smooth]\nsmooth_weight = 1", "kind");
    let c = SolverConfig::from_toml_str("preset='zoomout'\n[smooth]\nkind = 'rhm'\n").unwrap();
    let sm = c.smooth.unwrap();
    let rhm = sm.energy_params::<fm_energies::smooth::RhmParams>();
    assert_eq!(rhm.unwrap().bij_weight, 1e4);
}

#[test]
fn energy_parameters_come_from_their_table_or_the_earlier_flat_keys() {
    use fm_energies::smooth::{RhmParams, ShellsParams};
    let bij = |c: &SolverConfig| {
        let sm = c.smooth.as_ref().unwrap();
        sm.energy_params::<RhmParams>().unwrap().bij_weight
    };
    let c = SolverConfig::from_toml_str("preset = 'rhm'\n[smooth.rhm]\nbij_weight = 5").unwrap();
    assert_eq!(bij(&c), 5.0);
    // The flat key of earlier files, and the other energies' flat keys
    // (which earlier summaries list for every kind) are accepted.
    let old = "preset = 'rhm'\n[smooth]\nrhm_bij_weight = 6\nshells_k = 3\nnicp_skew_weight = 2";
    let c = SolverConfig::from_toml_str(old).unwrap();
    assert_eq!(bij(&c), 6.0);
    // Another kind starts from that energy's reference parameters.
    let c =
        SolverConfig::from_toml_str("[smooth]\nkind = 'shells'\n[smooth.shells]\nk = 7").unwrap();
    let sm = c.smooth.as_ref().unwrap();
    assert_eq!(sm.couple_weight, 1e-3);
    assert_eq!(sm.energy_params::<ShellsParams>().unwrap().k, 7);
    // Another energy's table, and unknown parameters, are errors naming them.
    assert_config_error("[smooth.rhm]\nbij_weight = 5", "smooth.rhm");
    assert_config_error("preset = 'rhm'\n[smooth.rhm]\nbij = 5", "bij");
    assert_config_error(
        "preset = 'rhm'\n[smooth.rhm]\nbij_weight = -1",
        "smooth.rhm.bij_weight",
    );
}

#[test]
fn integers_are_accepted_for_float_keys() {
    let c = SolverConfig::from_toml_str("[smooth]\nsmooth_weight = 2").unwrap();
    assert_eq!(c.smooth.unwrap().smooth_weight, 2.0);
}

#[test]
fn a_config_round_trips_through_toml() {
    for name in preset_names() {
        let c = SolverConfig::preset(name).unwrap();
        let text = toml::to_string(&c).unwrap();
        let back = SolverConfig::from_toml_str(&text).unwrap();
        assert_eq!(toml::to_string(&back).unwrap(), text, "{name}");
    }
}

#[test]
fn from_toml_file_names_the_file() {
    let dir = std::env::temp_dir().join(format!("fm-match-config-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(&path, "preset = 'dirichlet'\nstepp = 3\n").unwrap();
    let e = SolverConfig::from_toml_file(&path).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("bad.toml") && msg.contains("stepp"), "{msg}");
    std::fs::write(&path, "preset = 'arap'\nnit = 3\n").unwrap();
    let c = SolverConfig::from_toml_file(&path).unwrap();
    assert_eq!((c.preset.as_str(), c.nit), ("arap", 3));
    assert!(SolverConfig::from_toml_file(dir.join("missing.toml")).is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}
