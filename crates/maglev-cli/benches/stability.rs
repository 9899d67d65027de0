//! Benchmarks of `maglev stability` over 100 positions of the ODU guideway (0 to 81 m in steps
//! of 0.81 m, 101 positions): the analysis alone (a static solution, the linear plant, its
//! eigenvalues and the least stable mode's participation at each position) and the whole
//! command's work with its output folder (stability.json, the map's CSV and its two figures as
//! SVG and PNG), for the paper's magnets (94 states) and the voltage coils of
//! scenarios/odu_voltage.toml (106 states). Issue 15 target: under 2 s.

use criterion::{criterion_group, criterion_main, Criterion};
use maglev_cli::output::Staging;
use maglev_cli::stability_cmd::analysis::Request;
use maglev_cli::stability_cmd::{files, StabilityArgs};
use maglev_cli::ScenarioArgs;

fn args(scenario: Option<&str>) -> StabilityArgs {
    StabilityArgs {
        scenario: ScenarioArgs {
            scenario: scenario.map(|f| {
                std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/")).join(f)
            }),
            set: Vec::new(),
        },
        at: None,
        positions: Some("0:81:0.81".into()),
        rigid_guideway: false,
        json: false,
        out: None,
        force: true,
        vary: None,
        pade_order: 4,
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("stability");
    g.sample_size(10);
    let dir = std::env::temp_dir().join(format!("maglev-stability-bench-{}", std::process::id()));
    for (name, file) in [("odu", None), ("odu_voltage", Some("odu_voltage.toml"))] {
        let a = args(file);
        g.bench_function(format!("{name}_101_positions"), |b| {
            b.iter(|| Request::parse(&a).expect("options").run().expect("analysis"))
        });
        let out = dir.join(name);
        g.bench_function(format!("{name}_101_positions_with_files"), |b| {
            b.iter(|| {
                let analysis = Request::parse(&a).expect("options").run().expect("analysis");
                let staging = Staging::new(&out, true).expect("staging");
                files::write(&staging, &analysis).expect("files");
                staging.commit().expect("commit")
            })
        });
    }
    g.finish();
    std::fs::remove_dir_all(&dir).ok();
}

criterion_group!(benches, bench);
criterion_main!(benches);
