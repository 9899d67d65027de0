//! Resource guards of the real binary (issue 16, item 6): a run too large is refused before
//! anything is allocated or written, `check` says so with the figures, a sweep makes such a
//! point an `invalid` row and goes on, the estimates match the real sizes of runs, and a long
//! run streams its rows to disk instead of holding them.

mod common;

use common::{assert_nothing_written, read_json, scenario_path, stderr, stdout, tmp};
use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

/// `maglev args` in `dir`, with `env` set and the limits' variables otherwise removed, under
/// `/usr/bin/time -f %M` when it exists: the output and the peak resident memory (kB).
fn maglev_env(args: &[&str], dir: &Path, env: &[(&str, &str)]) -> (Output, Option<u64>) {
    let timed = Path::new("/usr/bin/time").exists();
    let mut c = if timed {
        let mut c = Command::new("/usr/bin/time");
        c.args(["-f", "peak_kb=%M", env!("CARGO_BIN_EXE_maglev")]);
        c
    } else {
        Command::new(env!("CARGO_BIN_EXE_maglev"))
    };
    c.args(args)
        .current_dir(dir)
        .env_remove("RAYON_NUM_THREADS")
        .env_remove("MAGLEV_MAX_MEMORY")
        .env_remove("MAGLEV_MAX_OUTPUT");
    for (k, v) in env {
        c.env(k, v);
    }
    let o = c.output().expect("run maglev");
    let peak = stderr(&o)
        .lines()
        .filter_map(|l| l.strip_prefix("peak_kb="))
        .next_back()
        .and_then(|v| v.trim().parse().ok());
    (o, peak)
}

fn maglev(args: &[&str], dir: &Path) -> (Output, Option<u64>) {
    maglev_env(args, dir, &[])
}

/// The reproduction: the built-in scenario for 1.99e5 s at 0.2 ms (its time step
/// made 0.2 ms too, as the output interval must be a multiple of it).
const HUGE: [&str; 6] = [
    "--set",
    "run.duration=1.99e5",
    "--set",
    "run.output_interval=0.0002",
    "--set",
    "run.time_step=0.0002",
];

