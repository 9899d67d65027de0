//! Property tests of the resource guard (issue 16, fuzzing): random durations up to 10^12 s,
//! output intervals down to 10^-9 s, up to 10^6 spans of either support and up to 500
//! elements a span, on every shipped vehicle, through `scenario::parse` and
//! `limits::Sizes::of` as `maglev run` and `check` call them. The guard answers at once (it
//! allocates nothing the size of the run), never panics and gives no NaN; a refusal names
//! the keys and the limit; an accepted input small enough is built and its rows and columns
//! are the estimate's, and its model fits the estimate. The cargo-fuzz target
//! `fuzz/fuzz_targets/resource_guard.rs` does the same from arbitrary bytes.

use maglev_cli::limits::{Keep, Sizes};
use maglev_cli::outcome::Format;
use maglev_cli::scenario;
use maglev_core::model::Model;
use proptest::prelude::*;

const BASES: [(&str, &str); 3] = [
    ("odu.toml", scenario::ODU_TOML),
    (
        "moving_force.toml",
        include_str!("../../../scenarios/moving_force.toml"),
    ),
    (
        "sprung_mass.toml",
        include_str!("../../../scenarios/sprung_mass.toml"),
    ),
];

/// A value spread over decades: `10^e` with `e` in `lo..hi`, times a mantissa in 1..10.
fn decades(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo..hi, 1.0..10.0f64).prop_map(|(e, m)| m * 10f64.powf(e.floor()))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn the_guard_answers_quickly_and_consistently(
        base in 0..BASES.len(),
        duration in decades(-2.0, 12.0),
        step_exp in -9i32..-2,
        stride in prop_oneof![Just(1u64), 1u64..10, 10u64..100_000],
        spans in prop_oneof![1usize..5, 5usize..200, 200usize..1_000_000],
        elements in prop_oneof![1usize..20, 20usize..500],
        continuous in any::<bool>(),
        format in prop_oneof![Just(Format::Csv), Just(Format::Parquet), Just(Format::Both)],
    ) {
        let (name, text) = BASES[base];
        let dt = 10f64.powi(step_exp);
        let sets = vec![
            format!("run.duration={duration:e}"),
            format!("run.time_step={dt:e}"),
            format!("run.output_interval={:e}", dt * stride as f64),
            format!("guideway.spans=[{{ count = {spans}, length = 27.0 }}]"),
            format!("guideway.elements_per_span={elements}"),
            format!(
                "guideway.support=\"{}\"",
                if continuous { "continuous" } else { "simply_supported" }
            ),
        ];
        // Rejected for other reasons (a time step too coarse for the output interval...): the
        // guard is not reached, as in `maglev run`.
        let Ok(loaded) = scenario::parse(text, name, "p", &sets) else {
            return Ok(());
        };
        let started = std::time::Instant::now();
        let sizes = Sizes::of(&loaded.scenario, Some(format), Keep::Streamed).unwrap();
        let refusal = sizes.refusal();
        let took = started.elapsed().as_secs_f64();
        // A pass over the spans: a million of them in well under a second.
        prop_assert!(took < 2.0, "guard took {took} s");
        prop_assert!(!sizes.memory.is_nan() && !sizes.output.is_nan(), "{sizes:?}");
        let e = &sizes.estimate;
        prop_assert!(e.rows >= 1.0 && e.columns > spans, "{e:?}");
        let over = sizes.memory > sizes.memory_limit || sizes.output > sizes.output_limit;
        prop_assert_eq!(refusal.is_some(), over);
        if let Some((keys, reason)) = &refusal {
            prop_assert!(keys.contains("guideway.spans"), "{keys}");
            prop_assert!(reason.contains("limit of"), "{reason}");
            return Ok(());
        }
        // Accepted and small: build it (not run: steps may be many) and compare.
        let cheap = e.build_bytes < 64e6 && spans <= 300 && e.rows < 1e7;
        if !cheap {
            return Ok(());
        }
        if let Ok(model) = Model::new(loaded.scenario.clone()) {
            prop_assert_eq!(model.output_rows() as f64, e.rows);
            prop_assert_eq!(model.channels().len(), e.columns);
            let beams = model.guideway.structures.len();
            prop_assert_eq!(beams, e.structures);
            let distinct = (0..beams)
                .filter(|&i| (0..i).all(|j| !model.guideway.structures[i].shares_model_with(&model.guideway.structures[j])))
                .count();
            prop_assert_eq!(distinct, e.distinct_structures);
        }
    }
}
