//! The vehicle over the guideway's surface: sign conventions, frequency response against the
//! closed-form transfer functions, random response against `|H|^2 S`, the magnet-length filter,
//! and quasi-static crossings of settled and cambered guideways against the static solution.
//!
//! The frequency and random responses run on rigid ground: the vehicle travels the approach,
//! far from the (flexible) guideway, over a surface that covers the approaches too. References
//! are computed here from the linear models: the sprung mass's `H = (k + i c w) / (k - m w^2 +
//! i c w)`, and the maglev vehicle's `(K + K_lev - w^2 M + i w (C + C_lev)) U = (K_lev + i w
//! C_lev) S`, with the levitation's linearised stiffness and damping at each magnet
//! (`src/levitation/mod.rs`). Conventions: `docs/surface.md`.

mod common;

use common::*;
use maglev_core::guideway::profile::{Feature, ProfileSpec, SupportOffset};
use maglev_core::guideway::{GuidewaySpec, Support};
use maglev_core::interaction::{Rail, Surface, SurfaceProfile};
use maglev_core::levitation::ForceLaw;
use maglev_core::model::{Model, Quantity};
use maglev_core::motion::SpeedProfile;
use maglev_core::scenario::{RunSettings, Scenario};
use maglev_core::simulation::{RunOutput, Simulation};
use maglev_core::vehicle::{SprungMass, Vehicle};
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;

/// `s(x) = a sin(2 pi x / lambda)` on both rails (and its slope).
#[derive(Debug)]
struct Sine {
    a: f64,
    lambda: f64,
}

impl SurfaceProfile for Sine {
    fn at(&self, _rail: Rail, x: f64) -> (f64, f64) {
        let k = 2.0 * PI / self.lambda;
        (self.a * (k * x).sin(), self.a * k * (k * x).cos())
    }
}

/// The ODU guideway (3 continuous 27 m spans), flat unless `profile` says otherwise.
fn odu_guideway(profile: ProfileSpec) -> GuidewaySpec {
    GuidewaySpec {
        profile,
        ..guideway(
            vec![ODU_L; 3],
            Support::Continuous,
            odu_section(),
            12,
            300.0,
            0.02,
        )
    }
}

fn scenario(
    guideway: GuidewaySpec,
    vehicle: Vehicle,
    motion: SpeedProfile,
    duration: f64,
    dt: f64,
) -> Scenario {
    Scenario {
        name: "surface".into(),
        guideway,
        vehicle,
        motion: motion.into(),
        run: RunSettings {
            duration,
            time_step: dt,
            output_interval: 2.0 * dt,
        },
    }
}

fn run_on(sc: Scenario, surface: Surface) -> RunOutput {
    let out = Simulation::new(Model::with_surface(sc, surface).expect("model builds")).run();
    assert!(out.failure.is_none(), "run failed: {:?}", out.failure);
    out
}

/// Amplitude of the sinusoid of circular frequency `w` in `y(t)` over `t >= t0`, by least
/// squares on `c0 + a cos(w t) + b sin(w t)`.
fn amplitude(t: &[f64], y: &[f64], w: f64, t0: f64) -> f64 {
    let mut n = DMatrix::<f64>::zeros(3, 3);
    let mut r = DVector::<f64>::zeros(3);
    for (&ti, &yi) in t.iter().zip(y) {
        if ti < t0 {
            continue;
        }
        let phi = [1.0, (w * ti).cos(), (w * ti).sin()];
        for i in 0..3 {
            r[i] += phi[i] * yi;
            for j in 0..3 {
                n[(i, j)] += phi[i] * phi[j];
            }
        }
    }
    let c = n.lu().solve(&r).expect("fit");
    c[1].hypot(c[2])
}

