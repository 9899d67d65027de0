//! `maglev stability`: the vehicle levitated at rest, linearised with its coils, controllers and
//! (unless `--rigid-guideway`) the guideway modes, at one position, over a range of positions
//! (a map of the least damping against position) or against one varied key (a root locus).
//! The physics is `maglev_core::stability`; this module reads the options, prints and writes.
//!
//! | module | holds |
//! |---|---|
//! | [`analysis`] | the options checked, the scenarios of a `--vary`, every position analysed |
//! | [`files`] | `stability.json`, the CSV tables and the figures of the output folder |

pub mod analysis;
pub mod files;

use crate::outcome::Outcome;
use crate::output::{num, Staging};
use crate::ScenarioArgs;
use analysis::{Analysis, Point, Request};
use anyhow::Result;
use serde_json::{json, Value};
use std::path::PathBuf;

/// Options of `maglev stability`.
#[derive(clap::Args, Clone)]
pub struct StabilityArgs {
    /// The scenario and its overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Position of the vehicle's reference point (m) (default: motion.start).
    #[arg(
        long,
        value_name = "X",
        allow_negative_numbers = true,
        conflicts_with = "positions"
    )]
    pub at: Option<f64>,
    /// A range of positions A:B:STEP (m, B included when on the grid): the map of the least
    /// damping ratio and growth rate against position, with the worst position named.
    #[arg(long, value_name = "A:B:STEP", allow_hyphen_values = true)]
    pub positions: Option<String>,
    /// Leave the guideway out: the vehicle on rigid ground (the same surface).
    #[arg(long)]
    pub rigid_guideway: bool,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Output folder (default with --positions or --vary: `<scenario name>-stability`; none
    /// for one position without --out).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace an existing output folder even if it does not hold a previous result.
    #[arg(long)]
    pub force: bool,
    /// A root locus against one scenario key: KEY=SPEC as `maglev sweep --vary` takes it (a
    /// list `a,b,c` or a range `start:stop:step`), e.g. levitation.current_gain=10:100:10.
    #[arg(long, value_name = "KEY=SPEC")]
    pub vary: Option<String>,
    /// Order of the Padé approximant of a delay (levitation.delay), 1 to 12.
    #[arg(long, value_name = "N", default_value_t = maglev_core::stability::DEFAULT_PADE_ORDER as i64, allow_negative_numbers = true)]
    pub pade_order: i64,
}

/// Eigenvalues listed in the table of one position.
const TABLE_ROWS: usize = 10;

/// `maglev stability`.
pub fn stability(args: &StabilityArgs) -> Result<Outcome> {
    let request = Request::parse(args)?;
    let analysis = request.run()?;
    let target = args.out.clone().or_else(|| {
        (analysis.positions_per_value() > 1 || analysis.vary.is_some())
            .then(|| PathBuf::from(format!("{}-stability", analysis.name)))
    });
    let written = match &target {
        Some(t) => {
            let staging = Staging::new(t, args.force)?;
            let names = files::write(&staging, &analysis)?;
            Some((staging.commit()?, names))
        }
        None => None,
    };
    if args.json {
        let v = match &analysis.vary {
            None => positions_json(&analysis.points[0]),
            Some(_) => locus_json(&analysis),
        };
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        print_text(&analysis);
        if let Some((dir, names)) = &written {
            println!("results written to {} ({})", dir.display(), names.join(", "));
        }
    }
    Ok(Outcome::Ok)
}

