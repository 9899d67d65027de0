//! Validation of the linear stability analysis (`maglev_core::stability`): a single magnet on
//! rigid ground against the closed-form characteristic polynomial (coil, current loop and
//! controller, docs/stability.md), the critical delay against the crossover of the
//! characteristic quasi-polynomial, the ideal current source as the limit of a stiff current
//! loop, the ODU vehicle on a rigid guideway against `vehicle::modes::vehicle_modes`, the units
//! invariance of the participation shares, and a flexible-span self-excitation of the ODU
//! vehicle at rest. References are computed here from the closed forms.

mod common;

use common::*;
use maglev_core::guideway::Support;
use maglev_core::levitation::{CoilModel, ForceLaw, Levitation};
use maglev_core::model::static_shares;
use maglev_core::scenario::{RunSettings, Scenario};
use maglev_core::stability::standstill::Standstill;
use maglev_core::stability::{
    rigid_vehicle, MagnetForce, MagnetLoop, Mechanics, Part, Plant, PlantError, Verdict,
};
use maglev_core::vehicle::modes::vehicle_modes;
use maglev_core::vehicle::{Vehicle, G};
use nalgebra::{Complex, DMatrix};

/// Mass of the single magnet's load (kg): the ODU vehicle's weight share of one magnet.
const MASS: f64 = 10_890.0 / 12.0;

/// The ODU magnet (paper Eqs. 2-3) with a voltage coil of current gain `ki` (V/A).
fn voltage(ki: f64) -> Levitation {
    let mut l = odu_levitation(ForceLaw::Nonlinear);
    l.coil.model = CoilModel::Voltage;
    l.coil.current_gain = ki;
    l
}

/// A mass `MASS` on one magnet over rigid ground: DOF 0 is the upward heave, gap `g0 - u`.
fn single(lev: Levitation, pade_order: usize) -> Result<Plant, PlantError> {
    let mech = Mechanics {
        m: DMatrix::from_element(1, 1, MASS),
        c: DMatrix::zeros(1, 1),
        k: DMatrix::zeros(1, 1),
        parts: vec![Part::Vehicle],
    };
    let magnet = MagnetLoop {
        gap: vec![(0, -1.0)],
        heave: 0,
        force: MagnetForce::Electromagnet {
            levitation: lev,
            gap: lev.nominal_gap,
            force: MASS * G,
        },
    };
    Plant::new(&mech, &[magnet], pade_order)
}

/// Every eigenvalue (conjugates too) of a plant.
fn all_eigenvalues(p: &Plant) -> Vec<Complex<f64>> {
    let mut out = Vec::new();
    for m in p.spectrum().unwrap().modes {
        out.push(m.value);
        if m.value.im != 0.0 {
            out.push(m.value.conj());
        }
    }
    out
}

/// Polynomial product (coefficients lowest power first).
fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut c = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            c[i + j] += x * y;
        }
    }
    c
}

fn add(a: &[f64], b: &[f64]) -> Vec<f64> {
    (0..a.len().max(b.len()))
        .map(|i| a.get(i).unwrap_or(&0.0) + b.get(i).unwrap_or(&0.0))
        .collect()
}

fn scale(a: &[f64], k: f64) -> Vec<f64> {
    a.iter().map(|x| x * k).collect()
}

/// `p(s)` and `p'(s)`.
fn eval(c: &[f64], s: Complex<f64>) -> (Complex<f64>, Complex<f64>) {
    let (mut p, mut dp) = (Complex::new(0.0, 0.0), Complex::new(0.0, 0.0));
    for &ck in c.iter().rev() {
        dp = dp * s + p;
        p = p * s + ck;
    }
    (p, dp)
}