/// The sprung mass (quarter car) on rigid ground over a sine surface of wavelength `lambda` at
/// speed `v`: the steady-state body acceleration amplitude is `w^2 |H(w)| a`, `w = 2 pi v /
/// lambda`, within 1 % for wavelengths from 2 to 100 m.
#[test]
fn sprung_mass_follows_its_transfer_function() {
    let (m, k, zeta): (f64, f64, f64) = (1000.0, 1e6, 0.1);
    let c = 2.0 * zeta * (k * m).sqrt();
    let (v, a) = (20.0, 1e-3);
    for lambda in [2.0, 5.0, 20.0, 100.0] {
        let w = 2.0 * PI * v / lambda;
        let period = 2.0 * PI / w;
        let settle = 3.0f64.max(2.0 * period);
        let duration = settle + 5.0 * period;
        let motion = constant_speed(-v * duration - 50.0, v);
        let sc = scenario(
            odu_guideway(ProfileSpec::default()),
            Vehicle::SprungMass(SprungMass {
                mass: m,
                stiffness: k,
                damping: c,
            }),
            motion,
            duration,
            5e-4,
        );
        let out = run_on(sc, Surface::Custom(Box::new(Sine { a, lambda })));
        let t = column(&out, "time");
        let acc = column(&out, "body_accel");
        let got = amplitude(&t, &acc, w, settle);
        let h = Complex::new(k, c * w) / Complex::new(k - m * w * w, c * w);
        let want = w * w * h.norm() * a;
        println!(
            "lambda {lambda} m ({:.2} Hz): body accel {got:.6e} vs {want:.6e} m/s2",
            w / (2.0 * PI)
        );
        assert!(
            (got / want - 1.0).abs() < 0.01,
            "lambda {lambda}: {got} vs {want}"
        );
        // The recorded surface is the one under the contact.
        let s = column(&out, "surface_1");
        let x = column(&out, "position");
        let (sx, _) = Sine { a, lambda }.at(Rail::Centre, x[10]);
        assert!((s[10] - sx).abs() < 1e-15, "surface_1 {} vs {sx}", s[10]);
    }
}

/// The complex amplitudes `U` of the ODU vehicle's DOFs (magnets, bogies, body) over a surface
/// `S_j` at each magnet, from the linear model with the levitation's linearised stiffness and
/// damping; `lambda_j` are the magnets' forcing weights (1, or the length filter).
fn odu_linear_response(w: f64, s: &[Complex<f64>], filter: f64) -> DVector<Complex<f64>> {
    let v = odu_vehicle();
    let mats = v.matrices().unwrap();
    let shares = maglev_core::model::static_shares(&v, &mats).unwrap();
    let lev = odu_levitation(ForceLaw::Linearized);
    let n = v.n_dofs();
    let mut a = DMatrix::<Complex<f64>>::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            a[(i, j)] = Complex::new(mats.k[(i, j)] - w * w * mats.m[(i, j)], w * mats.c[(i, j)]);
        }
    }
    let mut b = DVector::<Complex<f64>>::zeros(n);
    for (j, &f0) in shares.iter().enumerate() {
        let op = lev.operating_point(f0);
        let kl = Complex::new(op.stiffness, w * op.damping);
        a[(j, j)] += kl;
        b[j] = kl * s[j] * filter;
    }
    a.lu().solve(&b).expect("frequency response")
}

/// Offsets of the ODU magnets from the reference point (m).
fn odu_offsets() -> Vec<f64> {
    let v = odu_vehicle();
    (0..v.magnets.len()).map(|j| v.magnet_offset(j)).collect()
}

