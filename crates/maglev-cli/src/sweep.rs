//! `maglev sweep`: run a grid of scenarios in parallel and tabulate every run's summary;
//! `maglev sweep merge`: join the partial tables of `--shard` runs.
//!
//! The table is written in grid order whatever the thread count: every run is single-threaded
//! and deterministic, finished rows are appended to a scratch file in the order they complete,
//! and the table is written from it in grid order at the end. No run's time series stays in
//! memory: per run only its row's offset in the scratch file is kept while the runs go, and, for
//! a complete table, the report's few figures (status, reason, varied values, key metrics).

mod grid;
mod parquet;
mod study;
mod table;

use grid::{Axis, Grid, Shard};
use study::Basis;
use table::{column_order, Status};

use crate::commands::{self, summary_json};
use crate::outcome::Outcome;
use crate::output::{sha256_file, write_csv, write_json, Staging};
use crate::scenario::{self, ScenarioErrors};
use crate::ScenarioArgs;
use anyhow::{anyhow, bail, Context, Result};
use maglev_core::model::{Model, ModelError};
use maglev_core::simulation::Simulation;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::{HashMap, HashSet};
use std::io::{BufRead, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use study::Study;
use table::{csv_line, flatten_summary, one_line, parse_csv_line};

/// Identifies the layout of `sweep.json` and `sweep.csv`.
pub(crate) const FORMAT: &str = "maglev-sweep/1";
/// The columns every table starts with, around the varied keys.
const RUN: &str = "run";
const STATUS: &str = "status";
const REASON: &str = "reason";

/// Which table files a complete sweep writes.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `sweep.csv`.
    Csv,
    /// `sweep.parquet` (typed columns: numbers as doubles or 64-bit integers, booleans, text).
    Parquet,
    /// `sweep.csv` and `sweep.parquet`.
    Both,
}

/// Options of `maglev sweep`.
#[derive(clap::Args, Clone)]
pub struct SweepArgs {
    /// The scenario and its fixed overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Vary a scenario key (any key --set accepts): KEY=SPEC with SPEC a list of TOML values
    /// `a,b,c` or a range `start:stop:step` (stop included when on the grid). `[*]` in KEY
    /// stands for every entry of an array: 'vehicle.springs[*].damping_ratio=0.025,0.05'.
    /// Keys that move together go in one --vary, joined by `;`, with as many values each:
    /// 'motion.speed=10,20,40; run.duration=10,5.5,3.5' is 3 runs. Repeatable: the grid is the
    /// cartesian product of the --vary, the first varying slowest. The table has one column
    /// per key, named as given.
    #[arg(long, value_name = "KEY=SPEC", required = true)]
    pub vary: Vec<String>,
    /// Output folder (default: `<scenario name>-sweep`, or `...-shard-I-of-N` with --shard).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace an existing output folder even if it does not hold a previous result.
    #[arg(long)]
    pub force: bool,
    /// Runs in parallel (default: RAYON_NUM_THREADS if set, else one per core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Also keep each run's timeseries.csv and summary.json in `runs/<run>/`.
    #[arg(long)]
    pub keep_series: bool,
    /// Run only the I-th (from 1) of N interleaved parts of the grid (the runs with
    /// run % N == I - 1) and write a partial table for `maglev sweep merge`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Table format of a complete sweep (a shard's partial table is always CSV).
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    pub format: Format,
    /// Run grid points whose linearised levitation loop is unstable (otherwise they are
    /// `invalid` rows).
    #[arg(long)]
    pub allow_unstable: bool,
    /// No progress bar and no summary on stdout.
    #[arg(long)]
    pub quiet: bool,
}

/// Subcommands of `maglev sweep`.
#[derive(clap::Subcommand, Clone)]
pub enum SweepAction {
    /// Join the partial tables of `maglev sweep --shard I/N` into the table one machine would
    /// have written; checks that every run is there once and that all come from one grid.
    #[command(
        after_help = "Exit codes: 0 merged; 2 bad input (inputs from different scenarios or grids, missing or duplicated runs)."
    )]
    Merge(MergeArgs),
}

