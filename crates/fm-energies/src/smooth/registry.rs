//! The one list of smoothness energies, and the traits an energy implements
//! to be on it (or to be injected into the solver without being on it).
//!
//! An energy is two types in one file: the energy itself, built on a shape
//! ([`SmoothnessEnergy`]: `solve`, `energy`), and its parameters
//! ([`EnergyParams`]: name, defaults, range checks, `build`). Through a
//! blanket implementation every [`EnergyParams`] type is an
//! [`EnergyFactory`], the object-safe form that [`SmoothParams::energy`]
//! holds: a configuration carries the energy *with* its parameters, and the
//! solver builds it once per shape and direction. A user's own energy is
//! injected by putting its parameters there; [`ENERGIES`] only makes a name
//! known to configuration files, presets, hints and the CLI. Adding an
//! energy to the workspace is therefore one new file and one line in
//! [`ENERGIES`] (`docs/architecture.md`, "How to add a smoothness energy").

use super::{EnergyDomain, SmoothParams, SmoothnessEnergy};
use crate::EnergyError;
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::any::Any;
use std::fmt;
use std::sync::Arc;

/// The registered energies, in the seed's order: their names are the
/// accepted `[smooth] kind` values and smooth presets, in this order.
pub static ENERGIES: &[EnergyEntry] = &[
    EnergyEntry::of::<super::dirichlet::DirichletParams>(),
    EnergyEntry::of::<super::rhm::RhmParams>(),
    EnergyEntry::of::<super::arap::ArapParams>(),
    EnergyEntry::of::<super::nicp::NicpParams>(),
    EnergyEntry::of::<super::shells::ShellsParams>(),
];

/// The typed parameters of one smoothness energy, and how to build it.
///
/// Implement it next to the energy (`RhmParams` in `smooth/rhm.rs`...).
/// Serialize with `#[serde(deny_unknown_fields)]` and give every field a
/// value in `Default` (the energy's own reference parameters): the fields
/// are the keys of the configuration's `[smooth.NAME]` table.
pub trait EnergyParams:
    Clone + Default + fmt::Debug + PartialEq + Serialize + DeserializeOwned + Send + Sync + 'static
{
    /// The energy's name: `kind = "NAME"` in `[smooth]`, the table
    /// `[smooth.NAME]` of these parameters, its preset, and the prefix of
    /// its energies in the iteration records (`NAME_21`).
    const NAME: &'static str;
    /// One line for listings (the CLI's help).
    const SUMMARY: &'static str;
    /// Keys of the flat `[smooth]` table of earlier configurations that
    /// meant one of these parameters: `(old key, field)`. Still accepted.
    const LEGACY_KEYS: &'static [(&'static str, &'static str)] = &[];
    /// The spectral orthogonal-coupling weight of this energy's preset (the
    /// reference pairs it with Dirichlet only).
    const PRESET_ORTH_COUPLE: f64 = 0.0;

    /// The authors' code's weights with `Self::default()`: this energy's preset.
    fn reference() -> SmoothParams;
    /// The paper's (the seed's section 5) weights with `Self::default()`.
    fn paper() -> SmoothParams {
        Self::reference()
    }
    /// Range checks; the message names the field (`NAME.field = value: ...`).
    fn validate(&self) -> Result<(), EnergyError> {
        Ok(())
    }
    /// Basis functions of its domain the energy reads (0: none), checked
    /// against the shapes' bases before a solve.
    fn basis_size(&self) -> usize {
        0
    }
    /// These parameters reading at most `k` basis functions (for a mesh
    /// whose basis had to be smaller than asked); unchanged by default.
    fn with_basis_size(&self, k: usize) -> Self {
        let _ = k;
        self.clone()
    }
    /// Build the energy whose domain is `domain` (S2), with the shared
    /// weights of `params` (whose `energy` is `self`).
    fn build(
        &self,
        params: &SmoothParams,
        domain: &EnergyDomain<'_>,
    ) -> Result<Box<dyn SmoothnessEnergy>, EnergyError>;
}

/// A smoothness energy with its parameters, as a configuration holds it
/// ([`SmoothParams::energy`]); implemented by every [`EnergyParams`] type.
pub trait EnergyFactory: fmt::Debug + Send + Sync {
    /// [`EnergyParams::NAME`].
    fn name(&self) -> &'static str;
    /// [`EnergyParams::LEGACY_KEYS`].
    fn legacy_keys(&self) -> &'static [(&'static str, &'static str)];
    /// The parameters as the table `[smooth.NAME]`.
    fn to_table(&self) -> Result<toml::Table, EnergyError>;
    /// These parameters with the keys of `table` replaced; an unknown key
    /// or a value of the wrong type is an error naming it.
    fn with_table(&self, table: &toml::Table) -> Result<Arc<dyn EnergyFactory>, EnergyError>;
    /// [`EnergyParams::validate`].
    fn validate(&self) -> Result<(), EnergyError>;
    /// [`EnergyParams::basis_size`].
    fn basis_size(&self) -> usize;
    /// [`EnergyParams::with_basis_size`].
    fn with_basis_size(&self, k: usize) -> Arc<dyn EnergyFactory>;
    /// [`EnergyParams::build`].
    fn build(
        &self,
        params: &SmoothParams,
        domain: &EnergyDomain<'_>,
    ) -> Result<Box<dyn SmoothnessEnergy>, EnergyError>;
    /// For reading the typed parameters back ([`SmoothParams::energy_params`]).
    fn as_any(&self) -> &dyn Any;
}

