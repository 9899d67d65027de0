//! Magnets with internal state: a voltage-driven coil and a controller that filters,
//! integrates, senses the magnet's absolute motion and delays its command.
//!
//! Per magnet, over a step of `h` from the committed state (subscript 0) to trial end values
//! `(g, g')` (subscript 1):
//!
//! * gap-rate filter (time constant `tau`, trapezoidal): `y1 = ((1 - a) y0 + a (g'0 + g'1)) / (1 + a)`,
//!   `a = h / (2 tau)`; `y = g'` without a filter;
//! * integrator (trapezoidal): `z1 = z0 + h (e0 + e1) / 2`, `e = g - g0`, held while the command is
//!   at or below 0 with `e1 < 0`, or at or above `max_current` with `e1 > 0` (anti-windup);
//! * command: `c = I0 + kp e + kd y + ki z + kv v_abs + ka a_abs`, with the magnet's absolute
//!   velocity and acceleration (positive downward) sensed at the end of the last accepted step;
//! * delay `D`: `I_ref(t) = c(t - D)`, linear between the commands of the steps around `t - D`;
//! * coil: ideal current `I = max(0, I_ref)`; or the flux `Phi = L(g) I`, `L = L_s + 2 C / g`,
//!   by the implicit midpoint rule `Phi1 - Phi0 = h (V - R Im)` with `Im = (I0 + I1) / 2` and
//!   `V = R Im + k_I (Iref_m - Im)` saturated at `+-V_max`, then `I1 >= 0`. This rule conserves
//!   energy step by step: `h V Im = h R Im^2 + [L I^2 / 2]_0^1 + C I0 I1 (g0 - g1) / (g0 g1)`, the
//!   last term the mechanical work of a force between `C (I0/g0)^2` and `C (I1/g1)^2`; and as
//!   `k_I -> infinity` it tracks the command exactly;
//! * force `F = C (I1 / g1)^2`, with the derivatives of this whole map in `(g1, g'1)` (the
//!   consistent tangent).
//!
//! The static state is the steady state: `I = I_ref = c`, `V = R I`, `y = 0`, every past command
//! equal. With an integrator the static gap is the nominal one (the integrator removes the
//! error): the static solution then holds each magnet at `g0` by a stiff penalty and sets the
//! integrator to give the current that carries its load there.

use super::law::{cut, Pd};
use super::{Coil, CoilModel, Controller, Levitation, OperatingPoint};
use crate::solver::{ConnectorLaws, Force};
use std::cell::Cell;
use std::collections::VecDeque;

/// Penalty stiffness of the static solution of a magnet with an integrator, relative to its
/// control stiffness: the static gap is within a thousandth of the PD law's error of `g0`.
const INTEGRAL_PENALTY: f64 = 1e3;

/// The law of one magnet with coil and controller state.
#[derive(Debug, Clone, PartialEq)]
pub struct CoilLaw {
    pd: Pd<f64>,
    coil: Coil,
    ctl: Controller,
    /// Static force at the operating point (N), for the penalty of the static solution.
    f0: f64,
    /// Control stiffness `2 C I0 kp / g0^2` (N/m).
    control_stiffness: f64,
    /// Upper current limit of the anti-windup (A).
    max_current: f64,
}

/// The committed state of one magnet.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CoilState {
    /// Gap (m) and gap rate (m/s) at the last accepted step.
    pub gap: f64,
    /// Gap rate (m/s).
    pub rate: f64,
    /// Coil current (A).
    pub current: f64,
    /// Supply voltage over the last step (V; `R I` for an ideal current source at rest).
    pub voltage: f64,
    /// Filtered gap rate (m/s).
    pub filtered_rate: f64,
    /// Integral of the gap error (m s).
    pub integral: f64,
    /// The controller's command before the delay (A).
    pub command: f64,
    /// The current reference after the delay (A).
    pub reference: f64,
    /// Sensed absolute velocity (m/s) and acceleration (m/s2) of the magnet, positive downward.
    pub v_abs: f64,
    /// See `v_abs`.
    pub a_abs: f64,
}

