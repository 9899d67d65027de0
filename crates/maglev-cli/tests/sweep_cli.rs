//! `maglev sweep` and `maglev sweep merge` through the real binary: tables, shards, thread
//! count, the Fryba DAF curve, and bad input. Fast scenarios only (a moving force on one span).

use serde_json::Value;
use std::collections::HashMap;
use std::path::Path;
use std::process::Output;

mod common;

use common::{maglev, read_json, scenario_path, stderr, tmp};

fn ok(o: &Output) {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(o));
}

/// A CSV table as header and rows (test-side parser: quoted fields, no line breaks in fields).
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().map(|line| {
        let mut fields = Vec::new();
        let mut f = String::new();
        let mut quoted = false;
        let mut chars = line.chars().peekable();
        while let Some(c) = chars.next() {
            match (quoted, c) {
                (true, '"') if chars.peek() == Some(&'"') => {
                    chars.next();
                    f.push('"');
                }
                (true, '"') => quoted = false,
                (false, '"') => quoted = true,
                (false, ',') => fields.push(std::mem::take(&mut f)),
                _ => f.push(c),
            }
        }
        fields.push(f);
        fields
    });
    let header = lines.next().unwrap();
    let rows: Vec<Vec<String>> = lines.collect();
    assert!(rows.iter().all(|r| r.len() == header.len()));
    (header, rows)
}

fn row_map(header: &[String], row: &[String]) -> HashMap<String, String> {
    header.iter().cloned().zip(row.iter().cloned()).collect()
}

/// Nothing but `expected` in `dir`: no partial folder, no half-written output.
fn only(dir: &Path, expected: &[&str]) {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut want: Vec<String> = expected.iter().map(|s| s.to_string()).collect();
    want.sort();
    assert_eq!(names, want, "folder {}", dir.display());
}

/// Every leaf of summary.json under the documented column name (objects joined by `.`, arrays
/// numbered from 1, arrays of strings joined by "; "), computed here independently.
fn leaves(v: &Value, name: &str, out: &mut Vec<(String, Value)>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let n = if name.is_empty() {
                    k.clone()
                } else {
                    format!("{name}.{k}")
                };
                leaves(x, &n, out);
            }
        }
        Value::Array(a) if !a.is_empty() && a.iter().all(Value::is_string) => {
            let s: Vec<&str> = a.iter().map(|x| x.as_str().unwrap()).collect();
            out.push((name.to_string(), Value::String(s.join("; "))));
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                leaves(x, &format!("{name}.{}", i + 1), out);
            }
        }
        _ => out.push((name.to_string(), v.clone())),
    }
}

#[test]
fn one_point_sweep_equals_a_plain_run_number_for_number() {
    let d = tmp("sweep", "one-point");
    // The built-in ODU maglev, shortened: gaps, accelerations and magnets are all tabulated.
    let set = ["--set", "run.duration=0.8"];
    ok(&maglev(&["run", "--quiet", set[0], set[1], "--out", "run"], &d));
    ok(&maglev(
        &[
            "sweep",
            "--quiet",
            set[0],
            set[1],
            "--vary",
            "motion.speed=20.0",
            "--out",
            "sw",
        ],
        &d,
    ));
    let summary = read_json(&d.join("run/summary.json"));
    let (header, rows) = read_csv(&d.join("sw/sweep.csv"));
    assert_eq!(rows.len(), 1);
    let row = row_map(&header, &rows[0]);
    assert_eq!(row["run"], "0");
    assert_eq!(row["motion.speed"], "20.0");
    assert_eq!(row["status"], summary["status"].as_str().unwrap());
    assert_eq!(row["reason"], "");
    let mut all = Vec::new();
    leaves(&summary, "", &mut all);
    let mut compared = 0;
    for (name, v) in &all {
        if name == "status" || name == "failure" {
            continue;
        }
        let cell = row
            .get(name)
            .unwrap_or_else(|| panic!("column {name} missing from sweep.csv"));
        match v {
            Value::Number(n) => {
                let want = n.as_f64().unwrap();
                let got: f64 = cell
                    .parse()
                    .unwrap_or_else(|_| panic!("{name}: `{cell}` is not a number"));
                assert_eq!(got, want, "{name}");
            }
            Value::Bool(b) => assert_eq!(cell, &b.to_string(), "{name}"),
            Value::String(s) => assert_eq!(cell, s, "{name}"),
            Value::Null => assert_eq!(cell, "", "{name}"),
            _ => unreachable!(),
        }
        compared += 1;
    }
    // run, the varied key, status and reason, then exactly the summary's scalars.
    assert_eq!(header.len(), 4 + compared);
    assert!(row.contains_key("max_abs_body_accel") && row.contains_key("magnets.12.bias_current"));
}

