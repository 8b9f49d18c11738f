//! [`SmoothParams`]: the weights every smoothness energy shares, and the
//! energy itself with its own parameters; its configuration table.
//!
//! In a configuration file the energy's own parameters are the table named
//! after it, the shared weights the keys of `[smooth]`:
//!
//! ```toml
//! [smooth]
//! kind = "rhm"
//! smooth_weight = 1.0
//! couple_weight = 1.0
//! sm_weight_range = [0.15, 1.5]
//! normalize_terms = true
//! [smooth.rhm]
//! bij_weight = 1e4
//! ```
//!
//! Missing keys take the values of the energy's reference parameters. The
//! flat keys of earlier configurations (`rhm_bij_weight`, `nicp_skew_weight`,
//! `nicp_area_weighted`, `shells_k`, `local_global_iterations`,
//! `warm_start`) are still read: as the named energy's parameter, and
//! ignored when they belong to another energy (as they always were).

use super::dirichlet::DirichletParams;
use super::registry::{self, EnergyFactory, EnergyParams};
use crate::check;
use crate::EnergyError;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::sync::Arc;

/// The keys of `[smooth]` besides `kind` and the energies' tables.
const SHARED_KEYS: [&str; 4] = [
    "smooth_weight",
    "couple_weight",
    "sm_weight_range",
    "normalize_terms",
];

/// Parameters of a smoothness energy and of its primal block.
///
/// Weights enter as `mu = couple_weight / smooth_weight`. Each energy gives
/// two sets of defaults: [`SmoothParams::reference`] (the authors' code,
/// smoothFM v1 `DiscreteOpt/utils/params/zoomout_*.yml`) and
/// [`SmoothParams::paper`] (the seed's section 5); see each energy's
/// `reference()`. `Default` is the Dirichlet energy's reference.
#[derive(Clone, Debug)]
pub struct SmoothParams {
    /// Weight of the smoothness term (> 0).
    pub smooth_weight: f64,
    /// Weight of the coupling `||Y - Pi_21 X_1||^2` (> 0); also the weight of
    /// the primal nearest-neighbour block ([`crate::spectral::primal_block`]).
    pub couple_weight: f64,
    /// Range `[start, end]` of the smoothness factor `gamma_t`, geometric over
    /// the nit+1 spectral sizes (read by the solver for the primal block;
    /// not by the energies).
    pub sm_weight_range: [f64; 2],
    /// Normalize the primal block by `sum_j A_2[j] ||Y_21[j]||^2` (read by the solver).
    pub normalize_terms: bool,
    /// The energy, with its own parameters (`RhmParams`, ...): any
    /// [`EnergyParams`] type, registered or a user's own.
    pub energy: Arc<dyn EnergyFactory>,
}

impl Default for SmoothParams {
    fn default() -> Self {
        DirichletParams::reference()
    }
}

impl PartialEq for SmoothParams {
    fn eq(&self, other: &Self) -> bool {
        self.smooth_weight == other.smooth_weight
            && self.couple_weight == other.couple_weight
            && self.sm_weight_range == other.sm_weight_range
            && self.normalize_terms == other.normalize_terms
            && self.energy.name() == other.energy.name()
            && self.energy.to_table().ok() == other.energy.to_table().ok()
    }
}

impl SmoothParams {
    /// `energy` with the weights the authors' code (smoothFM v1,
    /// `zoomout_*.yml`) gives every energy unless it sets its own: smooth 1,
    /// couple 1, `gamma` from 0.15 to 1.5, normalized primal block.
    pub fn reference_base(energy: impl EnergyParams) -> SmoothParams {
        SmoothParams {
            smooth_weight: 1.0,
            couple_weight: 1.0,
            sm_weight_range: [0.15, 1.5],
            normalize_terms: true,
            energy: Arc::new(energy),
        }
    }

    /// `energy` with the seed's section 5 weights ("the Dirichlet energy was
    /// weighted by 1 for all"): smooth 1, couple 1, `gamma` from 0.1 to 1.
    pub fn paper_base(energy: impl EnergyParams) -> SmoothParams {
        SmoothParams {
            sm_weight_range: [0.1, 1.0],
            ..SmoothParams::reference_base(energy)
        }
    }

    /// The registered energy `name` with the authors' weights (its preset's).
    pub fn reference(name: &str) -> Result<SmoothParams, EnergyError> {
        Ok(registry::find(name)?.reference())
    }

    /// The registered energy `name` with the paper's weights.
    pub fn paper(name: &str) -> Result<SmoothParams, EnergyError> {
        Ok(registry::find(name)?.paper())
    }

