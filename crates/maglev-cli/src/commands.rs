//! The subcommands: thin wrappers that load a scenario, call the library and write results.

use crate::outcome::{Format, Outcome};
use crate::output::stream::RunFiles;
use crate::output::{num, write_json, write_table, Staging};
use crate::progress::RunProgress;
use crate::ride::RunRide;
use crate::scenario::{self, Loaded};
use crate::ScenarioArgs;
use anyhow::{anyhow, Result};
use maglev_core::guideway::Support;
use maglev_core::levitation::OperatingPoint;
use maglev_core::model::{Model, ModelError};
use maglev_core::paper;
use maglev_core::simulation::{Peak, RunOutput, Simulation};
use maglev_core::vehicle::modes::VehicleModes;
use maglev_core::vehicle::Vehicle;
use serde_json::{json, Value};
use std::path::PathBuf;

pub(crate) fn load(args: &ScenarioArgs) -> Result<Loaded> {
    scenario::load(args.scenario.as_deref(), &args.set)
}

/// The model of a loaded scenario; a rejected quantity is reported under its key (as
/// [`scenario::ScenarioErrors`], which `check --json` lists).
pub fn build(l: &Loaded) -> Result<Model> {
    Model::new(l.scenario.clone()).map_err(|e| match e {
        ModelError::Invalid(p) => scenario::ScenarioErrors {
            source: l.source.clone(),
            problems: vec![(p.key, p.reason)],
        }
        .into(),
        e => anyhow!("invalid scenario {}:\n  {e}", l.source),
    })
}

/// Vehicle modes and stability of a maglev model (None for other vehicles).
pub fn maglev_modes(model: &Model) -> Option<&VehicleModes> {
    model.derived().vehicle_modes.as_ref()
}

/// The refusal of an unstable levitation loop (a run or check without `--allow-unstable`).
pub fn instability(vm: &VehicleModes, source: &str) -> Option<anyhow::Error> {
    if !vm.is_unstable() {
        return None;
    }
    let re = vm.max_real_part;
    let re = if re.abs() < 1e6 {
        format!("{re:+.3}")
    } else {
        format!("{re:+.3e}")
    };
    let reason = if vm.max_real_part.is_nan() {
        "the stability of the linearised levitation loop could not be determined (eigenvalues did not converge): look for extreme values among the vehicle.* and levitation.* keys, or pass --allow-unstable".to_string()
    } else if vm.electrical {
        format!("the linearised levitation loop with its coils and controllers is unstable on rigid ground (largest eigenvalue real part {re} 1/s); check the current loop and the controller terms (`maglev stability --rigid-guideway` lists the eigenvalues), or pass --allow-unstable to study the instability")
    } else {
        format!("the linearised levitation loop is unstable (largest eigenvalue real part {re} 1/s); check the gains against the open-loop negative stiffness (`maglev modes`), or pass --allow-unstable to study the instability")
    };
    let key = if vm.electrical {
        "levitation.current_gain / levitation.proportional_gain / levitation.derivative_gain / levitation.* controller terms"
    } else {
        "levitation.proportional_gain / levitation.derivative_gain"
    };
    Some(
        scenario::ScenarioErrors {
            source: source.into(),
            problems: vec![(key.into(), reason)],
        }
        .into(),
    )
}

/// Closed-loop verdict in words.
pub(crate) fn stability_words(vm: &VehicleModes) -> &'static str {
    if vm.stable {
        "stable"
    } else if vm.max_real_part > 0.0 {
        "UNSTABLE"
    } else if vm.max_real_part.is_nan() {
        "unknown (eigenvalues did not converge)"
    } else {
        "marginally stable (zero linear stiffness or damping)"
    }
}

/// How the verdict was reached, when by the full electrical model (empty otherwise).
pub(crate) fn electrical_words(vm: &VehicleModes) -> &'static str {
    if vm.electrical {
        " by the full electrical model: coils and controllers, rigid guideway"
    } else {
        ""
    }
}

