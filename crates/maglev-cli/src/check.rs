//! `maglev check`: validate a scenario without running it, and print what a run would use:
//! masses, static loads, levitation linearisation, natural frequencies, the time step against
//! them, the closed-loop verdict, every default filled in, and the warnings.

use crate::commands;
use crate::limits::{self, Keep, Sizes};
use crate::outcome::Format;
use crate::outcome::Outcome;
use crate::output::num;
use crate::scenario::{Loaded, ScenarioErrors};
use crate::ScenarioArgs;
use anyhow::Result;
use maglev_core::diagnostics::{Warning, MIN_STEPS_PER_PERIOD};
use maglev_core::model::Derived;
use maglev_core::model::Model;
use maglev_core::vehicle::{Vehicle, G};
use serde_json::{json, Value};

/// `maglev check`: exit 0 when the scenario is valid (whatever the warnings), 2 when not.
pub fn check(args: &ScenarioArgs, as_json: bool, allow_unstable: bool) -> Result<Outcome> {
    let built = commands::load(args).and_then(|loaded| accepted(loaded, allow_unstable));
    let (loaded, model, sizes) = match built {
        Ok(x) => x,
        Err(e) => {
            if as_json {
                println!("{}", serde_json::to_string_pretty(&invalid_json(&e))?);
            }
            return Err(e);
        }
    };
    if as_json {
        let v = valid_json(&loaded, &model, &sizes);
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        let warnings = maglev_core::diagnostics::warnings(&model);
        print_report(&loaded, &model, model.derived(), &warnings);
        println!("resources (maglev run, CSV): {}", sizes.words());
    }
    Ok(Outcome::Ok)
}

/// The scenario as `maglev check` accepts it: refused as `maglev run` refuses it (too large,
/// before the model is built; invalid; unstable without `allow_unstable`), else its model and
/// the run's resource estimate.
fn accepted(loaded: Loaded, allow_unstable: bool) -> Result<(Loaded, Model, Sizes)> {
    let sizes = limits::guard_run(&loaded, Format::Csv, Keep::Streamed)?;
    let model = commands::build(&loaded)?;
    let unstable = commands::maglev_modes(&model)
        .and_then(|vm| commands::instability(vm, &loaded.source).filter(|_| !allow_unstable));
    match unstable {
        Some(e) => Err(e),
        None => Ok((loaded, model, sizes)),
    }
}

/// The object `maglev check --json` prints for a loaded scenario (or for the error loading
/// it): the report with `"valid": true`, or `{"valid": false, "problems": [...]}`.
pub fn check_json(loaded: Result<Loaded>, allow_unstable: bool) -> Value {
    match loaded.and_then(|l| accepted(l, allow_unstable)) {
        Ok((loaded, model, sizes)) => valid_json(&loaded, &model, &sizes),
        Err(e) => invalid_json(&e),
    }
}

/// The report of a valid scenario with its resource estimate.
fn valid_json(loaded: &Loaded, model: &Model, sizes: &Sizes) -> Value {
    let warnings = maglev_core::diagnostics::warnings(model);
    let mut v = report_json(loaded, model, model.derived(), &warnings);
    v["resources"] = sizes.json();
    v
}

/// `{"valid": false, "problems": [{"key", "reason"}]}`; a problem without a key (a TOML
/// syntax error, an unreadable file) has `"key": null` and the whole message as its reason.
fn invalid_json(e: &anyhow::Error) -> Value {
    let problems: Vec<Value> = match e.downcast_ref::<ScenarioErrors>() {
        Some(se) => se
            .problems
            .iter()
            .map(|(k, r)| json!({"key": k, "reason": r}))
            .collect(),
        None => vec![json!({"key": null, "reason": format!("{e:#}").trim_end()})],
    };
    json!({"valid": false, "problems": problems})
}

