//! The library functions the Python package calls give what the binary writes: the sweep table
//! of `maglev_cli::sweep::points` is `maglev sweep`'s `sweep.csv` byte for byte, and
//! `commands::write_run` writes the files of `maglev run` byte for byte.

mod common;
use common::{maglev, scenario_path, tmp};
use maglev_cli::outcome::Format;
use maglev_cli::{commands, scenario};
use maglev_core::simulation::Simulation;
use std::path::Path;

#[test]
fn points_table_is_the_sweep_csv() {
    let dir = tmp("library", "sweep");
    let sc = scenario_path("moving_force.toml");
    let out = maglev(
        &[
            "sweep",
            "--scenario",
            &sc,
            "--set",
            "run.duration=0.5",
            "--vary",
            "motion.speed=40:120:40",
            "--vary",
            "guideway.elements_per_span=4,8",
            "--jobs",
            "2",
            "--quiet",
            "--out",
            "s",
        ],
        &dir,
    );
    assert!(out.status.success(), "{}", common::stderr(&out));
    let (text, source, stem) = scenario::read_source(Some(Path::new(&sc))).unwrap();
    let p = maglev_cli::sweep::points::Points::new(
        text,
        source,
        stem,
        scenario::base_dir(Some(Path::new(&sc))).to_path_buf(),
        vec!["run.duration=0.5".into()],
        &[
            "motion.speed=40:120:40".into(),
            "guideway.elements_per_span=4,8".into(),
        ],
        false,
    )
    .unwrap();
    assert_eq!(p.len(), 6);
    let runs: Vec<usize> = (0..p.len()).rev().collect();
    let table = p.table(p.run_many(&runs, Some(2)).unwrap()).unwrap();
    let csv = std::fs::read_to_string(dir.join("s/sweep.csv")).unwrap();
    assert_eq!(table.csv(), csv);
}

#[test]
fn write_run_writes_what_maglev_run_writes() {
    let dir = tmp("library", "run");
    let sc = scenario_path("moving_force.toml");
    let out = maglev(
        &[
            "run",
            "--scenario",
            &sc,
            "--quiet",
            "--format",
            "both",
            "--out",
            "cli",
        ],
        &dir,
    );
    assert!(out.status.success(), "{}", common::stderr(&out));
    let loaded = scenario::load(Some(Path::new(&sc)), &[]).unwrap();
    let model = commands::build(&loaded).unwrap();
    let modes = commands::modes_json(&loaded, &model);
    let ops = model.operating_points.clone();
    let res = Simulation::new(model).run();
    let (summary, _) = commands::run_summary(&loaded, &res, &ops);
    let written =
        commands::write_run(&dir.join("lib"), false, &loaded, &res, &ops, &modes, Format::Both).unwrap();
    assert_eq!(written, dir.join("lib"));
    let mut names: Vec<String> = std::fs::read_dir(dir.join("cli"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert!(names.len() > 5, "{names:?}");
    for n in &names {
        let a = std::fs::read(dir.join("cli").join(n)).unwrap();
        let b = std::fs::read(dir.join("lib").join(n)).unwrap_or_else(|e| panic!("{n}: {e}"));
        assert!(a == b, "{n} differs");
    }
    let on_disk: serde_json::Value = common::read_json(&dir.join("cli/summary.json"));
    assert_eq!(summary, on_disk);
}
