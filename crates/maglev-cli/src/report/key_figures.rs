//! The key-figures table of `report.html`: guideway, structures, vehicle or train, motion,
//! levitation and electrics, the run's peaks and where they happened.

use super::{esc, f, row, shown_spans, WORST_SPANS};
use crate::plots;
use maglev_core::guideway::Support;
use maglev_core::levitation::ForceLaw;
use maglev_core::scenario::Scenario;
use maglev_core::vehicle::Vehicle;
use serde_json::Value;
use std::fmt::Write as _;

/// The speed profile in words, for the report's settings table.
fn motion_words(motion: &maglev_core::motion::Motion) -> String {
    use maglev_core::motion::Motion;
    match motion {
        Motion::HoldRampCruise(m) => format!(
            "start at {} m, hold {} s, ramp {} s, cruise {} m/s",
            m.start, m.hold_time, m.ramp_time, m.speed
        ),
        Motion::Piecewise(p) => {
            let end = p.end_time();
            let then = match p.final_speed() {
                v if v > 0.0 => format!("then {v} m/s"),
                _ => format!("then at rest at {:.3} m", motion.position(end)),
            };
            format!(
                "start at {} m, piecewise-linear speed ({} pieces, top speed {:.3} m/s) to t = {end:.3} s, {then}",
                p.start(),
                p.pieces().len() - 1,
                p.max_speed()
            )
        }
    }
}