/// The small grid of the shard and thread tests: 4 speeds x 2 damping ratios x 2 densities,
/// half of the points invalid (negative density).
const GRID: [&str; 6] = [
    "--vary",
    "motion.speed=60:120:20",
    "--vary",
    "guideway.damping_ratio=0,0.02",
    "--vary",
    "guideway.density=2409,-1",
];

fn small_sweep(d: &Path, out: &str, extra: &[&str]) -> Output {
    let sc = scenario_path("moving_force.toml");
    let mut args = vec![
        "sweep",
        "--quiet",
        "--scenario",
        &sc,
        "--set",
        "run.duration=0.4",
        "--out",
        out,
    ];
    args.extend(GRID);
    args.extend(extra);
    maglev(&args, d)
}

#[test]
fn thread_count_does_not_change_the_table() {
    let d = tmp("sweep", "jobs");
    ok(&small_sweep(&d, "j1", &["--jobs", "1"]));
    ok(&small_sweep(&d, "j2", &["--jobs", "2"]));
    for f in ["sweep.csv", "sweep.json", "sweep.html", "maglev-manifest.json"] {
        let a = std::fs::read(d.join("j1").join(f)).unwrap();
        let b = std::fs::read(d.join("j2").join(f)).unwrap();
        assert!(a == b, "{f} differs between --jobs 1 and --jobs 2");
    }
    // Grid order, first key slowest; invalid points are rows with their reason.
    let (header, rows) = read_csv(&d.join("j1/sweep.csv"));
    assert_eq!(
        header[..6],
        [
            "run",
            "motion.speed",
            "guideway.damping_ratio",
            "guideway.density",
            "status",
            "reason"
        ]
    );
    assert_eq!(rows.len(), 16);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[0], i.to_string());
        let speed = 60 + 20 * (i / 4);
        assert_eq!(r[1], speed.to_string());
        assert_eq!(r[2], ["0", "0.02"][(i / 2) % 2]);
        if i % 2 == 1 {
            assert_eq!(r[3], "-1");
            assert_eq!(r[4], "invalid");
            assert!(
                r[5].contains("guideway.density") && r[5].contains("positive"),
                "{}",
                r[5]
            );
        } else {
            assert_eq!(r[4], "ok", "{}", r[5]);
        }
    }
    let meta = read_json(&d.join("j1/sweep.json"));
    assert_eq!(meta["table"]["invalid"], 8);
    assert_eq!(meta["table"]["ok"], 8);
}

