//! What a run of a scenario will hold in memory and write, estimated from the scenario alone:
//! before the model is built, so that a run too large for the machine is refused before any of
//! it is allocated.
//!
//! The model: the dense finite-element matrices and mode tables of each *distinct* beam
//! (identical simply supported spans share one, see [`crate::guideway::Structure`]), the dense
//! eigenproblem that builds the largest of them, and per structure, span and channel the
//! solver's and the recorder's small vectors. The series: `rows x columns` values, each written
//! as CSV in about as many characters as its typical shortest round-trip decimal (mid-span
//! deflections of a span at rest are written `0`), and as Parquet in about 10 bytes (a column
//! at rest compresses to almost nothing). A span is taken to move from the time the first load
//! point reaches it until it has come to rest after the last one left: a decay from a tenth of
//! the static deflection under the whole vehicle at mid-span down to
//! [`super::REST_DEFLECTION`], at the first mode's damping rate `zeta omega_1` (never, with no
//! damping). The figures are calibrated on the shipped scenarios (`tests` below and the CLI's
//! resource tests give the tolerances).

use super::signals::{catalog, Quantity};
use super::REST_DEFLECTION;
use crate::guideway::{BeamLayout, GuidewaySpec};
use crate::scenario::Scenario;
use crate::vehicle::{Vehicle, G};

/// Bytes of one `f64`.
const F64: f64 = 8.0;

/// Dense `nf x nf` matrices alive at once while a beam's modes are computed (stiffness, mass,
/// their Cholesky factors, the inverse factor, the symmetric eigenproblem with its vectors, and
/// the temporaries of the products): the peak of building a beam is this many matrices.
const BUILD_MATRICES: f64 = 10.0;

/// Dense `nf x nf` matrices a beam keeps (stiffness, mass, Cholesky factor of the stiffness).
const KEPT_MATRICES: f64 = 3.0;

/// Bytes per structure besides its modes: the solver block, its state, the interaction's
/// entries (B).
const PER_STRUCTURE: f64 = 1_200.0;

/// Bytes per retained mode of a structure: the Newmark coefficients and free-vibration maps
/// (about 20 values), the state, forces and rest bounds (B).
const PER_MODE: f64 = 260.0;

/// Bytes per span besides its channel: its place on the route, its mid-span location, its
/// summary and static reference (B).
const PER_SPAN: f64 = 300.0;

/// Bytes per recorded channel: its description (name, unit, meaning) held by the model and by
/// the recorder, its extremes and its place in the row buffers (B).
const PER_CHANNEL: f64 = 400.0;

/// Typical CSV characters of a moving value (shortest round-trip decimal of a double such as
/// `0.0019088615550487415` or `16.512854958282023`).
const CSV_VALUE: f64 = 20.0;

/// Typical CSV characters of a mid-span deflection while the span moves (small values decaying
/// in free vibration print long: `0.0000000012345678901234`).
const CSV_DEFLECTION: f64 = 22.0;

/// Typical Parquet bytes of a moving value (plain doubles after the dictionary gives up, page
/// headers).
const PARQUET_VALUE: f64 = 10.0;

/// Parquet bytes of a value of a column that does not move (dictionary and run-length encoded).
const PARQUET_STILL: f64 = 0.2;

/// Parquet bytes of the metadata of one column chunk (one column in one row group).
const PARQUET_CHUNK: f64 = 250.0;

/// The sizes of a run of a scenario (bytes as `f64`: a run refused for its size can exceed any
/// integer type's product of rows and columns).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunEstimate {
    /// Output rows of a complete run, the initial state included.
    pub rows: f64,
    /// Recorded channels (columns of the time series).
    pub columns: usize,
    /// Of which mid-span deflections (one per span).
    pub span_columns: usize,
    /// Independent beams of the guideway.
    pub structures: usize,
    /// Beams with a finite-element model of their own (identical spans share one).
    pub distinct_structures: usize,
    /// Free degrees of freedom of the largest beam (its dense eigenproblem is `nf x nf`).
    pub largest_beam_dofs: usize,
    /// Peak memory while the model is built (B): the largest beam's dense eigenproblem on top
    /// of what the model keeps.
    pub build_bytes: f64,
    /// Memory the model holds while it runs (B).
    pub model_bytes: f64,
    /// The whole record in memory, `rows x columns x 8` (B): what a caller that keeps every
    /// row (`Simulation::run`) needs on top of the model.
    pub record_bytes: f64,
    /// Size of the time series as CSV, header included (B).
    pub csv_bytes: f64,
    /// Size of the time series as Parquet (B), with `rows_per_group` rows per row group.
    pub parquet_bytes: f64,
}