/// The ODU maglev vehicle (linearised levitation) on rigid ground over a sine surface of
/// wavelength `lambda`, magnets at their centres or spread over their length.
fn odu_over_sine(lambda: f64, a: f64, spread: bool) -> (RunOutput, f64, f64, f64) {
    let v = 20.0;
    let w = 2.0 * PI * v / lambda;
    let period = 2.0 * PI / w;
    let settle = 8.0f64.max(2.0 * period);
    let duration = settle + 5.0 * period;
    let mut lev = odu_levitation(ForceLaw::Linearized);
    lev.spread_over_length = spread;
    let start = -v * duration - 50.0;
    let sc = scenario(
        odu_guideway(ProfileSpec::default()),
        Vehicle::Maglev(Box::new(odu_vehicle()), lev),
        constant_speed(start, v),
        duration,
        1e-3,
    );
    (
        run_on(sc, Surface::Custom(Box::new(Sine { a, lambda }))),
        w,
        settle,
        start,
    )
}

/// The ODU maglev vehicle with the linearised levitation law on rigid ground over a sine
/// surface: the steady-state gap of magnet 1 and the body acceleration have the amplitudes of
/// the linear model's frequency response at `f = v / lambda`, within 1 %, for wavelengths from
/// 2 to 100 m.
#[test]
fn maglev_follows_its_transfer_function() {
    let a = 5e-4;
    for lambda in [2.0, 10.0, 40.0, 100.0] {
        let (out, w, settle, start) = odu_over_sine(lambda, a, false);
        let t = column(&out, "time");
        let kappa = 2.0 * PI / lambda;
        // s_j(t) = a sin(kappa (start + o_j) + w t): complex amplitude a e^{i kappa (start + o_j)}.
        let s: Vec<Complex<f64>> = odu_offsets()
            .iter()
            .map(|o| Complex::from_polar(a, kappa * (start + o)))
            .collect();
        let u = odu_linear_response(w, &s, 1.0);
        let body = odu_vehicle().body_dof();
        let want_acc = w * w * u[body].norm();
        let want_gap = (s[0] - u[0]).norm();
        let got_acc = amplitude(&t, &column(&out, "body_accel"), w, settle);
        let got_gap = amplitude(&t, &column(&out, "gap_1"), w, settle);
        println!(
            "lambda {lambda} m ({:.2} Hz): body accel {got_acc:.5e} vs {want_acc:.5e}, gap_1 {got_gap:.5e} vs {want_gap:.5e}",
            w / (2.0 * PI)
        );
        assert!(
            (got_acc / want_acc - 1.0).abs() < 0.01,
            "lambda {lambda}: accel {got_acc} vs {want_acc}"
        );
        assert!(
            (got_gap / want_gap - 1.0).abs() < 0.01,
            "lambda {lambda}: gap {got_gap} vs {want_gap}"
        );
    }
}

/// A magnet spread over its length `l` averages the surface over it: over a short wavelength
/// the response falls by `|sinc(pi l / lambda)|` (within 2 %; the midpoint rule over 8 points
/// differs from the integral by 0.9 % here).
#[test]
fn magnet_length_filters_short_wavelengths() {
    let (lambda, a) = (2.0, 5e-4);
    let l = odu_vehicle().magnets[0].length;
    let amp = |spread: bool| {
        let (out, w, settle, _) = odu_over_sine(lambda, a, spread);
        let t = column(&out, "time");
        amplitude(&t, &column(&out, "body_accel"), w, settle)
    };
    let ratio = amp(true) / amp(false);
    let x = PI * l / lambda;
    let sinc = (x.sin() / x).abs();
    println!(
        "l / lambda = {:.2}: response ratio {ratio:.4}, |sinc| {sinc:.4}",
        l / lambda
    );
    assert!((ratio / sinc - 1.0).abs() < 0.02, "{ratio} vs {sinc}");
}