/// Per-magnet levitation figures as JSON (`maglev modes --json`, `maglev check --json`).
pub(crate) fn levitation_json(ops: &[OperatingPoint]) -> Vec<Value> {
    ops.iter()
        .enumerate()
        .map(|(j, op)| {
            json!({
                "magnet": j + 1,
                "static_force": op.static_force,
                "bias_current": op.bias_current,
                "negative_stiffness": op.negative_stiffness,
                "control_stiffness": op.control_stiffness,
                "control_damping": op.control_damping,
                "net_stiffness": op.stiffness,
                "damping": op.damping,
            })
        })
        .collect()
}

/// Per-magnet levitation figures as a text table.
pub(crate) fn print_levitation(ops: &[OperatingPoint]) {
    println!("levitation per magnet (linearised at the nominal gap):");
    println!("  magnet  static force (N)  bias current (A)  negative stiffness (N/m)  control stiffness (N/m)  control damping (N s/m)  net stiffness (N/m)");
    for (j, op) in ops.iter().enumerate() {
        println!(
            "  {:>6}  {:>16.1}  {:>16.3}  {:>24.4e}  {:>23.4e}  {:>23.4e}  {:>19.4e}",
            j + 1,
            op.static_force,
            op.bias_current,
            op.negative_stiffness,
            op.control_stiffness,
            op.control_damping,
            op.stiffness
        );
    }
}

/// `maglev run`.
pub fn run(
    args: &ScenarioArgs,
    out: Option<PathBuf>,
    force: bool,
    allow_unstable: bool,
    quiet: bool,
    format: Format,
) -> Result<Outcome> {
    let loaded = load(args)?;
    // Before the model is built: a run too large is refused before any of it is allocated.
    crate::limits::guard_run(&loaded, format, crate::limits::Keep::Streamed)?;
    let model = build(&loaded)?;
    if let Some(e) = maglev_modes(&model).and_then(|vm| instability(vm, &loaded.source)) {
        if !allow_unstable {
            return Err(e);
        }
    }
    let target = out.unwrap_or_else(|| PathBuf::from(&loaded.scenario.name));
    let staging = Staging::new(&target, force)?;
    for w in maglev_core::diagnostics::warnings(&model) {
        eprintln!("warning: {w}");
    }
    let ops = model.operating_points.clone();
    let modes = modes_json(&loaded, &model);
    let started = std::time::Instant::now();
    let progress = RunProgress::new(loaded.scenario.run.duration, quiet);
    let rows = model.output_rows() as usize;
    let channels = model.channels().to_vec();
    let written = recorded_columns(&loaded, &channels)?;
    let csv = (format != Format::Parquet).then(|| staging.path("timeseries.csv"));
    let parquet = (format != Format::Csv).then(|| staging.path("timeseries.parquet"));
    let mut files = RunFiles::create(
        &channels,
        &written,
        rows,
        csv.as_deref(),
        parquet.as_deref(),
        &[
            ("scenario", &loaded.scenario.name),
            ("software_version", env!("CARGO_PKG_VERSION")),
        ],
    )?;
    let (summary, failure) = Simulation::new(model).run_into(&mut files, |p| progress.update(p));
    progress.finish();
    let wall = started.elapsed().as_secs_f64();
    let kept = files.finish()?;
    // The figures draw the kept copy (every row of any shipped scenario, decimated beyond).
    let res = RunOutput {
        record: kept.figures,
        summary,
        failure,
    };
    let ride = RunRide::of(&loaded.ride, &kept.ride);
    if let RunRide::Error(why) = ride.worst() {
        eprintln!("warning: ride quality not assessed: {why}");
    }
    let summary = with_standstill(&loaded, summary_with_ride(&loaded, &res, &ops, &ride));
    write_summary_and_extras(&staging, &loaded, &res, &summary, &ride, &modes, format)?;
    let dir = staging.commit()?;
    let shown = crate::report::shown_spans(summary["spans"].as_array().map_or(&[], |v| v));
    print_summary(&loaded, &res, wall, &dir, &shown);
    if let Some(f) = &res.failure {
        eprintln!("error: the simulation failed {f}");
    }
    Ok(if res.failure.is_some() {
        Outcome::PhysicalFailure
    } else {
        Outcome::Ok
    })
}

