//! Speed profiles in a run: the ODU vehicle accelerating, cruising and braking to a stop over
//! the middle of the second span of the three-span continuous ODU guideway, then standing
//! there. At rest its state must become the model's static solution of the vehicle parked
//! there, and nothing may divide by its zero speed.
//!
//! References computed here: the parked vehicle's static equilibrium (`Model::new` solves it,
//! the first recorded row) and the standstill analysis's equilibrium gaps.

mod common;

use common::*;
use maglev_core::guideway::{GuidewaySpec, Support};
use maglev_core::levitation::ForceLaw;
use maglev_core::model::Model;
use maglev_core::motion::{Motion, Piecewise, Segment, SegmentKind};
use maglev_core::scenario::{RunSettings, Scenario};
use maglev_core::simulation::{RunOutput, Simulation};
use maglev_core::stability::standstill::Standstill;
use maglev_core::vehicle::Vehicle;

/// Where the vehicle stops: the middle of the second 27 m span (m).
const STOP: f64 = 1.5 * ODU_L;

fn odu_guideway() -> GuidewaySpec {
    guideway(
        vec![ODU_L; 3],
        Support::Continuous,
        odu_section(),
        12,
        300.0,
        0.02,
    )
}

fn scenario(motion: Motion, duration: f64) -> Scenario {
    Scenario {
        name: "motion".into(),
        guideway: odu_guideway(),
        vehicle: Vehicle::Maglev(Box::new(odu_vehicle()), odu_levitation(ForceLaw::Nonlinear)),
        motion,
        run: RunSettings {
            duration,
            time_step: 1e-3,
            output_interval: 2e-3,
        },
    }
}

fn segment(kind: SegmentKind) -> Segment {
    Segment {
        kind,
        speed: None,
        rate: None,
        duration: None,
        distance: None,
    }
}

/// scenarios/odu_brake.toml's profile: 0 -> 7.5 m/s at 1.5 m/s^2 (18.75 m), cruise 5 m, brake to
/// rest over 16.75 m, so that the reference point stops at x = 40.5 m; then `dwell` s at rest.
fn brake_to_midspan(dwell: f64) -> Motion {
    use SegmentKind::*;
    let segments = [
        Segment {
            speed: Some(7.5),
            rate: Some(1.5),
            ..segment(Accelerate)
        },
        Segment {
            distance: Some(5.0),
            ..segment(Cruise)
        },
        Segment {
            speed: Some(0.0),
            distance: Some(16.75),
            ..segment(Brake)
        },
        Segment {
            duration: Some(dwell),
            ..segment(Dwell)
        },
    ];
    Piecewise::from_segments(0.0, 0.0, &segments).unwrap().into()
}

fn run(sc: Scenario) -> RunOutput {
    let out = Simulation::new(Model::new(sc).expect("model builds")).run();
    assert!(out.failure.is_none(), "run failed: {:?}", out.failure);
    out
}

/// Row `r` of the record (negative: from the end), by channel name.
fn row(out: &RunOutput, r: isize) -> Vec<(String, f64)> {
    let n = out.record.channels.len();
    let rows = out.record.rows() as isize;
    let r = if r < 0 { rows + r } else { r } as usize;
    out.record
        .channels
        .iter()
        .map(|c| c.name.clone())
        .zip(out.record.data[r * n..(r + 1) * n].iter().copied())
        .collect()
}

/// Braking to a stop over mid-span ends in the static equilibrium of the vehicle parked there.
///
/// Tolerance: at the stop the state differs from the static one by the moving-load response
/// at low speed, about 1e-4 of the static deflection and 5e-8 m of gap (measured with a 0.5 s
/// dwell). That residual decays with the slowest damped mode of the coupled system, the
/// guideway's first mode (f1 = 3.4 Hz, zeta = 0.02: zeta omega1 = 0.43 1/s; the measured decay
/// is 0.3-0.5 1/s), so after the 8 s dwell it is below 1e-4 e^(-0.3 x 7.5) = 1e-5 of the
/// static deflection and 5e-8 e^(-2.25) = 5e-9 m of gap. Checked at twice those: 2e-5 of the
/// static mid-span deflection, 1e-8 m for every gap (0.13 % of the 7.6 mm gap).
#[test]
fn braking_to_a_stop_ends_in_the_parked_static_equilibrium() {
    let dwell = 8.0;
    let motion = brake_to_midspan(dwell);
    let t_rest = motion.rest_time().unwrap();
    assert!((motion.position(t_rest) - STOP).abs() < 1e-12);
    // To the end of the dwell, rounded up to whole output intervals.
    let t_end = (t_rest / 2e-3).ceil() * 2e-3;
    let braked = run(scenario(motion, t_end));
    let parked = run(scenario(constant_speed(STOP, 0.0).into(), 2e-3));
    let (end, rest) = (row(&braked, -1), row(&parked, 0));
    assert!(
        (end[0].1 - t_end).abs() < 1e-9,
        "the run ends at {}, not {t_end}",
        end[0].1
    );
    let value = |r: &[(String, f64)], name: &str| r.iter().find(|(n, _)| n == name).unwrap().1;
    assert_eq!(value(&end, "position"), STOP);
    assert_eq!(value(&end, "speed"), 0.0);
    let w_static = value(&rest, "deflection_mid_2");
    assert!(
        w_static > 6e-3,
        "the parked vehicle deflects span 2 by {w_static} m"
    );
    for k in 1..=3 {
        let name = format!("deflection_mid_{k}");
        let (a, b) = (value(&end, &name), value(&rest, &name));
        assert!(
            (a - b).abs() <= 2e-5 * w_static,
            "{name}: {a} after braking, {b} parked"
        );
    }
    let mut gaps = 0;
    for ((name, a), (_, b)) in end.iter().zip(&rest).filter(|((n, _), _)| n.starts_with("gap_")) {
        assert!((a - b).abs() <= 1e-8, "{name}: {a} after braking, {b} parked");
        gaps += 1;
    }
    assert_eq!(gaps, 12);
    // The standstill analysis places the vehicle at rest there on its own: the same gaps.
    let at_rest = Standstill::new(scenario(constant_speed(STOP, 0.0).into(), 1.0))
        .and_then(|mut s| s.at(STOP, false, 2))
        .expect("standstill at mid-span");
    for (j, g) in at_rest.gaps.iter().enumerate() {
        let a = value(&end, &format!("gap_{}", j + 1));
        assert!(
            (a - g).abs() <= 1e-8,
            "gap_{}: {a} after braking, {g} at standstill",
            j + 1
        );
    }
    // At rest nothing is divided by the zero speed: every row is finite (a row that is not is
    // dropped, so the count tells), the span it stands on is not crossed (no DAF).
    let rows = braked.record.rows();
    assert_eq!(rows, (t_end / 2e-3).round() as usize + 1);
    assert!(braked.record.data.iter().all(|v| v.is_finite()));
    let s = &braked.summary;
    assert!(s.spans[0].crossed && s.spans[0].dynamic_amplification.is_finite());
    assert!(!s.spans[1].crossed && s.spans[1].dynamic_amplification.is_nan());
}
