//! `maglev sweep merge`: the partial tables of `--shard` runs checked (one scenario, one grid,
//! every run once, tables unchanged since written) and joined into the table one machine would
//! have written.

use super::args::MergeArgs;
use super::finish::{finish, print_report};
use super::grid::Grid;
use super::meta::{Meta, FORMAT};
use super::table::{fixed_columns, parse_csv_line, Columns, TableRow, RUN};
use crate::outcome::Outcome;
use crate::output::{sha256_file, Staging};
use anyhow::{anyhow, bail, Context, Result};
use std::collections::{HashMap, HashSet};
use std::io::BufRead;
use std::path::{Path, PathBuf};

/// A shard's table being read.
struct Partial {
    dir: PathBuf,
    header: Vec<String>,
    lines: std::io::Lines<std::io::BufReader<std::fs::File>>,
    line_no: usize,
}

impl Partial {
    fn open(dir: &Path) -> Result<Self> {
        let path = dir.join("sweep.csv");
        let f = std::fs::File::open(&path).with_context(|| {
            format!(
                "{}: cannot read sweep.csv (a complete sweep written with --format parquet cannot be merged)",
                dir.display()
            )
        })?;
        let mut lines = std::io::BufReader::new(f).lines();
        let first = lines
            .next()
            .transpose()?
            .ok_or_else(|| anyhow!("{}: sweep.csv is empty", path.display()))?;
        let header = parse_csv_line(&first).with_context(|| format!("{}: line 1", path.display()))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            header,
            lines,
            line_no: 1,
        })
    }

    fn next_row(&mut self) -> Result<Option<TableRow>> {
        let Some(line) = self.lines.next().transpose()? else {
            return Ok(None);
        };
        self.line_no += 1;
        let at = || format!("{}: sweep.csv line {}", self.dir.display(), self.line_no);
        let fields = parse_csv_line(&line).with_context(at)?;
        if fields.len() != self.header.len() {
            bail!(
                "{}: {} fields where the header has {}",
                at(),
                fields.len(),
                self.header.len()
            );
        }
        let cells: HashMap<String, String> = self.header.iter().cloned().zip(fields).collect();
        let run = cells[RUN]
            .parse()
            .map_err(|_| anyhow!("{}: `{}` is not a run number", at(), cells[RUN]))?;
        Ok(Some(TableRow { run, cells }))
    }
}