/// The columns of `channels` a run of `loaded` writes (`run.record`, or the default of
/// [`crate::output::select`], said on stderr when it leaves columns out).
fn recorded_columns(loaded: &Loaded, channels: &[maglev_core::model::Channel]) -> Result<Vec<usize>> {
    use crate::output::select;
    let spans = loaded.scenario.guideway.spans.len();
    let written = select::columns(loaded.record.as_deref(), channels, spans).map_err(|(i, why)| {
        anyhow::Error::from(scenario::ScenarioErrors {
            source: loaded.source.clone(),
            problems: vec![(format!("run.record[{i}]"), why)],
        })
    })?;
    if loaded.record.is_none() && written.len() < channels.len() {
        eprintln!(
            "note: {spans} spans (more than {}): the time series has the columns {:?} (the default of a long line); the mid-span deflection histories, currents and forces are not written, the span envelopes are in spans.csv and summary.json (run.record = [\"*\"] writes every column)",
            select::SPAN_HISTORIES,
            select::LONG_LINE_DEFAULT
        );
    }
    Ok(written)
}

/// The record of the columns `written` of `rec`.
fn picked(rec: &maglev_core::simulation::Record, written: &[usize]) -> maglev_core::simulation::Record {
    use maglev_core::simulation::Recorder;
    let n = rec.channels.len();
    let mut out = maglev_core::simulation::Record::default();
    out.start(
        &written
            .iter()
            .map(|&i| rec.channels[i].clone())
            .collect::<Vec<_>>(),
    );
    for row in rec.data.chunks_exact(n.max(1)) {
        out.record(&written.iter().map(|&i| row[i]).collect::<Vec<_>>());
    }
    out
}

/// `summary.json`, `psd.csv`, the figures and `report.html` of a run into `staging`; `res`
/// holds the figures' copy of the record ([`crate::output::stream::Kept::figures`]).
fn write_summary_and_extras(
    staging: &Staging,
    loaded: &Loaded,
    res: &RunOutput,
    summary: &Value,
    ride: &RunRide,
    modes: &Value,
    format: Format,
) -> Result<()> {
    write_json(&staging.path("summary.json"), summary)?;
    crate::report::write_run_extras(staging, loaded, res, summary, ride, modes, format)
}

/// `f` of a run held whole in memory with its record replaced by the figures' copy that `maglev
/// run` keeps while it streams ([`crate::output::stream::Decimated`]): the record itself up to
/// [`crate::output::stream::FIGURE_ROWS`] rows, so that no copy is made for such runs.
fn with_figures_copy<T>(res: &RunOutput, f: impl FnOnce(&RunOutput) -> T) -> T {
    use crate::output::stream::{bucket_rows, Decimated};
    let rec = &res.record;
    let n = rec.channels.len();
    if n == 0 || bucket_rows(rec.rows(), n) == 1 {
        return f(res);
    }
    let mut d = Decimated::new(&rec.channels, rec.rows());
    rec.data.chunks_exact(n).for_each(|row| d.push(row));
    f(&RunOutput {
        record: d.finish(),
        summary: res.summary.clone(),
        failure: res.failure.clone(),
    })
}

/// The `summary.json` object and the ride assessment of a run held whole in memory
/// ([`Simulation::run`]), as `maglev run` makes them for the run it streams: the ride from every
/// row, the gap oscillation from the figures' copy of the record (the same object for every
/// run of up to [`crate::output::stream::FIGURE_ROWS`] rows as [`summary_json`]), with the
/// standstill stability of a vehicle with voltage-driven coils.
pub fn run_summary(l: &Loaded, res: &RunOutput, ops: &[OperatingPoint]) -> (Value, RunRide) {
    let ride = RunRide::of(&l.ride, &res.record);
    let summary = with_figures_copy(res, |r| summary_with_ride(l, r, ops, &ride));
    let summary = with_standstill(l, summary);
    (summary, ride)
}

