//! The options of `maglev stability` checked (every one before anything is analysed or
//! written), the scenarios of a `--vary`, and every position analysed.

use super::StabilityArgs;
use crate::scenario::{self, ScenarioErrors};
use crate::sweep::Axis;
use anyhow::{anyhow, bail, Result};
use maglev_core::model::ModelError;
use maglev_core::scenario::Scenario;
use maglev_core::stability::standstill::{Standstill, StandstillError};
use maglev_core::stability::{pade, Mode, Participation, Spectrum, State, Verdict};
use maglev_core::vehicle::Vehicle;

/// Most positions one analysis takes (each is a static solution and an eigenproblem, a few ms).
pub const MAX_POSITIONS: usize = 10_000;

/// Most values of a `--vary`.
pub const MAX_VALUES: usize = 1_000;

/// Where the positions come from, for the messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Source {
    At,
    Positions,
    Start,
}

impl Source {
    fn key(self) -> &'static str {
        match self {
            Source::At => "--at",
            Source::Positions => "--positions",
            Source::Start => "motion.start",
        }
    }
}

/// The varied key and its values.
#[derive(Debug, Clone)]
pub struct Vary {
    /// The scenario key, as `--set` takes it.
    pub key: String,
    /// Its values.
    pub values: Vec<crate::sweep::AxisValue>,
}

/// What to analyse, every option checked.
pub struct Request {
    name: String,
    source: String,
    scenarios: Vec<Scenario>,
    vary: Option<Vary>,
    positions: Option<Vec<f64>>,
    from: Source,
    rigid: bool,
    pade_order: usize,
}

/// One position analysed.
#[derive(Debug, Clone)]
pub struct Point {
    /// Reference point (m).
    pub position: f64,
    /// The eigenvalues, least stable first.
    pub spectrum: Spectrum,
    /// The least stable one.
    pub least: Mode,
    /// Its participation.
    pub share: Participation,
    /// The participation of the first eigenvalues of the table (one position only).
    pub table_shares: Vec<Option<Participation>>,
    /// The plant's states.
    pub states: Vec<State>,
    /// Guideway modes in the plant.
    pub guideway_modes: usize,
}

/// Every position (per value of the varied key) analysed.
pub struct Analysis {
    /// Scenario name.
    pub name: String,
    /// Where the scenario came from.
    pub source: String,
    /// The varied key, if any.
    pub vary: Option<Vary>,
    /// Per value of the varied key (one without `--vary`), the positions in order.
    pub points: Vec<Vec<Point>>,
    /// On rigid ground.
    pub rigid: bool,
    /// The Padé order used for delays.
    pub pade_order: usize,
    /// Whether any magnet has a delay.
    pub delays: bool,
    /// Spans of the guideway: support positions (m).
    pub supports: Vec<f64>,
    /// The guideway's damping ratio (-).
    pub guideway_damping: f64,
}

/// The scenario errors of one key.
fn keyed(source: &str, key: &str, reason: String) -> anyhow::Error {
    ScenarioErrors {
        source: source.into(),
        problems: vec![(key.into(), reason)],
    }
    .into()
}

