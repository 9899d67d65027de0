//! `maglev optimize` through the real binary on the sprung-mass vehicle over a random
//! (german_low) guideway: the optimum against a dense `maglev sweep` of the same objective, an
//! optimum on a constraint, the best scenario run again, determinism at any --jobs, and bad
//! input.

use std::collections::HashMap;
use std::path::Path;
use std::process::Output;

mod common;

use common::{
    assert_nothing_written, assert_refused, csv_rows, maglev, read_json, scenario_path, stderr, tmp,
};

/// The sprung-mass scenario on a german_low irregularity (seed 3): its peak body acceleration
/// has a minimum against the suspension damping (about 36 kN s/m).
fn rough() -> Vec<String> {
    vec![
        "--scenario".into(),
        scenario_path("sprung_mass.toml"),
        "--set".into(),
        "guideway.irregularity.spectrum=\"german_low\"".into(),
        "--set".into(),
        "guideway.irregularity.seed=3".into(),
    ]
}

fn run(args: &[String], extra: &[&str], dir: &Path) -> Output {
    let mut a: Vec<&str> = args.iter().map(String::as_str).collect();
    a.extend_from_slice(extra);
    maglev(&a, dir)
}

fn ok(o: &Output) {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(o));
}

/// The dense sweep of `metric` against the damping: (damping, value) per grid point.
fn sweep(dir: &Path, spec: &str, metric: &str) -> Vec<(f64, HashMap<String, String>)> {
    let mut args = vec!["sweep".to_string()];
    args.extend(rough());
    let o = run(&args, &["--vary", spec, "--out", "sw", "--quiet", "--force"], dir);
    ok(&o);
    let (_, rows) = csv_rows(&dir.join("sw/sweep.csv"));
    rows.into_iter()
        .map(|r| {
            assert_eq!(r["status"], "ok");
            assert!(r[metric].parse::<f64>().is_ok());
            (r["vehicle.damping"].parse().unwrap(), r)
        })
        .collect()
}

fn best_row(dir: &Path, out: &str) -> HashMap<String, String> {
    let (_, rows) = csv_rows(&dir.join(out).join("optimize.csv"));
    let feasible: Vec<_> = rows.into_iter().filter(|r| r["feasible"] == "true").collect();
    let best = feasible.last().expect("a feasible evaluation")["best_objective"].clone();
    feasible
        .into_iter()
        .find(|r| r["objective:max_abs_body_accel"] == best)
        .unwrap()
}

