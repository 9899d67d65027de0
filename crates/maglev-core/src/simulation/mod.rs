//! The time loop: steps a [`Model`] from its static equilibrium at t = 0 to the end of the run
//! (or its first physical failure), hands every output row to a [`Recorder`], and sums the run
//! up ([`Summary`]).
//!
//! One step, in order: the interaction writes the loads and connectors for the step's end
//! time; the solver takes the step (both compiled for AVX2 when the CPU has it, see
//! [`Simd`]); the magnets are checked against their limits; every `stride` steps a row is
//! recorded.
//!
//! | module | holds |
//! |---|---|
//! | [`recorder`] | the [`Recorder`] trait and the in-memory [`Record`] |
//! | [`summary`] | the run's extremes and the static reference of its DAFs |
//! | `failure` | physical failures, naming the magnet and where it is |

mod failure;
pub mod oscillation;
pub mod recorder;
pub mod summary;

pub use failure::Failure;
pub use oscillation::{gap_oscillation, Oscillation};
pub use recorder::{Record, Recorder};
pub use summary::{place, static_midspan_deflections, CarSummary, Peak, SpanSummary, Summary};

use crate::guideway::Guideway;
use crate::interaction::{Interaction, Laws};
use crate::model::Model;
use crate::motion::Motion;
use crate::solver::kernels::{Kernel, Simd};
use crate::solver::{CoupledSystem, StepError};
use summary::Extremes;

/// Result of a run: the signals, the summary, and the failure if the run stopped early.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutput {
    /// Signals.
    pub record: Record,
    /// Scalars.
    pub summary: Summary,
    /// `None` if the run completed.
    pub failure: Option<Failure>,
}

/// Progress report passed to the observer of [`Simulation::run_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Simulated time (s).
    pub time: f64,
    /// Run duration (s).
    pub duration: f64,
    /// Vehicle speed (m/s).
    pub speed: f64,
}

/// One time step as a [`Kernel`]: the interaction writes loads and connectors for the step's
/// end time, then the solver steps.
struct Step<'a> {
    motion: &'a Motion,
    interaction: &'a mut Interaction,
    guideway: &'a Guideway,
    system: &'a mut CoupledSystem<Laws>,
}

impl Kernel for Step<'_> {
    type Output = Result<(), StepError>;
    #[inline(always)]
    fn run(self) -> Self::Output {
        self.interaction
            .prepare_step(self.motion, self.guideway, self.system);
        self.system.step()
    }
}

/// A run of a model.
pub struct Simulation {
    model: Model,
    simd: Simd,
}

impl Simulation {
    /// A run of `model` from its static equilibrium, compiled for AVX2 where the CPU has it.
    pub fn new(model: Model) -> Self {
        Self {
            model,
            simd: Simd::detect(),
        }
    }

    /// The same run on the portable code path (the same results bit for bit; for comparison).
    pub fn portable(mut self) -> Self {
        self.simd = Simd::portable();
        self
    }

    /// Run to the end (or the first physical failure), recording in memory.
    pub fn run(self) -> RunOutput {
        self.run_with(|_| {})
    }

    /// [`Simulation::run`], calling `observer` about every 1% of the duration.
    pub fn run_with(self, observer: impl FnMut(Progress)) -> RunOutput {
        let mut record = Record::for_run(&self.model);
        let (summary, failure) = self.run_into(&mut record, observer);
        RunOutput {
            record,
            summary,
            failure,
        }
    }

    /// Run, handing every row to `recorder`; returns the summary and the failure, if any.
    pub fn run_into(
        mut self,
        recorder: &mut impl Recorder,
        mut observer: impl FnMut(Progress),
    ) -> (Summary, Option<Failure>) {
        let model = &mut self.model;
        let channels = model.channels().to_vec();
        recorder.start(&channels);
        let mut extremes = Extremes::new(&channels);
        let mut row = vec![0.0; channels.len()];
        model.write_row(&mut row);
        recorder.record(&row);
        extremes.add(&row);
        let limits = failure::Limits::of(model);
        let mut failure = failure::check_failure(model, limits.as_ref());
        let n_steps = model.n_steps();
        let stride = model.stride();
        let report_every = (n_steps / 100).max(1);
        let duration = model.scenario.run.duration;
        let simd = self.simd;
        let mut step = 0;
        // Steps to the next output row and the next progress report (no division per step).
        let (mut to_row, mut to_report) = (stride, report_every);
        while failure.is_none() && step < n_steps {
            let t_new = model.system.next_time();
            let stepped = simd.run(Step {
                motion: &model.scenario.motion,
                interaction: &mut model.interaction,
                guideway: &model.guideway,
                system: &mut model.system,
            });
            if let Err(e) = stepped {
                failure = Some(failure::step_failure(model, &e, t_new));
                break;
            }
            step += 1;
            failure = failure::check_failure(model, limits.as_ref());
            to_row -= 1;
            if to_row == 0 || failure.is_some() {
                to_row = stride;
                model.write_row(&mut row);
                // A row that is not finite everywhere is dropped.
                if row.iter().fold(true, |ok, v| ok & v.is_finite()) {
                    recorder.record(&row);
                    extremes.add(&row);
                }
            }
            to_report -= 1;
            if to_report == 0 {
                to_report = report_every;
                observer(Progress {
                    time: t_new,
                    duration,
                    speed: model.scenario.motion.speed_at(t_new),
                });
            }
        }
        (extremes.summary(model), failure)
    }

    /// The model being run.
    pub fn model(&self) -> &Model {
        &self.model
    }
}
