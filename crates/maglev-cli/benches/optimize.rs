//! Benchmark of `maglev optimize`: 200 evaluations of the built-in ODU scenario over 5 speeds
//! (`--case motion.speed=10:30:5`, 1000 runs), the particle swarm over the front and rear
//! secondary damping ratios for the least worst peak body acceleration (an optimum inside the
//! box, so that the swarm spends the whole budget and the work is fixed), on two threads; the
//! whole command with its files. Target (issue 18): under 10 s.

use criterion::{criterion_group, criterion_main, Criterion};
use maglev_cli::optimize::{self, search::Method, OptimizeArgs};
use maglev_cli::ScenarioArgs;
use std::time::Duration;

fn args(out: std::path::PathBuf) -> OptimizeArgs {
    OptimizeArgs {
        scenario: ScenarioArgs {
            scenario: None,
            set: Vec::new(),
        },
        param: vec![
            "vehicle.springs[0].damping_ratio+vehicle.springs[1].damping_ratio=0.05:3:log".into(),
            "vehicle.springs[2].damping_ratio+vehicle.springs[3].damping_ratio=0.05:3:log".into(),
        ],
        objective: "max_abs_body_accel".into(),
        maximize: false,
        constraint: vec!["min_gap>=0.007".into()],
        case: vec!["motion.speed=10:30:5".into()],
        aggregate: "worst".into(),
        method: Method::ParticleSwarm,
        budget: 200,
        seed: 1,
        jobs: Some(2),
        out: Some(out),
        force: true,
        allow_unstable: false,
        quiet: true,
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("optimize");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(1))
        .measurement_time(Duration::from_secs(60));
    let dir = std::env::temp_dir().join(format!("maglev-optimize-bench-{}", std::process::id()));
    let a = args(dir.join("odu"));
    g.bench_function("odu_200_evaluations_5_speeds_jobs_2", |b| {
        b.iter(|| optimize::optimize(&a).expect("optimize"))
    });
    g.finish();
    std::fs::remove_dir_all(&dir).ok();
}

criterion_group!(benches, bench);
criterion_main!(benches);
