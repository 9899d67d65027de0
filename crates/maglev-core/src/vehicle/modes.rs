//! Modes of a maglev vehicle linearised about levitated equilibrium, with each magnet held to a
//! rigid guideway by its closed-loop levitation stiffness and damping.

use super::{MaglevVehicle, VehicleMatrices};
use crate::levitation::OperatingPoint;
use nalgebra::DMatrix;
use std::f64::consts::PI;

/// One mode of the linearised vehicle: its undamped natural frequency and, from the damped
/// closed-loop system, the damped frequency and damping ratio of the same mode.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleMode {
    /// Undamped natural frequency (Hz): the eigenvalue problem `K phi = w^2 M phi`.
    pub frequency_hz: f64,
    /// Damped frequency `|Im lambda| / 2 pi` (Hz) of the damped closed-loop eigenvalue paired
    /// with this mode (the one whose shape matches best); 0 for an overdamped mode, NaN when
    /// the damped eigenvalues could not be computed.
    pub damped_frequency_hz: f64,
    /// Damping ratio `-Re lambda / |lambda|` (-) of that eigenvalue.
    pub damping_ratio: f64,
    /// `heave`, `pitch`, `roll` for the three body-dominated modes; otherwise what dominates
    /// (`bogie 1 pitch`, `magnets`, ...).
    pub label: String,
    /// Share of the mode's kinetic energy in the body's heave, pitch and roll (-).
    pub body_energy: [f64; 3],
}

use crate::linear::{eigen_pairs, EigenPair, MAX_EIGEN_ITERATIONS};

/// Vehicle modes and the closed-loop stability verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleModes {
    /// Modes, ascending in frequency.
    pub modes: Vec<VehicleMode>,
    /// Largest real part of the damped closed-loop eigenvalues (1/s); `> 0` is unstable; NaN
    /// when the eigenvalues could not be computed (extreme values: `stable` is then false and
    /// `modes` may be empty).
    pub max_real_part: f64,
    /// True when every closed-loop eigenvalue has a negative real part.
    pub stable: bool,
    /// Whether the damped modes and the verdict come from the full electrical model (coil
    /// and controller states, [`vehicle_modes_closed_loop`]) rather than from the magnets'
    /// levitation stiffness and damping alone.
    pub electrical: bool,
}

impl VehicleModes {
    /// Unstable, or of unknown stability (eigenvalues not computed): not merely marginal (zero
    /// linear stiffness or damping), which is `!stable` with a zero largest real part.
    pub fn is_unstable(&self) -> bool {
        !self.stable && (self.max_real_part.is_nan() || self.max_real_part > 0.0)
    }
}

/// Linearised modes of `v` with levitation stiffness and damping `ops` at each magnet.
pub fn vehicle_modes(v: &MaglevVehicle, mats: &VehicleMatrices, ops: &[OperatingPoint]) -> VehicleModes {
    let Some(mut u) = undamped(v, mats, ops) else {
        return VehicleModes::unknown(Vec::new());
    };
    let n = v.n_dofs();
    // Closed-loop state matrix.
    let minv: Vec<f64> = (0..n).map(|i| 1.0 / mats.m[(i, i)]).collect();
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        for j in 0..n {
            a[(n + i, j)] = -minv[i] * u.k[(i, j)];
            a[(n + i, n + j)] = -minv[i] * u.c[(i, j)];
        }
    }
    let Some(schur) = nalgebra::Schur::try_new(a.clone(), f64::EPSILON, MAX_EIGEN_ITERATIONS) else {
        return VehicleModes::unknown(u.out);
    };
    let ev = schur.complex_eigenvalues();
    if let Some(pairs) = eigen_pairs(&a) {
        pair_damped(&mut u.out, &u.modes, &pairs, &u.s);
    }
    let max_re = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    let scale = ev.iter().map(|z| z.norm()).fold(0.0f64, f64::max);
    VehicleModes {
        modes: u.out,
        max_real_part: max_re,
        stable: max_re < -1e-9 * scale.max(1.0),
        electrical: false,
    }
}

