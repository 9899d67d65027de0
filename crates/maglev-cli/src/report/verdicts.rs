//! The ride-quality verdicts of `report.html`: the worst car's (or the vehicle's) criteria, and
//! a train's cars side by side.

use super::{esc, ratio_text, verdict, SPERLING_MAGLEV_TARGET};
use crate::ride::{window_name, Criterion, RunRide, NO_UTACV, SPERLING_CONVENTION};
use maglev_core::model::{Channel, Quantity};
use maglev_core::ride::RideAssessment;
use std::fmt::Write as _;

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

pub(super) fn verdicts(h: &mut String, ride: &RunRide, criteria: &[Criterion]) {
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