/// The roots of the polynomial `c` (lowest power first) by the Durand-Kerner iteration,
/// polished by Newton's method: independent of the eigenvalue solver under test.
fn roots(c: &[f64]) -> Vec<Complex<f64>> {
    let n = c.len() - 1;
    let lead = c[n];
    let monic: Vec<f64> = c.iter().map(|x| x / lead).collect();
    // Start on a circle of the Cauchy bound's radius.
    let radius = 1.0 + monic[..n].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut z: Vec<Complex<f64>> = (0..n)
        .map(|k| Complex::from_polar(radius, 0.4 + 2.0 * std::f64::consts::PI * k as f64 / n as f64))
        .collect();
    for _ in 0..5000 {
        let mut moved = 0.0f64;
        for i in 0..n {
            let (p, _) = eval(&monic, z[i]);
            let mut den = Complex::new(1.0, 0.0);
            for j in 0..n {
                if j != i {
                    den *= z[i] - z[j];
                }
            }
            let step = p / den;
            z[i] -= step;
            moved = moved.max(step.norm() / z[i].norm().max(1e-300));
        }
        if moved < 1e-15 {
            break;
        }
    }
    for r in &mut z {
        for _ in 0..5 {
            let (p, dp) = eval(&monic, *r);
            if dp.norm() > 0.0 {
                *r -= p / dp;
            }
        }
    }
    z
}

