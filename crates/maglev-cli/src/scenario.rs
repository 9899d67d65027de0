//! Scenario files: TOML -> raw mirror (unknown keys rejected) -> validated model input.
//!
//! [`KEYS`] is the single list of scenario keys, with unit, default and meaning; it generates
//! the README's scenario reference (`maglev keys`) and is tested against the parser.

use anyhow::{anyhow, bail, Result};
use maglev_core::guideway::{GuidewaySpec, Section, Support};
use maglev_core::levitation::{ForceLaw, Levitation};
use maglev_core::motion::SpeedProfile;
use maglev_core::problem::Checker;
use maglev_core::scenario::{RunSettings, Scenario};
use maglev_core::vehicle::{
    Bogie, CarBody, MaglevVehicle, Magnet, PointForce, SecondarySpring, SpringDamping, SprungMass, Vehicle,
};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

use crate::ride_cmd::{self, Criterion, RideOptions, RideSettings};
use maglev_core::ride::{LimitCurve, RideError};

/// The built-in ODU scenario, shipped as `scenarios/odu.toml`.
pub const ODU_TOML: &str = include_str!("../../../scenarios/odu.toml");

/// One documented scenario key.
pub struct KeyDoc {
    /// Dotted path; `[]` marks an array of tables.
    pub key: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// Default, or "required".
    pub default: &'static str,
    /// Meaning.
    pub meaning: &'static str,
}

macro_rules! keys {
    ($( $k:literal, $u:literal, $d:literal, $m:literal; )*) => { &[ $( KeyDoc { key: $k, unit: $u, default: $d, meaning: $m } ),* ] };
}

/// Every scenario key.
pub const KEYS: &[KeyDoc] = keys! {
    "name", "-", "file name", "Scenario name; names the default output folder.";
    "guideway.spans", "m", "required", "Span lengths in travel order. An entry may be `{ count = N, length = L }` for N equal spans.";
    "guideway.support", "-", "\"simply_supported\"", "`\"continuous\"` (one beam pinned at every support) or `\"simply_supported\"` (independent spans).";
    "guideway.youngs_modulus", "Pa", "required", "Young's modulus E.";
    "guideway.density", "kg/m3", "required", "Density rho.";
    "guideway.area", "m2", "required", "Cross-section area A.";
    "guideway.second_moment", "m4", "required", "Second moment of area I about the bending axis.";
    "guideway.damping_ratio", "-", "0.02", "Modal damping ratio applied to every mode (assumption: the paper gives none); 0 allowed.";
    "guideway.elements_per_span", "-", "12", "Euler-Bernoulli beam elements per span.";
    "guideway.max_mode_frequency", "Hz", "300", "Modes above this frequency are not retained in the time integration.";
    "vehicle.kind", "-", "required", "`\"moving_force\"`, `\"sprung_mass\"` or `\"maglev\"`.";
    "vehicle.forces[].offset", "m", "required", "moving_force: offset of the force from the reference point, positive ahead.";
    "vehicle.forces[].force", "N", "required", "moving_force: force on the guideway, positive downward.";
    "vehicle.mass", "kg", "required", "sprung_mass: mass.";
    "vehicle.stiffness", "N/m", "required", "sprung_mass: spring stiffness.";
    "vehicle.damping", "N s/m", "0", "sprung_mass: damper coefficient.";
    "vehicle.body.mass", "kg", "required", "maglev: car body mass.";
    "vehicle.body.pitch_inertia", "kg m2", "required", "maglev: body moment of inertia about the lateral axis.";
    "vehicle.body.roll_inertia", "kg m2", "required", "maglev: body moment of inertia about the longitudinal axis.";
    "vehicle.bogies[].mass", "kg", "required", "maglev: bogie mass.";
    "vehicle.bogies[].pitch_inertia", "kg m2", "required", "maglev: bogie pitch inertia.";
    "vehicle.bogies[].roll_inertia", "kg m2", "required", "maglev: bogie roll inertia.";
    "vehicle.bogies[].position", "m", "required", "maglev: bogie centre from the body's centre of gravity, positive ahead.";
    "vehicle.magnets[].bogie", "-", "required", "maglev: index (from 0) of the bogie the magnet hangs from. Magnet k of the file (from 0) is `gap_<k+1>` in the outputs.";
    "vehicle.magnets[].x", "m", "required", "maglev: magnet centre from its bogie's centre, positive ahead.";
    "vehicle.magnets[].y", "m", "0", "maglev: lateral offset from the vehicle's centre line, positive left.";
    "vehicle.magnets[].mass", "kg", "required", "maglev: magnet mass (or from vehicle.magnet_defaults).";
    "vehicle.magnets[].stiffness", "N/m", "required", "maglev: magnet-to-bogie (hockey stick) stiffness (or from vehicle.magnet_defaults).";
    "vehicle.magnets[].damping", "N s/m", "0", "maglev: magnet-to-bogie damping.";
    "vehicle.magnets[].length", "m", "1.0", "maglev: pole length, used when levitation.spread_over_length is true.";
    "vehicle.magnet_rows[].bogie", "-", "required", "maglev, compact form (instead of vehicle.magnets, not with it): index of the bogie the row's magnets hang from. Rows expand in order, each in list order.";
    "vehicle.magnet_rows[].x", "m", "required", "maglev, compact form: magnet centres from the bogie's centre, positive ahead: a list (one per magnet) or one number for the whole row.";
    "vehicle.magnet_rows[].y", "m", "0", "maglev, compact form: lateral offsets from the centre line, positive left: a list or one number. All lists of a row have the same length.";
    "vehicle.magnet_rows[].mass", "kg", "required", "maglev, compact form: magnet mass, a list or one number (or from vehicle.magnet_defaults).";
    "vehicle.magnet_rows[].stiffness", "N/m", "required", "maglev, compact form: magnet-to-bogie stiffness, a list or one number (or from vehicle.magnet_defaults).";
    "vehicle.magnet_rows[].damping", "N s/m", "0", "maglev, compact form: magnet-to-bogie damping, a list or one number.";
    "vehicle.magnet_rows[].length", "m", "1.0", "maglev, compact form: pole length, a list or one number.";
    "vehicle.magnet_defaults.mass", "kg", "-", "maglev: mass of every magnet that gives none itself.";
    "vehicle.magnet_defaults.stiffness", "N/m", "-", "maglev: magnet-to-bogie stiffness of every magnet that gives none itself.";
    "vehicle.magnet_defaults.damping", "N s/m", "-", "maglev: magnet-to-bogie damping of every magnet that gives none itself.";
    "vehicle.magnet_defaults.length", "m", "-", "maglev: pole length of every magnet that gives none itself.";
    "vehicle.springs[].bogie", "-", "required", "maglev: index of the bogie under the secondary spring.";
    "vehicle.springs[].x", "m", "required", "maglev: spring position from the body's centre of gravity, positive ahead (the bogie end is at the same point).";
    "vehicle.springs[].y", "m", "0", "maglev: lateral position from the centre line, positive left.";
    "vehicle.springs[].stiffness", "N/m", "required", "maglev: vertical stiffness (or from vehicle.spring_defaults).";
    "vehicle.springs[].damping", "N s/m", "-", "maglev: damping coefficient (give this or damping_ratio).";
    "vehicle.springs[].damping_ratio", "-", "0", "maglev: damping ratio, c = 2 zeta sqrt(k m) with m the body mass times the spring's stiffness share.";
    "vehicle.spring_defaults.stiffness", "N/m", "-", "maglev: stiffness of every secondary spring that gives none itself.";
    "vehicle.spring_defaults.damping", "N s/m", "-", "maglev: damping coefficient of every spring that gives neither damping nor damping_ratio (give this or damping_ratio).";
    "vehicle.spring_defaults.damping_ratio", "-", "-", "maglev: damping ratio of every spring that gives neither damping nor damping_ratio.";
    "levitation.force_law", "-", "\"nonlinear\"", "`\"nonlinear\"` F = C (I/gap)^2 with PD current about a bias; `\"linearized\"` its tangent at the nominal gap; `\"paper\"` the paper's Eqs. 4-7, error signs kept.";
    "levitation.nominal_gap", "m", "0.00762", "Desired air gap g0 (0.3 in).";
    "levitation.magnet_constant", "N m2/A2", "0.002168", "C = mu0 N^2 A / 4.";
    "levitation.proportional_gain", "A/m", "4330.7", "kp (110 A/in).";
    "levitation.derivative_gain", "A s/m", "59.055", "kd (1.5 A s/in).";
    "levitation.spread_over_length", "-", "false", "Spread each magnet's force and sensed gap over its length instead of its centre.";
    "levitation.max_gap", "m", "0.02", "A gap above this means levitation is lost: the run fails.";
    "levitation.max_current", "A", "100", "A current above this fails the run.";
    "motion.start", "m", "0", "Position of the vehicle's reference point at t = 0 (0 = start of the first span; negative = on the approach).";
    "motion.speed", "m/s", "required", "Cruise speed.";
    "motion.hold_time", "s", "0", "Time at rest before the ramp.";
    "motion.ramp_time", "s", "0", "Duration of the linear ramp from rest to cruise speed.";
    "run.duration", "s", "required", "Simulated time.";
    "run.time_step", "s", "0.0005", "Integration time step (Newmark average acceleration).";
    "run.output_interval", "s", "0.002", "Interval between output rows; a whole multiple of run.time_step.";
    "ride.window", "-", "\"hann\"", "Welch window of the body-acceleration PSD: `\"hann\"`, `\"hamming\"` or `\"rectangular\"`.";
    "ride.segment", "s", "8 s or less", "Welch segment duration; default 8 s (0.125 Hz bins), shortened so that at least 2 segments fit the record.";
    "ride.overlap", "-", "0.5", "Overlap of consecutive Welch segments, a fraction in [0, 1).";
    "ride.criteria[].file", "-", "-", "PSD limit-curve CSV (`frequency_hz,limit_g2_per_hz`, optional `# name:` line), relative to the scenario's folder.";
    "ride.criteria[].name", "-", "file's name", "Name of the limit curve (a name containing UTACV marks the UTACV criterion).";
    "ride.criteria[].vertices", "Hz, g2/Hz", "-", "Inline limit curve instead of a file: `[[f, G], ...]`, f strictly increasing, all positive; log-log interpolation.";
};

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: Option<String>,
    guideway: Option<RawGuideway>,
    vehicle: Option<RawVehicle>,
    levitation: Option<RawLevitation>,
    motion: Option<RawMotion>,
    run: Option<RawRun>,
    ride: Option<RawRide>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(untagged, try_from = "toml::Value")]
