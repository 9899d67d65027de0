//! A sweep for a caller that schedules the runs itself (the Python package: on threads, or as
//! Dask tasks across machines): the grid and its checks as `maglev sweep` makes them, one grid
//! point's row, and the table of `sweep.csv` from rows that arrive in any order. The rows are
//! those of `maglev sweep` (the same code runs each point), so the table is the same cell for
//! cell, in grid order.

use super::grid::Grid;
use super::parquet::{Kind, Kinds};
use super::run::{check_values, run_point, table_row, thread_count, Base, RunRow};
use super::table::{csv_line, fixed_columns, Columns, REASON};
use anyhow::{anyhow, bail, Context, Result};
use rayon::prelude::*;
use std::path::PathBuf;

/// The grid of a sweep over one scenario, checked as `maglev sweep` checks it before it runs.
#[derive(Debug, Clone)]
pub struct Points {
    text: String,
    source: String,
    stem: String,
    dir: PathBuf,
    sets: Vec<String>,
    grid: Grid,
    allow_unstable: bool,
}

/// One finished grid point: its status, reason and summary cells (a run that failed physically
/// or was invalid is a row too). Crosses process boundaries as JSON ([`PointRow::to_json`]).
#[derive(Debug, Clone)]
pub struct PointRow(RunRow);

impl PointRow {
    /// The run number (its place in grid order, from 0).
    pub fn run(&self) -> usize {
        self.0.run
    }

    /// `ok`, `failed`, `invalid` or `error`.
    pub fn status(&self) -> &str {
        &self.0.status
    }

    /// The row as one line of JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(&self.0).expect("a row is plain data")
    }

    /// A row from [`PointRow::to_json`].
    pub fn from_json(text: &str) -> Result<Self> {
        Ok(Self(serde_json::from_str(text).context("not a sweep row")?))
    }
}

/// A typed column of a [`Table`], as `sweep.parquet` types it: INT64 if every cell is an
/// integer, DOUBLE if every cell is a number, BOOLEAN if every cell is `true` or `false`, text
/// otherwise; an empty cell is `None`.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// Integers.
    Int(Vec<Option<i64>>),
    /// Numbers.
    Double(Vec<Option<f64>>),
    /// Booleans.
    Bool(Vec<Option<bool>>),
    /// Text.
    Text(Vec<Option<String>>),
}

/// The table of `sweep.csv`: its header and its rows of cells, in grid order.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names: `run`, the varied keys, `status`, `reason`, the summary columns.
    pub header: Vec<String>,
    /// One row of cells per run, a cell per column (empty where a run has no such value).
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// The table as `sweep.csv` holds it, byte for byte.
    pub fn csv(&self) -> String {
        let mut s = csv_line(self.header.iter().map(String::as_str));
        for r in &self.rows {
            s.push_str(&csv_line(r.iter().map(String::as_str)));
        }
        s
    }

    /// Index of the first metric column: the one after `reason`.
    fn first_metric(&self) -> usize {
        self.header.iter().position(|c| c == REASON).map_or(0, |r| r + 1)
    }

    /// The metric columns: the summary's, after `run`, the varied keys, `status` and `reason`.
    pub fn metrics(&self) -> &[String] {
        &self.header[self.first_metric()..]
    }

    /// The cell of metric `name` in `row` (a row of this table), `None` when `name` is not a
    /// metric column ([`Table::metrics`]: a varied key, `run` or `status` is not one).
    pub fn metric<'a>(&self, row: &'a [String], name: &str) -> Option<&'a str> {
        let first = self.first_metric();
        let c = self.header[first..].iter().position(|m| m == name)?;
        row.get(first + c).map(String::as_str)
    }

    /// The columns with their types ([`Column`]), in header order.
    pub fn columns(&self) -> Vec<(String, Column)> {
        let mut kinds = Kinds::new(self.header.len());
        for r in &self.rows {
            kinds.add(r.iter().map(String::as_str));
        }
        let cells = |c: usize| {
            self.rows
                .iter()
                .map(move |r| Some(r[c].as_str()).filter(|s| !s.is_empty()))
        };
        let parsed = |s: &str, what: &str| anyhow!("cell `{s}` is not {what}");
        kinds
            .resolve()
            .into_iter()
            .enumerate()
            .map(|(c, kind)| {
                // The kinds were found from these very cells, so every parse succeeds.
                let col = match kind {
                    Kind::Int => Column::Int(
                        cells(c)
                            .map(|x| x.map(|s| s.parse().map_err(|_| parsed(s, "an integer")).expect("kind")))
                            .collect(),
                    ),
                    Kind::Double => Column::Double(
                        cells(c)
                            .map(|x| x.map(|s| s.parse().map_err(|_| parsed(s, "a number")).expect("kind")))
                            .collect(),
                    ),
                    Kind::Bool => Column::Bool(cells(c).map(|x| x.map(|s| s == "true")).collect()),
                    Kind::Text => Column::Text(cells(c).map(|x| x.map(str::to_string)).collect()),
                };
                (self.header[c].clone(), col)
            })
            .collect()
    }
}