fn report_json(l: &crate::scenario::Loaded, model: &Model, d: &Derived, warnings: &[Warning]) -> Value {
    let run = &l.scenario.run;
    let m = &d.masses;
    let mut v = json!({
        "valid": true,
        "scenario": l.scenario.name,
        "source": l.source,
        "masses": {"total": num(m.total), "sprung": num(m.sprung), "bogies": num(m.bogies), "magnets": num(m.magnets)},
        "static_loads": d.static_loads.iter().map(|&f| num(f)).collect::<Vec<_>>(),
        "guideway": {
            "modes_retained": d.guideway_hz.len(),
            "max_mode_frequency": num(l.scenario.guideway.max_mode_frequency),
            "lowest_hz": d.guideway_hz.first().map(|&f| num(f)),
            "highest_hz": d.guideway_hz.last().map(|&f| num(f)),
        },
        "time_step": {
            "time_step": num(run.time_step),
            "highest_frequency_hz": num(d.highest_hz),
            "dt_times_f_max": num(run.time_step * d.highest_hz),
            "steps_per_period": num(d.steps_per_period()),
            "period_error": num(d.period_error()),
            "min_steps_per_period": MIN_STEPS_PER_PERIOD,
        },
        "output": {
            "output_interval": num(run.output_interval),
            "nyquist_hz": num(0.5 / run.output_interval),
            "rows": model.output_rows(),
        },
        "defaults_used": l.defaults_used,
        "warnings": warnings.iter().map(|w| json!({"key": w.key, "message": w.message})).collect::<Vec<_>>(),
    });
    if !d.vehicle_hz.is_empty() {
        v["vehicle"] = json!({
            "lowest_hz": num(d.vehicle_hz[0]),
            "highest_hz": num(d.vehicle_max_hz()),
        });
    }
    if let Some(vm) = &d.vehicle_modes {
        v["vehicle"]["modes"] = vm
            .modes
            .iter()
            .map(|m| json!({"frequency_hz": num(m.frequency_hz), "damped_frequency_hz": num(m.damped_frequency_hz), "damping_ratio": num(m.damping_ratio), "label": m.label}))
            .collect();
        v["vehicle"]["stable"] = json!(vm.stable);
        v["vehicle"]["max_real_part"] = num(vm.max_real_part);
        v["vehicle"]["verdict"] = json!(commands::stability_words(vm));
        if vm.electrical {
            v["vehicle"]["closed_loop"] = json!("electrical");
        }
        v["levitation"] = json!(commands::levitation_json(&d.magnets));
    }
    v["surface"] = crate::profile_cmd::check_json(&l.scenario);
    v
}

