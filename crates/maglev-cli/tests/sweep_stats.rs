//! `maglev sweep --stats KEY` (issue 14, item 6), through the real binary: the statistics of
//! every group against the same statistics computed here from `sweep.csv`, the mean PSD
//! against the PSDs of `maglev run` at the same points, the ride verdict of the mean PSD
//! against its definition, thread-count independence, and the bad inputs.

use std::collections::HashMap;
use std::path::Path;
use std::process::Output;

mod common;

use common::{assert_nothing_written, csv_rows, maglev, read_json, stderr, tmp};

fn ok(o: &Output) {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(o));
}

fn rows(path: &Path) -> Vec<HashMap<String, String>> {
    csv_rows(path).1
}

const SETS: [&str; 4] = [
    "--set",
    "run.duration=2",
    "--set",
    "ride.criteria=[{name = \"flat\", vertices = [[0.5, 1e-5], [50.0, 1e-5]]}]",
];
const MASSES: [&str; 3] = ["250", "270", "290"];
const SPEEDS: [&str; 2] = ["18", "20"];

fn sweep(dir: &Path, out: &str, jobs: &str) -> Output {
    let mut args = vec!["sweep"];
    args.extend(SETS);
    args.extend([
        "--vary",
        "vehicle.magnets[*].mass=250:290:20",
        "--vary",
        "motion.speed=18,20",
        "--stats",
        "mass",
        "--jobs",
        jobs,
        "--quiet",
        "--out",
        out,
    ]);
    maglev(&args, dir)
}

/// Mean, sample standard deviation, 95th percentile (type 7) written out from the definitions.
fn reference_stats(mut v: Vec<f64>) -> (f64, f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
    v.sort_by(f64::total_cmp);
    let h = 0.95 * (n - 1.0);
    let (lo, frac) = (h.floor() as usize, h - h.floor());
    let p95 = v[lo] + frac * (v[(lo + 1).min(v.len() - 1)] - v[lo]);
    (mean, var.sqrt(), p95)
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()) + 1e-300
}