impl Points {
    /// The grid of `vary` (each a `--vary KEY=SPEC`) over the scenario `text` with the overrides
    /// `sets` (`--set`), `source` and `stem` naming it as [`crate::scenario::read_source`] does
    /// and `dir` the folder the files it names are relative to. Every value's key, literal and
    /// type is checked here, as `maglev sweep` checks them before it runs anything.
    pub fn new(
        text: String,
        source: String,
        stem: String,
        dir: PathBuf,
        sets: Vec<String>,
        vary: &[String],
        allow_unstable: bool,
    ) -> Result<Self> {
        let grid = Grid::parse(vary)?;
        check_values(&text, &source, &sets, &grid)?;
        Ok(Self {
            text,
            source,
            stem,
            dir,
            sets,
            grid,
            allow_unstable,
        })
    }

    /// Number of grid points (runs).
    pub fn len(&self) -> usize {
        self.grid.len()
    }

    /// Whether the grid has no point (never: a grid has at least one axis of one value).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The varied keys, in `--vary` order (the table's columns after `run`).
    pub fn keys(&self) -> Vec<String> {
        self.grid.axes.iter().map(|a| a.key.clone()).collect()
    }

    fn base(&self) -> Base<'_> {
        Base {
            text: &self.text,
            source: &self.source,
            stem: &self.stem,
            dir: &self.dir,
            sets: &self.sets,
            grid: &self.grid,
            allow_unstable: self.allow_unstable,
            series: None,
            psd: false,
        }
    }

    /// Run grid point `run` (from 0, in grid order) as `maglev sweep` runs it.
    pub fn run(&self, run: usize) -> Result<PointRow> {
        if run >= self.len() {
            bail!("run {run} is not a point of this grid of {} runs", self.len());
        }
        run_point(&self.base(), run).map(PointRow)
    }

    /// Run every point of `runs` on `jobs` threads (as `maglev sweep --jobs`: no more than
    /// the runs nor the machine's cores); the rows in the order of `runs`.
    pub fn run_many(&self, runs: &[usize], jobs: Option<u16>) -> Result<Vec<PointRow>> {
        if let Some(&r) = runs.iter().find(|&&r| r >= self.len()) {
            bail!("run {r} is not a point of this grid of {} runs", self.len());
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(thread_count(jobs, runs.len(), true))
            .build()
            .context("cannot start the worker threads")?;
        let base = self.base();
        pool.install(|| {
            runs.par_iter()
                .with_max_len(1)
                .map(|&r| run_point(&base, r).map(PointRow))
                .collect()
        })
    }

    /// The table of `sweep.csv` from the rows of every grid point, given in any order; an
    /// error names the runs missing or given twice (never a silent partial table).
    pub fn table(&self, rows: Vec<PointRow>) -> Result<Table> {
        let n = self.len();
        let mut seen = vec![false; n];
        rows.iter()
            .filter(|r| r.run() < n)
            .for_each(|r| seen[r.run()] = true);
        let missing: Vec<usize> = (0..n).filter(|&r| !seen[r]).collect();
        if !missing.is_empty() {
            bail!(
                "the rows do not make the table of {n} runs:{}",
                list(" missing runs", &missing)
            );
        }
        self.partial_table(rows)
    }

    /// The table of the rows given (in any order), in grid order, without the runs not
    /// given: the header is the one of these rows. For what a broken sweep completed; an error
    /// names a run given twice or not of this grid.
    pub fn partial_table(&self, rows: Vec<PointRow>) -> Result<Table> {
        let n = self.len();
        let mut slots: Vec<Option<RunRow>> = vec![None; n];
        let mut twice = Vec::new();
        for PointRow(r) in rows {
            let run = r.run;
            match slots.get_mut(run) {
                None => bail!("run {run} is not a point of this grid of {n} runs"),
                Some(Some(_)) => twice.push(run),
                Some(slot) => *slot = Some(r),
            }
        }
        if !twice.is_empty() {
            bail!(
                "the rows do not make a table:{}",
                list(" runs given twice", &twice)
            );
        }
        let mut columns = Columns::default();
        for r in slots.iter().flatten() {
            r.cells.iter().for_each(|(c, _)| columns.add(c));
        }
        let header = columns.header(&fixed_columns(&self.grid));
        let rows = slots
            .into_iter()
            .enumerate()
            .filter_map(|(run, r)| r.map(|r| (run, r)))
            .map(|(run, r)| {
                let row = table_row(&self.grid, run, r);
                header.iter().map(|c| row.get(c).to_string()).collect()
            })
            .collect();
        Ok(Table { header, rows })
    }
}

