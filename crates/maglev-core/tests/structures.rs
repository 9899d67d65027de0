//! Viaducts as chains of structures (`GuidewaySpec::structures`): continuous units between
//! expansion joints reproduce the continuous-beam closed forms, units are independent of each
//! other, identical units share one model, and the model's static equilibrium equals the full
//! finite-element static solution.
//!
//! References: the `lambda_n L` tables and the exact static fractions of `docs/benchmarks.md`
//! (notes B4), as in `verification.rs`.

mod common;

use std::f64::consts::PI;

use common::*;
use maglev_core::guideway::{Guideway, GuidewaySpec, Section, StructureSpec, Support};
use maglev_core::model::Model;
use maglev_core::scenario::{RunSettings, Scenario};
use maglev_core::vehicle::{PointForce, Vehicle};

/// A route of `structures` (span lengths of one unit, support, section, repeat).
fn chain(units: &[(Vec<f64>, Support, Section, usize)], elements: usize, max_f: f64) -> GuidewaySpec {
    let mut spec = guideway(
        vec![],
        Support::SimplySupported,
        odu_section(),
        elements,
        max_f,
        0.0,
    );
    for (lengths, support, section, repeat) in units {
        for _ in 0..*repeat {
            spec.spans.extend_from_slice(lengths);
        }
        spec.structures.push(StructureSpec {
            span_count: lengths.len(),
            support: *support,
            section: *section,
            damping_ratio: 0.0,
            repeat: *repeat,
        });
    }
    spec
}

/// A section with a stiffer, heavier beam (EI x 2.5, mu x 1.6): closed forms scale with it.
fn other_section() -> Section {
    let s = odu_section();
    Section {
        youngs_modulus: 2.5 * s.youngs_modulus,
        density: 1.6 * s.density,
        ..s
    }
}

/// A continuous unit of 2 and one of 3 spans in one chain (with a simply supported span
/// between, of another section): each unit's frequencies are the continuous-beam `lambda_n L`
/// table within 0.01 % (20 elements per span: the first 6 roots of 2 spans, all 9 of 3 spans,
/// as `verification.rs` checks for a lone beam), the simple span's are `(n pi / L)^2 ...` of its
/// own section.
#[test]
fn continuous_units_reproduce_the_continuous_beam_frequencies() {
    let s = odu_section();
    let o = other_section();
    let spec = chain(
        &[
            (vec![ODU_L; 2], Support::Continuous, s, 1),
            (vec![20.0], Support::SimplySupported, o, 1),
            (vec![ODU_L; 3], Support::Continuous, s, 1),
        ],
        20,
        1e5,
    );
    let g = Guideway::new(spec).unwrap();
    assert_eq!(g.structures.len(), 3);
    assert_eq!(
        g.structures.iter().map(|s| s.spans.clone()).collect::<Vec<_>>(),
        vec![0..2, 2..3, 3..6]
    );
    let scale = (ei(&s) / mu(&s)).sqrt() / (2.0 * PI * ODU_L * ODU_L);
    for (st, table, roots) in [(0, &LAMBDA_L_2_SPANS, 6), (2, &LAMBDA_L_3_SPANS, 9)] {
        let omega = &g.structures[st].omega;
        for (i, &lam) in table.iter().enumerate().take(roots) {
            let f = omega[i] / (2.0 * PI);
            let reference = lam * lam * scale;
            assert!(
                (f / reference - 1.0).abs() < 1e-4,
                "structure {st} mode {}: {f} Hz vs {reference} Hz",
                i + 1
            );
        }
    }
    for n in 1..=3 {
        let f = g.structures[1].omega[n - 1] / (2.0 * PI);
        let reference = ss_frequency(&o, 20.0, n);
        assert!(
            (f / reference - 1.0).abs() < 1e-4,
            "simple span mode {n}: {f} vs {reference}"
        );
    }
}

