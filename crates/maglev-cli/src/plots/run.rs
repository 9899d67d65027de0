//! The figures of a run record, found by the quantity each channel measures: air gaps grouped
//! by bogie and side, body acceleration with the 0.05 g lines, mid-span deflections, the PSD of
//! the body acceleration with the limit curves, and the vehicle position.

use super::plot::{palette, Plot, Series};
use crate::ride::Criterion;
use maglev_core::model::Quantity;
use maglev_core::ride::RideAssessment;
use maglev_core::scenario::Scenario;
use maglev_core::simulation::Record;
use maglev_core::vehicle::Vehicle;

/// Colour of the 0.05 g limit lines.
const LIMIT_RED: (u8, u8, u8) = (214, 39, 40);

/// Grey of supports and the nominal gap.
const GREY: (u8, u8, u8) = (110, 110, 110);

/// Numbered channels beyond this many share one legend entry.
const MAX_NUMBERED_LEGEND: usize = 10;

/// With more spans than this, the deflection figure is the envelope of the mid-span
/// deflections against the span's position, not one line a span,
/// and the report's span table summarises. Above the 60 spans of the shipped `odu_route`,
/// whose figures and report stay as they were.
pub const MANY_SPANS: usize = 100;

/// Caption of the deflection figure of a route of more than [`MANY_SPANS`] spans.
pub const ENVELOPE_CAPTION: &str =
    "Envelope of the mid-span deflections: the largest and smallest deflection of each span over the run against the position of its middle, positive downward (one line a span would not read).";

/// Stems and captions of the figures, in report order.
pub const FIGURES: [(&str, &str); 5] = [
    (
        "fig11_gaps",
        "Air gap of every magnet against time, coloured by bogie, solid left and dashed right, with the nominal gap (paper Fig. 11).",
    ),
    (
        "fig12_body_accel",
        "Body vertical acceleration (gravity removed) with the +-0.05 g lines (paper Fig. 12).",
    ),
    (
        "fig13_deflection",
        "Mid-span deflection of every span against time, positive downward (paper Fig. 13).",
    ),
    (
        "fig14_psd",
        "One-sided Welch PSD of the body vertical acceleration over the ISO 2631-1 band with every limit curve loaded (paper Fig. 14).",
    ),
    ("position", "Position of the vehicle's reference point on the guideway against time, with the supports."),
];

/// The figures of a vehicle with voltage-driven coils, after [`FIGURES`] (only then).
pub const COIL_FIGURES: [(&str, &str); 2] = [
    ("currents", "Coil current of every magnet against time."),
    (
        "voltages",
        "Supply voltage of every magnet's coil against time (mean over each time step), with the supply limits.",
    ),
];

/// Side of a magnet from its lateral offset (positive left).
fn side(y: f64) -> &'static str {
    if y > 0.0 {
        "left"
    } else if y < 0.0 {
        "right"
    } else {
        "centre"
    }
}

/// A train's air-gap lines: one per magnet (mm), coloured by car, one legend entry per car;
/// then the nominal gap.
fn train_gap_series(rec: &Record, time: &[f64], t: &maglev_core::vehicle::Train) -> Option<Vec<Series>> {
    let mut out = Vec::new();
    for (c, car) in t.cars.iter().enumerate() {
        let (j0, n) = (t.first_magnet(c), car.vehicle.magnets.len());
        for l in 0..n {
            let g = rec.column_of(Quantity::Gap, j0 + l)?;
            out.push(Series {
                label: if l == 0 {
                    format!("car {}: magnets 1 to {n}", c + 1)
                } else {
                    String::new()
                },
                points: time.iter().zip(&g).map(|(&t, &g)| (t, g * 1e3)).collect(),
                color: Some(palette(c)),
                ..Series::default()
            });
        }
    }
    let g0 = t.cars[0].levitation.nominal_gap * 1e3;
    if let (Some(&t0), Some(&t1)) = (time.first(), time.last()) {
        out.push(Series::reference(
            format!("nominal gap {g0:.2} mm"),
            vec![(t0, g0), (t1, g0)],
            Some(GREY),
        ));
    }
    Some(out)
}

