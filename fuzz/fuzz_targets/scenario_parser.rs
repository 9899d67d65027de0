//! Arbitrary bytes as scenario TOML: parsing, validation, `Model::new`, the derived figures and
//! warnings of `maglev check`, and a few time steps must never panic or hang, and every
//! rejection must name a key (or be a TOML syntax error naming the line).
#![no_main]

use libfuzzer_sys::fuzz_target;
use maglev_cli::scenario::{self, ScenarioErrors};
use maglev_core::diagnostics;
use maglev_core::model::Model;
use maglev_core::scenario::Scenario;
use maglev_core::simulation::Simulation;
use maglev_core::vehicle::Vehicle;

/// Inputs beyond these sizes are valid but slow (dense eigenproblems, long loops); the fuzzer
/// skips building them so that each execution stays in milliseconds.
fn affordable(sc: &Scenario) -> bool {
    let g = &sc.guideway;
    let elements = g.spans.len() * g.elements_per_span;
    let parts = match &sc.vehicle {
        Vehicle::MovingForce(f) => f.len(),
        Vehicle::SprungMass(_) => 1,
        Vehicle::Maglev(v, _) => v.magnets.len() + v.bogies.len() + v.springs.len(),
    };
    elements <= 400 && g.spans.len() <= 50 && parts <= 60
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let loaded = match scenario::parse(text, "fuzz.toml", "fuzz", &[]) {
        Ok(l) => l,
        Err(e) => {
            if let Some(se) = e.downcast_ref::<ScenarioErrors>() {
                assert!(se.problems.iter().all(|(k, _)| !k.is_empty()), "{se}");
            } else {
                let msg = format!("{e:#}");
                assert!(msg.starts_with("fuzz.toml: "), "{msg}");
            }
            return;
        }
    };
    let mut sc = loaded.scenario;
    if !affordable(&sc) {
        return;
    }
    sc.run.duration = sc.run.duration.min(5.0 * sc.run.time_step);
    sc.run.output_interval = sc.run.time_step;
    let Ok(model) = Model::new(sc) else {
        return;
    };
    let _ = diagnostics::warnings(&model);
    let out = Simulation::new(model).run();
    assert!(out.record.data.iter().all(|v| v.is_finite()), "non-finite row");
});