#[test]
fn statistics_per_group_match_the_table_and_the_runs() {
    let dir = tmp("stats", "groups");
    ok(&sweep(&dir, "s1", "2"));
    let table = rows(&dir.join("s1/sweep.csv"));
    let stats = rows(&dir.join("s1/stats.csv"));
    assert_eq!(stats.len(), SPEEDS.len(), "one group per speed");
    for (g, speed) in SPEEDS.iter().enumerate() {
        let s = &stats[g];
        assert_eq!(s["motion.speed"], *speed);
        assert_eq!((s["runs"].as_str(), s["ok"].as_str()), ("3", "3"));
        for metric in ["max_abs_body_accel", "ride.weighted_rms_wk", "min_gap"] {
            let v: Vec<f64> = table
                .iter()
                .filter(|r| r["motion.speed"] == *speed)
                .map(|r| r[metric].parse().unwrap())
                .collect();
            assert_eq!(v.len(), 3);
            let (m, sd, p) = reference_stats(v.clone());
            let got = |k: &str| s[&format!("{metric}.{k}")].parse::<f64>().unwrap();
            assert!(
                close(got("mean"), m, 1e-12),
                "{metric} mean {} vs {m}",
                got("mean")
            );
            assert!(close(got("std"), sd, 1e-9), "{metric} std {} vs {sd}", got("std"));
            assert!(close(got("p95"), p, 1e-12), "{metric} p95 {} vs {p}", got("p95"));
            // The 95th percentile of 3 values lies between the two largest.
            let mut sorted = v;
            sorted.sort_by(f64::total_cmp);
            assert!(got("p95") >= sorted[1] && got("p95") <= sorted[2]);
        }
    }

    // The mean PSD of each group is the mean of the runs' psd.csv at the same points.
    let psd = rows(&dir.join("s1/stats_psd.csv"));
    for speed in SPEEDS {
        let mut sum: Vec<(f64, f64)> = Vec::new();
        for mass in MASSES {
            let out = format!("r-{speed}-{mass}");
            let mut args = vec!["run"];
            args.extend(SETS);
            let m = format!("vehicle.magnets[*].mass={mass}");
            let v = format!("motion.speed={speed}");
            args.extend(["--set", &m, "--set", &v, "--quiet", "--out", &out]);
            ok(&maglev(&args, &dir));
            let one = rows(&dir.join(&out).join("psd.csv"));
            if sum.is_empty() {
                sum = vec![(0.0, 0.0); one.len()];
            }
            for (s, r) in sum.iter_mut().zip(&one) {
                s.0 = r["frequency_hz"].parse().unwrap();
                s.1 += r["psd_m2_s4_per_hz"].parse::<f64>().unwrap() / 3.0;
            }
        }
        let mean: Vec<&HashMap<String, String>> = psd.iter().filter(|r| r["motion.speed"] == speed).collect();
        assert_eq!(mean.len(), sum.len(), "bins at {speed} m/s");
        for (r, (f, d)) in mean.iter().zip(&sum) {
            assert!(close(r["frequency_hz"].parse().unwrap(), *f, 1e-12));
            assert!(close(r["psd_m2_s4_per_hz"].parse().unwrap(), *d, 1e-9), "{f} Hz");
        }
        // The verdict of the flat 1e-5 g2/Hz curve: the largest mean PSD / limit in 0.5-50 Hz.
        let worst = mean
            .iter()
            .map(|r| {
                (
                    r["frequency_hz"].parse::<f64>().unwrap(),
                    r["psd_g2_per_hz"].parse::<f64>().unwrap(),
                )
            })
            .filter(|(f, _)| (0.5..=50.0).contains(f))
            .map(|(_, g)| g / 1e-5)
            .fold(0.0, f64::max);
        let s = &stats[SPEEDS.iter().position(|x| *x == speed).unwrap()];
        assert_eq!(s["mean_psd.criteria.1.name"], "flat");
        let ratio: f64 = s["mean_psd.criteria.1.worst_ratio"].parse().unwrap();
        assert!(close(ratio, worst, 1e-9), "worst ratio {ratio} vs {worst}");
        assert_eq!(s["mean_psd.criteria.1.pass"], (worst <= 1.0).to_string());
        assert_eq!(s["mean_psd.runs"], "3");
    }

    // Page, plots and sweep.json carry the statistics.
    let html = std::fs::read_to_string(dir.join("s1/sweep.html")).unwrap();
    assert!(html.contains("Statistics over <code>vehicle.magnets[*].mass</code>"));
    assert!(dir.join("s1/plots/stats_mean_psd.svg").exists());
    assert!(dir.join("s1/plots/stats_max_abs_body_accel.svg").exists());
    let meta = read_json(&dir.join("s1/sweep.json"));
    assert_eq!(meta["stats"]["key"], "vehicle.magnets[*].mass");
    assert_eq!(meta["stats"]["groups"].as_array().unwrap().len(), 2);

    // The same files whatever the thread count.
    ok(&sweep(&dir, "s2", "1"));
    for f in ["stats.csv", "stats_psd.csv", "sweep.csv", "sweep.json"] {
        let a = std::fs::read(dir.join("s1").join(f)).unwrap();
        let b = std::fs::read(dir.join("s2").join(f)).unwrap();
        assert!(a == b, "{f} differs between --jobs 2 and --jobs 1");
    }
}

#[test]
fn a_sweep_without_stats_writes_no_statistics() {
    let dir = tmp("stats", "none");
    ok(&maglev(
        &[
            "sweep",
            "--set",
            "run.duration=1",
            "--vary",
            "motion.speed=18,20",
            "--quiet",
            "--out",
            "o",
        ],
        &dir,
    ));
    assert!(!dir.join("o/stats.csv").exists());
    assert!(read_json(&dir.join("o/sweep.json")).get("stats").is_none());
}

#[test]
fn bad_stats_keys_are_refused_before_anything_runs() {
    let dir = tmp("stats", "bad");
    let cases: [(&[&str], &str); 3] = [
        (
            &["--vary", "motion.speed=18,20", "--stats", "seed"],
            "--stats seed: not a varied key",
        ),
        (
            &[
                "--vary",
                "motion.speed=18,20",
                "--vary",
                "run.time_step=0.001,0.0005",
                "--stats",
                "nothing",
            ],
            "varied: motion.speed, run.time_step",
        ),
        (
            &[
                "--vary",
                "motion.speed=18,20",
                "--stats",
                "speed",
                "--shard",
                "1/2",
            ],
            "--stats with --shard",
        ),
    ];
    for (extra, want) in cases {
        let mut args = vec!["sweep", "--quiet", "--out", "x"];
        args.extend(extra);
        let o = maglev(&args, &dir);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "{extra:?}: {}", stderr(&o));
        assert_nothing_written(&dir, "x");
    }
}