/// Options of `maglev sweep merge`.
#[derive(clap::Args, Clone)]
pub struct MergeArgs {
    /// Output folders of the shards.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Output folder (default: `<scenario name>-sweep`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace an existing output folder even if it does not hold a previous result.
    #[arg(long)]
    pub force: bool,
    /// Table format.
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    pub format: Format,
    /// No summary on stdout.
    #[arg(long)]
    pub quiet: bool,
}

/// `sweep.json`: what the table is (scenario, grid, shard) and what it found.
#[derive(Serialize, Deserialize, Clone)]
struct Meta {
    format: String,
    /// False for a shard's partial table.
    complete: bool,
    shard: Option<Shard>,
    software_version: String,
    scenario: ScenarioInfo,
    options: Options,
    grid: GridInfo,
    /// Guideway figures the resonance speeds come from (when motion.speed is varied).
    resonance_basis: Option<Basis>,
    #[serde(default)]
    table: Option<TableInfo>,
    #[serde(default)]
    study: Option<serde_json::Value>,
}

#[derive(Serialize, Deserialize, Clone)]
struct ScenarioInfo {
    name: String,
    source: String,
    /// Scenario text, file stem, --set overrides, options and software version, hashed.
    fingerprint: String,
    sets: Vec<String>,
}

#[derive(Serialize, Deserialize, Clone, PartialEq)]
struct Options {
    allow_unstable: bool,
}

#[derive(Serialize, Deserialize, Clone)]
struct GridInfo {
    order: String,
    size: usize,
    /// Keys and values, hashed.
    fingerprint: String,
    axes: Vec<Axis>,
}

#[derive(Serialize, Deserialize, Clone)]
struct TableInfo {
    runs: usize,
    columns: usize,
    ok: usize,
    failed: usize,
    invalid: usize,
    error: usize,
    /// SHA-256 of `sweep.csv` as written (absent when no `sweep.csv` is written, and in tables
    /// of versions before it was recorded): `maglev sweep merge` checks it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    csv_sha256: Option<String>,
}

/// FNV-1a, 64 bit, of the parts separated by NUL: a stable fingerprint (not a security hash).
fn fingerprint(parts: &[&str]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in parts {
        for b in p.bytes().chain(std::iter::once(0)) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

fn grid_fingerprint(g: &Grid) -> String {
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

/// A finished run as kept in the scratch file.
#[derive(Serialize, Deserialize)]
struct RunRow {
    run: usize,
    status: String,
    reason: String,
    cells: Vec<(String, String)>,
}

impl RunRow {
    fn bare(run: usize, status: Status, reason: String) -> Self {
        Self {
            run,
            status: status.as_str().into(),
            reason,
            cells: Vec::new(),
        }
    }
}

/// A row of the table, by column name.
pub(crate) struct TableRow {
    run: usize,
    cells: HashMap<String, String>,
}

impl TableRow {
    fn get(&self, column: &str) -> &str {
        self.cells.get(column).map_or("", String::as_str)
    }
}

/// What every run needs.
struct Base<'a> {
    text: &'a str,
    source: &'a str,
    stem: &'a str,
    /// Folder that files named in the scenario are relative to.
    dir: &'a std::path::Path,
    sets: &'a [String],
    grid: &'a Grid,
    allow_unstable: bool,
    series: Option<PathBuf>,
}

impl Base<'_> {
    fn sets(&self, run: usize) -> Vec<String> {
        let mut s = self.sets.to_vec();
        s.extend(self.grid.sets(run));
        s
    }
    /// The scenario of grid point `run`, loaded as `maglev run` would load it.
    fn load(&self, run: usize) -> Result<scenario::Loaded> {
        scenario::parse_in(self.text, self.source, self.stem, &self.sets(run), self.dir)
    }
}

/// Why a scenario was rejected, on one line.
fn reason_of(e: &anyhow::Error) -> String {
    match e.downcast_ref::<ScenarioErrors>() {
        Some(se) => se
            .problems
            .iter()
            .map(|(k, r)| format!("{k}: {r}"))
            .collect::<Vec<_>>()
            .join("; "),
        None => one_line(&format!("{e:#}")),
    }
}

/// Run one grid point; an error is only a failure to write its series.
fn run_point(b: &Base, run: usize) -> Result<RunRow> {
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run_point_inner(b, run)));
    outcome.unwrap_or_else(|p| {
        let msg = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown".into());
        Ok(RunRow::bare(
            run,
            Status::Error,
            format!("internal error (panic: {}); please report it", one_line(&msg)),
        ))
    })
}