/// Write the folder `maglev run` writes (the same files, byte for byte) for a run held whole
/// in memory: its time series in `format`, `summary.json` ([`run_summary`]), `psd.csv`, the
/// figures, `report.html` and the manifest, into `target` as [`Staging`] replaces folders;
/// `modes` is the model's [`modes_json`]. Returns where the result now is (the target, or a
/// sibling `NAME.k` when another process wrote the target meanwhile).
pub fn write_run(
    target: &std::path::Path,
    force: bool,
    l: &Loaded,
    res: &RunOutput,
    ops: &[OperatingPoint],
    modes: &Value,
    format: Format,
) -> Result<PathBuf> {
    let staging = Staging::new(target, force)?;
    let written = recorded_columns(l, &res.record.channels)?;
    let kept;
    let record = if written.len() == res.record.channels.len() {
        &res.record
    } else {
        kept = picked(&res.record, &written);
        &kept
    };
    if format != Format::Parquet {
        crate::output::write_csv(&staging.path("timeseries.csv"), record)?;
    }
    if format != Format::Csv {
        crate::parquet_file::write_parquet(
            &staging.path("timeseries.parquet"),
            record,
            &[
                ("scenario", &l.scenario.name),
                ("software_version", env!("CARGO_PKG_VERSION")),
            ],
        )?;
    }
    let (summary, ride) = run_summary(l, res, ops);
    with_figures_copy(res, |r| {
        write_summary_and_extras(&staging, l, r, &summary, &ride, modes, format)
    })?;
    staging.commit()
}

/// `summary` with the standstill stability at the start (`standstill_stability`) of a vehicle
/// with voltage-driven coils, as `maglev run` writes it.
fn with_standstill(l: &Loaded, mut summary: Value) -> Value {
    if let Some(s) = standstill_at_start(l) {
        summary["standstill_stability"] = s;
    }
    summary
}

/// For a vehicle with voltage-driven coils: the standstill stability analysis (`maglev
/// stability`) with the reference point at the run's start (held within the guideway), as
/// `{"position", "verdict", "least_stable": {growth_rate, frequency_hz, damping_ratio,
/// participation}}`, or `{"position", "error"}` when it cannot be made.
fn standstill_at_start(l: &Loaded) -> Option<Value> {
    use maglev_core::levitation::CoilModel;
    use maglev_core::stability::{standstill::Standstill, DEFAULT_PADE_ORDER};
    let Vehicle::Maglev(v, lev) = &l.scenario.vehicle else {
        return None;
    };
    (0..v.magnets.len()).find(|&j| v.levitation_of(j, lev).coil.model == CoilModel::Voltage)?;
    let length: f64 = l.scenario.guideway.spans.iter().sum();
    let x = l.scenario.motion.start().clamp(0.0, length);
    let analysed = Standstill::new(l.scenario.clone())
        .and_then(|mut s| s.at(x, false, DEFAULT_PADE_ORDER))
        .map_err(|e| e.to_string())
        .and_then(|rest| {
            let sp = rest.plant.spectrum().map_err(|e| e.to_string())?;
            let m = sp.least_stable();
            let p = rest.plant.participation(m.value);
            Ok(json!({
                "position": num(x),
                "verdict": sp.verdict().as_str(),
                "least_stable": {
                    "growth_rate": num(m.growth_rate()),
                    "frequency_hz": num(m.frequency_hz()),
                    "damping_ratio": num(m.damping_ratio()),
                    "participation": p.map(|p| json!({"vehicle": num(p.vehicle), "guideway": num(p.guideway), "electrical": num(p.electrical)})),
                },
            }))
        });
    Some(analysed.unwrap_or_else(|e| json!({"position": num(x), "error": e})))
}

/// The `summary.json` object of a run (also the source of every scalar a sweep tabulates).
pub fn summary_json(l: &Loaded, res: &RunOutput, ops: &[OperatingPoint]) -> Value {
    summary_with_ride(l, res, ops, &RunRide::of(&l.ride, &res.record))
}

