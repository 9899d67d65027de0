//! The linear plant: mechanics, magnets, coils and controllers as one descriptor system
//! `E s' = A s`, reduced to `s' = E^{-1} A s`.
//!
//! States, in order: the displacements `x` of every mechanical DOF, their velocities `v`, then
//! per magnet its controller and coil states (the filtered gap rate, the integral of the gap
//! error, the delay's Padé states, the coil current of a voltage coil). The acceleration
//! feedback `a_abs = -u_j''` and the direct term of the Padé approximant make the command
//! depend on `v'`: those terms go into `E` (the force rows for an ideal current source, the coil
//! row for a voltage coil), which is then no longer the identity and block-diagonal mass matrix;
//! it stays invertible unless the acceleration feedback cancels a magnet's mass.

use super::pade;
use super::{MagnetForce, MagnetLoop, Mechanics, Part, PlantError, State};
use crate::levitation::{CoilModel, Levitation};
use nalgebra::{DMatrix, DVector};

/// A linear form `a . s + e . s'` over the plant's states and their rates.
#[derive(Debug, Clone)]
struct Form {
    a: DVector<f64>,
    e: DVector<f64>,
}

impl Form {
    fn zero(n: usize) -> Self {
        Self {
            a: DVector::zeros(n),
            e: DVector::zeros(n),
        }
    }
    /// `coef * s[i]`.
    fn state(n: usize, i: usize, coef: f64) -> Self {
        let mut f = Self::zero(n);
        f.a[i] = coef;
        f
    }
    /// `self += k * other`.
    fn add(&mut self, k: f64, other: &Form) {
        self.a.axpy(k, &other.a, 1.0);
        self.e.axpy(k, &other.e, 1.0);
    }
    fn scaled(&self, k: f64) -> Self {
        Self {
            a: &self.a * k,
            e: &self.e * k,
        }
    }
}

/// The electromechanical figures of an electromagnet at its equilibrium gap `g_s` (m) and
/// force `F_s` (N): current `I_s = g_s sqrt(F_s / C)` (A), force per current
/// `k_i = 2 C I_s / g_s^2` (N/A), open-loop negative stiffness `k_n = 2 C I_s^2 / g_s^3`
/// (N/m) and the total inductance `L_s + 2 C / g_s` (H).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Electromechanics {
    /// Equilibrium current `I_s` (A).
    pub current: f64,
    /// `dF/dI = 2 C I_s / g_s^2` (N/A); also the back-EMF per gap rate (V s/m).
    pub force_per_current: f64,
    /// `-dF/dg = 2 C I_s^2 / g_s^3` (N/m) at constant current.
    pub negative_stiffness: f64,
    /// `L(g_s) = L_s + 2 C / g_s` (H).
    pub inductance: f64,
}

impl Electromechanics {
    /// The figures of a magnet of `lev` at gap `gap` (m) carrying `force` (N).
    pub fn of(lev: &Levitation, gap: f64, force: f64) -> Self {
        let c = lev.magnet_constant;
        let i = gap * (force.max(0.0) / c).sqrt();
        Self {
            current: i,
            force_per_current: 2.0 * c * i / (gap * gap),
            negative_stiffness: 2.0 * c * i * i / (gap * gap * gap),
            inductance: lev.coil.inductance(c, gap),
        }
    }
}

/// The assembled descriptor system.
pub(super) struct Descriptor {
    pub e: DMatrix<f64>,
    pub a: DMatrix<f64>,
    pub states: Vec<State>,
}

/// States a magnet adds: `(filter, integral, pade, coil)` counts.
fn own_states(f: &MagnetForce, pade_order: usize) -> (usize, usize, usize, usize) {
    match f {
        MagnetForce::Tangent { .. } => (0, 0, 0, 0),
        MagnetForce::Electromagnet { levitation: l, .. } => {
            let ctl = &l.controller;
            (
                usize::from(ctl.rate_filter > 0.0),
                usize::from(ctl.integral_gain > 0.0),
                if ctl.delay > 0.0 { pade_order } else { 0 },
                usize::from(l.coil.model == CoilModel::Voltage),
            )
        }
    }
}

