//! `maglev profile`: the levitation surface a run of the scenario would use, written into a
//! result folder (`profile.csv`, the figures `profile` and `profile_psd`, `profile_psd.csv`);
//! and the surface's section of the run report and of `maglev check`.
//!
//! | module | holds |
//! |---|---|
//! | [`surface`] | the surface built as the run builds it, sampled, its random part's PSD and RMS, in words and JSON |
//! | [`files`] | the CSV files and the figures |

pub mod files;
pub mod surface;

use crate::outcome::Outcome;
use crate::output::{write_json, Staging};
use crate::report::{base64, esc};
use crate::scenario::{self, Loaded};
use crate::ScenarioArgs;
use anyhow::Result;
use files::{draw_all, write_profile_csv, write_psd_csv, Figure};
use maglev_core::scenario::Scenario;
use serde_json::json;
use std::fmt::Write as _;
use std::path::PathBuf;
use surface::SurfaceView;

/// Options of `maglev profile`.
#[derive(clap::Args)]
pub struct ProfileArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Replace an existing output folder even if it does not hold a previous result.
    #[arg(long)]
    pub force: bool,
}

/// The surface of a loaded scenario, its refusal reported under its key.
pub fn view(l: &Loaded) -> Result<SurfaceView> {
    SurfaceView::of(&l.scenario).map_err(|p| {
        scenario::ScenarioErrors {
            source: l.source.clone(),
            problems: vec![(p.key, p.reason)],
        }
        .into()
    })
}

/// `maglev profile`.
pub fn profile(args: &ProfileArgs) -> Result<Outcome> {
    let loaded = scenario::load(args.scenario.scenario.as_deref(), &args.scenario.set)?;
    let view = view(&loaded)?;
    let staging = Staging::new(&args.out, args.force)?;
    let dir = staging.path("");
    write_profile_csv(&dir, &view)?;
    let (figures, random) = draw_all(&dir, &view);
    let mut files = vec!["profile.csv".to_string()];
    if let Some(Ok(r)) = &random {
        write_psd_csv(&dir, r)?;
        files.push("profile_psd.csv".into());
    }
    for f in &figures {
        if let Err(e) = &f.svg {
            eprintln!("warning: figure {} not drawn: {e}", f.name);
        } else {
            files.push(format!("{}.svg", f.name));
        }
        match &f.png {
            Ok(()) => files.push(format!("{}.png", f.name)),
            Err(e) => eprintln!("warning: {}.png not written: {e}", f.name),
        }
    }
    let mut info = view.json();
    info["scenario"] = json!(loaded.scenario.name);
    info["source"] = json!(loaded.source);
    info["spacing"] = json!(view.spacing);
    info["rows"] = json!(view.samples()[0].x.len());
    info["supports"] = json!(view.supports);
    info["software_version"] = json!(env!("CARGO_PKG_VERSION"));
    write_json(&staging.path("profile.json"), &info)?;
    let out = staging.commit()?;
    println!("scenario {} ({})", loaded.scenario.name, loaded.source);
    for l in view.lines() {
        println!("{l}");
    }
    if let Some(Err(e)) = &random {
        eprintln!("warning: no PSD written: {e}");
    }
    println!(
        "sampled every {} m from x = {:.3} to {:.3} m ({} rows)",
        view.spacing,
        view.range.0,
        view.range.1,
        view.samples()[0].x.len()
    );
    if view.is_flat() {
        println!("the surface is flat: profile.csv is zero everywhere");
    }
    println!("results written to {} ({})", out.display(), files.join(", "));
    Ok(Outcome::Ok)
}

/// The `surface` object of `maglev check --json` for `scenario`: flat or not, its parts, the
/// route range, and the random part's band, target and realised RMS.
pub fn check_json(scenario: &Scenario) -> serde_json::Value {
    match SurfaceView::of(scenario) {
        Ok(v) => v.json(),
        Err(p) => json!({ "error": format!("{}: {}", p.key, p.reason) }),
    }
}

/// The surface lines of `maglev check` (none for a flat surface).
pub fn print_check(scenario: &Scenario) {
    match SurfaceView::of(scenario) {
        Ok(v) if v.is_flat() => {}
        Ok(v) => v.lines().iter().for_each(|l| println!("{l}")),
        Err(p) => println!("surface: {}: {}", p.key, p.reason),
    }
}

/// The run report's surface section for `scenario` (`None` when its surface is flat): the
/// figures are written into `dir` and their files added to `files`.
pub fn report_section(dir: &std::path::Path, scenario: &Scenario, files: &mut Vec<String>) -> Option<String> {
    let view = SurfaceView::of(scenario).ok().filter(|v| !v.is_flat())?;
    let (figures, random) = draw_all(dir, &view);
    let mut h = String::from("<h2 id=\"surface\">Guideway surface</h2>\n<ul>\n");
    let _ = writeln!(
        h,
        "<li>Built over x = {:.3} to {:.3} m (the guideway and the approaches the vehicle travels); <code>surface_&lt;j&gt;</code> in the time series is its elevation under magnet j (positive upward).</li>",
        view.range.0, view.range.1
    );
    for p in view.parts() {
        let _ = writeln!(h, "<li>{}</li>", esc(&p));
    }
    match &random {
        Some(Ok(r)) => {
            let (lo, hi) = r.irregularity.band();
            let _ = writeln!(
                h,
                "<li>Random part: band {lo:.4} to {hi:.4} rad/m; RMS per rail: target {:.3} mm, realised left {:.3} mm, right {:.3} mm over the route range (a record shorter than a few wavelength_max holds less of the longest waves).</li>",
                r.target_rms * 1e3,
                r.realised_rms[0] * 1e3,
                r.realised_rms[1] * 1e3
            );
        }
        Some(Err(e)) => {
            let _ = writeln!(h, "<li>Random part: {}</li>", esc(e));
        }
        None => {}
    }
    h.push_str("</ul>\n");
    for f in &figures {
        figure_html(&mut h, f, files);
    }
    Some(h)
}

fn figure_html(h: &mut String, f: &Figure, files: &mut Vec<String>) {
    match &f.svg {
        Ok(svg) => {
            files.push(format!("{}.svg", f.name));
            let png = match &f.png {
                Ok(()) => {
                    files.push(format!("{}.png", f.name));
                    format!(", <code>{}.png</code>", f.name)
                }
                Err(e) => format!("; PNG not written: {}", esc(e)),
            };
            let _ = writeln!(
                h,
                "<figure id=\"{0}\"><img alt=\"{1}\" src=\"data:image/svg+xml;base64,{2}\"><figcaption>{1} Files: <code>{0}.svg</code>{png}.</figcaption></figure>",
                f.name,
                esc(&f.caption),
                base64(svg.as_bytes())
            );
        }
        Err(why) => {
            let _ = writeln!(
                h,
                "<figure id=\"{}\" class=\"missing\"><p><b>Figure not drawn:</b> {} &mdash; {}.</p></figure>",
                f.name,
                esc(&f.caption),
                esc(why)
            );
        }
    }
}