/// [`summary_json`] with the ride assessment already made.
pub(crate) fn summary_with_ride(
    l: &Loaded,
    res: &RunOutput,
    ops: &[OperatingPoint],
    ride: &RunRide,
) -> Value {
    let s = &res.summary;
    let spans: Vec<Value> = s
        .spans
        .iter()
        .enumerate()
        .map(|(k, sp)| {
            json!({
                "span": k + 1,
                "midspan_max_deflection": num(sp.midspan_max_deflection),
                "midspan_min_deflection": num(sp.midspan_min_deflection),
                "static_midspan_deflection": num(sp.static_midspan_deflection),
                "dynamic_amplification": num(sp.dynamic_amplification),
                "crossed": sp.crossed,
            })
        })
        .collect();
    let mut v = json!({
        "status": if res.failure.is_some() { "failed" } else { "ok" },
        "failure": res.failure.as_ref().map(|f| json!({"time": num(f.time), "position": num(f.position), "magnet": f.magnet, "quantity": f.quantity, "value": num(f.value), "reason": f.reason})),
        "scenario": l.scenario.name,
        "source": l.source,
        "software_version": env!("CARGO_PKG_VERSION"),
        "simulated_time": num(s.simulated_time),
        "time_steps": s.steps,
        "spans": spans,
        "midspan_max_deflection": s.spans.iter().map(|x| num(x.midspan_max_deflection)).collect::<Vec<_>>(),
        "midspan_min_deflection": s.spans.iter().map(|x| num(x.midspan_min_deflection)).collect::<Vec<_>>(),
        "static_midspan_deflection": s.spans.iter().map(|x| num(x.static_midspan_deflection)).collect::<Vec<_>>(),
        "dynamic_amplification": s.spans.iter().map(|x| num(x.dynamic_amplification)).collect::<Vec<_>>(),
        "defaults_used": l.defaults_used,
        "warnings": s.warnings.iter().map(|w| json!({"key": w.key, "message": w.message})).collect::<Vec<_>>(),
    });
    if let Some(a) = s.max_abs_body_accel {
        v["max_abs_body_accel"] = num(a);
        v["accel_limit"] = num(paper::ACCEL_LIMIT);
        v["accel_ok"] = json!(a <= paper::ACCEL_LIMIT);
    }
    for (key, peak) in [
        ("max_abs_body_accel_at", &s.max_abs_body_accel_at),
        ("min_gap_at", &s.min_gap_at),
        ("max_gap_at", &s.max_gap_at),
    ] {
        if let Some(p) = peak {
            v[key] = peak_json(p);
            // A train's magnet numbered within its car as well (`magnet` counts over the train).
            if let (Some(m), Vehicle::Train(t)) = (p.magnet, &l.scenario.vehicle) {
                if (1..=t.n_magnets()).contains(&m) {
                    let (c, j) = t.magnet_car(m - 1);
                    v[key]["car"] = json!(c + 1);
                    v[key]["car_magnet"] = json!(j + 1);
                }
            }
        }
    }
    if let Some((lo, hi)) = s.gap_range {
        v["min_gap"] = num(lo);
        v["max_gap"] = num(hi);
        v["magnets"] = ops
            .iter()
            .enumerate()
            .map(|(j, op)| json!({"magnet": j + 1, "static_force": num(op.static_force), "bias_current": num(op.bias_current)}))
            .collect();
    }
    if s.gap_range.is_some() {
        // The gaps' oscillation over the last half of the record: growth without plots.
        v["oscillation"] = match maglev_core::simulation::gap_oscillation(&res.record) {
            Some(o) => json!({
                "magnet": o.magnet,
                "frequency_hz": num(o.frequency_hz),
                "growth_rate": num(o.growth_rate),
                "amplitude": num(o.amplitude),
                "over": "the last half of the record",
            }),
            None => Value::Null,
        };
    }
    v["ride"] = ride.json(&l.ride);
    if !s.cars.is_empty() {
        // A train: every car's peaks and ride, and which is worst.
        let rides = ride.cars();
        v["cars"] = s
            .cars
            .iter()
            .enumerate()
            .map(|(c, car)| {
                json!({
                    "car": c + 1,
                    "max_abs_body_accel": num(car.max_abs_body_accel),
                    "accel_ok": car.max_abs_body_accel <= paper::ACCEL_LIMIT,
                    "max_abs_body_accel_at": peak_json(&car.max_abs_body_accel_at),
                    "min_gap": num(car.gap_range.0),
                    "max_gap": num(car.gap_range.1),
                    "min_gap_at": peak_json(&car.min_gap_at),
                    "ride": rides.get(c).map(|r| r.json(&l.ride)),
                })
            })
            .collect();
        let worst = (0..s.cars.len()).fold(0, |w, c| {
            if s.cars[c].max_abs_body_accel > s.cars[w].max_abs_body_accel {
                c
            } else {
                w
            }
        });
        v["worst_car"] = json!(worst + 1);
    }
    v
}