/// Mid-span point load on a continuous unit inside a chain: the exact fractions of P L^3 / EI
/// (2 spans, span 1: 23/1536; 3 spans, end span: 7/480, centre span: 11/960), 1e-6 relative,
/// with the unit's own section; every other unit of the chain stays exactly at zero.
#[test]
fn continuous_units_reproduce_the_continuous_beam_statics() {
    let s = odu_section();
    let o = other_section();
    let spec = chain(
        &[
            (vec![ODU_L; 2], Support::Continuous, s, 2),
            (vec![ODU_L; 3], Support::Continuous, o, 2),
        ],
        12,
        1e5,
    );
    let g = Guideway::new(spec).unwrap();
    assert_eq!(g.structures.len(), 4);
    let p = 1.0e5;
    // (span loaded, its unit, stiffness, exact fraction)
    let cases = [
        (2, 1, ei(&s), 23.0 / 1536.0),
        (4, 2, ei(&o), 7.0 / 480.0),
        (5, 2, ei(&o), 11.0 / 960.0),
        (8, 3, ei(&o), 11.0 / 960.0),
        (9, 3, ei(&o), 7.0 / 480.0),
    ];
    for (span, unit, stiffness, frac) in cases {
        let x = (span as f64 + 0.5) * ODU_L;
        let sol = g.static_solution(&[(x, p)]);
        let w = g.static_deflection_at(&sol, x);
        let reference = frac * p * ODU_L.powi(3) / stiffness;
        assert!(
            (w / reference - 1.0).abs() < 1e-6,
            "span {span}: {w} vs {reference}"
        );
        for (k, sp) in g.spans.iter().enumerate() {
            if sp.structure != unit {
                assert_eq!(g.static_deflection_at(&sol, sp.middle()), 0.0, "span {k} moved");
            }
        }
    }
}

/// A chain of four identical 2-span continuous units between joints: one shared model (one
/// eigenproblem), each unit's modes those of the unit built alone, and a load on unit 3 gives
/// along that unit the deflection of the unit alone under the same load (1e-12 of the peak),
/// zero everywhere else.
#[test]
fn units_between_joints_are_the_unit_alone() {
    let s = odu_section();
    let spec = chain(&[(vec![ODU_L; 2], Support::Continuous, s, 4)], 12, 300.0);
    let g = Guideway::new(spec).unwrap();
    let alone = Guideway::new(chain(&[(vec![ODU_L; 2], Support::Continuous, s, 1)], 12, 300.0)).unwrap();
    assert_eq!(g.structures.len(), 4);
    for st in &g.structures[1..] {
        assert!(st.shares_model_with(&g.structures[0]));
    }
    assert_eq!(g.structures[2].omega, alone.structures[0].omega);
    let unit = 2.0 * ODU_L;
    let loads = [(2.0 * unit + 10.0, 1.0e5), (2.0 * unit + 40.0, 7.0e4)];
    let sol = g.static_solution(&loads);
    let shifted: Vec<_> = loads.iter().map(|&(x, p)| (x - 2.0 * unit, p)).collect();
    let sol1 = alone.static_solution(&shifted);
    let peak = alone.static_deflection_at(&sol1, 10.0);
    for i in 0..=400 {
        let x = 4.0 * unit * i as f64 / 400.0;
        let w = g.static_deflection_at(&sol, x);
        let local = x - 2.0 * unit;
        if (0.0..=unit).contains(&local) {
            let w1 = alone.static_deflection_at(&sol1, local);
            assert!((w - w1).abs() < 1e-12 * peak.abs(), "x = {x}: {w} vs {w1}");
        } else if !(local - unit).abs().lt(&1e-9) && local.abs() > 1e-9 {
            assert_eq!(w, 0.0, "x = {x} off the loaded unit");
        }
    }
}