/// [`vehicle_modes`] with the damped modes and the verdict from the closed loop `a` instead of
/// the levitation stiffness and damping: a state matrix whose first `n` states are the vehicle's
/// displacements in the DOF order of `mats`, the next `n` their velocities, and any further
/// states the coils' and controllers' (`crate::stability::rigid_vehicle`). `None` (no state
/// form) gives an unknown verdict. The undamped modes are those of [`vehicle_modes`].
pub fn vehicle_modes_closed_loop(
    v: &MaglevVehicle,
    mats: &VehicleMatrices,
    ops: &[OperatingPoint],
    a: Option<&DMatrix<f64>>,
) -> VehicleModes {
    let Some(mut u) = undamped(v, mats, ops) else {
        return VehicleModes::unknown(Vec::new()).electrical();
    };
    let Some((a, values)) = a.and_then(|a| Some((a, crate::linear::eigenvalues(a)?))) else {
        return VehicleModes::unknown(u.out).electrical();
    };
    // The candidates are the modes that live mostly in the vehicle's displacements and
    // velocities (participation above one half): a coil's fast pole has a displacement part
    // too, of any shape.
    // Eigenvectors of the balanced matrix `D^-1 A D` (better conditioned), scaled back by `D`.
    let n2 = 2 * v.n_dofs();
    let mut b = a.clone();
    let d = crate::linear::balance(&mut b);
    let pairs: Option<Vec<EigenPair>> = values
        .iter()
        .filter(|z| z.im >= 0.0)
        .filter_map(|&value| {
            let Some((y, l)) = crate::linear::eigenvectors(&b, value) else {
                return Some(None);
            };
            let p = crate::linear::participation_of(&y, &l)?;
            if p[..n2.min(p.len())].iter().sum::<f64>() <= 0.5 {
                return None;
            }
            let x = y.zip_map(&d, |yi, di| yi * di);
            let norm = x.norm();
            Some(Some(EigenPair {
                value,
                vector: x.unscale(norm),
            }))
        })
        .collect();
    if let Some(pairs) = pairs {
        pair_damped(&mut u.out, &u.modes, &pairs, &u.s);
    }
    let max_re = values.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    let scale = values.iter().map(|z| z.norm()).fold(0.0f64, f64::max);
    VehicleModes {
        modes: u.out,
        max_real_part: max_re,
        stable: max_re < -1e-9 * scale.max(1.0),
        electrical: true,
    }
}

impl VehicleModes {
    /// Of unknown stability (the eigenvalues could not be computed), with the `modes` found.
    fn unknown(modes: Vec<VehicleMode>) -> Self {
        VehicleModes {
            modes,
            max_real_part: f64::NAN,
            stable: false,
            electrical: false,
        }
    }
    fn electrical(self) -> Self {
        Self {
            electrical: true,
            ..self
        }
    }
}

/// The undamped modes with their labels, before the damped eigenvalues are paired with them.
struct Undamped {
    out: Vec<VehicleMode>,
    /// `(frequency, kinetic-energy shares, mass-weighted shape)`, ascending in frequency.
    modes: Vec<(f64, Vec<f64>, Vec<f64>)>,
    /// `M^-1/2` (diagonal).
    s: Vec<f64>,
    /// Stiffness and damping with the levitation's.
    k: DMatrix<f64>,
    c: DMatrix<f64>,
}