/// The JSON of one set of positions: `{"positions": [...], "verdict": ...}`.
pub fn positions_json(points: &[Point]) -> Value {
    json!({
        "positions": points.iter().map(|p| json!({
            "position": num(p.position),
            "least_stable": {
                "growth_rate": num(p.least.growth_rate()),
                "frequency_hz": num(p.least.frequency_hz()),
                "damping_ratio": num(p.least.damping_ratio()),
                "participation": {
                    "vehicle": num(p.share.vehicle),
                    "guideway": num(p.share.guideway),
                    "electrical": num(p.share.electrical),
                },
            },
            "eigenvalues": p.spectrum.modes.iter().map(|m| json!({
                "real": num(m.growth_rate()),
                "frequency_hz": num(m.frequency_hz()),
            })).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "verdict": analysis::verdict(points).as_str(),
    })
}

/// The JSON of a root locus: per value of the key, the positions' object.
fn locus_json(a: &Analysis) -> Value {
    let v = a.vary.as_ref().expect("a root locus");
    json!({
        "key": v.key,
        "locus": v.values.iter().zip(&a.points).map(|(value, pts)| {
            let mut o = positions_json(pts);
            o["value"] = json!(value.text);
            o
        }).collect::<Vec<_>>(),
    })
}

fn share_words(p: &Point) -> String {
    format!(
        "{:.2} / {:.2} / {:.2}",
        p.share.vehicle, p.share.guideway, p.share.electrical
    )
}

/// The text report on stdout.
fn print_text(a: &Analysis) {
    println!("scenario {} ({})", a.name, a.source);
    println!("{}", a.model_words());
    match &a.vary {
        None => {
            let pts = &a.points[0];
            if pts.len() == 1 {
                print_position(&pts[0]);
            } else {
                print_map(pts);
            }
        }
        Some(v) => {
            println!("root locus against {} ({} values):", v.key, v.values.len());
            println!(
                "  {:>14}  {:>10}  {:>16}  {:>14}  {:>13}  {:>26}  verdict",
                "value",
                "position",
                "growth (1/s)",
                "frequency (Hz)",
                "damping ratio",
                "vehicle / guideway / elec."
            );
            for (value, pts) in v.values.iter().zip(&a.points) {
                let w = analysis::worst(pts);
                println!(
                    "  {:>14}  {:>10.3}  {:>+16.5}  {:>14.4}  {:>13.5}  {:>26}  {}",
                    value.text,
                    w.position,
                    w.least.growth_rate(),
                    w.least.frequency_hz(),
                    w.least.damping_ratio(),
                    share_words(w),
                    analysis::verdict(pts).as_str()
                );
            }
            if a.positions_per_value() > 1 {
                println!("  (each row: the least stable eigenvalue over the positions, at the worst one)");
            }
        }
    }
}

/// One position: the least stable eigenvalues and the verdict.
fn print_position(p: &Point) {
    let n = p.spectrum.modes.len();
    println!(
        "at x = {:.3} m: {} eigenvalues (one of each conjugate pair); the {} least stable:",
        p.position,
        n,
        TABLE_ROWS.min(n)
    );
    println!(
        "  {:>4}  {:>16}  {:>14}  {:>13}  {:>26}",
        "rank", "growth (1/s)", "frequency (Hz)", "damping ratio", "vehicle / guideway / elec."
    );
    for (k, (m, share)) in p
        .spectrum
        .modes
        .iter()
        .zip(&p.table_shares)
        .take(TABLE_ROWS)
        .enumerate()
    {
        let share = share.map_or("-".to_string(), |s| {
            format!("{:.2} / {:.2} / {:.2}", s.vehicle, s.guideway, s.electrical)
        });
        println!(
            "  {:>4}  {:>+16.5}  {:>14.4}  {:>13.5}  {:>26}",
            k + 1,
            m.growth_rate(),
            m.frequency_hz(),
            m.damping_ratio(),
            share
        );
    }
    println!(
        "verdict: {} (least stable: growth rate {:+.5} 1/s at {:.4} Hz, damping ratio {:.5})",
        p.spectrum.verdict().as_str().to_uppercase(),
        p.least.growth_rate(),
        p.least.frequency_hz(),
        p.least.damping_ratio()
    );
}

/// Positions shown one per line at most.
const MAP_LINES: usize = 25;

/// A range of positions: each one's least stable eigenvalue (or the worst few), the worst
/// position and the verdict.
fn print_map(pts: &[Point]) {
    println!(
        "{} positions from x = {:.3} to {:.3} m; least stable eigenvalue at each:",
        pts.len(),
        pts[0].position,
        pts[pts.len() - 1].position
    );
    println!(
        "  {:>10}  {:>16}  {:>14}  {:>13}  {:>26}",
        "x (m)", "growth (1/s)", "frequency (Hz)", "damping ratio", "vehicle / guideway / elec."
    );
    let mut shown: Vec<&Point> = pts.iter().collect();
    if shown.len() > MAP_LINES {
        shown.sort_by(|a, b| b.least.growth_rate().total_cmp(&a.least.growth_rate()));
        shown.truncate(10);
        shown.sort_by(|a, b| a.position.total_cmp(&b.position));
        println!("  (the 10 least stable positions; every position in stability_map.csv)");
    }
    for p in shown {
        println!(
            "  {:>10.3}  {:>+16.5}  {:>14.4}  {:>13.5}  {:>26}",
            p.position,
            p.least.growth_rate(),
            p.least.frequency_hz(),
            p.least.damping_ratio(),
            share_words(p)
        );
    }
    let w = analysis::worst(pts);
    let unstable = pts
        .iter()
        .filter(|p| p.spectrum.verdict() == maglev_core::stability::Verdict::Unstable)
        .count();
    println!(
        "worst position: x = {:.3} m (growth rate {:+.5} 1/s at {:.4} Hz, damping ratio {:.5}; vehicle / guideway / electrical {})",
        w.position,
        w.least.growth_rate(),
        w.least.frequency_hz(),
        w.least.damping_ratio(),
        share_words(w)
    );
    println!(
        "verdict: {} ({unstable} of {} positions unstable)",
        analysis::verdict(pts).as_str().to_uppercase(),
        pts.len()
    );
}
