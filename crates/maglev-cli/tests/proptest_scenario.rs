//! Property tests of scenario input (issue 5): random values for every documented key and random
//! `--set` strings, through the library entry points the binary uses (`scenario::parse`,
//! `Model::new`, a short `Model::run`). No input panics; every rejection names a key; a run
//! that starts never records a non-finite value and a failure names its magnet.

use maglev_cli::scenario::{self, ScenarioErrors, KEYS};
use maglev_core::model::{Model, ModelError};
use maglev_core::simulation::Simulation;
use maglev_core::vehicle::Vehicle;
use proptest::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};

const BASES: [(&str, &str); 4] = [
    ("odu.toml", scenario::ODU_TOML),
    (
        "odu_compact.toml",
        include_str!("../../../scenarios/odu_compact.toml"),
    ),
    (
        "moving_force.toml",
        include_str!("../../../scenarios/moving_force.toml"),
    ),
    (
        "sprung_mass.toml",
        include_str!("../../../scenarios/sprung_mass.toml"),
    ),
];

/// `key` with array indices written `[]`, as [`KEYS`] has them.
fn generic(key: &str) -> String {
    let mut out = String::new();
    let mut in_index = false;
    for c in key.chars() {
        match c {
            '[' => {
                in_index = true;
                out.push_str("[]");
            }
            ']' if in_index => in_index = false,
            _ if in_index => {}
            _ => out.push(c),
        }
    }
    out
}

/// A documented key, a table or array that holds documented keys, or both gains together.
fn is_key_path(key: &str) -> bool {
    let g = generic(key);
    let g = g.strip_suffix("[]").unwrap_or(&g);
    // `guideway.spans` entries may be `{ count, length }` tables.
    let g = g
        .strip_suffix(".count")
        .or_else(|| g.strip_suffix(".length"))
        .filter(|s| *s == "guideway.spans[]")
        .unwrap_or(g);
    let g = g.strip_suffix("[]").unwrap_or(g);
    g == "levitation.proportional_gain / levitation.derivative_gain"
        || KEYS.iter().any(|k| {
            k.key == g
                || k.key.starts_with(&format!("{g}."))
                || k.key.starts_with(&format!("{g}[]."))
                || k.key.strip_prefix(g).is_some_and(|r| r.starts_with("[]"))
        })
}

/// Every problem in a rejection names a key: a documented key path, or the key the user wrote
/// (unknown keys, `--set` arguments).
fn assert_names_a_key(e: &anyhow::Error, sets: &[String]) {
    if let Some(se) = e.downcast_ref::<ScenarioErrors>() {
        assert!(!se.problems.is_empty());
        for (k, r) in &se.problems {
            assert!(
                is_key_path(k) || r.starts_with("unknown key") || r.starts_with("expected"),
                "problem without a key path: `{k}: {r}` (sets {sets:?})"
            );
        }
        return;
    }
    let msg = format!("{e:#}");
    assert!(
        sets.iter().any(|s| msg.starts_with(&format!("--set {s}: "))),
        "rejection names no key: {msg} (sets {sets:?})"
    );
}

/// Parse, build and run a short stretch; panics only where a property does not hold.
fn exercise(base: usize, sets: &[String]) {
    let (name, text) = BASES[base];
    let result = catch_unwind(AssertUnwindSafe(|| {
        let loaded = match scenario::parse(text, name, "t", sets) {
            Ok(l) => l,
            Err(e) => return assert_names_a_key(&e, sets),
        };
        let mut sc = loaded.scenario;
        // A short run exercises the step loop with the same values, at a bounded cost.
        sc.run.duration = (20.0 * sc.run.time_step).min(sc.run.duration);
        sc.run.output_interval = sc.run.time_step;
        let maglev = matches!(sc.vehicle, Vehicle::Maglev(..));
        let model = match Model::new(sc) {
            Ok(m) => m,
            Err(ModelError::Invalid(p)) => {
                assert!(
                    is_key_path(&p.key),
                    "model problem without a key: {p} (sets {sets:?})"
                );
                return;
            }
            Err(e @ ModelError::Equilibrium(_)) => {
                assert!(e.to_string().contains("levitation.*"), "{e}");
                return;
            }
        };
        let out = Simulation::new(model).run();
        assert!(
            out.record.data.iter().all(|v| v.is_finite()),
            "non-finite value recorded (sets {sets:?})"
        );
        if let Some(f) = &out.failure {
            if maglev {
                assert!(f.magnet.is_some() && f.reason.starts_with("magnet "), "{f}");
            }
        }
    }));
    if let Err(p) = result {
        let msg = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        panic!("panicked on {name} with --set {sets:?}: {msg}");
    }
}

