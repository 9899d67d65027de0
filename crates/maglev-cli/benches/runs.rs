//! Benchmarks of whole runs: the time loop and the run's summary, as `maglev run` spends them
//! after building the model and checking the stability of its levitation (the vehicle's
//! eigen-analysis, done before the timed part here as there; timed on its own as
//! `odu_model_check`). Model assembly and output files are excluded. Figures are reported per
//! simulated second in BENCHMARKS.md.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use maglev_cli::scenario;
use maglev_core::guideway::profile::{Irregularity, Sides, Spectrum};
use maglev_core::model::Model;
use maglev_core::simulation::{Record, Simulation, Summary};

fn model(file: Option<&str>, sets: &[&str]) -> Model {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let path = file
        .map(|f| std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/")).join(f));
    let l = scenario::load(path.as_deref(), &sets).expect("scenario");
    Model::new(l.scenario).expect("model")
}

/// `m` and a record with room for its whole run, the memory already written once. The time
/// loop then records into mapped pages, as it does in every run after the first of a process
/// whatever the allocator did before: left to glibc, whether the record's 1.4 MB come back as
/// fresh pages (about 340 page faults, 1 ms, in the run) depends on what the previous
/// iteration freed, which differs between the cases compared (BENCHMARKS.md, issue 14).
fn with_record(m: Model) -> (Model, Record) {
    let mut record = Record::for_run(&m);
    record.data.resize(record.data.capacity(), 0.0);
    (m, record)
}

/// The whole run of `m` into `record` (what [`Simulation::run`] does into a record of its own),
/// the record handed back to be dropped outside the timing, as `run`'s output is.
fn run_into_record(m: Model, mut record: Record) -> (Summary, Record) {
    let (summary, failure) = Simulation::new(m).run_into(&mut record, |_| {});
    assert!(failure.is_none());
    (summary, record)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("runs");
    g.sample_size(10);
    // (name, scenario file, overrides): the ODU vehicle's weight as 12 moving forces at 20 m/s on
    // the ODU three-span continuous guideway, the same on the 60-span route, the full ODU
    // maglev run (21 vehicle DOFs, nonlinear levitation), and the same with voltage-driven
    // coils (issue 15: at least 300 times real time).
    let cases: [(&str, Option<&str>, &[&str]); 4] = [
        (
            "moving_force_3_spans_4.5s",
            Some("odu_route.toml"),
            &[
                "guideway.spans=[27.0, 27.0, 27.0]",
                "guideway.support=\"continuous\"",
                "run.duration=4.5",
            ],
        ),
        ("moving_force_60_spans_82s", Some("odu_route.toml"), &[]),
        ("odu_maglev_5.5s", None, &[]),
        ("odu_voltage_5.5s", Some("odu_voltage.toml"), &[]),
    ];
    // The model as `maglev run` has it when its time loop starts: built, its derived figures
    // (vehicle modes, the stability verdict) computed.
    let checked = |file, sets| {
        let m = model(file, sets);
        m.derived();
        m
    };
    for (name, file, sets) in cases {
        g.bench_function(name, |b| {
            b.iter_batched(
                || with_record(checked(file, sets)),
                |(m, record)| run_into_record(m, record),
                BatchSize::LargeInput,
            )
        });
    }
    // Issue 19: the 1000-span line of `long_line.toml` (continuous units of two, 100 m/s, 250 s
    // simulated), against `odu_maglev_5.5s` per simulated second. Its rows are counted into
    // the summary and dropped, as `maglev run` drops the columns it does not write (a record
    // in memory of its 1000 span columns would be 420 MB).
    struct Dropped;
    impl maglev_core::simulation::Recorder for Dropped {
        fn record(&mut self, row: &[f64]) {
            std::hint::black_box(row);
        }
    }
    g.bench_function("odu_maglev_long_line_1000_spans_250s", |b| {
        b.iter_batched(
            || checked(Some("long_line.toml"), &[]),
            |m| Simulation::new(m).run_into(&mut Dropped, |_| {}),
            BatchSize::LargeInput,
        )
    });
    // The same line crossed by the 3-car ODU train of `long_train.toml` (issue 19: per car and
    // simulated second at most 1.5 times `odu_maglev_5.5s`).
    g.bench_function("odu_train_3_cars_long_line_1000_spans_250s", |b| {
        b.iter_batched(
            || checked(Some("long_train.toml"), &[]),
            |m| Simulation::new(m).run_into(&mut Dropped, |_| {}),
            BatchSize::LargeInput,
        )
    });
    // The ODU run on the portable code path: the gain of the AVX2 path (one dispatch per step,
    // `solver::kernels::Simd`) shows as the difference, so that losing it cannot go unseen.
    g.bench_function("odu_maglev_5.5s_portable", |b| {
        b.iter_batched(
            || checked(None, &[]),
            |m| Simulation::new(m).portable().run(),
            BatchSize::LargeInput,
        )
    });
    // The ODU run over a random guideway (`german_low`, independent rails, seed 1): the cost of
    // the surface against `odu_maglev_5.5s` (issue 14: at most 10 % more).
    g.bench_function("odu_maglev_5.5s_irregular", |b| {
        b.iter_batched(
            || {
                let mut l = scenario::load(None, &[]).expect("scenario");
                let mut irr = Irregularity::new(Spectrum::GermanLow, 1);
                irr.sides = Sides::Independent;
                l.scenario.guideway.profile.irregularity = Some(irr);
                let m = Model::new(l.scenario).expect("model");
                m.derived();
                with_record(m)
            },
            |(m, record)| run_into_record(m, record),
            BatchSize::LargeInput,
        )
    });
    g.bench_function("odu_model_check", |b| {
        b.iter_batched(
            || model(None, &[]),
            |m| m.derived().vehicle_modes.as_ref().map(|v| v.is_unstable()),
            BatchSize::LargeInput,
        )
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
