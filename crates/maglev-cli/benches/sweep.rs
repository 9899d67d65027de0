//! Benchmarks of `maglev sweep`: a speed sweep of the built-in ODU maglev scenario on one thread
//! and on two (wall time of the whole command, files included). The 100-point figure in
//! BENCHMARKS.md is a timed command line; this bench keeps criterion's iterations short.

use criterion::{criterion_group, criterion_main, Criterion};
use maglev_cli::sweep::{self, Format, SweepArgs};
use maglev_cli::ScenarioArgs;

fn args(jobs: u16, out: std::path::PathBuf) -> SweepArgs {
    SweepArgs {
        scenario: ScenarioArgs {
            scenario: None,
            set: Vec::new(),
        },
        vary: vec!["motion.speed=20:34:2".into()],
        out: Some(out),
        force: true,
        jobs: Some(jobs),
        keep_series: false,
        shard: None,
        format: Format::Csv,
        allow_unstable: false,
        stats: None,
        quiet: true,
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    let dir = std::env::temp_dir().join(format!("maglev-sweep-bench-{}", std::process::id()));
    for jobs in [1, 2] {
        let a = args(jobs, dir.join(format!("jobs-{jobs}")));
        g.bench_function(format!("odu_8_speeds_jobs_{jobs}"), |b| {
            b.iter(|| sweep::sweep(&a).expect("sweep"))
        });
    }
    g.finish();
    std::fs::remove_dir_all(&dir).ok();
}

criterion_group!(benches, bench);
criterion_main!(benches);