/// The ODU maglev vehicle (linearised law) over a random profile on rigid ground: the PSD of
/// the body acceleration from the run matches `|H(f)|^2 S(f)` of the linear model, one-third
/// octave band by band over 0.5-20 Hz, within 15 %. `S(f) = S_Omega(2 pi f / v) 2 pi / v` is the
/// profile's PSD seen at speed `v` (`docs/surface.md`), `H` the body acceleration per unit
/// surface with each magnet's phase.
#[test]
fn random_response_matches_the_linear_model() {
    use maglev_core::guideway::profile::{Irregularity, Spectrum};
    let v = 20.0;
    let duration = 230.0;
    let start = -v * duration - 100.0;
    let mut irr = Irregularity::new(Spectrum::GermanLow, 7);
    irr.wavelength_min = 0.8;
    irr.wavelength_max = 120.0;
    let spec = ProfileSpec {
        irregularity: Some(irr.clone()),
        ..Default::default()
    };
    let sc = scenario(
        odu_guideway(spec),
        Vehicle::Maglev(Box::new(odu_vehicle()), odu_levitation(ForceLaw::Linearized)),
        constant_speed(start, v),
        duration,
        1e-3,
    );
    let out = Simulation::new(Model::new(sc).expect("model builds")).run();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let acc = column(&out, "body_accel");
    let fs = 1.0 / (2e-3);
    let skip = (30.0 * fs) as usize;
    let opts = maglev_core::ride::WelchOptions {
        segment_length: Some((8.0 * fs) as usize),
        ..Default::default()
    };
    let psd = maglev_core::ride::welch(&acc[skip..], fs, &opts).unwrap();
    let offsets = odu_offsets();
    let body = odu_vehicle().body_dof();
    let theory = |f: f64| {
        let w = 2.0 * PI * f;
        let kappa = w / v;
        let s: Vec<Complex<f64>> = offsets
            .iter()
            .map(|o| Complex::from_polar(1.0, kappa * o))
            .collect();
        let u = odu_linear_response(w, &s, 1.0);
        let h2 = (w * w * u[body].norm()).powi(2);
        h2 * irr.target_psd(kappa) * 2.0 * PI / v
    };
    let mut worst = 0.0f64;
    let mut f_lo = 0.5;
    // Third-octave bands from 0.5 Hz; the last one ends at 20 Hz (16-20 Hz).
    while f_lo < 20.0 - 1e-9 {
        let f_hi = (f_lo * 2f64.powf(1.0 / 3.0)).min(20.0);
        let bins: Vec<usize> = (0..psd.frequency_hz.len())
            .filter(|&i| psd.frequency_hz[i] >= f_lo && psd.frequency_hz[i] < f_hi)
            .collect();
        let sim: f64 = bins.iter().map(|&i| psd.density[i]).sum();
        let th: f64 = bins.iter().map(|&i| theory(psd.frequency_hz[i])).sum();
        let err = sim / th - 1.0;
        println!(
            "{f_lo:6.2}-{f_hi:6.2} Hz ({} bins): sim/theory {:.3}",
            bins.len(),
            sim / th
        );
        worst = worst.max(err.abs());
        f_lo = f_hi;
    }
    assert!(worst < 0.15, "worst band error {worst}");
}

/// Convention: a surface 1 mm higher everywhere leaves every static gap as it is and lifts the
/// levitated vehicle by 1 mm (the magnets hang below the surface and follow it).
#[test]
fn a_higher_surface_lifts_the_vehicle_and_keeps_the_gaps() {
    let lev = odu_levitation(ForceLaw::Nonlinear);
    let make = |profile: ProfileSpec| {
        let sc = scenario(
            odu_guideway(profile),
            Vehicle::Maglev(Box::new(odu_vehicle()), lev),
            constant_speed(5.0, 0.0),
            0.01,
            1e-3,
        );
        Model::new(sc).expect("model builds")
    };
    let flat = make(ProfileSpec::default());
    let position: Vec<f64> = (-50..=150).map(f64::from).collect();
    let raised = make(ProfileSpec {
        measured: Some(
            maglev_core::guideway::profile::MeasuredProfile::single(
                position.clone(),
                vec![1e-3; position.len()],
            )
            .unwrap(),
        ),
        ..Default::default()
    });
    let (sf, sr) = (flat.system(), raised.system());
    for j in 0..12 {
        assert!(
            (sf.r()[j] - sr.r()[j]).abs() < 1e-12,
            "gap {j}: {} vs {}",
            sf.r()[j],
            sr.r()[j]
        );
    }
    let vo = flat.guideway.n_modes();
    let v = odu_vehicle();
    for d in [v.body_dof(), v.bogie_dof(0), v.bogie_dof(1), 0] {
        let lift = sr.state.x[vo + d] - sf.state.x[vo + d];
        assert!((lift - 1e-3).abs() < 1e-9, "DOF {d} lifted by {lift} m");
    }
}

