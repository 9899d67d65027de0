//! The end of a sweep or merge: the table in the formats asked for and, for a complete table,
//! the plots, the page and the study in `sweep.json`; then the printed summary.

use super::args::Format;
use super::grid;
use super::meta::{Meta, TableInfo};
use super::parquet;
use super::study::{self, Study};
use super::table::{csv_line, Status, TableRow, STATUS};
use crate::output::{sha256_file, write_json, Staging};
use anyhow::{anyhow, Context, Result};
use std::io::{BufWriter, Write};
use std::path::Path;

/// What a finished sweep or merge wrote, for the printed report.
pub(super) struct Written {
    meta: Meta,
    report: Option<study::Report>,
    /// Wall time of the whole command (s): printed only, so that the files are byte-identical
    /// whatever the thread count.
    wall_time_s: f64,
}

/// Write the table (in `header` order, rows in grid order) and, for a complete table, the
/// plots, the HTML page and the requested formats; then `sweep.json`.
pub(super) fn finish(
    staging: &Staging,
    mut meta: Meta,
    header: &[String],
    rows: impl Iterator<Item = Result<TableRow>>,
    format: Format,
    stats: Option<&super::stats::Report>,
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
        let plots = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let mut p = study.plots(&report)?;
            if let Some(st) = stats {
                p.extend(study.stats_plots(st)?);
            }
            Ok(p)
        }))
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
            stats,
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
        meta.stats = stats.map(super::stats::Report::json);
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

pub(super) fn print_report(w: &Written, dir: &Path, threads: Option<usize>) {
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
