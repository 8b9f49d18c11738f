//! Reading a configuration from TOML: overrides merged on a preset, key by
//! key, every key checked against the configuration's own (a typo is an
//! error naming it and the valid keys at its level).

use super::{preset_help, SolverConfig};
use crate::MatchError;
use fm_energies::smooth::{registry, SmoothParams};
use std::path::Path;

impl SolverConfig {
    /// Apply TOML overrides on top of this configuration.
    ///
    /// A `preset = "NAME"` key restarts from that preset (unless it is the
    /// one this configuration came from, whose current values are kept);
    /// every other key replaces the value of the same key, tables merging
    /// key by key. A `[smooth]` section naming another `kind` (or added to a
    /// preset without one) starts from that energy's reference parameters.
    /// A user's own energy in `self.smooth` (not registered) keeps working:
    /// its `[smooth.NAME]` keys are read by it. Errors: TOML syntax (with
    /// its line), an unknown key (naming it and the valid keys at that
    /// level), a value of the wrong type, or a parameter outside its range
    /// ([`SolverConfig::validate`]).
    pub fn with_toml(self, text: &str) -> Result<SolverConfig, MatchError> {
        let mut overrides: toml::Table = toml::from_str(text)
            .map_err(|e| MatchError::Config(format!("configuration is not valid TOML: {e}")))?;
        let base = match overrides.remove("preset") {
            None => self,
            Some(toml::Value::String(name)) if name == self.preset => self,
            Some(toml::Value::String(name)) => SolverConfig::preset(&name)?,
            Some(other) => {
                return Err(MatchError::Config(format!(
                    "'preset' must be a string naming a preset ({}), not {other}",
                    preset_help()
                )))
            }
        };
        let known = base.smooth.clone();
        check_known_keys(&overrides, &key_template(known.as_ref())?, "")?;
        if let Some(toml::Value::Table(sm)) = overrides.get_mut("smooth") {
            // Earlier flat keys into the energy's table, so they override
            // the base's values of the same parameters when merged.
            SmoothParams::upgrade_legacy_keys(sm, known.as_ref())
                .map_err(|e| MatchError::Config(format!("[smooth]: {e}")))?;
        }
        let mut merged = to_table(&base)?;
        // A [smooth] section naming a kind other than the base's (or added
        // to a preset without one) starts from that energy's reference.
        if let Some(toml::Value::Table(sm)) = overrides.get("smooth") {
            if let Some(toml::Value::String(kind)) = sm.get("kind") {
                if known.as_ref().is_none_or(|k| k.kind() != kind) {
                    let reference = SmoothParams::reference(kind)
                        .and_then(|p| p.to_table())
                        .map_err(|e| MatchError::Config(format!("[smooth]: {e}")))?;
                    merged.insert("smooth".into(), toml::Value::Table(reference));
                }
            }
        }
        merge_tables(&mut merged, overrides);
        let smooth = match merged.remove("smooth") {
            None => None,
            Some(toml::Value::Table(table)) => Some(
                SmoothParams::from_table(&table, known.as_ref())
                    .map_err(|e| MatchError::Config(format!("[smooth]: {e}")))?,
            ),
            Some(other) => {
                return Err(MatchError::Config(format!(
                    "'smooth' must be a table ([smooth] with `kind = \"NAME\"`, NAME one of {}), \
                     not {other}",
                    registry::names_hint()
                )))
            }
        };
        let mut config: SolverConfig = toml::Value::Table(merged)
            .try_into()
            .map_err(|e| MatchError::Config(format!("invalid configuration value: {e}")))?;
        config.smooth = smooth;
        config.validate()?;
        Ok(config)
    }

    /// Read a TOML configuration file: its `preset` key (default
    /// `dirichlet`) with the file's other keys as overrides.
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<SolverConfig, MatchError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| MatchError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        SolverConfig::from_toml_str(&text).map_err(|e| match e {
            MatchError::Config(message) => {
                MatchError::Config(format!("{}: {message}", path.display()))
            }
            MatchError::UnknownConfigKey { key, valid } => MatchError::Config(format!(
                "{}: unknown configuration key '{key}' (valid keys here: {valid})",
                path.display()
            )),
            other => other,
        })
    }

    /// The `preset` a TOML configuration names, if any (an error if the
    /// text is not TOML or `preset` is not a string).
    pub fn toml_preset(text: &str) -> Result<Option<String>, MatchError> {
        let table: toml::Table = toml::from_str(text)
            .map_err(|e| MatchError::Config(format!("configuration is not valid TOML: {e}")))?;
        match table.get("preset") {
            None => Ok(None),
            Some(toml::Value::String(name)) => Ok(Some(name.clone())),
            Some(other) => Err(MatchError::Config(format!(
                "'preset' must be a string naming a preset ({}), not {other}",
                preset_help()
            ))),
        }
    }

    /// As [`SolverConfig::from_toml_file`], from the text of a file.
    pub fn from_toml_str(text: &str) -> Result<SolverConfig, MatchError> {
        SolverConfig::preset("dirichlet")?.with_toml(text)
    }
}

fn to_table(config: &SolverConfig) -> Result<toml::Table, MatchError> {
    match toml::Value::try_from(config) {
        Ok(toml::Value::Table(t)) => Ok(t),
        Ok(_) => Err(MatchError::Config(
            "internal: the configuration did not serialize to a table".into(),
        )),
        Err(e) => Err(MatchError::Config(format!(
            "internal: the configuration did not serialize: {e}"
        ))),
    }
}

/// A table with every key a configuration can have: a smooth preset with
/// `k_max` set (optional fields are absent when unset), and under `smooth`
/// every energy's table (with `extra`'s, a user's own energy).
fn key_template(extra: Option<&SmoothParams>) -> Result<toml::Table, MatchError> {
    let mut full = SolverConfig::preset("dirichlet")?;
    full.k_max = Some(full.k_init);
    let mut table = to_table(&full)?;
    table.insert("preset".into(), toml::Value::String(String::new()));
    let smooth = SmoothParams::key_template(extra)
        .map_err(|e| MatchError::Config(format!("internal: {e}")))?;
    table.insert("smooth".into(), toml::Value::Table(smooth));
    Ok(table)
}

fn check_known_keys(
    overrides: &toml::Table,
    template: &toml::Table,
    prefix: &str,
) -> Result<(), MatchError> {
    for (key, value) in overrides {
        let path = format!("{prefix}{key}");
        match template.get(key) {
            None => {
                let mut valid: Vec<&str> = template.keys().map(String::as_str).collect();
                valid.sort_unstable();
                return Err(MatchError::UnknownConfigKey {
                    key: path,
                    valid: valid.join(", "),
                });
            }
            Some(toml::Value::Table(sub_template)) => match value {
                toml::Value::Table(sub) => {
                    check_known_keys(sub, sub_template, &format!("{path}."))?
                }
                other => {
                    return Err(MatchError::Config(format!(
                        "'{path}' must be a table ([{path}] with keys {}), not {other}",
                        sub_template.keys().cloned().collect::<Vec<_>>().join(", ")
                    )))
                }
            },
            Some(_) => {}
        }
    }
    Ok(())
}

fn merge_tables(base: &mut toml::Table, overrides: toml::Table) {
    for (key, value) in overrides {
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge_tables(b, o),
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}
