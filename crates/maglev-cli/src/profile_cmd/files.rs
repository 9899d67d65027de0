//! The files of the surface: `profile.csv`, `profile_psd.csv` and the figures `profile` (elevation
//! against position, both rails, the supports marked) and `profile_psd` (realised PSD of the
//! random part per rail against the target, log-log), drawn with the run figures' code.

use super::surface::{RandomStats, SurfaceView};
use crate::output::write_table;
use crate::plots::{render_png, render_svg, Mark, Plot, Series};
use anyhow::Result;
use std::path::Path;

/// Grey of the support marks.
const SUPPORT_GREY: (u8, u8, u8) = (120, 120, 120);
/// Colour of the target spectrum.
const TARGET_RED: (u8, u8, u8) = (200, 30, 30);
/// Points of the target curve.
const TARGET_POINTS: usize = 200;

/// Columns of `profile.csv`.
pub const PROFILE_COLUMNS: [&str; 5] = ["position", "left", "right", "slope_left", "slope_right"];
/// Columns of `profile_psd.csv`.
pub const PSD_COLUMNS: [&str; 4] = [
    "wavenumber_rad_per_m",
    "psd_left_m2_per_rad_per_m",
    "psd_right_m2_per_rad_per_m",
    "target_psd_m2_per_rad_per_m",
];

/// A figure drawn: its SVG text, and whether its PNG was written.
pub struct Figure {
    /// File stem.
    pub name: &'static str,
    /// What it shows.
    pub caption: String,
    /// SVG text, or why it is missing.
    pub svg: Result<String, String>,
    /// PNG written, or why not.
    pub png: Result<(), String>,
}

/// Writes `profile.csv` into `dir`.
pub fn write_profile_csv(dir: &Path, view: &SurfaceView) -> Result<()> {
    let [l, r] = view.samples();
    let data: Vec<f64> = (0..l.x.len())
        .flat_map(|i| [l.x[i], l.elevation[i], r.elevation[i], l.slope[i], r.slope[i]])
        .collect();
    write_table(&dir.join("profile.csv"), &PROFILE_COLUMNS, &data)
}

/// Writes `profile_psd.csv` into `dir`: every bin of the realised PSDs with the target there.
pub fn write_psd_csv(dir: &Path, r: &RandomStats) -> Result<()> {
    let [l, rt] = &r.psd;
    let data: Vec<f64> = (0..l.wavenumber_rad_per_m.len())
        .flat_map(|i| {
            let w = l.wavenumber_rad_per_m[i];
            [
                w,
                l.psd_m2_per_rad_per_m[i],
                rt.psd_m2_per_rad_per_m[i],
                r.irregularity.target_psd(w),
            ]
        })
        .collect();
    write_table(&dir.join("profile_psd.csv"), &PSD_COLUMNS, &data)
}

/// The elevation figure: both rails (one line when they are the same), in mm.
pub fn profile_plot(view: &SurfaceView) -> Plot {
    let [l, r] = view.samples();
    let mm = |s: &maglev_core::guideway::profile::ProfileSamples| -> Vec<(f64, f64)> {
        s.x.iter()
            .zip(&s.elevation)
            .map(|(&x, &e)| (x, e * 1e3))
            .collect()
    };
    let series = if l.elevation == r.elevation {
        vec![data("both rails", mm(&l))]
    } else {
        vec![data("left rail", mm(&l)), data("right rail", mm(&r))]
    };
    let marks = view
        .supports
        .iter()
        .enumerate()
        .map(|(k, &x)| Mark {
            x,
            label: k.to_string(),
            kind: format!(
                "supports 0 to {} (the first and last: guideway ends)",
                view.supports.len() - 1
            ),
            color: SUPPORT_GREY,
        })
        .collect();
    let title = if view.is_flat() {
        "Levitation surface: flat".to_string()
    } else {
        "Levitation surface profile".to_string()
    };
    Plot {
        title,
        x_label: "position along the route (m)".into(),
        y_label: "elevation, positive upward (mm)".into(),
        series,
        marks,
        x_range: Some(view.range),
        ..Plot::default()
    }
}