/// ` what: 1, 2, 3` (the first 20), or nothing for no runs.
fn list(what: &str, runs: &[usize]) -> String {
    if runs.is_empty() {
        return String::new();
    }
    let shown: Vec<String> = runs.iter().take(20).map(usize::to_string).collect();
    let more = if runs.len() > 20 {
        format!(" and {} more", runs.len() - 20)
    } else {
        String::new()
    };
    format!("{what}: {}{more};", shown.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn points(vary: &[&str]) -> Points {
        let vary: Vec<String> = vary.iter().map(|s| s.to_string()).collect();
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/moving_force.toml"
        ))
        .expect("scenario");
        Points::new(
            text,
            "moving_force.toml".into(),
            "moving_force".into(),
            ".".into(),
            vec!["run.duration=0.5".into()],
            &vary,
            false,
        )
        .expect("grid")
    }

    /// Rows given in any order make the same table; a missing or repeated run is refused.
    #[test]
    fn the_table_is_in_grid_order_and_whole() {
        let p = points(&["motion.speed=40,80,120"]);
        let rows = p.run_many(&[2, 0, 1], Some(2)).expect("rows");
        let t = p.table(rows.clone()).expect("table");
        assert_eq!(&t.header[..4], ["run", "motion.speed", "status", "reason"]);
        let runs: Vec<&str> = t.rows.iter().map(|r| r[0].as_str()).collect();
        assert_eq!(runs, ["0", "1", "2"]);
        let mut back: Vec<PointRow> = rows
            .iter()
            .map(|r| PointRow::from_json(&r.to_json()).unwrap())
            .collect();
        back.reverse();
        assert_eq!(p.table(back).expect("table"), t);
        let e = p.table(rows[..2].to_vec()).unwrap_err().to_string();
        assert!(e.contains("missing runs: 1"), "{e}");
        let part = p.partial_table(vec![rows[0].clone(), rows[1].clone()]).unwrap();
        assert_eq!(part.rows.len(), 2);
        assert_eq!(part.rows[0][0], "0");
        assert_eq!(part.rows[1][0], "2");
        let mut twice = rows.clone();
        twice.push(rows[0].clone());
        let e = p.table(twice).unwrap_err().to_string();
        assert!(e.contains("runs given twice: 2"), "{e}");
    }

    /// Columns are typed as sweep.parquet types them.
    #[test]
    fn columns_are_typed() {
        let p = points(&["motion.speed=40,80"]);
        let t = p.table(p.run_many(&[0, 1], None).unwrap()).unwrap();
        let cols = t.columns();
        let get = |n: &str| cols.iter().find(|(c, _)| c == n).map(|(_, c)| c.clone()).unwrap();
        assert_eq!(get("run"), Column::Int(vec![Some(0), Some(1)]));
        assert_eq!(get("motion.speed"), Column::Int(vec![Some(40), Some(80)]));
        assert!(matches!(get("status"), Column::Text(_)));
        assert!(matches!(get("reason"), Column::Text(v) if v == [None, None]));
        assert!(matches!(get("simulated_time"), Column::Double(_)));
    }

    /// The metric columns are the summary's alone: a varied key, `run` and `status` are not
    /// metrics.
    #[test]
    fn metrics_are_the_summary_columns() {
        let p = points(&["motion.speed=40,80"]);
        let t = p.table(p.run_many(&[0, 1], None).unwrap()).unwrap();
        assert_eq!(t.metrics(), &t.header[4..]);
        let row = &t.rows[1];
        for fixed in ["run", "motion.speed", "status", "reason"] {
            assert_eq!(t.metric(row, fixed), None, "{fixed}");
        }
        let c = t.header.iter().position(|h| h == "simulated_time").unwrap();
        assert_eq!(t.metric(row, "simulated_time"), Some(row[c].as_str()));
        assert_eq!(t.metric(row, "no_such_metric"), None);
    }

    /// A key the scenario does not have is refused before anything runs.
    #[test]
    fn bad_values_are_refused_first() {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/moving_force.toml"
        ))
        .unwrap();
        let e = Points::new(
            text,
            "f".into(),
            "f".into(),
            ".".into(),
            vec![],
            &["motion.sped=1,2".into()],
            false,
        )
        .unwrap_err();
        assert!(format!("{e:#}").contains("motion.sped"), "{e:#}");
    }
}