/// Convention: a step up of 1 mm at a joint (support 1) first opens the gap of the leading
/// magnet: the front magnets reach it first, and their gaps open by the step.
#[test]
fn a_step_up_first_opens_the_leading_magnets_gap() {
    let lev = odu_levitation(ForceLaw::Nonlinear);
    let run = |profile: ProfileSpec| {
        let sc = scenario(
            odu_guideway(profile),
            Vehicle::Maglev(Box::new(odu_vehicle()), lev),
            constant_speed(10.0, 10.0),
            2.5,
            1e-3,
        );
        Simulation::new(Model::new(sc).unwrap()).run()
    };
    let flat = run(ProfileSpec::default());
    let step = run(ProfileSpec {
        steps: vec![SupportOffset {
            support: 1,
            value: 1e-3,
        }],
        ..Default::default()
    });
    let offsets = odu_offsets();
    let first_open = |j: usize| {
        let (a, b) = (
            flat.record.column_of(Quantity::Gap, j).unwrap(),
            step.record.column_of(Quantity::Gap, j).unwrap(),
        );
        (0..a.len()).find(|&i| b[i] - a[i] > 0.5e-3)
    };
    let times: Vec<Option<usize>> = (0..12).map(first_open).collect();
    let lead = (0..12)
        .max_by(|&i, &k| offsets[i].total_cmp(&offsets[k]))
        .unwrap();
    let first = (0..12).filter_map(|j| times[j].map(|t| (t, j))).min().unwrap();
    println!(
        "first rows opening by > 0.5 mm: {times:?}; leading magnet {}",
        lead + 1
    );
    assert_eq!(
        offsets[first.1], offsets[lead],
        "the first gap to open is a leading magnet's"
    );
    // Where the leading magnet crosses the support, its gap opens by about the step.
    let x = column(&step, "position");
    let i = (0..x.len()).find(|&i| x[i] + offsets[lead] >= ODU_L).unwrap();
    let gj = step.record.column_of(Quantity::Gap, lead).unwrap();
    let g0 = flat.record.column_of(Quantity::Gap, lead).unwrap();
    assert!(
        (gj[i + 1] - g0[i + 1] - 1e-3).abs() < 0.2e-3,
        "{}",
        gj[i + 1] - g0[i + 1]
    );
}