fn with_scenario(extra: &[&str]) -> Vec<String> {
    let mut a = vec!["optimize".to_string()];
    a.extend(rough());
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

/// The damping Nelder-Mead finds lies within the step of a dense sweep of the minimum the sweep
/// finds, and is at least as good as the sweep's best point less the variation over one step;
/// the best scenario written run by `maglev run` gives the same objective, exactly.
#[test]
fn the_optimum_agrees_with_a_dense_sweep() {
    let dir = tmp("optimize", "sweep");
    let step = 2000.0;
    let grid = sweep(&dir, "vehicle.damping=0:60000:2000", "max_abs_body_accel");
    let value = |r: &HashMap<String, String>| r["max_abs_body_accel"].parse::<f64>().unwrap();
    let (d_sweep, best_sweep) = grid
        .iter()
        .map(|(d, r)| (*d, value(r)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert!(
        d_sweep > 0.0 && d_sweep < 60000.0,
        "an interior minimum: {d_sweep}"
    );
    let o = run(
        &with_scenario(&[
            "--param",
            "vehicle.damping=0:60000",
            "--objective",
            "max_abs_body_accel",
            "--budget",
            "40",
            "--out",
            "opt",
        ]),
        &[],
        &dir,
    );
    ok(&o);
    let b = best_row(&dir, "opt");
    let d: f64 = b["vehicle.damping"].parse().unwrap();
    let f: f64 = b["objective:max_abs_body_accel"].parse().unwrap();
    assert!(
        (d - d_sweep).abs() <= step,
        "optimum {d} against the sweep's {d_sweep}"
    );
    assert!(
        f <= best_sweep,
        "objective {f} against the sweep's best {best_sweep}"
    );
    // best.toml reproduces the best evaluation.
    let o = maglev(
        &["run", "--scenario", "opt/best.toml", "--out", "again", "--quiet"],
        &dir,
    );
    ok(&o);
    let s = read_json(&dir.join("again/summary.json"));
    assert_eq!(s["max_abs_body_accel"].as_f64().unwrap(), f);
    // The outputs.
    for f in [
        "optimize.html",
        "convergence.svg",
        "convergence.png",
        "start/summary.json",
        "best/summary.json",
    ] {
        assert!(dir.join("opt").join(f).exists(), "{f}");
    }
    let html = std::fs::read_to_string(dir.join("opt/optimize.html")).unwrap();
    assert!(html.contains("start/fig12_body_accel.svg") && html.contains("best/fig12_body_accel.svg"));
    let best_run = read_json(&dir.join("opt/best/summary.json"));
    assert_eq!(best_run["max_abs_body_accel"].as_f64().unwrap(), f);
}

/// An optimum on a constraint: the least peak acceleration with the ISO weighted RMS at least
/// 0.22 m/s2 (a bound that holds only below about 20 kN s/m, where the peak still falls with
/// the damping), so the optimum is where the weighted RMS is 0.22, found from the dense sweep
/// by linear interpolation; the optimiser finds it within 2 %.
#[test]
fn an_optimum_on_a_constraint_is_found_within_2_percent() {
    let dir = tmp("optimize", "constraint");
    let grid = sweep(&dir, "vehicle.damping=0:40000:2000", "ride.weighted_rms_wk");
    let aw = |r: &HashMap<String, String>| r["ride.weighted_rms_wk"].parse::<f64>().unwrap();
    let i = grid
        .iter()
        .position(|(_, r)| aw(r) < 0.22)
        .expect("the bound is crossed");
    let ((d0, r0), (d1, r1)) = (&grid[i - 1], &grid[i]);
    let d_bound = d0 + (d1 - d0) * (aw(r0) - 0.22) / (aw(r0) - aw(r1));
    // The swarm, a global method, needs more evaluations than the simplex.
    for (method, budget) in [("nelder-mead", "60"), ("particle-swarm", "120")] {
        let out = format!("opt-{method}");
        let o = run(
            &with_scenario(&[
                "--param",
                "vehicle.damping=0:40000",
                "--objective",
                "max_abs_body_accel",
                "--constraint",
                "ride.weighted_rms_wk>=0.22",
                "--method",
                method,
                "--budget",
                budget,
                "--out",
                &out,
            ]),
            &[],
            &dir,
        );
        ok(&o);
        let b = best_row(&dir, &out);
        let d: f64 = b["vehicle.damping"].parse().unwrap();
        assert!(
            (d / d_bound - 1.0).abs() < 0.02,
            "{method}: {d} against {d_bound}"
        );
        let c: f64 = b["constraint:ride.weighted_rms_wk>=0.22"].parse().unwrap();
        assert!(c >= 0.22, "{method}: {c}");
    }
}

/// Every file is the same, byte for byte, at --jobs 1 and 2, for the particle swarm over two
/// cases.
#[test]
fn outputs_are_identical_at_any_jobs() {
    let dir = tmp("optimize", "jobs");
    let args = |out: &str, jobs: &str| {
        with_scenario(&[
            "--param",
            "vehicle.damping=1000:60000:log",
            "--param",
            "vehicle.stiffness=1e6:3e6",
            "--objective",
            "max_abs_body_accel",
            "--case",
            "guideway.irregularity.seed=3,4",
            "--aggregate",
            "mean",
            "--method",
            "particle-swarm",
            "--seed",
            "5",
            "--budget",
            "25",
            "--jobs",
            jobs,
            "--out",
            out,
            "--quiet",
        ])
    };
    ok(&run(&args("j1", "1"), &[], &dir));
    ok(&run(&args("j2", "2"), &[], &dir));
    let files = |d: &Path| {
        let mut v = Vec::new();
        let mut stack = vec![d.to_path_buf()];
        while let Some(p) = stack.pop() {
            for e in std::fs::read_dir(&p).unwrap() {
                let e = e.unwrap().path();
                if e.is_dir() {
                    stack.push(e);
                } else {
                    v.push(e.strip_prefix(d).unwrap().to_path_buf());
                }
            }
        }
        v.sort();
        v
    };
    let (a, b) = (files(&dir.join("j1")), files(&dir.join("j2")));
    assert_eq!(a, b);
    assert!(a.len() > 10, "{a:?}");
    for f in &a {
        let x = std::fs::read(dir.join("j1").join(f)).unwrap();
        let y = std::fs::read(dir.join("j2").join(f)).unwrap();
        assert!(x == y, "{} differs", f.display());
    }
    let (_, rows) = csv_rows(&dir.join("j1/optimize.csv"));
    assert_eq!(rows.len(), 25);
}

/// No feasible point: the least infeasible is reported and written, exit 1.
#[test]
fn an_infeasible_problem_reports_the_least_infeasible_point() {
    let dir = tmp("optimize", "infeasible");
    let o = run(
        &with_scenario(&[
            "--param",
            "vehicle.damping=0:60000",
            "--objective",
            "ride.weighted_rms_wk",
            "--constraint",
            "max_abs_body_accel<=0.1",
            "--budget",
            "20",
            "--out",
            "inf",
        ]),
        &[],
        &dir,
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("no feasible point in") && e.contains("least infeasible"),
        "{e}"
    );
    let (_, rows) = csv_rows(&dir.join("inf/optimize.csv"));
    assert!(rows.iter().all(|r| r["feasible"] == "false"));
    // The least infeasible point has the least peak acceleration the search saw.
    let least = rows
        .iter()
        .map(|r| r["violation"].parse::<f64>().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert!(e.contains(&format!("total violation {least}")), "{e}");
}

/// Bad input names the option, exits 2 and writes nothing.
#[test]
fn bad_input_is_refused_before_anything_runs() {
    let dir = tmp("optimize", "bad");
    let base = ["--objective", "max_abs_body_accel", "--out", "o"];
    let cases: [(&[&str], &str, &str); 10] = [
        (
            &["--param", "vehicle.damping=5000:1000"],
            "--param vehicle.damping",
            "not below HI",
        ),
        (
            &["--param", "vehicle.damping=5000:5000"],
            "--param vehicle.damping",
            "not below HI",
        ),
        (
            &["--param", "guideway.support=0:1"],
            "--param guideway.support",
            "not numeric",
        ),
        (
            &["--param", "vehicle.dampng=0:1"],
            "--param vehicle.dampng",
            "unknown key",
        ),
        (
            &["--param", "vehicle.damping=0:1:log"],
            "--param vehicle.damping",
            "LO > 0",
        ),
        (
            &["--param", "vehicle.damping=0:1", "--budget", "0"],
            "--budget 0",
            "at least one evaluation",
        ),
        (
            &["--param", "vehicle.damping=0:1", "--aggregate", "p120"],
            "--aggregate p120",
            "expected worst, mean or pNN",
        ),
        (
            &["--param", "vehicle.damping=0:1", "--constraint", "min_gap=1"],
            "--constraint min_gap=1",
            "expected METRIC<=VALUE",
        ),
        (
            &["--param", "vehicle.damping=0:1", "--case", "motion.sped=10,20"],
            "--case",
            "motion.sped",
        ),
        (
            &["--param", "vehicle.damping=0:1", "--case", "vehicle.damping=1,2"],
            "--param with --case",
            "twice",
        ),
    ];
    for (extra, key, reason) in cases {
        let mut a = extra.to_vec();
        a.extend_from_slice(&base);
        let o = run(&with_scenario(&a), &[], &dir);
        assert_refused(&o, key, reason);
        assert_nothing_written(&dir, "o");
    }
    // An unknown metric, with the close names.
    let o = run(
        &with_scenario(&[
            "--param",
            "vehicle.damping=0:1",
            "--objective",
            "max_abs_body_acel",
            "--out",
            "o",
        ]),
        &[],
        &dir,
    );
    assert_refused(&o, "--objective max_abs_body_acel", "unknown metric");
    assert!(
        stderr(&o).contains("close names: max_abs_body_accel"),
        "{}",
        stderr(&o)
    );
    assert_nothing_written(&dir, "o");
    let o = run(
        &with_scenario(&[
            "--param",
            "vehicle.damping=0:1",
            "--constraint",
            "min_gapp>=0.01",
            "--out",
            "o",
        ]),
        &["--objective", "max_abs_body_accel"],
        &dir,
    );
    assert_refused(&o, "--constraint min_gapp", "unknown metric");
    assert_nothing_written(&dir, "o");
    // An unknown method (clap's refusal).
    let o = run(
        &with_scenario(&["--param", "vehicle.damping=0:1", "--method", "simplex"]),
        &base,
        &dir,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--method"), "{}", stderr(&o));
    assert_nothing_written(&dir, "o");
}

/// Two --param keys that reach one value (`[*]` and an index of it, in two parameters or
/// joined by `+` in one) are refused with both named, exit 2, nothing written; the same key
/// twice is named as such.
#[test]
fn overlapping_param_keys_are_refused() {
    let dir = tmp("optimize", "overlap");
    let cases: [(&[&str], &str, &str); 3] = [
        (
            &[
                "--param",
                "vehicle.springs[*].damping_ratio=0.01:0.5",
                "--param",
                "vehicle.springs[0].damping_ratio=0.01:0.5",
            ],
            "--param vehicle.springs[0].damping_ratio",
            "overlaps --param vehicle.springs[*].damping_ratio (both set the same value)",
        ),
        (
            &[
                "--param",
                "vehicle.springs[*].damping_ratio+vehicle.springs[1].damping_ratio=0.01:0.5",
            ],
            "--param vehicle.springs[1].damping_ratio",
            "overlaps --param vehicle.springs[*].damping_ratio",
        ),
        (
            &[
                "--param",
                "vehicle.springs[0].damping_ratio+vehicle.springs[0].damping_ratio=0.01:0.5",
            ],
            "--param vehicle.springs[0].damping_ratio",
            "the key is given twice",
        ),
    ];
    for (params, key, reason) in cases {
        let mut a = vec!["optimize", "--scenario"];
        let odu = scenario_path("odu.toml");
        a.push(&odu);
        a.extend_from_slice(params);
        a.extend_from_slice(&["--objective", "max_abs_body_accel", "--budget", "2", "--out", "o"]);
        let o = maglev(&a, &dir);
        assert_refused(&o, key, reason);
        assert_nothing_written(&dir, "o");
    }
}

/// The metric names are the summary's columns alone: a varied key (a --param's or a --case's)
/// and `run` are columns of the table but not metrics, refused as unknown (exit 2, nothing
/// written).
#[test]
fn varied_keys_and_run_are_not_metrics() {
    let dir = tmp("optimize", "not-metrics");
    let cases: [(&[&str], &str); 4] = [
        (&["--objective", "vehicle.damping"], "--objective vehicle.damping"),
        (&["--objective", "run"], "--objective run"),
        (
            &["--objective", "motion.speed", "--case", "motion.speed=20,30"],
            "--objective motion.speed",
        ),
        (
            &[
                "--objective",
                "max_abs_body_accel",
                "--constraint",
                "vehicle.damping<=30000",
            ],
            "--constraint vehicle.damping",
        ),
    ];
    for (extra, key) in cases {
        let mut a = vec![
            "--param",
            "vehicle.damping=1000:60000",
            "--budget",
            "2",
            "--out",
            "o",
        ];
        a.extend_from_slice(extra);
        let o = run(&with_scenario(&a), &[], &dir);
        assert_refused(&o, key, "unknown metric");
        assert_nothing_written(&dir, "o");
    }
}
