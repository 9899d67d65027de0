//! Validation of trains: cars joined by couplers, and trains of moving forces.
//!
//! References: rest on rigid ground and the balance of forces are exact; the static deflection
//! is the full finite-element static solution (`Guideway::static_solution`, every mode kept so
//! that the modal model is the FE model); the resonances of a train of equal moving forces
//! at spacing d on a simply supported span are at `v_k = f1 d / k` (Fryba, *Vibration of
//! solids and structures under moving loads*, 1999, Sec. 1.5: the k-th harmonic of the load
//! period d / v at the first natural frequency f1).

mod common;

use common::*;
use maglev_core::guideway::{Guideway, Support};
use maglev_core::levitation::ForceLaw;
use maglev_core::model::Model;
use maglev_core::scenario::{RunSettings, Scenario};
use maglev_core::simulation::{RunOutput, Simulation};
use maglev_core::vehicle::{Car, Coupler, PointForce, Train, Vehicle, G};

/// Car spacing (m): 1.4 m between the magnets of adjacent ODU cars.
const SPACING: f64 = 13.0;

/// `n` ODU cars `SPACING` apart, couplers between neighbours at mid-way; car `heavy` (if any)
/// carries `extra` kg more body mass.
fn odu_train(n: usize, heavy: Option<usize>, extra: f64) -> Train {
    let cars = (0..n)
        .map(|c| {
            let mut v = odu_vehicle();
            if heavy == Some(c) {
                v.body.mass += extra;
            }
            Car {
                vehicle: v,
                levitation: odu_levitation(ForceLaw::Nonlinear),
                offset: SPACING * c as f64,
            }
        })
        .collect();
    let couplers = (1..n)
        .map(|c| Coupler {
            front: c - 1,
            rear: c,
            stiffness: 1.0e6,
            damping: 2.0e4,
            pitch_stiffness: 1.0e6,
            front_x: -0.5 * SPACING,
            rear_x: 0.5 * SPACING,
        })
        .collect();
    Train { cars, couplers }
}

fn train_run(train: Train, start: f64, speed: f64, duration: f64, max_mode_frequency: f64) -> RunOutput {
    run(
        guideway(
            vec![ODU_L; 3],
            Support::Continuous,
            odu_section(),
            12,
            max_mode_frequency,
            0.02,
        ),
        Vehicle::Train(Box::new(train)),
        constant_speed(start, speed),
        duration,
        1e-3,
        1,
    )
}

/// Stretch (m) of each coupler from its free state (`Train::coupler_free_state`): the relative
/// heave of its two attachment points, from the recorded body heave and pitch of the cars it
/// joins, at every row.
fn coupler_stretch(out: &RunOutput, t: &Train) -> Vec<Vec<f64>> {
    let free = t.coupler_free_state().unwrap();
    t.couplers
        .iter()
        .zip(free)
        .map(|(cp, (d0, _))| {
            let col = |c: usize, q: &str| column(out, &format!("car_{}_body_{q}", c + 1));
            let (zf, pf, zr, pr) = (
                col(cp.front, "heave"),
                col(cp.front, "pitch"),
                col(cp.rear, "heave"),
                col(cp.rear, "pitch"),
            );
            (0..zf.len())
                .map(|i| zf[i] + cp.front_x * pf[i] - zr[i] - cp.rear_x * pr[i] - d0)
                .collect()
        })
        .collect()
}

/// Identical cars parked on the rigid approach, and crossing it at 20 m/s: every gap nominal,
/// no coupler stretched, no body acceleration.
#[test]
fn identical_cars_on_rigid_ground_stay_at_rest() {
    for speed in [0.0, 20.0] {
        let t = odu_train(3, None, 0.0);
        let out = train_run(t.clone(), -1000.0, speed, 1.0, 100.0);
        let mut dg: f64 = 0.0;
        for c in 1..=3 {
            for j in 1..=12 {
                let g = column(&out, &format!("car_{c}_gap_{j}"));
                dg = dg.max(g.iter().map(|x| (x - G0).abs()).fold(0.0, f64::max));
            }
        }
        let stretch = coupler_stretch(&out, &t)
            .iter()
            .flatten()
            .fold(0.0f64, |a, s| a.max(s.abs()));
        let acc = (1..=3)
            .map(|c| max_abs(&column(&out, &format!("car_{c}_body_accel"))))
            .fold(0.0, f64::max);
        println!("speed {speed}: max |gap - g0| {dg:.3e} m, max coupler stretch {stretch:.3e} m, max body accel {acc:.3e} m/s2");
        assert!(dg < 1e-12, "gap {dg}");
        assert!(stretch < 1e-12, "coupler stretch {stretch}");
        assert!(acc < 1e-9, "body accel {acc}");
    }
}

