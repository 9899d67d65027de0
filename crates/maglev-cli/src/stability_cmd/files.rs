//! The output folder of `maglev stability`: `stability.json` (the `--json` object), and
//!
//! - one position: `eigenvalues.csv` (every eigenvalue, least stable first);
//! - a range of positions: `stability_map.csv` (the least stable eigenvalue at each position
//!   and its participation) and the figures `stability_map_damping` and `stability_map_growth`
//!   (least damping ratio and growth rate against position, the supports marked, the worst
//!   position ringed);
//! - `--vary`: `root_locus.csv` (the least stable eigenvalue per value, at the worst position),
//!   `root_locus_branches.csv` and the figure `root_locus` (the branches of the least stable
//!   eigenvalues in the complex plane, growth rate against frequency), and for a numeric key
//!   `root_locus_growth` (the least growth rate against the key).

use super::analysis::{self, Analysis, Point};
use crate::output::{write_json, write_table, Staging};
use crate::plots::{render_png, render_svg, Highlight, Mark, Plot, Series};
use crate::sweep::csv_line;
use anyhow::{Context, Result};
use maglev_core::stability::Mode;
use std::path::Path;

/// Branches of the root locus drawn: the least stable eigenvalues at the first value.
pub const BRANCHES: usize = 8;

/// Grey of the support marks.
const SUPPORT_GREY: (u8, u8, u8) = (120, 120, 120);
/// Red of the stability boundary and the worst point.
const BOUNDARY_RED: (u8, u8, u8) = (200, 30, 30);

/// Columns of `stability_map.csv` and `eigenvalues.csv`.
pub const MAP_COLUMNS: [&str; 7] = [
    "position",
    "growth_rate",
    "frequency_hz",
    "damping_ratio",
    "vehicle",
    "guideway",
    "electrical",
];

/// Write the folder's files; returns their names.
pub fn write(staging: &Staging, a: &Analysis) -> Result<Vec<String>> {
    let dir = staging.path("");
    let mut names = vec!["stability.json".to_string()];
    let json = match &a.vary {
        None => super::positions_json(&a.points[0]),
        Some(_) => super::locus_json(a),
    };
    write_json(&dir.join("stability.json"), &json)?;
    match &a.vary {
        None if a.points[0].len() == 1 => {
            let p = &a.points[0][0];
            let data: Vec<f64> = p
                .spectrum
                .modes
                .iter()
                .flat_map(|m| [m.growth_rate(), m.frequency_hz(), m.damping_ratio()])
                .collect();
            write_table(
                &dir.join("eigenvalues.csv"),
                &["growth_rate", "frequency_hz", "damping_ratio"],
                &data,
            )?;
            names.push("eigenvalues.csv".into());
        }
        None => {
            let pts = &a.points[0];
            let data: Vec<f64> = pts.iter().flat_map(map_row).collect();
            write_table(&dir.join("stability_map.csv"), &MAP_COLUMNS, &data)?;
            names.push("stability_map.csv".into());
            for (name, plot) in map_plots(pts, &a.supports) {
                names.extend(figure(&dir, name, &plot));
            }
        }
        Some(v) => {
            write_locus_tables(&dir, a)?;
            names.push("root_locus.csv".into());
            names.push("root_locus_branches.csv".into());
            names.extend(figure(&dir, "root_locus", &locus_plot(a)));
            let numeric: Option<Vec<f64>> = v.values.iter().map(|x| x.number).collect();
            if let Some(xs) = numeric {
                let pts: Vec<(f64, f64)> = xs
                    .iter()
                    .zip(&a.points)
                    .map(|(&x, p)| (x, analysis::worst(p).least.growth_rate()))
                    .collect();
                let plot = Plot {
                    title: format!("Least stable eigenvalue against {}", v.key),
                    x_label: v.key.clone(),
                    y_label: "growth rate (1/s)".into(),
                    series: vec![
                        Series {
                            label: "least stable eigenvalue".into(),
                            points: pts,
                            markers: true,
                            ..Series::default()
                        },
                        boundary(&xs),
                    ],
                    ..Plot::default()
                };
                names.extend(figure(&dir, "root_locus_growth", &plot));
            }
        }
    }
    Ok(names)
}

/// One row of `stability_map.csv`.
fn map_row(p: &Point) -> [f64; 7] {
    [
        p.position,
        p.least.growth_rate(),
        p.least.frequency_hz(),
        p.least.damping_ratio(),
        p.share.vehicle,
        p.share.guideway,
        p.share.electrical,
    ]
}

/// The dashed line at zero over the x values `xs`.
fn boundary(xs: &[f64]) -> Series {
    let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Series {
        label: "stability boundary".into(),
        points: vec![(lo, 0.0), (hi, 0.0)],
        reference: true,
        color: Some(BOUNDARY_RED),
        ..Series::default()
    }
}

/// The two map figures.
fn map_plots(pts: &[Point], supports: &[f64]) -> Vec<(&'static str, Plot)> {
    let w = analysis::worst(pts);
    let xs: Vec<f64> = pts.iter().map(|p| p.position).collect();
    let (lo, hi) = (xs[0], xs[xs.len() - 1]);
    let marks: Vec<Mark> = supports
        .iter()
        .filter(|&&s| s >= lo && s <= hi)
        .map(|&s| Mark {
            x: s,
            label: "support".into(),
            kind: "support".into(),
            color: SUPPORT_GREY,
        })
        .collect();
    let plot = |title: &str, y_label: &str, f: fn(&Mode) -> f64| Plot {
        title: title.into(),
        x_label: "position of the reference point (m)".into(),
        y_label: y_label.into(),
        series: vec![
            Series {
                label: "least stable eigenvalue".into(),
                points: pts.iter().map(|p| (p.position, f(&p.least))).collect(),
                markers: pts.len() <= 60,
                ..Series::default()
            },
            boundary(&xs),
        ],
        marks: marks.clone(),
        highlight: Some(Highlight {
            point: (w.position, f(&w.least)),
            label: format!("worst: x = {:.3} m, {:.4} Hz", w.position, w.least.frequency_hz()),
        }),
        ..Plot::default()
    };
    vec![
        (
            "stability_map_damping",
            plot(
                "Least damping ratio at rest against position",
                "damping ratio (-)",
                Mode::damping_ratio,
            ),
        ),
        (
            "stability_map_growth",
            plot(
                "Largest growth rate at rest against position",
                "growth rate (1/s)",
                Mode::growth_rate,
            ),
        ),
    ]
}

