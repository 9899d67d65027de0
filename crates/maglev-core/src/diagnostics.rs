//! Warnings about settings that make results suspect without making them invalid, from a
//! built [`Model`] and its derived figures ([`Derived`]); nothing is integrated in time.

use crate::model::{Derived, Model};
use crate::ride::{ISO_F_HI_HZ, ISO_F_LO_HZ};
use crate::vehicle::Vehicle;

/// Fewest time steps per period of the vehicle's highest natural frequency. Newmark average
/// acceleration is unconditionally stable, but its period error is about `(omega dt)^2 / 12`:
/// 6 steps per period keep it below 10 % for the stiffest vehicle mode (a magnet or bogie mode,
/// excited by every gap change). The guideway's highest retained modes answer the moving loads
/// almost statically and are not held to this (see the time-step study in docs/method.md: the
/// ODU run at 1 ms, 3.5 steps per period of its 290 Hz mode, is as accurate as at 0.5 ms).
pub const MIN_STEPS_PER_PERIOD: f64 = 6.0;

/// A setting that makes a result suspect, naming the scenario key to change.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Warning {
    /// Scenario key, e.g. `run.output_interval`.
    pub key: String,
    /// What is suspect and what to do.
    pub message: String,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.key, self.message)
    }
}

/// What the ride-quality evaluation of the body acceleration will ask of the record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PsdRequest {
    /// Frequency resolution wanted (Hz).
    pub resolution_hz: f64,
    /// Welch segment overlap fraction in [0, 1).
    pub overlap: f64,
    /// Highest frequency the PSD must reach (Hz).
    pub f_max_hz: f64,
}

impl Default for PsdRequest {
    /// The ISO 2631-1 band 0.5-80 Hz: a bin at its lower edge (0.5 Hz resolution) and the
    /// Nyquist frequency at or above its upper edge, with the ride module's default 50 % overlap.
    fn default() -> Self {
        Self {
            resolution_hz: ISO_F_LO_HZ,
            overlap: crate::ride::WelchOptions::default().overlap,
            f_max_hz: ISO_F_HI_HZ,
        }
    }
}

/// [`warnings_for`] with the default PSD request and the model's own derived figures.
pub fn warnings(model: &Model) -> Vec<Warning> {
    warnings_for(model, model.derived(), &PsdRequest::default())
}

/// Warnings about `model` (with figures `d` from [`Derived::of`]) for results that would be
/// suspect: recording too coarse for the PSD or the vehicle's modes, a record too short for
/// the PSD resolution, guideway modes cut off below the vehicle's frequencies, too few steps
/// per period, a levitation that cannot hold statically within its current limit, or an
/// unstable levitation loop.
pub fn warnings_for(model: &Model, d: &Derived, psd: &PsdRequest) -> Vec<Warning> {
    let sc = &model.scenario;
    let mut w = Vec::new();
    let mut warn = |key: &str, message: String| {
        w.push(Warning {
            key: key.into(),
            message,
        })
    };
    let run = &sc.run;
    let nyquist = 0.5 / run.output_interval;
    let has_body = !matches!(sc.vehicle, Vehicle::MovingForce(_));
    if has_body && nyquist < psd.f_max_hz {
        warn(
            "run.output_interval",
            format!(
                "{} s gives a Nyquist frequency of {nyquist:.4} Hz, below the {:.4} Hz the body-acceleration PSD must reach (ISO 2631-1 band top): use run.output_interval <= {} s",
                run.output_interval,
                psd.f_max_hz,
                0.5 / psd.f_max_hz
            ),
        );
    }
    let fv = d.vehicle_max_hz();
    if nyquist < fv {
        warn(
            "run.output_interval",
            format!(
                "{} s gives a Nyquist frequency of {nyquist:.4} Hz, below the vehicle's highest natural frequency ({fv:.4} Hz): the recorded signals alias it; use run.output_interval <= {:.3e} s",
                run.output_interval,
                0.5 / fv
            ),
        );
    }
    // Welch with the default rule keeps at least two overlapping segments: a segment of
    // 1 / resolution needs a record of (2 - overlap) / resolution.
    let needed = (2.0 - psd.overlap) / psd.resolution_hz;
    if has_body && run.duration < needed {
        warn(
            "run.duration",
            format!(
                "a {} s record is too short for a {} Hz PSD resolution (two overlapping Welch segments need {needed:.4} s): the lowest PSD bins are unresolved",
                run.duration, psd.resolution_hz
            ),
        );
    }
    let cutoff = sc.guideway.max_mode_frequency;
    // (A guideway keeping no mode is refused when the model is built.)
    if cutoff < fv {
        warn(
            "guideway.max_mode_frequency",
            format!(
                "guideway modes above {cutoff} Hz are dropped, below the vehicle's highest natural frequency ({fv:.4} Hz): the guideway cannot respond at the magnets' frequency; raise it to at least {:.0} Hz",
                fv.ceil()
            ),
        );
    }
    if fv > 0.0 && d.steps_per_period_at(fv) < MIN_STEPS_PER_PERIOD {
        warn(
            "run.time_step",
            format!(
                "{} s gives {:.1} steps per period of the vehicle's highest natural frequency ({:.4} Hz; period error {:.1} %): accuracy wants at least {MIN_STEPS_PER_PERIOD:.0}, i.e. run.time_step <= {:.3e} s",
                run.time_step,
                d.steps_per_period_at(fv),
                fv,
                100.0 * d.period_error_at(fv),
                1.0 / (MIN_STEPS_PER_PERIOD * fv)
            ),
        );
    }
    if let Vehicle::Maglev(_, lev) = &sc.vehicle {
        if let Some((j, op)) = d
            .magnets
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.bias_current.total_cmp(&b.1.bias_current))
        {
            if op.bias_current >= lev.max_current {
                warn(
                    "levitation.max_current",
                    format!(
                        "magnet {} needs a bias current of {:.4} A to carry its static load, at or above the limit of {} A: the run fails at t = 0",
                        j + 1,
                        op.bias_current,
                        lev.max_current
                    ),
                );
            }
        }
        if let Some(vm) = &d.vehicle_modes {
            if vm.is_unstable() {
                warn(
                    "levitation.proportional_gain",
                    format!(
                        "the linearised levitation loop is unstable (largest eigenvalue real part {:+.4} 1/s): the results show the instability, not a ride",
                        vm.max_real_part
                    ),
                );
            }
        }
    }
    w
}