impl Request {
    /// Check the options and load the scenario(s): nothing is analysed or written yet.
    pub fn parse(a: &StabilityArgs) -> Result<Self> {
        let max = pade::MAX_ORDER as i64;
        if !(1..=max).contains(&a.pade_order) {
            bail!("--pade-order: must be 1 to {max} (got {})", a.pade_order);
        }
        let positions = match (&a.positions, a.at) {
            (Some(spec), _) => Some(parse_positions(spec)?),
            (None, Some(x)) => Some(vec![x]),
            (None, None) => None,
        };
        let from = match (&a.positions, a.at) {
            (Some(_), _) => Source::Positions,
            (None, Some(_)) => Source::At,
            _ => Source::Start,
        };
        let (text, source, stem) = scenario::read_source(a.scenario.scenario.as_deref())?;
        let dir = scenario::base_dir(a.scenario.scenario.as_deref());
        let vary = match &a.vary {
            None => None,
            Some(arg) => {
                let axis = Axis::parse(arg).map_err(|e| anyhow!("--vary {arg}: {e:#}"))?;
                if axis.values.len() > MAX_VALUES {
                    bail!("--vary {arg}: {} values; at most {MAX_VALUES}", axis.values.len());
                }
                Some(Vary {
                    key: axis.key,
                    values: axis.values,
                })
            }
        };
        let sets_of = |v: Option<&crate::sweep::AxisValue>| {
            let mut s = a.scenario.set.clone();
            if let (Some(vary), Some(v)) = (&vary, v) {
                s.push(format!("{}={}", vary.key, v.literal));
            }
            s
        };
        let mut scenarios = Vec::new();
        let values: Vec<Option<&crate::sweep::AxisValue>> = match &vary {
            None => vec![None],
            Some(v) => v.values.iter().map(Some).collect(),
        };
        for value in values {
            let sets = sets_of(value);
            let loaded =
                scenario::parse_in(&text, &source, &stem, &sets, dir).map_err(|e| match (&vary, value) {
                    (Some(v), Some(val)) => anyhow!(
                        "--vary {}: value {}: {}",
                        v.key,
                        val.literal,
                        format!("{e:#}").trim_end()
                    ),
                    _ => e,
                })?;
            if matches!(loaded.scenario.vehicle, Vehicle::Train(_)) {
                return Err(keyed(
                    &source,
                    "train.cars",
                    "maglev stability takes one car: analyse each car alone (its vehicle as the scenario's [vehicle] and [levitation], without [train])".into(),
                ));
            }
            if !matches!(loaded.scenario.vehicle, Vehicle::Maglev(..)) {
                return Err(keyed(
                    &source,
                    "vehicle.kind",
                    "maglev stability needs vehicle.kind = \"maglev\": nothing else levitates".into(),
                ));
            }
            scenarios.push(loaded.scenario);
        }
        Ok(Self {
            name: scenarios[0].name.clone(),
            source,
            scenarios,
            vary,
            positions,
            from,
            rigid: a.rigid_guideway,
            pade_order: a.pade_order as usize,
        })
    }

    /// Analyse every position of every scenario.
    pub fn run(self) -> Result<Analysis> {
        let one = self.scenarios.len() == 1 && self.positions.as_ref().is_none_or(|p| p.len() == 1);
        let mut points = Vec::new();
        let mut supports = Vec::new();
        let mut delays = false;
        let mut damping = 0.0;
        for (k, sc) in self.scenarios.into_iter().enumerate() {
            let what = match &self.vary {
                Some(v) => format!("--vary {}: value {}: ", v.key, v.values[k].literal),
                None => String::new(),
            };
            let positions = self.positions.clone().unwrap_or_else(|| vec![sc.motion.start()]);
            if let Vehicle::Maglev(v, lev) = &sc.vehicle {
                delays |= (0..v.magnets.len()).any(|j| v.levitation_of(j, lev).controller.delay > 0.0);
            }
            damping = sc.guideway.damping_ratio;
            let source = self.source.clone();
            let mut st = Standstill::new(sc).map_err(|e| model_error(&source, &what, e))?;
            let length = st.guideway_length();
            for &x in &positions {
                if !(x.is_finite() && (0.0..=length).contains(&x)) {
                    let why = format!("{what}position {x} m is off the guideway (0 to {length} m)");
                    return Err(match self.from {
                        Source::Start => keyed(&source, self.from.key(), format!("{why}; give --at X")),
                        _ => anyhow!("{}: {why}", self.from.key()),
                    });
                }
            }
            if supports.is_empty() {
                let g = &st.model().guideway;
                supports = g.spans.iter().map(|s| s.start).collect();
                supports.push(length);
            }
            let mut row = Vec::with_capacity(positions.len());
            for &x in &positions {
                let rest = st
                    .at(x, self.rigid, self.pade_order)
                    .map_err(|e| model_error(&source, &what, e))?;
                let spectrum = rest
                    .plant
                    .spectrum()
                    .map_err(|e| anyhow!("{what}at x = {x} m: {e}"))?;
                let least = spectrum.least_stable();
                let share = rest.plant.participation(least.value).ok_or_else(|| {
                    anyhow!("{what}at x = {x} m: the least stable mode's eigenvectors could not be computed")
                })?;
                let table_shares = if one {
                    spectrum
                        .modes
                        .iter()
                        .take(super::TABLE_ROWS)
                        .map(|m| rest.plant.participation(m.value))
                        .collect()
                } else {
                    Vec::new()
                };
                row.push(Point {
                    position: x,
                    least,
                    share,
                    table_shares,
                    states: rest.plant.states().to_vec(),
                    guideway_modes: rest.guideway_modes,
                    spectrum,
                });
            }
            points.push(row);
        }
        Ok(Analysis {
            name: self.name,
            source: self.source,
            vary: self.vary,
            points,
            rigid: self.rigid,
            pade_order: self.pade_order,
            delays,
            supports,
            guideway_damping: damping,
        })
    }
}

