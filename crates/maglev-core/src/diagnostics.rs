//! Warnings about settings that make results suspect without making them invalid, from a
//! built [`Model`] and its derived figures ([`Derived`]); nothing is integrated in time.

use crate::model::{Derived, Model};
use crate::motion::Motion;
use crate::ride::{ISO_F_HI_HZ, ISO_F_LO_HZ};
use crate::scenario::Scenario;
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
/// per period, a random surface irregularity too short to be resolved at the run's speed, a
/// levitation that cannot hold statically within its current limit, or an unstable levitation
/// loop.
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
    if let Some(t) = sc.vehicle.train() {
        // Each controller time constant once: each car's, then its magnets' own.
        let mut all = Vec::new();
        for (c, car) in t.cars.iter().enumerate() {
            let p = t.key_prefix(c);
            all.push((format!("{p}levitation"), car.levitation));
            for (j, m) in car.vehicle.magnets.iter().enumerate() {
                if let Some(l) = &m.levitation {
                    all.push((format!("{p}vehicle.magnets[{j}].levitation"), *l));
                }
            }
        }
        for (prefix, l) in &all {
            let ctl = &l.controller;
            for (key, value, what) in [
                (
                    "rate_filter",
                    ctl.rate_filter,
                    "the gap-rate filter's time constant",
                ),
                ("delay", ctl.delay, "the command's delay"),
            ] {
                if value > 0.0 && value < 2.0 * run.time_step {
                    warn(
                        &format!("{prefix}.{key}"),
                        format!(
                            "{what} ({value} s) is shorter than two time steps (run.time_step = {} s): the step does not resolve it; use run.time_step <= {} s",
                            run.time_step,
                            0.5 * value
                        ),
                    );
                }
            }
        }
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
    // A moving vehicle should leave the guideway before the run ends: otherwise the last spans
    // are not crossed (no DAF) and the exit, often the largest body acceleration, is missed.
    // A profile that brings the vehicle to rest on the guideway for good is not warned about.
    if sc.motion.final_speed() > 0.0 || sc.exit_time().is_some() {
        let leaves = sc.exit_time().filter(|t| t.is_finite());
        if leaves.is_none_or(|t| t > run.duration * (1.0 + 1e-9)) {
            let when = leaves.map_or("never, at this speed profile".to_string(), |t| {
                format!("at t = {t:.3} s")
            });
            let first_missed = model
                .guideway
                .spans
                .iter()
                .position(|sp| {
                    sc.motion.position(run.duration) + model.interaction().offset_range().0
                        < sp.start + sp.length
                })
                .map_or(0, |k| k + 1);
            warn(
                "run.duration",
                format!(
                    "{} s ends before the vehicle has left the guideway (it leaves {when}): spans from {first_missed} on are not crossed whole, so their dynamic amplification is not reported, and the exit from the guideway (often the largest body acceleration) is not in the record; use run.duration = \"auto\"{}",
                    run.duration,
                    sc.auto_duration().map_or(String::new(), |d| format!(" ({d:.3} s)"))
                ),
            );
        }
    }
    // A load point that never comes over the guideway during the run (a magnet placed 1000 m
    // from its bogie) runs on the rigid ground: say so, with its path.
    let end = model.guideway.total_length();
    let (x0, x1) = (sc.motion.position(0.0), sc.motion.position(run.duration));
    let never = |o: f64| x1 + o < 0.0 || x0 + o > end;
    match &sc.vehicle {
        Vehicle::Maglev(..) | Vehicle::Train(_) => {
            let t = sc.vehicle.train().expect("a maglev");
            for (j, p) in model.interaction().magnets().iter().enumerate() {
                let c = p.centre();
                if never(c) {
                    warn(
                        &t.magnet_key(j, "x"),
                        format!(
                            "magnet {} ({c} m from the reference point) is never over the guideway during the run (its path {:.3} to {:.3} m, the guideway 0 to {end} m): it levitates over rigid ground the whole time; positions are in m",
                            j + 1,
                            x0 + c,
                            x1 + c
                        ),
                    );
                }
            }
        }
        Vehicle::MovingForce(forces) => {
            for (i, f) in forces.iter().enumerate() {
                if never(f.offset) {
                    warn(
                        &format!("vehicle.forces[{i}].offset"),
                        format!(
                            "the force is never on the guideway during the run (its path {:.3} to {:.3} m, the guideway 0 to {end} m)",
                            x0 + f.offset,
                            x1 + f.offset
                        ),
                    );
                }
            }
        }
        Vehicle::SprungMass(_) => {}
    }
    for (key, message) in plausibility(sc) {
        warn(&key, message);
    }
    for (key, message) in unresolved_irregularity(sc) {
        warn(key, message);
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
    if let Some(t) = sc.vehicle.train() {
        // Named as the run's failure check names it: the first magnet (in numbering order) over
        // the limit, with how many are.
        let over: Vec<usize> = (0..d.magnets.len())
            .filter(|&j| d.magnets[j].bias_current >= t.levitation_of(j).max_current)
            .collect();
        if let Some(&j) = over.first() {
            let others = match over.len() {
                1 => String::new(),
                n => format!(" (and {} more of the {n} magnets over the limit)", n - 1),
            };
            let (c, _) = t.magnet_car(j);
            warn(
                &format!("{}levitation.max_current", t.key_prefix(c)),
                format!(
                    "magnet {} needs a bias current of {:.4} A to carry its static load{others}, at or above the limit of {} A: the run fails at t = 0",
                    j + 1,
                    d.magnets[j].bias_current,
                    t.levitation_of(j).max_current
                ),
            );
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

/// The random irregularity's shortest wavelength at the run's speed: its temporal frequency
/// `f = v / wavelength_min` (Hz) above the output's Nyquist frequency (the recorded surface
/// and response alias it), or with fewer than [`MIN_STEPS_PER_PERIOD`] time steps per period
/// (the integration smooths it away). Each names the keys that resolve it.
fn unresolved_irregularity(sc: &Scenario) -> Vec<(&'static str, String)> {
    let mut out = Vec::new();
    let Some(irr) = sc
        .guideway
        .profile
        .irregularity
        .as_ref()
        .filter(|i| i.scale != 0.0)
    else {
        return out;
    };
    let v = sc.motion.max_speed().abs();
    let which = match sc.motion {
        Motion::HoldRampCruise(_) => "motion.speed",
        Motion::Piecewise(_) => "the profile's top speed",
    };
    let f = v / irr.wavelength_min;
    if !(f.is_finite() && f > 0.0) {
        return out;
    }
    let run = &sc.run;
    let nyquist = 0.5 / run.output_interval;
    let head = format!(
        "the irregularity's shortest wavelength, {} m, passes at {f:.4} Hz at {v} m/s ({which})",
        irr.wavelength_min
    );
    if f > nyquist {
        out.push((
            "guideway.irregularity.wavelength_min",
            format!(
                "{head}, above the output's Nyquist frequency {nyquist:.4} Hz (run.output_interval = {} s): the recorded signals alias it; use run.output_interval <= {:.3e} s or guideway.irregularity.wavelength_min >= {:.4} m",
                run.output_interval,
                0.5 / f,
                2.0 * v * run.output_interval
            ),
        ));
    }
    let steps = 1.0 / (f * run.time_step);
    if steps < MIN_STEPS_PER_PERIOD {
        out.push((
            "guideway.irregularity.wavelength_min",
            format!(
                "{head}, with {steps:.1} time steps per period (run.time_step = {} s): accuracy wants at least {MIN_STEPS_PER_PERIOD:.0}; use run.time_step <= {:.3e} s or guideway.irregularity.wavelength_min >= {:.4} m",
                run.time_step,
                1.0 / (MIN_STEPS_PER_PERIOD * f),
                MIN_STEPS_PER_PERIOD * v * run.time_step
            ),
        ));
    }
    out
}

/// Values that are valid but implausible for their unit, each with its key and a message naming
/// the likely slip (`levitation.nominal_gap = 7.62`: mm given for m).
pub fn plausibility(sc: &Scenario) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let g = &sc.guideway;
    let mut check = |key: String, v: f64| {
        if let Some(m) = implausible(&key, v) {
            out.push((key, m));
        }
    };
    for (i, &l) in g.spans.iter().enumerate() {
        check(format!("guideway.spans[{i}]"), l);
    }
    check("guideway.youngs_modulus".into(), g.section.youngs_modulus);
    check("guideway.density".into(), g.section.density);
    match &sc.vehicle {
        Vehicle::MovingForce(_) => {}
        Vehicle::SprungMass(s) => check("vehicle.mass".into(), s.mass),
        Vehicle::Maglev(..) | Vehicle::Train(_) => {
            let t = sc.vehicle.train().expect("a maglev");
            for (c, car) in t.cars.iter().enumerate() {
                let (p, v, lev) = (t.key_prefix(c), &car.vehicle, &car.levitation);
                check(format!("{p}vehicle.body.mass"), v.body.mass);
                for (i, b) in v.bogies.iter().enumerate() {
                    check(format!("{p}vehicle.bogies[{i}].mass"), b.mass);
                }
                for (j, m) in v.magnets.iter().enumerate() {
                    check(format!("{p}vehicle.magnets[{j}].mass"), m.mass);
                    check(format!("{p}vehicle.magnets[{j}].x"), m.x);
                }
                check(format!("{p}levitation.nominal_gap"), lev.nominal_gap);
                check(format!("{p}levitation.max_gap"), lev.max_gap);
            }
        }
    }
    out
}

/// Why `value` is implausible for `key` (a scenario key, indices allowed), if it is: a gap over
/// 0.1 m, a span under 1 m, a mass under 1 kg, a modulus under 1e8 Pa, a density under
/// 100 kg/m3 or a magnet more than 50 m from its bogie, each with the unit slip it suggests.
pub fn implausible(key: &str, value: f64) -> Option<String> {
    let leaf = key.rsplit('.').next().unwrap_or(key);
    let (why, fix) = if (leaf == "nominal_gap" || leaf == "max_gap") && value > 0.1 {
        (
            "an EMS air gap is a few millimetres",
            format!("{value} mm = {} m", value * 1e-3),
        )
    } else if key.starts_with("guideway.spans") && value < 1.0 {
        (
            "a guideway span is metres long",
            format!("{value} km = {} m", value * 1e3),
        )
    } else if leaf == "mass" && value < 1.0 {
        (
            "a vehicle part weighs kilograms to tonnes",
            format!("{value} t = {} kg", value * 1e3),
        )
    } else if leaf == "youngs_modulus" && value < 1e8 {
        (
            "a structural modulus is tens of GPa",
            format!("{value} GPa = {:e} Pa", value * 1e9),
        )
    } else if leaf == "density" && value < 100.0 {
        (
            "concrete and steel are 2400 to 7850 kg/m3",
            format!("{value} t/m3 = {} kg/m3", value * 1e3),
        )
    } else if key.starts_with("vehicle.magnets") && leaf == "x" && value.abs() > 50.0 {
        (
            "a magnet sits within a few metres of its bogie's centre",
            format!("{value} mm = {} m", value * 1e-3),
        )
    } else {
        return None;
    };
    Some(format!(
        "{value} is implausible: {why}, and the unit is SI (did you mean {fix}?)"
    ))
}