/// The undamped modes of `v` on its levitation stiffness `ops`; `None` for non-finite matrices
/// or when the symmetric eigenproblem does not converge.
fn undamped(v: &MaglevVehicle, mats: &VehicleMatrices, ops: &[OperatingPoint]) -> Option<Undamped> {
    let n = v.n_dofs();
    let mut k = mats.k.clone();
    let mut c = mats.c.clone();
    for (j, op) in ops.iter().enumerate() {
        k[(j, j)] += op.stiffness;
        c[(j, j)] += op.damping;
    }
    // Mass is diagonal: symmetric form M^-1/2 K M^-1/2.
    let s: Vec<f64> = (0..n).map(|i| 1.0 / mats.m[(i, i)].sqrt()).collect();
    let ks = DMatrix::from_fn(n, n, |i, j| k[(i, j)] * s[i] * s[j]);
    let finite = |m: &DMatrix<f64>| m.iter().all(|x| x.is_finite());
    if !(finite(&ks) && finite(&c)) {
        return None;
    }
    let eig = nalgebra::SymmetricEigen::try_new(ks, f64::EPSILON, MAX_EIGEN_ITERATIONS)?;
    let mut modes: Vec<(f64, Vec<f64>, Vec<f64>)> = (0..n)
        .map(|i| {
            let w2 = eig.eigenvalues[i];
            let y = eig.eigenvectors.column(i);
            // kinetic-energy shares: (M^1/2 phi)_i^2 = y_i^2
            let e: Vec<f64> = y.iter().map(|v| v * v).collect();
            (w2.max(0.0).sqrt() / (2.0 * PI), e, y.iter().copied().collect())
        })
        .collect();
    modes.sort_by(|a, b| a.0.total_cmp(&b.0));
    let bd = v.body_dof();
    let mut labels: Vec<String> = modes.iter().map(|(_, e, _)| dominant(v, e)).collect();
    for (q, name) in ["heave", "pitch", "roll"].iter().enumerate() {
        // The mode with the largest share in this body DOF, if the body dominates it.
        if let Some((i, _)) = modes
            .iter()
            .enumerate()
            .max_by(|a, b| a.1 .1[bd + q].total_cmp(&b.1 .1[bd + q]))
        {
            let e = &modes[i].1;
            let body: f64 = e[bd..bd + 3].iter().sum();
            if body >= 0.5 {
                labels[i] = name.to_string();
            }
        }
    }
    let out: Vec<VehicleMode> = modes
        .iter()
        .zip(labels)
        .map(|((f, e, _), label)| VehicleMode {
            frequency_hz: *f,
            damped_frequency_hz: f64::NAN,
            damping_ratio: f64::NAN,
            label,
            body_energy: [e[bd], e[bd + 1], e[bd + 2]],
        })
        .collect();
    Some(Undamped { out, modes, s, k, c })
}

fn dominant(v: &MaglevVehicle, e: &[f64]) -> String {
    let nm = v.magnets.len();
    let magnets: f64 = e[..nm].iter().sum();
    let mut best = ("magnets".to_string(), magnets);
    let names = ["heave", "pitch", "roll"];
    for b in 0..v.bogies.len() {
        for (q, name) in names.iter().enumerate() {
            let s = e[v.bogie_dof(b) + q];
            if s > best.1 {
                best = (format!("bogie {} {name}", b + 1), s);
            }
        }
    }
    for (q, name) in names.iter().enumerate() {
        let s = e[v.body_dof() + q];
        if s > best.1 {
            best = (format!("body {name} (coupled)"), s);
        }
    }
    best.0
}

/// Give each undamped mode the damped closed-loop eigenvalue (of `pairs`) whose shape matches it
/// best (the modal assurance criterion in mass-weighted coordinates `y = M^1/2 u`, over the
/// displacement part of the eigenvectors), each eigenvalue used once, modes taken in ascending
/// frequency.
fn pair_damped(
    out: &mut [VehicleMode],
    undamped: &[(f64, Vec<f64>, Vec<f64>)],
    pairs: &[EigenPair],
    s: &[f64],
) {
    let n = undamped.len();
    // One of each conjugate pair (and the real roots), with the displacement part weighted.
    let candidates: Vec<(f64, f64, Vec<nalgebra::Complex<f64>>)> = pairs
        .iter()
        .map(|p| {
            let y: Vec<_> = (0..n).map(|i| p.vector[i] / s[i]).collect();
            (p.frequency_hz(), p.damping_ratio(), y)
        })
        .collect();
    let mut used = vec![false; candidates.len()];
    for (mode, (_, _, y)) in out.iter_mut().zip(undamped) {
        let mac = |c: &[nalgebra::Complex<f64>]| {
            let dot: nalgebra::Complex<f64> = c.iter().zip(y).map(|(ci, yi)| ci * *yi).sum();
            let cc: f64 = c.iter().map(|ci| ci.norm_sqr()).sum();
            let yy: f64 = y.iter().map(|yi| yi * yi).sum();
            dot.norm_sqr() / (cc * yy).max(1e-300)
        };
        let best = (0..candidates.len())
            .filter(|&k| !used[k])
            .max_by(|&i, &j| mac(&candidates[i].2).total_cmp(&mac(&candidates[j].2)));
        if let Some(k) = best {
            used[k] = true;
            mode.damped_frequency_hz = candidates[k].0;
            mode.damping_ratio = candidates[k].1;
        }
    }
}
