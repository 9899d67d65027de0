//! The sweep table: a run's summary flattened into named cells, the columns seen and their
//! order, rows by column name, and the CSV form (RFC 4180 quoting, one line per row).
//!
//! Column names: nested objects join their keys with `.`, arrays number their elements from 1
//! (as spans and magnets are numbered), so `spans.2.dynamic_amplification`,
//! `dynamic_amplification.2`, `magnets.1.bias_current`. An array of strings is one cell, its
//! items joined by `; `. The columns are `run`, the varied keys in `--vary` order, `status`,
//! `reason`, then every summary column in [`column_order`]: the union over all runs, so rows of
//! failed runs or of scenarios with more spans fit one table (a cell a run does not have is empty).

use super::grid::Grid;
use anyhow::{anyhow, bail, Result};
use serde_json::Value;
use std::cmp::Ordering;
use std::collections::{HashMap, HashSet};

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Ran to the end.
    Ok,
    /// Ran but failed physically (gap closed, levitation lost, no static equilibrium, ...).
    Failed,
    /// The grid point is not a valid scenario (e.g. a negative mass from the range).
    Invalid,
    /// The run stopped on an internal error (a bug): the reason says where.
    Error,
}

impl Status {
    /// As written in the `status` column.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Failed => "failed",
            Status::Invalid => "invalid",
            Status::Error => "error",
        }
    }

    /// Read a `status` cell.
    pub fn parse(s: &str) -> Result<Self> {
        Ok(match s {
            "ok" => Status::Ok,
            "failed" => Status::Failed,
            "invalid" => Status::Invalid,
            "error" => Status::Error,
            _ => bail!("unknown status `{s}`"),
        })
    }
}

/// The summary part of a row: `(column, cell)` pairs.
pub type Cells = Vec<(String, String)>;

/// Flatten a run's `summary.json` into cells, leaving out `status` and `failure` (their content
/// goes to the `status` and `reason` columns, and to `failure.time` / `failure.position`).
pub fn flatten_summary(summary: &Value) -> (Cells, Option<String>) {
    let mut cells = Vec::new();
    let mut reason = None;
    if let Value::Object(m) = summary {
        for (k, v) in m {
            match k.as_str() {
                "status" => {}
                "failure" => {
                    if let Value::Object(f) = v {
                        for (fk, fv) in f {
                            if fk == "reason" {
                                reason = Some(cell(fv));
                            } else {
                                flatten(fv, &format!("failure.{fk}"), &mut cells);
                            }
                        }
                    }
                }
                _ => flatten(v, k, &mut cells),
            }
        }
    }
    (cells, reason)
}

fn flatten(v: &Value, name: &str, out: &mut Cells) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                flatten(x, &format!("{name}.{k}"), out);
            }
        }
        Value::Array(a) if !a.is_empty() && a.iter().all(Value::is_string) => {
            let items: Vec<String> = a.iter().map(cell).collect();
            out.push((name.to_string(), items.join("; ")));
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                flatten(x, &format!("{name}.{}", i + 1), out);
            }
        }
        _ => out.push((name.to_string(), cell(v))),
    }
}

/// A scalar as a cell: numbers in shortest round-trip form, `null` empty, line breaks as spaces.
fn cell(v: &Value) -> String {
    match v {
        Value::Null => String::new(),
        Value::String(s) => one_line(s),
        other => other.to_string(),
    }
}

/// Line breaks become `; ` so that every row is one line.
pub fn one_line(s: &str) -> String {
    s.trim_end()
        .lines()
        .map(str::trim_end)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ")
}

/// Order of summary columns: by `.`-separated segments, numeric segments by value, others
/// by bytes (`spans.2.x` before `spans.10.x`). It depends only on the names, so a table
/// merged from shards has the column order of the single-machine table.
pub fn column_order(a: &str, b: &str) -> Ordering {
    let mut sa = a.split('.');
    let mut sb = b.split('.');
    loop {
        match (sa.next(), sb.next()) {
            (None, None) => return Ordering::Equal,
            (None, Some(_)) => return Ordering::Less,
            (Some(_), None) => return Ordering::Greater,
            (Some(x), Some(y)) => {
                let o = match (x.parse::<u64>(), y.parse::<u64>()) {
                    (Ok(p), Ok(q)) => p.cmp(&q).then_with(|| x.cmp(y)),
                    _ => x.cmp(y),
                };
                if o != Ordering::Equal {
                    return o;
                }
            }
        }
    }
}

/// Quote a field if it holds a comma, a quote, a line break or surrounding spaces.
pub fn csv_field(s: &str) -> std::borrow::Cow<'_, str> {
    if s.contains([',', '"', '\n', '\r']) || s.starts_with(' ') || s.ends_with(' ') {
        format!("\"{}\"", s.replace('"', "\"\"")).into()
    } else {
        s.into()
    }
}

/// One CSV line (with its line break).
pub fn csv_line<'a>(fields: impl IntoIterator<Item = &'a str>) -> String {
    let mut line = String::new();
    for (i, f) in fields.into_iter().enumerate() {
        if i > 0 {
            line.push(',');
        }
        line.push_str(&csv_field(f));
    }
    line.push('\n');
    line
}

