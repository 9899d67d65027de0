//! The real `maglev ride` binary on synthetic records: values against closed forms and the
//! `docs/ride-quality.md`, options, limit curves, messages and exit codes.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Output;

use serde_json::Value;

mod common;

use common::{maglev, stderr, tmp};

/// Standard gravity (m/s^2), as in the notes §7.2.
const G: f64 = 9.80665;

fn json(o: &Output) -> Value {
    assert_eq!(o.status.code(), Some(0), "{}", stderr(o));
    serde_json::from_slice(&o.stdout).expect("stdout is JSON")
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` is not a number in {v}"))
}

/// Writes `a sin(2 pi f t)` sampled at `fs` for `seconds`, with a `time` column unless
/// `with_time` is false.
fn sine_csv(dir: &Path, name: &str, a: f64, f: f64, fs: f64, seconds: f64, with_time: bool) -> PathBuf {
    let n = (seconds * fs).round() as usize;
    let mut s = String::from(if with_time { "time,a\n" } else { "a\n" });
    for i in 0..n {
        let t = i as f64 / fs;
        let v = a * (2.0 * PI * f * t).sin();
        if with_time {
            writeln!(s, "{t},{v}").unwrap();
        } else {
            writeln!(s, "{v}").unwrap();
        }
    }
    let p = dir.join(name);
    std::fs::write(&p, s).unwrap();
    p
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    std::fs::write(dir.join(name), text).unwrap();
    name.to_string()
}

/// A 1 m/s^2 vertical sine at 5 Hz (20 s at 500 Hz, 100 whole periods):
/// RMS = 1/sqrt(2); peak 1 m/s^2 (above 0.05 g); Sperling Wz = 3.74 (notes §4.1, §7.7);
/// ISO 2631-1 a_w = Wk(5 Hz) / sqrt(2) with Wk(5 Hz) = 1.039 from the standard's Table 3
/// (notes §3.3); the PSD peaks at 5 Hz and integrates to the variance 0.5 (m/s^2)^2
/// (Parseval, notes §7.2).
#[test]
fn sine_5hz_values() {
    let d = tmp("ride", "sine");
    sine_csv(&d, "sine.csv", 1.0, 5.0, 500.0, 20.0, true);
    let v = json(&maglev(&["ride", "sine.csv", "--column", "a", "--json"], &d));

    assert!(
        (num(&v, "rms_accel") - 0.5f64.sqrt()).abs() < 1e-4,
        "{}",
        v["rms_accel"]
    );
    assert!((num(&v, "max_abs_accel") - 1.0).abs() < 1e-9);
    assert!(
        (num(&v, "sperling_vertical") - 3.74).abs() < 0.01,
        "{}",
        v["sperling_vertical"]
    );
    let aw = 1.039 / 2f64.sqrt();
    assert!(
        (num(&v, "weighted_rms_wk") / aw - 1.0).abs() < 0.03,
        "{}",
        v["weighted_rms_wk"]
    );
    assert_eq!(
        v["iso_comfort"], "fairly uncomfortable",
        "0.63 < a_w < 0.8 (ISO 2631-1 Annex C)"
    );
    assert_eq!(
        v["sperling_comfort"], "extremely irregular, unpleasant; prolonged exposure intolerable",
        "3.5 <= Wz < 4 on the notes' §4.2 scale"
    );
    assert!((num(&v, "sample_rate_hz") - 500.0).abs() < 1e-6);
    assert_eq!(v["samples"], 10_000);

    let f: Vec<f64> = serde_json::from_value(v["psd_frequency_hz"].clone()).unwrap();
    let g: Vec<f64> = serde_json::from_value(v["psd_g2_per_hz"].clone()).unwrap();
    assert_eq!(f.len(), g.len());
    let peak = (0..g.len()).max_by(|&i, &j| g[i].total_cmp(&g[j])).unwrap();
    assert!((f[peak] - 5.0).abs() < 1e-9, "peak at {} Hz", f[peak]);
    let df = f[1] - f[0];
    assert!((df - num(&v, "resolution_hz")).abs() < 1e-12);
    let power_m2 = g.iter().sum::<f64>() * df * G * G;
    assert!((power_m2 / 0.5 - 1.0).abs() < 0.01, "Parseval: {power_m2}");

    // Verdicts: 1 m/s^2 > 0.05 g = 0.4903 m/s^2; no PSD curve; no UTACV.
    assert_eq!(v["verdicts"]["peak_0_05g"], false);
    assert!(v["verdicts"]["psd_criteria"].is_null());
    assert_eq!(v["verdicts"]["all_pass"], false);
    assert!((num(&v, "peak_ratio") - 1.0 / (0.05 * G)).abs() < 1e-9);
    assert_eq!(v["utacv_supplied"], false);
    assert!(v["utacv_note"]
        .as_str()
        .unwrap()
        .contains("No UTACV curve was supplied"));
    // Default Welch options for a 20 s record: 8 s Hann segments, 50 % overlap.
    assert_eq!(v["window"], "hann");
    assert_eq!(v["segment_length"], 4000);
    assert!((num(&v, "overlap") - 0.5).abs() < 1e-12);
    assert_eq!(v["segments"], 4);
}

/// `--rate` on a file without a time column gives the same results as the time column.
#[test]
fn rate_equals_time_column() {
    let d = tmp("ride", "rate");
    sine_csv(&d, "t.csv", 0.3, 3.0, 250.0, 6.0, true);
    sine_csv(&d, "r.csv", 0.3, 3.0, 250.0, 6.0, false);
    let a = json(&maglev(&["ride", "t.csv", "--column", "a", "--json"], &d));
    let b = json(&maglev(
        &["ride", "r.csv", "--column", "a", "--rate", "250", "--json"],
        &d,
    ));
    assert_eq!(a["rate_source"], "time column");
    assert_eq!(b["rate_source"], "--rate 250 Hz");
    let (Value::Object(a), Value::Object(b)) = (a, b) else {
        panic!("objects expected")
    };
    for (k, va) in &a {
        if k == "file" || k == "rate_source" {
            continue;
        }
        let vb = &b[k];
        match (va.as_f64(), vb.as_f64()) {
            (Some(x), Some(y)) => assert!((x - y).abs() <= 1e-9 * x.abs().max(1e-12), "{k}: {x} vs {y}"),
            _ if va.is_array() && va.get(0).is_some_and(Value::is_f64) => {
                let xs: Vec<f64> = serde_json::from_value(va.clone()).unwrap();
                let ys: Vec<f64> = serde_json::from_value(vb.clone()).unwrap();
                assert_eq!(xs.len(), ys.len(), "{k}");
                for (x, y) in xs.iter().zip(&ys) {
                    assert!((x - y).abs() <= 1e-9 * x.abs().max(1e-20), "{k}: {x} vs {y}");
                }
            }
            _ => assert_eq!(va, vb, "{k}"),
        }
    }
}

/// Text output names the values, the conventions and the missing UTACV curve.
#[test]
fn text_output() {
    let d = tmp("ride", "text");
    sine_csv(&d, "sine.csv", 1.0, 5.0, 500.0, 20.0, true);
    let o = maglev(&["ride", "sine.csv", "--column", "a"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s = String::from_utf8_lossy(&o.stdout);
    for needle in [
        "Sperling Wz = 3.74",
        "EXCEEDS the 0.05 g limit",
        "RMS = 0.7071 m/s2",
        "Wk (ISO 2631-1, vertical)",
        "factor-2 convention",
        "hann window, segment 4000 samples (8.000 s), overlap 0.500, 4 segments",
        "No UTACV curve was supplied",
    ] {
        assert!(s.contains(needle), "missing `{needle}` in\n{s}");
    }
}

/// Welch options are used and reported; `--axis lateral` switches to Wd and B_y.
#[test]
fn options_and_lateral_axis() {
    let d = tmp("ride", "opts");
    sine_csv(&d, "sine.csv", 1.0, 5.0, 500.0, 20.0, true);
    let v = json(&maglev(
        &[
            "ride",
            "sine.csv",
            "--column",
            "a",
            "--json",
            "--window",
            "hamming",
            "--segment",
            "4",
            "--overlap",
            "0.25",
        ],
        &d,
    ));
    assert_eq!(v["window"], "hamming");
    assert_eq!(v["segment_length"], 2000);
    assert!((num(&v, "segment_s") - 4.0).abs() < 1e-12);
    assert!((num(&v, "overlap") - 0.25).abs() < 1e-12);
    // Segments start every 1500 samples: floor((10000 - 2000) / 1500) + 1.
    assert_eq!(v["segments"], 6);
    assert!((num(&v, "resolution_hz") - 0.25).abs() < 1e-12);

    let v = json(&maglev(
        &["ride", "sine.csv", "--column", "a", "--json", "--axis", "lateral"],
        &d,
    ));
    assert_eq!(v["axis"], "lateral");
    assert!(v.get("weighted_rms_wk").is_none() && v.get("sperling_vertical").is_none());
    // Wd(5 Hz) = 0.409 (ISO 2631-1 Table 3, notes §3.3).
    let aw = 0.409 / 2f64.sqrt();
    assert!(
        (num(&v, "weighted_rms_wd") / aw - 1.0).abs() < 0.03,
        "{}",
        v["weighted_rms_wd"]
    );
    // B_y = 1.25 B_z and Wz ~ B^0.3: lateral Wz = 1.25^0.3 x vertical (notes §4.1).
    let wz = num(&v, "sperling_lateral");
    assert!((wz / (3.741 * 1.25f64.powf(0.3)) - 1.0).abs() < 0.005, "{wz}");
}

/// Limit curves: the Hann-window peak of an on-bin sine is (A^2/2) / (1.5 df) in g^2/Hz
/// (equivalent noise bandwidth 1.5 bins), so the worst ratio is known in closed form; a
/// sloped curve is interpolated log-log. `--fail-on-criterion` turns a failure into exit 3.
#[test]
fn criteria_ratios_and_exit_code() {
    let d = tmp("ride", "crit");
    // 0.1 m/s^2 keeps the peak within 0.05 g, so only the PSD curve decides.
    sine_csv(&d, "sine.csv", 0.1, 5.0, 500.0, 20.0, true);
    let df = 0.125;
    let peak_g2 = (0.1 / G).powi(2) / 2.0 / (1.5 * df);
    write(
        &d,
        "high.csv",
        "# name: flat high\nfrequency_hz,limit_g2_per_hz\n1,1e-3\n20,1e-3\n",
    );
    write(&d, "low.csv", "frequency_hz,limit_g2_per_hz\n1,1e-4\n20,1e-4\n");
    // Slope +1 in log-log: G_lim(5 Hz) = 1e-4 * 5.
    write(
        &d,
        "sloped.csv",
        "# name: sloped\nfrequency_hz,limit_g2_per_hz\n1,1e-4\n25,2.5e-3\n",
    );
    let v = json(&maglev(
        &[
            "ride",
            "sine.csv",
            "--column",
            "a",
            "--json",
            "--criterion",
            "high.csv",
            "--criterion",
            "low.csv",
            "--criterion",
            "sloped.csv",
        ],
        &d,
    ));
    let c = v["criteria"].as_array().unwrap();
    assert_eq!(c.len(), 3);
    assert_eq!(c[0]["name"], "flat high");
    assert_eq!(c[1]["name"], "low", "name from the file stem");
    for (crit, limit, pass) in [(&c[0], 1e-3, true), (&c[1], 1e-4, false), (&c[2], 5e-4, true)] {
        let r = num(crit, "worst_ratio");
        assert!(
            (r / (peak_g2 / limit) - 1.0).abs() < 0.01,
            "{}: {r}",
            crit["name"]
        );
        assert!((num(crit, "worst_frequency_hz") - 5.0).abs() < 1e-9);
        assert_eq!(crit["pass"], pass);
        // Bins from 1 Hz to the last vertex, 0.125 Hz apart.
        let top = num(crit, "f_max_hz");
        assert_eq!(crit["bins_compared"], ((top - 1.0) / df).round() as u64 + 1);
    }
    assert_eq!(v["verdicts"]["peak_0_05g"], true);
    assert_eq!(v["verdicts"]["psd_criteria"], false);
    assert_eq!(v["verdicts"]["all_pass"], false);

    let args = ["ride", "sine.csv", "--column", "a", "--criterion"];
    let code = |curve: &str, fail: bool| {
        let mut a: Vec<&str> = args.to_vec();
        a.push(curve);
        if fail {
            a.push("--fail-on-criterion");
        }
        maglev(&a, &d).status.code()
    };
    assert_eq!(code("low.csv", true), Some(3));
    assert_eq!(
        code("low.csv", false),
        Some(0),
        "without the flag a failed criterion is only reported"
    );
    assert_eq!(code("high.csv", true), Some(0));
    // The 0.05 g peak counts as a criterion too.
    sine_csv(&d, "big.csv", 1.0, 5.0, 500.0, 20.0, true);
    let o = maglev(&["ride", "big.csv", "--column", "a", "--fail-on-criterion"], &d);
    assert_eq!(o.status.code(), Some(3));
}

/// A curve named UTACV is recognised; the "not supplied" note disappears.
#[test]
fn utacv_named_curve() {
    let d = tmp("ride", "utacv");
    sine_csv(&d, "sine.csv", 0.1, 5.0, 500.0, 20.0, true);
    write(
        &d,
        "u.csv",
        "# name: UTACV (digitised by the user)\nfrequency_hz,limit_g2_per_hz\n1,1\n20,1\n",
    );
    let v = json(&maglev(
        &[
            "ride",
            "sine.csv",
            "--column",
            "a",
            "--json",
            "--criterion",
            "u.csv",
        ],
        &d,
    ));
    assert_eq!(v["utacv_supplied"], true);
    assert!(v.get("utacv_note").is_none());
}

fn bad(dir: &Path, args: &[&str], needle: &str) {
    let o = maglev(args, dir);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
    assert!(e.contains(needle), "{args:?}: expected `{needle}` in\n{e}");
    assert!(!e.contains("panicked"), "{e}");
}

/// Every bad input: a message naming file, line and column, exit 2, no panic.
#[test]
fn bad_input_messages() {
    let d = tmp("ride", "bad");
    let r = |f: &str| ["ride", f, "--column", "a"].map(String::from);
    let run = |f: &str, extra: &[&str], needle: &str| {
        let mut a: Vec<String> = r(f).to_vec();
        a.extend(extra.iter().map(|s| s.to_string()));
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        bad(&d, &a, needle);
    };
    write(&d, "one.csv", "time,a\n0,1\n");
    run(
        "one.csv",
        &[],
        "one.csv: column a has 1 sample; at least 2 are needed",
    );
    write(&d, "empty.csv", "");
    run("empty.csv", &[], "empty.csv: empty file");
    write(&d, "back.csv", "time,a\n0,1\n0.1,1\n0.2,1\n0.15,1\n");
    run(
        "back.csv",
        &[],
        "back.csv:5: column time (column 1): time 0.15 s is not after the previous sample's 0.2 s",
    );
    write(&d, "uneven.csv", "time,a\n0,1\n0.1,1\n0.2,1\n0.35,1\n0.4,1\n");
    run(
        "uneven.csv",
        &[],
        "uneven.csv:5: column time (column 1): time 0.35 s is not evenly spaced",
    );
    write(&d, "nan.csv", "# comment\ntime,a\n0,1\n0.1,NaN\n0.2,1\n");
    run(
        "nan.csv",
        &[],
        "nan.csv:4: column a (column 2): `NaN` is not finite",
    );
    write(&d, "text.csv", "time,a\n0,1\n0.1,abc\n");
    run(
        "text.csv",
        &[],
        "text.csv:3: column a (column 2): `abc` is not a number",
    );
    write(&d, "ragged.csv", "time,a\n0,1\n0.1,1,7\n");
    run("ragged.csv", &[], "ragged.csv:3: 3 fields, but the header has 2");
    write(&d, "other.csv", "time,b\n0,1\n0.1,1\n");
    run(
        "other.csv",
        &[],
        "other.csv: no column `a`; the columns are: time, b",
    );
    write(&d, "notime.csv", "a\n1\n2\n");
    run("notime.csv", &[], "notime.csv: no `time` column; pass --rate HZ");
    run("missing.csv", &[], "cannot read missing.csv");
    run(
        "notime.csv",
        &["--rate", "0"],
        "--rate must be a positive number of Hz, got 0",
    );
    write(&d, "ok.csv", "time,a\n0,1\n0.1,2\n0.2,1\n0.3,0\n");
    run(
        "ok.csv",
        &["--overlap", "1"],
        "--overlap must be a fraction in [0, 1), got 1",
    );
    run(
        "ok.csv",
        &["--segment", "-1"],
        "--segment must be a positive number of seconds, got -1",
    );
    run(
        "ok.csv",
        &["--segment", "10"],
        "--segment = 10 s (100 samples) is longer than the record (4 samples",
    );
    // A record too coarse for the analysis bands (0.5 Hz sampling: bins at 0 and 0.25 Hz).
    write(&d, "coarse.csv", "time,a\n0,1\n2,2\n4,1\n6,0\n");
    run(
        "coarse.csv",
        &[],
        "coarse.csv: column a: no PSD bin lies in [0.5, 80] Hz",
    );

    let h = "frequency_hz,limit_g2_per_hz\n";
    write(&d, "unsorted.csv", &format!("# name: u\n{h}1,1\n10,1\n5,1\n"));
    run("ok.csv", &["--criterion", "unsorted.csv"], "unsorted.csv:5: column frequency_hz: limit curve 'u': vertex 2 frequency 5 Hz is not above vertex 1's 10 Hz");
    write(&d, "negf.csv", &format!("{h}-1,1\n10,1\n"));
    run(
        "ok.csv",
        &["--criterion", "negf.csv"],
        "negf.csv:2: column frequency_hz:",
    );
    write(&d, "zerol.csv", &format!("{h}1,1\n10,0\n"));
    run(
        "ok.csv",
        &["--criterion", "zerol.csv"],
        "zerol.csv:3: column limit_g2_per_hz:",
    );
    write(&d, "header.csv", "f,g\n1,1\n");
    run(
        "ok.csv",
        &["--criterion", "header.csv"],
        "header.csv:1: expected the header `frequency_hz,limit_g2_per_hz`",
    );
    write(&d, "word.csv", &format!("{h}1,1\n2,lots\n"));
    run(
        "ok.csv",
        &["--criterion", "word.csv"],
        "word.csv:3: column limit_g2_per_hz: `lots` is not a number",
    );
}

/// Runs `maglev` like [`maglev`] but kills it and fails the test if it has not finished
/// within `seconds`, so that a regression to unbounded reading cannot hang the test run.
fn maglev_within(args: &[&str], dir: &Path, seconds: f64) -> Output {
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    let mut child = Command::new(env!("CARGO_BIN_EXE_maglev"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run maglev");
    let start = Instant::now();
    while child.try_wait().expect("wait for maglev").is_none() {
        if start.elapsed() > Duration::from_secs_f64(seconds) {
            child.kill().ok();
            child.wait().ok();
            panic!("{args:?} still running after {seconds} s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("maglev output")
}

/// Endless input (`/dev/zero`) as a scenario, a record, a criterion file and a scenario's
/// `ride.criteria[].file` fails within seconds with exit 2 and a message naming the file and
/// the limit (16 MiB for scenario and criterion files, 1 MiB for a record's row).
#[test]
fn endless_inputs_fail_fast() {
    let d = tmp("ride", "devzero");
    sine_csv(&d, "ok.csv", 0.1, 5.0, 500.0, 4.0, true);
    let scenario = std::fs::read_to_string(common::scenario_path("moving_force.toml")).unwrap();
    write(
        &d,
        "with_zero.toml",
        &format!("{scenario}\n[[ride.criteria]]\nfile = \"/dev/zero\"\n"),
    );
    let cases: [(&[&str], &str); 5] = [
        (
            &["check", "--scenario", "/dev/zero"],
            "cannot read scenario /dev/zero: larger than the 16 MiB limit",
        ),
        (
            &["run", "--scenario", "/dev/zero", "--out", "out"],
            "cannot read scenario /dev/zero: larger than the 16 MiB limit",
        ),
        (
            &["ride", "/dev/zero", "--column", "az"],
            "/dev/zero:1: no complete row within 1 MiB",
        ),
        (
            &["ride", "ok.csv", "--column", "a", "--criterion", "/dev/zero"],
            "cannot read criterion file /dev/zero: larger than the 16 MiB limit",
        ),
        (
            &["check", "--scenario", "with_zero.toml"],
            "ride.criteria[0].file: cannot read criterion file /dev/zero: larger than the 16 MiB limit",
        ),
    ];
    for (args, needle) in cases {
        let o = maglev_within(args, &d, 10.0);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(needle), "{args:?}: expected `{needle}` in\n{e}");
    }
    assert!(!d.join("out").exists(), "nothing written for a refused scenario");
}

/// A regular scenario file over the limit is refused with its size; one just under it is
/// read (and then judged as TOML).
#[test]
fn oversized_scenario_names_its_size() {
    let d = tmp("ride", "bigscenario");
    let limit = 16 * 1024 * 1024;
    let comment = |bytes: usize| format!("#{}\n", "x".repeat(bytes - 2));
    write(&d, "big.toml", &comment(limit + 1));
    let o = maglev_within(&["check", "--scenario", "big.toml"], &d, 20.0);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("cannot read scenario big.toml: larger than the 16 MiB limit of scenarios (it has 16777217 bytes)"),
        "{e}"
    );
    write(&d, "edge.toml", &comment(limit));
    let o = maglev_within(&["check", "--scenario", "edge.toml"], &d, 20.0);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(!e.contains("limit") && e.contains("guideway.spans"), "{e}");
}

/// The line of an uneven step is that of the offending row, counting the header, comment
/// and blank lines, even when the glitch is at the end (where it moves the mean step).
#[test]
fn uneven_step_names_its_line() {
    let d = tmp("ride", "uneven");
    write(
        &d,
        "late.csv",
        "# measured\ntime,a\n0,1\n0.1,1\n\n# gap\n0.2,1\n0.3,1\n0.5,1\n",
    );
    bad(
        &d,
        &["ride", "late.csv", "--column", "a"],
        "late.csv:9: column time (column 1): time 0.5 s is not evenly spaced: step 0.2 s differs from the median step 0.1 s",
    );
    write(&d, "early.csv", "time,a\n0,1\n0.3,1\n0.4,1\n0.5,1\n0.6,1\n");
    bad(
        &d,
        &["ride", "early.csv", "--column", "a"],
        "early.csv:3: column time (column 1): time 0.3 s is not evenly spaced",
    );
}

/// A column read by `maglev ride` that the header names twice is refused with both
/// positions; a duplicate the command does not read is harmless, and so is a second `time`
/// column when `--rate` is given (the time column is then ignored).
#[test]
fn duplicate_columns_are_refused() {
    let d = tmp("ride", "dup");
    write(
        &d,
        "dup.csv",
        "time,a,b,a\n0,1,2,3\n0.1,1,2,3\n0.2,1,2,3\n0.3,1,2,3\n",
    );
    bad(
        &d,
        &["ride", "dup.csv", "--column", "a"],
        "dup.csv: the header names column `a` 2 times (columns 2 and 4)",
    );
    write(&d, "three.csv", "a,a,a\n1,2,3\n1,2,3\n");
    bad(
        &d,
        &["ride", "three.csv", "--column", "a", "--rate", "10"],
        "three.csv: the header names column `a` 3 times (columns 1, 2 and 3)",
    );
    let v = json(&maglev(&["ride", "dup.csv", "--column", "b", "--json"], &d));
    assert_eq!(num(&v, "max_abs_accel"), 2.0);
    write(&d, "time2.csv", "time,a,time\n0,1,0\n0.1,2,0\n0.2,1,0\n0.3,2,0\n");
    bad(
        &d,
        &["ride", "time2.csv", "--column", "a"],
        "time2.csv: the header names column `time` 2 times (columns 1 and 3)",
    );
    let v = json(&maglev(
        &["ride", "time2.csv", "--column", "a", "--rate", "10", "--json"],
        &d,
    ));
    assert_eq!(v["samples"], 4);
}

/// A record whose mean is within 10 % of +-g gets a gravity hint (text and JSON `hints`);
/// a dynamic record does not.
#[test]
fn gravity_left_in_gets_a_hint() {
    let d = tmp("ride", "gravity");
    let offset_sine = |name: &str, mean: f64| {
        let mut s = String::from("time,az\n");
        for i in 0..5000 {
            let t = i as f64 / 500.0;
            writeln!(s, "{t},{}", mean + 0.1 * (2.0 * PI * 5.0 * t).sin()).unwrap();
        }
        write(&d, name, &s);
    };
    offset_sine("up.csv", 9.81);
    offset_sine("down.csv", -9.0);
    offset_sine("dynamic.csv", 0.0);
    offset_sine("half.csv", 5.0);
    for (file, hint) in [
        ("up.csv", Some("9.81")),
        ("down.csv", Some("-9.00")),
        ("dynamic.csv", None),
        ("half.csv", None),
    ] {
        let v = json(&maglev(&["ride", file, "--column", "az", "--json"], &d));
        let hints = v["hints"].as_array().expect("hints array");
        let o = maglev(&["ride", file, "--column", "az"], &d);
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        match hint {
            Some(mean) => {
                let want = format!("the record's mean is {mean} m/s2: gravity may be left in");
                assert_eq!(hints.len(), 1, "{file}: {hints:?}");
                assert!(hints[0].as_str().unwrap().starts_with(&want), "{file}: {hints:?}");
                assert!(text.contains(&format!("hint: {want}")), "{file}: {text}");
            }
            None => {
                assert!(hints.is_empty(), "{file}: {hints:?}");
                assert!(!text.contains("hint:"), "{file}: {text}");
            }
        }
    }
}

/// Samples of +-1e308 (the user's report: RMS inf but a_w 0 "not uncomfortable"): every
/// measure is a finite number scaled as the record (a_w and RMS by 1e308 against the same
/// record at +-1), the verdicts are the uncomfortable ones and no printed number runs to
/// hundreds of digits.
#[test]
fn huge_samples_are_not_comfortable() {
    let d = tmp("ride", "huge");
    let record = |scale: f64| {
        let mut s = String::from("a\n");
        let mut x: u64 = 0x2545_F491_4F6C_DD1D;
        for _ in 0..10_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            writeln!(s, "{}", if x & 1 == 0 { scale } else { -scale }).unwrap();
        }
        s
    };
    write(&d, "huge.csv", &record(1e308));
    write(&d, "unit.csv", &record(1.0));
    let args = |f: &'static str| ["ride", f, "--column", "a", "--rate", "500", "--json"];
    let huge = json(&maglev(&args("huge.csv"), &d));
    let unit = json(&maglev(&args("unit.csv"), &d));
    for key in ["rms_accel", "weighted_rms_wk", "max_abs_accel", "mean_accel"] {
        let (h, u) = (num(&huge, key), num(&unit, key));
        assert!(
            (h / 1e308 - u).abs() <= 1e-9 * num(&unit, "rms_accel"),
            "{key}: {h:e} vs {u:e}"
        );
    }
    // Wz ~ (power)^0.15 and power ~ scale^2.
    let wz = num(&huge, "sperling_vertical") / num(&unit, "sperling_vertical");
    assert!((wz / 1e308f64.powf(0.3) - 1.0).abs() < 1e-9, "{wz:e}");
    assert_eq!(huge["iso_comfort"], "extremely uncomfortable");
    assert_eq!(
        huge["sperling_comfort"],
        "extremely unpleasant; prolonged exposure harmful"
    );
    assert_eq!(huge["verdicts"]["all_pass"], false);

    let o = maglev(&["ride", "huge.csv", "--column", "a", "--rate", "500"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        text.contains("a_w = ") && text.contains("extremely uncomfortable"),
        "{text}"
    );
    assert!(!text.contains("not uncomfortable"), "{text}");
    assert!(text.contains("RMS = 1e308 m/s2"), "{text}");
    assert_no_long_numbers(&text);
}

/// No run of more than 20 digits in `text`.
fn assert_no_long_numbers(text: &str) {
    let longest = text
        .split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0);
    assert!(longest <= 20, "a {longest}-digit number in\n{text}");
}

/// Numbers in messages are compact: `--rate 1e308` and friends give short messages.
#[test]
fn messages_have_compact_numbers() {
    let d = tmp("ride", "compact");
    sine_csv(&d, "ok.csv", 0.1, 5.0, 500.0, 4.0, false);
    for (extra, needle) in [
        (
            &["--rate", "1e308"][..],
            // 1333-sample segments (2000 samples, 2 segments): bins 1e308 / 1333 Hz apart,
            // the last at 666 of them.
            "no PSD bin lies in [0.5, 80] Hz (bin spacing 7.50188e304 Hz, last bin 4.99625e307 Hz)",
        ),
        (&["--rate", "500", "--overlap", "1e300"], "got 1e300"),
        (
            &["--rate", "500", "--segment", "1e300"],
            "--segment = 1e300 s (5e302 samples) is longer than the record (2000 samples, 4.0000 s)",
        ),
        (
            &["--rate=-1e-300"],
            "--rate must be a positive number of Hz, got -1e-300",
        ),
    ] {
        let mut args = vec!["ride", "ok.csv", "--column", "a"];
        args.extend_from_slice(extra);
        bad(&d, &args, needle);
        assert_no_long_numbers(&stderr(&maglev(&args, &d)));
    }
    write(
        &d,
        "steps.csv",
        "time,a\n0,1\n0.1,1\n0.2,1\n0.30000000000000004,1\n0.45,1\n",
    );
    bad(
        &d,
        &["ride", "steps.csv", "--column", "a"],
        "steps.csv:6: column time (column 1): time 0.45 s is not evenly spaced: step 0.15 s differs from the median step 0.1 s",
    );
}

/// The README's Welch examples: default segments of 8 s, shortened to leave two segments
/// (a 4 s crossing at 500 Hz gets 1333 samples, 2.67 s), and long records averaged over more
/// 8 s segments (60 s at 1 kHz: 8000 samples, 14 segments, 0.125 Hz).
#[test]
fn default_segment_follows_the_readme() {
    let d = tmp("ride", "segment");
    for (fs, seconds, length, segments) in [(500.0, 4.0, 1333, 2), (1000.0, 60.0, 8000, 14)] {
        sine_csv(&d, "r.csv", 0.1, 5.0, fs, seconds, false);
        let rate = fs.to_string();
        let v = json(&maglev(
            &["ride", "r.csv", "--column", "a", "--rate", &rate, "--json"],
            &d,
        ));
        assert_eq!(v["segment_length"], length, "{seconds} s at {fs} Hz");
        assert_eq!(v["segments"], segments, "{seconds} s at {fs} Hz");
        let segment_s = num(&v, "segment_s");
        assert!((segment_s - (length as f64 / fs)).abs() < 1e-12 && segment_s <= 8.0);
    }
}
