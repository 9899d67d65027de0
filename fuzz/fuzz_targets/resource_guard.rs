//! Arbitrary bytes as scenario TOML, without the size cuts of `scenario_parser`: long
//! durations, tiny output intervals, many spans and elements reach the resource guard of
//! `maglev run` / `check` (`maglev_cli::limits`). The guard must answer quickly for any input
//! (nothing the size of the run allocated), never panic, and give figures that are not NaN;
//! an input it accepts within a small budget (memory, output, time steps) is built and run,
//! and its rows and columns are the estimate's.
#![no_main]

use libfuzzer_sys::fuzz_target;
use maglev_cli::limits::{Keep, Sizes};
use maglev_cli::outcome::Format;
use maglev_cli::scenario;
use maglev_core::model::Model;
use maglev_core::simulation::{Record, Simulation};

/// Accepted inputs are built and run only within these (the guard's own limits are GBs).
const BUILD_BUDGET: f64 = 64e6;
const OUTPUT_BUDGET: f64 = 16e6;
const STEP_BUDGET: u64 = 20_000;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(loaded) = scenario::parse(text, "fuzz.toml", "fuzz", &[]) else {
        return;
    };
    let started = std::time::Instant::now();
    let sizes = Sizes::of(&loaded.scenario, Some(Format::Both), Keep::Streamed).expect("default limits");
    let refusal = sizes.refusal();
    assert!(
        started.elapsed().as_millis() < 500,
        "the guard took {:?}",
        started.elapsed()
    );
    assert!(!sizes.memory.is_nan() && !sizes.output.is_nan(), "{sizes:?}");
    if let Some((keys, reason)) = &refusal {
        assert!(!keys.is_empty() && reason.contains("limit"), "{keys}: {reason}");
        return;
    }
    let steps = loaded.scenario.run.steps();
    if sizes.estimate.build_bytes > BUILD_BUDGET || sizes.output > OUTPUT_BUDGET || steps > STEP_BUDGET {
        return;
    }
    let Ok(model) = Model::new(loaded.scenario) else {
        return;
    };
    assert_eq!(model.channels().len(), sizes.estimate.columns, "columns");
    assert_eq!(model.output_rows() as f64, sizes.estimate.rows, "rows");
    let mut rec = Record::default();
    let _ = Simulation::new(model).run_into(&mut rec, |_| {});
    assert!(
        rec.rows() as f64 <= sizes.estimate.rows,
        "more rows than estimated"
    );
});
