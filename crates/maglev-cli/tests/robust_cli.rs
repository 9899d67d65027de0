//! Robustness of the real `maglev` binary (issue 5): every bad-input message and exit code,
//! `maglev check`, warnings, physical failures (exit 1, status "failed", no NaN rows),
//! unwritable outputs, determinism.

use maglev_cli::scenario;
use maglev_core::vehicle::{Vehicle, G};
use serde_json::Value;
use std::path::Path;
use std::process::Output;

mod common;

use common::{assert_nothing_written, maglev, read_json, scenario_path, stderr, stdout, tmp};

/// Exit code, with both streams in the failure message.
fn code(o: &Output) -> i32 {
    o.status
        .code()
        .unwrap_or_else(|| panic!("killed by a signal\n{}", stderr(o)))
}

fn assert_exit(o: &Output, expected: i32) {
    assert_eq!(
        code(o),
        expected,
        "stdout:\n{}\nstderr:\n{}",
        stdout(o),
        stderr(o)
    );
    assert!(!stderr(o).contains("panicked"), "{}", stderr(o));
}

/// `maglev check` of the built-in scenario with overrides: exit code and stderr.
fn check_set(sets: &[&str], dir: &Path) -> Output {
    let mut args = vec!["check"];
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    maglev(&args, dir)
}

fn json_of(o: &Output) -> Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", stdout(o)))
}

// ---------------------------------------------------------------------------------------
// Bad input: exit 2, the key named, nothing written.

#[test]
fn unknown_key_in_a_file_suggests_the_closest_key() {
    let d = tmp("robust", "unknown");
    let text = std::fs::read_to_string(scenario_path("moving_force.toml"))
        .unwrap()
        .replace("second_moment", "second_momnet");
    std::fs::write(d.join("typo.toml"), text).unwrap();
    for cmd in ["run", "check"] {
        let o = maglev(&[cmd, "--scenario", "typo.toml"], &d);
        assert_exit(&o, 2);
        let e = stderr(&o);
        assert!(e.contains("typo.toml"), "{e}");
        assert!(
            e.contains("guideway.second_momnet: unknown key (did you mean `guideway.second_moment`?)"),
            "{e}"
        );
    }
    assert_nothing_written(&d, "moving_force");
}

#[test]
fn syntax_error_names_file_and_line() {
    let d = tmp("robust", "syntax");
    std::fs::write(
        d.join("bad.toml"),
        "name = \"x\"\n[guideway]\nspans = [27.0,\ndensity = \n",
    )
    .unwrap();
    let o = maglev(&["check", "--scenario", "bad.toml"], &d);
    assert_exit(&o, 2);
    let e = stderr(&o);
    assert!(e.contains("bad.toml") && e.contains("line 4"), "{e}");
}

#[test]
fn non_positive_masses_are_all_reported_at_once() {
    let d = tmp("robust", "mass");
    let o = maglev(
        &[
            "run",
            "--set",
            "vehicle.body.mass=0.0",
            "--set",
            "vehicle.bogies[1].mass=-800.0",
            "--set",
            "vehicle.magnets[4].mass=nan",
            "--set",
            "vehicle.bogies[0].pitch_inertia=-inf",
        ],
        &d,
    );
    assert_exit(&o, 2);
    let e = stderr(&o);
    for k in [
        "vehicle.body.mass: must be a positive finite number (got 0)",
        "vehicle.bogies[1].mass: must be a positive finite number (got -800)",
        "vehicle.magnets[4].mass: must be a positive finite number (got NaN)",
        "vehicle.bogies[0].pitch_inertia: must be a positive finite number (got -inf)",
    ] {
        assert!(e.contains(k), "missing `{k}` in\n{e}");
    }
    assert_nothing_written(&d, "odu");
}

