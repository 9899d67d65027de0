//! `--param KEY=LO:HI`: the scenario keys a calibration fits, their bounds and the map from the
//! bound-scaled coordinate `t` in `[0, 1]` to `--set` strings.
//!
//! A KEY is any `--set` key (an index `[*]` moves every entry of the array together, as in
//! `maglev sweep --vary`). Keys joined by `;` move together: `KEY=LO:HI; KEY2=LO2:HI2` gives every
//! key `LO + t (HI - LO)` with one `t`, so a linked key may run the other way (`HI2 < LO2`), e.g.
//! a body mass that falls as the bogie masses rise keeps the total.

use super::doc::Doc;
use crate::sweep::float_literal;
use anyhow::{anyhow, bail, Result};

/// One linked key of a parameter and its bounds (scenario units).
#[derive(Debug, Clone, PartialEq)]
pub struct Bound {
    /// Scenario key, as `--set` takes it.
    pub key: String,
    /// Value at `t = 0`.
    pub lo: f64,
    /// Value at `t = 1`.
    pub hi: f64,
}

impl Bound {
    /// The value at the bound-scaled coordinate `t`.
    pub fn at(&self, t: f64) -> f64 {
        self.lo + t * (self.hi - self.lo)
    }
}

/// One fitted parameter: the `;`-linked keys of one `--param`.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// The `--param` argument as given.
    pub arg: String,
    /// The keys; the first names the parameter and has `lo < hi`.
    pub keys: Vec<Bound>,
}

impl Param {
    /// Parse `KEY=LO:HI` or `KEY=LO:HI; KEY2=LO2:HI2; ...`.
    pub fn parse(arg: &str) -> Result<Self> {
        let named = |e: anyhow::Error| anyhow!("--param {arg}: {e:#}");
        let mut keys = Vec::new();
        for part in arg.split(';').map(str::trim) {
            keys.push(bound(part).map_err(named)?);
        }
        let first = &keys[0];
        if first.lo >= first.hi {
            return Err(named(anyhow!(
                "LO must be below HI (got {} >= {}): give the bounds as LO:HI",
                first.lo,
                first.hi
            )));
        }
        for b in &keys[1..] {
            if b.lo == b.hi {
                return Err(named(anyhow!(
                    "{}: the linked bounds are equal ({}): a linked key moves from LO to HI as the first does",
                    b.key,
                    b.lo
                )));
            }
        }
        Ok(Self {
            arg: arg.to_string(),
            keys,
        })
    }

    /// The parameter's name: its first key.
    pub fn name(&self) -> &str {
        &self.keys[0].key
    }

    /// The value of the first key at `t`.
    pub fn value(&self, t: f64) -> f64 {
        self.keys[0].at(t)
    }

    /// The `--set` strings at `t`.
    pub fn sets(&self, t: f64) -> Vec<String> {
        self.keys
            .iter()
            .map(|b| format!("{}={}", b.key, float_literal(b.at(t))))
            .collect()
    }

    /// The bound-scaled coordinate of the scenario's value of the first key (`None`: the key
    /// is not in the scenario file).
    pub fn start(&self, doc: &Doc) -> Result<Option<f64>> {
        let b = &self.keys[0];
        let v = doc
            .numbers(&b.key)
            .map_err(|e| anyhow!("--param {}: {e:#}", self.arg))?;
        Ok(v.first().map(|&x| (x - b.lo) / (b.hi - b.lo)))
    }
}

fn bound(part: &str) -> Result<Bound> {
    let (key, spec) = part
        .split_once('=')
        .ok_or_else(|| anyhow!("expected KEY=LO:HI, e.g. vehicle.body.pitch_inertia=5e4:2e5"))?;
    let key = key.trim();
    if key.is_empty() {
        bail!("missing KEY before `=` (expected KEY=LO:HI)");
    }
    let nums: Vec<&str> = spec.split(':').map(str::trim).collect();
    if nums.len() != 2 {
        bail!("`{}` is not LO:HI (two numbers joined by `:`)", spec.trim());
    }
    let mut x = [0.0; 2];
    for (slot, s) in x.iter_mut().zip(&nums) {
        *slot = s
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| anyhow!("`{s}` is not a finite number"))?;
    }
    Ok(Bound {
        key: key.to_string(),
        lo: x[0],
        hi: x[1],
    })
}

/// Every key of every parameter appears once, and no two reach the same value.
pub fn check_distinct(params: &[Param]) -> Result<()> {
    let (keys, args): (Vec<&str>, Vec<&str>) = params
        .iter()
        .flat_map(|p| p.keys.iter().map(move |b| (b.key.as_str(), p.arg.as_str())))
        .unzip();
    if let Some((i, j)) = crate::sweep::first_overlap(&keys) {
        let (arg, k, k2) = (args[i], keys[i], keys[j]);
        bail!("--param {arg}: {k} sets the same value as {k2} of another --param (or of this one); fit each value once");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(arg: &str) -> String {
        format!("{:#}", Param::parse(arg).unwrap_err())
    }

    #[test]
    fn bounds_and_linked_keys() {
        let p = Param::parse("a=1:3; b=10:6").unwrap();
        assert_eq!(p.name(), "a");
        assert_eq!(p.sets(0.5), ["a=2.0", "b=8.0"]);
        assert_eq!(p.value(1.0), 3.0);
        assert!(err("a=3:1").contains("--param a=3:1: LO must be below HI"));
        assert!(err("a=1:1").contains("LO must be below HI"));
        assert!(err("a=x:1").contains("`x` is not a finite number"));
        assert!(err("a=1:2:3").contains("is not LO:HI"));
        assert!(err("a").contains("expected KEY=LO:HI"));
        assert!(err("a=1:2; b=4:4").contains("linked bounds are equal"));
        let twice = [
            Param::parse("v.s[*].k=1:2").unwrap(),
            Param::parse("v.s[0].k=1:2").unwrap(),
        ];
        assert!(format!("{:#}", check_distinct(&twice).unwrap_err()).contains("sets the same value"));
    }

    #[test]
    fn literals_read_back_exactly() {
        for v in [0.1, 1.0 / 3.0, 1e-7, 2.5e6, -4.37] {
            let t: toml::Table = toml::from_str(&format!("v = {}", float_literal(v))).unwrap();
            assert_eq!(t["v"].as_float(), Some(v));
        }
    }
}
