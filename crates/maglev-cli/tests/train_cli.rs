//! Trains from the real `maglev` binary (issue 19 item 2): `scenarios/odu_train.toml` runs and
//! writes every car's channels, peaks and ride; a car from a vehicle file is the same car; bad
//! trains are refused by key with nothing written.

use std::process::Output;

mod common;

use common::{
    assert_nothing_written, assert_refused, csv_rows, maglev, read_json, scenario_path, stderr, stdout, tmp,
};

fn run(dir: &std::path::Path, scenario: &str, sets: &[&str], out: &str) -> Output {
    let mut args = vec!["run", "--scenario", scenario, "--out", out, "--quiet"];
    for s in sets {
        args.extend(["--set", s]);
    }
    maglev(&args, dir)
}

/// The shipped train: every car's columns, prefixed; the summary's cars, their worst and the
/// worst car's ride; psd.csv with every car; the report with the cars side by side.
#[test]
fn the_shipped_train_writes_every_car() {
    let dir = tmp("train", "shipped");
    let o = run(
        &dir,
        &scenario_path("odu_train.toml"),
        &["run.duration=3.0"],
        "out",
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = csv_rows(&dir.join("out/timeseries.csv"));
    for c in 1..=3 {
        for name in [
            "gap_1",
            "gap_12",
            "current_12",
            "force_1",
            "body_accel",
            "body_heave",
            "body_pitch",
            "bogie_2_roll",
        ] {
            let col = format!("car_{c}_{name}");
            assert!(header.contains(&col), "{col} missing from {header:?}");
        }
    }
    assert!(
        !header.iter().any(|h| h == "gap_1" || h == "body_accel"),
        "unprefixed vehicle columns: {header:?}"
    );
    // At rest over the first pier at t = 0, every car levitates at the nominal gap (7.62 mm)
    // within the static deflection of the guideway under it.
    let g: f64 = rows[0]["car_3_gap_1"].parse().unwrap();
    assert!((g - 0.00762).abs() < 1e-3, "{g}");
    let s = read_json(&dir.join("out/summary.json"));
    let cars = s["cars"].as_array().expect("cars");
    assert_eq!(cars.len(), 3);
    let peaks: Vec<f64> = cars
        .iter()
        .map(|c| c["max_abs_body_accel"].as_f64().unwrap())
        .collect();
    let worst = s["worst_car"].as_u64().unwrap() as usize;
    let max = peaks.iter().copied().fold(0.0, f64::max);
    assert_eq!(peaks[worst - 1], max);
    assert_eq!(
        s["max_abs_body_accel"].as_f64().unwrap(),
        max,
        "the train's peak is the worst car's"
    );
    assert_eq!(s["ride"]["channel"], format!("car_{worst}_body_accel"));
    // The smallest gap's magnet counts over the train and within its car.
    let m = &s["min_gap_at"];
    let (c, j) = (m["car"].as_u64().unwrap(), m["car_magnet"].as_u64().unwrap());
    assert_eq!(m["magnet"].as_u64().unwrap(), 12 * (c - 1) + j);
    let col: f64 = rows
        .iter()
        .map(|r| r[&format!("car_{c}_gap_{j}")].parse::<f64>().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(col, m["value"].as_f64().unwrap());
    for (c, car) in cars.iter().enumerate() {
        assert_eq!(car["ride"]["status"], "assessed", "car {}", c + 1);
        assert_eq!(car["ride"]["max_abs_accel"].as_f64().unwrap(), peaks[c]);
        // Per-car peak from the column itself.
        let col: f64 = rows
            .iter()
            .map(|r| {
                r[&format!("car_{}_body_accel", c + 1)]
                    .parse::<f64>()
                    .unwrap()
                    .abs()
            })
            .fold(0.0, f64::max);
        assert!(
            (col - peaks[c]).abs() <= 1e-12 * col.max(1e-30),
            "car {}: {col} vs {}",
            c + 1,
            peaks[c]
        );
    }
    let (psd, _) = csv_rows(&dir.join("out/psd.csv"));
    assert_eq!(
        &psd[3..],
        [
            "car_1_psd_g2_per_hz",
            "car_2_psd_g2_per_hz",
            "car_3_psd_g2_per_hz"
        ]
    );
    let report = std::fs::read_to_string(dir.join("out/report.html")).unwrap();
    assert!(
        report.contains("train of 3 EMS maglev cars") && report.contains("(worst)"),
        "report"
    );
    let out = stdout(&maglev(
        &[
            "run",
            "--scenario",
            &scenario_path("odu_train.toml"),
            "--set",
            "run.duration=1.0",
            "--out",
            "o2",
        ],
        &dir,
    ));
    assert!(out.contains("car 3: peak"), "{out}");
}

/// A car given by a vehicle file (here the ODU scenario itself: its [vehicle] and
/// [levitation]) is the same car as the scenario's own vehicle: the same numbers.
#[test]
fn a_car_from_a_vehicle_file_is_the_same_car() {
    let dir = tmp("train", "file");
    std::fs::copy(scenario_path("odu.toml"), dir.join("car.toml")).unwrap();
    std::fs::copy(scenario_path("odu_train.toml"), dir.join("train.toml")).unwrap();
    let sets = ["run.duration=1.0"];
    let a = run(&dir, "train.toml", &sets, "a");
    let b = run(
        &dir,
        "train.toml",
        &["run.duration=1.0", "train.cars[2].vehicle=\"car.toml\""],
        "b",
    );
    assert!(
        a.status.success() && b.status.success(),
        "{}{}",
        stderr(&a),
        stderr(&b)
    );
    let ta = std::fs::read(dir.join("a/timeseries.csv")).unwrap();
    let tb = std::fs::read(dir.join("b/timeseries.csv")).unwrap();
    assert!(ta == tb, "the file's car differs");
}

/// Bad trains: refused by key, exit 2, nothing written.
#[test]
fn bad_trains_are_refused_by_key() {
    let dir = tmp("train", "bad");
    let t = scenario_path("odu_train.toml");
    let cases: [(&[&str], &str, &str); 8] = [
        (
            &["train.cars[1].offset=5.0"],
            "train.cars[1].offset",
            "overlaps car 1",
        ),
        (
            &["train.cars[2].offset=10.0"],
            "train.cars[2].offset",
            "must be larger than car 2's",
        ),
        (
            &["train.cars[0].offset=1.0"],
            "train.cars[0].offset",
            "the first car is the train's reference",
        ),
        (
            &["train.couplers[1].rear=4"],
            "train.couplers[1].rear",
            "car 4 does not exist (the train has 3 cars",
        ),
        (
            &["train.couplers[0].rear=1"],
            "train.couplers[0].rear",
            "joins two different cars",
        ),
        (
            &["train.couplers[0].stiffness=-1.0"],
            "train.couplers[0].stiffness",
            "must be a finite number >= 0",
        ),
        (
            &["train.cars[1].vehicle=\"missing.toml\""],
            "train.cars[1].vehicle",
            "cannot read vehicle file",
        ),
        (
            &["train.cars[1].levitation.nominal_gap=0.01"],
            "train.cars[1].levitation.nominal_gap",
            "must equal the first car's",
        ),
    ];
    for (i, (sets, key, why)) in cases.iter().enumerate() {
        let out = format!("out{i}");
        let o = run(&dir, &t, sets, &out);
        assert_refused(&o, key, why);
        assert_nothing_written(&dir, &out);
    }
    // The standstill analysis takes one car.
    let o = maglev(&["stability", "--scenario", &t], &dir);
    assert_refused(&o, "train.cars", "maglev stability takes one car");
    // A car's own table: its problems are named under the car.
    std::fs::write(
        dir.join("inline.toml"),
        std::fs::read_to_string(&t).unwrap()
            + "\n[train.cars.vehicle]\nkind = \"maglev\"\n[train.cars.vehicle.body]\nmass = -1.0\n",
    )
    .unwrap();
    let o = run(&dir, "inline.toml", &[], "inline");
    assert_refused(&o, "train.cars[2].vehicle.body.pitch_inertia", "is required");
    assert_nothing_written(&dir, "inline");
    let o = run(
        &dir,
        "inline.toml",
        &["train.cars[2].vehicle.body.masss=1.0"],
        "inline",
    );
    assert_refused(&o, "train.cars[2].vehicle.body.masss", "unknown key");
    // A moving-force car.
    std::fs::write(
        dir.join("forces.toml"),
        "[vehicle]\nkind = \"moving_force\"\nforces = [{ offset = 0.0, force = 1e5 }]\n",
    )
    .unwrap();
    let o = run(
        &dir,
        "inline.toml",
        &["train.cars[1].vehicle=\"forces.toml\""],
        "mf",
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("train.cars[1].vehicle (") && stderr(&o).contains("maglev"),
        "{}",
        stderr(&o)
    );
    assert_nothing_written(&dir, "mf");
}