/// A force crossing a chain of three 2-span continuous units: unit k's mid-span histories are
/// those of a unit alone crossed by the same force at the same times (the other units do not
/// touch it), to 1e-9 of their peak.
#[test]
fn a_force_crossing_a_chain_loads_each_unit_as_if_alone() {
    let s = odu_section();
    let (p, v, dt) = (1.0e5, 54.0, 1e-3);
    let unit = 2.0 * ODU_L;
    let force = || {
        Vehicle::MovingForce(vec![PointForce {
            offset: 0.0,
            force: p,
        }])
    };
    let mut spec = chain(&[(vec![ODU_L; 2], Support::Continuous, s, 3)], 12, 200.0);
    spec.structures[0].damping_ratio = 0.02;
    let duration = 3.0 * unit / v + 0.2;
    let out = run(spec, force(), constant_speed(0.0, v), duration, dt, 1);
    let mut one = chain(&[(vec![ODU_L; 2], Support::Continuous, s, 1)], 12, 200.0);
    one.structures[0].damping_ratio = 0.02;
    for k in 0..3 {
        // The force reaches the lone unit when it reaches unit k of the chain.
        let alone = run(
            one.clone(),
            force(),
            constant_speed(-(k as f64) * unit, v),
            duration,
            dt,
            1,
        );
        for j in 0..2 {
            let chained = column(&out, &format!("deflection_mid_{}", 2 * k + j + 1));
            let lone = column(&alone, &format!("deflection_mid_{}", j + 1));
            let peak = max_abs(&lone);
            assert!(peak > 1e-4, "unit {k} span {j}: peak {peak}");
            let err = max_abs_diff(&chained, &lone);
            assert!(err < 1e-9 * peak, "unit {k} span {j}: {err} of {peak}");
        }
    }
}

/// Two forces at rest on two units of a chain (every mode retained): the model's static
/// equilibrium at t = 0 (modal, through the coupled system) equals the full finite-element
/// static solution at every mid-span, 1e-6 relative.
#[test]
fn parked_loads_on_a_chain_give_the_fe_static_solution() {
    let s = odu_section();
    let spec = chain(
        &[
            (vec![ODU_L; 2], Support::Continuous, s, 2),
            (vec![ODU_L], Support::SimplySupported, other_section(), 2),
            (vec![ODU_L; 3], Support::Continuous, s, 1),
        ],
        8,
        1e6,
    );
    let g = Guideway::new(spec.clone()).unwrap();
    let (x0, d) = (3.3 * ODU_L, 5.0 * ODU_L);
    let forces = vec![
        PointForce {
            offset: 0.0,
            force: 1.2e5,
        },
        PointForce {
            offset: d,
            force: 0.8e5,
        },
    ];
    let sol = g.static_solution(&[(x0, 1.2e5), (x0 + d, 0.8e5)]);
    let scenario = Scenario {
        name: "parked".into(),
        guideway: spec,
        vehicle: Vehicle::MovingForce(forces),
        motion: constant_speed(x0, 0.0).into(),
        run: RunSettings {
            duration: 1e-3,
            time_step: 1e-3,
            output_interval: 1e-3,
        },
    };
    let mut model = Model::new(scenario).unwrap();
    let channels = model.channels().to_vec();
    let mut row = vec![0.0; channels.len()];
    model.write_row(&mut row);
    let mut loaded = 0;
    for (k, sp) in g.spans.iter().enumerate() {
        let col = channels
            .iter()
            .position(|c| c.name == format!("deflection_mid_{}", k + 1))
            .unwrap();
        let fe = g.static_deflection_at(&sol, sp.middle());
        if fe == 0.0 {
            assert!(
                row[col].abs() < 1e-15,
                "span {}: {} off the loads",
                k + 1,
                row[col]
            );
            continue;
        }
        loaded += 1;
        assert!(
            (row[col] / fe - 1.0).abs() < 1e-6,
            "span {}: {} vs FE {fe}",
            k + 1,
            row[col]
        );
    }
    assert!(loaded >= 4, "{loaded} spans loaded");
}