impl CoilState {
    const ZERO: CoilState = CoilState {
        gap: 0.0,
        rate: 0.0,
        current: 0.0,
        voltage: 0.0,
        filtered_rate: 0.0,
        integral: 0.0,
        command: 0.0,
        reference: 0.0,
        v_abs: 0.0,
        a_abs: 0.0,
    };
}

/// One step of a law from a committed state: the new state, the force and its derivatives.
struct Stepped {
    state: CoilState,
    force: Force,
}

impl CoilLaw {
    /// The law of a magnet of `lev` at operating point `op`.
    pub fn new(lev: &Levitation, op: &OperatingPoint) -> Self {
        Self {
            pd: Pd::of(lev, op),
            coil: lev.coil,
            ctl: lev.controller,
            f0: op.static_force,
            control_stiffness: op.control_stiffness,
            max_current: lev.max_current,
        }
    }

    /// Nominal gap g0 (m).
    pub fn nominal_gap(&self) -> f64 {
        self.pd.g0
    }

    /// The coil's inductance at gap `g` (m), H.
    fn inductance(&self, g: f64) -> f64 {
        self.coil.inductance(self.pd.c, g)
    }

    /// The delay over a step of `h` (s): `D = (m + theta) h`, so that `t1 - D` lies between
    /// the steps `n + 1 - m` (weight `1 - theta`) and `n - m` (weight `theta`); `None` without
    /// a delay.
    fn delay_steps(&self, h: f64) -> Option<(usize, f64)> {
        let d = self.ctl.delay / h;
        (d > 0.0).then(|| (d.floor() as usize, d - d.floor()))
    }

    /// Past commands the delay needs for a step of `h` (s): `c_{n-1} .. c_{n-m}`.
    fn history_len(&self, h: f64) -> usize {
        self.delay_steps(h).map_or(0, |(m, _)| m)
    }

    /// The step of `h` (s) from `s0` (with the past commands `past`: `c_{n-1}` first) to end
    /// values `(r, rdot)`.
    fn step(&self, s0: &CoilState, past: &VecDeque<f64>, r: f64, rdot: f64, h: f64) -> Stepped {
        let p = &self.pd;
        let ctl = &self.ctl;
        let g = r.max(p.g_min);
        let e0 = s0.gap.max(p.g_min) - p.g0;
        let e1 = g - p.g0;
        // Gap-rate filter.
        let (y, dy) = if ctl.rate_filter > 0.0 {
            let a = h / (2.0 * ctl.rate_filter);
            (
                ((1.0 - a) * s0.filtered_rate + a * (s0.rate + rdot)) / (1.0 + a),
                a / (1.0 + a),
            )
        } else {
            (rdot, 1.0)
        };
        let sensed = ctl.velocity_gain * s0.v_abs + ctl.acceleration_gain * s0.a_abs;
        let mut c = p.i0 + p.kp * e1 + p.kd * y + sensed;
        let (mut z, mut dz) = (s0.integral, 0.0);
        if ctl.integral_gain > 0.0 {
            let held = c + ctl.integral_gain * s0.integral;
            let wind_up = (held <= 0.0 && e1 < 0.0) || (held >= self.max_current && e1 > 0.0);
            if !wind_up {
                z += 0.5 * h * (e0 + e1);
                dz = 0.5 * h;
            }
            c += ctl.integral_gain * z;
        }
        let dc_dr = p.kp + ctl.integral_gain * dz;
        let dc_dv = p.kd * dy;
        // Delay: `c_{n-j}` is the committed command for j = 0, then the past ones (the
        // oldest kept stands for those before it: the steady state).
        let (reference, w) = match self.delay_steps(h) {
            None => (c, 1.0),
            Some((m, theta)) => {
                let cmd = |j: usize| match j {
                    0 => s0.command,
                    _ => past.get(j - 1).or(past.back()).copied().unwrap_or(s0.command),
                };
                if m == 0 {
                    ((1.0 - theta) * c + theta * s0.command, 1.0 - theta)
                } else {
                    ((1.0 - theta) * cmd(m - 1) + theta * cmd(m), 0.0)
                }
            }
        };
        let (dref_dr, dref_dv) = (w * dc_dr, w * dc_dv);
        // Coil.
        let (current, voltage, di_dr, di_dv) = match self.coil.model {
            CoilModel::IdealCurrent => {
                let on = reference > 0.0;
                let i = cut(reference);
                let v = self.coil.resistance * i;
                if on {
                    (i, v, dref_dr, dref_dv)
                } else {
                    (0.0, v, 0.0, 0.0)
                }
            }
            CoilModel::Voltage => self.coil_step(s0, g, reference, (dref_dr, dref_dv), h),
        };
        let g2 = g * g;
        let f = p.c * current * current / g2;
        let df_di = 2.0 * p.c * current / g2;
        let kr = df_di * di_dr - 2.0 * f / g;
        let kv = df_di * di_dv;
        Stepped {
            state: CoilState {
                gap: r,
                rate: rdot,
                current,
                voltage,
                filtered_rate: y,
                integral: z,
                command: c,
                reference,
                v_abs: s0.v_abs,
                a_abs: s0.a_abs,
            },
            force: (f, kr, kv),
        }
    }