impl RunEstimate {
    /// The sizes of a run of `scenario`, written as Parquet in row groups of `rows_per_group`
    /// rows (for the metadata). Cheap: a pass over the spans and the vehicle's channels,
    /// nothing the size of the run is allocated. Any input gives finite or infinite figures,
    /// never a panic.
    pub fn of(scenario: &Scenario, rows_per_group: usize) -> Self {
        let g = &scenario.guideway;
        let run = &scenario.run;
        let stride = run.stride().max(1) as f64;
        let rows = (run.steps() as f64 / stride).floor() + 1.0;
        let spans = g.spans.len();
        // A profile that builds flat records no surface: the count is then one column high.
        let vehicle_channels = catalog(scenario, 0, !g.profile.is_flat());
        let columns = vehicle_channels.len() + spans;
        let beams = g.beams();
        let structures = beams.len();
        let ne = g.elements_per_span as f64;
        let dofs = |n_spans: usize| (2.0 * (ne * n_spans as f64 + 1.0) - (n_spans as f64 + 1.0)).max(0.0);
        let largest = beams.iter().map(|b| b.spans.len()).max().unwrap_or(0);
        let nf_max = dofs(largest);
        // Kept once per distinct beam: dense matrices and the element mode table.
        let mut kept = 0.0;
        let mut seen = std::collections::HashSet::new();
        let mut distinct_structures = 0;
        let mut modes_total = 0.0;
        for b in &beams {
            let nf = dofs(b.spans.len());
            let nm = modes_below(g, b).min(nf);
            modes_total += nm;
            // Identical beams share one model (the key of `Guideway::new`).
            let sec = &b.section;
            let key: Vec<u64> = g.spans[b.spans.clone()]
                .iter()
                .chain(&[sec.youngs_modulus, sec.density, sec.area, sec.second_moment])
                .map(|v| v.to_bits())
                .collect();
            if !seen.insert(key) {
                continue;
            }
            distinct_structures += 1;
            kept += KEPT_MATRICES * nf * nf * F64 + ne * b.spans.len() as f64 * 4.0 * nm * F64 + 48.0 * nf;
        }
        let model_bytes = kept
            + structures as f64 * PER_STRUCTURE
            + modes_total * PER_MODE
            + spans as f64 * (PER_SPAN + 8.0 * max_modes(g, &beams))
            + columns as f64 * PER_CHANNEL;
        let build_bytes = model_bytes + BUILD_MATRICES * nf_max * nf_max * F64;
        let live = moving_rows(scenario, &beams, rows);
        let (mut csv_row, mut parquet_row) = (0.0, 0.0);
        let mut header = 0.0;
        for ch in &vehicle_channels {
            header += ch.name.len() as f64 + 1.0;
            let (c, p) = match ch.quantity {
                Quantity::Time => (time_chars(scenario), PARQUET_VALUE),
                Quantity::Position => (time_chars(scenario) + 3.0, PARQUET_VALUE),
                Quantity::Speed => (4.0, PARQUET_STILL),
                _ => (CSV_VALUE, PARQUET_VALUE),
            };
            csv_row += c + 1.0;
            parquet_row += p;
        }
        let mut csv_bytes = header + rows * csv_row;
        let mut parquet_bytes = rows * parquet_row;
        for (k, moving) in live.iter().enumerate() {
            header += "deflection_mid_".len() as f64 + digits(k + 1) + 1.0;
            let still = rows - moving;
            csv_bytes += moving * (CSV_DEFLECTION + 1.0) + still * 2.0;
            parquet_bytes += moving * PARQUET_VALUE + still * PARQUET_STILL;
        }
        csv_bytes += header
            - vehicle_channels
                .iter()
                .map(|c| c.name.len() as f64 + 1.0)
                .sum::<f64>();
        let groups = (rows / rows_per_group.max(1) as f64).ceil();
        parquet_bytes += groups * columns as f64 * PARQUET_CHUNK + header * 4.0;
        Self {
            rows,
            columns,
            span_columns: spans,
            structures,
            distinct_structures,
            largest_beam_dofs: nf_max as usize,
            build_bytes,
            model_bytes,
            record_bytes: rows * columns as f64 * F64,
            csv_bytes,
            parquet_bytes,
        }
    }
}