fn run_point_inner(b: &Base, run: usize) -> Result<RunRow> {
    let loaded = match b.load(run) {
        Ok(l) => l,
        Err(e) => return Ok(RunRow::bare(run, Status::Invalid, reason_of(&e))),
    };
    let model = match Model::new(loaded.scenario.clone()) {
        Ok(m) => m,
        Err(e @ ModelError::Invalid(_)) => {
            return Ok(RunRow::bare(run, Status::Invalid, one_line(&e.to_string())))
        }
        Err(e) => return Ok(RunRow::bare(run, Status::Failed, one_line(&e.to_string()))),
    };
    if !b.allow_unstable {
        if let Some(e) = commands::maglev_modes(&model).and_then(|vm| commands::instability(vm, b.source)) {
            return Ok(RunRow::bare(run, Status::Invalid, reason_of(&e)));
        }
    }
    let ops = model.operating_points.clone();
    let res = Simulation::new(model).run();
    let summary = summary_json(&loaded, &res, &ops);
    if let Some(dir) = &b.series {
        // Not `create_dir_all`: a staging folder removed on a signal must not be made again.
        let d = dir.join(run.to_string());
        std::fs::create_dir(&d).with_context(|| format!("cannot create {}", d.display()))?;
        write_csv(&d.join("timeseries.csv"), &res.record)?;
        write_json(&d.join("summary.json"), &summary)?;
    }
    let (cells, reason) = flatten_summary(&summary);
    let status = if res.failure.is_some() {
        Status::Failed
    } else {
        Status::Ok
    };
    Ok(RunRow {
        run,
        status: status.as_str().into(),
        reason: reason.unwrap_or_default(),
        cells,
    })
}

/// The summary columns seen so far.
#[derive(Default)]
struct Columns {
    seen: HashSet<String>,
}

impl Columns {
    fn add(&mut self, name: &str) {
        if !self.seen.contains(name) {
            self.seen.insert(name.to_string());
        }
    }

    /// The full header: the [`fixed_columns`], then the summary columns in order.
    fn header(&self, fixed: &[String]) -> Vec<String> {
        let mut h = fixed.to_vec();
        let mut rest: Vec<&String> = self.seen.iter().filter(|c| !fixed.contains(*c)).collect();
        rest.sort_by(|a, b| column_order(a, b));
        h.extend(rest.into_iter().cloned());
        h
    }
}

/// The columns every table starts with: run, the varied keys, status, reason.
fn fixed_columns(grid: &Grid) -> Vec<String> {
    std::iter::once(RUN.to_string())
        .chain(grid.axes.iter().map(|a| a.key.clone()))
        .chain([STATUS.to_string(), REASON.to_string()])
        .collect()
}