/// The air-gap lines: one per magnet (mm), coloured by bogie, solid on the left and dashed
/// on the right, one legend entry per bogie and side naming its magnets; then the nominal
/// gap.
fn gap_series(rec: &Record, time: &[f64], scenario: &Scenario) -> Option<Vec<Series>> {
    if let Vehicle::Train(t) = &scenario.vehicle {
        return train_gap_series(rec, time, t);
    }
    let Vehicle::Maglev(v, lev) = &scenario.vehicle else {
        return None;
    };
    let columns: Vec<Vec<f64>> = (0..v.magnets.len())
        .map(|j| rec.column_of(Quantity::Gap, j))
        .collect::<Option<_>>()?;
    let front_rear = v.bogies.len() == 2 && v.bogies[0].position != v.bogies[1].position;
    let bogie_name = |b: usize| {
        let mut s = format!("bogie {}", b + 1);
        if front_rear {
            let front = v.bogies[b].position > v.bogies[1 - b].position;
            s.push_str(if front { " (front)" } else { " (rear)" });
        }
        s
    };
    let mut groups: Vec<(usize, &'static str, Vec<usize>)> = Vec::new();
    for (j, m) in v.magnets.iter().enumerate() {
        let key = (m.bogie, side(m.y));
        match groups.iter_mut().find(|g| (g.0, g.1) == key) {
            Some(g) => g.2.push(j),
            None => groups.push((key.0, key.1, vec![j])),
        }
    }
    let order = |s: &str| ["left", "right", "centre"].iter().position(|x| *x == s);
    groups.sort_by_key(|g| (g.0, order(g.1)));
    let mut out = Vec::new();
    for (bogie, side, magnets) in &groups {
        let (r, g, b) = palette(*bogie);
        let names: Vec<String> = magnets.iter().map(|j| (j + 1).to_string()).collect();
        let word = if magnets.len() == 1 { "magnet" } else { "magnets" };
        for (i, &j) in magnets.iter().enumerate() {
            out.push(Series {
                label: if i == 0 {
                    format!("{} {side}: {word} {}", bogie_name(*bogie), names.join(", "))
                } else {
                    String::new()
                },
                points: time
                    .iter()
                    .zip(&columns[j])
                    .map(|(&t, &g)| (t, g * 1e3))
                    .collect(),
                color: Some((r, g, b)),
                dashed: *side == "right",
                ..Series::default()
            });
        }
    }
    let (t0, t1) = (time.first().copied()?, time.last().copied()?);
    let g0 = lev.nominal_gap * 1e3;
    out.push(Series::reference(
        format!("nominal gap {g0:.2} mm"),
        vec![(t0, g0), (t1, g0)],
        Some(GREY),
    ));
    Some(out)
}

/// The y range of the PSD: from a little above the highest value in the band (body or
/// limit curve) down to five decades below the decade of the body's peak (lower values add
/// nothing to any ride figure), or to the lowest body value in the band if that is higher;
/// always including the limit curves.
fn psd_range(body: &[(f64, f64)], curves: &[&[(f64, f64)]], band: (f64, f64)) -> Option<(f64, f64)> {
    let in_band = |p: &&(f64, f64)| p.0 >= band.0 && p.0 <= band.1 && p.1 > 0.0 && p.1.is_finite();
    let data: Vec<f64> = body.iter().filter(in_band).map(|p| p.1).collect();
    let limits: Vec<f64> = curves
        .iter()
        .filter(|c| c.first().is_some_and(|f| f.0 <= band.1) && c.last().is_some_and(|l| l.0 >= band.0))
        .flat_map(|c| c.iter().map(|p| p.1))
        .filter(|v| *v > 0.0 && v.is_finite())
        .collect();
    let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let top = max(&data).max(max(&limits));
    if !top.is_finite() {
        return None;
    }
    let hi = 10f64.powf((top.log10() + 0.15).ceil());
    let mut lo = hi / 1e6;
    if !data.is_empty() {
        lo = 10f64
            .powf(max(&data).log10().floor() - 5.0)
            .max(10f64.powf((min(&data).log10() - 0.1).floor()));
    }
    if min(&limits).is_finite() {
        lo = lo.min(10f64.powf((min(&limits).log10() - 0.15).floor()));
    }
    Some((lo, hi))
}

/// The figures of a run record. `ride` is the body-acceleration assessment (if any),
/// `why_no_ride` the reason when there is none; the scenario gives the supports, the
/// magnets' bogies and sides and the nominal gap.
pub fn run_plots(
    rec: &Record,
    ride: Option<&RideAssessment>,
    why_no_ride: &str,
    criteria: &[Criterion],
    scenario: &Scenario,
) -> Vec<(&'static str, Result<Plot, String>)> {
    let supports = crate::report::support_positions(scenario);
    let time = rec.column_of(Quantity::Time, 0).unwrap_or_default();
    let xy = |ys: &[f64], scale: f64| -> Vec<(f64, f64)> {
        time.iter().zip(ys).map(|(&t, &y)| (t, y * scale)).collect()
    };
    let (t0, t1) = (
        time.first().copied().unwrap_or(0.0),
        time.last().copied().unwrap_or(0.0),
    );
    let time_axis = format!("time ({})", Quantity::Time.unit());
    // One line per item 1, 2, ... of `quantity` (mm), labelled `<word> <j>`, or one entry for
    // them all when there are many.
    let numbered = |quantity: Quantity, title: &str, y_label: &str, word: &str, missing: &str| {
        let lines = numbered_lines(rec, &time, quantity, word, 1e3);
        if lines.is_empty() {
            return Err(missing.to_string());
        }
        Ok(Plot {
            title: title.into(),
            x_label: time_axis.clone(),
            y_label: y_label.into(),
            series: lines,
            ..Plot::default()
        })
    };

    let gaps = match gap_series(rec, &time, scenario) {
        Some(series) => Ok(Plot {
            title: "Air gaps".into(),
            x_label: time_axis.clone(),
            y_label: "air gap (mm)".into(),
            series,
            ..Plot::default()
        }),
        None => numbered(
            Quantity::Gap,
            "Air gaps",
            "air gap (mm)",
            "magnet",
            "no magnets in this vehicle (no gap_<j> channels)",
        ),
    };

    // One line per car body (a train's cars each by name).
    let bodies: Vec<(String, Vec<f64>)> = (0..)
        .map_while(|c| {
            let ch = rec
                .channels
                .iter()
                .position(|ch| ch.quantity == Quantity::BodyAccel && ch.index == c)?;
            let name = match rec.channels[ch].car {
                Some(k) => format!("car {}", k + 1),
                None => "body".to_string(),
            };
            Some((name, rec.column_of(Quantity::BodyAccel, c)?))
        })
        .collect();
    let accel = match bodies.is_empty() {
        true => Err("no car body in this vehicle (no body_accel channel)".to_string()),
        false => {
            let limit = maglev_core::paper::ACCEL_LIMIT;
            let mut series: Vec<Series> = bodies
                .iter()
                .enumerate()
                .map(|(c, (name, a))| {
                    let mut s = Series::data(name.clone(), xy(a, 1.0));
                    if bodies.len() > 1 {
                        s.color = Some(palette(c));
                    }
                    s
                })
                .collect();
            series.extend([
                Series::reference(
                    format!("+-0.05 g = +-{limit:.4} m/s2"),
                    vec![(t0, limit), (t1, limit)],
                    Some(LIMIT_RED),
                ),
                Series::reference("", vec![(t0, -limit), (t1, -limit)], Some(LIMIT_RED)),
            ]);
            Ok(Plot {
                title: "Body vertical acceleration".into(),
                x_label: time_axis.clone(),
                y_label: format!("acceleration ({})", Quantity::BodyAccel.unit()),
                series,
                ..Plot::default()
            })
        }
    };

    let spans = rec
        .channels
        .iter()
        .filter(|c| c.quantity == Quantity::MidspanDeflection)
        .count();
    let deflection = if spans > MANY_SPANS {
        Ok(deflection_envelope(rec, &supports))
    } else {
        numbered(
            Quantity::MidspanDeflection,
            "Mid-span deflections",
            "deflection, positive downward (mm)",
            "span",
            "no deflection_mid_<k> channels",
        )
    };

    let psd = match ride {
        None => Err(why_no_ride.to_string()),
        Some(a) => {
            let body: Vec<(f64, f64)> = a
                .psd_g2
                .frequency_hz
                .iter()
                .zip(&a.psd_g2.density)
                .filter(|(f, g)| **f > 0.0 && **g > 0.0)
                .map(|(&f, &g)| (f, g))
                .collect();
            let band = a.iso_band_hz;
            let curves: Vec<&[(f64, f64)]> = criteria.iter().map(|c| c.curve.vertices()).collect();
            let y_range = psd_range(&body, &curves, band);
            let mut series = vec![Series::data("body acceleration", body)];
            series.extend(
                criteria
                    .iter()
                    .map(|c| Series::reference(c.curve.name(), c.curve.vertices().to_vec(), None)),
            );
            Ok(Plot {
                title: format!(
                    "PSD of body vertical acceleration, ISO 2631-1 band {}-{} Hz",
                    band.0, band.1
                ),
                x_label: "frequency (Hz)".into(),
                y_label: "PSD (g2/Hz)".into(),
                series,
                log_log: true,
                x_range: Some(band),
                y_range,
                ..Plot::default()
            })
        }
    };

    let position = match rec.column_of(Quantity::Position, 0) {
        None => Err("no position channel".to_string()),
        Some(p) => {
            let mut series = vec![Series::data("vehicle reference point", xy(&p, 1.0))];
            // A line a support, up to MANY_SPANS spans (beyond, they would fill the figure).
            let drawn = if spans > MANY_SPANS {
                &[][..]
            } else {
                &supports[..]
            };
            series.extend(drawn.iter().enumerate().map(|(i, &x)| {
                let label = if i == 0 { "supports" } else { "" };
                Series::reference(label, vec![(t0, x), (t1, x)], Some(GREY))
            }));
            Ok(Plot {
                title: "Vehicle position on the guideway".into(),
                x_label: time_axis.clone(),
                y_label: format!("position ({})", Quantity::Position.unit()),
                series,
                ..Plot::default()
            })
        }
    };
    let mut plots = vec![
        (FIGURES[0].0, gaps),
        (FIGURES[1].0, accel),
        (FIGURES[2].0, deflection),
        (FIGURES[3].0, psd),
        (FIGURES[4].0, position),
    ];
    if rec.find(Quantity::Voltage, 0).is_some() {
        plots.extend(coil_plots(rec, &time, scenario));
    }
    plots
}

/// One line per item 1, 2, ... of `quantity` against time, scaled by `scale`, labelled
/// `<word> <j>`, or one legend entry for them all when there are many.
fn numbered_lines(rec: &Record, time: &[f64], quantity: Quantity, word: &str, scale: f64) -> Vec<Series> {
    let cols: Vec<Vec<f64>> = (0..).map_while(|i| rec.column_of(quantity, i)).collect();
    let n = cols.len();
    cols.iter()
        .enumerate()
        .map(|(i, c)| {
            let label = match (n > MAX_NUMBERED_LEGEND, i) {
                (false, _) => format!("{word} {}", i + 1),
                (true, 0) => format!("{word}s 1 to {n}, one line each"),
                (true, _) => String::new(),
            };
            Series::data(label, time.iter().zip(c).map(|(&t, &y)| (t, y * scale)).collect())
        })
        .collect()
}

/// The coil currents (A) and supply voltages (V) of every magnet against time, the voltages
/// with the supply limits of the vehicle's levitation.
fn coil_plots(rec: &Record, time: &[f64], scenario: &Scenario) -> Vec<(&'static str, Result<Plot, String>)> {
    let lines = |quantity| numbered_lines(rec, time, quantity, "magnet", 1.0);
    let time_axis = format!("time ({})", Quantity::Time.unit());
    let currents = Plot {
        title: "Coil currents".into(),
        x_label: time_axis.clone(),
        y_label: format!("current ({})", Quantity::Current.unit()),
        series: lines(Quantity::Current),
        ..Plot::default()
    };
    let mut series = lines(Quantity::Voltage);
    if let (Vehicle::Maglev(_, lev), Some(&t0), Some(&t1)) = (&scenario.vehicle, time.first(), time.last()) {
        let v = lev.coil.max_voltage;
        series.push(Series::reference(
            format!("supply limits +-{v} V"),
            vec![(t0, v), (t1, v)],
            Some(LIMIT_RED),
        ));
        series.push(Series::reference("", vec![(t0, -v), (t1, -v)], Some(LIMIT_RED)));
    }
    let voltages = Plot {
        title: "Coil supply voltages".into(),
        x_label: time_axis,
        y_label: format!("voltage ({})", Quantity::Voltage.unit()),
        series,
        ..Plot::default()
    };
    vec![
        (COIL_FIGURES[0].0, Ok(currents)),
        (COIL_FIGURES[1].0, Ok(voltages)),
    ]
}

/// The largest and smallest mid-span deflection of each span over the record (mm, positive
/// downward) against the position of the span's middle (m): two lines, whatever the spans.
fn deflection_envelope(rec: &Record, supports: &[f64]) -> Plot {
    let (mut hi, mut lo) = (Vec::new(), Vec::new());
    for (k, w) in supports.windows(2).enumerate() {
        let Some(c) = rec.column_of(Quantity::MidspanDeflection, k) else {
            break;
        };
        let x = 0.5 * (w[0] + w[1]);
        hi.push((x, 1e3 * c.iter().copied().fold(f64::NEG_INFINITY, f64::max)));
        lo.push((x, 1e3 * c.iter().copied().fold(f64::INFINITY, f64::min)));
    }
    Plot {
        title: format!("Mid-span deflection envelope, {} spans", hi.len()),
        x_label: format!("position of the mid-span ({})", Quantity::Position.unit()),
        y_label: "deflection, positive downward (mm)".into(),
        series: vec![
            Series::data("largest over the run", hi),
            Series::data("smallest over the run", lo),
        ],
        ..Plot::default()
    }
}