/// A TOML literal: numbers of every kind (negative, zero, NaN, inf, huge, tiny), integers,
/// strings, booleans, arrays and inline tables.
fn value() -> impl Strategy<Value = String> {
    let float = any::<f64>().prop_map(|x| {
        if x.is_nan() {
            "nan".to_string()
        } else if x.is_infinite() {
            if x > 0.0 { "inf" } else { "-inf" }.to_string()
        } else {
            format!("{x:?}")
        }
    });
    let special = prop::sample::select(vec![
        "0.0", "-0.0", "nan", "-nan", "inf", "-inf", "1e308", "-1e308", "1e-308", "5e-324", "1e-9", "-1.0",
        "0.5", "27.0", "1e6", "1e12",
    ])
    .prop_map(String::from);
    let int = prop_oneof![
        (-3i64..20).prop_map(|i| i.to_string()),
        any::<i64>().prop_map(|i| i.to_string())
    ];
    let text = prop::sample::select(vec![
        "\"\"",
        "\"continuous\"",
        "\"simply_supported\"",
        "\"maglev\"",
        "\"moving_force\"",
        "\"sprung_mass\"",
        "\"nonlinear\"",
        "\"linearized\"",
        "\"paper\"",
        "\"x/y\"",
        "\"..\"",
    ])
    .prop_map(String::from);
    let boolean = any::<bool>().prop_map(|b| b.to_string());
    let leaf = prop_oneof![4 => float, 4 => special, 2 => int, 1 => text, 1 => boolean];
    let array = prop::collection::vec(leaf.clone(), 0..4).prop_map(|v| format!("[{}]", v.join(", ")));
    let table = (leaf.clone(), leaf.clone()).prop_map(|(a, b)| format!("{{ count = {a}, length = {b} }}"));
    let magnet = (0i64..4, leaf.clone(), leaf.clone())
        .prop_map(|(b, m, k)| format!("{{ bogie = {b}, x = 0.5, mass = {m}, stiffness = {k} }}"));
    prop_oneof![8 => leaf, 2 => array, 1 => table, 1 => magnet]
}

/// A documented key with its array indices filled in (some out of range).
fn key() -> impl Strategy<Value = String> {
    (
        prop::sample::select(KEYS.iter().map(|k| k.key).collect::<Vec<_>>()),
        0usize..14,
    )
        .prop_map(|(k, i)| k.replace("[]", &format!("[{i}]")))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

    /// Random values for documented keys, one to three at a time, on each shipped scenario.
    #[test]
    fn random_values_never_panic_and_rejections_name_a_key(
        base in 0usize..BASES.len(),
        sets in prop::collection::vec((key(), value()).prop_map(|(k, v)| format!("{k}={v}")), 1..4),
    ) {
        exercise(base, &sets);
    }

    /// Random `--set` strings: keys and values made of the characters a user might type.
    #[test]
    fn random_set_strings_never_panic_and_rejections_name_a_key(
        base in 0usize..BASES.len(),
        sets in prop::collection::vec("[a-z_.\\[\\]0-9=\" {},-]{0,30}", 1..3),
    ) {
        exercise(base, &sets);
    }

    /// Whole tables replaced by random values (tables, arrays, scalars in place of tables).
    #[test]
    fn random_tables_never_panic(
        base in 0usize..BASES.len(),
        table in prop::sample::select(vec!["guideway", "vehicle", "vehicle.body", "levitation", "motion", "run", "vehicle.magnets", "vehicle.bogies", "vehicle.springs", "vehicle.forces", "vehicle.magnet_rows", "vehicle.magnet_defaults", "vehicle.spring_defaults"]),
        v in value(),
    ) {
        exercise(base, &[format!("{table}={v}")]);
    }
}

#[test]
fn the_key_path_rule_itself() {
    for k in [
        "vehicle.magnets[3].mass",
        "vehicle.magnets",
        "guideway",
        "guideway.spans[2]",
        "guideway.spans[0].count",
    ] {
        assert!(is_key_path(k), "{k}");
    }
    for k in ["(scenario)", "mass", "vehicle.magnet", ""] {
        assert!(!is_key_path(k), "{k}");
    }
}
