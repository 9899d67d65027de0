//! The real `maglev ride` binary on synthetic records: values against closed forms and the
//! project notes (`ride-quality.md`), options, limit curves, messages and exit codes.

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
