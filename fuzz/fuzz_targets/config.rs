#![no_main]
//! TOML solver configuration files (`fm match --config`).
use fm_match::config::SolverConfig;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let preset = SolverConfig::toml_preset(text).ok().flatten();
    let base = preset.unwrap_or_else(|| "dirichlet".into());
    if let Ok(config) = SolverConfig::preset(&base).and_then(|c| c.with_toml(text)) {
        if config.validate().is_ok() {
            let _ = config.k_schedule();
            let _ = config.gamma_schedule();
            let _ = config.max_k();
        }
    }
});
