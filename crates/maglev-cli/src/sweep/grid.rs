//! The grid of a sweep: `--vary KEY=SPEC` axes, their cartesian product, and `--shard I/N`.
//!
//! Each `--vary` is one dimension of the grid. It may move several keys together: `KEY=SPEC`
//! parts joined by `;` (`--vary 'motion.speed=10,20,40; run.duration=10,5.5,3.5'`) give the
//! values of the same index to every key (a zip, not a product), so all SPECs of one `--vary`
//! have the same number of values. A KEY is any `--set` key; an index `[*]` stands for every
//! entry of the array (`vehicle.springs[*].damping_ratio`), counted in the scenario after the
//! `--set` overrides.
//!
//! A SPEC is a list of TOML literals `a,b,c` (commas inside brackets, braces or quotes do not
//! split) or a numeric range `start:stop:step`. A range holds `start + i*step` for
//! `i = 0, 1, ...` up to and including `stop` when `stop` lies on the grid (to a relative
//! tolerance of 1e-9 of the count); each value is rounded to the decimals written in the SPEC,
//! so `0:0.3:0.1` gives `0, 0.1, 0.2, 0.3` and not `0.30000000000000004`. A range whose three
//! numbers are integers gives integers (for keys such as `guideway.elements_per_span`).

use anyhow::{anyhow, bail, Result};
use serde::{Deserialize, Serialize};

/// Most values one `--vary` may give, and most points a grid may have.
pub const MAX_POINTS: usize = 1_000_000;

/// One value of an axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Value {
    /// TOML literal, as passed to `--set KEY=<literal>`.
    pub literal: String,
    /// The value as the table shows it: a string without its quotes, anything else as written.
    pub text: String,
    /// The value as a number, if it is one.
    pub number: Option<f64>,
}

/// One varied key and its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// Scenario key, exactly as `--set` takes it (e.g. `vehicle.magnets[0].mass`).
    pub key: String,
    /// Values in SPEC order.
    pub values: Vec<Value>,
    /// Moves with the axis before it (a later `;` part of one `--vary`): same value index, no
    /// dimension of its own.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub linked: bool,
}

impl Axis {
    /// Parse `KEY=SPEC`.
    pub fn parse(arg: &str) -> Result<Self> {
        let (key, spec) = arg.split_once('=').ok_or_else(|| {
            anyhow!("expected KEY=SPEC, e.g. motion.speed=10:30:5 or motion.speed=10,20,25")
        })?;
        let key = key.trim();
        if key.is_empty() {
            bail!("missing KEY before `=` (expected e.g. motion.speed=10:30:5)");
        }
        let spec = spec.trim();
        if spec.is_empty() {
            bail!("empty SPEC: give a list a,b,c or a range start:stop:step");
        }
        let items = split_top_level(spec, ',');
        let values = if items.len() == 1 && split_top_level(spec, ':').len() > 1 {
            range(spec)?
        } else {
            if items.iter().any(|i| split_top_level(i, ':').len() > 1) {
                bail!("`{spec}` mixes a list and a range: a SPEC is either a list a,b,c or a range start:stop:step");
            }
            items.iter().map(|i| literal(i)).collect::<Result<Vec<_>>>()?
        };
        Ok(Self {
            key: key.to_string(),
            values,
            linked: false,
        })
    }

    /// Parse one `--vary` argument: `KEY=SPEC`, or `KEY=SPEC; KEY=SPEC; ...` for keys that move
    /// together (every part after the first is [`Axis::linked`]).
    pub fn parse_linked(arg: &str) -> Result<Vec<Self>> {
        let mut axes = Vec::new();
        for part in split_top_level(arg, ';') {
            let mut a = Self::parse(part.trim())?;
            a.linked = !axes.is_empty();
            axes.push(a);
        }
        check_linked(&axes)?;
        Ok(axes)
    }
}