pub(super) fn key_figures(h: &mut String, sc: &Scenario, s: &Value) {
    h.push_str("<h2>Scenario key figures</h2>\n<table>\n");
    let g = &sc.guideway;
    if !g.structures.is_empty() {
        row(h, "structures", &structures_text(g));
    }
    row(
        h,
        "guideway",
        &format!(
            "{} span(s) of {} m, {}; E = {:.4e} Pa, &rho; = {} kg/m<sup>3</sup>, A = {} m<sup>2</sup>, I = {} m<sup>4</sup>; modal damping ratio {}; {} elements per span; modes up to {} Hz",
            g.spans.len(),
            span_lengths(&g.spans),
            match (g.structures.is_empty(), g.support) {
                (false, _) => "in the structures above, expansion joints between them (sections and damping: the structures' own, these are the defaults)",
                (true, Support::Continuous) => "continuous over the supports",
                (true, Support::SimplySupported) => "simply supported",
            },
            g.section.youngs_modulus,
            g.section.density,
            g.section.area,
            g.section.second_moment,
            g.damping_ratio,
            g.elements_per_span,
            g.max_mode_frequency
        ),
    );
    let vehicle = match &sc.vehicle {
        Vehicle::MovingForce(fs) => format!(
            "moving force(s): {}",
            fs.iter()
                .map(|p| format!("{} N at {} m", p.force, p.offset))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        Vehicle::SprungMass(m) => format!(
            "sprung mass {} kg on k = {} N/m, c = {} N s/m",
            m.mass, m.stiffness, m.damping
        ),
        Vehicle::Maglev(v, lev) => format!(
            "EMS maglev, {:.1} kg in total: body {} kg, {} bogie(s), {} magnet(s), {} secondary spring(s); force law {}, nominal gap {} mm, k<sub>p</sub> = {:.1} A/m, k<sub>d</sub> = {:.3} A s/m",
            v.total_mass(),
            v.body.mass,
            v.bogies.len(),
            v.magnets.len(),
            v.springs.len(),
            match lev.force_law {
                ForceLaw::Nonlinear => "nonlinear",
                ForceLaw::Linearized => "linearized",
                ForceLaw::Paper => "paper (Eqs. 4-7)",
            },
            lev.nominal_gap * 1e3,
            lev.proportional_gain,
            lev.derivative_gain
        ),
        Vehicle::Train(t) => format!(
            "train of {} EMS maglev cars, {:.1} kg in total ({}), {} coupler(s){}",
            t.cars.len(),
            t.total_mass(),
            t.cars
                .iter()
                .enumerate()
                .map(|(c, car)| format!(
                    "car {}: {:.1} kg, {} magnet(s), {} m behind the first",
                    c + 1,
                    car.vehicle.total_mass(),
                    car.vehicle.magnets.len(),
                    car.offset
                ))
                .collect::<Vec<_>>()
                .join("; "),
            t.couplers.len(),
            t.couplers
                .iter()
                .map(|cp| format!(
                    ": cars {}-{} k = {} N/m, c = {} N s/m, k<sub>pitch</sub> = {} N m/rad",
                    cp.front + 1,
                    cp.rear + 1,
                    cp.stiffness,
                    cp.damping,
                    cp.pitch_stiffness
                ))
                .collect::<String>()
        ),
    };
    row(h, "vehicle", &vehicle);
    if let Vehicle::Maglev(v, lev) = &sc.vehicle {
        let own = v.magnets.iter().filter(|m| m.levitation.is_some()).count();
        if !lev.is_pd_current_source() || own > 0 {
            let mut text = electrics_words(lev);
            if own > 0 {
                let _ = write!(
                    text,
                    "; {own} magnet(s) with levitation of their own (see the scenario)"
                );
            }
            row(h, "magnet electrics", &text);
            let st = &s["standstill_stability"];
            if let Some(x) = st["position"].as_f64() {
                let m = &st["least_stable"];
                let text = match (st["verdict"].as_str(), m["growth_rate"].as_f64(), m["frequency_hz"].as_f64()) {
                    (Some(v), Some(g), Some(f)) => format!(
                        "{v}: least stable eigenvalue {g:+.4} 1/s at {f:.3} Hz, damping ratio {:.4} (<code>maglev stability --at {x}</code>)",
                        m["damping_ratio"].as_f64().unwrap_or(f64::NAN)
                    ),
                    _ => format!("not analysed: {}", esc(st["error"].as_str().unwrap_or("?"))),
                };
                row(
                    h,
                    &format!("standstill stability at x = {x} m, flexible guideway"),
                    &text,
                );
            }
            let o = &s["oscillation"];
            if let (Some(f), Some(g)) = (o["frequency_hz"].as_f64(), o["growth_rate"].as_f64()) {
                row(
                    h,
                    "gap oscillation, last half of the record",
                    &format!(
                        "{f:.3} Hz, growth rate {g:+.4} 1/s ({}), magnet {}",
                        if g > 0.0 { "growing" } else { "decaying" },
                        o["magnet"]
                    ),
                );
            }
        }
    }
    row(h, "motion", &motion_words(&sc.motion));
    row(
        h,
        "run",
        &format!(
            "duration {} s, time step {} s, output every {} s",
            sc.run.duration, sc.run.time_step, sc.run.output_interval
        ),
    );
    if let (Some(lo), Some(hi)) = (s["min_gap"].as_f64(), s["max_gap"].as_f64()) {
        row(
            h,
            "air gap range",
            &format!(
                "{:.3} &ndash; {:.3} mm (smallest {}; largest {})",
                lo * 1e3,
                hi * 1e3,
                peak_place(&s["min_gap_at"]),
                peak_place(&s["max_gap_at"])
            ),
        );
    }
    if let Some(a) = s["max_abs_body_accel"].as_f64() {
        row(
            h,
            "peak body vertical acceleration",
            &format!(
                "{a:.4} m/s<sup>2</sup> ({})",
                peak_place(&s["max_abs_body_accel_at"])
            ),
        );
    }
    h.push_str("</table>\n<table>\n<tr><th>span</th><th>max mid-span deflection (mm)</th><th>min (mm)</th><th>static (mm)</th><th>dynamic amplification</th></tr>\n");
    let all: &[Value] = s["spans"].as_array().map_or(&[], |v| v);
    let shown = shown_spans(all);
    for &k in &shown {
        let sp = &all[k];
        let mm = |k: &str| f(sp[k].as_f64().map(|x| x * 1e3), 3);
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td></tr>",
            sp["span"],
            mm("midspan_max_deflection"),
            mm("midspan_min_deflection"),
            mm("static_midspan_deflection"),
            f(sp["dynamic_amplification"].as_f64(), 3)
        );
    }
    h.push_str("</table>\n");
    if shown.len() < all.len() {
        let _ = writeln!(
            h,
            "<p class=\"note\">{} spans: shown are the first, the last and the {WORST_SPANS} with the largest deflection, smallest deflection and dynamic amplification; every span is in <code>summary.json</code>.</p>",
            all.len()
        );
    }
}