/// `maglev sweep`.
pub fn sweep(a: &SweepArgs) -> Result<Outcome> {
    let started = std::time::Instant::now();
    let (text, source, stem) = scenario::read_source(a.scenario.scenario.as_deref())?;
    let grid = Grid::parse(&a.vary)?;
    let shard = a.shard.as_deref().map(Shard::parse).transpose()?;
    // Keys, literals and types are checked for every value before anything runs; values that
    // are out of range for the physics become `invalid` rows instead.
    for axis in &grid.axes {
        for v in &axis.values {
            let mut sets = a.scenario.set.clone();
            sets.push(format!("{}={}", axis.key, v.literal));
            scenario::check_structure(&text, &source, &sets).map_err(|e| {
                anyhow!(
                    "--vary {}: value {}: {}",
                    axis.key,
                    v.literal,
                    format!("{e:#}").trim_end()
                )
            })?;
        }
    }
    let base = Base {
        text: &text,
        source: &source,
        stem: &stem,
        dir: scenario::base_dir(a.scenario.scenario.as_deref()),
        sets: &a.scenario.set,
        grid: &grid,
        allow_unstable: a.allow_unstable,
        series: None,
    };
    // Point 0 names the sweep and is the first candidate for the resonance basis.
    let mut first = base.load(0).ok();
    let name = first
        .as_ref()
        .map_or_else(|| stem.clone(), |l| l.scenario.name.clone());
    let target = a.out.clone().unwrap_or_else(|| match shard {
        Some(s) => PathBuf::from(format!("{name}-sweep-shard-{}-of-{}", s.index, s.count)),
        None => PathBuf::from(format!("{name}-sweep")),
    });
    let staging = Staging::new(&target, a.force)?;
    let base = Base {
        series: a.keep_series.then(|| staging.path("runs")),
        ..base
    };
    if let Some(runs) = &base.series {
        std::fs::create_dir(runs).with_context(|| format!("cannot create {}", runs.display()))?;
    }
    let runs: Vec<usize> = (0..grid.len())
        .filter(|&r| shard.is_none_or(|s| s.holds(r)))
        .collect();
    let resonance_basis = grid
        .axes
        .iter()
        .any(|x| x.key == "motion.speed")
        .then(|| {
            Basis::of_first_valid(&grid, |r| match r {
                0 => first.take(),
                _ => base.load(r).ok(),
            })
        })
        .flatten();
    let mut fp_parts: Vec<&str> = vec![&text, &stem, env!("CARGO_PKG_VERSION")];
    fp_parts.push(if a.allow_unstable { "allow_unstable" } else { "" });
    fp_parts.extend(a.scenario.set.iter().map(String::as_str));
    let meta = Meta {
        format: FORMAT.into(),
        complete: shard.is_none(),
        shard,
        software_version: env!("CARGO_PKG_VERSION").into(),
        scenario: ScenarioInfo {
            name: name.clone(),
            source: source.clone(),
            fingerprint: fingerprint(&fp_parts),
            sets: a.scenario.set.clone(),
        },
        options: Options {
            allow_unstable: a.allow_unstable,
        },
        grid: GridInfo {
            order: "row-major: run = sum of value indices, the first --vary key varying slowest".into(),
            size: grid.len(),
            fingerprint: grid_fingerprint(&grid),
            axes: grid.axes.clone(),
        },
        resonance_basis,
        table: None,
        study: None,
    };

    let threads = thread_count(a.jobs, runs.len(), a.quiet);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot start the worker threads")?;
    let show = !a.quiet && std::io::IsTerminal::is_terminal(&std::io::stderr());
    let scratch = staging.path(".rows.jsonl");
    let (offsets, columns) = execute(&base, &runs, &pool, show, &scratch)?;

    // Rows in grid order from the scratch file.
    let mut file =
        std::fs::File::open(&scratch).with_context(|| format!("cannot read {}", scratch.display()))?;
    let header = columns.header(&fixed_columns(&grid));
    let rows = runs.iter().zip(&offsets).map(|(&run, &(off, len))| {
        let mut buf = vec![0; len];
        file.seek(SeekFrom::Start(off))?;
        file.read_exact(&mut buf)?;
        let r: RunRow = serde_json::from_slice(&buf)?;
        debug_assert_eq!(r.run, run);
        let mut cells: HashMap<String, String> = r.cells.into_iter().collect();
        cells.insert(RUN.into(), run.to_string());
        for (axis, v) in grid.axes.iter().zip(grid.point(run)) {
            cells.insert(axis.key.clone(), v.text.clone());
        }
        cells.insert(STATUS.into(), r.status);
        cells.insert(REASON.into(), r.reason);
        Ok(TableRow { run, cells })
    });
    let written = finish(&staging, meta, &header, rows, a.format, started)?;
    std::fs::remove_file(&scratch).ok();
    let dir = staging.commit()?;
    if !a.quiet {
        print_report(&written, &dir, Some(threads));
    }
    Ok(Outcome::Ok)
}

/// Threads for `runs` runs: the number asked for (`--jobs`, else `RAYON_NUM_THREADS`, else one
/// per core), but no more than the runs nor than the machine's cores, and at least one.
fn thread_count(jobs: Option<u16>, runs: usize, quiet: bool) -> usize {
    let machine = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
    let asked = jobs.map(usize::from).or_else(|| {
        std::env::var("RAYON_NUM_THREADS")
            .ok()
            .and_then(|v| v.trim().parse::<usize>().ok())
            .filter(|&n| n > 0)
    });
    let used = asked.unwrap_or(machine).min(runs).min(machine).max(1);
    if let (Some(n), false) = (jobs, quiet) {
        if usize::from(n) > used {
            eprintln!(
                "note: --jobs {n}: {used} thread{} used ({runs} run{}, {machine} core{})",
                if used == 1 { "" } else { "s" },
                if runs == 1 { "" } else { "s" },
                if machine == 1 { "" } else { "s" }
            );
        }
    }
    used
}

