//! A smoothness energy defined outside fm-energies, injected into the
//! solver through `SmoothParams::energy` (docs/architecture.md, "How to
//! add a smoothness energy").

mod common;

use common::*;
use fm_energies::smooth::{
    DirichletEnergy, EnergyDomain, EnergyParams, SmoothInput, SmoothParams, SmoothnessEnergy,
};
use fm_energies::EnergyError;
use fm_match::{solve, InitialMaps, MatchError, NoProgress, Shape, SolverConfig};
use ndarray::{Array2, ArrayView2};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The Dirichlet energy under another name: the solver must give exactly
/// the `dirichlet` preset's results with it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct DelegateParams {}

struct Delegate(DirichletEnergy);

impl SmoothnessEnergy for Delegate {
    fn name(&self) -> &'static str {
        "delegate"
    }
    fn solve(&mut self, input: &SmoothInput) -> Result<Array2<f64>, EnergyError> {
        self.0.solve(input)
    }
    fn energy(&self, input: &SmoothInput, y_21: ArrayView2<f64>) -> f64 {
        self.0.energy(input, y_21)
    }
}

impl EnergyParams for DelegateParams {
    const NAME: &'static str = "delegate";
    const SUMMARY: &'static str = "the Dirichlet energy, built outside fm-energies";
    fn reference() -> SmoothParams {
        SmoothParams {
            energy: Arc::new(DelegateParams {}),
            ..SmoothParams::reference("dirichlet").unwrap()
        }
    }
    fn build(
        &self,
        params: &SmoothParams,
        domain: &EnergyDomain<'_>,
    ) -> Result<Box<dyn SmoothnessEnergy>, EnergyError> {
        let dirichlet = DirichletEnergy::new(domain.laplacian, params.mu()?)?;
        Ok(Box::new(Delegate(dirichlet)))
    }
}

/// A toy energy with a parameter: `s ||Y - X_2||^2_A + mu ||Y - Pi_21 X_1||^2_A`
/// (pulls `Y` back towards the rest pose with strength `s`), minimized by
/// `Y = (s X_2 + mu Pi_21 X_1) / (s + mu)` row by row.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct DampedParams {
    strength: f64,
}

impl Default for DampedParams {
    fn default() -> Self {
        DampedParams { strength: 1.0 }
    }
}

struct Damped {
    rest: Array2<f64>,
    mass: Vec<f64>,
    strength: f64,
    mu: f64,
}

impl Damped {
    fn target(&self, input: &SmoothInput) -> Array2<f64> {
        Array2::from_shape_fn(self.rest.dim(), |(j, c)| {
            input.points_1[[input.p2p_21[j], c]]
        })
    }
}

impl SmoothnessEnergy for Damped {
    fn name(&self) -> &'static str {
        "damped"
    }
    fn solve(&mut self, input: &SmoothInput) -> Result<Array2<f64>, EnergyError> {
        let target = self.target(input);
        let (s, mu) = (self.strength, self.mu);
        Ok((&self.rest * s + &target * mu) / (s + mu))
    }
    fn energy(&self, input: &SmoothInput, y_21: ArrayView2<f64>) -> f64 {
        let target = self.target(input);
        let mut total = 0.0;
        for (j, &a) in self.mass.iter().enumerate() {
            for c in 0..3 {
                let (y, x, t) = (y_21[[j, c]], self.rest[[j, c]], target[[j, c]]);
                total += a * (self.strength * (y - x).powi(2) + self.mu * (y - t).powi(2));
            }
        }
        total
    }
}

impl EnergyParams for DampedParams {
    const NAME: &'static str = "damped";
    const SUMMARY: &'static str = "a toy: coupling plus a pull towards the rest pose";
    fn reference() -> SmoothParams {
        SmoothParams::reference_base(DampedParams::default())
    }
    fn validate(&self) -> Result<(), EnergyError> {
        if !(self.strength.is_finite() && self.strength >= 0.0) {
            return Err(EnergyError::InvalidParameter(format!(
                "damped.strength = {}: must be finite and >= 0",
                self.strength
            )));
        }
        Ok(())
    }
    fn build(
        &self,
        params: &SmoothParams,
        domain: &EnergyDomain<'_>,
    ) -> Result<Box<dyn SmoothnessEnergy>, EnergyError> {
        Ok(Box::new(Damped {
            rest: domain.mesh.vertex_view().to_owned(),
            mass: domain.laplacian.mass.clone(),
            strength: self.strength,
            mu: params.mu()?,
        }))
    }
}