    /// The voltage coil over a step to gap `g` with the reference `iref` at the end and its
    /// derivatives `diref` in `(g, g')`: `(I1, V, dI1/dg, dI1/dg')`.
    fn coil_step(
        &self,
        s0: &CoilState,
        g: f64,
        iref: f64,
        diref: (f64, f64),
        h: f64,
    ) -> (f64, f64, f64, f64) {
        let c = &self.coil;
        let (r, ki) = (c.resistance, c.current_gain);
        let l0 = self.inductance(s0.gap.max(self.pd.g_min));
        let l1 = self.inductance(g);
        // dL/dg at the end (H/m).
        let dl1 = -2.0 * self.pd.c / (g * g);
        let i0 = s0.current;
        let iref_m = 0.5 * (s0.reference + iref);
        let flux0 = l0 * i0;
        // Unsaturated: L1 I1 = L0 I0 + h k_I (Iref_m - (I0 + I1) / 2).
        let den = l1 + 0.5 * h * ki;
        let mut i1 = (flux0 + h * ki * (iref_m - 0.5 * i0)) / den;
        let mut v = r * 0.5 * (i0 + i1) + ki * (iref_m - 0.5 * (i0 + i1));
        let (mut di_dr, mut di_dv) = (
            (0.5 * h * ki * diref.0 - i1 * dl1) / den,
            0.5 * h * ki * diref.1 / den,
        );
        if v.abs() > c.max_voltage {
            let vs = c.max_voltage.copysign(v);
            let den = l1 + 0.5 * h * r;
            i1 = (flux0 + h * vs - 0.5 * h * r * i0) / den;
            (di_dr, di_dv) = (-i1 * dl1 / den, 0.0);
            v = vs;
        }
        if i1.is_nan() || i1 <= 0.0 {
            // The current cannot reverse: the supply holds it at zero.
            i1 = 0.0;
            (di_dr, di_dv) = (0.0, 0.0);
            v = -flux0 / h + r * 0.5 * i0;
        }
        (i1, v, di_dr, di_dv)
    }