/// The branches of the root locus: the [`BRANCHES`] least stable eigenvalues at the first
/// value, each followed to the nearest eigenvalue (in the complex plane, each used once) at
/// the next value; at each value's worst position.
pub fn branches(a: &Analysis) -> Vec<Vec<Mode>> {
    let spectra: Vec<&[Mode]> = a
        .points
        .iter()
        .map(|p| analysis::worst(p).spectrum.modes.as_slice())
        .collect();
    let mut out: Vec<Vec<Mode>> = spectra[0].iter().take(BRANCHES).map(|m| vec![*m]).collect();
    for modes in &spectra[1..] {
        let mut used = vec![false; modes.len()];
        // Pairs by distance, nearest first.
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (b, br) in out.iter().enumerate() {
            let last = br[br.len() - 1].value;
            for (k, m) in modes.iter().enumerate() {
                pairs.push(((m.value - last).norm(), b, k));
            }
        }
        pairs.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut next: Vec<Option<Mode>> = vec![None; out.len()];
        for (_, b, k) in pairs {
            if next[b].is_none() && !used[k] {
                next[b] = Some(modes[k]);
                used[k] = true;
            }
        }
        for (br, m) in out.iter_mut().zip(next) {
            if let Some(m) = m {
                br.push(m);
            }
        }
    }
    out
}

/// The root-locus figure: growth rate (x) against frequency (y), one line per branch.
fn locus_plot(a: &Analysis) -> Plot {
    let v = a.vary.as_ref().expect("a root locus");
    let br = branches(a);
    let mut series: Vec<Series> = br
        .iter()
        .enumerate()
        .map(|(i, b)| Series {
            label: format!("branch {}", i + 1),
            points: b.iter().map(|m| (m.growth_rate(), m.frequency_hz())).collect(),
            markers: true,
            ..Series::default()
        })
        .collect();
    let fmax = br
        .iter()
        .flatten()
        .map(Mode::frequency_hz)
        .fold(0.0, f64::max)
        .max(1.0);
    series.push(Series {
        label: "stability boundary".into(),
        points: vec![(0.0, 0.0), (0.0, fmax)],
        reference: true,
        color: Some(BOUNDARY_RED),
        ..Series::default()
    });
    let first = &v.values[0].text;
    let last = &v.values[v.values.len() - 1].text;
    Plot {
        title: format!("Root locus: {} from {first} to {last}", v.key),
        x_label: "growth rate (1/s)".into(),
        y_label: "frequency (Hz)".into(),
        series,
        ..Plot::default()
    }
}

/// `root_locus.csv` and `root_locus_branches.csv`.
fn write_locus_tables(dir: &Path, a: &Analysis) -> Result<()> {
    let v = a.vary.as_ref().expect("a root locus");
    let mut text = String::new();
    let header = [v.key.as_str()]
        .into_iter()
        .chain(MAP_COLUMNS)
        .collect::<Vec<_>>();
    text.push_str(&csv_line(header));
    for (value, pts) in v.values.iter().zip(&a.points) {
        let row = map_row(analysis::worst(pts)).map(|x| format!("{x}"));
        text.push_str(&csv_line(
            [value.text.as_str()]
                .into_iter()
                .chain(row.iter().map(String::as_str)),
        ));
    }
    let path = dir.join("root_locus.csv");
    std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    let mut text = csv_line([
        v.key.as_str(),
        "branch",
        "growth_rate",
        "frequency_hz",
        "damping_ratio",
    ]);
    for (b, branch) in branches(a).iter().enumerate() {
        for (value, m) in v.values.iter().zip(branch) {
            let cells = [
                value.text.clone(),
                (b + 1).to_string(),
                format!("{}", m.growth_rate()),
                format!("{}", m.frequency_hz()),
                format!("{}", m.damping_ratio()),
            ];
            text.push_str(&csv_line(cells.iter().map(String::as_str)));
        }
    }
    let path = dir.join("root_locus_branches.csv");
    std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))
}

/// Draw `plot` as `<name>.svg` and `<name>.png` into `dir`; the names written (a figure that
/// cannot be drawn is a warning, not a failure).
fn figure(dir: &Path, name: &str, plot: &Plot) -> Vec<String> {
    let mut out = Vec::new();
    match render_svg(plot).and_then(|s| {
        std::fs::write(dir.join(format!("{name}.svg")), s)
            .map_err(|e| format!("cannot write {name}.svg: {e}"))
    }) {
        Ok(()) => out.push(format!("{name}.svg")),
        Err(e) => eprintln!("warning: figure {name} not drawn: {e}"),
    }
    match render_png(plot).and_then(|b| {
        std::fs::write(dir.join(format!("{name}.png")), b)
            .map_err(|e| format!("cannot write {name}.png: {e}"))
    }) {
        Ok(()) => out.push(format!("{name}.png")),
        Err(e) => eprintln!("warning: {name}.png not written: {e}"),
    }
    out
}
