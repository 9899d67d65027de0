//! `maglev sweep`: every grid point (or a shard's share) loaded as `maglev run` would load it,
//! run on a thread pool, each finished row appended to a scratch file; then the table in grid
//! order.

use super::args::SweepArgs;
use super::finish::{finish, print_report};
use super::grid::{Grid, Shard};
use super::meta::{fingerprint, grid_fingerprint, GridInfo, Meta, Options, ScenarioInfo, FORMAT};
use super::stats::{Plan, RunPsd, Stats};
use super::study::Basis;
use super::table::{
    fixed_columns, flatten_summary, one_line, Columns, Status, TableRow, REASON, RUN, STATUS,
};
use crate::commands::{self, summary_with_ride};
use crate::limits::{Keep, Sizes};
use crate::outcome::{Format, Outcome};
use crate::output::{write_csv, write_json, Staging};
use crate::ride::RunRide;
use crate::scenario::{self, ScenarioErrors};
use anyhow::{anyhow, bail, Context, Result};
use maglev_core::model::{Model, ModelError};
use maglev_core::simulation::Simulation;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::io::{BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// A finished run as kept in the scratch file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(super) struct RunRow {
    pub(super) run: usize,
    pub(super) status: String,
    pub(super) reason: String,
    pub(super) cells: Vec<(String, String)>,
    /// With `--stats`: the body-acceleration PSD of an assessed run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) psd: Option<RunPsd>,
}

impl RunRow {
    fn bare(run: usize, status: Status, reason: String) -> Self {
        Self {
            run,
            status: status.as_str().into(),
            reason,
            cells: Vec::new(),
            psd: None,
        }
    }
}

/// What every run needs.
pub(super) struct Base<'a> {
    pub(super) text: &'a str,
    pub(super) source: &'a str,
    pub(super) stem: &'a str,
    /// Folder that files named in the scenario are relative to.
    pub(super) dir: &'a std::path::Path,
    pub(super) sets: &'a [String],
    pub(super) grid: &'a Grid,
    pub(super) allow_unstable: bool,
    pub(super) series: Option<PathBuf>,
    /// Keep each run's body-acceleration PSD (`--stats`).
    pub(super) psd: bool,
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
pub(crate) fn reason_of(e: &anyhow::Error) -> String {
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
pub(super) fn run_point(b: &Base, run: usize) -> Result<RunRow> {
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
    // A point too large for the limits is an invalid row, refused before its model is built.
    let format = b.series.is_some().then_some(Format::Csv);
    let sized = Sizes::of(&loaded.scenario, format, Keep::Record).and_then(|s| s.check(b.source));
    if let Err(e) = sized {
        return Ok(RunRow::bare(run, Status::Invalid, reason_of(&e)));
    }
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
    let ride = RunRide::of(&loaded.ride, &res.record);
    let summary = summary_with_ride(&loaded, &res, &ops, &ride);
    let psd = ride.assessment().filter(|_| b.psd).map(|a| RunPsd {
        frequency_hz: a.psd.frequency_hz.clone(),
        density: a.psd.density.clone(),
    });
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
        psd,
    })
}

/// `maglev sweep`.
pub fn sweep(a: &SweepArgs) -> Result<Outcome> {
    let started = std::time::Instant::now();
    let (text, source, stem) = scenario::read_source(a.scenario.scenario.as_deref())?;
    let grid = Grid::parse(&a.vary)?;
    let shard = a.shard.as_deref().map(Shard::parse).transpose()?;
    let plan = match (&a.stats, shard) {
        (Some(_), Some(_)) => bail!(
            "--stats with --shard: the statistics need every run of the grid; run the sweep whole (or merge the shards and rerun without --shard)"
        ),
        (Some(k), None) => Some(Plan::resolve(&grid, k)?),
        (None, _) => None,
    };
    check_values(&text, &source, &a.scenario.set, &grid)?;
    let base = Base {
        text: &text,
        source: &source,
        stem: &stem,
        dir: scenario::base_dir(a.scenario.scenario.as_deref()),
        sets: &a.scenario.set,
        grid: &grid,
        allow_unstable: a.allow_unstable,
        series: None,
        psd: plan.is_some(),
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
        stats: None,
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
    let fixed = fixed_columns(&grid);
    let header = columns.header(&fixed);
    let stats = match plan {
        Some(plan) => {
            let mut stats = Stats::new(plan, &grid, &header[fixed.len()..]);
            for (&run, &(off, len)) in runs.iter().zip(&offsets) {
                let r = read_row(&mut file, off, len)?;
                let cells: HashMap<String, String> = r.cells.into_iter().collect();
                let cell = |c: &str| cells.get(c).cloned().unwrap_or_default();
                stats.add(&grid, run, r.status == Status::Ok.as_str(), cell, r.psd);
            }
            let criteria = |run: usize| base.load(run).map(|l| l.ride.criteria).unwrap_or_default();
            Some(stats.write(&staging.path(""), criteria)?)
        }
        None => None,
    };
    let rows = runs
        .iter()
        .zip(&offsets)
        .map(|(&run, &(off, len))| Ok(table_row(&grid, run, read_row(&mut file, off, len)?)));
    let written = finish(&staging, meta, &header, rows, a.format, stats.as_ref(), started)?;
    std::fs::remove_file(&scratch).ok();
    let dir = staging.commit()?;
    if !a.quiet {
        print_report(&written, &dir, Some(threads));
    }
    Ok(Outcome::Ok)
}

/// Keys, literals and types of every value of the grid, checked before anything runs; values
/// that are out of range for the physics become `invalid` rows instead.
pub(super) fn check_values(text: &str, source: &str, sets: &[String], grid: &Grid) -> Result<()> {
    for axis in &grid.axes {
        for v in &axis.values {
            let mut sets = sets.to_vec();
            sets.push(format!("{}={}", axis.key, v.literal));
            scenario::check_structure(text, source, &sets).map_err(|e| {
                anyhow!(
                    "--vary {}: value {}: {}",
                    axis.key,
                    v.literal,
                    format!("{e:#}").trim_end()
                )
            })?;
        }
    }
    Ok(())
}

/// The table row of run `run` of `grid`: its summary cells, the run number, the varied values
/// and the status columns.
pub(super) fn table_row(grid: &Grid, run: usize, r: RunRow) -> TableRow {
    debug_assert_eq!(r.run, run);
    let mut cells: HashMap<String, String> = r.cells.into_iter().collect();
    cells.insert(RUN.into(), run.to_string());
    for (axis, v) in grid.axes.iter().zip(grid.point(run)) {
        cells.insert(axis.key.clone(), v.text.clone());
    }
    cells.insert(STATUS.into(), r.status);
    cells.insert(REASON.into(), r.reason);
    TableRow { run, cells }
}

/// The row at `(off, len)` of the scratch file.
fn read_row(file: &mut std::fs::File, off: u64, len: usize) -> Result<RunRow> {
    let mut buf = vec![0; len];
    file.seek(SeekFrom::Start(off))?;
    file.read_exact(&mut buf)?;
    Ok(serde_json::from_slice(&buf)?)
}

/// Threads for `runs` runs: the number asked for (`--jobs`, else `RAYON_NUM_THREADS`, else one
/// per core), but no more than the runs nor than the machine's cores, and at least one.
pub(crate) fn thread_count(jobs: Option<u16>, runs: usize, quiet: bool) -> usize {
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