/// The PSD figure: realised per rail (bins above zero inside the shown range) and the target
/// over the band, log-log.
pub fn psd_plot(r: &RandomStats, spacing: f64) -> Plot {
    let (lo, hi) = r.irregularity.band();
    let nyquist = std::f64::consts::PI / spacing;
    let (x0, x1) = (lo / 2.0, (hi * 2.0).min(nyquist));
    let realised = |p: &maglev_core::guideway::profile::SpatialPsd| -> Vec<(f64, f64)> {
        p.wavenumber_rad_per_m
            .iter()
            .zip(&p.psd_m2_per_rad_per_m)
            .filter(|(&w, &s)| w >= x0 && w <= x1 && w > 0.0 && s > 0.0)
            .map(|(&w, &s)| (w, s))
            .collect()
    };
    let mut series = vec![data("left rail, realised", realised(&r.psd[0]))];
    if r.psd[0] != r.psd[1] {
        series.push(data("right rail, realised", realised(&r.psd[1])));
    }
    let target: Vec<(f64, f64)> = (0..TARGET_POINTS)
        .map(|i| {
            let w = lo * (hi / lo).powf(i as f64 / (TARGET_POINTS - 1) as f64);
            (w, r.irregularity.target_psd(w.clamp(lo, hi)))
        })
        .collect();
    let peak = target.iter().map(|p| p.1).fold(0.0, f64::max);
    let least = target.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    series.push(Series {
        label: format!(
            "target: {} x scale^2, band {lo:.3} to {hi:.3} rad/m",
            r.irregularity.spectrum.name()
        ),
        points: target,
        reference: true,
        color: Some(TARGET_RED),
        ..Series::default()
    });
    Plot {
        title: "PSD of the random irregularity".into(),
        x_label: "wavenumber (rad/m)".into(),
        y_label: "one-sided PSD (m2/(rad/m))".into(),
        series,
        log_log: true,
        x_range: Some((x0, x1)),
        // Three decades below the target's least value: the leakage beyond the band is not shown.
        y_range: (least > 0.0 && peak.is_finite()).then_some((least * 1e-3, peak * 10.0)),
        ..Plot::default()
    }
}

fn data(label: &str, points: Vec<(f64, f64)>) -> Series {
    Series {
        label: label.into(),
        points,
        ..Series::default()
    }
}

/// Draws `plot` as `<dir>/<name>.svg` and `.png`; a failure is reported in the result.
pub fn draw(dir: &Path, name: &'static str, caption: String, plot: &Plot) -> Figure {
    let svg = render_svg(plot).and_then(|s| {
        std::fs::write(dir.join(format!("{name}.svg")), &s)
            .map_err(|e| format!("cannot write {name}.svg: {e}"))?;
        Ok(s)
    });
    let png = render_png(plot).and_then(|b| {
        std::fs::write(dir.join(format!("{name}.png")), b)
            .map_err(|e| format!("cannot write {name}.png: {e}"))
    });
    Figure {
        name,
        caption,
        svg,
        png,
    }
}

/// The surface figures of `view` into `dir`: the profile, and the PSD when there is a random
/// part; the random statistics (or why they are missing) with them.
pub fn draw_all(dir: &Path, view: &SurfaceView) -> (Vec<Figure>, Option<Result<RandomStats, String>>) {
    let mut figs = vec![draw(
        dir,
        "profile",
        "Elevation of the levitation surface against route position, both rails, with the supports (numbered from 0) and the guideway ends.".into(),
        &profile_plot(view),
    )];
    let random = view.random();
    if let Some(Ok(r)) = &random {
        figs.push(draw(
            dir,
            "profile_psd",
            "Realised one-sided PSD of the random irregularity per rail (Welch, Hann, 50 % overlap) against the target spectrum over its band.".into(),
            &psd_plot(r, view.spacing),
        ));
    }
    (figs, random)
}