/// A heavier middle car parked on rigid ground: the couplers, mounted on the parked cars,
/// carry no load; each car's magnets carry its own weight, and the train stays at rest.
#[test]
fn parked_couplers_carry_no_load_whatever_the_cars_weigh() {
    let t = odu_train(3, Some(1), 2000.0);
    let out = train_run(t.clone(), -1000.0, 0.0, 0.5, 100.0);
    for (c, car) in t.cars.iter().enumerate() {
        let w = car.vehicle.total_mass() * G;
        let sum: f64 = (1..=12)
            .map(|j| column(&out, &format!("car_{}_force_{j}", c + 1))[0])
            .sum();
        println!(
            "car {}: magnet forces {sum:.4} N, weight {w:.4} N (rel {:.2e})",
            c + 1,
            sum / w - 1.0
        );
        assert!((sum - w).abs() <= 1e-9 * w);
    }
    let stretch = coupler_stretch(&out, &t)
        .iter()
        .flatten()
        .fold(0.0f64, |a, s| a.max(s.abs()));
    let acc = (1..=3)
        .map(|c| max_abs(&column(&out, &format!("car_{c}_body_accel"))))
        .fold(0.0, f64::max);
    println!("max coupler stretch {stretch:.3e} m, max body accel {acc:.3e} m/s2");
    assert!(stretch < 1e-12 && acc < 1e-9);
}

/// The couplers transmit: a heave disturbance of the first car's body moves the second car's,
/// which stays exactly at rest without a coupler.
#[test]
fn a_coupler_transmits_the_front_cars_motion() {
    let response = |coupled: bool| {
        let mut t = odu_train(2, None, 0.0);
        t.cars[0].vehicle.body.initial_heave = 2e-3;
        if !coupled {
            t.couplers.clear();
        }
        let out = train_run(t, -1000.0, 0.0, 1.0, 100.0);
        (
            max_abs(&column(&out, "car_1_body_accel")),
            max_abs(&column(&out, "car_2_body_accel")),
        )
    };
    let (free1, free2) = response(false);
    let (c1, c2) = response(true);
    println!("without coupler: car 1 {free1:.4e}, car 2 {free2:.3e} m/s2; with: car 1 {c1:.4e}, car 2 {c2:.4e} m/s2");
    assert!(free1 > 0.1 && free2 < 1e-9);
    assert!(c2 > 0.05 * c1, "the coupler moves car 2: {c2} vs {c1}");
}

/// A train whose second car stays far behind is the first car alone: every channel of the
/// first car the vehicle's, to Newton's tolerance (a train keeps its Newton matrix across
/// layouts, a vehicle alone forms it anew: the same solution, not the same round-off).
#[test]
fn a_train_of_one_car_is_the_vehicle() {
    let gw = || {
        guideway(
            vec![ODU_L; 3],
            Support::Continuous,
            odu_section(),
            12,
            300.0,
            0.02,
        )
    };
    let one = run(
        gw(),
        Vehicle::Maglev(Box::new(odu_vehicle()), odu_levitation(ForceLaw::Nonlinear)),
        constant_speed(0.0, 20.0),
        1.0,
        1e-3,
        2,
    );
    let mut two = Train::single(odu_vehicle(), odu_levitation(ForceLaw::Nonlinear));
    // A second car far behind (off the guideway for the whole second) with no coupler.
    let mut rear = two.cars[0].clone();
    rear.offset = 500.0;
    two.cars.push(rear);
    let train = run(
        gw(),
        Vehicle::Train(Box::new(two)),
        constant_speed(0.0, 20.0),
        1.0,
        1e-3,
        2,
    );
    let mut worst: f64 = 0.0;
    for ch in &one.record.channels {
        let name = &ch.name;
        let theirs = match name.as_str() {
            "time" | "position" | "speed" => name.clone(),
            n if n.starts_with("deflection_mid_") => name.clone(),
            n => format!("car_1_{n}"),
        };
        let (a, b) = (column(&one, name), column(&train, &theirs));
        let scale = max_abs(&a).max(1e-300);
        let rel = max_abs_diff(&a, &b) / scale;
        worst = worst.max(rel);
        // Forces to NEWTON_TOL (1e-8 relative) every step: the body acceleration, the most
        // sensitive channel, within 1.1e-8 of its peak here; 1e-6 leaves room.
        assert!(rel < 1e-6, "{name} vs {theirs}: {rel:e}");
    }
    println!("largest difference relative to the channel's peak: {worst:.2e}");
}