/// The bundled creature matched to itself from a map sending each vertex
/// to a neighbour.
fn creature_case() -> (Shape, InitialMaps) {
    let mesh = read(&repo("fixtures/pair/creature_a.off"));
    let mut neighbour: Vec<usize> = (0..mesh.n_vertices()).collect();
    for f in mesh.faces() {
        neighbour[f[0]] = f[1];
    }
    let s = shape(mesh, 30);
    let init = InitialMaps {
        p2p_12: neighbour.clone(),
        p2p_21: neighbour,
    };
    (s, init)
}

/// `config` with its smoothness energy replaced by `energy`.
fn with_energy(mut config: SolverConfig, energy: impl EnergyParams) -> SolverConfig {
    config.smooth.as_mut().unwrap().energy = Arc::new(energy);
    config
}

#[test]
fn an_injected_energy_runs_in_the_solver_as_a_built_in_one() {
    let (s, init) = creature_case();
    let dirichlet = short("dirichlet");
    let delegate = with_energy(dirichlet.clone(), DelegateParams {});
    let a = solve(&s, &s, &init, &dirichlet, &mut NoProgress).unwrap();
    let b = solve(&s, &s, &init, &delegate, &mut NoProgress).unwrap();
    assert_eq!(a.p2p_12, b.p2p_12);
    assert_eq!(a.p2p_21, b.p2p_21);
    assert_eq!(a.c_12, b.c_12);
    assert_eq!(a.y_21, b.y_21);
    // Same energies, recorded under the injected energy's name.
    for (ra, rb) in a.iterations.iter().zip(&b.iterations) {
        for ((name_a, ea), (name_b, eb)) in ra.energies.iter().zip(&rb.energies) {
            assert_eq!(name_a.replace("dirichlet", "delegate"), *name_b);
            assert_eq!(ea.to_bits(), eb.to_bits(), "{name_a}");
        }
    }
}

#[test]
fn an_injected_energy_reads_its_parameters_from_configuration_overrides() {
    let config = with_energy(short("dirichlet"), DampedParams::default());
    // Its table is known to the overrides through the configuration.
    let tuned = config
        .clone()
        .with_toml("[smooth.damped]\nstrength = 4")
        .unwrap();
    let sm = tuned.smooth.as_ref().unwrap();
    assert_eq!(sm.energy_params::<DampedParams>().unwrap().strength, 4.0);
    let json = serde_json::to_string(&tuned).unwrap();
    assert!(json.contains("\"damped\":{\"strength\":4.0}"), "{json}");
    let e = config.clone().with_toml("[smooth.damped]\nstrenght = 4");
    assert!(e.unwrap_err().to_string().contains("strenght"));
    let e = config.with_toml("[smooth.damped]\nstrength = -1");
    assert!(e.unwrap_err().to_string().contains("damped.strength"));
    // Without the configuration it came from, the name is unknown.
    let e = serde_json::from_str::<SmoothParams>(&serde_json::to_string(sm).unwrap());
    let e = e.unwrap_err().to_string();
    assert!(e.contains("damped") && e.contains("dirichlet, rhm"), "{e}");
}

#[test]
fn the_solver_uses_the_injected_energy_and_checks_its_parameters() {
    let (s, init) = creature_case();
    let config = with_energy(short("dirichlet"), DampedParams { strength: 0.5 });
    let (result, records) = solve_recorded(&s, &s, &init, &config);
    let names: Vec<&str> = records[0]
        .energies
        .iter()
        .map(|(n, _)| n.as_str())
        .collect();
    assert!(
        names.contains(&"damped_21") && names.contains(&"damped_12"),
        "{names:?}"
    );
    // Y_21 is a convex combination of X_2 and points of S1 (the same shape
    // here), hence inside its bounding box.
    let y = result.y_21.unwrap();
    let x = s.points();
    let (lo, hi) = x
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(y.iter().all(|&v| v >= lo - 1e-12 && v <= hi + 1e-12));
    let bad = with_energy(short("dirichlet"), DampedParams { strength: f64::NAN });
    let e = solve(&s, &s, &init, &bad, &mut NoProgress).unwrap_err();
    assert!(matches!(e, MatchError::Config(_)), "{e}");
}
