//! Voltage-driven coils and controller terms from the real `maglev` binary (issue 15): the
//! outputs they add, the keys that are refused with their reasons, the warnings for time
//! constants the step does not resolve.

use std::process::Output;

mod common;

use common::{
    assert_nothing_written, assert_refused, csv_rows, maglev, read_json, scenario_path, stderr, stdout, tmp,
};

/// `maglev run` of `scenario` with `sets` into `out` in `dir`.
fn run(dir: &std::path::Path, scenario: &str, sets: &[&str], out: &str) -> Output {
    let path = scenario_path(scenario);
    let mut args = vec!["run", "--scenario", path.as_str(), "--out", out, "--quiet"];
    for s in sets {
        args.extend(["--set", s]);
    }
    maglev(&args, dir)
}

/// The shipped voltage scenario runs; its series adds `voltage_<j>` after the currents, every
/// voltage within the supply limit and every current positive, and its summary fits the
/// oscillation of the gaps. The ideal-current scenario has no voltage columns.
#[test]
fn voltage_scenario_records_voltages_and_the_gap_oscillation() {
    let d = tmp("electrics", "voltage");
    let o = run(&d, "odu_voltage.toml", &[], "v");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (header, rows) = csv_rows(&d.join("v/timeseries.csv"));
    let at = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no {name}"))
    };
    assert_eq!(at("voltage_1"), at("current_12") + 1);
    assert_eq!(at("voltage_12"), at("voltage_1") + 11);
    for r in &rows {
        for j in 1..=12 {
            let v: f64 = r[&format!("voltage_{j}")].parse().unwrap();
            let i: f64 = r[&format!("current_{j}")].parse().unwrap();
            assert!(v.abs() <= 300.0 && i > 0.0, "V = {v}, I = {i}");
        }
    }
    let s = read_json(&d.join("v/summary.json"));
    let osc = &s["oscillation"];
    assert!(osc["frequency_hz"].as_f64().unwrap() > 0.0, "{osc}");
    assert!(
        osc["growth_rate"].as_f64().is_some() && osc["magnet"].as_u64().is_some(),
        "{osc}"
    );
    // The standstill analysis at the start (x = 0, the first pier): stable, its least stable
    // eigenvalue the body roll, which the guideway does not take part in.
    let st = &s["standstill_stability"];
    assert_eq!(st["verdict"], "stable", "{st}");
    let least = &st["least_stable"];
    assert!(least["growth_rate"].as_f64().unwrap() < 0.0, "{st}");
    assert!(least["participation"]["vehicle"].as_f64().unwrap() > 0.9, "{st}");
    let html = std::fs::read_to_string(d.join("v/report.html")).unwrap();
    assert!(html.contains("standstill stability at x = 0 m") && html.contains("magnet electrics"));
    let o = run(&d, "odu.toml", &[], "i");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (header, _) = csv_rows(&d.join("i/timeseries.csv"));
    assert!(!header.iter().any(|h| h.starts_with("voltage_")), "{header:?}");
    assert!(read_json(&d.join("i/summary.json"))
        .get("standstill_stability")
        .is_none());
}