/// Parked over the three spans with every mode kept, the train's static mid-span deflections
/// equal the full finite-element static solution under the magnet forces (1e-6 relative).
#[test]
fn parked_train_deflection_is_the_fe_static_solution() {
    let t = odu_train(3, Some(2), 1500.0);
    let start = 45.0;
    // 1e7 Hz keeps every mode of the 36-element beam: the modal model is the FE model.
    let out = train_run(t.clone(), start, 0.0, 0.01, 1e7);
    let g = Guideway::new(guideway(
        vec![ODU_L; 3],
        Support::Continuous,
        odu_section(),
        12,
        1e7,
        0.02,
    ))
    .unwrap();
    let loads: Vec<(f64, f64)> = (0..t.n_magnets())
        .map(|j| {
            let (c, l) = t.magnet_car(j);
            let f = column(&out, &format!("car_{}_force_{}", c + 1, l + 1))[0];
            (start + t.magnet_offset(j), f)
        })
        .collect();
    let sol = g.static_solution(&loads);
    for k in 0..3 {
        let fe = g.static_deflection_at(&sol, ODU_L * (k as f64 + 0.5));
        let model = column(&out, &format!("deflection_mid_{}", k + 1))[0];
        println!(
            "span {}: model {model:.9e} m, FE {fe:.9e} m, rel {:.2e}",
            k + 1,
            model / fe - 1.0
        );
        assert!((model / fe - 1.0).abs() < 1e-6, "span {}", k + 1);
    }
}

/// Largest mid-span deflection of a 25 m simply supported span under `n` equal forces `d`
/// apart crossing at `v`, divided by the largest static one (a single force at mid-span, the
/// others off the span as d > L / 2... or on it: computed from the closed-form influence line).
fn peak_daf(n: usize, d: f64, v: f64, l: f64) -> f64 {
    let p = 1.0e5;
    let forces: Vec<PointForce> = (0..n)
        .map(|i| PointForce {
            offset: -(i as f64) * d,
            force: p,
        })
        .collect();
    let duration = (l + (n - 1) as f64 * d) / v + 0.05;
    let scenario = Scenario {
        name: "fryba".into(),
        guideway: ss_span(odu_section(), l, 16, 200.0, 0.0),
        vehicle: Vehicle::MovingForce(forces.clone()),
        motion: constant_speed(0.0, v).into(),
        run: RunSettings {
            duration,
            time_step: 2e-4,
            output_interval: 2e-4,
        },
    };
    let out = Simulation::new(Model::new(scenario).unwrap()).run();
    let dyn_max = max_of(&column(&out, "deflection_mid_1"));
    // Static mid-span deflection of the group at its worst position, from the closed-form
    // influence line of a simply supported beam: w(L/2; a) = P a (3 L^2 - 4 a^2) / (48 EI).
    let ei = ei(&odu_section());
    let infl = |a: f64| {
        let a = a.min(l - a);
        if a <= 0.0 {
            0.0
        } else {
            p * a * (3.0 * l * l - 4.0 * a * a) / (48.0 * ei)
        }
    };
    let stat = (0..4000)
        .map(|s| {
            let x = s as f64 / 4000.0 * (l + (n - 1) as f64 * d);
            forces.iter().map(|f| infl(x + f.offset)).sum::<f64>()
        })
        .fold(0.0, f64::max);
    dyn_max / stat
}

