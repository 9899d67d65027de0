//! Resonance speeds: the guideway and vehicle figures they come from ([`Basis`]), the speeds of
//! the excitations that apply, and their marks on the plots against `motion.speed`.

use super::super::grid::Grid;
use crate::scenario::Loaded;
use maglev_core::guideway::Guideway;
use maglev_core::scenario::Scenario;
use maglev_core::vehicle::Vehicle;
use serde::{Deserialize, Serialize};

/// Guideway modes used for resonance speeds.
pub const MODES: usize = 6;
/// Harmonics k used for resonance speeds.
pub const HARMONICS: usize = 4;

/// The guideway and vehicle figures resonance speeds come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Basis {
    /// The [`MODES`] lowest distinct guideway natural frequencies (Hz).
    pub frequencies_hz: Vec<f64>,
    /// Distinct span lengths L (m).
    pub span_lengths: Vec<f64>,
    /// Smallest spacing d between distinct load points along the vehicle (m): magnets or
    /// moving forces; none for a single load point.
    pub load_pitch: Option<f64>,
    /// Number of spans (0: not recorded, a table of an older version).
    #[serde(default)]
    pub spans: usize,
    /// Number of distinct load positions along the vehicle (0: not recorded).
    #[serde(default)]
    pub load_points: usize,
}

/// One predicted resonance speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Resonance {
    /// `span_passing`, `load_spacing` or `moving_load`.
    pub excitation: &'static str,
    /// Mode number among the distinct frequencies (from 1).
    pub mode: usize,
    /// f_n (Hz).
    pub frequency_hz: f64,
    /// L or d (m).
    pub length: f64,
    /// Harmonic k.
    pub k: usize,
    /// v = f_n length / k, or 2 f_1 L / k for a moving load (m/s).
    pub speed: f64,
}

/// Excitation kinds: name, label of its marks' legend entry, colour.
const EXCITATIONS: [(&str, &str, (u8, u8, u8)); 3] = [
    ("span_passing", "span passing v = f_n L / k", (200, 30, 30)),
    ("load_spacing", "load spacing v = f_n d / k", (30, 60, 200)),
    ("moving_load", "moving load v = 2 f_1 L / k", (130, 40, 160)),
];

impl Basis {
    /// The figures of a scenario; `None` if its guideway cannot be built.
    pub fn of(s: &Scenario) -> Option<Self> {
        let g = Guideway::new(s.guideway.clone()).ok()?;
        let mut frequencies_hz: Vec<f64> = Vec::new();
        for f in g.frequencies_hz() {
            if frequencies_hz.len() == MODES {
                break;
            }
            if frequencies_hz.last().is_none_or(|&l| f > l * (1.0 + 1e-6)) {
                frequencies_hz.push(f);
            }
        }
        let offsets: Vec<f64> = match &s.vehicle {
            Vehicle::MovingForce(f) => f.iter().map(|p| p.offset).collect(),
            Vehicle::SprungMass(_) => vec![0.0],
            Vehicle::Maglev(v, _) => (0..v.magnets.len()).map(|j| v.magnet_offset(j)).collect(),
            Vehicle::Train(t) => (0..t.n_magnets()).map(|j| t.magnet_offset(j)).collect(),
        };
        let positions = distinct(offsets);
        Some(Self {
            frequencies_hz,
            span_lengths: distinct(s.guideway.spans.clone()),
            // Rounded to the nanometre: 3.03 - 1.53 is 1.5, not 1.4999999999999996.
            load_pitch: positions
                .windows(2)
                .map(|w| ((w[1] - w[0]) * 1e9).round() / 1e9)
                .min_by(f64::total_cmp),
            spans: s.guideway.spans.len(),
            load_points: positions.len(),
        })
    }