/// Every root matched by one eigenvalue within `rel` of the root's magnitude.
fn assert_same_roots(eig: &[Complex<f64>], want: &[Complex<f64>], rel: f64, what: &str) {
    assert_eq!(eig.len(), want.len(), "{what}: {eig:?} vs {want:?}");
    let mut left = eig.to_vec();
    for r in want {
        let (k, d) = left
            .iter()
            .enumerate()
            .map(|(k, e)| (k, (e - r).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(
            d <= rel * r.norm(),
            "{what}: root {r} nearest eigenvalue {} (rel {:.2e})",
            left[k],
            d / r.norm()
        );
        left.remove(k);
    }
}

/// The magnet's figures at `g0` carrying `MASS g`: `(k_i, k_n, L)` (docs/stability.md).
fn figures(lev: &Levitation) -> (f64, f64, f64) {
    let (c, g0) = (lev.magnet_constant, lev.nominal_gap);
    let f = MASS * G;
    let i0 = g0 * (f / c).sqrt();
    (
        2.0 * c * i0 / (g0 * g0),
        2.0 * f / g0,
        lev.coil.leakage_inductance + 2.0 * c / g0,
    )
}

/// The characteristic polynomial of the single magnet (docs/stability.md, "Single magnet"):
/// with `U` the heave, `m s^2 U = k_i I + k_n U`; the command per heave
/// `-H(s) = -(kp + kd s / (tau s + 1) + ki / s + kv s + ka s^2)`; an ideal current source
/// `I = -H U`, a voltage coil `(L s + k_I) I = -k_I H U - k_i s U`. Cleared of the
/// denominators `s` (with an integral) and `tau s + 1` (with a filter).
fn characteristic(lev: &Levitation) -> Vec<f64> {
    let (k_i, k_n, l) = figures(lev);
    let ctl = &lev.controller;
    let (kp, kd) = (lev.proportional_gain, lev.derivative_gain);
    let tau = ctl.rate_filter;
    let integral = ctl.integral_gain > 0.0;
    // D(s) = s^[integral] (tau s + 1)^[filter]; H D as a polynomial.
    let filt = if tau > 0.0 { vec![1.0, tau] } else { vec![1.0] };
    let sint = if integral { vec![0.0, 1.0] } else { vec![1.0] };
    let d = mul(&filt, &sint);
    // H D = (kp + kv s + ka s^2) D + kd s (D / filt) + ki (D / s).
    let mut hd = mul(&[kp, ctl.velocity_gain, ctl.acceleration_gain], &d);
    hd = add(&hd, &mul(&[0.0, kd], &sint));
    if integral {
        hd = add(&hd, &scale(&filt, ctl.integral_gain));
    }
    let mech = [-k_n, 0.0, MASS]; // m s^2 - k_n
    match lev.coil.model {
        // (m s^2 - k_n) D + k_i H D = 0
        CoilModel::IdealCurrent => add(&mul(&mech, &d), &scale(&hd, k_i)),
        // (L s + k_I)(m s^2 - k_n) D + k_i k_I H D + k_i^2 s D = 0
        CoilModel::Voltage => {
            let ki = lev.coil.current_gain;
            let a = mul(&mul(&[ki, l], &mech), &d);
            let b = scale(&hd, k_i * ki);
            let c = scale(&mul(&[0.0, 1.0], &d), k_i * k_i);
            add(&add(&a, &b), &c)
        }
    }
}

/// A single magnet with coil, current loop and controller: the eigenvalues of the plant are
/// the roots of the closed-form characteristic polynomial to 1e-9 relative, for the PD loop
/// and with each controller term added (filter, integral, absolute velocity and acceleration,
/// leakage inductance), for the voltage coil and the ideal current source.
#[test]
fn single_magnet_eigenvalues_are_the_roots_of_the_characteristic_polynomial() {
    let mut cases = Vec::new();
    for model in [CoilModel::Voltage, CoilModel::IdealCurrent] {
        let mut base = voltage(360.0);
        base.coil.model = model;
        cases.push(("PD", base));
        let mut l = base;
        l.controller.rate_filter = 0.002;
        cases.push(("PD + filter", l));
        let mut l = base;
        l.controller.integral_gain = 20_000.0;
        l.controller.velocity_gain = 40.0;
        cases.push(("PID + velocity", l));
        let mut l = base;
        l.controller.acceleration_gain = 0.2;
        l.controller.rate_filter = 0.001;
        l.coil.leakage_inductance = 0.1;
        cases.push(("PD + acceleration + filter, leakage", l));
    }
    for (what, lev) in cases {
        let plant = single(lev, 4).unwrap();
        let want = roots(&characteristic(&lev));
        let what = format!("{what} ({:?})", lev.coil.model);
        assert_same_roots(&all_eigenvalues(&plant), &want, 1e-9, &what);
    }
    // The voltage-coil PD loop is the cubic (docs/stability.md) and is stable with the defaults.
    let plant = single(voltage(360.0), 4).unwrap();
    assert_eq!(plant.states().len(), 3);
    assert_eq!(plant.spectrum().unwrap().verdict(), Verdict::Stable);
}

/// A single magnet with an ideal current source under PD and a pure delay `D` of the command:
/// `m s^2 - k_n + (k_c + c s) e^{-s D} = 0` crosses the imaginary axis at `s = i w` with
/// `(m w^2 + k_n)^2 = k_c^2 + c^2 w^2` and `D* = atan(c w / k_c) / w` (docs/stability.md). The
/// critical delay found by bisection on the analysis' least growth rate (Padé order 10)
/// agrees within 2 %, and its frequency with `w`.
#[test]
fn single_magnet_critical_delay_matches_the_quasi_polynomial() {
    let lev0 = odu_levitation(ForceLaw::Nonlinear);
    let (k_i, k_n, _) = figures(&lev0);
    let (kc, c) = (k_i * lev0.proportional_gain, k_i * lev0.derivative_gain);
    // m^2 w^4 + (2 m k_n - c^2) w^2 + k_n^2 - k_c^2 = 0
    let (qa, qb, qc) = (MASS * MASS, 2.0 * MASS * k_n - c * c, k_n * k_n - kc * kc);
    let w2 = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    let w = w2.sqrt();
    let d_star = (c * w / kc).atan() / w;
    let growth = |d: f64| {
        let mut l = lev0;
        l.controller.delay = d;
        single(l, 10).unwrap().spectrum().unwrap().least_stable()
    };
    let (mut lo, mut hi) = (1e-5, 0.1);
    assert!(growth(lo).growth_rate() < 0.0 && growth(hi).growth_rate() > 0.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if growth(mid).growth_rate() < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let found = 0.5 * (lo + hi);
    let rel = (found - d_star).abs() / d_star;
    assert!(
        rel < 0.02,
        "critical delay {found} s against {d_star} s ({:.3} %)",
        100.0 * rel
    );
    let f = growth(found).frequency_hz();
    let fw = w / (2.0 * std::f64::consts::PI);
    assert!((f - fw).abs() < 0.02 * fw, "crossing at {f} Hz against {fw} Hz");
}

/// `k_I -> infinity` recovers the ideal current source: with k_I = 1e7 V/A every eigenvalue of
/// the ideal-current plant is one of the voltage plant's within 1e-4 relative, and the one
/// more is the current loop's pole near `-k_I / L`; for a single magnet and for the ODU
/// vehicle on rigid ground (12 coils).
#[test]
fn stiff_current_loop_recovers_the_ideal_current_source() {
    let ki = 1e7;
    let ideal = single(odu_levitation(ForceLaw::Nonlinear), 4).unwrap();
    let stiff = single(voltage(ki), 4).unwrap();
    let mut e = all_eigenvalues(&stiff);
    let (_, _, l) = figures(&voltage(ki));
    let fast = e
        .iter()
        .position(|z| (z.re + ki / l).abs() < 0.01 * ki / l)
        .expect("current-loop pole");
    e.remove(fast);
    assert_same_roots(&e, &all_eigenvalues(&ideal), 1e-4, "single magnet");

    let v = odu_vehicle();
    let mats = v.matrices().unwrap();
    let shares = static_shares(&v, &mats).unwrap();
    let plant = |lev: Levitation| {
        let ops: Vec<_> = shares.iter().map(|&f| lev.operating_point(f)).collect();
        rigid_vehicle(&v, &mats, &lev, &ops, 4).unwrap()
    };
    let mut e = all_eigenvalues(&plant(voltage(ki)));
    let ideal = all_eigenvalues(&plant(odu_levitation(ForceLaw::Nonlinear)));
    e.sort_by(|a, b| b.re.total_cmp(&a.re));
    // The 12 current-loop poles are the fastest.
    assert!(e[e.len() - 12..].iter().all(|z| z.re < -0.5 * ki / l));
    e.truncate(e.len() - 12);
    assert_same_roots(&e, &ideal, 1e-4, "ODU vehicle");
}

/// The ideal-current PD case on a rigid guideway is `vehicle_modes`: the largest real part
/// and every damped mode's frequency and damping ratio agree to 1e-9 (relative to the
/// eigenvalue), both from the generic rigid vehicle at the nominal gaps and from the ODU
/// model at rest on rigid ground (its static solution at the nominal gaps to the solver's
/// tolerance, 1e-6 relative there).
#[test]
fn ideal_pd_on_rigid_ground_equals_vehicle_modes() {
    let v = odu_vehicle();
    let lev = odu_levitation(ForceLaw::Nonlinear);
    let mats = v.matrices().unwrap();
    let ops: Vec<_> = static_shares(&v, &mats)
        .unwrap()
        .iter()
        .map(|&f| lev.operating_point(f))
        .collect();
    let vm = vehicle_modes(&v, &mats, &ops);
    let check = |plant: &Plant, rel: f64, what: &str| {
        let sp = plant.spectrum().unwrap();
        let scale = sp.modes.iter().map(|m| m.value.norm()).fold(0.0, f64::max);
        assert!(
            (sp.least_stable().growth_rate() - vm.max_real_part).abs() <= rel * scale,
            "{what}: {} vs {}",
            sp.least_stable().growth_rate(),
            vm.max_real_part
        );
        assert_eq!(
            plant.states().len(),
            2 * v.n_dofs(),
            "{what}: no electrical state"
        );
        for m in &vm.modes {
            let w = 2.0 * std::f64::consts::PI * m.damped_frequency_hz;
            let hit = sp.modes.iter().any(|e| {
                (e.frequency_hz() - m.damped_frequency_hz).abs() * 2.0 * std::f64::consts::PI
                    <= rel * e.value.norm().max(w)
                    && (e.damping_ratio() - m.damping_ratio).abs() <= rel * 10.0
            });
            assert!(
                hit,
                "{what}: no eigenvalue for mode {} ({} Hz, zeta {})",
                m.label, m.damped_frequency_hz, m.damping_ratio
            );
        }
    };
    check(&rigid_vehicle(&v, &mats, &lev, &ops, 4).unwrap(), 1e-9, "generic");
    let scenario = Scenario {
        name: "rigid".into(),
        guideway: guideway(
            vec![ODU_L; 3],
            Support::Continuous,
            odu_section(),
            12,
            300.0,
            0.02,
        ),
        vehicle: Vehicle::Maglev(Box::new(v.clone()), lev),
        motion: constant_speed(40.5, 0.0).into(),
        run: RunSettings {
            duration: 1.0,
            time_step: 0.001,
            output_interval: 0.002,
        },
    };
    let mut s = Standstill::new(scenario).unwrap();
    let rest = s.at(40.5, true, 4).unwrap();
    assert_eq!(rest.guideway_modes, 0);
    for (g, op) in rest.gaps.iter().zip(&ops) {
        assert!((g - G0).abs() < 1e-9 * G0, "gap {g}");
        assert!((rest.forces[0] - ops[0].static_force).abs() < 1e-6 * op.static_force);
    }
    check(&rest.plant, 1e-6, "model at rest, rigid");
}

/// The participation shares sum to 1 and do not depend on the states' units: the single
/// magnet with its heave in millimetres (mass and gap coefficient rescaled) has the same
/// eigenvalues and shares; the current-loop pole is mostly electrical.
#[test]
fn participation_sums_to_one_and_ignores_units() {
    let lev = voltage(360.0);
    let metres = single(lev, 4).unwrap();
    let mech = Mechanics {
        // u = 1e-3 u_mm: kinetic energy m u'^2 / 2 = 1e-6 m u_mm'^2 / 2, gap g0 - 1e-3 u_mm
        // (the force acts on u_mm as 1e-3 F).
        m: DMatrix::from_element(1, 1, MASS * 1e-6),
        c: DMatrix::zeros(1, 1),
        k: DMatrix::zeros(1, 1),
        parts: vec![Part::Vehicle],
    };
    let mm = Plant::new(
        &mech,
        &[MagnetLoop {
            gap: vec![(0, -1e-3)],
            heave: 0,
            force: MagnetForce::Electromagnet {
                levitation: lev,
                gap: lev.nominal_gap,
                force: MASS * G,
            },
        }],
        4,
    );
    // The absolute velocity and acceleration feedback read the heave DOF: none here.
    let mm = mm.unwrap();
    let (a, b) = (metres.spectrum().unwrap(), mm.spectrum().unwrap());
    for (x, y) in a.modes.iter().zip(&b.modes) {
        assert!((x.value - y.value).norm() < 1e-9 * x.value.norm());
        let (p, q) = (
            metres.participation(x.value).unwrap(),
            mm.participation(y.value).unwrap(),
        );
        assert!((p.vehicle + p.guideway + p.electrical - 1.0).abs() < 1e-12);
        assert!(
            (p.vehicle - q.vehicle).abs() < 1e-6 && (p.electrical - q.electrical).abs() < 1e-6,
            "{p:?} vs {q:?}"
        );
        assert_eq!(p.guideway, 0.0);
    }
    // The real pole near -k_I / L is the current loop's.
    let fast = a
        .modes
        .iter()
        .min_by(|x, y| x.value.re.total_cmp(&y.value.re))
        .unwrap();
    assert_eq!(fast.value.im, 0.0);
    assert!(metres.participation(fast.value).unwrap().electrical > 0.5);
}

/// Acceleration feedback whose virtual mass `-k_i ka` cancels the mass has no state form
/// (an odd Padé order makes the direct term -1): refused, not a singular matrix used.
#[test]
fn acceleration_feedback_cancelling_the_mass_is_refused() {
    let mut lev = odu_levitation(ForceLaw::Nonlinear);
    let (k_i, _, _) = figures(&lev);
    lev.controller.acceleration_gain = MASS / k_i;
    lev.controller.delay = 0.001;
    assert!(matches!(single(lev, 3), Err(PlantError::Singular)));
    // An even order (direct term +1) adds the virtual mass instead.
    assert!(single(lev, 4).is_ok());
    assert!(matches!(single(lev, 0), Err(PlantError::PadeOrder { order: 0 })));
}

/// The ODU vehicle at rest over the ODU guideway, voltage coils with a slow current loop
/// (k_I = 10 V/A: L(g0) / k_I = 57 ms) and absolute velocity feedback kv = 150 A s/m on the
/// paper's PD gains: with the reference point over the first span's middle (x = 13.5 m) the
/// loop is stable on rigid ground and unstable on the flexible span, in a mode of about 5 Hz
/// shared by vehicle and guideway; a stiffer current loop (k_I = 20 V/A) or more velocity
/// feedback (kv = 1000 A s/m) stabilises it (docs/stability.md, "Self-excitation").
#[test]
fn flexible_span_self_excitation_of_the_odu_vehicle_at_rest() {
    let at = |ki: f64, kv: f64, rigid: bool| {
        let mut lev = voltage(ki);
        lev.controller.velocity_gain = kv;
        let scenario = Scenario {
            name: "self-excitation".into(),
            guideway: guideway(
                vec![ODU_L; 3],
                Support::Continuous,
                odu_section(),
                12,
                300.0,
                0.02,
            ),
            vehicle: Vehicle::Maglev(Box::new(odu_vehicle()), lev),
            motion: constant_speed(0.0, 20.0).into(),
            run: RunSettings {
                duration: 1.0,
                time_step: 0.001,
                output_interval: 0.002,
            },
        };
        let rest = Standstill::new(scenario).unwrap().at(13.5, rigid, 4).unwrap();
        let sp = rest.plant.spectrum().unwrap();
        let m = sp.least_stable();
        (sp.verdict(), m, rest.plant.participation(m.value).unwrap())
    };
    let (rigid, m, _) = at(10.0, 150.0, true);
    assert_eq!(rigid, Verdict::Stable, "rigid: {m:?}");
    let (flexible, m, p) = at(10.0, 150.0, false);
    assert_eq!(flexible, Verdict::Unstable);
    assert!(
        m.growth_rate() > 0.1 && (4.5..6.0).contains(&m.frequency_hz()),
        "{m:?}"
    );
    assert!(p.guideway > 0.3 && p.vehicle > 0.3, "{p:?}");
    for (ki, kv) in [(20.0, 150.0), (10.0, 1000.0)] {
        let (v, m, _) = at(ki, kv, false);
        assert_eq!(v, Verdict::Stable, "k_I {ki}, kv {kv}: {m:?}");
    }
}

/// The time domain agrees with the analysis: the same vehicle at rest over x = 13.5 m, its body
/// lifted 0.1 mm at t = 0, run for 16 s at a 0.1 mm step (the one-step lag of the sensed absolute
/// velocity is then 0.06 rad at the magnet modes): the gaps' fitted oscillation over the last
/// half of the record (`summary.json` `oscillation`) grows at the least stable eigenvalue's rate
/// within 5 % and its frequency within 1 %; with the stiffer current loop (k_I = 20 V/A) both
/// decay, at rates within 10 % of each other.
#[test]
fn self_excitation_in_the_time_domain_matches_the_least_stable_eigenvalue() {
    let case = |ki: f64| {
        let mut lev = voltage(ki);
        lev.controller.velocity_gain = 150.0;
        let mut vehicle = odu_vehicle();
        vehicle.body.initial_heave = 1e-4;
        let scenario = Scenario {
            name: "self-excitation".into(),
            guideway: guideway(
                vec![ODU_L; 3],
                Support::Continuous,
                odu_section(),
                12,
                300.0,
                0.02,
            ),
            vehicle: Vehicle::Maglev(Box::new(vehicle), lev),
            motion: constant_speed(13.5, 0.0).into(),
            run: RunSettings {
                duration: 16.0,
                time_step: 1e-4,
                output_interval: 2e-3,
            },
        };
        let rest = Standstill::new(scenario.clone())
            .unwrap()
            .at(13.5, false, 4)
            .unwrap();
        let m = rest.plant.spectrum().unwrap().least_stable();
        let out =
            maglev_core::simulation::Simulation::new(maglev_core::model::Model::new(scenario).unwrap()).run();
        assert!(out.failure.is_none(), "k_I {ki}: {:?}", out.failure);
        let o = maglev_core::simulation::gap_oscillation(&out.record).expect("an oscillation");
        println!(
            "k_I {ki}: eigenvalue {:+.4} 1/s at {:.4} Hz; time domain {:+.4} 1/s at {:.4} Hz (magnet {})",
            m.growth_rate(),
            m.frequency_hz(),
            o.growth_rate,
            o.frequency_hz,
            o.magnet
        );
        (m, o)
    };
    let (m, o) = case(10.0);
    assert!(m.growth_rate() > 0.0 && o.growth_rate > 0.0, "both grow");
    assert!(
        (o.growth_rate - m.growth_rate()).abs() < 0.05 * m.growth_rate(),
        "growth rate"
    );
    assert!(
        (o.frequency_hz - m.frequency_hz()).abs() < 0.01 * m.frequency_hz(),
        "frequency"
    );
    let (m, o) = case(20.0);
    assert!(m.growth_rate() < 0.0 && o.growth_rate < 0.0, "both decay");
    assert!(
        (o.growth_rate - m.growth_rate()).abs() < 0.1 * m.growth_rate().abs(),
        "decay rate"
    );
    assert!(
        (o.frequency_hz - m.frequency_hz()).abs() < 0.01 * m.frequency_hz(),
        "frequency"
    );
}

/// `Model::derived` (behind `maglev modes` and `maglev check`) judges voltage coils by the full
/// electrical model on rigid ground: a stiff current loop (k_I = 1e7 V/A: L / k_I = 57 ns)
/// gives the ideal source's verdict and damped modes within 1e-4, a slow one (k_I = 10 V/A) is unstable (the
/// single magnet's cubic already is), and the paper's magnets keep `vehicle_modes` bit for bit.
#[test]
fn derived_vehicle_modes_use_the_electrical_model() {
    let scenario = |lev: Levitation| Scenario {
        name: "derived".into(),
        guideway: guideway(
            vec![ODU_L; 3],
            Support::Continuous,
            odu_section(),
            12,
            300.0,
            0.02,
        ),
        vehicle: Vehicle::Maglev(Box::new(odu_vehicle()), lev),
        motion: constant_speed(0.0, 20.0).into(),
        run: RunSettings {
            duration: 0.01,
            time_step: 0.001,
            output_interval: 0.002,
        },
    };
    let modes = |lev| {
        maglev_core::model::Model::new(scenario(lev))
            .unwrap()
            .derived()
            .vehicle_modes
            .clone()
            .unwrap()
    };
    let ideal = modes(odu_levitation(ForceLaw::Nonlinear));
    let v = odu_vehicle();
    let mats = v.matrices().unwrap();
    let lev = odu_levitation(ForceLaw::Nonlinear);
    let ops: Vec<_> = static_shares(&v, &mats)
        .unwrap()
        .iter()
        .map(|&f| lev.operating_point(f))
        .collect();
    assert_eq!(ideal, vehicle_modes(&v, &mats, &ops));
    assert!(!ideal.electrical);
    let stiff = modes(voltage(1e7));
    assert!(stiff.electrical && stiff.stable);
    assert!((stiff.max_real_part - ideal.max_real_part).abs() < 1e-4 * ideal.max_real_part.abs());
    for (a, b) in stiff.modes.iter().zip(&ideal.modes) {
        assert_eq!(a.frequency_hz, b.frequency_hz, "undamped modes unchanged");
        assert!(
            (a.damped_frequency_hz - b.damped_frequency_hz).abs() < 1e-4 * b.damped_frequency_hz.max(1.0),
            "{} vs {}",
            a.damped_frequency_hz,
            b.damped_frequency_hz
        );
    }
    let slow = modes(voltage(10.0));
    assert!(slow.electrical && slow.is_unstable(), "{}", slow.max_real_part);
    let single_slow = single(voltage(10.0), 4).unwrap().spectrum().unwrap();
    assert_eq!(single_slow.verdict(), Verdict::Unstable);
}