enum RawSpan {
    Length(f64),
    Repeat { count: i64, length: f64 },
}

impl TryFrom<toml::Value> for RawSpan {
    type Error = String;
    fn try_from(v: toml::Value) -> std::result::Result<Self, String> {
        let number = |v: &toml::Value| match v {
            toml::Value::Float(x) => Some(*x),
            toml::Value::Integer(i) => Some(*i as f64),
            _ => None,
        };
        if let Some(l) = number(&v) {
            return Ok(RawSpan::Length(l));
        }
        if let toml::Value::Table(t) = &v {
            if let (Some(toml::Value::Integer(count)), Some(length), 2) =
                (t.get("count"), t.get("length").and_then(number), t.len())
            {
                return Ok(RawSpan::Repeat {
                    count: *count,
                    length,
                });
            }
        }
        Err(format!(
            "must be a span length in m (e.g. 27.0) or {{ count = N, length = L }} with N a whole number (got {v})"
        ))
    }
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawGuideway {
    spans: Option<Vec<RawSpan>>,
    support: Option<String>,
    youngs_modulus: Option<f64>,
    density: Option<f64>,
    area: Option<f64>,
    second_moment: Option<f64>,
    damping_ratio: Option<f64>,
    elements_per_span: Option<i64>,
    max_mode_frequency: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawForce {
    offset: Option<f64>,
    force: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawBody {
    mass: Option<f64>,
    pitch_inertia: Option<f64>,
    roll_inertia: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawBogie {
    mass: Option<f64>,
    pitch_inertia: Option<f64>,
    roll_inertia: Option<f64>,
    position: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawMagnet {
    bogie: Option<i64>,
    x: Option<f64>,
    y: Option<f64>,
    mass: Option<f64>,
    stiffness: Option<f64>,
    damping: Option<f64>,
    length: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawSpring {
    bogie: Option<i64>,
    x: Option<f64>,
    y: Option<f64>,
    stiffness: Option<f64>,
    damping: Option<f64>,
    damping_ratio: Option<f64>,
}

/// A number, or a list of numbers (one per magnet of a `vehicle.magnet_rows` entry).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(untagged, try_from = "toml::Value")]
enum Numbers {
    One(f64),
    Many(Vec<f64>),
}

impl TryFrom<toml::Value> for Numbers {
    type Error = String;
    fn try_from(v: toml::Value) -> std::result::Result<Self, String> {
        let number = |v: &toml::Value| match v {
            toml::Value::Float(x) => Some(*x),
            toml::Value::Integer(i) => Some(*i as f64),
            _ => None,
        };
        if let Some(x) = number(&v) {
            return Ok(Numbers::One(x));
        }
        if let toml::Value::Array(a) = &v {
            if let Some(xs) = a.iter().map(number).collect::<Option<Vec<f64>>>() {
                return Ok(Numbers::Many(xs));
            }
        }
        Err(format!(
            "must be a number or a list of numbers, one per magnet of the row (got {v})"
        ))
    }
}

/// `[[vehicle.magnet_rows]]`: several magnets of one bogie; every field a list (one value per
/// magnet) or one number shared by the row.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawMagnetRow {
    bogie: Option<i64>,
    x: Option<Numbers>,
    y: Option<Numbers>,
    mass: Option<Numbers>,
    stiffness: Option<Numbers>,
    damping: Option<Numbers>,
    length: Option<Numbers>,
}

/// `[vehicle.magnet_defaults]`: properties of every magnet that leaves them out.
#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawMagnetDefaults {
    mass: Option<f64>,
    stiffness: Option<f64>,
    damping: Option<f64>,
    length: Option<f64>,
}

/// `[vehicle.spring_defaults]`: properties of every secondary spring that leaves them out.
#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawSpringDefaults {
    stiffness: Option<f64>,
    damping: Option<f64>,
    damping_ratio: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawVehicle {
    kind: Option<String>,
    forces: Option<Vec<RawForce>>,
    mass: Option<f64>,
    stiffness: Option<f64>,
    damping: Option<f64>,
    body: Option<RawBody>,
    bogies: Option<Vec<RawBogie>>,
    magnets: Option<Vec<RawMagnet>>,
    magnet_rows: Option<Vec<RawMagnetRow>>,
    magnet_defaults: Option<RawMagnetDefaults>,
    springs: Option<Vec<RawSpring>>,
    spring_defaults: Option<RawSpringDefaults>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawLevitation {
    force_law: Option<String>,
    nominal_gap: Option<f64>,
    magnet_constant: Option<f64>,
    proportional_gain: Option<f64>,
    derivative_gain: Option<f64>,
    spread_over_length: Option<bool>,
    max_gap: Option<f64>,
    max_current: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawMotion {
    start: Option<f64>,
    speed: Option<f64>,
    hold_time: Option<f64>,
    ramp_time: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawRun {
    duration: Option<f64>,
    time_step: Option<f64>,
    output_interval: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawRide {
    window: Option<String>,
    segment: Option<f64>,
    overlap: Option<f64>,
    criteria: Option<Vec<RawCriterion>>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawCriterion {
    file: Option<String>,
    name: Option<String>,
    vertices: Option<Vec<Vec<f64>>>,
}

/// A scenario with the defaults that were filled in.
pub struct Loaded {
    /// The model input.
    pub scenario: Scenario,
    /// Keys left out and given their default, as `key = value`.
    pub defaults_used: Vec<String>,
    /// Where the scenario came from (file path or "built-in ODU scenario").
    pub source: String,
    /// Ride-quality analysis settings (`[ride]`).
    pub ride: RideSettings,
}

/// Problems with a scenario: every one names its key.
#[derive(Debug)]
pub struct ScenarioErrors {
    /// Source file (or "built-in").
    pub source: String,
    /// `(key, reason)` pairs.
    pub problems: Vec<(String, String)>,
}

impl std::fmt::Display for ScenarioErrors {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "invalid scenario {}:", self.source)?;
        for (k, r) in &self.problems {
            writeln!(f, "  {k}: {r}")?;
        }
        Ok(())
    }
}
impl std::error::Error for ScenarioErrors {}

/// Read a scenario: file text (or the built-in ODU scenario), then `--set` overrides.
pub fn load(path: Option<&std::path::Path>, sets: &[String]) -> Result<Loaded> {
    let (text, source, stem) = read_source(path)?;
    parse_in(&text, &source, &stem, sets, base_dir(path))
}

/// The folder that files named in a scenario (criterion curves) are relative to: the scenario
/// file's own folder, or the current one for the built-in scenario.
pub fn base_dir(path: Option<&std::path::Path>) -> &std::path::Path {
    path.and_then(|p| p.parent())
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."))
}

/// The text of a scenario file (or of the built-in ODU scenario), how to name its source in
/// messages, and its file stem (the default scenario name): `(text, source, stem)`. A file
/// larger than [`crate::input::MAX_TEXT_FILE_BYTES`] (16 MiB) is refused.
pub fn read_source(path: Option<&std::path::Path>) -> Result<(String, String, String)> {
    Ok(match path {
        Some(p) => {
            let t = crate::input::read_text(p, "scenario", crate::input::MAX_TEXT_FILE_BYTES)?;
            let stem = p
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scenario".into());
            (t, p.display().to_string(), stem)
        }
        None => (
            ODU_TOML.to_string(),
            "built-in ODU scenario (scenarios/odu.toml)".to_string(),
            "odu".to_string(),
        ),
    })
}

/// Parse scenario text with overrides; criterion files are found relative to the current folder.
pub fn parse(text: &str, source: &str, stem: &str, sets: &[String]) -> Result<Loaded> {
    parse_in(text, source, stem, sets, std::path::Path::new("."))
}

/// As [`parse`], with criterion files (`ride.criteria[].file`) relative to `base`.
pub fn parse_in(
    text: &str,
    source: &str,
    stem: &str,
    sets: &[String],
    base: &std::path::Path,
) -> Result<Loaded> {
    let raw = parse_raw(text, source, sets)?;
    validate_raw(raw, source, stem, base)
}

/// The checks of [`parse`] that do not depend on the values: TOML syntax, `--set` overrides, key
/// names and value types. A sweep uses it to reject a malformed `--vary` before running anything.
pub fn check_structure(text: &str, source: &str, sets: &[String]) -> Result<()> {
    parse_raw(text, source, sets).map(|_| ())
}

/// Stage 1: TOML text and overrides to the raw mirror.
fn parse_raw(text: &str, source: &str, sets: &[String]) -> Result<RawScenario> {
    let mut doc: toml::Table =
        toml::from_str(text).map_err(|e| anyhow!("{source}: {}", e.to_string().trim_end()))?;
    for s in sets {
        apply_set(&mut doc, s).map_err(|e| anyhow!("--set {s}: {e}"))?;
    }
    let mut problems = Vec::new();
    check_keys(&toml::Value::Table(doc.clone()), "", &mut problems);
    if !problems.is_empty() {
        return Err(ScenarioErrors {
            source: source.into(),
            problems,
        }
        .into());
    }
    toml::Value::Table(doc.clone())
        .try_into()
        .map_err(|e: toml::de::Error| {
            ScenarioErrors {
                source: source.into(),
                problems: vec![type_problem(&doc, &e)],
            }
            .into()
        })
}

/// Stage 2: values, defaults and cross-field rules.
fn validate_raw(mut raw: RawScenario, source: &str, stem: &str, base: &std::path::Path) -> Result<Loaded> {
    let mut v = Validator {
        problems: Vec::new(),
        defaults: Vec::new(),
        span_keys: Vec::new(),
        file_keys: HashMap::new(),
    };
    let ride = v.ride(raw.ride.take(), base);
    let scenario = v.scenario(raw, stem);
    if !v.problems.is_empty() {
        return Err(ScenarioErrors {
            source: source.into(),
            problems: v.problems,
        }
        .into());
    }
    Ok(Loaded {
        scenario: scenario.expect("no problems"),
        defaults_used: v.defaults,
        source: source.into(),
        ride,
    })
}

/// Apply `key.path=VALUE` (VALUE a TOML literal) to the document. An index `[*]` stands for
/// every entry of the array (`vehicle.springs[*].damping_ratio=0.05`).
fn apply_set(doc: &mut toml::Table, s: &str) -> Result<()> {
    let (key, value) = s
        .split_once('=')
        .ok_or_else(|| anyhow!("expected KEY=VALUE, e.g. motion.speed=25.0"))?;
    let key = key.trim();
    let value: toml::Table = toml::from_str(&format!("v = {}", value.trim())).map_err(|_| {
        anyhow!(
            "`{}` is not a TOML value (strings need quotes: key=\"text\")",
            value.trim()
        )
    })?;
    let value = value["v"].clone();
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(anyhow!(
            "`{key}` is not a key path (expected e.g. guideway.spans)"
        ));
    }
    let mut steps = Vec::with_capacity(parts.len());
    for p in &parts {
        steps.push(match p.split_once('[') {
            Some((n, rest)) => {
                let index = match rest.strip_suffix(']') {
                    Some("*") => Index::All,
                    r => Index::One(r.and_then(|r| r.parse().ok()).ok_or_else(|| {
                        anyhow!("bad index in `{p}` (expected name[N], or name[*] for every entry)")
                    })?),
                };
                (n, Some(index))
            }
            None => (*p, None),
        });
    }
    set_path(doc, &steps, &value)
}

/// An array index of a `--set` key path.
#[derive(Clone, Copy)]
enum Index {
    One(usize),
    /// `[*]`: every entry.
    All,
}

/// Set `value` at `steps` (name and optional index per level) below `cur`.
fn set_path(cur: &mut toml::Table, steps: &[(&str, Option<Index>)], value: &toml::Value) -> Result<()> {
    let Some(((name, index), rest)) = steps.split_first() else {
        return Ok(());
    };
    let last = rest.is_empty();
    let Some(index) = index else {
        if last {
            cur.insert(name.to_string(), value.clone());
            return Ok(());
        }
        let e = cur
            .entry(name.to_string())
            .or_insert_with(|| toml::Value::Table(Default::default()));
        let t = e
            .as_table_mut()
            .ok_or_else(|| anyhow!("`{name}` is not a table"))?;
        return set_path(t, rest, value);
    };
    // The compact vehicle has no magnets array to index: say what to address instead.
    let hint = if *name == "magnets" && cur.contains_key("magnet_rows") {
        " (this vehicle gives its magnets as vehicle.magnet_rows: set vehicle.magnet_rows[N].FIELD, \
         vehicle.magnet_rows[*].FIELD or vehicle.magnet_defaults.FIELD)"
    } else {
        ""
    };
    let arr = cur
        .get_mut(*name)
        .and_then(|v| v.as_array_mut())
        .ok_or_else(|| anyhow!("`{name}` is not an array in the scenario{hint}"))?;
    let len = arr.len();
    let items: Vec<(usize, &mut toml::Value)> = match index {
        Index::One(idx) => {
            let item = arr
                .get_mut(*idx)
                .ok_or_else(|| anyhow!("`{name}` has {len} entries; index {idx} is out of range"))?;
            vec![(*idx, item)]
        }
        Index::All if len == 0 => bail!("`{name}[*]`: `{name}` has no entries"),
        Index::All => arr.iter_mut().enumerate().collect(),
    };
    for (idx, item) in items {
        if last {
            *item = value.clone();
            continue;
        }
        let t = item
            .as_table_mut()
            .ok_or_else(|| anyhow!("`{name}[{idx}]` is not a table"))?;
        set_path(t, rest, value)?;
    }
    Ok(())
}

/// The message of a deserialisation error (`invalid type: ..., expected f64`) and the key path
/// it names (`in \`a.b\``), if any.
fn split_de_error(e: &toml::de::Error) -> (String, Option<String>) {
    let text = e.to_string();
    let mut reason = Vec::new();
    let mut path = None;
    for line in text.lines() {
        match line.strip_prefix("in `").and_then(|r| r.strip_suffix('`')) {
            Some(p) => path = Some(p.to_string()),
            None if !line.trim().is_empty() => reason.push(line.trim()),
            None => {}
        }
    }
    // Say what the user writes, not the Rust type.
    let mut reason = reason
        .join("; ")
        .replace("expected f64", "expected a number")
        .replace("expected i64", "expected a whole number");
    while let Some(i) = reason.find("struct Raw") {
        let end = reason[i + 10..]
            .find(|c: char| !c.is_alphanumeric())
            .map_or(reason.len(), |e| i + 10 + e);
        reason.replace_range(i..end, "a table");
    }
    (reason, path)
}

/// The key and reason of a value of the wrong type. Serde's path has no array indices
/// (`vehicle.magnets.mass`), so each entry of the array it goes through is tried alone to
/// find the one at fault (`vehicle.magnets[3].mass`).
fn type_problem(doc: &toml::Table, e: &toml::de::Error) -> (String, String) {
    fn first_bad<T: serde::de::DeserializeOwned>(items: &[toml::Value]) -> Option<(usize, toml::de::Error)> {
        items
            .iter()
            .enumerate()
            .find_map(|(i, v)| v.clone().try_into::<T>().err().map(|e| (i, e)))
    }
    let (reason, path) = split_de_error(e);
    let Some(path) = path else {
        return ("(scenario)".into(), reason);
    };
    type FindBad = fn(&[toml::Value]) -> Option<(usize, toml::de::Error)>;
    let arrays: [(&str, FindBad); 6] = [
        ("guideway.spans", first_bad::<RawSpan>),
        ("vehicle.forces", first_bad::<RawForce>),
        ("vehicle.bogies", first_bad::<RawBogie>),
        ("vehicle.magnets", first_bad::<RawMagnet>),
        ("vehicle.magnet_rows", first_bad::<RawMagnetRow>),
        ("vehicle.springs", first_bad::<RawSpring>),
    ];
    for (array, find) in arrays {
        if path != array && !path.starts_with(&format!("{array}.")) {
            continue;
        }
        let (table, name) = array.split_once('.').expect("dotted");
        let items = doc
            .get(table)
            .and_then(|t| t.get(name))
            .and_then(|a| a.as_array());
        if let Some((i, e)) = items.and_then(|a| find(a)) {
            let (reason, inner) = split_de_error(&e);
            let key = match inner {
                Some(field) => format!("{array}[{i}].{field}"),
                None => format!("{array}[{i}]"),
            };
            return (key, reason);
        }
    }
    (path, reason)
}

/// Report keys not in [`KEYS`], suggesting the closest known key.
fn check_keys(v: &toml::Value, prefix: &str, problems: &mut Vec<(String, String)>) {
    let toml::Value::Table(t) = v else { return };
    for (k, val) in t {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        let is_leaf = KEYS.iter().any(|d| d.key == path);
        let is_table = KEYS
            .iter()
            .any(|d| d.key.starts_with(&format!("{path}.")) || d.key.starts_with(&format!("{path}[].")));
        if !is_leaf && !is_table {
            let suggestion = closest(&path);
            problems.push((
                path.clone(),
                format!(
                    "unknown key{}",
                    suggestion
                        .map(|s| format!(" (did you mean `{s}`?)"))
                        .unwrap_or_default()
                ),
            ));
            continue;
        }
        if is_leaf {
            continue;
        }
        let is_array = KEYS.iter().any(|d| d.key.starts_with(&format!("{path}[].")));
        match val {
            toml::Value::Table(_) if !is_array => check_keys(val, &path, problems),
            toml::Value::Array(items) if is_array => {
                for (i, item) in items.iter().enumerate() {
                    let toml::Value::Table(tt) = item else {
                        problems.push((format!("{path}[{i}]"), "expected a table".into()));
                        continue;
                    };
                    for kk in tt.keys() {
                        let p = format!("{path}[].{kk}");
                        if !KEYS.iter().any(|d| d.key == p) {
                            let s = closest(&p)
                                .map(|s| format!(" (did you mean `{}`?)", s.replace("[]", &format!("[{i}]"))))
                                .unwrap_or_default();
                            problems.push((format!("{path}[{i}].{kk}"), format!("unknown key{s}")));
                        }
                    }
                }
            }
            _ if is_array => {
                let why = format!("expected an array of tables ([[{path}]] sections)");
                problems.push((path, why));
            }
            _ => problems.push((path, "expected a table".into())),
        }
    }
}

fn closest(key: &str) -> Option<&'static str> {
    let best = KEYS.iter().map(|d| (levenshtein(key, d.key), d.key)).min()?;
    (best.0 <= 3.max(key.len() / 3)).then_some(best.1)
}

fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != *cb))
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The fields of a magnet, in the order of [`MagnetInput::keys`].
const MAGNET_FIELDS: [&str; 7] = ["bogie", "x", "y", "mass", "stiffness", "damping", "length"];

fn field_index(field: &str) -> usize {
    MAGNET_FIELDS
        .iter()
        .position(|f| *f == field)
        .expect("a magnet field")
}

/// One magnet of the vehicle as the file gives it, and the file's key of each of its fields.
struct MagnetInput {
    magnet: RawMagnet,
    /// Keys in [`MAGNET_FIELDS`] order.
    keys: [String; 7],
}

struct Validator {
    problems: Vec<(String, String)>,
    defaults: Vec<String>,
    /// The file's key of every span after `{ count, length }` entries are expanded.
    span_keys: Vec<String>,
    /// The file's key of a value of the expanded vehicle that the file gives elsewhere
    /// (`vehicle.magnets[7].x` -> `vehicle.magnet_rows[1].x[1]`, `vehicle.springs[2].stiffness`
    /// -> `vehicle.spring_defaults.stiffness`).
    file_keys: HashMap<String, String>,
}

impl Validator {
    fn bad(&mut self, key: impl Into<String>, reason: impl Into<String>) {
        // A field shared by a row of magnets is reported once.
        let p = (key.into(), reason.into());
        if !self.problems.contains(&p) {
            self.problems.push(p);
        }
    }
    /// A required value that a defaults table (`vehicle.magnet_defaults`, ...) may also give.
    fn required_or_shared(&mut self, key: &str, v: Option<f64>, table: &str) -> f64 {
        v.unwrap_or_else(|| {
            self.bad(key, format!("is required (here or in {table})"));
            f64::NAN
        })
    }

    /// The magnets in output order (`gap_1` first): the `[[vehicle.magnets]]` entries, or the
    /// `[[vehicle.magnet_rows]]` expanded row by row and in list order within a row; fields
    /// left out taken from `[vehicle.magnet_defaults]`. Each with the file's key of its fields.
    fn magnet_inputs(
        &mut self,
        magnets: Option<Vec<RawMagnet>>,
        rows: Option<Vec<RawMagnetRow>>,
        shared: Option<RawMagnetDefaults>,
    ) -> Vec<MagnetInput> {
        let shared = shared.unwrap_or_default();
        let fill = |input: &mut MagnetInput| {
            let m = &mut input.magnet;
            for (field, slot, value) in [
                ("mass", &mut m.mass, shared.mass),
                ("stiffness", &mut m.stiffness, shared.stiffness),
                ("damping", &mut m.damping, shared.damping),
                ("length", &mut m.length, shared.length),
            ] {
                if slot.is_none() && value.is_some() {
                    *slot = value;
                    input.keys[field_index(field)] = format!("vehicle.magnet_defaults.{field}");
                }
            }
        };
        let mut out = Vec::new();
        if magnets.is_some() && rows.is_some() {
            self.bad(
                "vehicle.magnet_rows",
                "give the magnets either as [[vehicle.magnets]] or as [[vehicle.magnet_rows]], not both",
            );
        }
        if let Some(ms) = magnets {
            for (i, magnet) in ms.into_iter().enumerate() {
                let mut input = MagnetInput {
                    magnet,
                    keys: MAGNET_FIELDS.map(|f| format!("vehicle.magnets[{i}].{f}")),
                };
                fill(&mut input);
                out.push(input);
            }
            return out;
        }
        let Some(rows) = rows else { return out };
        self.file_keys
            .insert("vehicle.magnets".into(), "vehicle.magnet_rows".into());
        for (r, row) in rows.into_iter().enumerate() {
            let key = |f: &str| format!("vehicle.magnet_rows[{r}].{f}");
            let fields = [
                ("x", &row.x),
                ("y", &row.y),
                ("mass", &row.mass),
                ("stiffness", &row.stiffness),
                ("damping", &row.damping),
                ("length", &row.length),
            ];
            let lists: Vec<(&str, usize)> = fields
                .iter()
                .filter_map(|(f, v)| match v {
                    Some(Numbers::Many(xs)) => Some((*f, xs.len())),
                    _ => None,
                })
                .collect();
            if let Some((f, _)) = lists.iter().find(|(_, n)| *n == 0) {
                self.bad(key(f), "must list at least one value (one per magnet of the row)");
                continue;
            }
            let n = lists.first().map_or(1, |l| l.1);
            if let Some((f, m)) = lists.iter().find(|(_, m)| *m != n) {
                self.bad(
                    format!("vehicle.magnet_rows[{r}]"),
                    format!(
                        "lists of different lengths: {} has {n} values, {f} has {m}; each list gives one value per magnet of the row",
                        lists[0].0
                    ),
                );
                continue;
            }
            for i in 0..n {
                let mut keys = MAGNET_FIELDS.map(&key);
                let mut pick = |field: &str| -> Option<f64> {
                    match fields
                        .iter()
                        .find(|(f, _)| *f == field)
                        .and_then(|(_, v)| v.as_ref())?
                    {
                        Numbers::One(x) => Some(*x),
                        Numbers::Many(xs) => {
                            keys[field_index(field)] = format!("{}[{i}]", key(field));
                            Some(xs[i])
                        }
                    }
                };
                let magnet = RawMagnet {
                    bogie: row.bogie,
                    x: pick("x"),
                    y: pick("y"),
                    mass: pick("mass"),
                    stiffness: pick("stiffness"),
                    damping: pick("damping"),
                    length: pick("length"),
                };
                let mut input = MagnetInput { magnet, keys };
                fill(&mut input);
                out.push(input);
            }
        }
        out
    }
    fn required(&mut self, key: &str, v: Option<f64>) -> f64 {
        match v {
            Some(x) => x,
            None => {
                self.bad(key, "is required");
                f64::NAN
            }
        }
    }
    fn or_default(&mut self, key: &str, v: Option<f64>, default: f64) -> f64 {
        v.unwrap_or_else(|| {
            // A row of magnets shares one entry.
            let entry = format!("{key} = {default}");
            if !self.defaults.contains(&entry) {
                self.defaults.push(entry);
            }
            default
        })
    }
    /// Add the library's findings, except for keys already reported (a missing value is
    /// reported once, as "is required", not again as "got NaN").
    fn absorb(&mut self, c: Checker) {
        for p in c.problems {
            // The library numbers expanded spans; name them as the file does.
            let key = p
                .key
                .strip_prefix("guideway.spans[")
                .and_then(|r| r.strip_suffix(']'))
                .and_then(|i| i.parse::<usize>().ok())
                .and_then(|i| self.span_keys.get(i).cloned())
                .or_else(|| self.file_keys.get(&p.key).cloned())
                .unwrap_or(p.key);
            if !self.problems.iter().any(|(k, _)| *k == key) {
                self.problems.push((key, p.reason));
            }
        }
    }

    fn scenario(&mut self, raw: RawScenario, stem: &str) -> Option<Scenario> {
        let name = raw.name.unwrap_or_else(|| stem.to_string());
        if name.is_empty() || name.contains(['/', '\\']) || name == "." || name == ".." {
            self.bad("name", "must be a plain folder name (no slashes)");
        }
        let g = raw.guideway.unwrap_or_default();
        let spans = self.spans(g.spans);
        let support = match g.support.as_deref() {
            None => {
                self.defaults
                    .push("guideway.support = \"simply_supported\"".into());
                Support::SimplySupported
            }
            Some("continuous") => Support::Continuous,
            Some("simply_supported") => Support::SimplySupported,
            Some(other) => {
                self.bad(
                    "guideway.support",
                    format!("`{other}` is not a support; choose \"continuous\" or \"simply_supported\""),
                );
                Support::SimplySupported
            }
        };
        let section = Section {
            youngs_modulus: self.required("guideway.youngs_modulus", g.youngs_modulus),
            density: self.required("guideway.density", g.density),
            area: self.required("guideway.area", g.area),
            second_moment: self.required("guideway.second_moment", g.second_moment),
        };
        let damping_ratio = self.or_default("guideway.damping_ratio", g.damping_ratio, 0.02);
        let epp = match g.elements_per_span {
            None => {
                self.defaults.push("guideway.elements_per_span = 12".into());
                12
            }
            Some(n) if (1..=10_000).contains(&n) => n as usize,
            Some(n) => {
                self.bad(
                    "guideway.elements_per_span",
                    format!("must be a whole number from 1 to 10000 (got {n})"),
                );
                1
            }
        };
        let max_f = self.or_default("guideway.max_mode_frequency", g.max_mode_frequency, 300.0);
        let guideway = GuidewaySpec {
            spans,
            support,
            section,
            damping_ratio,
            elements_per_span: epp,
            max_mode_frequency: max_f,
        };
        let vehicle = self.vehicle(raw.vehicle, raw.levitation);
        let m = raw.motion.unwrap_or_default();
        let motion = SpeedProfile {
            start: self.or_default("motion.start", m.start, 0.0),
            speed: self.required("motion.speed", m.speed),
            hold_time: self.or_default("motion.hold_time", m.hold_time, 0.0),
            ramp_time: self.or_default("motion.ramp_time", m.ramp_time, 0.0),
        };
        let r = raw.run.unwrap_or_default();
        let duration = self.required("run.duration", r.duration);
        let time_step = self.or_default("run.time_step", r.time_step, 0.0005);
        let output_interval = match r.output_interval {
            Some(v) => v,
            None => {
                // Default 2 ms, but never finer than the time step.
                let v = (0.002 / time_step).round().max(1.0) * time_step;
                self.defaults.push(format!("run.output_interval = {v}"));
                v
            }
        };
        let run = RunSettings {
            duration,
            time_step,
            output_interval,
        };
        // Physical checks are the library's: one set of rules and messages.
        let mut c = Checker::default();
        guideway.validate(&mut c);
        if let Some(v) = &vehicle {
            v.validate(&mut c);
        }
        motion.validate(&mut c);
        run.validate(&mut c);
        self.absorb(c);
        let vehicle = vehicle?;
        self.problems.is_empty().then_some(Scenario {
            name,
            guideway,
            vehicle,
            motion,
            run,
        })
    }

    fn ride(&mut self, raw: Option<RawRide>, base: &std::path::Path) -> RideSettings {
        let r = raw.unwrap_or_default();
        let mut options = RideOptions::default();
        if let Some(w) = r.window {
            match ride_cmd::parse_window(&w) {
                Some(w) => options.window = w,
                None => self.bad(
                    "ride.window",
                    format!("`{w}` is not a window; choose \"hann\", \"hamming\" or \"rectangular\""),
                ),
            }
        }
        if let Some(s) = r.segment {
            if s.is_finite() && s > 0.0 {
                options.segment_s = Some(s);
            } else {
                self.bad(
                    "ride.segment",
                    format!("must be a positive finite number of seconds (got {s})"),
                );
            }
        }
        if let Some(o) = r.overlap {
            if o.is_finite() && (0.0..1.0).contains(&o) {
                options.overlap = o;
            } else {
                self.bad("ride.overlap", format!("must be a fraction in [0, 1) (got {o})"));
            }
        }
        let mut criteria = Vec::new();
        for (i, c) in r.criteria.unwrap_or_default().into_iter().enumerate() {
            let key = format!("ride.criteria[{i}]");
            match (c.file, c.vertices) {
                (Some(_), Some(_)) => self.bad(&key, "give file or vertices, not both"),
                (None, None) => self.bad(&key, "needs file = \"curve.csv\" or vertices = [[f, G], ...]"),
                (Some(f), None) => match ride_cmd::load_criterion_file(&base.join(&f)) {
                    Ok(mut crit) => {
                        if let Some(n) = c.name {
                            crit.curve = LimitCurve::new(n, crit.curve.vertices().to_vec())
                                .expect("vertices already checked");
                        }
                        criteria.push(crit);
                    }
                    Err(e) => self.bad(format!("{key}.file"), format!("{e:#}")),
                },
                (None, Some(vs)) => {
                    let Some(name) = c.name else {
                        self.bad(format!("{key}.name"), "is required for an inline curve");
                        continue;
                    };
                    let mut pairs = Vec::new();
                    for (k, v) in vs.iter().enumerate() {
                        match v.as_slice() {
                            [f, g] => pairs.push((*f, *g)),
                            _ => self.bad(
                                format!("{key}.vertices[{k}]"),
                                "must be a pair [frequency_hz, limit_g2_per_hz]",
                            ),
                        }
                    }
                    if pairs.len() != vs.len() {
                        continue;
                    }
                    match LimitCurve::new(name, pairs) {
                        Ok(curve) => criteria.push(Criterion {
                            curve,
                            source: format!("scenario {key}"),
                        }),
                        Err(e) => {
                            let at = match &e {
                                RideError::NonPositiveFrequency { index, .. }
                                | RideError::NonPositiveLimit { index, .. }
                                | RideError::UnsortedVertex { index, .. } => {
                                    format!("{key}.vertices[{index}]")
                                }
                                _ => format!("{key}.vertices"),
                            };
                            self.bad(at, e.to_string());
                        }
                    }
                }
            }
        }
        RideSettings { options, criteria }
    }

    fn spans(&mut self, raw: Option<Vec<RawSpan>>) -> Vec<f64> {
        let Some(raw) = raw else {
            self.bad("guideway.spans", "is required (list of span lengths in m)");
            return vec![];
        };
        let mut out = Vec::new();
        for (i, s) in raw.into_iter().enumerate() {
            let key = format!("guideway.spans[{i}]");
            match s {
                RawSpan::Length(l) => {
                    out.push(l);
                    self.span_keys.push(key);
                }
                RawSpan::Repeat { count, length } => {
                    if !(1..=100_000).contains(&count) {
                        self.bad(
                            format!("{key}.count"),
                            format!("must be a whole number from 1 to 100000 (got {count})"),
                        );
                        continue;
                    }
                    out.extend(std::iter::repeat_n(length, count as usize));
                    self.span_keys
                        .extend(std::iter::repeat_n(format!("{key}.length"), count as usize));
                }
            }
        }
        out
    }

    fn vehicle(&mut self, raw: Option<RawVehicle>, lev: Option<RawLevitation>) -> Option<Vehicle> {
        let Some(v) = raw else {
            self.bad(
                "vehicle",
                "is required ([vehicle] with kind = \"moving_force\", \"sprung_mass\" or \"maglev\")",
            );
            return None;
        };
        let kind = v.kind.clone().unwrap_or_default();
        let stray = |v: &RawVehicle, allowed: &[&str]| -> Vec<&'static str> {
            let present = [
                ("forces", v.forces.is_some()),
                ("mass", v.mass.is_some()),
                ("stiffness", v.stiffness.is_some()),
                ("damping", v.damping.is_some()),
                ("body", v.body.is_some()),
                ("bogies", v.bogies.is_some()),
                ("magnets", v.magnets.is_some()),
                ("magnet_rows", v.magnet_rows.is_some()),
                ("magnet_defaults", v.magnet_defaults.is_some()),
                ("springs", v.springs.is_some()),
                ("spring_defaults", v.spring_defaults.is_some()),
            ];
            present
                .iter()
                .filter(|(k, p)| *p && !allowed.contains(k))
                .map(|(k, _)| *k)
                .collect()
        };
        let allowed: &[&str] = match kind.as_str() {
            "moving_force" => &["forces"],
            "sprung_mass" => &["mass", "stiffness", "damping"],
            "maglev" => &[
                "body",
                "bogies",
                "magnets",
                "magnet_rows",
                "magnet_defaults",
                "springs",
                "spring_defaults",
            ],
            "" => {
                self.bad(
                    "vehicle.kind",
                    "is required: \"moving_force\", \"sprung_mass\" or \"maglev\"",
                );
                return None;
            }
            other => {
                self.bad("vehicle.kind", format!("`{other}` is not a vehicle kind; choose \"moving_force\", \"sprung_mass\" or \"maglev\""));
                return None;
            }
        };
        for k in stray(&v, allowed) {
            self.bad(
                format!("vehicle.{k}"),
                format!("does not apply to vehicle.kind = \"{kind}\""),
            );
        }
        if kind != "maglev" && lev.is_some() {
            self.bad(
                "levitation",
                format!("does not apply to vehicle.kind = \"{kind}\" (only to \"maglev\")"),
            );
        }
        match kind.as_str() {
            "moving_force" => {
                let forces = v.forces.unwrap_or_default();
                let out = forces
                    .into_iter()
                    .enumerate()
                    .map(|(i, f)| {
                        let o = self.required(&format!("vehicle.forces[{i}].offset"), f.offset);
                        let p = self.required(&format!("vehicle.forces[{i}].force"), f.force);
                        PointForce { offset: o, force: p }
                    })
                    .collect();
                Some(Vehicle::MovingForce(out))
            }
            "sprung_mass" => {
                let mass = self.required("vehicle.mass", v.mass);
                let stiffness = self.required("vehicle.stiffness", v.stiffness);
                let damping = self.or_default("vehicle.damping", v.damping, 0.0);
                Some(Vehicle::SprungMass(SprungMass {
                    mass,
                    stiffness,
                    damping,
                }))
            }
            _ => self.maglev(v, lev.unwrap_or_default()),
        }
    }

    fn maglev(&mut self, mut v: RawVehicle, l: RawLevitation) -> Option<Vehicle> {
        let b = v.body.unwrap_or_default();
        let body = CarBody {
            mass: self.required("vehicle.body.mass", b.mass),
            pitch_inertia: self.required("vehicle.body.pitch_inertia", b.pitch_inertia),
            roll_inertia: self.required("vehicle.body.roll_inertia", b.roll_inertia),
        };
        let bogies: Vec<Bogie> = v
            .bogies
            .unwrap_or_default()
            .into_iter()
            .enumerate()
            .map(|(i, b)| Bogie {
                mass: self.required(&format!("vehicle.bogies[{i}].mass"), b.mass),
                pitch_inertia: self.required(&format!("vehicle.bogies[{i}].pitch_inertia"), b.pitch_inertia),
                roll_inertia: self.required(&format!("vehicle.bogies[{i}].roll_inertia"), b.roll_inertia),
                position: self.required(&format!("vehicle.bogies[{i}].position"), b.position),
            })
            .collect();
        // The range is checked with the vehicle (library); here only what is not an index.
        let index = |s: &mut Self, key: String, b: Option<i64>| -> usize {
            match b {
                None => {
                    s.bad(key, "is required (bogie index from 0)");
                    0
                }
                Some(b) => usize::try_from(b).unwrap_or_else(|_| {
                    s.bad(key, format!("must be a bogie index, numbered from 0 (got {b})"));
                    0
                }),
            }
        };
        let magnets: Vec<Magnet> = self
            .magnet_inputs(v.magnets.take(), v.magnet_rows.take(), v.magnet_defaults.take())
            .into_iter()
            .enumerate()
            .map(|(j, MagnetInput { magnet: m, keys })| {
                for (field, key) in MAGNET_FIELDS.iter().zip(&keys) {
                    let expanded = format!("vehicle.magnets[{j}].{field}");
                    if *key != expanded {
                        self.file_keys.insert(expanded, key.clone());
                    }
                }
                let k = |f: &str| keys[field_index(f)].clone();
                Magnet {
                    bogie: index(self, k("bogie"), m.bogie),
                    x: self.required(&k("x"), m.x),
                    y: self.or_default(&k("y"), m.y, 0.0),
                    mass: self.required_or_shared(&k("mass"), m.mass, "vehicle.magnet_defaults"),
                    stiffness: self.required_or_shared(
                        &k("stiffness"),
                        m.stiffness,
                        "vehicle.magnet_defaults",
                    ),
                    damping: self.or_default(&k("damping"), m.damping, 0.0),
                    length: self.or_default(&k("length"), m.length, 1.0),
                }
            })
            .collect();
        let shared = v.spring_defaults.clone().unwrap_or_default();
        if shared.damping.is_some() && shared.damping_ratio.is_some() {
            self.bad(
                "vehicle.spring_defaults.damping",
                "give damping or damping_ratio, not both",
            );
        }
        let springs: Vec<SecondarySpring> = v
            .springs
            .unwrap_or_default()
            .into_iter()
            .enumerate()
            .map(|(i, s)| {
                let k = |f: &str| format!("vehicle.springs[{i}].{f}");
                let from_defaults = |f: &str| format!("vehicle.spring_defaults.{f}");
                let own_damping = s.damping.is_some() || s.damping_ratio.is_some();
                let (c, z) = if own_damping {
                    (s.damping, s.damping_ratio)
                } else {
                    for (f, given) in [
                        ("damping", shared.damping),
                        ("damping_ratio", shared.damping_ratio),
                    ] {
                        if given.is_some() {
                            self.file_keys.insert(k(f), from_defaults(f));
                        }
                    }
                    (shared.damping, shared.damping_ratio)
                };
                let damping = match (c, z) {
                    (Some(_), Some(_)) if own_damping => {
                        self.bad(k("damping"), "give damping or damping_ratio, not both");
                        SpringDamping::Coefficient(0.0)
                    }
                    // Both in spring_defaults: reported once above.
                    (Some(_), Some(_)) => SpringDamping::Coefficient(0.0),
                    (Some(c), None) => SpringDamping::Coefficient(c),
                    (None, Some(z)) => SpringDamping::Ratio(z),
                    (None, None) => {
                        self.defaults.push(format!("{} = 0", k("damping_ratio")));
                        SpringDamping::Ratio(0.0)
                    }
                };
                let stiffness = match s.stiffness {
                    Some(x) => x,
                    None if shared.stiffness.is_some() => {
                        self.file_keys.insert(k("stiffness"), from_defaults("stiffness"));
                        shared.stiffness.expect("given")
                    }
                    None => self.required_or_shared(&k("stiffness"), None, "vehicle.spring_defaults"),
                };
                SecondarySpring {
                    bogie: index(self, k("bogie"), s.bogie),
                    x: self.required(&k("x"), s.x),
                    y: self.or_default(&k("y"), s.y, 0.0),
                    stiffness,
                    damping,
                }
            })
            .collect();
        let force_law = match l.force_law.as_deref() {
            None => {
                self.defaults.push("levitation.force_law = \"nonlinear\"".into());
                ForceLaw::Nonlinear
            }
            Some("nonlinear") => ForceLaw::Nonlinear,
            Some("linearized") => ForceLaw::Linearized,
            Some("paper") => ForceLaw::Paper,
            Some(o) => {
                self.bad(
                    "levitation.force_law",
                    format!("`{o}` is not a force law; choose \"nonlinear\", \"linearized\" or \"paper\""),
                );
                ForceLaw::Nonlinear
            }
        };
        let g0 = self.or_default("levitation.nominal_gap", l.nominal_gap, 0.00762);
        let lev = Levitation {
            force_law,
            nominal_gap: g0,
            magnet_constant: self.or_default("levitation.magnet_constant", l.magnet_constant, 0.002168),
            proportional_gain: self.or_default(
                "levitation.proportional_gain",
                l.proportional_gain,
                110.0 / 0.0254,
            ),
            derivative_gain: self.or_default("levitation.derivative_gain", l.derivative_gain, 1.5 / 0.0254),
            spread_over_length: l.spread_over_length.unwrap_or_else(|| {
                self.defaults.push("levitation.spread_over_length = false".into());
                false
            }),
            max_gap: self.or_default("levitation.max_gap", l.max_gap, 0.02),
            max_current: self.or_default("levitation.max_current", l.max_current, 100.0),
        };
        let veh = MaglevVehicle {
            body,
            bogies,
            magnets,
            springs,
        };
        Some(Vehicle::Maglev(Box::new(veh), lev))
    }
}

/// Where positions are measured from, printed above the key table.
const COORDINATES: &str = "\
Positions. `x` runs along the guideway in the direction of travel, from its start (the first \
support, x = 0) to its end (the sum of `guideway.spans`); `y` is lateral, positive to the left of \
the vehicle's centre line. Before the start and past the end the ground is rigid and flat: a \
magnet or force there deflects nothing and sees no deflection. The vehicle's *reference point* \
is the point `motion.start` places and the `position` column follows: a maglev's car-body \
centre of gravity, a sprung mass's contact point, the origin of moving forces' offsets. \
`vehicle.bogies[].position` and `vehicle.springs[].x` are measured from the body's centre of \
gravity, `vehicle.magnets[].x` (and `vehicle.magnet_rows[].x`) from the centre of the magnet's \
bogie, every `y` from the centre line. Vehicle displacements are positive upward, guideway \
deflections positive downward.

Compact vehicle. Instead of one `[[vehicle.magnets]]` table per magnet, `[[vehicle.magnet_rows]]` \
gives magnets of one bogie with a list per field (one value per magnet, all lists of a row \
equally long) or one number shared by the row; they are numbered row by row, in list order \
(`gap_1` is the first magnet of the first row). `[vehicle.magnet_defaults]` and \
`[vehicle.spring_defaults]` give a value to every magnet or spring that leaves it out; its own \
value wins. `--set` and `--vary` address keys as the file writes them \
(`vehicle.magnet_rows[0].mass`, `vehicle.magnet_defaults.mass`); `[*]` stands for every entry of \
an array (`vehicle.springs[*].damping_ratio`). `scenarios/odu_compact.toml` is the built-in \
vehicle in this form.

";

/// The scenario reference in Markdown: where positions are measured from, then the key table
/// (the README's copy is tested against this).
pub fn keys_markdown() -> String {
    let mut s = String::from(COORDINATES);
    s.push_str("| key | unit | default | meaning |\n|---|---|---|---|\n");
    for k in KEYS {
        s.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            k.key, k.unit, k.default, k.meaning
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    const MF: &str = r#"
[guideway]
spans = [27.0]
youngs_modulus = 3.498e10
density = 2409.0
area = 0.5203
second_moment = 0.0895
[vehicle]
kind = "moving_force"
forces = [{ offset = 0.0, force = 1e5 }]
[motion]
speed = 20.0
[run]
duration = 1.0
"#;

    fn errs(text: &str, sets: &[&str]) -> String {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        match parse(text, "t.toml", "t", &sets) {
            Ok(_) => String::new(),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn minimal_moving_force_parses_with_defaults() {
        let l = parse(MF, "t.toml", "t", &[]).unwrap();
        assert_eq!(l.scenario.guideway.elements_per_span, 12);
        assert_eq!(l.scenario.run.time_step, 0.0005);
        assert!(l
            .defaults_used
            .iter()
            .any(|d| d.starts_with("guideway.damping_ratio")));
        assert_eq!(l.scenario.name, "t");
    }

    #[test]
    fn every_documented_key_is_accepted_and_every_accepted_key_is_documented() {
        // Documented -> accepted: the unknown-key check passes for every key in KEYS.
        for k in KEYS {
            let text = match k.key.rsplit_once('.') {
                None => format!("{} = 0", k.key),
                Some((table, leaf)) => match table.strip_suffix("[]") {
                    Some(arr) => format!("[[{arr}]]\n{leaf} = 0\n"),
                    None => format!("[{table}]\n{leaf} = 0\n"),
                },
            };
            let v: toml::Value = toml::from_str(&text).unwrap();
            let mut p = Vec::new();
            check_keys(&v, "", &mut p);
            assert!(p.is_empty(), "{}: {p:?}", k.key);
        }
        // Accepted -> documented: serialise a fully populated raw scenario and list its keys.
        let full = RawScenario {
            name: Some("x".into()),
            guideway: Some(RawGuideway {
                spans: Some(vec![RawSpan::Length(1.0)]),
                support: Some("x".into()),
                youngs_modulus: Some(1.0),
                density: Some(1.0),
                area: Some(1.0),
                second_moment: Some(1.0),
                damping_ratio: Some(1.0),
                elements_per_span: Some(1),
                max_mode_frequency: Some(1.0),
            }),
            vehicle: Some(RawVehicle {
                kind: Some("x".into()),
                forces: Some(vec![RawForce {
                    offset: Some(0.0),
                    force: Some(0.0),
                }]),
                mass: Some(1.0),
                stiffness: Some(1.0),
                damping: Some(1.0),
                body: Some(RawBody {
                    mass: Some(1.0),
                    pitch_inertia: Some(1.0),
                    roll_inertia: Some(1.0),
                }),
                bogies: Some(vec![RawBogie {
                    mass: Some(1.0),
                    pitch_inertia: Some(1.0),
                    roll_inertia: Some(1.0),
                    position: Some(1.0),
                }]),
                magnets: Some(vec![RawMagnet {
                    bogie: Some(0),
                    x: Some(1.0),
                    y: Some(1.0),
                    mass: Some(1.0),
                    stiffness: Some(1.0),
                    damping: Some(1.0),
                    length: Some(1.0),
                }]),
                magnet_rows: Some(vec![RawMagnetRow {
                    bogie: Some(0),
                    x: Some(Numbers::Many(vec![1.0, 2.0])),
                    y: Some(Numbers::One(1.0)),
                    mass: Some(Numbers::One(1.0)),
                    stiffness: Some(Numbers::One(1.0)),
                    damping: Some(Numbers::One(1.0)),
                    length: Some(Numbers::One(1.0)),
                }]),
                magnet_defaults: Some(RawMagnetDefaults {
                    mass: Some(1.0),
                    stiffness: Some(1.0),
                    damping: Some(1.0),
                    length: Some(1.0),
                }),
                springs: Some(vec![RawSpring {
                    bogie: Some(0),
                    x: Some(1.0),
                    y: Some(1.0),
                    stiffness: Some(1.0),
                    damping: Some(1.0),
                    damping_ratio: Some(1.0),
                }]),
                spring_defaults: Some(RawSpringDefaults {
                    stiffness: Some(1.0),
                    damping: Some(1.0),
                    damping_ratio: Some(1.0),
                }),
            }),
            levitation: Some(RawLevitation {
                force_law: Some("x".into()),
                nominal_gap: Some(1.0),
                magnet_constant: Some(1.0),
                proportional_gain: Some(1.0),
                derivative_gain: Some(1.0),
                spread_over_length: Some(true),
                max_gap: Some(1.0),
                max_current: Some(1.0),
            }),
            motion: Some(RawMotion {
                start: Some(0.0),
                speed: Some(1.0),
                hold_time: Some(0.0),
                ramp_time: Some(0.0),
            }),
            run: Some(RawRun {
                duration: Some(1.0),
                time_step: Some(1.0),
                output_interval: Some(1.0),
            }),
            ride: Some(RawRide {
                window: Some("x".into()),
                segment: Some(1.0),
                overlap: Some(0.5),
                criteria: Some(vec![RawCriterion {
                    file: Some("x".into()),
                    name: Some("x".into()),
                    vertices: Some(vec![vec![1.0, 1.0]]),
                }]),
            }),
        };
        let v = toml::Value::try_from(&full).unwrap();
        let mut found = Vec::new();
        fn walk(v: &toml::Value, prefix: &str, out: &mut Vec<String>) {
            match v {
                toml::Value::Table(t) => {
                    for (k, x) in t {
                        let p = if prefix.is_empty() {
                            k.clone()
                        } else {
                            format!("{prefix}.{k}")
                        };
                        walk(x, &p, out);
                    }
                }
                toml::Value::Array(a) if a.first().is_some_and(|x| x.is_table()) => {
                    walk(&a[0], &format!("{prefix}[]"), out)
                }
                _ => out.push(prefix.to_string()),
            }
        }
        walk(&v, "", &mut found);
        for k in &found {
            assert!(
                KEYS.iter().any(|d| d.key == k),
                "accepted key {k} is not documented in KEYS"
            );
        }
        assert_eq!(found.len(), KEYS.len(), "{found:?}");
    }

    #[test]
    fn unknown_key_suggests_the_closest() {
        let e = errs(&MF.replace("density", "densty"), &[]);
        assert!(
            e.contains("guideway.densty: unknown key (did you mean `guideway.density`?)"),
            "{e}"
        );
    }

    #[test]
    fn all_problems_reported_at_once_with_keys() {
        let e = errs(
            MF,
            &[
                "guideway.area=-1.0",
                "guideway.spans=[]",
                "guideway.elements_per_span=0",
                "guideway.second_moment=nan",
            ],
        );
        for k in [
            "guideway.area: must be a positive",
            "guideway.spans: must list",
            "guideway.elements_per_span: must be",
            "guideway.second_moment: must be a positive finite number (got NaN)",
        ] {
            assert!(e.contains(k), "missing `{k}` in\n{e}");
        }
    }

    #[test]
    fn syntax_error_names_the_line() {
        let e = errs("[guideway]\nspans = [27.0\n", &[]);
        assert!(e.contains("t.toml") && e.contains("line 2"), "{e}");
    }

    #[test]
    fn set_overrides_and_rejects_bad_values() {
        let l = parse(
            MF,
            "t",
            "t",
            &[
                "guideway.spans=[10.0, 20.0]".into(),
                "guideway.support=\"continuous\"".into(),
            ],
        )
        .unwrap();
        assert_eq!(l.scenario.guideway.spans, vec![10.0, 20.0]);
        assert_eq!(l.scenario.guideway.support, Support::Continuous);
        assert!(errs(MF, &["guideway.support=continuous"]).contains("is not a TOML value"));
        assert!(errs(MF, &["motion.speed"]).contains("expected KEY=VALUE"));
        assert!(errs(MF, &["guideway.spanz=[1.0]"]).contains("did you mean `guideway.spans`"));
        assert!(errs(MF, &["vehicle.forces[3].force=1.0"]).contains("index 3 is out of range"));
        assert!(errs(MF, &["guideway.support=\"roller\""]).contains("is not a support"));
    }

    #[test]
    fn span_repeat_form() {
        let l = parse(
            MF,
            "t",
            "t",
            &["guideway.spans=[{ count = 3, length = 27.0 }, 10.0]".into()],
        )
        .unwrap();
        assert_eq!(l.scenario.guideway.spans, vec![27.0, 27.0, 27.0, 10.0]);
        assert!(
            errs(MF, &["guideway.spans=[{ count = 0, length = 27.0 }]"]).contains("guideway.spans[0].count")
        );
    }

    #[test]
    fn kind_specific_keys_are_checked() {
        let e = errs(MF, &["vehicle.mass=1.0"]);
        assert!(
            e.contains("vehicle.mass: does not apply to vehicle.kind = \"moving_force\""),
            "{e}"
        );
        let e = errs(MF, &["vehicle.kind=\"sprung_mass\""]);
        assert!(
            e.contains("vehicle.mass: is required") && e.contains("vehicle.forces: does not apply"),
            "{e}"
        );
    }

    const ODU_COMPACT: &str = include_str!("../../../scenarios/odu_compact.toml");

    fn maglev_of(l: &Loaded) -> &MaglevVehicle {
        match &l.scenario.vehicle {
            Vehicle::Maglev(v, _) => v,
            _ => panic!("not a maglev"),
        }
    }

    #[test]
    fn compact_odu_expands_to_the_built_in_model() {
        let full = parse(ODU_TOML, "odu.toml", "odu", &[]).unwrap();
        let compact = parse(ODU_COMPACT, "odu_compact.toml", "odu_compact", &[]).unwrap();
        assert_eq!(compact.scenario.name, "odu_compact");
        let renamed = Scenario {
            name: full.scenario.name.clone(),
            ..compact.scenario.clone()
        };
        assert_eq!(renamed, full.scenario);
        assert_eq!(compact.defaults_used, full.defaults_used);
        // The 96 lines of magnet tables are a few lines of rows.
        assert!(ODU_COMPACT.lines().count() * 3 < ODU_TOML.lines().count() * 2);
        assert_eq!(maglev_of(&compact).magnets.len(), 12);
    }

    #[test]
    fn rows_take_lists_and_shared_numbers_and_defaults_only_fill_gaps() {
        // Two rows on a bogie: a list per magnet, one number for the row, defaults for the rest.
        let rows = [
            "vehicle.magnet_rows=[\
             { bogie = 0, x = [-1.5, 0.0, 1.5], y = 0.9, mass = [80.0, 85.0, 90.0] },\
             { bogie = 0, x = [-1.5, 0.0, 1.5], y = -0.9, mass = 88.0, stiffness = 2.0e7 },\
             { bogie = 1, x = [-1.5, 0.0, 1.5, -1.5, 0.0, 1.5], y = [0.9, 0.9, 0.9, -0.9, -0.9, -0.9], mass = 89.8 }]",
            "vehicle.magnet_defaults.length=1.1",
        ];
        let sets: Vec<String> = rows.iter().map(|s| s.to_string()).collect();
        let compact = parse(ODU_COMPACT, "c.toml", "c", &sets).unwrap();
        let m = &maglev_of(&compact).magnets;
        assert_eq!(m.len(), 12);
        let want = |bogie, x, y, mass, stiffness| Magnet {
            bogie,
            x,
            y,
            mass,
            stiffness,
            damping: 2692.0,
            length: 1.1,
        };
        assert_eq!(m[0], want(0, -1.5, 0.9, 80.0, 3.23e7));
        assert_eq!(m[2], want(0, 1.5, 0.9, 90.0, 3.23e7));
        // The row's own stiffness wins over vehicle.magnet_defaults.stiffness.
        assert_eq!(m[3], want(0, -1.5, -0.9, 88.0, 2.0e7));
        assert_eq!(m[5], want(0, 1.5, -0.9, 88.0, 2.0e7));
        assert_eq!(m[6], want(1, -1.5, 0.9, 89.8, 3.23e7));
        assert_eq!(m[11], want(1, 1.5, -0.9, 89.8, 3.23e7));
        // A spring's own damping wins over vehicle.spring_defaults.damping_ratio.
        let l = parse(
            ODU_COMPACT,
            "c.toml",
            "c",
            &["vehicle.springs[2].damping=5000.0".into()],
        )
        .unwrap();
        let s = &maglev_of(&l).springs;
        assert_eq!(s[2].damping, SpringDamping::Coefficient(5000.0));
        assert_eq!(s[1].damping, SpringDamping::Ratio(0.025));
    }

    #[test]
    fn compact_form_problems_name_the_key_the_file_gives() {
        let e = |sets: &[&str]| errs(ODU_COMPACT, sets);
        let cases: &[(&[&str], &str)] = &[
            (
                &["vehicle.magnet_rows[0].y=[0.9, -0.9]"],
                "vehicle.magnet_rows[0]: lists of different lengths: x has 6 values, y has 2",
            ),
            (
                &["vehicle.magnet_rows[1].bogie=5"],
                "vehicle.magnet_rows[1].bogie: bogie 5 does not exist (there are 2 bogies",
            ),
            (&["vehicle.magnet_rows[0].x=[]"], "vehicle.magnet_rows[0].x: must list at least one value"),
            (
                &["vehicle.magnet_rows[0].x=\"front\""],
                "vehicle.magnet_rows[0].x: must be a number or a list of numbers",
            ),
            (
                &["vehicle.magnet_rows[0].mass=[89.8, 89.8, -1.0, 89.8, 89.8, 89.8]"],
                "vehicle.magnet_rows[0].mass[2]: must be a positive finite number (got -1)",
            ),
            (
                &["vehicle.magnet_defaults.stiffness=0.0"],
                "vehicle.magnet_defaults.stiffness: must be a positive finite number (got 0)",
            ),
            (
                &["vehicle.magnet_defaults={ stiffness = 3.23e7 }"],
                "vehicle.magnet_rows[0].mass: is required (here or in vehicle.magnet_defaults)",
            ),
            (
                &["vehicle.magnets=[{ bogie = 0, x = 0.0, mass = 1.0, stiffness = 1.0 }]"],
                "vehicle.magnet_rows: give the magnets either as [[vehicle.magnets]] or as [[vehicle.magnet_rows]], not both",
            ),
            (
                &["vehicle.magnet_rows=[]"],
                "vehicle.magnet_rows: must list at least one magnet",
            ),
            (
                &["vehicle.spring_defaults.damping=1000.0"],
                "vehicle.spring_defaults.damping: give damping or damping_ratio, not both",
            ),
            (
                &["vehicle.spring_defaults.damping_ratio=-0.1"],
                "vehicle.spring_defaults.damping_ratio: must be a finite number >= 0",
            ),
            (
                &["vehicle.magnet_rows[0].colour=1"],
                "vehicle.magnet_rows[0].colour: unknown key",
            ),
        ];
        for (sets, want) in cases {
            let got = e(sets);
            assert!(got.contains(want), "{sets:?}: expected `{want}` in\n{got}");
        }
        // A problem in a shared value is reported once, not once per magnet.
        let got = e(&["vehicle.magnet_defaults.stiffness=0.0"]);
        assert_eq!(got.matches("magnet_defaults.stiffness").count(), 1, "{got}");
        // The compact keys belong to a maglev.
        let got = errs(MF, &["vehicle.magnet_defaults.mass=1.0"]);
        assert!(
            got.contains("vehicle.magnet_defaults: does not apply to vehicle.kind = \"moving_force\""),
            "{got}"
        );
    }

    #[test]
    fn star_index_sets_every_entry_of_an_array() {
        let l = parse(
            ODU_TOML,
            "t",
            "t",
            &["vehicle.springs[*].damping_ratio=0.05".into()],
        )
        .unwrap();
        let springs = &maglev_of(&l).springs;
        assert_eq!(springs.len(), 4);
        assert!(springs.iter().all(|s| s.damping == SpringDamping::Ratio(0.05)));
        // Equal to setting each entry by hand.
        let by_hand: Vec<String> = (0..4)
            .map(|i| format!("vehicle.springs[{i}].damping_ratio=0.05"))
            .collect();
        assert_eq!(parse(ODU_TOML, "t", "t", &by_hand).unwrap().scenario, l.scenario);
        // The array's length is the scenario's after the earlier overrides.
        let l = parse(
            ODU_COMPACT,
            "t",
            "t",
            &[
                "vehicle.magnet_rows=[{ bogie = 0, x = [-1.5, 1.5], y = [0.9, -0.9] }, { bogie = 1, x = [-1.5, 1.5], y = [-0.9, 0.9] }]".into(),
                "vehicle.magnet_rows[*].y=0.5".into(),
            ],
        )
        .unwrap();
        assert!(maglev_of(&l).magnets.iter().all(|m| m.y == 0.5));
        let bad = |sets: &[&str]| errs(ODU_TOML, sets);
        assert!(bad(&["motion[*].speed=1.0"]).contains("`motion` is not an array in the scenario"));
        assert!(bad(&["vehicle.body[*].mass=1.0"]).contains("`body` is not an array"));
        assert!(bad(&["vehicle.springs[*]x=1.0"]).contains("bad index in `springs[*]x`"));
        assert!(bad(&["guideway.spans[*].count=2"]).contains("`spans[0]` is not a table"));
        assert!(errs(ODU_COMPACT, &["vehicle.magnets[*].mass=1.0"])
            .contains("this vehicle gives its magnets as vehicle.magnet_rows"));
    }

    #[test]
    fn built_in_odu_scenario_is_valid() {
        let l = load(None, &[]).unwrap();
        assert_eq!(l.scenario.name, "odu");
        assert_eq!(l.scenario.guideway.spans, vec![27.0; 3]);
    }
}