/// The report as text: what a run would use, the verdict and the warnings.
fn print_report(l: &crate::scenario::Loaded, model: &Model, d: &Derived, warnings: &[Warning]) {
    let sc = &l.scenario;
    println!("scenario {} ({}): valid", sc.name, l.source);
    let m = &d.masses;
    match &sc.vehicle {
        Vehicle::MovingForce(_) => println!(
            "vehicle: {} moving force(s), total {:.1} N ({:.1} kg equivalent)",
            d.static_loads.len(),
            m.total * G,
            m.total
        ),
        Vehicle::SprungMass(_) => println!(
            "vehicle: sprung mass {:.1} kg, static load {:.1} N",
            m.sprung, d.static_loads[0]
        ),
        Vehicle::Maglev(v, _) => println!(
            "masses: total {:.1} kg = body (on the secondary springs) {:.1} + {} bogies {:.1} + {} magnets {:.1}",
            m.total,
            m.sprung,
            v.bogies.len(),
            m.bogies,
            v.magnets.len(),
            m.magnets
        ),
        Vehicle::Train(t) => println!(
            "masses: total {:.1} kg in {} cars = bodies (on the secondary springs) {:.1} + {} bogies {:.1} + {} magnets {:.1}; {} coupler(s)",
            m.total,
            t.cars.len(),
            m.sprung,
            t.n_bogies(),
            m.bogies,
            t.n_magnets(),
            m.magnets,
            t.couplers.len()
        ),
    }
    if !d.magnets.is_empty() {
        let sum: f64 = d.static_loads.iter().sum();
        println!(
            "static magnet loads: {:.1} .. {:.1} N, sum {:.1} N = {:.6} x total weight",
            d.static_loads.iter().copied().fold(f64::INFINITY, f64::min),
            d.static_loads.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            sum,
            sum / (m.total * G)
        );
        commands::print_levitation(&d.magnets);
    }
    if let Some(vm) = &d.vehicle_modes {
        println!(
            "closed loop: {} (largest eigenvalue real part {:+.4} 1/s){}",
            commands::stability_words(vm),
            vm.max_real_part,
            commands::electrical_words(vm)
        );
    }
    let gw = &d.guideway_hz;
    match (gw.first(), gw.last()) {
        (Some(lo), Some(hi)) => println!(
            "guideway: {} modes retained below {} Hz: lowest {lo:.4} Hz, highest {hi:.4} Hz",
            gw.len(),
            sc.guideway.max_mode_frequency
        ),
        _ => println!(
            "guideway: no mode retained below {} Hz",
            sc.guideway.max_mode_frequency
        ),
    }
    if let Some((vm, lo, hi)) = d
        .vehicle_modes
        .as_ref()
        .and_then(|vm| Some((vm, vm.modes.first()?, vm.modes.last()?)))
    {
        println!(
            "vehicle: {} modes (rigid guideway, closed-loop levitation): lowest {:.4} Hz ({}), highest {:.4} Hz ({})",
            vm.modes.len(),
            lo.frequency_hz,
            lo.label,
            hi.frequency_hz,
            hi.label
        );
    } else if let Some(f) = d.vehicle_hz.first() {
        println!("vehicle: natural frequency {f:.4} Hz (rigid guideway)");
    }
    let run = &sc.run;
    // The accuracy that matters is the vehicle's: its modes are excited by every gap change.
    // The highest retained guideway modes answer the moving loads almost statically, so a large
    // period error there needs no smaller step (docs/method.md, time-step study).
    let fv = d.vehicle_max_hz();
    let fg = d.guideway_hz.last().copied().unwrap_or(0.0);
    println!(
        "time step: {} s (Newmark average acceleration: unconditionally stable, period error (omega dt)^2/12)",
        run.time_step
    );
    if fv > 0.0 {
        let ok = d.steps_per_period_at(fv) >= MIN_STEPS_PER_PERIOD;
        println!(
            "  vehicle's highest mode {fv:.4} Hz: {:.1} steps per period, period error {:.2} % ({}: it wants >= {MIN_STEPS_PER_PERIOD:.0} steps)",
            d.steps_per_period_at(fv),
            100.0 * d.period_error_at(fv),
            if ok { "resolved" } else { "NOT resolved, see the warnings" }
        );
    }
    if fg > 0.0 {
        println!(
            "  guideway's highest retained mode {fg:.4} Hz: {:.1} steps per period, period error {:.2} % (not required: these modes answer the moving loads almost statically)",
            d.steps_per_period_at(fg),
            100.0 * d.period_error_at(fg)
        );
    }
    println!(
        "output: every {} s (Nyquist {:.4} Hz), {} rows over {} s",
        run.output_interval,
        0.5 / run.output_interval,
        model.output_rows(),
        run.duration
    );
    crate::profile_cmd::print_check(&l.scenario);
    if l.defaults_used.is_empty() {
        println!("defaults filled in: none");
    } else {
        println!("defaults filled in ({}):", l.defaults_used.len());
        for k in &l.defaults_used {
            println!("  {k}");
        }
    }
    if warnings.is_empty() {
        println!("warnings: none");
    } else {
        println!("warnings ({}):", warnings.len());
        for w in warnings {
            println!("  {w}");
        }
    }
}