/// A vehicle creeping at 1 m/s over a guideway with a settled support (and, separately, a
/// cambered one and a dip) follows the static solution of the deflected, offset guideway: the
/// guideway under the vehicle's static loads, the vehicle held by each magnet's levitation
/// stiffness to the surface minus that deflection; body heave and every gap within 1 % of the
/// 5 mm offset.
#[test]
fn creeping_vehicle_follows_the_static_solution_of_settled_and_cambered_guideways() {
    let cases = [
        (
            "settlement",
            ProfileSpec {
                settlement: vec![SupportOffset {
                    support: 1,
                    value: 5e-3,
                }],
                ..Default::default()
            },
        ),
        (
            "camber",
            ProfileSpec {
                camber: 5e-3,
                ..Default::default()
            },
        ),
        (
            "dip",
            ProfileSpec {
                features: vec![Feature::Dip {
                    position: 30.0,
                    length: 12.0,
                    depth: 5e-3,
                }],
                ..Default::default()
            },
        ),
    ];
    let v = odu_vehicle();
    let offsets = odu_offsets();
    let lev = odu_levitation(ForceLaw::Nonlinear);
    for (name, profile) in cases {
        let sc = scenario(
            odu_guideway(profile.clone()),
            Vehicle::Maglev(Box::new(v.clone()), lev),
            constant_speed(-12.0, 1.0),
            100.0,
            1e-3,
        );
        let model = Model::new(sc).unwrap();
        let gw = model.guideway.clone();
        let loads = model.static_loads();
        let surface_of = |x: f64| model.interaction().surface_at(Rail::Left, x).0;
        let surface: Vec<Vec<f64>> = (0..=100)
            .map(|i| offsets.iter().map(|o| surface_of(-12.0 + i as f64 + o)).collect())
            .collect();
        let out = Simulation::new(model).run();
        // The static solution at each position: the guideway deflected under the vehicle's
        // static loads (full FE stiffness); each magnet held by its levitation stiffness to the
        // surface minus that deflection, `(K + K_lev) u = K_lev (s - w)`; gaps `g0 + (s - w) - u`.
        let mats = v.matrices().unwrap();
        let nm = v.magnets.len();
        let shares = maglev_core::model::static_shares(&v, &mats).unwrap();
        let mut k = mats.k.clone();
        let klev: Vec<f64> = shares.iter().map(|&f| lev.operating_point(f).stiffness).collect();
        for j in 0..nm {
            k[(j, j)] += klev[j];
        }
        let k = k.lu();
        let x = column(&out, "position");
        let h = column(&out, "body_heave");
        let gaps: Vec<Vec<f64>> = (0..nm)
            .map(|j| out.record.column_of(Quantity::Gap, j).unwrap())
            .collect();
        let mut worst = (0.0f64, 0.0f64);
        for i in (0..x.len()).step_by(500) {
            let kk = (x[i] + 12.0).round() as usize;
            assert!((x[i] - (-12.0 + kk as f64)).abs() < 1e-9);
            let sol = gw.static_solution(
                &loads
                    .iter()
                    .map(|f| (x[i] + f.offset, f.force))
                    .collect::<Vec<_>>(),
            );
            let target: Vec<f64> = (0..nm)
                .map(|j| surface[kk][j] - gw.static_deflection_at(&sol, x[i] + offsets[j]))
                .collect();
            let mut rhs = DVector::zeros(v.n_dofs());
            for j in 0..nm {
                rhs[j] = klev[j] * target[j];
            }
            let u = k.solve(&rhs).unwrap();
            worst.0 = worst.0.max((h[i] - h[0] - u[v.body_dof()]).abs());
            for j in 0..nm {
                worst.1 = worst.1.max((gaps[j][i] - (G0 + target[j] - u[j])).abs());
            }
        }
        println!(
            "{name}: body heave within {:.3e} m, gaps within {:.3e} m of the static solution (offset 5 mm)",
            worst.0, worst.1
        );
        assert!(worst.0 < 0.01 * 5e-3, "{name}: body heave off by {} m", worst.0);
        assert!(
            worst.1 < 0.01 * 5e-3,
            "{name}: a gap off nominal by {} m",
            worst.1
        );
    }
}