/// A failure to build or place the model, by key where it has one.
fn model_error(source: &str, what: &str, e: StandstillError) -> anyhow::Error {
    match e {
        StandstillError::Model(ModelError::Invalid(p)) => {
            keyed(source, &p.key, format!("{what}{}", p.reason))
        }
        StandstillError::NotMaglev => keyed(source, "vehicle.kind", format!("{what}{e}")),
        StandstillError::Plant(p @ maglev_core::stability::PlantError::Singular) => {
            keyed(source, "levitation.acceleration_gain", format!("{what}{p}"))
        }
        e => anyhow!("invalid scenario {source}:\n  {what}{e}"),
    }
}

/// `A:B:STEP` as the sweep's ranges read it (or a list `a,b,c`).
fn parse_positions(spec: &str) -> Result<Vec<f64>> {
    let axis = Axis::parse(&format!("x={spec}")).map_err(|e| anyhow!("--positions {spec}: {e:#}"))?;
    let xs: Option<Vec<f64>> = axis.values.iter().map(|v| v.number).collect();
    let xs = xs.ok_or_else(|| anyhow!("--positions {spec}: positions are numbers (m)"))?;
    if xs.len() > MAX_POSITIONS {
        bail!(
            "--positions {spec}: {} positions; at most {MAX_POSITIONS}",
            xs.len()
        );
    }
    Ok(xs)
}

/// The point with the largest growth rate (the first of equals).
pub fn worst(points: &[Point]) -> &Point {
    points
        .iter()
        .reduce(|w, p| {
            if p.least.growth_rate() > w.least.growth_rate() {
                p
            } else {
                w
            }
        })
        .expect("at least one position")
}

/// Unstable if any position is, else marginal if any is, else stable.
pub fn verdict(points: &[Point]) -> Verdict {
    let vs: Vec<Verdict> = points.iter().map(|p| p.spectrum.verdict()).collect();
    if vs.contains(&Verdict::Unstable) {
        Verdict::Unstable
    } else if vs.contains(&Verdict::Marginal) {
        Verdict::Marginal
    } else {
        Verdict::Stable
    }
}

impl Analysis {
    /// Positions analysed per value of the varied key.
    pub fn positions_per_value(&self) -> usize {
        self.points[0].len()
    }

    /// What the linear model holds, in words.
    pub fn model_words(&self) -> String {
        let p = &self.points[0][0];
        let count = |f: fn(&State) -> bool| p.states.iter().filter(|s| f(s)).count();
        let vehicle = count(|s| {
            matches!(
                s,
                State::Displacement {
                    part: maglev_core::stability::Part::Vehicle,
                    ..
                }
            )
        });
        let currents = count(|s| matches!(s, State::Current { .. }));
        let filters = count(|s| matches!(s, State::RateFilter { .. }));
        let integrals = count(|s| matches!(s, State::Integral { .. }));
        let delays = count(|s| matches!(s, State::Delay { .. }));
        let guideway = if self.rigid {
            "rigid guideway".to_string()
        } else {
            format!(
                "{} guideway modes (the structures under the vehicle, damping ratio {})",
                p.guideway_modes, self.guideway_damping
            )
        };
        let pade = if self.delays {
            format!("delays as Padé [{0}/{0}] approximants", self.pade_order)
        } else {
            "no delay".to_string()
        };
        format!(
            "linearised at rest: {} states: {vehicle} vehicle DOFs, {guideway}; electrical: {currents} coil currents, {filters} rate filters, {integrals} integrals, {delays} delay states ({pade})",
            p.states.len()
        )
    }
}
