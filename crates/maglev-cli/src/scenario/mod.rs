//! Scenario files: TOML -> raw mirror (unknown keys rejected) -> validated model input.
//!
//! | module | holds |
//! |---|---|
//! | [`keys`] | every scenario key with its unit, default and meaning: the one definition of the defaults, `maglev keys` and the README's table |
//! | `raw` | the serde mirror of the file (stage 1) |
//! | `set` | `--set KEY=VALUE` overrides on the TOML document |
//! | `structure` | unknown keys and wrong types, named by key |
//! | `validate` | values, defaults and cross-field rules (stage 2) to the library's `Scenario` |

pub mod keys;
mod raw;
mod set;
mod structure;
mod table_file;
#[cfg(test)]
mod tests;
mod validate;

pub use keys::{default_of, keys_markdown, KeyDefault, KeyDoc, KEYS};

use crate::ride::settings::RideSettings;
use anyhow::{anyhow, Result};
use maglev_core::scenario::Scenario;
use raw::RawScenario;
pub(crate) use set::apply_set;
pub(crate) use structure::levenshtein;
use structure::{check_keys, type_problem};
use validate::Validator;

/// The built-in ODU scenario, shipped as `scenarios/odu.toml`.
pub const ODU_TOML: &str = include_str!("../../../../scenarios/odu.toml");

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
    /// `run.record`: the patterns of the columns written (`None`: the default of
    /// [`crate::output::select`]).
    pub record: Option<Vec<crate::output::select::Pattern>>,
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

/// The folder that files named in a scenario (criterion curves, surface files) are relative to: the scenario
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

/// Parse scenario text with overrides; the files it names (criterion curves, surface profiles,
/// PSD tables) are found relative to the current folder.
pub fn parse(text: &str, source: &str, stem: &str, sets: &[String]) -> Result<Loaded> {
    parse_in(text, source, stem, sets, std::path::Path::new("."))
}

/// As [`parse`], with the files it names (`ride.criteria[].file`, `guideway.profile_file`,
/// `guideway.irregularity.file`) relative to `base`.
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

/// The scenario text as a TOML document with the overrides `sets` applied (not checked
/// further: [`check_structure`] does that).
pub(crate) fn document(text: &str, source: &str, sets: &[String]) -> Result<toml::Table> {
    let mut doc: toml::Table =
        toml::from_str(text).map_err(|e| anyhow!("{source}: {}", e.to_string().trim_end()))?;
    for s in sets {
        apply_set(&mut doc, s).map_err(|e| anyhow!("--set {s}: {e}"))?;
    }
    Ok(doc)
}

/// Stage 1: TOML text and overrides to the raw mirror.
fn parse_raw(text: &str, source: &str, sets: &[String]) -> Result<RawScenario> {
    let doc = document(text, source, sets)?;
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
    let mut v = Validator::default();
    let ride = v.ride(raw.ride.take(), base);
    let record = raw.run.as_mut().and_then(|r| r.record.take());
    let scenario = v.scenario(raw, stem, base);
    let record = v.record(record, scenario.as_ref());
    v.note_implausible();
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
        record,
    })
}
