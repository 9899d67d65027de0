//! Checks that do not depend on values: unknown keys (with the closest known one) and values of
//! the wrong type, each named by its key.

use super::keys::KEYS;
use super::raw::*;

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
pub(super) fn type_problem(doc: &toml::Table, e: &toml::de::Error) -> (String, String) {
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
    let arrays: [(&str, FindBad); 13] = [
        ("train.cars", first_bad::<RawCar>),
        ("train.couplers", first_bad::<RawCoupler>),
        ("guideway.spans", first_bad::<RawSpan>),
        ("guideway.structures", first_bad::<RawStructure>),
        ("guideway.settlement", first_bad::<RawSupportOffset>),
        ("guideway.steps", first_bad::<RawSupportOffset>),
        ("guideway.features", first_bad::<RawFeature>),
        ("vehicle.forces", first_bad::<RawForce>),
        ("vehicle.bogies", first_bad::<RawBogie>),
        ("vehicle.magnets", first_bad::<RawMagnet>),
        ("vehicle.magnet_rows", first_bad::<RawMagnetRow>),
        ("vehicle.springs", first_bad::<RawSpring>),
        ("motion.segments", first_bad::<RawSegment>),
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
pub(super) fn check_keys(v: &toml::Value, prefix: &str, problems: &mut Vec<(String, String)>) {
    let toml::Value::Table(t) = v else { return };
    for (k, val) in t {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        let is_leaf = KEYS.iter().any(|d| d.key == path);
        let (dot, arr) = (format!("{path}."), format!("{path}[]."));
        let is_table = KEYS
            .iter()
            .any(|d| d.key.starts_with(&dot) || d.key.starts_with(&arr));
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
        let is_array = KEYS.iter().any(|d| d.key.starts_with(&arr));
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
                        // A table within the entry (a magnet's own levitation): its fields
                        // are checked when it is read.
                        let pdot = format!("{p}.");
                        let table = KEYS.iter().any(|d| d.key.starts_with(&pdot));
                        if !table && !KEYS.iter().any(|d| d.key == p) {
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

/// Levenshtein distance of two names (for "did you mean").
pub(crate) fn levenshtein(a: &str, b: &str) -> usize {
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