#[test]
fn three_shards_merge_into_the_unsharded_table() {
    let d = tmp("sweep", "shards");
    ok(&small_sweep(&d, "full", &[]));
    for i in 1..=3 {
        ok(&small_sweep(
            &d,
            &format!("s{i}"),
            &["--shard", &format!("{i}/3")],
        ));
        let meta = read_json(&d.join(format!("s{i}/sweep.json")));
        assert_eq!(meta["complete"], false);
        assert_eq!(meta["shard"]["index"], i);
        // Interleaved: shard i holds runs i-1, i-1+3, ...
        let (_, rows) = read_csv(&d.join(format!("s{i}/sweep.csv")));
        let runs: Vec<usize> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
        let want: Vec<usize> = (0..16).filter(|r| r % 3 == i - 1).collect();
        assert_eq!(runs, want);
        // A partial table is not presented as a whole: no plots, no page.
        assert!(!d.join(format!("s{i}/sweep.html")).exists());
    }
    // Inputs in any order.
    ok(&maglev(
        &["sweep", "merge", "--quiet", "s2", "s3", "s1", "--out", "merged"],
        &d,
    ));
    let a = std::fs::read(d.join("full/sweep.csv")).unwrap();
    let b = std::fs::read(d.join("merged/sweep.csv")).unwrap();
    assert!(a == b, "merged sweep.csv differs from the unsharded one");
    let meta = read_json(&d.join("merged/sweep.json"));
    assert_eq!(meta["complete"], true);
    assert_eq!(meta["table"]["runs"], 16);
    let full = read_json(&d.join("full/sweep.json"));
    assert_eq!(meta["study"], full["study"]);
    assert!(d.join("merged/sweep.html").exists());

    // Missing and duplicated runs.
    let o = maglev(&["sweep", "merge", "s1", "s3", "--out", "bad"], &d);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("5 of 16 runs are missing (missing shard 2/3): run 1, 4, 7, 10, 13"),
        "{}",
        stderr(&o)
    );
    let o = maglev(&["sweep", "merge", "s1", "s2", "s3", "s2", "--out", "bad"], &d);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("run 1 is in both s2 and s2"),
        "{}",
        stderr(&o)
    );
    // Another grid, another scenario.
    ok(&small_sweep(
        &d,
        "g2",
        &["--shard", "2/3", "--vary", "motion.hold_time=0"],
    ));
    let o = maglev(&["sweep", "merge", "s1", "g2", "s3", "--out", "bad"], &d);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("s1 and g2 come from different grids"),
        "{}",
        stderr(&o)
    );
    let sc = scenario_path("moving_force.toml");
    let mut args = vec![
        "sweep",
        "--quiet",
        "--scenario",
        &sc,
        "--set",
        "run.duration=0.3",
        "--out",
        "o2",
        "--shard",
        "2/3",
    ];
    args.extend(GRID);
    ok(&maglev(&args, &d));
    let o = maglev(&["sweep", "merge", "s1", "o2", "s3", "--out", "bad"], &d);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("s1 and o2 come from different scenarios"),
        "{}",
        stderr(&o)
    );
    assert!(
        stderr(&o).contains("run.duration=0.4") && stderr(&o).contains("run.duration=0.3"),
        "{}",
        stderr(&o)
    );
    let o = maglev(&["sweep", "merge", "s1", "nowhere", "--out", "bad"], &d);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("nowhere: not a sweep output folder"),
        "{}",
        stderr(&o)
    );
    only(&d, &["full", "s1", "s2", "s3", "merged", "g2", "o2"]);
}

/// Undamped midspan deflection of a simply supported beam under a constant force P moving at
/// speed parameter alpha, normalised by P L^3 / (48 EI), maximised over t in [0, t_end]
/// (t_end in units of the crossing time L / v): Fryba's modal series during the crossing
/// (docs/benchmarks.md, B1), exact free vibration of each mode after it.
fn fryba_daf(alpha: f64, t_end: f64) -> f64 {
    let v0_over_wst = 96.0 / std::f64::consts::PI.powi(4);
    // Time in units of L / v: omega t = pi s, omega_j t = pi j^2 s / alpha.
    let modes: Vec<f64> = (1..=49).step_by(2).map(f64::from).collect();
    let pi = std::f64::consts::PI;
    let n = 40_000;
    let mut best = f64::NEG_INFINITY;
    for i in 0..=n {
        let s = t_end * i as f64 / n as f64;
        let mut w = 0.0;
        for (m, &j) in modes.iter().enumerate() {
            let sign = if m % 2 == 0 { 1.0 } else { -1.0 }; // sin(j pi / 2)
            let c = 1.0 / (j * j * (j * j - alpha * alpha));
            let wj = pi * j * j / alpha; // omega_j in units of v / L
            let q = |s: f64| c * ((j * pi * s).sin() - alpha / j * (wj * s).sin());
            let dq = |s: f64| c * (j * pi * (j * pi * s).cos() - alpha / j * wj * (wj * s).cos());
            let qj = if s <= 1.0 {
                q(s)
            } else {
                q(1.0) * (wj * (s - 1.0)).cos() + dq(1.0) / wj * (wj * (s - 1.0)).sin()
            };
            w += sign * qj;
        }
        best = best.max(w * v0_over_wst);
    }
    best
}