/// Linked axes have as many values as the axis they move with.
fn check_linked(axes: &[Axis]) -> Result<()> {
    for (i, a) in axes.iter().enumerate().filter(|(_, a)| a.linked) {
        let Some(lead) = axes[..i].iter().rev().find(|b| !b.linked) else {
            bail!("`{}` is linked to no key before it", a.key);
        };
        if a.values.len() != lead.values.len() {
            bail!(
                "keys varied together need the same number of values: {} has {}, {} has {}",
                lead.key,
                lead.values.len(),
                a.key,
                a.values.len()
            );
        }
    }
    Ok(())
}

/// Whether two `--set` keys reach a common value: the same path, or one inside the other, with
/// `[*]` (or no index: the whole array) matching any index.
pub(crate) fn overlap(a: &str, b: &str) -> bool {
    let step = |p: &str| match p.split_once('[') {
        Some((name, idx)) => (name.to_string(), Some(idx.trim_end_matches(']').to_string())),
        None => (p.to_string(), None),
    };
    a.split('.').zip(b.split('.')).all(|(x, y)| {
        let ((nx, ix), (ny, iy)) = (step(x), step(y));
        nx == ny
            && match (ix.as_deref(), iy.as_deref()) {
                (None, _) | (_, None) | (Some("*"), _) | (_, Some("*")) => true,
                (Some(i), Some(j)) => i == j,
            }
    })
}

/// The first of `keys` that reaches a value an earlier one reaches ([`overlap`]: the same key
/// too): its index and the index of the earliest such earlier key.
pub(crate) fn first_overlap(keys: &[&str]) -> Option<(usize, usize)> {
    keys.iter()
        .enumerate()
        .find_map(|(i, k)| keys[..i].iter().position(|k2| overlap(k, k2)).map(|j| (i, j)))
}

/// Split at `sep` outside brackets, braces and quotes.
fn split_top_level(s: &str, sep: char) -> Vec<&str> {
    let mut out = Vec::new();
    let (mut depth, mut quote, mut start) = (0i32, None::<char>, 0);
    for (i, c) in s.char_indices() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, c) if c == sep && depth == 0 => {
                out.push(&s[start..i]);
                start = i + c.len_utf8();
            }
            _ => {}
        }
    }
    out.push(&s[start..]);
    out
}

/// One list item: a TOML literal.
fn literal(item: &str) -> Result<Value> {
    let lit = item.trim();
    if lit.is_empty() {
        bail!("empty value in list (two commas in a row, or a comma at an end)");
    }
    let t: toml::Table = toml::from_str(&format!("v = {lit}"))
        .map_err(|_| anyhow!("`{lit}` is not a TOML value (strings need quotes: key='\"text\"')"))?;
    let v = &t["v"];
    let (text, number) = match v {
        toml::Value::String(s) => (s.clone(), None),
        toml::Value::Integer(i) => (lit.to_string(), Some(*i as f64)),
        toml::Value::Float(f) => (lit.to_string(), Some(*f)),
        _ => (lit.to_string(), None),
    };
    Ok(Value {
        literal: lit.to_string(),
        text,
        number,
    })
}

/// A float as a TOML literal that reads back exactly (always with a `.` or an exponent).
pub(crate) fn float_literal(v: f64) -> String {
    format!("{v:?}")
}

