//! `maglev sweep --vary` over several keys at once (issue 16, item 17), through the real binary:
//! `KEY[*].field` sets the field of every entry of an array, and `KEY=SPEC; KEY=SPEC` moves keys
//! together (a zip of their lists, not a product).

use serde_json::Value;
use std::collections::HashMap;
use std::process::Output;

mod common;

use common::{csv_rows, maglev, read_json, scenario_path, stderr, tmp};

fn ok(o: &Output) {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(o));
}

/// Every numeric leaf of summary.json under its column name (objects joined by `.`, arrays
/// numbered from 1), for comparison with a sweep row.
fn numbers(v: &Value, name: &str, out: &mut Vec<(String, f64)>) {
    let join = |k: &str| {
        if name.is_empty() {
            k.to_string()
        } else {
            format!("{name}.{k}")
        }
    };
    match v {
        Value::Object(m) => m.iter().for_each(|(k, x)| numbers(x, &join(k), out)),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, x)| numbers(x, &join(&(i + 1).to_string()), out)),
        Value::Number(n) => out.push((name.to_string(), n.as_f64().unwrap())),
        _ => {}
    }
}

/// Short ODU runs: long enough for the vehicle to be ramped onto the guideway.
const SHORT: [&str; 2] = ["--set", "run.duration=1.2"];

#[test]
fn star_sweep_equals_setting_every_spring_by_hand() {
    let d = tmp("vary", "star");
    let key = "vehicle.springs[*].damping_ratio";
    ok(&maglev(
        &[
            "sweep",
            "--quiet",
            SHORT[0],
            SHORT[1],
            "--vary",
            &format!("{key}=0.01,0.2"),
            "--out",
            "sw",
        ],
        &d,
    ));
    let (header, table) = csv_rows(&d.join("sw/sweep.csv"));
    assert_eq!(table.len(), 2);
    // One column for the varied key, named as given.
    assert_eq!(&header[..4], ["run", key, "status", "reason"]);
    for (row, zeta) in table.iter().zip(["0.01", "0.2"]) {
        assert_eq!(row[key], zeta);
        // The same point by hand: each of the four springs set with its own --set.
        let out = format!("run-{zeta}");
        let mut args = vec!["run", "--quiet", SHORT[0], SHORT[1], "--out", &out];
        let sets: Vec<String> = (0..4)
            .map(|i| format!("vehicle.springs[{i}].damping_ratio={zeta}"))
            .collect();
        for s in &sets {
            args.extend(["--set", s.as_str()]);
        }
        ok(&maglev(&args, &d));
        let summary = read_json(&d.join(&out).join("summary.json"));
        let mut leaves = Vec::new();
        numbers(&summary, "", &mut leaves);
        assert!(leaves.len() > 50, "{leaves:?}");
        for (name, want) in &leaves {
            let got: f64 = row[name]
                .parse()
                .unwrap_or_else(|_| panic!("{name}: `{}`", row[name]));
            assert_eq!(got, *want, "{name} at damping ratio {zeta}");
        }
    }
    // The damping changed every spring, so the body answers differently at the two points.
    let accel = |r: &HashMap<String, String>| r["max_abs_body_accel"].parse::<f64>().unwrap();
    assert!(
        accel(&table[0]) > 1.05 * accel(&table[1]),
        "{} vs {}",
        accel(&table[0]),
        accel(&table[1])
    );
}

