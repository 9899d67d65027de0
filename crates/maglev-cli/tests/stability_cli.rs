//! `maglev stability` end to end: the JSON schema, the map over positions and the root locus
//! with their files, and bad input (exit 2, the option or key named, nothing written).

mod common;

use common::{assert_nothing_written, csv_rows, maglev, read_json, scenario_path, stderr, stdout, tmp};
use serde_json::Value;

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The keys of a JSON object, sorted.
fn keys(v: &Value) -> Vec<String> {
    let mut k: Vec<String> = v.as_object().expect("an object").keys().cloned().collect();
    k.sort();
    k
}

/// `{"positions": [{"position", "least_stable": {...}, "eigenvalues": [...]}], "verdict"}`,
/// exactly; the least stable eigenvalue is the first listed, the list is sorted by growth
/// rate, the shares sum to 1 and the damping ratio is `-Re / |lambda|`.
fn assert_schema(v: &Value, positions: usize) {
    assert_eq!(keys(v), ["positions", "verdict"]);
    assert!(["stable", "marginal", "unstable"].contains(&v["verdict"].as_str().unwrap()));
    let ps = v["positions"].as_array().unwrap();
    assert_eq!(ps.len(), positions);
    for p in ps {
        assert_eq!(keys(p), ["eigenvalues", "least_stable", "position"]);
        let l = &p["least_stable"];
        assert_eq!(
            keys(l),
            ["damping_ratio", "frequency_hz", "growth_rate", "participation"]
        );
        assert_eq!(keys(&l["participation"]), ["electrical", "guideway", "vehicle"]);
        let share: f64 = ["vehicle", "guideway", "electrical"]
            .iter()
            .map(|k| f(&l["participation"][k]))
            .sum();
        assert!((share - 1.0).abs() < 1e-9, "shares sum to {share}");
        let e = p["eigenvalues"].as_array().unwrap();
        assert!(e.len() > 10);
        for x in e {
            assert_eq!(keys(x), ["frequency_hz", "real"]);
        }
        let re: Vec<f64> = e.iter().map(|x| f(&x["real"])).collect();
        assert!(re.windows(2).all(|w| w[0] >= w[1]), "sorted from least stable");
        assert_eq!(f(&l["growth_rate"]), re[0]);
        assert_eq!(f(&l["frequency_hz"]), f(&e[0]["frequency_hz"]));
        let (g, w) = (re[0], 2.0 * std::f64::consts::PI * f(&e[0]["frequency_hz"]));
        assert!((f(&l["damping_ratio"]) + g / g.hypot(w)).abs() < 1e-12);
    }
}