    /// The steady state at gap `r` (m) and rate `rdot` (m/s), and the static force law there.
    fn steady(&self, r: f64, rdot: f64) -> (CoilState, Force) {
        let p = &self.pd;
        let g = r.max(p.g_min);
        let e = g - p.g0;
        let (state, force) = if self.ctl.integral_gain > 0.0 {
            let k = INTEGRAL_PENALTY * self.control_stiffness.max(1.0);
            let f = self.f0 + k * e;
            let i = g * (f.max(0.0) / p.c).sqrt();
            let pd_part = p.i0 + p.kp * e + p.kd * rdot;
            let z = (i - pd_part) / self.ctl.integral_gain;
            let s = CoilState {
                current: i,
                integral: z,
                command: i,
                ..Default::default()
            };
            (s, (f, k, 0.0))
        } else {
            let c = p.command(g, rdot);
            let i = cut(c);
            let f = p.c * i * i / (g * g);
            let (kr, kv) = if c > 0.0 {
                let df_di = 2.0 * p.c * i / (g * g);
                (df_di * p.kp - 2.0 * f / g, df_di * p.kd)
            } else {
                (0.0, 0.0)
            };
            let s = CoilState {
                current: i,
                command: c,
                ..Default::default()
            };
            (s, (f, kr, kv))
        };
        let state = CoilState {
            gap: r,
            rate: rdot,
            voltage: self.coil.resistance * state.current,
            filtered_rate: rdot,
            reference: state.command,
            ..state
        };
        (state, force)
    }
}

/// The magnets of a vehicle whose laws carry state (see the module docs), with the magnets'
/// own heave DOFs, whose absolute motion the controllers sense.
#[derive(Debug, Clone)]
pub struct CoilBank {
    laws: Vec<CoilLaw>,
    state: Vec<CoilState>,
    /// Past commands of each magnet, newest first (as many as its delay needs).
    past: Vec<VecDeque<f64>>,
    /// System DOF of each magnet's upward heave.
    dofs: Vec<usize>,
    /// Each magnet's last trial since the last commit: `(r, r', dt)` and the state it reached,
    /// which a commit at the same values takes instead of stepping again (Newton's last trial
    /// is at the accepted values).
    last: Vec<Cell<Trial>>,
}

/// A trial's end values and step, and the state it reached.
type Trial = ([f64; 3], CoilState);

/// No trial since the last commit.
const NO_TRIAL: Trial = ([f64::NAN; 3], CoilState::ZERO);

impl CoilBank {
    /// The bank of `laws`, law `k` at index `k`, magnet `k`'s heave at system DOF `dofs[k]`.
    pub fn new(laws: Vec<CoilLaw>, dofs: Vec<usize>) -> Self {
        let n = laws.len();
        Self {
            laws,
            state: vec![CoilState::default(); n],
            past: vec![VecDeque::new(); n],
            dofs,
            last: vec![Cell::new(NO_TRIAL); n],
        }
    }

    /// The laws, magnet by magnet.
    pub fn laws(&self) -> &[CoilLaw] {
        &self.laws
    }

    /// The committed state of every magnet.
    pub fn states(&self) -> &[CoilState] {
        &self.state
    }

    /// Number of magnets.
    pub fn len(&self) -> usize {
        self.laws.len()
    }

    /// Whether the bank has no magnet.
    pub fn is_empty(&self) -> bool {
        self.laws.is_empty()
    }

    /// Nominal gap g0 (m), the same for every magnet (0 for an empty bank).
    pub fn nominal_gap(&self) -> f64 {
        self.laws.first().map_or(0.0, |l| l.nominal_gap())
    }

    /// Whether any magnet's coil is voltage-driven.
    pub fn has_voltage_coils(&self) -> bool {
        self.laws.iter().any(|l| l.coil.model == CoilModel::Voltage)
    }
}

impl ConnectorLaws for CoilBank {
    fn force(&self, k: usize, r: f64, _rdot: f64) -> Force {
        let g = r.max(self.laws[k].pd.g_min);
        let i = self.state[k].current;
        let c = self.laws[k].pd.c;
        let f = c * i * i / (g * g);
        (f, -2.0 * f / g, 0.0)
    }

    fn steady(&self, k: usize, r: f64, rdot: f64) -> Force {
        self.laws[k].steady(r, rdot).1
    }

    fn trial(&self, k: usize, r: f64, rdot: f64, dt: f64) -> Force {
        let s = self.laws[k].step(&self.state[k], &self.past[k], r, rdot, dt);
        self.last[k].set(([r, rdot, dt], s.state));
        s.force
    }

    fn has_state(&self) -> bool {
        true
    }