    /// The energy's name (`"dirichlet"`, ...).
    pub fn kind(&self) -> &'static str {
        self.energy.name()
    }

    /// The energy's typed parameters, if the energy is a `P`.
    pub fn energy_params<P: EnergyParams>(&self) -> Option<&P> {
        self.energy.as_any().downcast_ref::<P>()
    }

    /// `mu = couple_weight / smooth_weight`, after checking both are > 0.
    pub fn mu(&self) -> Result<f64, EnergyError> {
        check::positive("SmoothParams.smooth_weight", self.smooth_weight)?;
        check::positive("SmoothParams.couple_weight", self.couple_weight)?;
        Ok(self.couple_weight / self.smooth_weight)
    }

    /// Range checks of the shared weights and of the energy's parameters;
    /// messages name the key as in `[smooth]` (`sm_weight_range = ...`,
    /// `rhm.bij_weight = ...`).
    pub fn validate(&self) -> Result<(), EnergyError> {
        let bad = |message: String| Err(EnergyError::InvalidParameter(message));
        let [g0, g1] = self.sm_weight_range;
        if !(g0.is_finite() && g1.is_finite() && g0 > 0.0 && g1 > 0.0) {
            return bad(format!(
                "sm_weight_range = [{g0}, {g1}]: both ends must be finite and > 0 \
                 (the factor grows geometrically)"
            ));
        }
        for (name, w) in [
            ("smooth_weight", self.smooth_weight),
            ("couple_weight", self.couple_weight),
        ] {
            if !(w.is_finite() && w > 0.0) {
                return bad(format!("{name} = {w}: must be finite and > 0"));
            }
        }
        self.energy.validate()
    }

    /// The table `[smooth]` (the energy's parameters as its sub-table,
    /// omitted when it has none).
    pub fn to_table(&self) -> Result<toml::Table, EnergyError> {
        let mut table = toml::Table::new();
        table.insert("kind".into(), self.kind().into());
        table.insert("smooth_weight".into(), self.smooth_weight.into());
        table.insert("couple_weight".into(), self.couple_weight.into());
        let range = self.sm_weight_range.map(toml::Value::from);
        table.insert("sm_weight_range".into(), toml::Value::Array(range.to_vec()));
        table.insert("normalize_terms".into(), self.normalize_terms.into());
        let own = self.energy.to_table()?;
        if !own.is_empty() {
            table.insert(self.kind().into(), toml::Value::Table(own));
        }
        Ok(table)
    }

    /// Read a `[smooth]` table. `kind` names a registered energy or the
    /// energy of `known` (a user's own, which no registry lists); missing
    /// keys take that energy's reference values (for `known`: its own).
    ///
    /// Errors name the key: an unknown kind (listing the valid ones), an
    /// unknown key, the table of another energy, a value of the wrong type.
    pub fn from_table(
        table: &toml::Table,
        known: Option<&SmoothParams>,
    ) -> Result<SmoothParams, EnergyError> {
        let bad = |message: String| EnergyError::InvalidParameter(message);
        let kind = match table.get("kind") {
            Some(toml::Value::String(kind)) => kind.as_str(),
            Some(other) => {
                return Err(bad(format!(
                    "kind must be a string naming a smoothness energy ({}), not {other}",
                    registry::names_hint()
                )))
            }
            None => {
                return Err(bad(format!(
                    "the smoothness parameters need `kind = \"NAME\"` ({})",
                    registry::names_hint()
                )))
            }
        };
        let mut params = match known.filter(|k| k.kind() == kind) {
            Some(known) => known.clone(),
            None => SmoothParams::reference(kind)?,
        };
        let mut table = table.clone();
        upgrade_legacy_keys(&mut table, params.energy.legacy_keys())?;
        let mut own = toml::Table::new();
        for (key, value) in &table {
            let number = |v: &toml::Value| match v {
                toml::Value::Float(x) => Ok(*x),
                toml::Value::Integer(i) => Ok(*i as f64),
                other => Err(bad(format!("{key} must be a number, not {other}"))),
            };
            match key.as_str() {
                "kind" => {}
                "smooth_weight" => params.smooth_weight = number(value)?,
                "couple_weight" => params.couple_weight = number(value)?,
                "sm_weight_range" => {
                    let range = match value {
                        toml::Value::Array(a) if a.len() == 2 => [number(&a[0])?, number(&a[1])?],
                        other => {
                            return Err(bad(format!(
                                "sm_weight_range must be [start, end], not {other}"
                            )))
                        }
                    };
                    params.sm_weight_range = range;
                }
                "normalize_terms" => {
                    params.normalize_terms = value.as_bool().ok_or_else(|| {
                        bad(format!(
                            "normalize_terms must be true or false, not {value}"
                        ))
                    })?
                }
                name if name == kind => match value {
                    toml::Value::Table(t) => own.extend(t.clone()),
                    other => {
                        return Err(bad(format!(
                            "'{name}' must be the table [smooth.{name}] of the energy's \
                             parameters, not {other}"
                        )))
                    }
                },
                other if registry::names().any(|n| n == other) => {
                    return Err(bad(format!(
                        "[smooth.{other}] holds the parameters of '{other}', but kind = \
                         \"{kind}\"; set kind = \"{other}\" or remove the table"
                    )))
                }
                other => {
                    return Err(bad(format!(
                        "unknown key '{other}' in the smoothness parameters (valid: kind, {}, \
                         and the table [smooth.{kind}])",
                        SHARED_KEYS.join(", ")
                    )))
                }
            }
        }
        if !own.is_empty() {
            params.energy = params.energy.with_table(&own)?;
        }
        Ok(params)
    }

    /// Every key a `[smooth]` table may hold, with a value of its type:
    /// the shared keys, every registered energy's table (and `extra`'s, a
    /// user's own energy) and every earlier flat key.
    pub fn key_template(extra: Option<&SmoothParams>) -> Result<toml::Table, EnergyError> {
        let mut template = SmoothParams::default().to_table()?;
        for entry in registry::ENERGIES {
            let own = entry.reference().energy.to_table()?;
            template.insert(entry.name.into(), toml::Value::Table(own));
            for (old, _) in entry.legacy_keys {
                template.insert((*old).into(), toml::Value::Boolean(false));
            }
        }
        if let Some(extra) = extra {
            template.insert(extra.kind().into(), extra.energy.to_table()?.into());
        }
        Ok(template)
    }
}