    /// The excitations that apply to this guideway and vehicle: span passing with more than
    /// one span or more than one load point, load spacing with more than one load point, the
    /// moving-load speeds with a single load point. A basis without counts (older tables)
    /// keeps span passing and load spacing.
    pub fn excitations(&self) -> Vec<&'static str> {
        let known = self.spans > 0 && self.load_points > 0;
        let mut out = Vec::new();
        if !known || self.spans > 1 || self.load_points > 1 {
            out.push("span_passing");
        }
        if self.load_pitch.is_some() {
            out.push("load_spacing");
        }
        if known && self.load_points == 1 {
            out.push("moving_load");
        }
        out
    }

    /// The figures of the first grid point that loads (`load(run)`), in grid order, so every
    /// shard finds the same; `load` is called at most once per point.
    pub fn of_first_valid(grid: &Grid, mut load: impl FnMut(usize) -> Option<Loaded>) -> Option<Self> {
        (0..grid.len().min(1000)).find_map(|r| load(r).and_then(|l| Self::of(&l.scenario)))
    }

    /// Resonance speeds of the [`excitations`](Self::excitations) that apply, within
    /// `[lo, hi]` (m/s), ascending.
    pub fn speeds(&self, lo: f64, hi: f64) -> Vec<Resonance> {
        let mut out = Vec::new();
        let apply = self.excitations();
        let spans = self.span_lengths.iter().copied();
        let lengths = spans
            .clone()
            .map(|l| ("span_passing", l))
            .chain(self.load_pitch.map(|d| ("load_spacing", d)))
            .chain(spans.map(|l| ("moving_load", l)))
            .filter(|(e, _)| apply.contains(e));
        for (excitation, length) in lengths {
            // The moving load meets half-periods of the fundamental mode: f_1 only.
            let (modes, factor) = if excitation == "moving_load" {
                (1, 2.0)
            } else {
                (self.frequencies_hz.len(), 1.0)
            };
            for (n, &f) in self.frequencies_hz.iter().take(modes).enumerate() {
                for k in 1..=HARMONICS {
                    let speed = factor * f * length / k as f64;
                    if speed >= lo && speed <= hi {
                        out.push(Resonance {
                            excitation,
                            mode: n + 1,
                            frequency_hz: f,
                            length,
                            k,
                            speed,
                        });
                    }
                }
            }
        }
        out.sort_by(|a, b| a.speed.total_cmp(&b.speed));
        out
    }
}

/// Sorted, without near-duplicates (relative 1e-9).
fn distinct(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    let mut out: Vec<f64> = Vec::new();
    for x in v {
        if out
            .last()
            .is_none_or(|&l| (x - l).abs() > 1e-9 * x.abs().max(1.0))
        {
            out.push(x);
        }
    }
    out
}

/// The vertical marks of the resonance speeds: marks of one excitation at (nearly) the same
/// speed share one line and one label (`f1L/2`, `f3d/1`, `2f1L/2`).
pub(super) fn resonance_marks(resonances: &[Resonance]) -> Vec<crate::plots::Mark> {
    let (lo, hi) = resonances
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
            (a.min(r.speed), b.max(r.speed))
        });
    let close = 0.002 * (hi - lo).max(1e-9);
    let mut merged: Vec<(f64, &'static str, String)> = Vec::new();
    for r in resonances {
        let label = match r.excitation {
            "moving_load" => format!("2f{}L/{}", r.mode, r.k),
            "load_spacing" => format!("f{}d/{}", r.mode, r.k),
            _ => format!("f{}L/{}", r.mode, r.k),
        };
        match merged
            .iter_mut()
            .find(|(v, e, _)| *e == r.excitation && (r.speed - *v).abs() <= close)
        {
            Some((_, _, l)) => {
                l.push_str(", ");
                l.push_str(&label);
            }
            None => merged.push((r.speed, r.excitation, label)),
        }
    }
    merged
        .into_iter()
        .map(|(x, excitation, label)| {
            let (_, kind, color) = EXCITATIONS
                .iter()
                .find(|(n, _, _)| *n == excitation)
                .copied()
                .unwrap_or(("", "", (0, 0, 0)));
            crate::plots::Mark {
                x,
                label,
                kind: kind.to_string(),
                color,
            }
        })
        .collect()
}