/// The coil and controller of `lev` in words.
fn electrics_words(lev: &maglev_core::levitation::Levitation) -> String {
    use maglev_core::levitation::CoilModel;
    let c = &lev.coil;
    let mut text = match c.model {
        CoilModel::IdealCurrent => "ideal current source".to_string(),
        CoilModel::Voltage => format!(
            "voltage-driven coil: R = {} ohm, L<sub>s</sub> = {} H, current-loop gain k<sub>I</sub> = {} V/A, supply &plusmn;{} V",
            c.resistance, c.leakage_inductance, c.current_gain, c.max_voltage
        ),
    };
    let k = &lev.controller;
    for (name, v, unit) in [
        ("k<sub>i</sub>", k.integral_gain, "A/(m s)"),
        ("k<sub>v</sub>", k.velocity_gain, "A s/m"),
        ("k<sub>a</sub>", k.acceleration_gain, "A s<sup>2</sup>/m"),
        ("rate filter", k.rate_filter, "s"),
        ("delay", k.delay, "s"),
    ] {
        if v != 0.0 {
            let _ = write!(text, "; {name} = {v} {unit}");
        }
    }
    text
}

/// The chain of structures in words, at most [`plots::MANY_SPANS`] entries listed:
/// `500 x continuous over 24.8 / 24.8 m (E = ...)`.
fn structures_text(g: &maglev_core::guideway::GuidewaySpec) -> String {
    let mut at = 0;
    let mut parts = Vec::new();
    for st in &g.structures {
        let unit = g.spans.get(at..at + st.span_count).unwrap_or(&[]);
        at += st.span_count * st.repeat;
        if parts.len() == plots::MANY_SPANS {
            parts.push(format!("and {} more", g.structures.len() - plots::MANY_SPANS));
            break;
        }
        let support = match st.support {
            Support::Continuous => "continuous over",
            Support::SimplySupported => "simply supported",
        };
        parts.push(format!(
            "{} &times; {support} {} m (E = {:.4e} Pa, &rho;A = {} kg/m, EI = {:.4e} N m<sup>2</sup>, damping {})",
            st.repeat,
            span_lengths(unit),
            st.section.youngs_modulus,
            st.section.mass_per_length(),
            st.section.bending_stiffness(),
            st.damping_ratio
        ));
    }
    parts.join("; ")
}

fn span_lengths(spans: &[f64]) -> String {
    if spans.len() <= plots::MANY_SPANS {
        return spans
            .iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(" / ");
    }
    let lo = spans.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = spans.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if lo == hi {
        format!("{lo} (all equal)")
    } else {
        format!("{lo} to {hi}")
    }
}

/// Where a peak of `summary.json` happened (`*_at`): `at magnet 2, t = 4.904 s, x = 78.080 m,
/// leaving the guideway`, or "place not recorded".
fn peak_place(p: &Value) -> String {
    let (Some(t), Some(x), Some(place)) = (p["time"].as_f64(), p["position"].as_f64(), p["place"].as_str())
    else {
        return "place not recorded".into();
    };
    let magnet = p["magnet"]
        .as_u64()
        .map_or(String::new(), |m| format!("magnet {m}, "));
    format!("at {magnet}t = {t:.3} s, x = {x:.3} m, {}", esc(place))
}
