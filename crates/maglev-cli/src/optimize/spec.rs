//! `--param`, `--constraint` and the metric names: parsing, and the checks made against the
//! scenario before anything runs.

use super::search::Bounds;
use crate::scenario;
use crate::sweep::float_literal;
use anyhow::{anyhow, bail, Result};

/// One `--param`: the keys it sets (one value for all) and its bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// The keys, as `--set` takes them (`[*]` allowed), in the order given.
    pub keys: Vec<String>,
    /// The bounds and scale.
    pub bounds: Bounds,
}

impl Param {
    /// The parameter's name in tables and pages: its keys joined by `+`.
    pub fn name(&self) -> String {
        self.keys.join("+")
    }

    /// Parse `KEY[+KEY...]=LO:HI[:log]`.
    pub fn parse(arg: &str) -> Result<Self> {
        let (key, spec) = arg
            .split_once('=')
            .ok_or_else(|| anyhow!("--param {arg}: expected KEY=LO:HI or KEY=LO:HI:log, e.g. 'vehicle.springs[*].damping_ratio=0.01:0.3'"))?;
        let name = key.trim();
        let keys: Vec<String> = name.split('+').map(|k| k.trim().to_string()).collect();
        if keys.iter().any(String::is_empty) {
            bail!("--param {arg}: missing KEY before `=` (keys joined by `+` must all be named)");
        }
        let parts: Vec<&str> = spec.split(':').map(str::trim).collect();
        let log = match parts.as_slice() {
            [_, _] => false,
            [_, _, "log"] => true,
            [_, _, other] => {
                bail!("--param {name}: `{other}` is not a scale (expected KEY=LO:HI or KEY=LO:HI:log)")
            }
            _ => bail!("--param {name}: `{spec}` is not LO:HI (expected KEY=LO:HI or KEY=LO:HI:log)"),
        };
        let number = |s: &str, what: &str| -> Result<f64> {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| anyhow!("--param {name}: {what} `{s}` is not a finite number"))
        };
        let lo = number(parts[0], "LO")?;
        let hi = number(parts[1], "HI")?;
        if lo >= hi {
            bail!("--param {name}: LO {lo} is not below HI {hi} (expected LO < HI)");
        }
        if log && lo <= 0.0 {
            bail!("--param {name}: a log scale needs LO > 0 (got {lo})");
        }
        Ok(Self {
            keys,
            bounds: Bounds { lo, hi, log },
        })
    }

    /// `--set` strings giving every key the value `v` (written so that it reads back exactly).
    pub fn sets(&self, v: f64) -> Vec<String> {
        self.keys
            .iter()
            .map(|k| format!("{k}={}", float_literal(v)))
            .collect()
    }
}

/// Whether a constraint bounds its metric from above or from below.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    /// `METRIC<=VALUE`.
    AtMost,
    /// `METRIC>=VALUE`.
    AtLeast,
}

/// One `--constraint`.
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// The metric.
    pub metric: String,
    /// Its sense.
    pub sense: Sense,
    /// The limit, in the metric's unit.
    pub limit: f64,
}

impl Constraint {
    /// Parse `METRIC<=VALUE` or `METRIC>=VALUE`.
    pub fn parse(arg: &str) -> Result<Self> {
        let (metric, sense, value) = if let Some((m, v)) = arg.split_once("<=") {
            (m, Sense::AtMost, v)
        } else if let Some((m, v)) = arg.split_once(">=") {
            (m, Sense::AtLeast, v)
        } else {
            bail!("--constraint {arg}: expected METRIC<=VALUE or METRIC>=VALUE, e.g. 'min_gap>=0.008'");
        };
        let metric = metric.trim();
        if metric.is_empty() {
            bail!("--constraint {arg}: missing METRIC before the comparison");
        }
        let limit = value
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| anyhow!("--constraint {metric}: `{}` is not a finite number", value.trim()))?;
        Ok(Self {
            metric: metric.to_string(),
            sense,
            limit,
        })
    }

    /// The relative violation of `value` (0 when it holds): the excess over the limit divided
    /// by the limit's size (by 1 for a limit of 0).
    pub fn violation(&self, value: f64) -> f64 {
        let excess = match self.sense {
            Sense::AtMost => value - self.limit,
            Sense::AtLeast => self.limit - value,
        };
        let scale = if self.limit == 0.0 { 1.0 } else { self.limit.abs() };
        (excess / scale).max(0.0)
    }

    /// As given: `METRIC<=VALUE`.
    pub fn text(&self) -> String {
        let op = match self.sense {
            Sense::AtMost => "<=",
            Sense::AtLeast => ">=",
        };
        format!("{}{op}{}", self.metric, self.limit)
    }
}

/// The value of `key` in the scenario document (the first entry for `[*]`), if the document
/// holds it.
pub fn lookup<'a>(doc: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let mut cur: Option<&toml::Value> = None;
    for part in key.split('.') {
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => (n, Some(rest.trim_end_matches(']'))),
            None => (part, None),
        };
        let v = match cur {
            None => doc.get(name)?,
            Some(c) => c.as_table()?.get(name)?,
        };
        cur = Some(match index {
            None => v,
            Some("*") => v.as_array()?.first()?,
            Some(i) => v.as_array()?.get(i.parse::<usize>().ok()?)?,
        });
    }
    cur
}