/// Where and when an extreme value happened, as JSON.
fn peak_json(p: &Peak) -> Value {
    let mut v =
        json!({"value": num(p.value), "time": num(p.time), "position": num(p.position), "place": p.place});
    if let Some(m) = p.magnet {
        v["magnet"] = json!(m);
    }
    v
}

/// `t = 4.880 s, x = 84.000 m, leaving the guideway`.
fn peak_words(p: &Peak, vehicle: &Vehicle) -> String {
    let magnet = match (p.magnet, vehicle) {
        (Some(m), Vehicle::Train(t)) if m >= 1 && m <= t.n_magnets() => {
            let (c, l) = t.magnet_car(m - 1);
            format!("car {} magnet {}, ", c + 1, l + 1)
        }
        (Some(m), _) => format!("magnet {m}, "),
        (None, _) => String::new(),
    };
    format!(
        "{magnet}t = {:.3} s, x = {:.3} m, {}",
        p.time, p.position, p.place
    )
}

/// The run's figures on stdout; the span table lists the spans `shown` (all but on a long
/// route, see [`crate::report::shown_spans`]).
fn print_summary(l: &Loaded, res: &RunOutput, wall: f64, dir: &std::path::Path, shown: &[usize]) {
    let s = &res.summary;
    println!("scenario {} ({})", l.scenario.name, l.source);
    println!(
        "simulated {:.3} s in {} steps, {:.3} s wall ({:.0} x real time)",
        s.simulated_time,
        s.steps,
        wall,
        s.simulated_time / wall.max(1e-9)
    );
    if let Some((lo, hi)) = s.gap_range {
        println!("air gap: {:.3} .. {:.3} mm", lo * 1e3, hi * 1e3);
        for (what, p) in [("smallest", &s.min_gap_at), ("largest", &s.max_gap_at)] {
            if let Some(p) = p {
                println!("  {what} at {}", peak_words(p, &l.scenario.vehicle));
            }
        }
        // At rest at the end: whether the levitation settles or vibrates by itself.
        let at_rest = l.scenario.motion.speed_at(s.simulated_time) == 0.0;
        if let Some(o) = maglev_core::simulation::gap_oscillation(&res.record).filter(|_| at_rest) {
            println!(
                "  oscillation over the last half: {:.3} Hz, growth rate {:+.4} 1/s ({}), magnet {}",
                o.frequency_hz,
                o.growth_rate,
                if o.growth_rate > 0.0 {
                    "GROWING: self-excited"
                } else {
                    "decaying"
                },
                o.magnet
            );
        }
    }
    if let Some(a) = s.max_abs_body_accel {
        println!(
            "peak body vertical acceleration: {:.4} m/s2 = {:.4} g ({} the 0.05 g limit)",
            a,
            a / maglev_core::vehicle::G,
            if a <= paper::ACCEL_LIMIT {
                "within"
            } else {
                "EXCEEDS"
            }
        );
        if let Some(p) = &s.max_abs_body_accel_at {
            println!("  at {}", peak_words(p, &l.scenario.vehicle));
        }
    }
    for (c, car) in s.cars.iter().enumerate() {
        println!(
            "  car {}: peak {:.4} m/s2 = {:.4} g at {}; air gap {:.3} .. {:.3} mm",
            c + 1,
            car.max_abs_body_accel,
            car.max_abs_body_accel / maglev_core::vehicle::G,
            peak_words(&car.max_abs_body_accel_at, &l.scenario.vehicle),
            car.gap_range.0 * 1e3,
            car.gap_range.1 * 1e3
        );
    }
    println!("span  mid-span deflection max / min (mm)   static (mm)   DAF");
    for (k, sp) in shown.iter().map(|&k| (k, &s.spans[k])) {
        let daf = if sp.dynamic_amplification.is_finite() {
            format!("{:.3}", sp.dynamic_amplification)
        } else {
            "-".to_string()
        };
        println!(
            "{:>4}  {:>9.3} / {:>9.3}              {:>9.3}   {daf}",
            k + 1,
            sp.midspan_max_deflection * 1e3,
            sp.midspan_min_deflection * 1e3,
            sp.static_midspan_deflection * 1e3,
        );
    }
    if shown.len() < s.spans.len() {
        println!(
            "  ({} spans: the first, the last and the worst by deflection and DAF shown; all in summary.json)",
            s.spans.len()
        );
    }
    if s.spans.iter().any(|sp| !sp.crossed) {
        println!("  (DAF -: the vehicle did not cross the span whole during the run)");
    }
    if let Some(f) = &res.failure {
        println!(
            "FAILED at t = {:.4} s, x = {:.3} m: {}",
            f.time, f.position, f.reason
        );
        println!("partial results (status \"failed\") written to {}", dir.display());
    } else {
        println!("results written to {}", dir.display());
    }
}

