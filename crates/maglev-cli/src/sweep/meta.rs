//! `sweep.json`: what a table is (scenario, grid, shard, options) and what it found, with the
//! fingerprints that `maglev sweep merge` compares.

use super::grid::{Axis, Grid, Shard};
use super::study::Basis;
use serde::{Deserialize, Serialize};

/// Identifies the layout of `sweep.json` and `sweep.csv`.
pub(crate) const FORMAT: &str = "maglev-sweep/1";

/// `sweep.json`: what the table is (scenario, grid, shard) and what it found.
#[derive(Serialize, Deserialize, Clone)]
pub(super) struct Meta {
    pub(super) format: String,
    /// False for a shard's partial table.
    pub(super) complete: bool,
    pub(super) shard: Option<Shard>,
    pub(super) software_version: String,
    pub(super) scenario: ScenarioInfo,
    pub(super) options: Options,
    pub(super) grid: GridInfo,
    /// Guideway figures the resonance speeds come from (when motion.speed is varied).
    pub(super) resonance_basis: Option<Basis>,
    #[serde(default)]
    pub(super) table: Option<TableInfo>,
    #[serde(default)]
    pub(super) study: Option<serde_json::Value>,
    /// With `--stats`: the statistics over one key.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) stats: Option<serde_json::Value>,
}

#[derive(Serialize, Deserialize, Clone)]
pub(super) struct ScenarioInfo {
    pub(super) name: String,
    pub(super) source: String,
    /// Scenario text, file stem, --set overrides, options and software version, hashed.
    pub(super) fingerprint: String,
    pub(super) sets: Vec<String>,
}

#[derive(Serialize, Deserialize, Clone, PartialEq)]
pub(super) struct Options {
    pub(super) allow_unstable: bool,
}

#[derive(Serialize, Deserialize, Clone)]
pub(super) struct GridInfo {
    pub(super) order: String,
    pub(super) size: usize,
    /// Keys and values, hashed.
    pub(super) fingerprint: String,
    pub(super) axes: Vec<Axis>,
}

#[derive(Serialize, Deserialize, Clone)]
pub(super) struct TableInfo {
    pub(super) runs: usize,
    pub(super) columns: usize,
    pub(super) ok: usize,
    pub(super) failed: usize,
    pub(super) invalid: usize,
    pub(super) error: usize,
    /// SHA-256 of `sweep.csv` as written (absent when no `sweep.csv` is written, and in tables
    /// of versions before it was recorded): `maglev sweep merge` checks it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) csv_sha256: Option<String>,
}

/// FNV-1a, 64 bit, of the parts separated by NUL: a stable fingerprint (not a security hash).
pub(super) fn fingerprint(parts: &[&str]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in parts {
        for b in p.bytes().chain(std::iter::once(0)) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

pub(super) fn grid_fingerprint(g: &Grid) -> String {
    let mut parts = Vec::new();
    for a in &g.axes {
        parts.push(a.key.as_str());
        if a.linked {
            parts.push("\u{2}linked");
        }
        for v in &a.values {
            parts.push(v.literal.as_str());
            parts.push(v.text.as_str());
        }
        parts.push("\u{1}");
    }
    fingerprint(&parts)
}
