//! The timed part of `cargo bench --bench runs` (`odu_maglev_5.5s`) as a program: the ODU
//! model built and checked, then `timed_run` alone, for instruction counts that do not depend on
//! the machine's load: `valgrind --tool=callgrind --toggle-collect='*timed_run*'
//! target/release/examples/timeloop` (see BENCHMARKS.md).

use maglev_cli::scenario;
use maglev_core::model::Model;
use maglev_core::simulation::Simulation;
#[inline(never)]
fn timed_run(m: Model) -> usize {
    Simulation::new(m).run().record.data.len()
}
fn main() {
    let l = scenario::load(None, &[]).unwrap();
    let m = Model::new(l.scenario).unwrap();
    m.derived();
    println!("{}", timed_run(m));
}