#[test]
fn an_oversized_run_is_refused_before_anything_is_allocated() {
    let d = tmp("res", "refused");
    let started = std::time::Instant::now();
    let mut args = vec!["run", "--quiet", "--out", "huge"];
    args.extend(HUGE);
    let (o, peak) = maglev(&args, &d);
    let took = started.elapsed().as_secs_f64();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    // The keys to change, the figures (rows, columns, bytes) and the limits with their variables.
    for want in [
        "run.duration",
        "run.output_interval",
        "guideway.spans",
        "995,000,001 rows",
        "GiB",
        "MAGLEV_MAX_MEMORY",
        "MAGLEV_MAX_OUTPUT",
    ] {
        assert!(err.contains(want), "{want} missing from: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert_nothing_written(&d, "huge");
    // Refused at once: neither the 32 GB record nor the model was allocated.
    assert!(took < 20.0, "took {took} s");
    if let Some(kb) = peak {
        assert!(kb < 200_000, "peak {kb} kB");
    }
}

#[test]
fn check_reports_the_estimates_and_refuses_the_same() {
    let d = tmp("res", "check");
    let mut args = vec!["check", "--json"];
    args.extend(HUGE);
    let (o, _) = maglev(&args, &d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["valid"], false);
    let p = &v["problems"][0];
    assert!(p["key"].as_str().unwrap().contains("run.output_interval"), "{p}");
    assert!(
        p["reason"].as_str().unwrap().contains("over the memory limit"),
        "{p}"
    );
    // Text form: "invalid" on stderr with the figures.
    let mut args = vec!["check"];
    args.extend(HUGE);
    let (o, _) = maglev(&args, &d);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("invalid scenario") && stderr(&o).contains("GiB"));
    // A valid scenario shows its estimate: the model's rows and columns.
    let (o, _) = maglev(&["check", "--json", "--scenario", &scenario_path("odu.toml")], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["resources"]["rows"], v["output"]["rows"].as_f64().unwrap());
    assert!(
        v["resources"]["memory_bytes"].as_f64().unwrap()
            < v["resources"]["memory_limit_bytes"].as_f64().unwrap()
    );
}

/// The estimates against the real sizes of runs of shipped scenarios: the time series' bytes
/// within the stated tolerances (CSV 25 %, Parquet a factor 2), the rows exact.
#[test]
fn estimates_match_the_sizes_of_real_runs() {
    let d = tmp("res", "sizes");
    for name in ["moving_force", "sprung_mass", "odu"] {
        let sc = scenario_path(&format!("{name}.toml"));
        let (o, _) = maglev(&["check", "--json", "--scenario", &sc], &d);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let est: Value = serde_json::from_str(&stdout(&o)).unwrap();
        let r = &est["resources"];
        let (o, _) = maglev(
            &[
                "run",
                "--quiet",
                "--format",
                "both",
                "--scenario",
                &sc,
                "--out",
                name,
            ],
            &d,
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let size = |f: &str| std::fs::metadata(d.join(name).join(f)).unwrap().len() as f64;
        let csv = size("timeseries.csv");
        let ratio = r["csv_bytes"].as_f64().unwrap() / csv;
        assert!(
            (0.75..1.25).contains(&ratio),
            "{name}: csv estimate / real = {ratio}"
        );
        let ratio = r["parquet_bytes"].as_f64().unwrap() / size("timeseries.parquet");
        assert!(
            (0.5..2.0).contains(&ratio),
            "{name}: parquet estimate / real = {ratio}"
        );
        let total: f64 = std::fs::read_dir(d.join(name))
            .unwrap()
            .map(|e| e.unwrap().metadata().unwrap().len() as f64)
            .sum();
        // The output estimate (both formats) bounds what was written.
        let out = r["output_bytes"].as_f64().unwrap() + r["parquet_bytes"].as_f64().unwrap();
        assert!(out >= total, "{name}: estimate {out} < written {total}");
    }
}

/// The limits are read from the environment: a small output limit refuses a small run, naming
/// the variable; a value that is not a size is an error naming it.
#[test]
fn limits_follow_the_environment() {
    let d = tmp("res", "env");
    let sc = scenario_path("moving_force.toml");
    let args = ["run", "--quiet", "--scenario", &sc, "--out", "mf"];
    let (o, _) = maglev_env(&args, &d, &[("MAGLEV_MAX_OUTPUT", "1MB")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("output limit of 976.6 KiB (MAGLEV_MAX_OUTPUT)"),
        "{}",
        stderr(&o)
    );
    assert_nothing_written(&d, "mf");
    let (o, _) = maglev_env(&args, &d, &[("MAGLEV_MAX_MEMORY", "plenty")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("MAGLEV_MAX_MEMORY=\"plenty\""),
        "{}",
        stderr(&o)
    );
    assert_nothing_written(&d, "mf");
    // Raised above the default, the same run goes ahead.
    let (o, _) = maglev_env(&args, &d, &[("MAGLEV_MAX_OUTPUT", "100GiB")]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// A sweep point too large is an `invalid` row with the reason; the other points run and the
/// sweep completes.
#[test]
fn an_oversized_sweep_point_is_an_invalid_row() {
    let d = tmp("res", "sweep");
    let sc = scenario_path("moving_force.toml");
    let (o, _) = maglev(
        &[
            "sweep",
            "--quiet",
            "--scenario",
            &sc,
            "--set",
            "run.output_interval=0.0002",
            "--vary",
            "run.duration=0.4,1.99e5",
            "--out",
            "sw",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(d.join("sw/sweep.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let rows: Vec<Vec<String>> = lines.map(|l| l.split(',').map(String::from).collect()).collect();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0][col("status")], "ok");
    assert_eq!(rows[1][col("status")], "invalid");
    let reason = text.lines().nth(2).unwrap();
    assert!(
        reason.contains("run.duration") && reason.contains("memory limit"),
        "{reason}"
    );
    assert!(read_json(&d.join("sw/sweep.json")).is_object());
}

/// A long run streams: its record would hold 1,000,001 rows x 34 columns x 8 bytes = 272 MB,
/// the process peaks far below (the model, the ride's 16 MB and the figures' bounded copy),
/// and the CSV holds every row.
#[test]
fn a_long_run_streams_its_rows_to_disk() {
    let d = tmp("res", "stream");
    let sc = scenario_path("moving_force.toml");
    let (o, peak) = maglev(
        &[
            "run",
            "--quiet",
            "--scenario",
            &sc,
            "--set",
            "guideway.spans=[27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0, 27.0]",
            "--set",
            "run.duration=200",
            "--set",
            "run.output_interval=0.0002",
            "--out",
            "long",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let f = std::io::BufReader::new(std::fs::File::open(d.join("long/timeseries.csv")).unwrap());
    let lines = std::io::BufRead::lines(f).count();
    assert_eq!(lines, 1_000_002);
    let Some(kb) = peak else {
        eprintln!("/usr/bin/time not found: peak memory not measured");
        return;
    };
    let record_kb = 1_000_001 * 34 * 8 / 1024;
    assert!(
        kb < record_kb / 3,
        "peak {kb} kB against a record of {record_kb} kB"
    );
}

/// A 1000-span simply supported route: the deflection figure is an envelope (two lines, not
/// 1000), the report's span table summarises, report.html stays under 2 MB, and the run is
/// bounded in time and memory; summary.json still has every span.
#[test]
fn a_thousand_spans_give_a_summarising_report() {
    let d = tmp("res", "spans");
    let sc = scenario_path("moving_force.toml");
    let started = std::time::Instant::now();
    let (o, peak) = maglev(
        &[
            "run",
            "--quiet",
            "--scenario",
            &sc,
            "--set",
            "guideway.spans=[{ count = 1000, length = 27.0 }]",
            "--set",
            "run.duration=1.0",
            "--out",
            "route",
        ],
        &d,
    );
    let took = started.elapsed().as_secs_f64();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = d.join("route");
    let report = std::fs::metadata(out.join("report.html")).unwrap().len();
    assert!(report < 2_000_000, "report.html {report} B");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        html.contains("1000 spans: shown are the first, the last"),
        "no summary note"
    );
    // The table: first, last and at most 3 x 5 worst spans, not 1000 rows.
    let rows = html.matches("<tr><td>").count();
    assert!(rows < 40, "{rows} table rows");
    assert!(html.contains("27 (all equal)"));
    let svg = std::fs::read_to_string(out.join("fig13_deflection.svg")).unwrap();
    assert!(svg.contains("Mid-span deflection envelope, 1000 spans"));
    assert!(svg.len() < 500_000, "fig13 {} B", svg.len());
    let summary = read_json(&out.join("summary.json"));
    assert_eq!(summary["spans"].as_array().unwrap().len(), 1000);
    // Stdout's span table summarises too.
    assert!(stdout(&o).lines().count() < 60, "{}", stdout(&o));
    assert!(took < 120.0, "took {took} s");
    if let Some(kb) = peak {
        assert!(kb < 500_000, "peak {kb} kB");
    }
}
