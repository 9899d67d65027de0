//! `report.html` and the other by-products of `maglev run` (`psd.csv`, figures): one
//! self-contained page (styles inline, figures as `data:` URIs, no script, no network) with
//! the scenario's key figures and assumptions, the ride verdicts, the figures, the modal
//! tables of `maglev modes` and the software version. No date or random id is written, so the
//! same run gives the same bytes.

use crate::outcome::Format;
use crate::output::Staging;
use crate::plots::{self, FigureOutcome};
use crate::ride::RunRide;
use crate::scenario::Loaded;
use anyhow::{Context, Result};
use maglev_core::scenario::Scenario;
use maglev_core::simulation::RunOutput;
use serde_json::Value;
use std::fmt::Write as _;

mod key_figures;
mod verdicts;

use key_figures::key_figures;
use verdicts::verdicts;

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

fn row(h: &mut String, k: &str, v: &str) {
    let _ = writeln!(h, "<tr><th>{k}</th><td>{v}</td></tr>");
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