/// `start:stop:step`.
fn range(spec: &str) -> Result<Vec<Value>> {
    let parts: Vec<&str> = split_top_level(spec, ':').into_iter().map(str::trim).collect();
    if parts.len() != 3 || parts.iter().any(|p| p.is_empty()) {
        bail!("malformed range `{spec}`: expected start:stop:step, e.g. 10:30:2.5");
    }
    let ints: Option<Vec<i64>> = parts.iter().map(|p| p.parse::<i64>().ok()).collect();
    if let Some(n) = ints {
        let (start, stop, step) = (n[0] as i128, n[1] as i128, n[2] as i128);
        check_direction(spec, (stop - start) as f64, step as f64)?;
        let count = (stop - start) / step + 1;
        check_count(spec, count as f64)?;
        return Ok((0..count)
            .map(|i| {
                let v = start + i * step;
                Value {
                    literal: v.to_string(),
                    text: v.to_string(),
                    number: Some(v as f64),
                }
            })
            .collect());
    }
    let mut x = [0.0; 3];
    for (slot, p) in x.iter_mut().zip(&parts) {
        *slot = p
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| anyhow!("`{p}` is not a finite number in range `{spec}`"))?;
    }
    let [start, stop, step] = x;
    check_direction(spec, stop - start, step)?;
    let k = (stop - start) / step;
    let tol = 1e-9 * k.abs().max(1.0);
    let count = (k + tol).floor() + 1.0;
    check_count(spec, count)?;
    let count = count as usize;
    // Decimals written in the SPEC, unless one of the numbers uses an exponent.
    let decimals = if parts.iter().any(|p| p.contains(['e', 'E'])) {
        None
    } else {
        parts
            .iter()
            .map(|p| p.split_once('.').map_or(0, |(_, f)| f.len()))
            .max()
    };
    Ok((0..count)
        .map(|i| {
            let mut v = start + i as f64 * step;
            if let Some(d) = decimals {
                v = format!("{v:.d$}").parse().expect("formatted float");
            }
            if i + 1 == count && (v - stop).abs() <= tol * step.abs() {
                v = stop;
            }
            if v == 0.0 {
                v = 0.0; // no "-0.0"
            }
            Value {
                literal: float_literal(v),
                text: format!("{v}"),
                number: Some(v),
            }
        })
        .collect())
}

fn check_direction(spec: &str, span: f64, step: f64) -> Result<()> {
    if step == 0.0 {
        bail!("zero step in range `{spec}`: the step must be non-zero");
    }
    if span != 0.0 && span.signum() != step.signum() {
        if step > 0.0 {
            bail!("inverted range `{spec}`: with a positive step, stop must not be below start (the range is empty)");
        }
        bail!("inverted range `{spec}`: with a negative step, stop must not be above start (the range is empty)");
    }
    Ok(())
}

fn check_count(spec: &str, count: f64) -> Result<()> {
    if count > MAX_POINTS as f64 {
        bail!("range `{spec}` has {count:.0} values; at most {MAX_POINTS}");
    }
    Ok(())
}

/// The cartesian product of the axes. Run `i` is row-major: the first axis varies slowest,
/// the last fastest.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Axes in `--vary` order.
    pub axes: Vec<Axis>,
}

impl Grid {
    /// The grid of the `--vary` arguments, each one dimension ([`Axis::parse_linked`]).
    pub fn parse(vary: &[String]) -> Result<Self> {
        let mut axes = Vec::new();
        for v in vary {
            axes.extend(Axis::parse_linked(v).map_err(|e| anyhow!("--vary {v}: {e:#}"))?);
        }
        Self::new(axes)
    }

    /// Check the axes: at least one, no key twice (nor two keys reaching one value, such as
    /// `a[*].b` and `a[0].b`), linked axes as long as the one they move with, at most
    /// [`MAX_POINTS`] points.
    pub fn new(axes: Vec<Axis>) -> Result<Self> {
        if axes.is_empty() {
            bail!("nothing to vary: give at least one --vary KEY=SPEC");
        }
        for (i, a) in axes.iter().enumerate() {
            if axes[..i].iter().any(|b| b.key == a.key) {
                bail!(
                    "--vary {}: the key is varied twice; give all its values in one SPEC",
                    a.key
                );
            }
            if let Some(b) = axes[..i].iter().find(|b| overlap(&a.key, &b.key)) {
                bail!(
                    "--vary {}: overlaps --vary {} (both set the same value); vary each value once",
                    a.key,
                    b.key
                );
            }
        }
        check_linked(&axes)?;
        let mut size: usize = 1;
        for a in axes.iter().filter(|a| !a.linked) {
            size = size
                .checked_mul(a.values.len())
                .filter(|s| *s <= MAX_POINTS)
                .ok_or_else(|| anyhow!("the grid has more than {MAX_POINTS} points; split the study"))?;
        }
        Ok(Self { axes })
    }

