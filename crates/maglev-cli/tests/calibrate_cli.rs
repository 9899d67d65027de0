//! `maglev calibrate`: known parameters recovered from targets computed with them, a parameter
//! the targets do not depend on reported as not identifiable, the calibrated scenario runnable and
//! reproducing the targets, and bad input refused with nothing written.

mod common;
use common::*;
use serde_json::Value;
use std::path::Path;

/// The body heave, pitch and roll frequencies (Hz) of the ODU scenario with `sets`, by `maglev
/// modes --json` (an independent path from the calibration's evaluation).
fn body_hz(dir: &Path, scenario: Option<&str>, sets: &[&str]) -> [f64; 3] {
    let mut args = vec!["modes", "--json"];
    if let Some(s) = scenario {
        args.extend(["--scenario", s]);
    }
    for s in sets {
        args.extend(["--set", s]);
    }
    let o = maglev(&args, dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let modes = v["vehicle"]["modes"].as_array().unwrap();
    ["heave", "pitch", "roll"].map(|l| {
        modes
            .iter()
            .find(|m| m["label"] == l)
            .unwrap_or_else(|| panic!("no {l} mode"))["frequency_hz"]
            .as_f64()
            .unwrap()
    })
}

/// Known values of the body's pitch and roll inertias and of the secondary stiffness.
const KNOWN: [&str; 3] = [
    "vehicle.body.pitch_inertia=90000.0",
    "vehicle.body.roll_inertia=12500.0",
    "vehicle.springs[*].stiffness=2000000.0",
];
const PARAMS: [&str; 3] = [
    "vehicle.body.pitch_inertia=5e4:2e5",
    "vehicle.body.roll_inertia=5e3:2e4",
    "vehicle.springs[*].stiffness=1e6:4e6",
];

fn calibrate(dir: &Path, extra: &[&str], targets: &[String]) -> std::process::Output {
    let mut args = vec!["calibrate", "--out", "cal"];
    for p in PARAMS {
        args.extend(["--param", p]);
    }
    args.extend_from_slice(extra);
    for t in targets {
        args.extend(["--target", t]);
    }
    maglev(&args, dir)
}

fn known_targets(dir: &Path) -> (Vec<String>, [f64; 3]) {
    let hz = body_hz(dir, None, &KNOWN);
    let targets = ["heave", "pitch", "roll"]
        .iter()
        .zip(hz)
        .map(|(l, f)| format!("modes.{l}={f:?}"))
        .collect();
    (targets, hz)
}

fn fitted(j: &Value, key: &str) -> (f64, bool) {
    let p = j["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["key"] == key)
        .unwrap_or_else(|| panic!("no parameter {key}"));
    (
        p["fitted"].as_f64().unwrap(),
        p["identifiable"].as_bool().unwrap(),
    )
}

/// Targets computed with known values are fitted from the scenario's other values (105000,
/// 10800, 2.353e6 N/m) back to the known values within 1e-6 relative; the calibrated scenario
/// gives the targets by itself, through `maglev modes`, and runs.
#[test]
fn known_inertias_and_stiffness_are_recovered() {
    let dir = tmp("calibrate", "recover");
    let (targets, hz) = known_targets(&dir);
    let o = calibrate(&dir, &[], &targets);
    assert!(o.status.success(), "{}", stderr(&o));
    let j = read_json(&dir.join("cal/calibrate.json"));
    assert_eq!(j["converged"], true, "{j}");
    for (k, want) in [
        ("vehicle.body.pitch_inertia", 90000.0),
        ("vehicle.body.roll_inertia", 12500.0),
        ("vehicle.springs[*].stiffness", 2.0e6),
    ] {
        let (got, identifiable) = fitted(&j, k);
        assert!(((got - want) / want).abs() < 1e-6, "{k}: {got} against {want}");
        assert!(identifiable, "{k}");
    }
    // The sensitivities have the physical signs: a larger inertia lowers its frequency (pitch,
    // roll), a stiffer suspension raises the heave; the normalised pitch/inertia one is about
    // -1/2 (f ~ I^-1/2, less with equal springs coupling pitch to heave).
    let norm = &j["jacobian"]["normalised"];
    let p = norm[1][0].as_f64().unwrap();
    assert!(p < -0.3 && p > -0.55, "{norm}");
    assert!(norm[2][1].as_f64().unwrap() < -0.4, "{norm}");
    assert!(norm[0][2].as_f64().unwrap() > 0.1, "{norm}");
    // calibrate.csv: the start first, every evaluation with its parameters and cost.
    let (header, rows) = csv_rows(&dir.join("cal/calibrate.csv"));
    assert_eq!(header[0], "evaluation");
    assert!(header.contains(&"cost".to_string()));
    let start = j["parameters"][0]["start"].as_f64().unwrap();
    assert!(
        ((start - 90000.0) / 90000.0).abs() > 0.05,
        "the fit starts away from the answer"
    );
    assert_eq!(
        rows[0]["vehicle.body.pitch_inertia"].parse::<f64>().unwrap(),
        start
    );
    assert_eq!(rows.len() as u64, j["evaluations"].as_u64().unwrap());
    // The calibrated scenario: complete, marked, and it reproduces the targets alone.
    let toml = dir.join("cal/calibrated.toml");
    let text = std::fs::read_to_string(&toml).unwrap();
    assert!(text.starts_with("# CALIBRATED by `maglev calibrate`"), "{text}");
    assert!(text.contains("pitch_inertia = ") && text.contains("# calibrated: fitted to modes.heave="));
    let again = body_hz(&dir, Some(toml.to_str().unwrap()), &[]);
    for (a, b) in again.iter().zip(hz) {
        assert!(((a - b) / b).abs() < 1e-6, "{again:?} against {hz:?}");
    }
    let o = maglev(
        &[
            "run",
            "--scenario",
            toml.to_str().unwrap(),
            "--set",
            "run.duration=0.2",
            "--out",
            "run",
            "--quiet",
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(read_json(&dir.join("run/summary.json"))["status"], "ok");
}

/// A parameter the undamped body frequencies cannot depend on (the guideway's damping ratio)
/// is reported as not identifiable, the others still as identifiable and recovered; more
/// parameters than targets is allowed with a warning.
#[test]
fn a_parameter_the_targets_do_not_see_is_not_identifiable() {
    let dir = tmp("calibrate", "unseen");
    let (targets, _) = known_targets(&dir);
    let o = calibrate(
        &dir,
        &["--param", "guideway.damping_ratio=0.01:0.05"],
        &targets[..],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let j = read_json(&dir.join("cal/calibrate.json"));
    let (d, identifiable) = fitted(&j, "guideway.damping_ratio");
    assert!(!identifiable, "{j}");
    assert_eq!(d, 0.02, "an unseen parameter stays at its start");
    for k in [
        "vehicle.body.pitch_inertia",
        "vehicle.body.roll_inertia",
        "vehicle.springs[*].stiffness",
    ] {
        assert!(fitted(&j, k).1, "{k}");
    }
    assert!(stdout(&o).contains("NO: the targets do not determine it"));
    // Four parameters, three targets: warned, and the fourth direction is the unseen one.
    assert!(
        stderr(&o).contains("4 parameters and 3 targets"),
        "{}",
        stderr(&o)
    );
    let sv = j["identifiability"]["singular_values"].as_array().unwrap();
    assert_eq!(sv.len(), 4);
    assert_eq!(sv[3].as_f64().unwrap(), 0.0);
}

/// A summary target (one run per evaluation): the force of a moving load fitted to the
/// mid-span deflection that a run with a known force gave (deflection proportional to force).
#[test]
fn a_summary_metric_is_fitted_through_runs() {
    let dir = tmp("calibrate", "summary");
    let sc = scenario_path("moving_force.toml");
    let o = maglev(
        &[
            "run",
            "--scenario",
            &sc,
            "--set",
            "vehicle.forces[0].force=150000.0",
            "--set",
            "run.duration=0.35",
            "--out",
            "run",
            "--quiet",
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let w = read_json(&dir.join("run/summary.json"))["spans"][0]["midspan_max_deflection"]
        .as_f64()
        .unwrap();
    let target = format!("spans.1.midspan_max_deflection={w:?}");
    let o = maglev(
        &[
            "calibrate",
            "--scenario",
            &sc,
            "--set",
            "run.duration=0.35",
            "--param",
            "vehicle.forces[0].force=5e4:3e5",
            "--target",
            &target,
            "--out",
            "cal",
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let j = read_json(&dir.join("cal/calibrate.json"));
    let (f, identifiable) = fitted(&j, "vehicle.forces[0].force");
    assert!(((f - 1.5e5) / 1.5e5).abs() < 1e-6 && identifiable, "{f}");
    assert_eq!(j["needs_runs"], true);
    // The --set override is part of the calibrated scenario.
    let text = std::fs::read_to_string(dir.join("cal/calibrated.toml")).unwrap();
    assert!(text.contains("duration = 0.35"), "{text}");
}

#[test]
fn bad_input_is_refused_with_nothing_written() {
    let dir = tmp("calibrate", "bad");
    let t = "--target";
    let heave = "modes.heave=4.13";
    let cases: Vec<(Vec<&str>, &str, &str)> = vec![
        (
            vec!["--param", "vehicle.body.mass=9000:8000", t, heave],
            "--param vehicle.body.mass=9000:8000",
            "LO must be below HI",
        ),
        (
            vec!["--param", "vehicle.body.mass=9000:9000", t, heave],
            "--param vehicle.body.mass=9000:9000",
            "LO must be below HI",
        ),
        (
            vec!["--param", "vehicle.body.mass=a:9000", t, heave],
            "--param vehicle.body.mass=a:9000",
            "`a` is not a finite number",
        ),
        (
            vec!["--param", "guideway.support=1:2", t, heave],
            "--param guideway.support=1:2",
            "does not take a number",
        ),
        (
            vec!["--param", "vehicle.body.mas=1:2", t, heave],
            "--param vehicle.body.mas=1:2",
            "does not take a number",
        ),
        (
            vec!["--param", "vehicle.body.mass=8000:9000", t, "modes.heav=4.13"],
            "--target modes.heav",
            "unknown target name; this scenario has modes.roll, modes.heave",
        ),
        (
            vec![
                "--param",
                "vehicle.body.mass=8000:9000",
                t,
                "max_abs_body_acel=0.3",
            ],
            "--target max_abs_body_acel",
            "unknown target name",
        ),
        (
            vec!["--param", "vehicle.body.mass=8000:9000"],
            "--target",
            "nothing to fit",
        ),
        (
            vec!["--param", "vehicle.body.mass=8000:9000", t, "modes.heave=0"],
            "--target modes.heave=0",
            "a target of 0",
        ),
        (
            vec!["--param", "vehicle.body.mass=8000:9000", t, "modes.heave=4:0"],
            "--target modes.heave=4:0",
            "is not a positive number",
        ),
        (
            vec!["--param", "vehicle.body.mass=-20:-10", t, heave],
            "--param vehicle.body.mass=-20:-10",
            "cannot be evaluated: vehicle.body.mass: must be a positive",
        ),
    ];
    for (args, key, reason) in cases {
        let mut a = vec!["calibrate", "--out", "cal"];
        a.extend(args);
        let o = maglev(&a, &dir);
        assert_refused(&o, key, reason);
        assert_nothing_written(&dir, "cal");
    }
}

/// The ODU scenario, its body fitted by `maglev calibrate` (docs/odu-model.md) and rounded,
/// gives the paper's MADYMO body frequencies it was fitted to (as `maglev modes --json` reports
/// them beside ours) and keeps the vehicle's total mass.
#[test]
fn the_odu_scenario_has_the_madymo_body_frequencies() {
    let dir = tmp("calibrate", "odu");
    let sc = scenario_path("odu.toml");
    let hz = body_hz(&dir, Some(&sc), &[]);
    let o = maglev(&["modes", "--json", "--scenario", &sc], &dir);
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let paper = &v["vehicle"]["paper_madymo_hz"];
    for (f, l) in hz.iter().zip(["heave", "pitch", "roll"]) {
        let p = paper[l].as_f64().unwrap();
        assert!(((f - p) / p).abs() < 1e-6, "{l}: {f} against {p}");
    }
    let o = maglev(&["check", "--json", "--scenario", &sc], &dir);
    let c: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let total = c["masses"]["total"].as_f64().unwrap_or(f64::NAN);
    assert!((total - 10890.0).abs() < 1e-6, "{c}");
}

/// A run target is a summary column: the fitted key itself (a varied column of the run's table)
/// and `run` are refused as unknown (exit 2, nothing written), not fitted to themselves.
#[test]
fn a_parameter_or_run_is_not_a_target() {
    let dir = tmp("calibrate", "not-targets");
    for (target, key) in [
        ("vehicle.body.mass=8500", "--target vehicle.body.mass"),
        ("run=3", "--target run"),
    ] {
        let o = maglev(
            &[
                "calibrate",
                "--param",
                "vehicle.body.mass=8000:9000",
                "--target",
                target,
                "--out",
                "cal",
            ],
            &dir,
        );
        assert_refused(&o, key, "unknown target name");
        assert!(
            !stderr(&o).contains("the run has vehicle.body.mass"),
            "{}",
            stderr(&o)
        );
        assert_nothing_written(&dir, "cal");
    }
}