/// Each bad coil or controller value is refused with its key and reason, exit 2, nothing
/// written: negative resistance and inductance, a current gain of the wrong sign, negative
/// controller terms, a supply too weak for the static current (naming the magnet and the
/// figures), an unknown coil model, the coil with a force law that has no current, and a
/// magnet's own table with an unknown key.
#[test]
fn bad_coil_and_controller_values_are_refused_by_key() {
    let d = tmp("electrics", "bad");
    let voltage = "levitation.coil=\"voltage\"";
    // Magnet 1's static current, as `maglev check --json` gives it: 12 V cannot hold it at 1 ohm.
    let check = maglev(&["check", "--json"], &d);
    let check: serde_json::Value = serde_json::from_str(&stdout(&check)).unwrap();
    let i0 = check["levitation"][0]["bias_current"].as_f64().unwrap();
    assert!(i0 > 12.0, "{i0}");
    let cannot_hold = format!("cannot hold magnet 1's static current: R I0 = 1 ohm x {i0:.3} A = {i0:.1} V");
    let cases: &[(&[&str], &str, &str)] = &[
        (
            &[voltage, "levitation.resistance=-1"],
            "levitation.resistance",
            "must be a finite number >= 0",
        ),
        (
            &[voltage, "levitation.leakage_inductance=-0.1"],
            "levitation.leakage_inductance",
            ">= 0",
        ),
        (
            &[voltage, "levitation.current_gain=-360"],
            "levitation.current_gain",
            "must be a positive",
        ),
        (
            &[voltage, "levitation.max_voltage=0"],
            "levitation.max_voltage",
            "must be a positive",
        ),
        (&["levitation.delay=-0.001"], "levitation.delay", ">= 0"),
        (
            &["levitation.rate_filter=-1e-3"],
            "levitation.rate_filter",
            ">= 0",
        ),
        (
            &["levitation.integral_gain=-10"],
            "levitation.integral_gain",
            ">= 0",
        ),
        (
            &["levitation.velocity_gain=-10"],
            "levitation.velocity_gain",
            ">= 0",
        ),
        (
            &["levitation.acceleration_gain=-0.1"],
            "levitation.acceleration_gain",
            ">= 0",
        ),
        (
            &[voltage, "levitation.max_voltage=12"],
            "levitation.max_voltage",
            &cannot_hold,
        ),
        (
            &["levitation.coil=\"volts\""],
            "levitation.coil",
            "not a coil model",
        ),
        (
            &[voltage, "levitation.force_law=\"paper\""],
            "levitation.force_law",
            "must be \"nonlinear\"",
        ),
        (
            &[
                "vehicle.magnets[4].levitation.coil=\"voltage\"",
                "vehicle.magnets[4].levitation.resistance=40",
            ],
            "vehicle.magnets[4].levitation.max_voltage",
            "cannot hold magnet 5's",
        ),
        (
            &[
                "vehicle.magnets[4].levitation.current_gain=-1",
                "vehicle.magnets[4].levitation.coil=\"voltage\"",
            ],
            "vehicle.magnets[4].levitation.current_gain",
            "must be a positive",
        ),
        (
            &["vehicle.magnets[4].levitation.gain=1"],
            "vehicle.magnets[4].levitation",
            "unknown field `gain`",
        ),
    ];
    for (sets, key, reason) in cases {
        let o = run(&d, "odu.toml", sets, "out");
        assert_refused(&o, key, reason);
        assert_nothing_written(&d, "out");
    }
}

/// A filter or delay shorter than two steps is warned about with its key (the run still
/// runs); a magnet's own value is named by the magnet's key.
#[test]
fn unresolved_controller_time_constants_are_warned_about() {
    let d = tmp("electrics", "warn");
    let path = scenario_path("odu.toml");
    let o = maglev(
        &[
            "check",
            "--scenario",
            &path,
            "--set",
            "levitation.rate_filter=0.0015",
            "--set",
            "vehicle.magnets[7].levitation.delay=0.0004",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = format!("{}{}", stdout(&o), stderr(&o));
    assert!(text.contains("levitation.rate_filter: the gap-rate filter's time constant (0.0015 s) is shorter than two time steps"), "{text}");
    assert!(
        text.contains("vehicle.magnets[7].levitation.delay: the command's delay (0.0004 s)"),
        "{text}"
    );
}

/// A magnet's own table changes that magnet only: a mixed design with one voltage coil runs and
/// records voltages for every magnet (the ideal ones as R I).
#[test]
fn a_mixed_design_runs_with_one_magnet_of_its_own() {
    let d = tmp("electrics", "mixed");
    let o = run(
        &d,
        "odu.toml",
        &[
            "vehicle.magnets[0].levitation.coil=\"voltage\"",
            "vehicle.magnets[0].levitation.current_gain=500",
            "run.duration=2.0",
        ],
        "m",
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (header, rows) = csv_rows(&d.join("m/timeseries.csv"));
    assert!(header.contains(&"voltage_12".to_string()));
    let last = rows.last().unwrap();
    let (i2, v2): (f64, f64) = (
        last["current_2"].parse().unwrap(),
        last["voltage_2"].parse().unwrap(),
    );
    assert!(
        (v2 - 1.0 * i2).abs() < 1e-9 * i2,
        "an ideal magnet's voltage is R I: {v2} vs {i2}"
    );
}