#[test]
fn magnet_on_a_bogie_that_does_not_exist() {
    let d = tmp("robust", "bogie");
    let o = check_set(&["vehicle.magnets[2].bogie=7"], &d);
    assert_exit(&o, 2);
    assert!(
        stderr(&o).contains(
            "vehicle.magnets[2].bogie: bogie 7 does not exist (there are 2 bogies, numbered from 0)"
        ),
        "{}",
        stderr(&o)
    );
    let o = check_set(&["vehicle.springs[0].bogie=-1"], &d);
    assert_exit(&o, 2);
    assert!(
        stderr(&o).contains("vehicle.springs[0].bogie: must be a bogie index"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn zero_gap_and_zero_magnet_constant() {
    let d = tmp("robust", "gap");
    let o = check_set(&["levitation.nominal_gap=0.0"], &d);
    assert_exit(&o, 2);
    assert!(
        stderr(&o).contains("levitation.nominal_gap: must be a positive finite number (got 0)"),
        "{}",
        stderr(&o)
    );
    let o = check_set(&["levitation.magnet_constant=0"], &d);
    assert_exit(&o, 2);
    assert!(
        stderr(&o).contains("levitation.magnet_constant: must be a positive finite number (got 0)"),
        "{}",
        stderr(&o)
    );
    let o = check_set(&["levitation.nominal_gap=-0.01"], &d);
    assert_exit(&o, 2);
    assert!(
        stderr(&o).contains("levitation.nominal_gap: must be a positive"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn bad_set_arguments() {
    let d = tmp("robust", "set");
    let cases = [
        ("motion.speed", "--set motion.speed: expected KEY=VALUE"),
        (
            "motion.speed=fast",
            "--set motion.speed=fast: `fast` is not a TOML value",
        ),
        ("vehicle.magnets[99].mass=1.0", "index 99 is out of range"),
        ("vehicle.magnets[x].mass=1.0", "bad index in `magnets[x]`"),
        ("motion..speed=1.0", "is not a key path"),
        (
            "motion.sped=1.0",
            "motion.sped: unknown key (did you mean `motion.speed`?)",
        ),
        (
            "guideway.area=\"big\"",
            "guideway.area: invalid type: string \"big\", expected a number",
        ),
        (
            "vehicle.magnets[3].mass=true",
            "vehicle.magnets[3].mass: invalid type: boolean `true`",
        ),
        (
            "guideway.elements_per_span=2.5",
            "guideway.elements_per_span: invalid type: floating point `2.5`, expected a whole number",
        ),
        (
            "guideway.spans=[27.0, \"x\"]",
            "guideway.spans[1]: must be a span length in m",
        ),
        ("vehicle.bogies=3", "vehicle.bogies: expected an array of tables"),
        (
            "motion.speed=nan",
            "motion.speed: must be a finite number >= 0 (got NaN)",
        ),
        (
            "run.time_step=-0.001",
            "run.time_step: must be a positive finite number (got -0.001)",
        ),
        (
            "run.output_interval=0.0007",
            "run.output_interval: must be a whole multiple of run.time_step",
        ),
        (
            "guideway.spans=[{ count = 400, length = 27.0 }]",
            "guideway.elements_per_span: gives 4800 elements in one beam",
        ),
    ];
    for (set, msg) in cases {
        let o = maglev(&["run", "--set", set, "--out", "o"], &d);
        assert_exit(&o, 2);
        assert!(
            stderr(&o).contains(msg),
            "--set {set}: expected `{msg}` in\n{}",
            stderr(&o)
        );
    }
    assert_nothing_written(&d, "o");
}

#[test]
fn unstable_gains_exit_2_unless_allowed_then_the_run_fails_with_exit_1() {
    let d = tmp("robust", "unstable");
    // kp well below I0 / g0 (about 2000 A/m for the ODU): control stiffness below the
    // open-loop negative stiffness.
    let kp = "levitation.proportional_gain=500.0";
    let o = check_set(&[kp], &d);
    assert_exit(&o, 2);
    assert!(
        stderr(&o).contains("the linearised levitation loop is unstable"),
        "{}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("--allow-unstable"));
    let o = maglev(&["check", "--json", "--set", kp], &d);
    assert_exit(&o, 2);
    let v = json_of(&o);
    assert_eq!(v["valid"], false);
    assert!(v["problems"][0]["key"]
        .as_str()
        .unwrap()
        .contains("levitation.proportional_gain"));
    // Allowed: valid, with the instability as a warning.
    let o = maglev(&["check", "--json", "--allow-unstable", "--set", kp], &d);
    assert_exit(&o, 0);
    let v = json_of(&o);
    assert_eq!(v["vehicle"]["stable"], false);
    assert!(v["vehicle"]["max_real_part"].as_f64().unwrap() > 0.0);
    assert!(
        has_warning(&v["warnings"], "levitation.proportional_gain"),
        "{}",
        v["warnings"]
    );

    let o = maglev(&["run", "--quiet", "--set", kp, "--out", "u"], &d);
    assert_exit(&o, 2);
    assert!(
        stderr(&o).contains("levitation.proportional_gain"),
        "{}",
        stderr(&o)
    );
    assert_nothing_written(&d, "u");
    let o = maglev(
        &["run", "--quiet", "--allow-unstable", "--set", kp, "--out", "u"],
        &d,
    );
    assert_exit(&o, 1);
    let s = assert_failed_run(&d.join("u"), &o);
    // The nonlinear force grows as 1/gap^2: the gap closes and the magnet strikes the guideway.
    assert_eq!(s["failure"]["quantity"], "gap", "{}", s["failure"]);
    // Well within the first 2 s of the run.
    assert!(s["failure"]["time"].as_f64().unwrap() < 2.0, "{}", s["failure"]);
    assert!(s["failure"]["value"].as_f64().unwrap() < 0.1 * 0.00762);
    assert!(s["failure"]["reason"]
        .as_str()
        .unwrap()
        .contains("strikes the guideway"));
}

// ---------------------------------------------------------------------------------------
// Physical failures: exit 1, partial results with status "failed", no NaN rows.

fn has_warning(w: &Value, key: &str) -> bool {
    w.as_array().unwrap().iter().any(|x| x["key"] == key)
}

/// Checks common to every failed run; returns summary.json.
fn assert_failed_run(out: &Path, o: &Output) -> Value {
    let s = read_json(&out.join("summary.json"));
    assert_eq!(s["status"], "failed");
    let f = &s["failure"];
    let reason = f["reason"].as_str().unwrap();
    let magnet = f["magnet"].as_u64().expect("a magnet is named");
    assert!((1..=12).contains(&magnet));
    assert!(reason.starts_with(&format!("magnet {magnet} (x = ")), "{reason}");
    let time = f["time"].as_f64().unwrap();
    assert!(time > 0.0 && time <= 5.5);
    // The message on stderr names the magnet, the time, the position and the quantity.
    let e = stderr(o);
    assert!(e.contains("error: the simulation failed at t = "), "{e}");
    assert!(
        e.contains(&format!("x = {:.3} m", f["position"].as_f64().unwrap())),
        "{e}"
    );
    assert!(e.contains(reason), "{e}");
    assert!(stdout(o).contains("FAILED"), "{}", stdout(o));
    // What was written stops at the failure, and every value in it is finite.
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mut last_time = f64::NAN;
    let mut rows = 0;
    for l in lines {
        let vals: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(vals.len(), header.len());
        assert!(vals.iter().all(|v| v.is_finite()), "non-finite row: {l}");
        last_time = vals[0];
        rows += 1;
    }
    assert!(rows >= 1);
    assert!(
        last_time <= time + 1e-12,
        "rows after the failure: {last_time} > {time}"
    );
    assert!(
        time - last_time < 0.002 + 1e-9,
        "last row {last_time} long before the failure at {time}"
    );
    // Simulated time: the last state reached (the failure's, or the step before a step that
    // could not be taken).
    let reached = s["simulated_time"].as_f64().unwrap();
    assert!(
        reached >= last_time - 1e-12 && reached <= time + 1e-12,
        "{reached} vs {last_time}, {time}"
    );
    s
}

#[test]
fn current_limit_set_low_fails_the_run() {
    let d = tmp("robust", "current");
    // The ODU's static currents are 14.3-16.5 A; 17 A is exceeded once the vehicle moves.
    let o = maglev(
        &[
            "run",
            "--quiet",
            "--set",
            "levitation.max_current=17.0",
            "--out",
            "c",
        ],
        &d,
    );
    assert_exit(&o, 1);
    let s = assert_failed_run(&d.join("c"), &o);
    assert_eq!(s["failure"]["quantity"], "current");
    let i = s["failure"]["value"].as_f64().unwrap();
    assert!(i > 17.0 && i < 18.0, "{i}");
    assert!(s["failure"]["reason"]
        .as_str()
        .unwrap()
        .contains("exceeds levitation.max_current = 17 A"));
    // A limit below a static current fails at once, and `check` says so beforehand.
    let o = check_set(&["levitation.max_current=10.0"], &d);
    assert_exit(&o, 0);
    assert!(
        stdout(&o).contains("levitation.max_current: magnet"),
        "{}",
        stdout(&o)
    );
    let o = maglev(
        &[
            "run",
            "--quiet",
            "--set",
            "levitation.max_current=10.0",
            "--out",
            "c0",
        ],
        &d,
    );
    assert_exit(&o, 1);
    let s = read_json(&d.join("c0/summary.json"));
    assert_eq!(s["status"], "failed");
    assert_eq!(s["failure"]["time"].as_f64(), Some(0.0));
}

#[test]
fn max_gap_set_tiny_fails_the_run() {
    let d = tmp("robust", "maxgap");
    // Nominal gap 7.62 mm; the ODU run opens the gaps to about 7.9 mm.
    let o = maglev(
        &[
            "run",
            "--quiet",
            "--set",
            "levitation.max_gap=0.0078",
            "--out",
            "g",
        ],
        &d,
    );
    assert_exit(&o, 1);
    let s = assert_failed_run(&d.join("g"), &o);
    assert_eq!(s["failure"]["quantity"], "gap");
    let g = s["failure"]["value"].as_f64().unwrap();
    assert!(g > 0.0078, "{g}");
    assert!(s["failure"]["reason"]
        .as_str()
        .unwrap()
        .contains("lost levitation"));
    // The failure row is the last one written.
    assert!(s["max_gap"].as_f64().unwrap() >= g);
}

#[test]
fn levitation_too_soft_to_hold_passes_the_stability_check_then_fails() {
    let d = tmp("robust", "soft");
    // Just above the stability bound kp = I0 / g0 (about 2165 A/m for the heaviest magnet),
    // and no derivative gain: stable on paper, but the gaps swing past levitation.max_gap.
    let sets = [
        "levitation.proportional_gain=2190.0",
        "levitation.derivative_gain=0.0",
    ];
    let o = check_set(&sets, &d);
    assert_exit(&o, 0);
    assert!(!stdout(&o).contains("UNSTABLE"), "{}", stdout(&o));
    let o = maglev(
        &["run", "--quiet", "--set", sets[0], "--set", sets[1], "--out", "s"],
        &d,
    );
    assert_exit(&o, 1);
    let s = assert_failed_run(&d.join("s"), &o);
    assert_eq!(s["failure"]["quantity"], "gap");
    assert!(s["failure"]["reason"]
        .as_str()
        .unwrap()
        .contains("exceeds levitation.max_gap"));
}

#[test]
fn gap_closing_to_zero_fails_the_run() {
    let d = tmp("robust", "closed");
    // The linearized law stays finite at any gap, so the gap itself reaches zero.
    let o = maglev(
        &[
            "run",
            "--quiet",
            "--allow-unstable",
            "--set",
            "levitation.force_law=\"linearized\"",
            "--set",
            "levitation.proportional_gain=1500.0",
            "--out",
            "z",
        ],
        &d,
    );
    assert_exit(&o, 1);
    let s = assert_failed_run(&d.join("z"), &o);
    assert_eq!(s["failure"]["quantity"], "gap");
    assert!(s["failure"]["value"].as_f64().unwrap() <= 0.0);
    assert!(s["failure"]["reason"]
        .as_str()
        .unwrap()
        .contains("air gap closed"));
}

// ---------------------------------------------------------------------------------------
// maglev check.

#[test]
fn check_prints_the_derived_figures_of_the_odu_scenario() {
    let d = tmp("robust", "check");
    let o = maglev(&["check", "--json"], &d);
    assert_exit(&o, 0);
    let v = json_of(&o);
    assert_eq!(v["valid"], true);
    let l = scenario::load(None, &[]).unwrap();
    let Vehicle::Maglev(veh, lev) = &l.scenario.vehicle else {
        panic!("ODU is a maglev")
    };
    let total = veh.body.mass
        + veh.bogies.iter().map(|b| b.mass).sum::<f64>()
        + veh.magnets.iter().map(|m| m.mass).sum::<f64>();
    assert!((v["masses"]["total"].as_f64().unwrap() - total).abs() < 1e-9 * total);
    assert_eq!(v["masses"]["sprung"].as_f64().unwrap(), veh.body.mass);
    // The static magnet loads carry the whole weight; each bias current holds its load.
    let loads: Vec<f64> = v["static_loads"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(loads.len(), 12);
    assert!((loads.iter().sum::<f64>() - total * G).abs() < 1e-6 * total * G);
    let (c, g0, kp, kd) = (
        lev.magnet_constant,
        lev.nominal_gap,
        lev.proportional_gain,
        lev.derivative_gain,
    );
    for (m, f0) in v["levitation"].as_array().unwrap().iter().zip(&loads) {
        let i0 = m["bias_current"].as_f64().unwrap();
        assert!((c * (i0 / g0).powi(2) - f0).abs() < 1e-9 * f0);
        let kn = 2.0 * c * i0 * i0 / g0.powi(3);
        let kc = 2.0 * c * i0 * kp / (g0 * g0);
        let cd = 2.0 * c * i0 * kd / (g0 * g0);
        assert!((m["negative_stiffness"].as_f64().unwrap() - kn).abs() < 1e-9 * kn);
        assert!((m["net_stiffness"].as_f64().unwrap() - (kc - kn)).abs() < 1e-9 * kc);
        assert!((m["control_damping"].as_f64().unwrap() - cd).abs() < 1e-9 * cd);
    }
    assert_eq!(v["vehicle"]["stable"], true);
    assert_eq!(v["vehicle"]["modes"].as_array().unwrap().len(), 21);
    // Guideway: the continuous 3 x 27 m beam's first mode is the simply supported span's.
    let sec = l.scenario.guideway.section;
    let f1 = sec.simply_supported_frequency(27.0, 1);
    assert!((v["guideway"]["lowest_hz"].as_f64().unwrap() - f1).abs() < 1e-3 * f1);
    let g_hi = v["guideway"]["highest_hz"].as_f64().unwrap();
    assert!(g_hi < 300.0);
    // Time step against the highest retained frequency.
    let ts = &v["time_step"];
    let f_max = ts["highest_frequency_hz"].as_f64().unwrap();
    assert!(f_max >= g_hi && f_max >= v["vehicle"]["highest_hz"].as_f64().unwrap());
    let dt = l.scenario.run.time_step;
    assert!((ts["dt_times_f_max"].as_f64().unwrap() - dt * f_max).abs() < 1e-12);
    assert!((ts["steps_per_period"].as_f64().unwrap() - 1.0 / (dt * f_max)).abs() < 1e-9);
    // The ODU file gives every key.
    assert_eq!(v["defaults_used"].as_array().unwrap().len(), 0);
    // Text form: exit 0 and the same verdicts in words.
    let o = maglev(&["check"], &d);
    assert_exit(&o, 0);
    let t = stdout(&o);
    for s in [
        "valid",
        "masses: total",
        "bias current",
        "closed loop: stable",
        "steps per period",
        "defaults filled in: none",
    ] {
        assert!(t.contains(s), "missing `{s}` in\n{t}");
    }
}

#[test]
fn check_lists_every_default_filled_in() {
    let d = tmp("robust", "defaults");
    let o = maglev(
        &[
            "check",
            "--json",
            "--scenario",
            &scenario_path("moving_force.toml"),
        ],
        &d,
    );
    assert_exit(&o, 0);
    let v = json_of(&o);
    let defaults: Vec<&str> = v["defaults_used"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect();
    // moving_force.toml leaves these out.
    for k in [
        "guideway.elements_per_span = 12",
        "guideway.max_mode_frequency = 300",
        "motion.hold_time = 0",
        "motion.ramp_time = 0",
    ] {
        assert!(defaults.contains(&k), "{k} not in {defaults:?}");
    }
    // Keys the file gives are not listed.
    assert!(!defaults
        .iter()
        .any(|k| k.starts_with("run.time_step") || k.starts_with("guideway.damping_ratio")));
    // Optional per-magnet values are listed too.
    let o = maglev(
        &[
            "check",
            "--json",
            "--set",
            "vehicle.magnets[5]={ bogie = 0, x = 1.5, mass = 89.8, stiffness = 3.23e7 }",
        ],
        &d,
    );
    assert_exit(&o, 0);
    let v = json_of(&o);
    let defaults: Vec<&str> = v["defaults_used"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect();
    for k in [
        "vehicle.magnets[5].y = 0",
        "vehicle.magnets[5].damping = 0",
        "vehicle.magnets[5].length = 1",
    ] {
        assert!(defaults.contains(&k), "{k} not in {defaults:?}");
    }
}

#[test]
fn check_of_an_invalid_scenario_exits_2_with_every_problem() {
    let d = tmp("robust", "check-invalid");
    let o = maglev(
        &[
            "check",
            "--json",
            "--set",
            "guideway.area=-1.0",
            "--set",
            "motion.speed=-3.0",
        ],
        &d,
    );
    assert_exit(&o, 2);
    let v = json_of(&o);
    assert_eq!(v["valid"], false);
    let keys: Vec<&str> = v["problems"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["key"].as_str().unwrap())
        .collect();
    assert!(
        keys.contains(&"guideway.area") && keys.contains(&"motion.speed"),
        "{keys:?}"
    );
    assert!(stderr(&o).contains("guideway.area: must be a positive finite number (got -1)"));
    let o = maglev(&["check", "--scenario", "nope.toml"], &d);
    assert_exit(&o, 2);
    assert!(
        stderr(&o).contains("cannot read scenario nope.toml"),
        "{}",
        stderr(&o)
    );
}

/// The ODU as shipped, which triggers no warning (1 ms gives 6.6 steps per period of the
/// vehicle's highest mode, the 150.7 Hz bogie roll).
const QUIET: [&str; 2] = ["run.time_step=0.001", "run.output_interval=0.002"];

#[test]
fn warnings_for_suspect_settings_and_none_otherwise() {
    let d = tmp("robust", "warnings");
    let warnings = |sets: &[&str]| -> Value {
        let mut args = vec!["check", "--json"];
        for s in QUIET.iter().chain(sets) {
            args.extend(["--set", s]);
        }
        let o = maglev(&args, &d);
        assert_exit(&o, 0);
        json_of(&o)["warnings"].clone()
    };
    let w = warnings(&[]);
    assert_eq!(w.as_array().unwrap().len(), 0, "{w}");
    // Output every 8 ms: Nyquist 62.5 Hz, below the ISO band top (80 Hz) and the vehicle's
    // highest mode.
    let w = warnings(&["run.output_interval=0.008"]);
    let msgs: Vec<&str> = w
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["message"].as_str().unwrap())
        .collect();
    assert!(has_warning(&w, "run.output_interval"), "{w}");
    assert!(msgs.iter().any(|m| m.contains("ISO 2631-1")), "{msgs:?}");
    assert!(
        msgs.iter()
            .any(|m| m.contains("vehicle's highest natural frequency")),
        "{msgs:?}"
    );
    // A 2 s record cannot give a 0.5 Hz resolution with two overlapping segments (3 s).
    let w = warnings(&["run.duration=2.0"]);
    assert!(has_warning(&w, "run.duration"), "{w}");
    // Guideway modes cut off at 100 Hz, below the vehicle's highest (about 150 Hz).
    let w = warnings(&["guideway.max_mode_frequency=100.0"]);
    assert!(has_warning(&w, "guideway.max_mode_frequency"), "{w}");
    // Too few steps per period of the vehicle's highest mode (3.3 at 2 ms).
    let w = warnings(&["run.time_step=0.002", "run.output_interval=0.002"]);
    assert!(has_warning(&w, "run.time_step"), "{w}");
    assert_eq!(w.as_array().unwrap().len(), 1, "{w}");
}

#[test]
fn run_warnings_go_to_stderr_and_summary_json() {
    let d = tmp("robust", "run-warnings");
    let o = maglev(
        &[
            "run",
            "--quiet",
            "--set",
            QUIET[0],
            "--set",
            "run.output_interval=0.008",
            "--set",
            "run.duration=1.5",
            "--out",
            "w",
        ],
        &d,
    );
    assert_exit(&o, 0);
    let e = stderr(&o);
    assert!(e.contains("warning: run.output_interval:"), "{e}");
    assert!(e.contains("warning: run.duration:"), "{e}");
    let s = read_json(&d.join("w/summary.json"));
    assert_eq!(s["status"], "ok");
    assert!(has_warning(&s["warnings"], "run.output_interval"));
    assert!(has_warning(&s["warnings"], "run.duration"));
    // A run without suspect settings has an empty list.
    let o = maglev(
        &[
            "run",
            "--quiet",
            "--set",
            QUIET[0],
            "--set",
            QUIET[1],
            "--set",
            "run.duration=\"auto\"",
            "--out",
            "q",
        ],
        &d,
    );
    assert_exit(&o, 0);
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    assert_eq!(
        read_json(&d.join("q/summary.json"))["warnings"],
        serde_json::json!([])
    );
}

// ---------------------------------------------------------------------------------------
// Outputs.

#[test]
fn unwritable_output_folder_exits_2_and_leaves_nothing() {
    let d = tmp("robust", "unwritable");
    std::fs::write(d.join("plain-file"), "not a folder").unwrap();
    let mf = scenario_path("moving_force.toml");
    let o = maglev(
        &["run", "--quiet", "--scenario", &mf, "--out", "plain-file/results"],
        &d,
    );
    assert_exit(&o, 2);
    assert!(
        stderr(&o)
            .contains("cannot write output folder plain-file/results: plain-file is a file, not a folder"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(d.join("plain-file")).unwrap(),
        "not a folder"
    );
    assert_nothing_written(&d, "results");
    // The output path itself a file.
    let o = maglev(&["run", "--quiet", "--scenario", &mf, "--out", "plain-file"], &d);
    assert_exit(&o, 2);
    assert!(
        stderr(&o).contains("exists and is not a folder"),
        "{}",
        stderr(&o)
    );
    // The working directory is never replaced, even with --force.
    std::fs::write(d.join("keep.txt"), "mine").unwrap();
    for out in [".", "..", "sub/.."] {
        let o = maglev(
            &["run", "--quiet", "--force", "--scenario", &mf, "--out", out],
            &d,
        );
        assert_exit(&o, 2);
    }
    assert!(d.join("keep.txt").exists() && d.join("plain-file").exists());
    // A read-only parent, where permissions bite (not as root).
    let ro = d.join("read-only");
    std::fs::create_dir(&ro).unwrap();
    let mut p = std::fs::metadata(&ro).unwrap().permissions();
    std::os::unix::fs::PermissionsExt::set_mode(&mut p, 0o555);
    std::fs::set_permissions(&ro, p).unwrap();
    let writable = std::fs::write(ro.join("probe"), "x").is_ok();
    if !writable {
        let o = maglev(&["run", "--quiet", "--scenario", &mf, "--out", "read-only/r"], &d);
        assert_exit(&o, 2);
        assert!(
            stderr(&o).contains("cannot write output folder read-only/r"),
            "{}",
            stderr(&o)
        );
        assert!(std::fs::read_dir(&ro).unwrap().next().is_none());
    }
}

#[test]
fn same_scenario_gives_byte_identical_outputs() {
    let d = tmp("robust", "determinism");
    let args = |out: &'static str| -> Vec<&'static str> {
        vec![
            "run",
            "--quiet",
            "--set",
            "run.duration=1.5",
            "--set",
            "motion.hold_time=0.2",
            "--out",
            out,
        ]
    };
    assert_exit(&maglev(&args("a"), &d), 0);
    assert_exit(&maglev(&args("b"), &d), 0);
    for f in ["timeseries.csv", "summary.json"] {
        let a = std::fs::read(d.join("a").join(f)).unwrap();
        let b = std::fs::read(d.join("b").join(f)).unwrap();
        assert!(a.len() > 100, "{f} is empty");
        assert!(a == b, "{f} differs between two runs of the same scenario");
    }
    // Nothing run-dependent (wall time, date, host) is in the summary: it would break this.
    let s = std::fs::read_to_string(d.join("a/summary.json")).unwrap();
    assert!(!s.contains("wall") && !s.contains("date"), "{s}");
}

#[test]
fn help_documents_the_exit_codes() {
    let d = tmp("robust", "help");
    for args in [vec!["--help"], vec!["run", "--help"]] {
        let o = maglev(&args, &d);
        assert_exit(&o, 0);
        assert!(
            stdout(&o).contains("Exit codes: 0 success; 1 the simulation ran but failed physically"),
            "{args:?}: {}",
            stdout(&o)
        );
        assert!(stdout(&o).contains("2 bad input or usage"));
    }
    // See: issue 16, item 13: check and modes never return 1 or 3, and their help says so.
    for args in [vec!["check", "--help"], vec!["modes", "--help"]] {
        let o = maglev(&args, &d);
        assert_exit(&o, 0);
        let out = stdout(&o);
        assert!(
            out.contains("Exit codes: 0 success") && out.contains("2 bad input or usage"),
            "{args:?}: {out}"
        );
        assert!(
            !out.contains("1 the simulation") && !out.contains("3 "),
            "{args:?}: {out}"
        );
    }
    let o = maglev(&["run", "--no-such-flag"], &d);
    assert_exit(&o, 2);
    let readme = std::fs::read_to_string(format!("{}/../../README.md", env!("CARGO_MANIFEST_DIR"))).unwrap();
    assert!(readme.contains("## Exit codes") && readme.contains("maglev check"));
}
