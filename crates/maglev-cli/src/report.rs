//! `report.html` and the other by-products of `maglev run` (`psd.csv`, figures): one
//! self-contained page (styles inline, figures as `data:` URIs, no script, no network) with
//! the scenario's key figures and assumptions, the ride verdicts, the figures, the modal
//! tables of `maglev modes` and the software version. No date or random id is written, so the
//! same run gives the same bytes.

use crate::outcome::Format;
use crate::output::Staging;
use crate::plots::{self, FigureOutcome};
use crate::ride::{window_name, Criterion, RunRide, NO_UTACV, SPERLING_CONVENTION};
use crate::scenario::Loaded;
use anyhow::{Context, Result};
use maglev_core::guideway::Support;
use maglev_core::levitation::ForceLaw;
use maglev_core::model::{Channel, Quantity};
use maglev_core::ride::RideAssessment;
use maglev_core::scenario::Scenario;
use maglev_core::simulation::RunOutput;
use maglev_core::vehicle::Vehicle;
use serde_json::Value;
use std::fmt::Write as _;

/// Sperling index below which maglev ride comfort is called excellent (Zhao & Zhai 2002).
pub const SPERLING_MAGLEV_TARGET: f64 = 2.5;

/// Writes `psd.csv` (when the ride was assessed), the figures and `report.html` into the
/// staging folder. Figures that cannot be drawn are reported in the page, not as errors.
pub fn write_run_extras(
    staging: &Staging,
    loaded: &Loaded,
    res: &RunOutput,
    summary: &Value,
    ride: &RunRide,
    modes: &Value,
    format: Format,
) -> Result<()> {
    let mut files = Vec::new();
    if format != Format::Parquet {
        files.push("timeseries.csv".to_string());
    }
    if format != Format::Csv {
        files.push("timeseries.parquet".to_string());
    }
    files.push("summary.json".to_string());
    write_spans_csv(
        &staging.path("spans.csv"),
        &loaded.scenario.guideway,
        &res.summary,
    )?;
    files.push("spans.csv".to_string());
    if let Some(a) = ride.assessment() {
        // frequency (Hz), one-sided PSD in (m/s^2)^2/Hz and in g^2/Hz.
        let data: Vec<f64> = (a
            .psd
            .frequency_hz
            .iter()
            .zip(&a.psd.density)
            .zip(&a.psd_g2.density))
        .flat_map(|((f, g), g2)| [*f, *g, *g2])
        .collect();
        let mut names: Vec<String> = ["frequency_hz", "psd_m2_s4_per_hz", "psd_g2_per_hz"]
            .map(String::from)
            .into();
        // A train: the worst car's PSD, then every car's in g^2/Hz (one frequency grid).
        let cars: Vec<&[f64]> = ride
            .cars()
            .iter()
            .filter_map(|r| r.assessment())
            .map(|c| c.psd_g2.density.as_slice())
            .filter(|d| d.len() == a.psd.frequency_hz.len())
            .collect();
        let data = if !cars.is_empty() && cars.len() == ride.cars().len() {
            names.extend((1..=cars.len()).map(|c| format!("car_{c}_psd_g2_per_hz")));
            let width = 3 + cars.len();
            let mut d = Vec::with_capacity(width * a.psd.frequency_hz.len());
            for (i, row) in data.chunks_exact(3).enumerate() {
                d.extend_from_slice(row);
                d.extend(cars.iter().map(|c| c[i]));
            }
            d
        } else {
            data
        };
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        crate::output::write_table(&staging.path("psd.csv"), &names, &data)?;
        files.push("psd.csv".to_string());
    }
    let why_no_ride = ride.why_not();
    let plots = plots::run_plots(
        &res.record,
        ride.assessment(),
        &why_no_ride,
        &loaded.ride.criteria,
        &loaded.scenario,
    );
    let dir = staging.path("");
    let mut figures = plots::write_figures(&dir, plots);
    if loaded.scenario.guideway.spans.len() > plots::MANY_SPANS {
        for f in figures.iter_mut().filter(|f| f.name == plots::FIGURES[2].0) {
            f.caption = plots::ENVELOPE_CAPTION.into();
        }
    }
    for f in &figures {
        if f.svg.is_ok() {
            files.push(format!("{}.svg", f.name));
        }
        if f.png.is_ok() {
            files.push(format!("{}.png", f.name));
        }
    }
    let surface = crate::profile_cmd::report_section(&dir, &loaded.scenario, &mut files);
    files.push("report.html".to_string());
    let mut html = render(&Report {
        loaded,
        summary,
        ride,
        figures: &figures,
        modes,
        files: &files,
    });
    if let (Some(section), Some(at)) = (surface, html.find("<h2>Figures</h2>")) {
        html.insert_str(at, &section);
    }
    let path = staging.path("report.html");
    std::fs::write(&path, html).with_context(|| format!("cannot write {}", path.display()))
}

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