/// What differs between the scenarios of two tables, for the merge error.
fn scenario_difference(a: &Meta, b: &Meta) -> String {
    let (x, y) = (&a.scenario, &b.scenario);
    if x.sets != y.sets {
        let show = |s: &[String]| {
            if s.is_empty() {
                "none".to_string()
            } else {
                s.iter()
                    .map(|v| format!("--set {v}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            }
        };
        format!("overrides {} vs {}", show(&x.sets), show(&y.sets))
    } else if a.software_version != b.software_version {
        format!(
            "software version {} vs {}",
            a.software_version, b.software_version
        )
    } else if a.options != b.options {
        format!(
            "--allow-unstable {} vs {}",
            a.options.allow_unstable, b.options.allow_unstable
        )
    } else {
        format!(
            "the scenario text differs: {} from {} vs {} from {}",
            x.name, x.source, y.name, y.source
        )
    }
}

/// `maglev sweep merge`.
pub fn merge(a: &MergeArgs) -> Result<Outcome> {
    let started = std::time::Instant::now();
    let mut metas = Vec::new();
    for d in &a.dirs {
        let path = d.join("sweep.json");
        let text = std::fs::read_to_string(&path).with_context(|| {
            format!(
                "{}: not a sweep output folder (cannot read sweep.json)",
                d.display()
            )
        })?;
        let m: Meta = serde_json::from_str(&text)
            .ok()
            .filter(|m: &Meta| m.format == FORMAT)
            .ok_or_else(|| anyhow!("{}: sweep.json is not a {FORMAT} description", path.display()))?;
        metas.push(m);
    }
    let first = &metas[0];
    for (d, m) in a.dirs.iter().zip(&metas).skip(1) {
        if m.scenario.fingerprint != first.scenario.fingerprint || m.options != first.options {
            bail!(
                "{} and {} come from different scenarios ({}); merge only the shards of one sweep",
                a.dirs[0].display(),
                d.display(),
                scenario_difference(first, m)
            );
        }
        if m.grid.fingerprint != first.grid.fingerprint || m.grid.axes != first.grid.axes {
            let keys = |m: &Meta| {
                m.grid
                    .axes
                    .iter()
                    .map(|x| x.key.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            bail!(
                "{} and {} come from different grids ({} points of {} vs {} points of {}); merge only the shards of one sweep",
                a.dirs[0].display(),
                d.display(),
                first.grid.size,
                keys(first),
                m.grid.size,
                keys(m)
            );
        }
    }
    let grid = Grid::new(first.grid.axes.clone())?;
    let target = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}-sweep", first.scenario.name)));
    refuse_out_over_inputs(&target, &a.dirs)?;
    for (d, m) in a.dirs.iter().zip(&metas) {
        check_table(d, m, true)?;
    }
    // Pass 1: headers, run numbers, coverage; nothing is written before it passes.
    let mut owner: Vec<Option<usize>> = vec![None; grid.len()];
    let mut columns = Columns::default();
    let fixed = fixed_columns(&grid);
    for (i, d) in a.dirs.iter().enumerate() {
        let mut p = Partial::open(d)?;
        if p.header.len() < fixed.len() || p.header[..fixed.len()] != fixed[..] {
            bail!(
                "{}: sweep.csv does not start with the columns {}",
                d.display(),
                fixed.join(",")
            );
        }
        for c in &p.header {
            columns.add(c);
        }
        let mut last = None;
        while let Some(row) = p.next_row()? {
            let r = row.run;
            if r >= grid.len() {
                bail!(
                    "{}: run {r} is outside the grid of {} points",
                    d.display(),
                    grid.len()
                );
            }
            if last.is_some_and(|l| r <= l) {
                bail!("{}: sweep.csv is not in run order at run {r}", d.display());
            }
            last = Some(r);
            for (axis, v) in grid.axes.iter().zip(grid.point(r)) {
                if row.get(&axis.key) != v.text {
                    bail!(
                        "{}: run {r} has {} = {} where the grid has {}",
                        d.display(),
                        axis.key,
                        row.get(&axis.key),
                        v.text
                    );
                }
            }
            if let Some(j) = owner[r] {
                bail!(
                    "run {r} is in both {} and {}: a shard was given twice or shards of different --shard N were mixed",
                    a.dirs[j].display(),
                    d.display()
                );
            }
            owner[r] = Some(i);
        }
    }
    let missing: Vec<usize> = (0..grid.len()).filter(|&r| owner[r].is_none()).collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(|r| r.to_string()).collect();
        let mut hint = String::new();
        let counts: HashSet<usize> = metas.iter().filter_map(|m| m.shard.map(|s| s.count)).collect();
        if counts.len() == 1 && metas.iter().all(|m| m.shard.is_some()) {
            let n = *counts.iter().next().expect("one count");
            let have: HashSet<usize> = metas.iter().filter_map(|m| m.shard.map(|s| s.index)).collect();
            let lacking: Vec<String> = (1..=n)
                .filter(|i| !have.contains(i))
                .map(|i| format!("{i}/{n}"))
                .collect();
            if !lacking.is_empty() {
                hint = format!(
                    " (missing shard{} {})",
                    if lacking.len() == 1 { "" } else { "s" },
                    lacking.join(", ")
                );
            }
        }
        bail!(
            "{} of {} runs are missing{hint}: run {}{}",
            missing.len(),
            grid.len(),
            shown.join(", "),
            if missing.len() > shown.len() { ", ..." } else { "" }
        );
    }
    // Pass 2: write, reading the inputs side by side in run order.
    let staging = Staging::new(&target, a.force)?;
    let header = columns.header(&fixed);
    let mut partials = a
        .dirs
        .iter()
        .map(|d| Partial::open(d))
        .collect::<Result<Vec<_>>>()?;
    let mut heads: Vec<Option<TableRow>> = partials
        .iter_mut()
        .map(Partial::next_row)
        .collect::<Result<Vec<_>>>()?;
    let rows = (0..grid.len()).map(|r| {
        let i = owner[r].expect("coverage checked");
        let row = heads[i]
            .take()
            .filter(|h| h.run == r)
            .ok_or_else(|| anyhow!("{}: sweep.csv changed while merging", a.dirs[i].display()))?;
        heads[i] = partials[i].next_row()?;
        Ok(row)
    });
    let meta = Meta {
        complete: true,
        shard: None,
        table: None,
        study: None,
        stats: None,
        ..first.clone()
    };
    let written = finish(&staging, meta, &header, rows, a.format, None, started)?;
    // A table changed while it was read does not make a result.
    for (d, m) in a.dirs.iter().zip(&metas) {
        check_table(d, m, false)?;
    }
    let dir = staging.commit()?;
    if !a.quiet {
        print_report(&written, &dir, None);
    }
    Ok(Outcome::Ok)
}

/// The shard's `sweep.csv` is the table its `sweep.json` describes (its SHA-256 matches), or
/// the shard was written before the checksum was recorded (with `warn`, a warning says it is
/// not checked).
fn check_table(dir: &Path, m: &Meta, warn: bool) -> Result<()> {
    let Some(want) = m.table.as_ref().and_then(|t| t.csv_sha256.as_deref()) else {
        if !warn {
            return Ok(());
        }
        eprintln!(
            "warning: {}: sweep.json records no checksum of sweep.csv (written by an older maglev); its table is merged unchecked",
            dir.display()
        );
        return Ok(());
    };
    let path = dir.join("sweep.csv");
    let got = sha256_file(&path).with_context(|| format!("{}: cannot read sweep.csv", dir.display()))?;
    if got != want {
        bail!(
            "{}: sweep.csv was changed after the shard wrote it (its SHA-256 is {got}, sweep.json records {want}); rerun that shard or restore its table",
            dir.display()
        );
    }
    Ok(())
}

/// `path` made absolute with its existing part resolved (symbolic links, `..`), for comparing
/// folders that may not exist yet.
fn resolved(path: &Path) -> PathBuf {
    let joined = std::env::current_dir().map_or_else(|_| path.to_path_buf(), |d| d.join(path));
    // `.` and `..` resolved by name first, so that a missing folder before a `..` cannot hide
    // the path.
    let mut abs = PathBuf::new();
    for c in joined.components() {
        match c {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir => {
                abs.pop();
            }
            c => abs.push(c),
        }
    }
    let mut rest = Vec::new();
    let mut base = abs.as_path();
    let root = loop {
        if let Ok(c) = base.canonicalize() {
            break c;
        }
        match (base.parent(), base.file_name()) {
            (Some(p), Some(n)) => {
                rest.push(n.to_os_string());
                base = p;
            }
            _ => break base.to_path_buf(),
        }
    };
    let mut out = root;
    for n in rest.into_iter().rev() {
        out.push(n);
    }
    out
}

/// `--out` must not be an input shard, lie inside one, or hold one: the merge would replace
/// the tables it reads.
fn refuse_out_over_inputs(target: &Path, dirs: &[PathBuf]) -> Result<()> {
    let t = resolved(target);
    for d in dirs {
        let s = resolved(d);
        let how = if t == s {
            "is the input shard"
        } else if t.starts_with(&s) {
            "lies inside the input shard"
        } else if s.starts_with(&t) {
            "holds the input shard"
        } else {
            continue;
        };
        bail!(
            "--out {} {how} {}: the merge would replace a table it reads; choose another --out",
            target.display(),
            d.display()
        );
    }
    Ok(())
}