/// Run `runs` on the pool; rows go to `scratch` as they finish. Returns every run's
/// `(offset, length)` in the scratch file, in the order of `runs`, and the columns seen.
fn execute(
    base: &Base,
    runs: &[usize],
    pool: &rayon::ThreadPool,
    show: bool,
    scratch: &Path,
) -> Result<(Vec<(u64, usize)>, Columns)> {
    let file =
        std::fs::File::create(scratch).with_context(|| format!("cannot create {}", scratch.display()))?;
    let mut w = BufWriter::new(file);
    let bar = if show {
        let b = indicatif::ProgressBar::new(runs.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "  {bar:40} {pos}/{len} runs  {elapsed} elapsed, about {eta} left",
            )
            .expect("progress template"),
        );
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let stop = AtomicBool::new(false);
    let mut offsets = vec![(0u64, 0usize); runs.len()];
    let mut columns = Columns::default();
    let mut pos = 0u64;
    let mut first_error: Option<anyhow::Error> = None;
    let (tx, rx) = std::sync::mpsc::channel::<(usize, Result<RunRow>)>();
    std::thread::scope(|s| {
        let stop = &stop;
        s.spawn(move || {
            pool.install(|| {
                runs.par_iter().with_max_len(1).for_each_with(tx, |tx, &run| {
                    if stop.load(Ordering::Relaxed) {
                        return;
                    }
                    // The receiver below drains until every sender is dropped.
                    let _ = tx.send((run, run_point(base, run)));
                });
            });
        });
        for (run, row) in rx {
            bar.inc(1);
            let result = row.and_then(|row| {
                for (c, _) in &row.cells {
                    columns.add(c);
                }
                let mut line = serde_json::to_vec(&row)?;
                line.push(b'\n');
                w.write_all(&line)?;
                let k = runs.binary_search(&run).expect("run of this sweep");
                offsets[k] = (pos, line.len() - 1);
                pos += line.len() as u64;
                Ok(())
            });
            if let Err(e) = result {
                stop.store(true, Ordering::Relaxed);
                first_error.get_or_insert(e);
            }
        }
    });
    bar.finish_and_clear();
    if let Some(e) = first_error {
        return Err(e);
    }
    w.flush()
        .with_context(|| format!("cannot write {}", scratch.display()))?;
    Ok((offsets, columns))
}

/// What a finished sweep or merge wrote, for the printed report.
struct Written {
    meta: Meta,
    report: Option<study::Report>,
    /// Wall time of the whole command (s): printed only, so that the files are byte-identical
    /// whatever the thread count.
    wall_time_s: f64,
}