/// Positions of the guideway supports from the start of the first span (m).
pub fn support_positions(s: &Scenario) -> Vec<f64> {
    let mut x = 0.0;
    let mut out = vec![0.0];
    for l in &s.guideway.spans {
        x += l;
        out.push(x);
    }
    out
}

/// Everything the page shows.
pub struct Report<'a> {
    /// The scenario and its defaults.
    pub loaded: &'a Loaded,
    /// The `summary.json` object.
    pub summary: &'a Value,
    /// The ride assessment.
    pub ride: &'a RunRide,
    /// The figures, drawn or not.
    pub figures: &'a [FigureOutcome],
    /// `maglev modes --json` of the scenario.
    pub modes: &'a Value,
    /// Files written next to the report.
    pub files: &'a [String],
}

/// HTML-escapes text.
pub fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            _ => o.push(c),
        }
    }
    o
}

/// Standard base64 (RFC 4648, with padding).
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut o = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        o.push(A[(n >> 18) as usize & 63] as char);
        o.push(A[(n >> 12) as usize & 63] as char);
        o.push(if c.len() > 1 {
            A[(n >> 6) as usize & 63] as char
        } else {
            '='
        });
        o.push(if c.len() > 2 {
            A[n as usize & 63] as char
        } else {
            '='
        });
    }
    o
}

/// A number with `d` decimals, or "n/a" for a missing value.
fn f(v: Option<f64>, d: usize) -> String {
    v.map_or("n/a".into(), |x| format!("{x:.d$}"))
}

/// A ratio with 4 significant digits, in scientific notation when very large or small.
fn ratio_text(r: f64) -> String {
    if r != 0.0 && !(1e-3..1e4).contains(&r.abs()) {
        format!("{r:.3e}")
    } else {
        format!("{r:.4}")
    }
}