impl<P: EnergyParams> EnergyFactory for P {
    fn name(&self) -> &'static str {
        P::NAME
    }

    fn legacy_keys(&self) -> &'static [(&'static str, &'static str)] {
        P::LEGACY_KEYS
    }

    fn to_table(&self) -> Result<toml::Table, EnergyError> {
        toml::Table::try_from(self).map_err(|e| {
            EnergyError::InvalidParameter(format!(
                "the parameters of '{}' do not form a table: {e}",
                P::NAME
            ))
        })
    }

    fn with_table(&self, table: &toml::Table) -> Result<Arc<dyn EnergyFactory>, EnergyError> {
        let mut merged = self.to_table()?;
        for (key, value) in table {
            if !merged.contains_key(key) {
                let mut valid: Vec<&str> = merged.keys().map(String::as_str).collect();
                valid.sort_unstable();
                return Err(EnergyError::InvalidParameter(format!(
                    "unknown parameter '{}.{key}' of the '{}' energy (its parameters: {})",
                    P::NAME,
                    P::NAME,
                    if valid.is_empty() {
                        "none".to_string()
                    } else {
                        valid.join(", ")
                    }
                )));
            }
            merged.insert(key.clone(), value.clone());
        }
        let params: P = toml::Value::Table(merged).try_into().map_err(|e| {
            EnergyError::InvalidParameter(format!("invalid '{}' parameter: {e}", P::NAME))
        })?;
        Ok(Arc::new(params))
    }

    fn validate(&self) -> Result<(), EnergyError> {
        EnergyParams::validate(self)
    }

    fn basis_size(&self) -> usize {
        EnergyParams::basis_size(self)
    }

    fn with_basis_size(&self, k: usize) -> Arc<dyn EnergyFactory> {
        Arc::new(EnergyParams::with_basis_size(self, k))
    }

    fn build(
        &self,
        params: &SmoothParams,
        domain: &EnergyDomain<'_>,
    ) -> Result<Box<dyn SmoothnessEnergy>, EnergyError> {
        EnergyParams::build(self, params, domain)
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}

/// A registered energy: its name, summary, preset weights and defaults.
#[derive(Clone, Copy)]
pub struct EnergyEntry {
    /// [`EnergyParams::NAME`].
    pub name: &'static str,
    /// [`EnergyParams::SUMMARY`].
    pub summary: &'static str,
    /// [`EnergyParams::LEGACY_KEYS`].
    pub legacy_keys: &'static [(&'static str, &'static str)],
    /// [`EnergyParams::PRESET_ORTH_COUPLE`].
    pub preset_orth_couple: f64,
    reference: fn() -> SmoothParams,
    paper: fn() -> SmoothParams,
}

impl fmt::Debug for EnergyEntry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("EnergyEntry")
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}

impl EnergyEntry {
    /// The entry of the energy whose parameters are `P`.
    pub const fn of<P: EnergyParams>() -> Self {
        EnergyEntry {
            name: P::NAME,
            summary: P::SUMMARY,
            legacy_keys: P::LEGACY_KEYS,
            preset_orth_couple: P::PRESET_ORTH_COUPLE,
            reference: P::reference,
            paper: P::paper,
        }
    }

    /// [`EnergyParams::reference`]: the weights of this energy's preset.
    pub fn reference(&self) -> SmoothParams {
        (self.reference)()
    }

    /// [`EnergyParams::paper`].
    pub fn paper(&self) -> SmoothParams {
        (self.paper)()
    }
}

/// The registered energy called `name`; the error lists the valid names.
pub fn find(name: &str) -> Result<&'static EnergyEntry, EnergyError> {
    ENERGIES.iter().find(|e| e.name == name).ok_or_else(|| {
        EnergyError::InvalidParameter(format!(
            "unknown smoothness energy '{name}' (expected {})",
            names_hint()
        ))
    })
}

/// The registered names, in order.
pub fn names() -> impl Iterator<Item = &'static str> {
    ENERGIES.iter().map(|e| e.name)
}

/// The registered names as a sentence: `"dirichlet, rhm, arap, nicp or shells"`.
pub fn names_hint() -> String {
    let names: Vec<&str> = names().collect();
    match names.split_last() {
        None => String::new(),
        Some((last, [])) => last.to_string(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
    }
}