/// Modes below the cutoff of `beam` (an upper bound: the finite elements' frequencies lie
/// above the exact ones, `n^2 f_1` per span of a simply supported beam, and a continuous beam
/// has one mode per span in each band).
fn modes_below(g: &GuidewaySpec, beam: &BeamLayout) -> f64 {
    let lengths = g.spans.get(beam.spans.clone()).unwrap_or(&[]);
    lengths
        .iter()
        .map(|&l| {
            let f1 = beam.section.simply_supported_frequency(l, 1);
            let n = (g.max_mode_frequency / f1).sqrt().floor();
            if n.is_finite() {
                n.max(1.0) + (lengths.len() > 1) as u8 as f64
            } else {
                1.0
            }
        })
        .sum()
}

/// Most modes of one structure (the length of each span's mode values at mid-span).
fn max_modes(g: &GuidewaySpec, beams: &[BeamLayout]) -> f64 {
    let ne = g.elements_per_span as f64;
    beams
        .iter()
        .map(|b| modes_below(g, b).min(2.0 * ne * b.spans.len() as f64))
        .fold(0.0, f64::max)
}

/// Characters of a time value: the integer digits of the duration, the point and the decimals
/// of the output interval, and three for the round-off of some instants (`0.30000000000000004`).
fn time_chars(s: &Scenario) -> f64 {
    let oi = s.run.output_interval;
    let decimals = if oi.is_finite() && oi > 0.0 {
        let text = format!("{oi}");
        text.split_once('.').map_or(0, |(_, d)| d.len()).min(20) as f64
    } else {
        0.0
    };
    digits(s.run.duration.max(1.0).clamp(1.0, 1e300) as usize) + 1.0 + decimals + 3.0
}

/// Decimal digits of `n` (at least 1).
fn digits(n: usize) -> f64 {
    (n.max(1) as f64).log10().floor() + 1.0
}