    fn commit(&mut self, law: &[usize], r: &[f64], rdot: &[f64], dt: f64) {
        for (j, &k) in law.iter().enumerate() {
            let l = &self.laws[k];
            let (at, tried) = self.last[k].replace(NO_TRIAL);
            let s = if at.map(f64::to_bits) == [r[j], rdot[j], dt].map(f64::to_bits) {
                tried
            } else {
                l.step(&self.state[k], &self.past[k], r[j], rdot[j], dt).state
            };
            let keep = l.history_len(dt);
            let past = &mut self.past[k];
            if keep > 0 {
                past.push_front(self.state[k].command);
                past.truncate(keep);
            }
            self.state[k] = s;
        }
    }

    fn settle(&mut self, law: &[usize], r: &[f64], rdot: &[f64]) {
        for (j, &k) in law.iter().enumerate() {
            let s = self.laws[k].steady(r[j], rdot[j]).0;
            self.past[k].clear();
            self.last[k].set(NO_TRIAL);
            self.state[k] = s;
        }
    }

    fn sense(&mut self, _x: &[f64], v: &[f64], a: &[f64]) {
        for (s, &d) in self.state.iter_mut().zip(&self.dofs) {
            s.v_abs = -v[d];
            s.a_abs = -a[d];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::levitation::ForceLaw;

    fn lev(model: CoilModel, controller: Controller, max_voltage: f64) -> Levitation {
        let coil = Coil {
            model,
            leakage_inductance: 0.03,
            resistance: 1.1,
            current_gain: 300.0,
            max_voltage,
        };
        Levitation {
            coil,
            controller,
            ..crate::levitation::tests::odu(ForceLaw::Nonlinear)
        }
    }

    /// The tangent of a trial is the derivative of the whole discrete map (filter, integrator,
    /// delay, coil, force) in the end values: central differences agree, for every coil and
    /// controller term, with and without the supply at its limit.
    #[test]
    fn trial_derivatives_are_the_consistent_tangent() {
        let ctl = Controller {
            integral_gain: 3e3,
            velocity_gain: 5.0,
            acceleration_gain: 0.01,
            rate_filter: 2e-3,
            delay: 3e-4,
        };
        let h = 5e-4;
        for (model, vmax) in [
            (CoilModel::IdealCurrent, 300.0),
            (CoilModel::Voltage, 300.0),
            (CoilModel::Voltage, 25.0),
        ] {
            for delay in [0.0, 3e-4, 1.3e-3] {
                let l = lev(model, Controller { delay, ..ctl }, vmax);
                let op = l.operating_point(8000.0);
                let mut bank = CoilBank::new(vec![CoilLaw::new(&l, &op)], vec![0]);
                bank.settle(&[0], &[0.0075], &[0.0]);
                // A few steps, so that the state and the history differ from the steady state.
                for (k, (g, v)) in [(0.0076, 0.01), (0.0077, 0.02), (0.0077, -0.01)]
                    .into_iter()
                    .enumerate()
                {
                    bank.commit(&[0], &[g], &[v], h);
                    bank.sense(&[0.0], &[0.01 * k as f64], &[0.3]);
                }
                for &(g, v) in &[(0.0078, 0.03), (0.0074, -0.05), (0.0081, 0.2)] {
                    let (_, kr, kv) = bank.trial(0, g, v, h);
                    let (dg, dv) = (1e-9, 1e-6);
                    let nr = (bank.trial(0, g + dg, v, h).0 - bank.trial(0, g - dg, v, h).0) / (2.0 * dg);
                    let nv = (bank.trial(0, g, v + dv, h).0 - bank.trial(0, g, v - dv, h).0) / (2.0 * dv);
                    let what = format!("{model:?} V_max {vmax} delay {delay} at ({g}, {v})");
                    assert!(
                        (kr - nr).abs() <= 1e-5 * nr.abs().max(1e3),
                        "{what}: kr {kr} vs {nr}"
                    );
                    assert!(
                        (kv - nv).abs() <= 1e-5 * nv.abs().max(1e1),
                        "{what}: kv {kv} vs {nv}"
                    );
                }
            }
        }
    }
}