/// Split one CSV line (without its line break) into fields.
pub fn parse_csv_line(line: &str) -> Result<Vec<String>> {
    let mut out = Vec::new();
    let mut chars = line.chars().peekable();
    loop {
        let mut f = String::new();
        if chars.peek() == Some(&'"') {
            chars.next();
            loop {
                match chars.next() {
                    Some('"') if chars.peek() == Some(&'"') => {
                        chars.next();
                        f.push('"');
                    }
                    Some('"') => break,
                    Some(c) => f.push(c),
                    None => return Err(anyhow!("unterminated quoted field")),
                }
            }
            match chars.next() {
                None => {
                    out.push(f);
                    return Ok(out);
                }
                Some(',') => out.push(f),
                Some(c) => bail!("unexpected `{c}` after a quoted field"),
            }
        } else {
            loop {
                match chars.next() {
                    None => {
                        out.push(f);
                        return Ok(out);
                    }
                    Some(',') => break,
                    Some(c) => f.push(c),
                }
            }
            out.push(f);
        }
    }
}

/// The columns every table starts with, around the varied keys.
pub(super) const RUN: &str = "run";
pub(super) const STATUS: &str = "status";
pub(super) const REASON: &str = "reason";

/// A row of the table, by column name.
pub(crate) struct TableRow {
    pub(super) run: usize,
    pub(super) cells: HashMap<String, String>,
}

impl TableRow {
    pub(super) fn get(&self, column: &str) -> &str {
        self.cells.get(column).map_or("", String::as_str)
    }
}

/// The summary columns seen so far.
#[derive(Default)]
pub(super) struct Columns {
    seen: HashSet<String>,
}

impl Columns {
    pub(super) fn add(&mut self, name: &str) {
        if !self.seen.contains(name) {
            self.seen.insert(name.to_string());
        }
    }

    /// The full header: the [`fixed_columns`], then the summary columns in order.
    pub(super) fn header(&self, fixed: &[String]) -> Vec<String> {
        let mut h = fixed.to_vec();
        let mut rest: Vec<&String> = self.seen.iter().filter(|c| !fixed.contains(*c)).collect();
        rest.sort_by(|a, b| column_order(a, b));
        h.extend(rest.into_iter().cloned());
        h
    }
}

/// The columns every table starts with: run, the varied keys, status, reason.
pub(super) fn fixed_columns(grid: &Grid) -> Vec<String> {
    std::iter::once(RUN.to_string())
        .chain(grid.axes.iter().map(|a| a.key.clone()))
        .chain([STATUS.to_string(), REASON.to_string()])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn csv_round_trips_awkward_fields() {
        let fields = ["plain", "a,b", "say \"hi\"", "", " padded ", "[27.0, 30.0]", "x"];
        let line = csv_line(fields);
        assert_eq!(parse_csv_line(line.trim_end_matches('\n')).unwrap(), fields);
        assert_eq!(parse_csv_line("").unwrap(), [""]);
        assert_eq!(parse_csv_line("a,").unwrap(), ["a", ""]);
        assert!(parse_csv_line("\"open").is_err());
    }

    #[test]
    fn numeric_segments_sort_by_value() {
        let mut c = vec![
            "spans.10.x",
            "spans.2.x",
            "spans.2",
            "min_gap",
            "dynamic_amplification.1",
        ];
        c.sort_by(|a, b| column_order(a, b));
        assert_eq!(
            c,
            [
                "dynamic_amplification.1",
                "min_gap",
                "spans.2",
                "spans.2.x",
                "spans.10.x"
            ]
        );
    }

    #[test]
    fn summary_flattens_to_named_scalars() {
        let s = json!({
            "status": "failed",
            "failure": {"time": 1.5, "position": 20.0, "reason": "gap closed\nat magnet 3"},
            "spans": [{"span": 1, "dynamic_amplification": 1.25}, {"span": 2, "dynamic_amplification": null}],
            "dynamic_amplification": [1.25, null],
            "defaults_used": ["a = 1", "b = 2"],
            "accel_ok": true,
            "time_steps": 3000,
        });
        let (cells, reason) = flatten_summary(&s);
        assert_eq!(reason.as_deref(), Some("gap closed; at magnet 3"));
        let get = |k: &str| cells.iter().find(|(c, _)| c == k).map(|(_, v)| v.as_str());
        assert_eq!(get("failure.time"), Some("1.5"));
        assert_eq!(get("spans.2.dynamic_amplification"), Some(""));
        assert_eq!(get("spans.1.span"), Some("1"));
        assert_eq!(get("dynamic_amplification.1"), Some("1.25"));
        assert_eq!(get("defaults_used"), Some("a = 1; b = 2"));
        assert_eq!(get("accel_ok"), Some("true"));
        assert_eq!(get("time_steps"), Some("3000"));
        assert_eq!(get("status"), None);
        assert_eq!(get("failure.reason"), None);
    }
}