/// `maglev modes`.
pub fn modes(args: &ScenarioArgs, as_json: bool, shapes: Option<PathBuf>) -> Result<Outcome> {
    let loaded = load(args)?;
    let model = build(&loaded)?;
    let g = &model.guideway;
    let freqs = &model.derived().guideway_hz;
    if let Some(path) = &shapes {
        let (xs, vals, fr) = g.sampled_mode_shapes(4);
        let mut names = vec!["x".to_string()];
        names.extend(
            fr.iter()
                .enumerate()
                .map(|(i, f)| format!("mode_{}_{:.3}Hz", i + 1, f)),
        );
        let mut data = Vec::new();
        for (p, x) in xs.iter().enumerate() {
            data.push(*x);
            data.extend(vals.iter().map(|m| m[p]));
        }
        write_table(path, &names, &data)?;
    }
    if as_json {
        println!("{}", serde_json::to_string_pretty(&modes_json(&loaded, &model))?);
        return Ok(Outcome::Ok);
    }
    let (span0, closed) = closed_form(&loaded);
    let vm = maglev_modes(&model);
    let ops = &model.operating_points;
    println!("scenario {} ({})", loaded.scenario.name, loaded.source);
    println!(
        "guideway: {} spans, {:?}, {} elements per span; {} modes below {} Hz",
        g.spans.len(),
        loaded.scenario.guideway.support,
        loaded.scenario.guideway.elements_per_span,
        freqs.len(),
        loaded.scenario.guideway.max_mode_frequency
    );
    for (i, f) in freqs.iter().enumerate() {
        println!("  mode {:>3}: {:>9.3} Hz", i + 1, f);
    }
    println!(
        "simply supported closed form for a {span0} m span with these properties: {:.2} / {:.2} / {:.2} Hz",
        closed[0], closed[1], closed[2]
    );
    println!("paper Table 2 (27 m span, Hz):  mode   Euler-Bernoulli  experiment  NASTRAN");
    for i in 0..3 {
        println!(
            "                                  {}       {:>6.2}        {:>6.2}    {:>6.2}",
            i + 1,
            paper::TABLE2_EULER_BERNOULLI_HZ[i],
            paper::TABLE2_EXPERIMENT_HZ[i],
            paper::TABLE2_NASTRAN_HZ[i]
        );
    }
    println!("  (the paper's Table 1 properties give the closed-form values above, not Table 2's \"Euler-Bernoulli\" column: the paper is inconsistent; nothing here is tuned to Table 2)");
    if let Some(vm) = &vm {
        println!("vehicle modes (linearised about levitated equilibrium, magnets on their closed-loop levitation stiffness and damping, rigid guideway):");
        println!("  undamped (Hz)   damped (Hz)   damping ratio   mode");
        for m in &vm.modes {
            println!(
                "  {:>13.3}   {:>11.3}   {:>13.4}   {}",
                m.frequency_hz, m.damped_frequency_hz, m.damping_ratio, m.label
            );
        }
        if vm.electrical {
            println!("  (undamped: K phi = w^2 M phi with the levitation stiffness; damped: the eigenvalue of the same mode shape of the full electrical model on rigid ground, coils and controllers included; the magnet modes mix with the coil currents and pair by shape only loosely: `maglev stability --rigid-guideway` lists every eigenvalue)");
        } else {
            println!("  (undamped: K phi = w^2 M phi with the levitation stiffness; damped: the closed-loop eigenvalue of the same mode shape, with the magnets' control damping and the suspension dampers)");
        }
        println!("body modes, undamped (Hz)   ours     MADYMO   NASTRAN (paper)   ours damped");
        for (q, name) in ["heave", "pitch", "roll"].iter().enumerate() {
            let ours = vm.modes.iter().find(|m| m.label == *name).map_or(
                ("  n/a".to_string(), "  n/a".to_string()),
                |m| {
                    (
                        format!("{:6.2}", m.frequency_hz),
                        format!("{:6.2}", m.damped_frequency_hz),
                    )
                },
            );
            println!(
                "  {name:<8}                  {}     {:5.2}     {:5.2}              {}",
                ours.0,
                paper::MADYMO_BODY_HZ[q],
                paper::NASTRAN_BODY_HZ[q],
                ours.1
            );
        }
        print_levitation(ops);
        println!(
            "closed loop: {} (largest eigenvalue real part {:+.4} 1/s){}",
            stability_words(vm),
            vm.max_real_part,
            electrical_words(vm)
        );
    }
    Ok(Outcome::Ok)
}

