//! Shared helpers of the guideway verification suites (`tests/verification.rs`,
//! `tests/convergence.rs`): section data, scenario builders, closed forms and error norms.
//!
//! Closed forms and tables are from `docs/benchmarks.md` (cited as "notes").
//! Nothing here calls the library to compute a reference value.
#![allow(dead_code)]

use std::f64::consts::PI;

use maglev_core::guideway::{GuidewaySpec, Section, Support};
use maglev_core::levitation::{ForceLaw, Levitation};
use maglev_core::model::Model;
use maglev_core::motion::{Motion, SpeedProfile};
use maglev_core::scenario::{RunSettings, Scenario};
use maglev_core::simulation::{RunOutput, Simulation};
use maglev_core::vehicle::{Bogie, CarBody, MaglevVehicle, Magnet, SecondarySpring, SpringDamping, Vehicle};

/// ODU span length (m), seed paper Sec. 2 / `docs/odu-model.md`.
pub const ODU_L: f64 = 27.0;

/// ODU guideway section, the paper's Table 1: E = 3.498e10 Pa, rho = 2409 kg/m^3,
/// A = 0.5203 m^2, I = 0.0895 m^4.
pub fn odu_section() -> Section {
    Section {
        youngs_modulus: 3.498e10,
        density: 2409.0,
        area: 0.5203,
        second_moment: 0.0895,
    }
}

/// EI (N m^2), computed here from the section fields (not through the library).
pub fn ei(s: &Section) -> f64 {
    s.youngs_modulus * s.second_moment
}

/// Mass per length rho A (kg/m).
pub fn mu(s: &Section) -> f64 {
    s.density * s.area
}

/// Closed-form frequency (Hz) of mode `n` of a simply supported Euler-Bernoulli span:
/// `f_n = (n pi / L)^2 sqrt(EI / mu) / (2 pi)` (notes, "Conventions").
pub fn ss_frequency(s: &Section, l: f64, n: usize) -> f64 {
    let k = n as f64 * PI / l;
    k * k * (ei(s) / mu(s)).sqrt() / (2.0 * PI)
}

/// `lambda_n L` of equal-span continuous beams pinned at every support (notes B4 table,
/// "2 spans" and "3 spans" columns, from the exact dynamic-stiffness roots; cf. Blevins 1979,
/// multispan beams). `f_n = (lambda_n L)^2 / (2 pi L^2) sqrt(EI / mu)`.
#[allow(clippy::approx_constant)] // table values, 7 significant digits
pub const LAMBDA_L_2_SPANS: [f64; 9] = [
    3.141593, 3.926602, 6.283185, 7.068583, 9.424778, 10.210176, 12.566371, 13.351769, 15.707963,
];
#[allow(clippy::approx_constant)]
pub const LAMBDA_L_3_SPANS: [f64; 9] = [
    3.141593, 3.556408, 4.297529, 6.283185, 6.707596, 7.429541, 9.424778, 9.848793, 10.571561,
];

/// A guideway specification.
pub fn guideway(
    spans: Vec<f64>,
    support: Support,
    section: Section,
    elements_per_span: usize,
    max_mode_frequency: f64,
    damping_ratio: f64,
) -> GuidewaySpec {
    GuidewaySpec {
        spans,
        support,
        section,
        damping_ratio,
        elements_per_span,
        max_mode_frequency,
        profile: Default::default(),
        structures: Vec::new(),
    }
}

/// One simply supported span.
pub fn ss_span(
    section: Section,
    l: f64,
    elements: usize,
    max_mode_frequency: f64,
    damping: f64,
) -> GuidewaySpec {
    guideway(
        vec![l],
        Support::SimplySupported,
        section,
        elements,
        max_mode_frequency,
        damping,
    )
}

/// Constant speed from t = 0 (no hold, no ramp).
pub fn constant_speed(start: f64, speed: f64) -> SpeedProfile {
    SpeedProfile {
        start,
        speed,
        hold_time: 0.0,
        ramp_time: 0.0,
    }
}