    /// Number of points (runs): the product over the dimensions (linked axes add none).
    pub fn len(&self) -> usize {
        self.axes
            .iter()
            .filter(|a| !a.linked)
            .map(|a| a.values.len())
            .product()
    }

    /// The value index on every axis of run `run`; a linked axis takes the index of the axis
    /// it moves with.
    pub fn indices(&self, run: usize) -> Vec<usize> {
        let mut rest = run;
        let mut idx = vec![0; self.axes.len()];
        for (slot, a) in idx.iter_mut().zip(&self.axes).rev() {
            if !a.linked {
                *slot = rest % a.values.len();
                rest /= a.values.len();
            }
        }
        for i in 1..idx.len() {
            if self.axes[i].linked {
                idx[i] = idx[i - 1];
            }
        }
        idx
    }

    /// The values of run `run`, one per axis.
    pub fn point(&self, run: usize) -> Vec<&Value> {
        self.indices(run)
            .iter()
            .zip(&self.axes)
            .map(|(&i, a)| &a.values[i])
            .collect()
    }

    /// `--set` strings of run `run`.
    pub fn sets(&self, run: usize) -> Vec<String> {
        self.point(run)
            .iter()
            .zip(&self.axes)
            .map(|(v, a)| format!("{}={}", a.key, v.literal))
            .collect()
    }
}

/// One dimension of a grid: the keys of one `--vary`.
pub struct Dimension {
    /// The keys, in `--vary` order; the first is not linked.
    pub keys: Vec<String>,
    /// The dimension for display: the keys joined by `; ` as `--vary` takes them, with the
    /// values of the first.
    pub axis: Axis,
}

/// The dimensions of `axes`: each axis with the linked axes that follow it.
pub fn dimensions(axes: &[Axis]) -> Vec<Dimension> {
    let mut out: Vec<Dimension> = Vec::new();
    for a in axes {
        match out.last_mut() {
            Some(d) if a.linked => {
                d.keys.push(a.key.clone());
                d.axis.key = d.keys.join("; ");
            }
            _ => out.push(Dimension {
                keys: vec![a.key.clone()],
                axis: Axis {
                    linked: false,
                    ..a.clone()
                },
            }),
        }
    }
    out
}

/// `--shard I/N`: the I-th (from 1) of N interleaved parts of the grid, the runs with
/// `run % N == I - 1`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Shard {
    /// I, from 1.
    pub index: usize,
    /// N.
    pub count: usize,
}

impl Shard {
    /// Parse `I/N`.
    pub fn parse(s: &str) -> Result<Self> {
        let bad = || anyhow!("--shard {s}: expected I/N with 1 <= I <= N, e.g. --shard 2/8");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 {
            bail!("--shard {s}: N must be at least 1");
        }
        if index == 0 || index > count {
            bail!(
                "--shard {s}: shard index {index} is out of range 1..={count} (shards are numbered from 1)"
            );
        }
        Ok(Self { index, count })
    }