/// Check `param`'s keys against the scenario `text` with the overrides `sets`: each key must
/// hold a number (or be a numeric key left to its default) and take a float at both bounds.
/// Returns the starting value: the scenario's value of the first key, clamped to the bounds,
/// or the middle of the range.
pub fn check_param(text: &str, source: &str, sets: &[String], doc: &toml::Table, p: &Param) -> Result<f64> {
    let mut start = None;
    for key in &p.keys {
        if let Some(v) = lookup(doc, key) {
            let x = match v {
                toml::Value::Float(f) => *f,
                toml::Value::Integer(i) => *i as f64,
                other => bail!(
                    "--param {key}: the key is not numeric (the scenario has {} `{other}`)",
                    other.type_str()
                ),
            };
            start.get_or_insert(x);
        }
        for b in [p.bounds.lo, p.bounds.hi] {
            let mut s = sets.to_vec();
            s.push(format!("{key}={}", float_literal(b)));
            scenario::check_structure(text, source, &s)
                .map_err(|e| anyhow!("--param {key}: {}", format!("{e:#}").trim_end()))?;
        }
    }
    let b = p.bounds;
    Ok(match start {
        Some(x) => x.clamp(b.lo, b.hi),
        None => b.value(0.5),
    })
}

/// The metric names of `columns` closest to `name`: those containing its last part, then the
/// nearest by edit distance; at most 8.
pub fn close_names(name: &str, columns: &[String]) -> Vec<String> {
    let last = name.rsplit('.').next().unwrap_or(name).to_lowercase();
    let mut scored: Vec<(usize, &String)> = columns
        .iter()
        .map(|c| {
            let d = scenario::levenshtein(&name.to_lowercase(), &c.to_lowercase());
            let bonus = if !last.is_empty() && c.to_lowercase().contains(&last) {
                0
            } else {
                1000
            };
            (d + bonus, c)
        })
        .collect();
    scored.sort();
    scored.into_iter().take(8).map(|(_, c)| c.clone()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_parse_and_bad_ones_are_named() {
        let p = Param::parse("a[*].b+c=0.1:2:log").unwrap();
        assert_eq!(p.keys, ["a[*].b", "c"]);
        assert_eq!(
            p.bounds,
            Bounds {
                lo: 0.1,
                hi: 2.0,
                log: true
            }
        );
        assert_eq!(p.sets(0.5), ["a[*].b=0.5", "c=0.5"]);
        let e = |s: &str| format!("{:#}", Param::parse(s).unwrap_err());
        assert!(
            e("k=2:1").contains("--param k: LO 2 is not below HI 1"),
            "{}",
            e("k=2:1")
        );
        assert!(e("k=1:1").contains("not below"));
        assert!(e("k=0:1:log").contains("LO > 0"));
        assert!(e("k=a:1").contains("`a` is not a finite number"));
        assert!(e("k=1:2:lin").contains("not a scale"));
        assert!(e("k=1").contains("not LO:HI"));
        assert!(e("k").contains("expected KEY=LO:HI"));
        assert!(e("a+=1:2").contains("missing KEY"));
    }

    #[test]
    fn constraints_measure_relative_violation() {
        let c = Constraint::parse("min_gap>=0.008").unwrap();
        assert_eq!(c.sense, Sense::AtLeast);
        assert_eq!(c.violation(0.009), 0.0);
        assert!((c.violation(0.006) - 0.25).abs() < 1e-12);
        let c = Constraint::parse("x<=0").unwrap();
        assert_eq!(c.violation(0.5), 0.5);
        assert!(Constraint::parse("x=1").is_err());
        assert!(Constraint::parse("x<=a").is_err());
    }

    #[test]
    fn lookup_follows_indices() {
        let doc: toml::Table = toml::from_str("[v]\nm = 2.0\n[[v.s]]\nk = 3\n[[v.s]]\nk = 4").unwrap();
        assert_eq!(lookup(&doc, "v.m").and_then(|v| v.as_float()), Some(2.0));
        assert_eq!(lookup(&doc, "v.s[*].k").and_then(|v| v.as_integer()), Some(3));
        assert_eq!(lookup(&doc, "v.s[1].k").and_then(|v| v.as_integer()), Some(4));
        assert!(lookup(&doc, "v.s[2].k").is_none());
        assert!(lookup(&doc, "v.q").is_none());
    }

    #[test]
    fn close_names_prefer_the_same_last_part() {
        let cols: Vec<String> = ["ride.iso2631.a_w", "min_gap", "max_gap", "max_abs_body_accel"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(close_names("a_w", &cols)[0], "ride.iso2631.a_w");
        assert_eq!(close_names("min_gapp", &cols)[0], "min_gap");
    }
}
