//! `--set KEY=VALUE` overrides, applied to the TOML document before it is read.

use anyhow::{anyhow, bail, Result};

/// Apply `key.path=VALUE` (VALUE a TOML literal) to the document. An index `[*]` stands for
/// every entry of the array (`vehicle.springs[*].damping_ratio=0.05`).
pub(crate) fn apply_set(doc: &mut toml::Table, s: &str) -> Result<()> {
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