    /// Whether run `run` belongs to this shard.
    pub fn holds(&self, run: usize) -> bool {
        run % self.count == self.index - 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texts(spec: &str) -> Vec<String> {
        Axis::parse(&format!("k={spec}"))
            .unwrap()
            .values
            .into_iter()
            .map(|v| v.text)
            .collect()
    }

    fn err(spec: &str) -> String {
        format!("{:#}", Axis::parse(spec).unwrap_err())
    }

    #[test]
    fn ranges_include_stop_on_the_grid_and_round_to_written_decimals() {
        assert_eq!(texts("0:0.3:0.1"), ["0", "0.1", "0.2", "0.3"]);
        assert_eq!(texts("0:1:0.3"), ["0", "0.3", "0.6", "0.9"]);
        assert_eq!(texts("10:30:5"), ["10", "15", "20", "25", "30"]);
        assert_eq!(texts("30:10:-10"), ["30", "20", "10"]);
        assert_eq!(texts("1.5:1.5:1"), ["1.5"]);
        // Generated as start + i*step, not by accumulation: 1000 steps of 0.001 end exactly at 1.
        let v = Axis::parse("k=0:1:0.001").unwrap().values;
        assert_eq!(v.len(), 1001);
        assert_eq!(v[1000].number, Some(1.0));
        assert_eq!(v[3].number, Some(0.003));
        // Exponent form: no rounding, stop snapped when on the grid.
        let v = Axis::parse("k=1e-3:3e-3:1e-3").unwrap().values;
        assert_eq!(v.len(), 3);
        assert_eq!(v[2].number, Some(3e-3));
    }

    #[test]
    fn integer_ranges_give_integer_literals_and_float_ranges_float_literals() {
        let v = Axis::parse("k=4:8:2").unwrap().values;
        assert_eq!(
            v.iter().map(|v| v.literal.as_str()).collect::<Vec<_>>(),
            ["4", "6", "8"]
        );
        let v = Axis::parse("k=4.0:5:1").unwrap().values;
        assert_eq!(
            v.iter().map(|v| v.literal.as_str()).collect::<Vec<_>>(),
            ["4.0", "5.0"]
        );
    }

    #[test]
    fn lists_are_toml_literals_split_at_top_level_commas() {
        let a = Axis::parse(r#"guideway.spans=[27.0, 27.0],[30.0]"#).unwrap();
        assert_eq!(a.values.len(), 2);
        assert_eq!(a.values[0].literal, "[27.0, 27.0]");
        let a = Axis::parse(r#"guideway.support="continuous", "simply_supported""#).unwrap();
        assert_eq!(a.values[1].text, "simply_supported");
        assert_eq!(a.values[1].literal, "\"simply_supported\"");
        assert_eq!(a.values[1].number, None);
        assert_eq!(texts("20, 25.5"), ["20", "25.5"]);
    }

    #[test]
    fn bad_specs_are_named() {
        assert!(err("k=").contains("empty SPEC"), "{}", err("k="));
        assert!(err("motion.speed").contains("expected KEY=SPEC"));
        assert!(err("=1,2").contains("missing KEY"));
        assert!(
            err("k=30:10:5").contains("inverted range `30:10:5`"),
            "{}",
            err("k=30:10:5")
        );
        assert!(err("k=10:30:-5").contains("inverted range"));
        assert!(err("k=10:30:0").contains("zero step"));
        assert!(err("k=10:30:0.0").contains("zero step"));
        assert!(err("k=10:30").contains("malformed range `10:30`"));
        assert!(err("k=1:2:3:4").contains("malformed range"));
        assert!(err("k=a:2:1").contains("`a` is not a finite number"));
        assert!(err("k=1,,2").contains("empty value in list"));
        assert!(err("k=1,abc").contains("`abc` is not a TOML value"));
        assert!(err("k=1,2:3:1").contains("mixes a list and a range"));
        assert!(err("k=0:1e9:1").contains("at most"));
    }

    #[test]
    fn grid_is_row_major_with_the_first_key_slowest() {
        let g = Grid::new(vec![
            Axis::parse("a=1,2").unwrap(),
            Axis::parse("b=10,20,30").unwrap(),
        ])
        .unwrap();
        assert_eq!(g.len(), 6);
        assert_eq!(g.sets(0), ["a=1", "b=10"]);
        assert_eq!(g.sets(1), ["a=1", "b=20"]);
        assert_eq!(g.sets(3), ["a=2", "b=10"]);
        assert_eq!(g.sets(5), ["a=2", "b=30"]);
        let twice = Grid::new(vec![Axis::parse("a=1").unwrap(), Axis::parse("a=2").unwrap()]);
        assert!(format!("{:#}", twice.unwrap_err()).contains("varied twice"));
        let big = Grid::new(vec![
            Axis::parse("a=1:1000:1").unwrap(),
            Axis::parse("b=1:1001:1").unwrap(),
        ]);
        assert!(format!("{:#}", big.unwrap_err()).contains("more than"));
    }

    fn grid(vary: &[&str]) -> Result<Grid> {
        Grid::parse(&vary.iter().map(|v| v.to_string()).collect::<Vec<_>>())
    }

    #[test]
    fn keys_joined_by_semicolons_move_together() {
        let g = grid(&["a=1,2,3; b=4:6:1"]).unwrap();
        assert_eq!(g.len(), 3, "a zip, not a product");
        assert_eq!(g.sets(0), ["a=1", "b=4"]);
        assert_eq!(g.sets(2), ["a=3", "b=6"]);
        // With another dimension: row-major over the dimensions, linked keys alongside.
        let g = grid(&["c=10,20", "a=1,2,3;b=4,5,6;d=7,8,9"]).unwrap();
        assert_eq!(g.len(), 6);
        assert_eq!(g.sets(4), ["c=20", "a=2", "b=5", "d=8"]);
        let dims = dimensions(&g.axes);
        assert_eq!(dims.len(), 2);
        assert_eq!(dims[1].keys, ["a", "b", "d"]);
        assert_eq!(dims[1].axis.key, "a; b; d");
        assert_eq!(dims[1].axis.values.len(), 3);
        // A `;` inside quotes is part of a string value.
        let g = grid(&[r#"name="x;y","z""#]).unwrap();
        assert_eq!(g.len(), 2);
        assert_eq!(g.axes[0].values[0].text, "x;y");
        // Serialised without the flag when it is false (sweep.json of earlier versions).
        let json = serde_json::to_string(&grid(&["a=1;b=2"]).unwrap().axes).unwrap();
        assert_eq!(json.matches("linked").count(), 1, "{json}");
    }

    #[test]
    fn bad_linked_and_overlapping_keys_are_named() {
        let e = |v: &[&str]| format!("{:#}", grid(v).unwrap_err());
        assert_eq!(
            e(&["a=1,2,3; b=4,5"]),
            "--vary a=1,2,3; b=4,5: keys varied together need the same number of values: a has 3, b has 2"
        );
        assert!(
            e(&["a=1,2;"]).contains("--vary a=1,2;: expected KEY=SPEC"),
            "{}",
            e(&["a=1,2;"])
        );
        assert!(e(&["a=1; a=2"]).contains("varied twice"));
        assert!(e(&["v.s[*].d=1,2", "v.s[0].d=3"]).contains("--vary v.s[0].d: overlaps --vary v.s[*].d"));
        assert!(e(&["v.s=[1.0]", "v.s[0]=3"]).contains("overlaps"));
        for fine in [
            &["v.s[*].d=1", "v.s[*].dr=2"][..],
            &["v.s[0].d=1", "v.s[1].d=2"],
            &["v.mass=1", "v.magnet_defaults.mass=2"],
        ] {
            assert!(grid(fine).is_ok(), "{fine:?}");
        }
        // A linked axis with no dimension before it (a hand-edited sweep.json) is refused.
        let mut a = Axis::parse("a=1").unwrap();
        a.linked = true;
        assert!(format!("{:#}", Grid::new(vec![a]).unwrap_err()).contains("linked to no key"));
    }

    #[test]
    fn shards_partition_the_grid() {
        let shards: Vec<Shard> = (1..=3)
            .map(|i| Shard::parse(&format!("{i}/3")).unwrap())
            .collect();
        for run in 0..10 {
            assert_eq!(shards.iter().filter(|s| s.holds(run)).count(), 1);
        }
        assert!(shards[0].holds(0) && shards[0].holds(3) && shards[2].holds(2));
        for bad in ["0/3", "4/3", "1/0", "x/3", "3", "1/3/4", "-1/3"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        assert!(format!("{:#}", Shard::parse("4/3").unwrap_err()).contains("out of range 1..=3"));
    }
}