/// The earlier flat keys of every registered energy.
fn legacy_keys_of_all() -> impl Iterator<Item = &'static str> {
    registry::ENERGIES
        .iter()
        .flat_map(|e| e.legacy_keys.iter().map(|(old, _)| *old))
}

/// Rewrite the earlier flat keys of a `[smooth]` table: those of the energy
/// named by `kind` (its `legacy` keys) move into its table `[smooth.KIND]`,
/// those of other energies are dropped (they were ignored). A parameter
/// given both ways is an error.
fn upgrade_legacy_keys(
    table: &mut toml::Table,
    legacy: &[(&'static str, &'static str)],
) -> Result<(), EnergyError> {
    let Some(toml::Value::String(kind)) = table.get("kind").cloned() else {
        return Ok(());
    };
    for &(old, field) in legacy {
        let Some(value) = table.remove(old) else {
            continue;
        };
        let own = table
            .entry(kind.clone())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if let toml::Value::Table(own) = own {
            if own.contains_key(field) {
                return Err(EnergyError::InvalidParameter(format!(
                    "'{old}' and [smooth.{kind}] {field} both set the same parameter; keep one"
                )));
            }
            own.insert(field.to_string(), value);
        }
    }
    for old in legacy_keys_of_all() {
        table.remove(old);
    }
    Ok(())
}

impl SmoothParams {
    /// As [`SmoothParams::from_table`] reads them, move the earlier flat
    /// keys of a partial `[smooth]` table (configuration overrides) into the
    /// table of its energy: the one its `kind` names, else `known`'s. Lets
    /// an override's `rhm_bij_weight` replace a base's `[smooth.rhm]`
    /// `bij_weight` when the two tables are merged.
    pub fn upgrade_legacy_keys(
        table: &mut toml::Table,
        known: Option<&SmoothParams>,
    ) -> Result<(), EnergyError> {
        let kind = match table.get("kind") {
            Some(toml::Value::String(kind)) => kind.clone(),
            _ => match known {
                Some(k) => k.kind().to_string(),
                None => return Ok(()),
            },
        };
        let legacy = match known.filter(|k| k.kind() == kind) {
            Some(k) => k.energy.legacy_keys(),
            None => registry::find(&kind)?.legacy_keys,
        };
        let had_kind = table.contains_key("kind");
        table.insert("kind".into(), toml::Value::String(kind));
        let result = upgrade_legacy_keys(table, legacy);
        if !had_kind {
            table.remove("kind");
        }
        result
    }
}

impl Serialize for SmoothParams {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        // `kind` first for readers; the energy's table last (TOML needs
        // tables after plain keys).
        use serde::ser::{Error, SerializeMap};
        let table = self.to_table().map_err(S::Error::custom)?;
        let mut map = serializer.serialize_map(Some(table.len()))?;
        map.serialize_entry("kind", self.kind())?;
        for key in SHARED_KEYS {
            map.serialize_entry(key, &table[key])?;
        }
        if let Some(own) = table.get(self.kind()) {
            map.serialize_entry(self.kind(), own)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for SmoothParams {
    /// Registered energies only (a user's own energy is read by
    /// [`SmoothParams::from_table`] with the configuration it came from).
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let table = toml::Table::deserialize(deserializer)?;
        SmoothParams::from_table(&table, None).map_err(serde::de::Error::custom)
    }
}