/// One position of the built-in ODU scenario: the schema, stable (as `maglev modes` says),
/// 94 states (26 guideway modes and 21 vehicle DOFs); on rigid ground the vehicle's 42 (its
/// eigenvalues counted with their conjugates); nothing written without --out.
#[test]
fn one_position_json_has_the_schema() {
    let d = tmp("stability", "json");
    let o = maglev(&["stability", "--json", "--at", "40.5"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_schema(&v, 1);
    assert_eq!(v["verdict"], "stable");
    assert_eq!(f(&v["positions"][0]["position"]), 40.5);
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0, "nothing written");
    // The text table names the verdict and the model.
    let o = maglev(&["stability", "--at", "40.5"], &d);
    let text = stdout(&o);
    assert!(
        text.contains("94 states: 21 vehicle DOFs, 26 guideway modes"),
        "{text}"
    );
    assert!(text.contains("verdict: STABLE"), "{text}");
    // On rigid ground: the vehicle's 42 states.
    let o = maglev(&["stability", "--json", "--at", "40.5", "--rigid-guideway"], &d);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_schema(&v, 1);
    let n: usize = v["positions"][0]["eigenvalues"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| if f(&e["frequency_hz"]) > 0.0 { 2 } else { 1 })
        .sum();
    assert_eq!(n, 42);
}

/// The self-excitation case over a range of positions: the map's CSV and figures, the worst
/// position named (over an outer span, where the growth is largest), the verdict unstable;
/// stability.json is the --json object.
#[test]
fn map_over_positions_names_the_worst_position() {
    let d = tmp("stability", "map");
    let args = [
        "stability",
        "--set",
        "levitation.coil=\"voltage\"",
        "--set",
        "levitation.current_gain=10",
        "--set",
        "levitation.velocity_gain=150",
        "--positions",
        "0:81:4.5",
        "--out",
        "map",
    ];
    let o = maglev(&args, &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("19 positions"), "{text}");
    assert!(text.contains("verdict: UNSTABLE"), "{text}");
    let v = read_json(&d.join("map/stability.json"));
    assert_schema(&v, 19);
    assert_eq!(v["verdict"], "unstable");
    let (header, rows) = csv_rows(&d.join("map/stability_map.csv"));
    assert_eq!(
        header,
        [
            "position",
            "growth_rate",
            "frequency_hz",
            "damping_ratio",
            "vehicle",
            "guideway",
            "electrical"
        ]
    );
    assert_eq!(rows.len(), 19);
    let worst = rows
        .iter()
        .max_by(|a, b| {
            a["growth_rate"]
                .parse::<f64>()
                .unwrap()
                .total_cmp(&b["growth_rate"].parse().unwrap())
        })
        .unwrap();
    let x: f64 = worst["position"].parse().unwrap();
    assert!(text.contains(&format!("worst position: x = {x:.3} m")), "{text}");
    assert!(
        (9.0..=18.0).contains(&x) || (63.0..=72.0).contains(&x),
        "worst at {x}"
    );
    for fig in ["stability_map_damping", "stability_map_growth"] {
        for ext in ["svg", "png"] {
            assert!(d.join(format!("map/{fig}.{ext}")).is_file(), "{fig}.{ext}");
        }
    }
    // Written again into the same folder (a previous result).
    let o = maglev(&args, &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// A root locus against the current gain: the table per value, growth falling as the loop
/// stiffens, the figures; --json gives the schema per value.
#[test]
fn root_locus_against_the_current_gain() {
    let d = tmp("stability", "locus");
    let o = maglev(
        &[
            "stability",
            "--set",
            "levitation.coil=\"voltage\"",
            "--set",
            "levitation.velocity_gain=150",
            "--at",
            "13.5",
            "--vary",
            "levitation.current_gain=10,40,80",
            "--json",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(keys(&v), ["key", "locus"]);
    assert_eq!(v["key"], "levitation.current_gain");
    let locus = v["locus"].as_array().unwrap();
    assert_eq!(locus.len(), 3);
    let mut growth = Vec::new();
    for point in locus {
        growth.push(f(&point["positions"][0]["least_stable"]["growth_rate"]));
        let mut p = point.clone();
        p.as_object_mut().unwrap().remove("value");
        assert_schema(&p, 1);
    }
    assert!(
        growth[0] > 0.0 && growth[1] < 0.0 && growth[2] < growth[1],
        "{growth:?}"
    );
    assert_eq!(locus[0]["verdict"], "unstable");
    let dir = d.join("odu-stability");
    let (header, rows) = csv_rows(&dir.join("root_locus.csv"));
    assert_eq!(header[0], "levitation.current_gain");
    assert_eq!(rows.len(), 3);
    let (_, branches) = csv_rows(&dir.join("root_locus_branches.csv"));
    assert_eq!(branches.len(), 3 * 8);
    for fig in ["root_locus.png", "root_locus.svg", "root_locus_growth.png"] {
        assert!(dir.join(fig).is_file(), "{fig}");
    }
}

/// Bad input: exit 2, the option or key named in the message, nothing written.
#[test]
fn bad_input_is_named_and_nothing_is_written() {
    let d = tmp("stability", "bad");
    let cases: [(&[&str], &str); 9] = [
        (
            &["--vary", "levitation.no_such_gain=1,2"],
            "levitation.no_such_gain: unknown key",
        ),
        (
            &["--vary", "levitation.current_gain=1,,2"],
            "--vary levitation.current_gain=1,,2: empty value",
        ),
        (&["--pade-order", "-1"], "--pade-order: must be 1 to 12 (got -1)"),
        (&["--pade-order", "0"], "--pade-order: must be 1 to 12 (got 0)"),
        (
            &["--at", "81.5"],
            "--at: position 81.5 m is off the guideway (0 to 81 m)",
        ),
        (
            &["--positions", "-3:10:1"],
            "--positions: position -3 m is off the guideway",
        ),
        (&["--positions", "0:10"], "--positions 0:10: malformed range"),
        (
            &["--set", "motion.start=-5"],
            "motion.start: position -5 m is off the guideway (0 to 81 m); give --at X",
        ),
        (
            &[
                "--set",
                "levitation.coil=\"voltage\"",
                "--set",
                "levitation.current_gain=-3",
            ],
            "levitation.current_gain: must be a positive finite number",
        ),
    ];
    for (extra, want) in cases {
        let mut args = vec!["stability", "--out", "out"];
        args.extend_from_slice(extra);
        let o = maglev(&args, &d);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "{extra:?}: {}", stderr(&o));
        assert_nothing_written(&d, "out");
    }
    let o = maglev(
        &[
            "stability",
            "--scenario",
            &scenario_path("moving_force.toml"),
            "--out",
            "out",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("vehicle.kind: maglev stability needs"),
        "{}",
        stderr(&o)
    );
    assert_nothing_written(&d, "out");
}
