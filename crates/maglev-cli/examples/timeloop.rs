//! The timed part of `cargo bench --bench runs` (`odu_maglev_5.5s`) as a program: the ODU
//! model built and checked, then `timed_run` alone, for instruction counts that do not depend on
//! the machine's load: `valgrind --tool=callgrind --toggle-collect='*timed_run*'
//! target/release/examples/timeloop [irregular] [KEY=VALUE ...]` (see BENCHMARKS.md). With
//! `irregular`, the same run over a `german_low` guideway (independent rails, seed 1); each
//! `KEY=VALUE` is a `--set` (`levitation.coil="voltage"`: the voltage-driven coils); a
//! `PATH.toml` argument runs that scenario instead of the built-in one.

use maglev_cli::scenario;
use maglev_core::guideway::profile::{Irregularity, Sides, Spectrum};
use maglev_core::model::Model;
use maglev_core::simulation::Simulation;

#[inline(never)]
fn timed_run(m: Model) -> usize {
    Simulation::new(m).run().record.data.len()
}

fn main() {
    let sets: Vec<String> = std::env::args().skip(1).filter(|a| a.contains('=')).collect();
    // A scenario file (an argument ending in .toml) instead of the built-in ODU scenario.
    let path = std::env::args().skip(1).find(|a| a.ends_with(".toml"));
    let mut l = scenario::load(path.as_deref().map(std::path::Path::new), &sets).unwrap();
    if std::env::args().any(|a| a == "irregular") {
        let mut irr = Irregularity::new(Spectrum::GermanLow, 1);
        irr.sides = Sides::Independent;
        l.scenario.guideway.profile.irregularity = Some(irr);
    }
    let m = Model::new(l.scenario).unwrap();
    m.derived();
    println!("{}", timed_run(m));
}
