//! The scenario text as an editable document (comments and layout kept): `--set` overrides and
//! fitted values written in place, for the calibrated scenario file.

use anyhow::{anyhow, bail, Result};
use toml_edit::{DocumentMut, Item, Value};

/// An editable scenario document.
pub struct Doc(DocumentMut);

/// One step of a key path: a name and an optional index (`None` inside: `[*]`).
type Step<'a> = (&'a str, Option<Option<usize>>);

fn steps(key: &str) -> Result<Vec<Step<'_>>> {
    key.split('.')
        .map(|p| {
            if p.is_empty() {
                bail!("`{key}` is not a key path (expected e.g. vehicle.body.mass)");
            }
            Ok(match p.split_once('[') {
                Some((n, rest)) => match rest.strip_suffix(']') {
                    Some("*") => (n, Some(None)),
                    Some(i) => (
                        n,
                        Some(Some(i.parse().map_err(|_| anyhow!("bad index in `{p}`"))?)),
                    ),
                    None => bail!("bad index in `{p}`"),
                },
                None => (p, None),
            })
        })
        .collect()
}

fn len(item: &Item) -> usize {
    match item {
        Item::ArrayOfTables(a) => a.len(),
        Item::Value(Value::Array(a)) => a.len(),
        _ => 0,
    }
}

fn number(item: &Item) -> Option<f64> {
    match item {
        Item::Value(Value::Float(f)) => Some(*f.value()),
        Item::Value(Value::Integer(i)) => Some(*i.value() as f64),
        _ => None,
    }
}

impl Doc {
    /// Parse scenario text (`source` names it in messages).
    pub fn parse(text: &str, source: &str) -> Result<Self> {
        text.parse::<DocumentMut>()
            .map(Self)
            .map_err(|e| anyhow!("{source}: {}", e.to_string().trim_end()))
    }

    /// Apply `KEY=VALUE` (a TOML literal), as `--set` does.
    pub fn set(&mut self, s: &str) -> Result<()> {
        let (key, lit) = s
            .split_once('=')
            .ok_or_else(|| anyhow!("--set {s}: expected KEY=VALUE"))?;
        let v: Value = lit
            .trim()
            .parse()
            .map_err(|_| anyhow!("--set {s}: `{}` is not a TOML value", lit.trim()))?;
        self.put(key.trim(), v, None)
            .map_err(|e| anyhow!("--set {s}: {e:#}"))
    }

    /// The numbers at `key` (every entry for `[*]`; empty when the key is not in the document).
    pub fn numbers(&self, key: &str) -> Result<Vec<f64>> {
        let mut items: Vec<&Item> = vec![self.0.as_item()];
        for (name, index) in steps(key)? {
            let mut next = Vec::new();
            for it in items {
                let Some(child) = it.get(name) else { continue };
                match index {
                    None => next.push(child),
                    Some(Some(i)) => next.extend(child.get(i)),
                    Some(None) => next.extend((0..len(child)).filter_map(|i| child.get(i))),
                }
            }
            items = next;
        }
        items
            .into_iter()
            .map(|it| number(it).ok_or_else(|| anyhow!("`{key}` is not a number in the scenario")))
            .collect()
    }

    /// Write `value` at `key`, with `note` as a comment at the end of the line where the key
    /// stands in a table of its own line (not inside an inline table or array).
    pub fn put(&mut self, key: &str, value: Value, note: Option<&str>) -> Result<()> {
        let steps = steps(key)?;
        put_at(self.0.as_item_mut(), &steps, &value, note)
    }

    /// The document's text.
    pub fn text(&self) -> String {
        self.0.to_string()
    }
}

fn put_at(cur: &mut Item, steps: &[Step], value: &Value, note: Option<&str>) -> Result<()> {
    let Some(((name, index), rest)) = steps.split_first() else {
        return Ok(());
    };
    let in_table = matches!(cur, Item::Table(_));
    let table = cur
        .as_table_like_mut()
        .ok_or_else(|| anyhow!("the parent of `{name}` is not a table"))?;
    if rest.is_empty() && index.is_none() {
        let mut v = value.clone();
        match table.get_mut(name) {
            Some(Item::Value(old)) => {
                *v.decor_mut() = old.decor().clone();
            }
            _ => {
                v.decor_mut().set_prefix(" ");
            }
        }
        if let (Some(n), true) = (note, in_table) {
            v.decor_mut().set_suffix(format!("  # {n}"));
        }
        table.insert(name, Item::Value(v));
        return Ok(());
    }
    if index.is_none() && table.get(name).is_none() {
        table.insert(name, Item::Table(toml_edit::Table::new()));
    }
    let child = table
        .get_mut(name)
        .ok_or_else(|| anyhow!("`{name}` is not in the scenario"))?;
    let Some(index) = index else {
        return put_at(child, rest, value, note);
    };
    let n = len(child);
    let picked: Vec<usize> = match index {
        Some(i) if *i < n => vec![*i],
        Some(i) => bail!("`{name}` has {n} entries; index {i} is out of range"),
        None if n == 0 => bail!("`{name}[*]`: `{name}` has no entries"),
        None => (0..n).collect(),
    };
    for i in picked {
        let entry = child.get_mut(i).expect("index in range");
        if rest.is_empty() {
            let mut v = value.clone();
            if let Item::Value(old) = entry {
                *v.decor_mut() = old.decor().clone();
            }
            *entry = Item::Value(v);
        } else {
            put_at(entry, rest, value, note)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "# head\n[vehicle.body]\nmass = 10.0   # ASSUMPTION\n\n[[vehicle.springs]]\nstiffness = 1.0\n\n[[vehicle.springs]]\nstiffness = 2\n\n[guideway]\nspans = [27.0, 27.0]\n";

    #[test]
    fn values_are_read_and_written_in_place() {
        let mut d = Doc::parse(TEXT, "t").unwrap();
        assert_eq!(d.numbers("vehicle.body.mass").unwrap(), [10.0]);
        assert_eq!(d.numbers("vehicle.springs[*].stiffness").unwrap(), [1.0, 2.0]);
        assert_eq!(d.numbers("guideway.spans[1]").unwrap(), [27.0]);
        assert!(d.numbers("vehicle.body.roll_inertia").unwrap().is_empty());
        d.put("vehicle.body.mass", 12.5.into(), Some("calibrated"))
            .unwrap();
        d.put("vehicle.springs[*].stiffness", 3.0.into(), Some("calibrated"))
            .unwrap();
        d.put("vehicle.body.roll_inertia", 7.0.into(), Some("calibrated"))
            .unwrap();
        d.set("guideway.spans[0]=30.0").unwrap();
        let t = d.text();
        assert!(t.starts_with("# head\n"), "{t}");
        assert!(t.contains("mass = 12.5  # calibrated\n"), "{t}");
        assert!(t.contains("roll_inertia = 7.0  # calibrated\n"), "{t}");
        assert_eq!(t.matches("stiffness = 3.0  # calibrated").count(), 2, "{t}");
        assert!(t.contains("spans = [30.0, 27.0]"), "{t}");
        let back: toml::Table = toml::from_str(&t).unwrap();
        assert_eq!(back["vehicle"]["body"]["mass"].as_float(), Some(12.5));
        assert!(d.set("vehicle.springs[5].stiffness=1.0").is_err());
    }
}