/// A train of 10 equal forces 6.5 m apart on a 25 m simply supported span, no damping: the
/// peak DAF against speed has its maxima at `v_k = f1 d / k` (k = 1, 2, 3) within 2 %.
#[test]
fn moving_force_train_resonances_follow_fryba() {
    let (l, d, n) = (25.0, 6.5, 10);
    let f1 = ss_frequency(&odu_section(), l, 1);
    for k in 1..=3 {
        let vk = f1 * d / k as f64;
        // A 1 % sweep over +-12 %, refined by a parabola through the top three points.
        let ratios: Vec<f64> = (-12..=12).map(|i| 1.0 + 0.01 * i as f64).collect();
        let dafs: Vec<f64> = ratios.iter().map(|r| peak_daf(n, d, r * vk, l)).collect();
        let i = (1..ratios.len() - 1)
            .max_by(|&a, &b| dafs[a].total_cmp(&dafs[b]))
            .unwrap();
        let (y0, y1, y2) = (dafs[i - 1], dafs[i], dafs[i + 1]);
        let shift = 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2);
        let r_peak = ratios[i] + 0.01 * shift;
        println!(
            "k = {k}: v_k = {vk:.3} m/s, peak DAF {y1:.3} at {:.3} m/s ({:+.2} %)",
            r_peak * vk,
            100.0 * (r_peak - 1.0)
        );
        assert!((r_peak - 1.0).abs() < 0.02, "k = {k}: peak at {r_peak} v_k");
        // A resonance, not a plateau: above the DAF 12 % away (the k = 3 peak is the weakest, 7 %).
        assert!(y1 > 1.05 * dafs[0].max(dafs[dafs.len() - 1]), "k = {k}: {dafs:?}");
    }
}

/// The train braking to a stop with its middle car over mid-span 2 (its reference point at
/// 53.5 m, cars over the three spans) ends in the static equilibrium of the train parked there:
/// every mid-span deflection within 2e-5 of the largest static one and every gap within 1e-8 m
/// after a 12 s dwell (the residual of the stop decays with the guideway's first mode, about
/// 0.3-0.4 1/s, as for one car in tests/motion.rs; the heavier train needs the longer dwell:
/// 2.3e-5 after 8 s).
#[test]
fn a_train_braking_to_a_stop_ends_parked() {
    use maglev_core::motion::{Piecewise, Segment, SegmentKind::*};
    let stop = 53.5;
    let seg = |kind| Segment {
        kind,
        speed: None,
        rate: None,
        duration: None,
        distance: None,
    };
    let segments = [
        Segment {
            speed: Some(7.5),
            rate: Some(1.5),
            ..seg(Accelerate)
        },
        Segment {
            distance: Some(5.0),
            ..seg(Cruise)
        },
        Segment {
            speed: Some(0.0),
            distance: Some(16.75),
            ..seg(Brake)
        },
        Segment {
            duration: Some(12.0),
            ..seg(Dwell)
        },
    ];
    let motion: maglev_core::motion::Motion = Piecewise::from_segments(stop - 40.5, 0.0, &segments)
        .unwrap()
        .into();
    let t_end = (motion.rest_time().unwrap() / 1e-3).ceil() * 1e-3;
    assert!((motion.position(t_end) - stop).abs() < 1e-9);
    let gw = || {
        guideway(
            vec![ODU_L; 3],
            Support::Continuous,
            odu_section(),
            12,
            300.0,
            0.02,
        )
    };
    let sc = |motion: maglev_core::motion::Motion, duration: f64| Scenario {
        name: "train".into(),
        guideway: gw(),
        vehicle: Vehicle::Train(Box::new(odu_train(3, Some(2), 1000.0))),
        motion,
        run: RunSettings {
            duration,
            time_step: 1e-3,
            output_interval: 1e-3,
        },
    };
    let braked = Simulation::new(Model::new(sc(motion, t_end)).unwrap()).run();
    assert!(braked.failure.is_none());
    let parked = Simulation::new(Model::new(sc(constant_speed(stop, 0.0).into(), 1e-3)).unwrap()).run();
    let last = |out: &RunOutput, name: &str| *column(out, name).last().unwrap();
    let first = |out: &RunOutput, name: &str| column(out, name)[0];
    let w = (1..=3)
        .map(|k| first(&parked, &format!("deflection_mid_{k}")).abs())
        .fold(0.0, f64::max);
    let mut worst = (0.0f64, 0.0f64);
    for k in 1..=3 {
        let n = format!("deflection_mid_{k}");
        let d = (last(&braked, &n) - first(&parked, &n)).abs();
        worst.0 = worst.0.max(d / w);
        assert!(
            d <= 2e-5 * w,
            "{n}: {} after braking, {} parked",
            last(&braked, &n),
            first(&parked, &n)
        );
    }
    for c in 1..=3 {
        for j in 1..=12 {
            let n = format!("car_{c}_gap_{j}");
            let d = (last(&braked, &n) - first(&parked, &n)).abs();
            worst.1 = worst.1.max(d);
            assert!(
                d <= 1e-8,
                "{n}: {} after braking, {} parked",
                last(&braked, &n),
                first(&parked, &n)
            );
        }
    }
    println!(
        "after the stop: deflections within {:.2e} of the static peak, gaps within {:.2e} m",
        worst.0, worst.1
    );
}