fn verdict(ok: bool) -> &'static str {
    if ok {
        "<td class=\"pass\">PASS</td>"
    } else {
        "<td class=\"fail\">FAIL</td>"
    }
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1000px;margin:1em auto;padding:0 1em;color:#222}\
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;margin-top:1.6em}\
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:left;vertical-align:top}\
th{background:#f2f2f2}td.num{text-align:right;font-variant-numeric:tabular-nums}\
.pass{color:#176b1d;font-weight:bold}.fail{color:#b00020;font-weight:bold}.na{color:#8a5a00;font-weight:bold}\
.banner{padding:.6em 1em;border-radius:4px}.ok{background:#e6f4e6}.failed{background:#fde7ea}\
figure{margin:1em 0}figure img{width:100%;height:auto;border:1px solid #ddd}\
.missing{padding:1em;border:1px dashed #b00020;background:#fff6f6}.note{color:#555;font-size:.92em}";

/// The page.
pub fn render(r: &Report) -> String {
    let l = r.loaded;
    let sc = &l.scenario;
    let s = r.summary;
    let mut h = String::new();
    let name = esc(&sc.name);
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>maglev report: {name}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>maglev run report: {name}</h1>\n"
    );
    let _ = writeln!(
        h,
        "<p>Scenario: {} &middot; software: maglev {}</p>",
        esc(&l.source),
        esc(env!("CARGO_PKG_VERSION"))
    );
    match s.get("failure").filter(|f| !f.is_null()) {
        None => {
            let _ = writeln!(
                h,
                "<p class=\"banner ok\">Run completed: {} s simulated in {} time steps.</p>",
                f(s["simulated_time"].as_f64(), 3),
                s["time_steps"]
            );
        }
        Some(fl) => {
            let _ = writeln!(
                h,
                "<p class=\"banner failed\"><b>Run FAILED</b> at t = {} s, x = {} m: {}. Everything below is from the partial record up to the failure.</p>",
                f(fl["time"].as_f64(), 4),
                f(fl["position"].as_f64(), 3),
                esc(fl["reason"].as_str().unwrap_or(""))
            );
        }
    }
    verdicts(&mut h, r.ride, &l.ride.criteria);
    key_figures(&mut h, sc, s);
    assumptions(&mut h, &l.defaults_used);
    figures(&mut h, r.figures, l.ride.criteria.is_empty());
    modal_tables(&mut h, r.modes);
    h.push_str("<h2>Files</h2>\n<p>In the folder of this page: ");
    h.push_str(
        &r.files
            .iter()
            .map(|f| format!("<code>{}</code>", esc(f)))
            .collect::<Vec<_>>()
            .join(", "),
    );
    let _ = writeln!(
        h,
        ".</p>\n<p class=\"note\">Generated by maglev {} (maglev-cli). SI units unless stated.</p>\n</body>\n</html>",
        esc(env!("CARGO_PKG_VERSION"))
    );
    h
}

/// A train's cars side by side: peak, ISO 2631-1 weighted rms and comfort, Sperling; the
/// verdicts below are the worst car's.
fn train_ride_table(h: &mut String, worst: usize, cars: &[RunRide]) {
    h.push_str("<table>\n<tr><th>car</th><th>peak |a| (m/s<sup>2</sup>)</th><th>peak (g)</th><th>at t (s)</th><th>ISO 2631-1 a<sub>w</sub> (m/s<sup>2</sup>)</th><th>ISO comfort</th><th>Sperling W<sub>z</sub></th><th>PSD criteria</th></tr>\n");
    for (c, r) in cars.iter().enumerate() {
        let mark = if c == worst { " (worst)" } else { "" };
        match r.assessment() {
            Some(a) => {
                let _ = writeln!(
                    h,
                    "<tr><td>{}{mark}</td><td class=\"num\">{:.4}</td><td class=\"num\">{:.4}</td><td class=\"num\">{:.3}</td><td class=\"num\">{:.4}</td><td>{}</td><td class=\"num\">{:.3}</td><td>{}</td></tr>",
                    c + 1,
                    a.max_abs_accel,
                    a.max_abs_accel_g,
                    a.max_abs_accel_time_s,
                    a.iso_weighted_rms,
                    esc(a.iso_comfort),
                    a.sperling,
                    if a.criteria.is_empty() { "none supplied".to_string() } else if a.criteria.iter().all(|c| c.pass) { "pass".to_string() } else { "FAIL".to_string() }
                );
            }
            None => {
                let _ = writeln!(
                    h,
                    "<tr><td>{}{mark}</td><td colspan=\"7\">not assessed: {}</td></tr>",
                    c + 1,
                    esc(&r.why_not())
                );
            }
        }
    }
    h.push_str(
        "</table>\n<p>The verdicts below are those of the worst car (the largest peak acceleration).</p>\n",
    );
}

fn verdicts(h: &mut String, ride: &RunRide, criteria: &[Criterion]) {
    h.push_str("<h2>Ride quality verdicts</h2>\n");
    if let RunRide::Train { worst, cars } = ride {
        train_ride_table(h, *worst, cars);
    }
    let a: &RideAssessment = match ride.assessment() {
        Some(a) => a,
        None => {
            let _ = writeln!(
                h,
                "<p class=\"missing\">Ride quality was not assessed: {}.</p>",
                esc(&ride.why_not())
            );
            return;
        }
    };
    h.push_str("<table>\n<tr><th>criterion</th><th>value</th><th>limit / scale</th><th>verdict</th></tr>\n");
    let _ = writeln!(
        h,
        "<tr><td>Peak body vertical acceleration |a|<sub>max</sub> (unweighted)</td><td class=\"num\">{:.4} m/s<sup>2</sup> = {:.4} g at t = {:.3} s (ratio {:.3})</td><td>0.05 g = {:.4} m/s<sup>2</sup></td>{}</tr>",
        a.max_abs_accel,
        a.max_abs_accel_g,
        a.max_abs_accel_time_s,
        a.peak_ratio,
        a.peak_limit,
        verdict(a.peak_ok)
    );
    for (res, c) in a.criteria.iter().zip(criteria) {
        let (lo, hi) = c.curve.frequency_range();
        let value = match (res.worst_ratio, res.worst_frequency_hz) {
            (Some(ratio), Some(fr)) => format!(
                "worst PSD / limit = {} at {fr:.3} Hz ({} bins compared)",
                ratio_text(ratio),
                res.bins_compared
            ),
            _ => "no PSD bin in the curve's range: nothing compared".into(),
        };
        let v = if res.bins_compared == 0 {
            "<td class=\"na\">NOT CHECKED</td>"
        } else {
            verdict(res.pass)
        };
        let _ = writeln!(
            h,
            "<tr><td>PSD criterion <b>{}</b> ({})</td><td>{}</td><td>PSD below the curve over {lo}&ndash;{hi} Hz</td>{v}</tr>",
            esc(&res.name),
            esc(&c.source),
            value
        );
    }
    if !criteria.iter().any(Criterion::is_utacv) {
        let _ = writeln!(
            h,
            "<tr><td>UTACV PSD criterion</td><td colspan=\"2\">{}</td><td class=\"na\">NOT CHECKED</td></tr>",
            esc(NO_UTACV)
        );
    }
    let _ = writeln!(
        h,
        "<tr><td>ISO 2631-1 frequency-weighted RMS a<sub>w</sub>, {}, {}&ndash;{} Hz</td><td class=\"num\">{:.4} m/s<sup>2</sup></td><td>Annex C comfort scale (public transport)</td><td>{}</td></tr>",
        esc(a.iso_weighting.label()),
        a.iso_band_hz.0,
        a.iso_band_hz.1,
        a.iso_weighted_rms,
        esc(a.iso_comfort)
    );
    let _ = writeln!(
        h,
        "<tr><td>Sperling ride index W<sub>z</sub> (vertical), {}&ndash;{} Hz</td><td class=\"num\">{:.3}</td><td>1 just noticeable &hellip; 4 extremely unpleasant; maglev &lsquo;excellent&rsquo; below {SPERLING_MAGLEV_TARGET} (Zhao &amp; Zhai 2002)</td><td>{} ({} {SPERLING_MAGLEV_TARGET})</td></tr>",
        a.sperling_band_hz.0,
        a.sperling_band_hz.1,
        a.sperling,
        esc(a.sperling_comfort),
        if a.sperling < SPERLING_MAGLEV_TARGET { "below" } else { "not below" }
    );
    let _ = writeln!(
        h,
        "<tr><td>RMS body vertical acceleration (unweighted, mean included)</td><td class=\"num\">{:.4} m/s<sup>2</sup></td><td>&ndash;</td><td>&ndash;</td></tr>\n</table>",
        a.rms_accel
    );
    let _ = writeln!(
        h,
        "<p class=\"note\">Analysis of channel <code>{}</code> over the whole record ({} samples at {} Hz, {:.3} s from t = 0, including any hold and ramp). Welch PSD: {} window, segment {} samples ({:.3} s), overlap {:.3}, {} segment(s), bin spacing {:.4} Hz, segment mean removed; one-sided, in g<sup>2</sup>/Hz with g = 9.80665 m/s<sup>2</sup>. Sperling: {}. Limit curves are compared bin by bin with log-log interpolation between their vertices.</p>",
        esc(&Channel::new(Quantity::BodyAccel, 0).name),
        a.samples,
        a.sample_rate_hz,
        a.duration_s,
        window_name(a.welch.window),
        a.psd.segment_length,
        a.psd.segment_length as f64 / a.sample_rate_hz,
        a.psd.overlap,
        a.psd.segments,
        a.psd.resolution_hz,
        esc(SPERLING_CONVENTION)
    );
}

fn row(h: &mut String, k: &str, v: &str) {
    let _ = writeln!(h, "<tr><th>{k}</th><td>{v}</td></tr>");
}

fn key_figures(h: &mut String, sc: &Scenario, s: &Value) {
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

/// How many of the worst spans, by each measure, a summarised span table lists.
const WORST_SPANS: usize = 5;

/// The rows of the span table (indices into the summary's `spans`): all of them up to
/// [`plots::MANY_SPANS`]; beyond, the first, the last and the [`WORST_SPANS`] with the
/// largest maximum, the smallest minimum and the largest dynamic amplification, in span order.
pub(crate) fn shown_spans(spans: &[Value]) -> Vec<usize> {
    if spans.len() <= plots::MANY_SPANS {
        return (0..spans.len()).collect();
    }
    let mut keep = vec![0, spans.len() - 1];
    let value = |k: usize, key: &str| spans[k][key].as_f64().filter(|v| v.is_finite());
    for (key, sign) in [
        ("midspan_max_deflection", 1.0),
        ("midspan_min_deflection", -1.0),
        ("dynamic_amplification", 1.0),
    ] {
        let mut order: Vec<(usize, f64)> = (0..spans.len())
            .filter_map(|k| value(k, key).map(|v| (k, sign * v)))
            .collect();
        order.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        keep.extend(order.iter().take(WORST_SPANS).map(|p| p.0));
    }
    keep.sort_unstable();
    keep.dedup();
    keep
}

/// The span lengths in words: each one up to [`plots::MANY_SPANS`] spans, else a summary.
/// `spans.csv`: one row per span, the envelope of its mid-span deflection without its
/// history: `span` (from 1), `start_m`, `length_m`, `structure` (the independent beam, from 1),
/// `midspan_max_deflection_m`, `midspan_min_deflection_m` (downward positive),
/// `static_midspan_deflection_m`, `dynamic_amplification` (NaN unless crossed) and `crossed`
/// (1 or 0).
fn write_spans_csv(
    path: &std::path::Path,
    g: &maglev_core::guideway::GuidewaySpec,
    s: &maglev_core::simulation::Summary,
) -> Result<()> {
    let mut structure = vec![0usize; g.spans.len()];
    for (b, beam) in g.beams().iter().enumerate() {
        structure[beam.spans.clone()].iter_mut().for_each(|x| *x = b + 1);
    }
    let mut start = 0.0;
    let mut data = Vec::with_capacity(9 * s.spans.len());
    for (k, (sp, &l)) in s.spans.iter().zip(&g.spans).enumerate() {
        data.extend([
            (k + 1) as f64,
            start,
            l,
            structure[k] as f64,
            sp.midspan_max_deflection,
            sp.midspan_min_deflection,
            sp.static_midspan_deflection,
            sp.dynamic_amplification,
            f64::from(u8::from(sp.crossed)),
        ]);
        start += l;
    }
    let names = [
        "span",
        "start_m",
        "length_m",
        "structure",
        "midspan_max_deflection_m",
        "midspan_min_deflection_m",
        "static_midspan_deflection_m",
        "dynamic_amplification",
        "crossed",
    ];
    crate::output::write_table(path, &names, &data)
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

fn assumptions(h: &mut String, defaults: &[String]) {
    h.push_str("<h2>Assumptions</h2>\n");
    if defaults.is_empty() {
        h.push_str("<p>The scenario gave every key; no default was filled in.</p>\n");
    } else {
        h.push_str("<p>Keys the scenario left out, filled in with their defaults:</p>\n<ul>\n");
        for d in defaults {
            let _ = writeln!(h, "<li><code>{}</code></li>", esc(d));
        }
        h.push_str("</ul>\n");
    }
    h.push_str("<p class=\"note\">Values given in the scenario file may themselves be assumptions (see the comments in the file); deflections are positive downward, accelerations upward with gravity removed.</p>\n");
}

fn figures(h: &mut String, figs: &[FigureOutcome], no_curves: bool) {
    h.push_str("<h2>Figures</h2>\n");
    for fig in figs {
        let caption = if fig.name == "fig14_psd" && no_curves {
            format!(
                "{} No PSD limit curve was loaded (no UTACV curve was supplied).",
                fig.caption
            )
        } else {
            fig.caption.clone()
        };
        match &fig.svg {
            Ok(svg) => {
                let _ = writeln!(
                    h,
                    "<figure id=\"{0}\"><img alt=\"{1}\" src=\"data:image/svg+xml;base64,{2}\"><figcaption>{1} Files: <code>{0}.svg</code>{3}.</figcaption></figure>",
                    fig.name,
                    esc(&caption),
                    base64(svg.as_bytes()),
                    match &fig.png {
                        Ok(()) => format!(", <code>{}.png</code>", fig.name),
                        Err(e) => format!("; PNG not written: {}", esc(e)),
                    }
                );
            }
            Err(why) => {
                let _ = writeln!(
                    h,
                    "<figure id=\"{}\" class=\"missing\"><p><b>Figure not drawn:</b> {} &mdash; {}.</p></figure>",
                    fig.name,
                    esc(&caption),
                    esc(why)
                );
            }
        }
    }
}

/// Guideway modes listed one a row up to this many; beyond, equal frequencies share a row
/// (and at most this many rows are listed).
const MAX_MODE_ROWS: usize = 1000;

fn modal_tables(h: &mut String, m: &Value) {
    h.push_str("<h2 id=\"modes\">Modal tables (<code>maglev modes</code>)</h2>\n");
    let g = &m["guideway"];
    let freqs: Vec<f64> = g["frequencies_hz"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(Value::as_f64)
        .collect();
    let _ = writeln!(
        h,
        "<p>Guideway ({}): {} modes below {} Hz retained.</p>\n<table>\n<tr><th>mode</th><th>frequency (Hz)</th></tr>",
        esc(g["support"].as_str().unwrap_or("")),
        freqs.len(),
        g["max_mode_frequency"]
    );
    if freqs.len() <= MAX_MODE_ROWS {
        for (i, fr) in freqs.iter().enumerate() {
            let _ = writeln!(h, "<tr><td>{}</td><td class=\"num\">{fr:.3}</td></tr>", i + 1);
        }
    } else {
        // A long route of equal spans repeats each frequency once a span: one row per value.
        let mut i = 0;
        for run in freqs.chunk_by(|a, b| a == b).take(MAX_MODE_ROWS) {
            let _ = writeln!(
                h,
                "<tr><td>{} &ndash; {}</td><td class=\"num\">{:.3}</td></tr>",
                i + 1,
                i + run.len(),
                run[0]
            );
            i += run.len();
        }
        if i < freqs.len() {
            let _ = writeln!(
                h,
                "<tr><td>{} &ndash; {}</td><td>not listed: see <code>maglev modes</code></td></tr>",
                i + 1,
                freqs.len()
            );
        }
    }
    h.push_str("</table>\n<table>\n<tr><th>mode</th><th>simply supported closed form, first span (Hz)</th><th>paper Table 2 Euler-Bernoulli</th><th>experiment</th><th>NASTRAN</th></tr>\n");
    let t2 = &g["paper_table2"];
    for i in 0..3 {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td></tr>",
            i + 1,
            f(g["simply_supported_closed_form_hz"][i].as_f64(), 2),
            f(t2["euler_bernoulli_hz"][i].as_f64(), 2),
            f(t2["experiment_hz"][i].as_f64(), 2),
            f(t2["nastran_hz"][i].as_f64(), 2)
        );
    }
    h.push_str("</table>\n<p class=\"note\">The paper's Table 1 properties give the closed-form values, not Table 2's &ldquo;Euler-Bernoulli&rdquo; column: the paper is inconsistent; nothing here is tuned to Table 2.</p>\n");
    let v = &m["vehicle"];
    if v.is_null() {
        h.push_str("<p>No vehicle modes: the vehicle is not a maglev.</p>\n");
        return;
    }
    let _ = writeln!(
        h,
        "<p>Vehicle modes, linearised about the levitated equilibrium on a rigid guideway; closed loop <b>{}</b> (largest eigenvalue real part {} 1/s).</p>\n<table>\n<tr><th>mode</th><th>frequency (Hz)</th><th>label</th></tr>",
        v["verdict"].as_str().unwrap_or("unknown"),
        f(v["max_real_part"].as_f64(), 4)
    );
    for (i, md) in v["modes"].as_array().into_iter().flatten().enumerate() {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td class=\"num\">{}</td><td>{}</td></tr>",
            i + 1,
            f(md["frequency_hz"].as_f64(), 3),
            esc(md["label"].as_str().unwrap_or(""))
        );
    }
    h.push_str("</table>\n<table>\n<tr><th>body mode</th><th>ours (Hz)</th><th>paper MADYMO</th><th>paper NASTRAN</th></tr>\n");
    for name in ["heave", "pitch", "roll"] {
        let ours = v["modes"]
            .as_array()
            .into_iter()
            .flatten()
            .find(|md| md["label"] == name)
            .and_then(|md| md["frequency_hz"].as_f64());
        let _ = writeln!(
            h,
            "<tr><td>{name}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td></tr>",
            f(ours, 2),
            f(v["paper_madymo_hz"][name].as_f64(), 2),
            f(v["paper_nastran_hz"][name].as_f64(), 2)
        );
    }
    h.push_str("</table>\n<p>Levitation per magnet, linearised at the nominal gap:</p>\n<table>\n<tr><th>magnet</th><th>static force (N)</th><th>bias current (A)</th><th>negative stiffness (N/m)</th><th>control stiffness (N/m)</th><th>control damping (N s/m)</th><th>net stiffness (N/m)</th></tr>\n");
    for op in v["levitation"].as_array().into_iter().flatten() {
        let e = |k: &str| op[k].as_f64().map_or("n/a".into(), |x| format!("{x:.4e}"));
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td></tr>",
            op["magnet"],
            f(op["static_force"].as_f64(), 1),
            f(op["bias_current"].as_f64(), 3),
            e("negative_stiffness"),
            e("control_stiffness"),
            e("control_damping"),
            e("net_stiffness")
        );
    }
    h.push_str("</table>\n");
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RFC 4648 section 10 test vectors.
    #[test]
    fn base64_rfc4648_vectors() {
        for (i, o) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(i.as_bytes()), o);
        }
    }

    #[test]
    fn escaping() {
        assert_eq!(esc("a<b & \"c\"'"), "a&lt;b &amp; &quot;c&quot;&#39;");
    }
}
