//! Everything a run needs, as validated input: the guideway, the vehicle, its motion and the
//! time stepping. Files and defaults are the CLI's business; this is the library's input.

use crate::guideway::GuidewaySpec;
use crate::motion::Motion;
use crate::problem::{Checker, Problem};
use crate::vehicle::Vehicle;

/// Time stepping and output settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSettings {
    /// Simulated duration (s).
    pub duration: f64,
    /// Integration time step (s).
    pub time_step: f64,
    /// Interval between recorded rows (s); a whole multiple of the time step.
    pub output_interval: f64,
}

/// Everything a run needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Name (used for the default output folder).
    pub name: String,
    /// Guideway.
    pub guideway: GuidewaySpec,
    /// Vehicle.
    pub vehicle: Vehicle,
    /// Motion of the vehicle's reference point.
    pub motion: Motion,
    /// Time stepping.
    pub run: RunSettings,
}

impl RunSettings {
    /// Check the settings, adding each problem to `c`.
    pub fn validate(&self, c: &mut Checker) {
        c.positive("run.duration", self.duration);
        c.positive("run.time_step", self.time_step);
        c.positive("run.output_interval", self.output_interval);
        let (dt, oi) = (self.time_step, self.output_interval);
        if dt.is_finite() && oi.is_finite() && dt > 0.0 && oi > 0.0 {
            let ratio = oi / dt;
            if ratio.round() < 1.0 || (ratio - ratio.round()).abs() > 1e-6 * ratio {
                c.push(
                    "run.output_interval",
                    format!("must be a whole multiple of run.time_step ({dt} s)"),
                );
            }
            if self.duration.is_finite() && self.duration / dt > 1e9 {
                c.push(
                    "run.time_step",
                    "gives more than 1e9 steps for run.duration: use a larger step",
                );
            }
        }
    }

    /// Time steps between output rows.
    pub fn stride(&self) -> u64 {
        (self.output_interval / self.time_step).round() as u64
    }

    /// Time steps of the whole run (at least one).
    pub fn steps(&self) -> u64 {
        (self.duration / self.time_step - 1e-9).ceil().max(1.0) as u64
    }
}

/// What `run.duration = "auto"` adds after the vehicle has left the guideway, for the
/// guideway's free vibration and the vehicle's settling to show (s).
pub const AUTO_SETTLE_TIME: f64 = 1.0;

impl Scenario {
    /// The time (s) at which every load point of the vehicle has passed the guideway's far end,
    /// or `None` if the vehicle never gets there (speed 0, or the guideway is never left).
    pub fn exit_time(&self) -> Option<f64> {
        let end: f64 = self.guideway.spans.iter().sum();
        let (rear, _) = crate::interaction::load_offset_range(&self.vehicle);
        if !rear.is_finite() {
            return None;
        }
        self.motion.time_at((end - rear).max(self.motion.start()))
    }

    /// The duration `run.duration = "auto"` stands for: [`Scenario::exit_time`] (or, for a
    /// piecewise profile that comes to rest for good on the guideway, the time it does:
    /// [`Motion::rest_time`]) plus [`AUTO_SETTLE_TIME`], as a whole number of output intervals.
    pub fn auto_duration(&self) -> Option<f64> {
        let t = self.exit_time().or_else(|| self.motion.rest_time())? + AUTO_SETTLE_TIME;
        let oi = self.run.output_interval;
        Some(if oi > 0.0 && oi.is_finite() {
            (t / oi).ceil() * oi
        } else {
            t
        })
    }

    /// Every problem with the scenario's physical quantities, each naming its key.
    pub fn validate(&self) -> Vec<Problem> {
        let mut c = Checker::default();
        self.guideway.validate(&mut c);
        self.vehicle.validate(&mut c);
        self.motion.validate(&mut c);
        self.run.validate(&mut c);
        c.problems
    }
}