/// Write the table (in `header` order, rows in grid order) and, for a complete table, the
/// plots, the HTML page and the requested formats; then `sweep.json`.
fn finish(
    staging: &Staging,
    mut meta: Meta,
    header: &[String],
    rows: impl Iterator<Item = Result<TableRow>>,
    format: Format,
    started: std::time::Instant,
) -> Result<Written> {
    let csv_path = staging.path("sweep.csv");
    let f =
        std::fs::File::create(&csv_path).with_context(|| format!("cannot create {}", csv_path.display()))?;
    let mut w = BufWriter::new(f);
    w.write_all(csv_line(header.iter().map(String::as_str)).as_bytes())?;
    // A shard's partial table has neither report nor Parquet file.
    let mut study = meta.complete.then(|| {
        // Plotted against the dimensions; a key linked to one adds no line of its own.
        let dims: Vec<String> = grid::dimensions(&meta.grid.axes)
            .into_iter()
            .map(|d| d.keys[0].clone())
            .collect();
        Study::new(header, &dims)
    });
    let mut kinds = (meta.complete && format != Format::Csv).then(|| parquet::Kinds::new(header.len()));
    let mut counts = [0usize; 4];
    let mut n = 0;
    for row in rows {
        let row = row?;
        let cells = header.iter().map(|c| row.get(c));
        w.write_all(csv_line(cells.clone()).as_bytes())?;
        if let Some(k) = &mut kinds {
            k.add(cells);
        }
        let status = Status::parse(row.get(STATUS))?;
        counts[status as usize] += 1;
        if let Some(s) = &mut study {
            s.add(&row, status);
        }
        n += 1;
    }
    w.flush()
        .with_context(|| format!("cannot write {}", csv_path.display()))?;
    drop(w);
    meta.table = Some(TableInfo {
        runs: n,
        columns: header.len(),
        ok: counts[Status::Ok as usize],
        failed: counts[Status::Failed as usize],
        invalid: counts[Status::Invalid as usize],
        error: counts[Status::Error as usize],
        csv_sha256: None,
    });
    let csv_sha256 = sha256_file(&csv_path).with_context(|| format!("cannot read {}", csv_path.display()))?;
    let report = if let Some(study) = study {
        let report = study.report(meta.resonance_basis.as_ref());
        // A figure that cannot be drawn does not cost the table.
        let plots = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| study.plots(&report)))
            .unwrap_or_else(|_| Err(anyhow!("the plotting library failed on this data")))
            .unwrap_or_else(|e| {
                eprintln!("warning: sweep plots not drawn: {e:#}");
                Vec::new()
            });
        if !plots.is_empty() {
            std::fs::create_dir(staging.path("plots")).context("cannot create plots/")?;
        }
        for p in &plots {
            let path = staging.path(&format!("plots/{}.svg", p.file));
            std::fs::write(&path, &p.svg).with_context(|| format!("cannot write {}", path.display()))?;
        }
        let html = study.html(
            &meta.scenario.name,
            &meta.scenario.source,
            &grid::dimensions(&meta.grid.axes)
                .into_iter()
                .map(|d| d.axis)
                .collect::<Vec<_>>(),
            &report,
            &plots,
        );
        std::fs::write(staging.path("sweep.html"), html).context("cannot write sweep.html")?;
        if let Some(kinds) = kinds {
            parquet::write(&csv_path, kinds, &staging.path("sweep.parquet"))?;
        }
        if format == Format::Parquet {
            std::fs::remove_file(&csv_path).ok();
        }
        meta.study = Some(report.json());
        Some(report)
    } else {
        None
    };
    if staging.path("sweep.csv").exists() {
        if let Some(t) = &mut meta.table {
            t.csv_sha256 = Some(csv_sha256);
        }
    }
    write_json(&staging.path("sweep.json"), &serde_json::to_value(&meta)?)?;
    Ok(Written {
        meta,
        report,
        wall_time_s: started.elapsed().as_secs_f64(),
    })
}

fn print_report(w: &Written, dir: &Path, threads: Option<usize>) {
    let m = &w.meta;
    let t = m.table.as_ref().expect("table written");
    let axes: Vec<String> = m
        .grid
        .axes
        .iter()
        .map(|a| format!("{} ({} values)", a.key, a.values.len()))
        .collect();
    println!(
        "sweep of {} ({}): {} runs, {}",
        m.scenario.name,
        m.scenario.source,
        m.grid.size,
        axes.join(" x ")
    );
    let wall = format!(
        " in {:.2} s wall{}",
        w.wall_time_s,
        threads.map_or(String::new(), |n| format!(
            " on {n} thread{}",
            if n == 1 { "" } else { "s" }
        ))
    );
    let part = m
        .shard
        .map_or(String::new(), |s| format!("shard {}/{}: ", s.index, s.count));
    println!(
        "{part}{} runs: {} ok, {} failed, {} invalid{}{wall}",
        t.runs,
        t.ok,
        t.failed,
        t.invalid,
        if t.error > 0 {
            format!(", {} internal errors", t.error)
        } else {
            String::new()
        }
    );
    if let Some(r) = &w.report {
        r.print();
    }
    if m.complete {
        println!("results written to {}", dir.display());
    } else {
        println!(
            "partial table written to {} (join all {} shards with `maglev sweep merge`)",
            dir.display(),
            m.shard.map_or(1, |s| s.count)
        );
    }
}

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
        ..first.clone()
    };
    let written = finish(&staging, meta, &header, rows, a.format, started)?;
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