/// The first span (m) and the simply supported closed-form frequencies of its first three modes
/// (Hz).
fn closed_form(loaded: &Loaded) -> (f64, [f64; 3]) {
    let g = &loaded.scenario.guideway;
    let sec = g.beams().first().map_or(g.section, |b| b.section);
    let span0 = g.spans[0];
    (span0, [1, 2, 3].map(|n| sec.simply_supported_frequency(span0, n)))
}

/// The modal tables of `maglev modes --json` (also shown in the run report): guideway
/// frequencies with the closed form and the paper's Table 2, and for a maglev the vehicle
/// modes, their stability and the linearised levitation figures per magnet.
pub fn modes_json(loaded: &Loaded, model: &Model) -> Value {
    let freqs = &model.derived().guideway_hz;
    let (_, closed) = closed_form(loaded);
    let vm = maglev_modes(model);
    let ops = &model.operating_points;
    let mut v = json!({
        "guideway": {
            "frequencies_hz": freqs,
            "support": match (loaded.scenario.guideway.structures.is_empty(), loaded.scenario.guideway.support) { (false, _) => "structures", (true, Support::Continuous) => "continuous", (true, Support::SimplySupported) => "simply_supported" },
            "max_mode_frequency": loaded.scenario.guideway.max_mode_frequency,
            "simply_supported_closed_form_hz": closed,
            "paper_table2": {"euler_bernoulli_hz": paper::TABLE2_EULER_BERNOULLI_HZ, "experiment_hz": paper::TABLE2_EXPERIMENT_HZ, "nastran_hz": paper::TABLE2_NASTRAN_HZ},
        }
    });
    if let Some(vm) = &vm {
        v["vehicle"] = json!({
            "modes": vm.modes.iter().map(|m| json!({"frequency_hz": m.frequency_hz, "damped_frequency_hz": num(m.damped_frequency_hz), "damping_ratio": num(m.damping_ratio), "label": m.label})).collect::<Vec<_>>(),
            "stable": vm.stable,
            "verdict": stability_words(vm),
            "max_real_part": vm.max_real_part,
            "paper_madymo_hz": {"heave": paper::MADYMO_BODY_HZ[0], "pitch": paper::MADYMO_BODY_HZ[1], "roll": paper::MADYMO_BODY_HZ[2]},
            "paper_nastran_hz": {"heave": paper::NASTRAN_BODY_HZ[0], "pitch": paper::NASTRAN_BODY_HZ[1], "roll": paper::NASTRAN_BODY_HZ[2]},
            "levitation": levitation_json(ops),
        });
        if vm.electrical {
            v["vehicle"]["closed_loop"] = json!("electrical");
        }
    }
    v
}