/// Assemble `E s' = A s` (see the module docs).
pub(super) fn assemble(
    mech: &Mechanics,
    magnets: &[MagnetLoop],
    pade_order: usize,
) -> Result<Descriptor, PlantError> {
    let n = mech.m.nrows();
    let mut states: Vec<State> = (0..n)
        .map(|i| State::Displacement {
            dof: i,
            part: mech.parts[i],
        })
        .chain((0..n).map(|i| State::Velocity {
            dof: i,
            part: mech.parts[i],
        }))
        .collect();
    let sections = if magnets
        .iter()
        .any(|m| matches!(&m.force, MagnetForce::Electromagnet { levitation, .. } if levitation.controller.delay > 0.0))
    {
        if pade_order == 0 {
            return Err(PlantError::PadeOrder { order: pade_order });
        }
        pade::sections(pade_order).ok_or(PlantError::PadeOrder { order: pade_order })?
    } else {
        Vec::new()
    };
    let mut firsts = Vec::with_capacity(magnets.len());
    for (j, m) in magnets.iter().enumerate() {
        let (f, i, p, c) = own_states(&m.force, pade_order);
        firsts.push(states.len());
        states.extend(std::iter::repeat_n(State::RateFilter { magnet: j }, f));
        states.extend(std::iter::repeat_n(State::Integral { magnet: j }, i));
        states.extend(std::iter::repeat_n(State::Delay { magnet: j }, p));
        states.extend(std::iter::repeat_n(State::Current { magnet: j }, c));
    }
    let ns = states.len();
    let mut e = DMatrix::zeros(ns, ns);
    let mut a = DMatrix::zeros(ns, ns);
    let vel = |i: usize| n + i;
    // x' = v; M v' + C v + K x = -sum_j a_j dF_j.
    for i in 0..n {
        e[(i, i)] = 1.0;
        a[(i, vel(i))] = 1.0;
        for k in 0..n {
            e[(vel(i), vel(k))] = mech.m[(i, k)];
            a[(vel(i), k)] = -mech.k[(i, k)];
            a[(vel(i), vel(k))] = -mech.c[(i, k)];
        }
    }
    for (j, m) in magnets.iter().enumerate() {
        for &(d, _) in &m.gap {
            if d >= n {
                return Err(PlantError::Dof {
                    magnet: j,
                    dof: d,
                    dofs: n,
                });
            }
        }
        if m.heave >= n {
            return Err(PlantError::Dof {
                magnet: j,
                dof: m.heave,
                dofs: n,
            });
        }
        let mut dg = Form::zero(ns);
        let mut dg_rate = Form::zero(ns);
        for &(d, coef) in &m.gap {
            dg.a[d] += coef;
            dg_rate.a[vel(d)] += coef;
        }
        let df = match &m.force {
            MagnetForce::Tangent { stiffness, damping } => {
                let mut df = dg.scaled(*stiffness);
                df.add(*damping, &dg_rate);
                df
            }
            MagnetForce::Electromagnet {
                levitation: lev,
                gap,
                force,
            } => {
                let em = Electromechanics::of(lev, *gap, *force);
                let ctl = &lev.controller;
                let mut next = firsts[j];
                // The gap rate as the controller sees it.
                let rate = if ctl.rate_filter > 0.0 {
                    let y = next;
                    next += 1;
                    // tau y' = dg' - y
                    e[(y, y)] = ctl.rate_filter;
                    add_row(&mut a, y, 1.0, &dg_rate.a);
                    a[(y, y)] -= 1.0;
                    Form::state(ns, y, 1.0)
                } else {
                    dg_rate.clone()
                };
                let mut command = dg.scaled(lev.proportional_gain);
                command.add(lev.derivative_gain, &rate);
                if ctl.integral_gain > 0.0 {
                    let z = next;
                    next += 1;
                    // z' = dg
                    e[(z, z)] = 1.0;
                    add_row(&mut a, z, 1.0, &dg.a);
                    command.add(ctl.integral_gain, &Form::state(ns, z, 1.0));
                }
                // v_abs = -u', a_abs = -u'' (positive downward).
                command.a[vel(m.heave)] -= ctl.velocity_gain;
                command.e[vel(m.heave)] -= ctl.acceleration_gain;
                let reference = if ctl.delay > 0.0 {
                    // Each section: xi' = (A xi + B u) / D, y = C xi + d u.
                    let mut u = command;
                    for sec in &sections {
                        let k = sec.order();
                        let first = next;
                        next += k;
                        let mut y = u.scaled(sec.d);
                        for r in 0..k {
                            let row = first + r;
                            e[(row, row)] = 1.0;
                            for col in 0..k {
                                a[(row, first + col)] += sec.a[r * k + col] / ctl.delay;
                            }
                            let b = sec.b[r] / ctl.delay;
                            add_row(&mut a, row, b, &u.a);
                            add_row(&mut e, row, -b, &u.e);
                            y.a[first + r] += sec.c[r];
                        }
                        u = y;
                    }
                    u
                } else {
                    command
                };
                let current = match lev.coil.model {
                    CoilModel::IdealCurrent => reference,
                    CoilModel::Voltage => {
                        let i = next;
                        next += 1;
                        let ki = lev.coil.current_gain;
                        // L dI' = k_I (dI_ref - dI) + (2 C I_s / g_s^2) dg'
                        e[(i, i)] += em.inductance;
                        add_row(&mut e, i, -ki, &reference.e);
                        add_row(&mut a, i, ki, &reference.a);
                        a[(i, i)] -= ki;
                        add_row(&mut a, i, em.force_per_current, &dg_rate.a);
                        Form::state(ns, i, 1.0)
                    }
                };
                debug_assert_eq!(next, firsts.get(j + 1).copied().unwrap_or(ns));
                let mut df = current.scaled(em.force_per_current);
                df.add(-em.negative_stiffness, &dg);
                df
            }
        };
        // The connector force acts as -a_j dF_j.
        for &(d, coef) in &m.gap {
            add_row(&mut a, vel(d), -coef, &df.a);
            add_row(&mut e, vel(d), coef, &df.e);
        }
    }
    Ok(Descriptor { e, a, states })
}

/// `m[row, :] += k * v`.
fn add_row(m: &mut DMatrix<f64>, row: usize, k: f64, v: &DVector<f64>) {
    if k == 0.0 {
        return;
    }
    for (col, &x) in v.iter().enumerate() {
        if x != 0.0 {
            m[(row, col)] += k * x;
        }
    }
}

/// Whether each state belongs to the vehicle, the guideway or the electrics.
pub(super) fn part_of(s: &State) -> Option<Part> {
    match s {
        State::Displacement { part, .. } | State::Velocity { part, .. } => Some(*part),
        _ => None,
    }
}
