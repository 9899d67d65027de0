//! The real `maglev` binary: outputs, messages and exit codes.

mod common;

use common::{assert_no_staging_folder, maglev, read_json, scenario_path, stderr, tmp};

#[test]
fn run_writes_timeseries_and_summary() {
    let d = tmp("cli", "run");
    let o = maglev(
        &[
            "run",
            "--quiet",
            "--scenario",
            &scenario_path("moving_force.toml"),
            "--out",
            "mf",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let csv = std::fs::read_to_string(d.join("mf/timeseries.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header, ["time", "position", "speed", "deflection_mid_1"]);
    let rows = csv.lines().count() - 1;
    assert_eq!(rows, 601, "0.6 s at 1 ms plus t = 0");
    let s = read_json(&d.join("mf/summary.json"));
    assert_eq!(s["status"], "ok");
    let daf = s["spans"][0]["dynamic_amplification"].as_f64().unwrap();
    // Fryba, alpha = 0.5 undamped: 1.7054 (docs/benchmarks.md, B1).
    assert!((daf - 1.7054).abs() < 0.005, "DAF {daf}");
    // No staging folder left behind.
    assert_no_staging_folder(&d);
}

#[test]
fn modes_json_has_ascending_guideway_and_labelled_vehicle_modes() {
    let d = tmp("cli", "modes");
    let o = maglev(&["modes", "--json"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let f: Vec<f64> = v["guideway"]["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(f.windows(2).all(|w| w[0] <= w[1]) && f.len() > 3);
    // Three-span continuous beam: the first mode is the simply supported span's (notes B4).
    assert!((f[0] - 3.405).abs() < 0.01, "{}", f[0]);
    let labels: Vec<&str> = v["vehicle"]["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["label"].as_str().unwrap())
        .collect();
    for l in ["heave", "pitch", "roll"] {
        assert_eq!(labels.iter().filter(|x| **x == l).count(), 1, "{labels:?}");
    }
    assert_eq!(labels.len(), 21);
    assert_eq!(v["vehicle"]["stable"], true);
}

#[test]
fn readme_scenario_reference_matches_the_parser() {
    let readme = std::fs::read_to_string(format!("{}/../../README.md", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let a = readme.find("<!-- keys:begin -->\n").unwrap() + "<!-- keys:begin -->\n".len();
    let b = readme.find("<!-- keys:end -->").unwrap();
    assert_eq!(
        &readme[a..b],
        maglev_cli::scenario::keys_markdown(),
        "regenerate with `maglev keys`"
    );
}

#[test]
fn bad_input_names_the_key_and_exits_2() {
    let d = tmp("cli", "bad");
    std::fs::write(d.join("syntax.toml"), "[guideway]\nspans = [27.0\n").unwrap();
    let o = maglev(&["run", "--scenario", "syntax.toml"], &d);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("syntax.toml") && stderr(&o).contains("line 2"),
        "{}",
        stderr(&o)
    );

    let o = maglev(
        &[
            "run",
            "--scenario",
            &scenario_path("moving_force.toml"),
            "--set",
            "guideway.area=0.0",
            "--set",
            "guideway.densty=1.0",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("guideway.densty: unknown key (did you mean `guideway.density`?)"),
        "{e}"
    );

    let o = maglev(
        &[
            "run",
            "--scenario",
            &scenario_path("moving_force.toml"),
            "--set",
            "guideway.area=0.0",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("guideway.area: must be a positive finite number (got 0)"),
        "{}",
        stderr(&o)
    );

    let o = maglev(&["run", "--scenario", "missing.toml"], &d);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("missing.toml"));

    let o = maglev(&["run", "--set", "vehicle.magnets[0].bogie=5"], &d);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("vehicle.magnets[0].bogie: bogie 5 does not exist"),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("panicked"));
    // Nothing written on bad input.
    assert!(!d.join("odu").exists());
}

#[test]
fn existing_foreign_folder_is_not_overwritten_without_force() {
    let d = tmp("cli", "foreign");
    std::fs::create_dir_all(d.join("keep")).unwrap();
    std::fs::write(d.join("keep/notes.txt"), "mine").unwrap();
    let args = [
        "run",
        "--quiet",
        "--scenario",
        &scenario_path("moving_force.toml"),
        "--out",
        "keep",
    ];
    let o = maglev(&args, &d);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--force"));
    assert!(d.join("keep/notes.txt").exists());
    let mut forced = args.to_vec();
    forced.push("--force");
    assert_eq!(maglev(&forced, &d).status.code(), Some(0));
    assert!(!d.join("keep/notes.txt").exists() && d.join("keep/summary.json").exists());
    // A previous result is replaced whole without --force.
    assert_eq!(maglev(&args, &d).status.code(), Some(0));
}

/// The fuzzer starts from the shipped scenarios: its seed corpus is a copy of `scenarios/`, kept
/// the same file for file (a drifted seed fuzzes a scenario nobody ships).
#[test]
fn fuzz_seeds_are_the_shipped_scenarios() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let names = |dir: &str| {
        let mut v: Vec<String> = std::fs::read_dir(root.join(dir))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".toml"))
            .collect();
        v.sort();
        v
    };
    assert_eq!(
        names("fuzz/seeds"),
        names("scenarios"),
        "copy scenarios/*.toml to fuzz/seeds/"
    );
    for n in names("scenarios") {
        let a = std::fs::read(root.join("scenarios").join(&n)).unwrap();
        let b = std::fs::read(root.join("fuzz/seeds").join(&n)).unwrap();
        assert!(a == b, "fuzz/seeds/{n} differs from scenarios/{n}: copy it again");
    }
}