/// Rows during which each span's mid-span deflection moves (is not `0`): from the first load
/// point reaching its beam until the beam has come to rest after the last one left it.
fn moving_rows(s: &Scenario, beams: &[BeamLayout], rows: f64) -> Vec<f64> {
    let g = &s.guideway;
    let (rear, front) = crate::interaction::load_offset_range(&s.vehicle);
    let mut out = vec![0.0; g.spans.len()];
    if !(rear.is_finite() && front.is_finite()) {
        return out;
    }
    let load = match &s.vehicle {
        Vehicle::MovingForce(f) => f.iter().map(|p| p.force.abs()).sum(),
        Vehicle::SprungMass(m) => m.mass * G,
        Vehicle::Maglev(v, _) => v.total_mass() * G,
        Vehicle::Train(t) => t.total_mass() * G,
    };
    let (duration, oi) = (s.run.duration, s.run.output_interval);
    let mut start = 0.0;
    let starts: Vec<f64> = g
        .spans
        .iter()
        .map(|l| {
            let x = start;
            start += l;
            x
        })
        .collect();
    for beam in beams {
        let b = &beam.spans;
        let ei = beam.section.bending_stiffness();
        let (x0, x1) = (starts[b.start], starts[b.end - 1] + g.spans[b.end - 1]);
        let longest = g.spans[b.clone()].iter().copied().fold(0.0, f64::max);
        let omega1 = 2.0 * std::f64::consts::PI * beam.section.simply_supported_frequency(longest, 1);
        let amplitude = 0.1 * load * longest.powi(3) / (48.0 * ei);
        let settle = (amplitude / REST_DEFLECTION).max(1.0).ln() / (beam.damping_ratio * omega1);
        let p0 = s.motion.start();
        // Every load point already past the beam at t = 0: it is never loaded.
        if p0 + rear > x1 {
            continue;
        }
        let enter = if p0 + front >= x0 {
            Some(0.0)
        } else {
            s.motion.time_at(x0 - front)
        };
        let Some(t_in) = enter else {
            continue;
        };
        let settle = if settle.is_nan() { f64::INFINITY } else { settle };
        let t_out = s.motion.time_at(x1 - rear).map_or(f64::INFINITY, |t| t + settle);
        let moving = ((t_out.min(duration) - t_in) / oi + 1.0).clamp(0.0, rows);
        let moving = if moving.is_nan() { rows } else { moving };
        out[b.clone()].iter_mut().for_each(|o| *o = moving);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guideway::{Section, Support};
    use crate::motion::SpeedProfile;
    use crate::scenario::RunSettings;
    use crate::vehicle::PointForce;

    fn route(spans: usize, support: Support, duration: f64) -> Scenario {
        Scenario {
            name: "t".into(),
            guideway: GuidewaySpec {
                spans: vec![27.0; spans],
                support,
                section: Section {
                    youngs_modulus: 3.498e10,
                    density: 2409.0,
                    area: 0.5203,
                    second_moment: 0.0895,
                },
                damping_ratio: 0.02,
                elements_per_span: 12,
                max_mode_frequency: 300.0,
                profile: Default::default(),
                structures: Vec::new(),
            },
            vehicle: Vehicle::MovingForce(vec![PointForce {
                offset: 0.0,
                force: 1e5,
            }]),
            motion: SpeedProfile {
                start: 0.0,
                speed: 20.0,
                hold_time: 0.0,
                ramp_time: 0.0,
            }
            .into(),
            run: RunSettings {
                duration,
                time_step: 0.0005,
                output_interval: 0.002,
            },
        }
    }

    /// Rows and columns are exact: the model's own count.
    #[test]
    fn rows_and_columns_are_the_models() {
        let s = route(3, Support::SimplySupported, 1.3);
        let e = RunEstimate::of(&s, 65_536);
        let m = crate::model::Model::new(s).unwrap();
        assert_eq!(e.rows, m.output_rows() as f64);
        assert_eq!(e.columns, m.channels().len());
        assert_eq!((e.structures, e.distinct_structures), (3, 1));
    }

    /// Equal simply supported spans cost one beam's matrices; a continuous beam over the same
    /// spans one dense matrix of its (many more) DOFs, and a build peak of several.
    #[test]
    fn shared_spans_cost_one_model() {
        let one = RunEstimate::of(&route(1, Support::SimplySupported, 1.0), 65_536);
        let many = RunEstimate::of(&route(100_000, Support::SimplySupported, 1.0), 65_536);
        let per_span = (many.model_bytes - one.model_bytes) / 99_999.0;
        // Per span: the small vectors only, far below one beam's 24 x 24 matrices (x3).
        assert!(per_span < 3.0 * 24.0 * 24.0 * 8.0, "{per_span}");
        let cont = RunEstimate::of(&route(300, Support::Continuous, 1.0), 65_536);
        let nf = (2 * (12 * 300 + 1) - 301) as f64;
        assert_eq!(cont.largest_beam_dofs as f64, nf);
        assert!(cont.build_bytes >= BUILD_MATRICES * nf * nf * 8.0);
    }

    /// A span the vehicle never reaches is written as `0`; one it crosses moves until it has
    /// come to rest; without damping it never comes to rest.
    #[test]
    fn spans_move_while_loaded_and_settling() {
        let s = route(60, Support::SimplySupported, 60.0);
        let rows = 30_001.0;
        let live = moving_rows(&s, &s.guideway.beams(), rows);
        // 60 s at 20 m/s: 1200 m, spans 1..45 reached; span 60 (from 1593 m) never.
        assert!(live[0] > 0.0 && live[44] > 0.0 && live[59] == 0.0);
        // The first span moves from t = 0 until 1.35 s (the crossing) plus its settling: from
        // 1.3 mm down to 1 nm at zeta omega_1 = 0.02 x 21.4 1/s, ln(1.3e6) / 0.43 = 33 s.
        let t = live[0] * 0.002;
        assert!((t - 34.4).abs() < 1.0, "{t}");
        // A span reached later moves later: span 45 (from 44 x 27 = 1188 m) from 59.4 s to
        // the end of the run, 0.6 s; span 46 (from 1215 m) is not reached.
        assert!(
            ((live[44] - 1.0) * 0.002 - (60.0 - 59.4)).abs() < 0.01,
            "{}",
            live[44]
        );
        assert_eq!(live[45], 0.0);
        let mut s0 = s.clone();
        s0.guideway.damping_ratio = 0.0;
        let live0 = moving_rows(&s0, &s0.guideway.beams(), rows);
        assert_eq!(live0[0], rows);
    }

    /// Any input gives figures, never a panic: zero spans, zero steps, infinite durations.
    #[test]
    fn degenerate_inputs_give_figures() {
        let mut s = route(0, Support::Continuous, f64::INFINITY);
        s.run.output_interval = 0.0;
        let e = RunEstimate::of(&s, 0);
        assert!(e.rows >= 1.0 && !e.csv_bytes.is_nan());
    }
}