/// Build and run a scenario; panics if the model cannot be built or the run fails.
pub fn run(
    guideway: GuidewaySpec,
    vehicle: Vehicle,
    motion: impl Into<Motion>,
    duration: f64,
    time_step: f64,
    output_every: usize,
) -> RunOutput {
    let scenario = Scenario {
        name: "verification".into(),
        guideway,
        vehicle,
        motion: motion.into(),
        run: RunSettings {
            duration,
            time_step,
            output_interval: time_step * output_every as f64,
        },
    };
    let out = Simulation::new(Model::new(scenario).expect("model builds")).run();
    assert!(out.failure.is_none(), "run failed: {:?}", out.failure);
    out
}

/// A recorded column (panics with the channel list if absent).
pub fn column(out: &RunOutput, name: &str) -> Vec<f64> {
    out.record
        .column(name)
        .unwrap_or_else(|| panic!("no channel {name:?}; channels: {:?}", out.record.channels))
}

/// Largest |a_i - b_i| over the common length.
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// Root mean square of a_i - b_i over the common length.
pub fn rms_diff(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    assert!(n > 0);
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / n as f64).sqrt()
}

/// Largest |a_i|.
pub fn max_abs(a: &[f64]) -> f64 {
    a.iter().map(|x| x.abs()).fold(0.0, f64::max)
}

/// Largest a_i.
pub fn max_of(a: &[f64]) -> f64 {
    a.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// Observed order of convergence from errors at two resolutions differing by `ratio`.
pub fn observed_order(e_coarse: f64, e_fine: f64, ratio: f64) -> f64 {
    (e_coarse / e_fine).ln() / ratio.ln()
}

/// ODU nominal gap g0 = 0.3 in (paper Sec. 3.1).
pub const G0: f64 = 0.00762;

/// ODU levitation parameters (paper Eqs. 2-3; scenarios/odu.toml).
pub fn odu_levitation(law: ForceLaw) -> Levitation {
    Levitation {
        force_law: law,
        nominal_gap: G0,
        magnet_constant: 0.002168,
        proportional_gain: 110.0 / 0.0254,
        derivative_gain: 1.5 / 0.0254,
        spread_over_length: false,
        max_gap: 0.02,
        max_current: 100.0,
        coil: maglev_core::levitation::Coil::IDEAL,
        controller: maglev_core::levitation::Controller::default(),
    }
}

/// The ODU vehicle of scenarios/odu.toml (body, 2 bogies, 4 springs, 12 magnets) with the
/// hand-tuned body of its earlier versions (body 8,212.4 kg, bogies 800 kg, pitch and roll
/// inertia 105,000 and 10,800 kg m2; docs/odu-model.md): these tests' stability figures
/// (which current loop stabilises the vehicle over a span) are for that body.
pub fn odu_vehicle() -> MaglevVehicle {
    let bogie = |position| Bogie {
        mass: 800.0,
        pitch_inertia: 1400.0,
        roll_inertia: 300.0,
        position,
    };
    let spring = |bogie, x, y, stiffness| SecondarySpring {
        bogie,
        x,
        y,
        stiffness,
        damping: SpringDamping::Ratio(0.025),
    };
    let mut magnets = Vec::new();
    for b in 0..2 {
        for x in [-1.5, 0.0, 1.5] {
            for y in [0.9, -0.9] {
                magnets.push(Magnet {
                    bogie: b,
                    x,
                    y,
                    mass: 89.8,
                    stiffness: 3.23e7,
                    damping: 2692.0,
                    length: 1.2,
                    levitation: None,
                });
            }
        }
    }
    MaglevVehicle {
        body: CarBody {
            mass: 8212.4,
            pitch_inertia: 105000.0,
            roll_inertia: 10800.0,
            initial_heave: 0.0,
        },
        bogies: vec![bogie(3.03), bogie(-4.37)],
        magnets,
        springs: vec![
            spring(0, 3.03, 0.45, 2.353e6),
            spring(0, 3.03, -0.45, 2.359e6),
            spring(1, -4.37, 0.45, 1.637e6),
            spring(1, -4.37, -0.45, 1.629e6),
        ],
    }
}