/// Newton's setting for fast-moving offsets (a cubic start and a kept matrix corrected for the
/// laws' change, on by default over a surface that is not flat) steers the iteration only: the
/// ODU run (nonlinear magnets, flexible guideway) over a `german_low` guideway with partly
/// coherent rails gives the same histories with it off. The forces converge to 1e-8 of their
/// size either way, so the gaps, deflections and body accelerations agree far below anything
/// a run reports.
#[test]
fn newton_setting_for_a_rough_surface_does_not_move_the_solution() {
    use maglev_core::guideway::profile::{Irregularity, Sides, Spectrum};
    let mut irr = Irregularity::new(Spectrum::GermanLow, 1);
    irr.sides = Sides::Independent;
    let spec = ProfileSpec {
        irregularity: Some(irr),
        ..Default::default()
    };
    let sc = scenario(
        odu_guideway(spec),
        Vehicle::Maglev(Box::new(odu_vehicle()), odu_levitation(ForceLaw::Nonlinear)),
        constant_speed(-10.0, 20.0),
        5.5,
        1e-3,
    );
    let on = Model::new(sc.clone()).expect("model builds");
    let mut off = Model::new(sc).expect("model builds");
    off.expect_fast_offsets(false);
    let (a, b) = (Simulation::new(on).run(), Simulation::new(off).run());
    assert!(a.failure.is_none() && b.failure.is_none());
    let worst = |name: &str| {
        let (x, y) = (column(&a, name), column(&b, name));
        let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let diff = x.iter().zip(&y).fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
        (diff, scale)
    };
    // Measured: 9e-10, 1.9e-8 and 2e-10 of the scale.
    for (name, rel) in [("gap_1", 1e-8), ("body_accel", 2e-7), ("deflection_mid_2", 1e-8)] {
        let (d, scale) = worst(name);
        assert!(
            d < rel * scale,
            "{name} differs by {d:e} (largest value {scale:e})"
        );
    }
}

/// A profile seen through `at` alone: the trait's default `sample`, point by point.
#[derive(Debug)]
struct AtOnly(maglev_core::guideway::profile::GuidewayProfile);

impl SurfaceProfile for AtOnly {
    fn at(&self, rail: Rail, x: f64) -> (f64, f64) {
        self.0.at(rail, x)
    }
}

/// The time loop reads the surface under the magnets from rows sampled ahead of it, one load
/// point along many steps at a time (four at a time where the CPU has AVX2). Over a random
/// guideway with camber, magnets spread over their length (a weighted mean of points) and the
/// vehicle starting on the approach: the run gives the same histories, bit for bit, as over
/// the same profile seen only through `at`, and the surface recorded under each magnet in each
/// row is the weighted mean of `at` over its points at that row's time.
#[test]
fn the_surface_sampled_ahead_is_the_surface_at_each_step() {
    use maglev_core::guideway::profile::{Irregularity, Sides, Spectrum};
    let mut irr = Irregularity::new(Spectrum::GermanHigh, 7);
    irr.sides = Sides::Independent;
    let spec = ProfileSpec {
        irregularity: Some(irr),
        camber: 2e-3,
        ..Default::default()
    };
    let mut lev = odu_levitation(ForceLaw::Nonlinear);
    lev.spread_over_length = true;
    let sc = scenario(
        odu_guideway(spec),
        Vehicle::Maglev(Box::new(odu_vehicle()), lev),
        constant_speed(-10.0, 20.0),
        1.0,
        1e-3,
    );
    let model = Model::new(sc.clone()).expect("model builds");
    let p = match model.interaction().surface() {
        Surface::Profile(p) => (**p).clone(),
        s => panic!("a built profile, not {s:?}"),
    };
    let magnets = model.interaction().magnets().to_vec();
    assert!(magnets.iter().all(|m| m.offsets.len() > 1));
    let ahead = Simulation::new(model).run();
    let pointwise = run_on(sc.clone(), Surface::Custom(Box::new(AtOnly(p.clone()))));
    assert!(ahead.failure.is_none());
    assert_eq!(ahead.record.channels, pointwise.record.channels);
    assert!(ahead.record.data == pointwise.record.data, "the histories differ");
    let time = column(&ahead, "time");
    for (j, m) in magnets.iter().enumerate() {
        let recorded = column(&ahead, &format!("surface_{}", j + 1));
        for (&t, &h) in time.iter().zip(&recorded) {
            let x = sc.motion.position(t);
            let mean: f64 = m.offsets.iter().map(|&o| m.weight * p.at(m.rail, x + o).0).sum();
            assert_eq!(h, mean, "magnet {} at t = {t}", j + 1);
        }
    }
}