#[test]
fn linked_keys_give_n_points_not_n_squared() {
    let d = tmp("vary", "linked");
    let sc = scenario_path("moving_force.toml");
    let sweep = |extra: &[&str], out: &str| {
        let mut args = vec!["sweep", "--quiet", "--scenario", &sc, "--out", out];
        args.extend(extra);
        maglev(&args, &d)
    };
    // Faster crossings need shorter records: speed and duration move together.
    let linked = "motion.speed=60,90,120; run.duration=0.5,0.35,0.25";
    ok(&sweep(&["--vary", linked], "zip"));
    let (header, table) = csv_rows(&d.join("zip/sweep.csv"));
    assert_eq!(table.len(), 3);
    assert_eq!(
        &header[..5],
        ["run", "motion.speed", "run.duration", "status", "reason"]
    );
    for (row, (v, t)) in table.iter().zip([("60", 0.5), ("90", 0.35), ("120", 0.25)]) {
        assert_eq!(row["motion.speed"], v);
        assert_eq!(row["status"], "ok");
        // Each run used its own duration.
        let simulated: f64 = row["simulated_time"].parse().unwrap();
        assert!((simulated - t).abs() < 1e-9, "{simulated} vs {t}");
    }
    let meta = read_json(&d.join("zip/sweep.json"));
    assert_eq!(meta["grid"]["size"], 3);
    assert_eq!(meta["grid"]["axes"][1]["linked"], true);
    assert!(meta["grid"]["axes"][0].get("linked").is_none());

    // With a second dimension: 2 x 3 points, the linked keys together on every row.
    ok(&sweep(
        &["--vary", "guideway.damping_ratio=0,0.02", "--vary", linked],
        "two",
    ));
    let (_, table) = csv_rows(&d.join("two/sweep.csv"));
    assert_eq!(table.len(), 6);
    let pairs: Vec<(&str, &str, &str)> = table
        .iter()
        .map(|r| {
            (
                r["guideway.damping_ratio"].as_str(),
                r["motion.speed"].as_str(),
                r["run.duration"].as_str(),
            )
        })
        .collect();
    assert_eq!(
        pairs,
        [
            ("0", "60", "0.5"),
            ("0", "90", "0.35"),
            ("0", "120", "0.25"),
            ("0.02", "60", "0.5"),
            ("0.02", "90", "0.35"),
            ("0.02", "120", "0.25"),
        ]
    );
    // Shards of a linked grid merge into the same table.
    for i in 1..=2 {
        let shard = format!("{i}/2");
        ok(&sweep(
            &[
                "--vary",
                "guideway.damping_ratio=0,0.02",
                "--vary",
                linked,
                "--shard",
                &shard,
            ],
            &format!("s{i}"),
        ));
    }
    ok(&maglev(
        &["sweep", "merge", "--quiet", "s1", "s2", "--out", "merged"],
        &d,
    ));
    assert!(
        std::fs::read(d.join("two/sweep.csv")).unwrap() == std::fs::read(d.join("merged/sweep.csv")).unwrap(),
        "merged table differs"
    );
    // The same keys as two --vary are another grid: not merged with the linked one.
    ok(&sweep(
        &[
            "--vary",
            "motion.speed=60,90,120",
            "--vary",
            "run.duration=0.5,0.35,0.25",
            "--shard",
            "1/2",
        ],
        "p1",
    ));
    let o = maglev(&["sweep", "merge", "s1", "p1", "--out", "bad"], &d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("different grids"), "{}", stderr(&o));
}

#[test]
fn bad_forms_exit_2_naming_the_option_and_write_nothing() {
    let d = tmp("vary", "bad");
    let mf = scenario_path("moving_force.toml");
    let compact = scenario_path("odu_compact.toml");
    let cases: &[(&str, &[&str], &str)] = &[
        (
            &mf,
            &["--vary", "motion.speed=60,90,120; run.duration=0.5,0.35"],
            "--vary motion.speed=60,90,120; run.duration=0.5,0.35: keys varied together need the same number of values: motion.speed has 3, run.duration has 2",
        ),
        (
            &mf,
            &["--vary", "motion[*].speed=60,90"],
            "--vary motion[*].speed: value 60: --set motion[*].speed=60: `motion` is not an array in the scenario",
        ),
        (
            &mf,
            &["--vary", "vehicle.forces[*].force=1e5; vehicle.forces[0].force=2e5"],
            "--vary vehicle.forces[0].force: overlaps --vary vehicle.forces[*].force",
        ),
        (
            &mf,
            &["--vary", "motion.speed=60,90;"],
            "--vary motion.speed=60,90;: expected KEY=SPEC",
        ),
        (
            &mf,
            &["--vary", "vehicle.forces[*].forse=1e5"],
            "vehicle.forces[0].forse: unknown key (did you mean `vehicle.forces[0].force`?)",
        ),
        (
            &compact,
            &["--vary", "vehicle.magnets[*].mass=80,90"],
            "this vehicle gives its magnets as vehicle.magnet_rows",
        ),
    ];
    for (sc, extra, message) in cases {
        let mut args = vec!["sweep", "--quiet", "--scenario", sc, "--out", "out"];
        args.extend(*extra);
        let o = maglev(&args, &d);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(message),
            "{extra:?}: expected `{message}` in {}",
            stderr(&o)
        );
        assert!(
            std::fs::read_dir(&d).unwrap().next().is_none(),
            "{extra:?} wrote something"
        );
    }
}