#[test]
fn daf_against_speed_reproduces_frybas_curve() {
    let d = tmp("sweep", "fryba");
    // Section of scenarios/moving_force.toml: closed-form first frequency of the 27 m span.
    let (l, e, rho, a, i): (f64, f64, f64, f64, f64) = (27.0, 3.498e10, 2409.0, 0.5203, 0.0895);
    let f1 = std::f64::consts::PI / (2.0 * l * l) * (e * i / (rho * a)).sqrt();
    let alphas: Vec<f64> = (0..14).map(|k| 0.30 + 0.05 * k as f64).collect(); // 0.30 .. 0.95
    let speeds: Vec<String> = alphas
        .iter()
        .map(|al| format!("{:.6}", 2.0 * f1 * l * al))
        .collect();
    let duration = 0.9; // crossing plus at least one period of mode 1 at every speed
    let sc = scenario_path("moving_force.toml");
    let spec = format!("motion.speed={}", speeds.join(","));
    let dur = format!("run.duration={duration}");
    ok(&maglev(
        &[
            "sweep",
            "--quiet",
            "--scenario",
            &sc,
            "--set",
            &dur,
            "--vary",
            &spec,
            "--out",
            "f",
        ],
        &d,
    ));
    let (header, rows) = read_csv(&d.join("f/sweep.csv"));
    let col = header
        .iter()
        .position(|h| h == "spans.1.dynamic_amplification")
        .unwrap();
    let mut sim = Vec::new();
    let mut reference = Vec::new();
    for (k, al) in alphas.iter().enumerate() {
        let v: f64 = speeds[k].parse().unwrap();
        let daf: f64 = rows[k][col].parse().unwrap();
        let r = fryba_daf(*al, duration * v / l);
        assert!((daf - r).abs() <= 0.005 * r, "alpha {al}: DAF {daf}, Fryba {r}");
        sim.push(daf);
        reference.push(r);
    }
    let argmax = |v: &[f64]| (0..v.len()).max_by(|&a, &b| v[a].total_cmp(&v[b])).unwrap();
    let (ks, kr) = (argmax(&sim), argmax(&reference));
    // The series itself peaks at alpha 0.6 here (global maximum 1.7317 at 0.617, notes B1).
    assert!(
        (alphas[kr] - 0.6).abs() < 1e-9,
        "reference peak at alpha {}",
        alphas[kr]
    );
    assert!(
        (reference[kr] - 1.7311).abs() < 2e-3,
        "reference peak {}",
        reference[kr]
    );
    assert!(ks.abs_diff(kr) <= 1, "simulated peak at alpha {}", alphas[ks]);
    assert!((sim[ks] - reference[kr]).abs() <= 0.02 * reference[kr]);
    // The summary names that speed as the worst, and marks the moving-load speeds of a
    // single force, v = 2 f1 L / k (k = 2: alpha = 0.5), inside the swept range; one force on
    // one span has no span-passing or load-spacing series.
    let meta = read_json(&d.join("f/sweep.json"));
    let worst = &meta["study"]["worst"];
    assert_eq!(worst["metric"], "max_dynamic_amplification");
    assert_eq!(worst["run"], ks);
    assert_eq!(
        worst["point"][0]["value"],
        speeds[ks].parse::<f64>().unwrap().to_string()
    );
    let marks = meta["study"]["resonance_speeds"]["in_swept_range"]
        .as_array()
        .unwrap();
    assert!(marks
        .iter()
        .all(|m| m["excitation"] == "moving_load" && m["mode"] == 1));
    let half = marks
        .iter()
        .find(|m| m["k"] == 2)
        .expect("v = 2 f1 L / 2 in range");
    let v1 = half["speed"].as_f64().unwrap();
    assert!((v1 - f1 * l).abs() < 1e-3 * f1 * l, "{v1} vs {}", f1 * l);
    // The plot of DAF against speed exists, with the resonance marks and the peak ringed; the
    // page is self-contained.
    let svg = std::fs::read_to_string(d.join("f/plots/max_dynamic_amplification.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("2f1L/2") && !svg.contains(">f1L/"));
    assert!(svg.contains(&format!(
        "highest: {:.5} at motion.speed = {} m/s",
        sim[ks],
        speeds[ks].parse::<f64>().unwrap()
    )));
    let html = std::fs::read_to_string(d.join("f/sweep.html")).unwrap();
    assert!(html.contains("<svg") && html.contains("Worst speed"));
    // Self-contained: no external script, style sheet, image or link.
    assert!(!html.contains("src=") && !html.contains("<link") && !html.contains("href="));
}

#[test]
fn keep_series_and_parquet() {
    let d = tmp("sweep", "series");
    let sc = scenario_path("moving_force.toml");
    ok(&maglev(
        &[
            "sweep",
            "--quiet",
            "--scenario",
            &sc,
            "--set",
            "run.duration=0.4",
            "--vary",
            "motion.speed=80,90",
            "--vary",
            "guideway.density=2409,-1",
            "--keep-series",
            "--format",
            "both",
            "--out",
            "k",
        ],
        &d,
    ));
    // Each kept series is the one `maglev run` writes for that point.
    for (run, speed) in [(0, "80"), (2, "90")] {
        let out = format!("r{run}");
        let set = format!("motion.speed={speed}");
        ok(&maglev(
            &[
                "run",
                "--quiet",
                "--scenario",
                &sc,
                "--set",
                "run.duration=0.4",
                "--set",
                &set,
                "--out",
                &out,
            ],
            &d,
        ));
        for file in ["timeseries.csv", "summary.json"] {
            let kept = std::fs::read(d.join(format!("k/runs/{run}/{file}"))).unwrap();
            let plain = std::fs::read(d.join(format!("{out}/{file}"))).unwrap();
            assert!(kept == plain, "run {run}: {file} differs from maglev run's");
        }
    }
    assert!(!d.join("k/runs/1").exists(), "an invalid point has no series");
    // The Parquet table holds the CSV's cells, typed.
    let (header, rows) = read_csv(&d.join("k/sweep.csv"));
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;
    let f = std::fs::File::open(d.join("k/sweep.parquet")).unwrap();
    let reader = SerializedFileReader::new(f).unwrap();
    let pq_rows: Vec<_> = reader.get_row_iter(None).unwrap().map(|r| r.unwrap()).collect();
    assert_eq!(pq_rows.len(), rows.len());
    for (prow, crow) in pq_rows.iter().zip(&rows) {
        let cols: Vec<(&String, &Field)> = prow.get_column_iter().collect();
        assert_eq!(cols.len(), header.len());
        for ((name, field), (h, cell)) in cols.iter().zip(header.iter().zip(crow)) {
            assert_eq!(*name, h);
            match field {
                Field::Null => assert_eq!(cell, "", "{h}"),
                Field::Long(v) => assert_eq!(v.to_string(), *cell, "{h}"),
                Field::Double(v) => assert_eq!(*v, cell.parse::<f64>().unwrap(), "{h}"),
                Field::Bool(v) => assert_eq!(v.to_string(), *cell, "{h}"),
                Field::Str(s) => assert_eq!(s, cell, "{h}"),
                other => panic!("{h}: unexpected {other:?}"),
            }
        }
    }
    let types: HashMap<&str, &Field> = pq_rows[0]
        .get_column_iter()
        .map(|(n, f)| (n.as_str(), f))
        .collect();
    assert!(matches!(types["run"], Field::Long(0)));
    assert!(matches!(types["spans.1.dynamic_amplification"], Field::Double(_)));
    assert!(matches!(types["status"], Field::Str(_)));
}

/// Bad input: exit 2, a message naming the problem, and nothing written.
#[test]
fn bad_input_is_rejected_before_anything_runs() {
    let d = tmp("sweep", "bad");
    let sc = scenario_path("moving_force.toml");
    let cases: &[(&[&str], &str)] = &[
        (
            &["--vary", "motion.sped=10,20"],
            "motion.sped: unknown key (did you mean `motion.speed`?)",
        ),
        (&["--vary", "motion.speed=30:10:5"], "inverted range `30:10:5`"),
        (&["--vary", "motion.speed="], "empty SPEC"),
        (
            &["--vary", "motion.speed=10:30:0"],
            "zero step in range `10:30:0`",
        ),
        (&["--vary", "motion.speed=10:30"], "malformed range `10:30`"),
        (&["--vary", "motion.speed=10,fast"], "`fast` is not a TOML value"),
        (
            &["--vary", "motion.speed=\"fast\""],
            "invalid type: string \"fast\"",
        ),
        (
            &["--vary", "vehicle.forces[3].force=1"],
            "index 3 is out of range",
        ),
        (
            &["--vary", "motion.speed=10", "--vary", "motion.speed=20"],
            "varied twice",
        ),
        (
            &["--vary", "motion.speed=10,20", "--shard", "4/3"],
            "shard index 4 is out of range 1..=3",
        ),
        (
            &["--vary", "motion.speed=10,20", "--shard", "0/3"],
            "out of range 1..=3",
        ),
        (
            &["--vary", "motion.speed=10,20", "--shard", "2"],
            "--shard 2: expected I/N",
        ),
        (&["--vary", "motion.speed=10,20", "--jobs", "0"], "--jobs"),
        (&[], "--vary"),
    ];
    for (extra, message) in cases {
        let mut args = vec!["sweep", "--quiet", "--scenario", &sc, "--out", "out"];
        args.extend(*extra);
        let o = maglev(&args, &d);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(message),
            "{extra:?}: expected `{message}` in {}",
            stderr(&o)
        );
        only(&d, &[]);
    }
    // An existing folder that is not a result is not replaced.
    std::fs::create_dir(d.join("mine")).unwrap();
    std::fs::write(d.join("mine/notes.txt"), "keep").unwrap();
    let o = maglev(
        &[
            "sweep",
            "--scenario",
            &sc,
            "--vary",
            "motion.speed=50",
            "--out",
            "mine",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("does not hold a previous maglev result"),
        "{}",
        stderr(&o)
    );
    only(&d.join("mine"), &["notes.txt"]);
}

/// The 1.6 km ODU route (60 simply supported 27 m spans, given as `{ count = 60, length = 27.0 }`)
/// runs end to end in a sweep, and every span, identical and starting at rest, responds alike.
#[test]
fn the_sixty_span_route_runs_end_to_end() {
    let d = tmp("sweep", "route");
    let sc = scenario_path("odu_route.toml");
    ok(&maglev(
        &[
            "sweep",
            "--quiet",
            "--scenario",
            &sc,
            "--vary",
            "motion.speed=20,25",
            "--out",
            "r",
        ],
        &d,
    ));
    let (header, rows) = read_csv(&d.join("r/sweep.csv"));
    assert!(header.iter().any(|h| h == "spans.60.dynamic_amplification"));
    assert!(!header.iter().any(|h| h == "spans.61.dynamic_amplification"));
    for row in &rows {
        let row = row_map(&header, row);
        assert_eq!(row["status"], "ok", "{}", row["reason"]);
        assert_eq!(row["simulated_time"], "82.0");
        let col = |name: &str| -> Vec<f64> {
            (1..=60)
                .map(|k| row[&format!("spans.{k}.{name}")].parse().unwrap())
                .collect()
        };
        for name in [
            "dynamic_amplification",
            "static_midspan_deflection",
            "midspan_max_deflection",
        ] {
            let v = col(name);
            let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
            assert!(
                hi > 0.0 && (hi - lo) <= 1e-9 * hi,
                "{name} at {} m/s: {lo} .. {hi}",
                row["motion.speed"]
            );
        }
        let daf = col("dynamic_amplification")[0];
        assert!(daf > 1.0 && daf < 1.2, "DAF {daf}");
    }
}

/// Files named in the scenario (a criterion curve) are found beside the scenario file, as
/// `maglev run` finds them, for every grid point.
#[test]
fn criterion_files_are_found_beside_the_scenario() {
    let d = tmp("sweep", "criteria-dir");
    std::fs::create_dir_all(d.join("sc")).unwrap();
    std::fs::write(
        d.join("sc/curve.csv"),
        "# name: from file\nfrequency_hz,limit_g2_per_hz\n1,1e-2\n20,1e-2\n",
    )
    .unwrap();
    let base = std::fs::read_to_string(scenario_path("sprung_mass.toml")).unwrap();
    std::fs::write(
        d.join("sc/s.toml"),
        format!("{base}\n[[ride.criteria]]\nfile = \"curve.csv\"\n"),
    )
    .unwrap();
    let o = maglev(
        &[
            "sweep",
            "--quiet",
            "--scenario",
            "sc/s.toml",
            "--set",
            "run.duration=0.4",
            "--vary",
            "motion.speed=10,20",
            "--out",
            "o",
        ],
        &d,
    );
    ok(&o);
    let (header, rows) = read_csv(&d.join("o/sweep.csv"));
    let status = header.iter().position(|h| h == "status").unwrap();
    let reason = header.iter().position(|h| h == "reason").unwrap();
    assert_eq!(rows.len(), 2);
    for r in &rows {
        assert_eq!(r[status], "ok", "{}", r[reason]);
    }
}
