//! `maglev run`'s recorder: every row goes to `timeseries.csv` and/or `timeseries.parquet` as
//! the run makes it, so a long run never holds its whole time series. Kept in memory after the
//! run: the body acceleration with the time (for the ride assessment, 16 bytes a row) and a
//! copy of every column for the figures, bounded by min/max decimation ([`Decimated`]).

use super::csv_line;
use crate::parquet_file::ParquetRows;
use anyhow::{Context, Result};
use maglev_core::model::{Channel, Quantity};
use maglev_core::simulation::{Record, Recorder};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Records of at most this many rows are kept whole for the figures (every row drawn, as
/// before streaming): no shipped scenario reaches it (the longest, `odu_route`, has 41,001).
pub const FIGURE_ROWS: usize = 100_000;

/// Points per line of a decimated figure record: two (a minimum and a maximum) per bucket.
pub const DECIMATED_POINTS: usize = 20_000;

/// Values (rows x columns) the figures' copy holds at most: 200 MB. A route of many spans has
/// its copy decimated further (the deflection envelope keeps every span's extremes exactly).
pub const FIGURE_VALUES: usize = 25_000_000;

/// Rows of a record that one bucket of the figures' copy takes, for a record of `rows` rows
/// and `columns` columns: 1 (every row kept) up to [`FIGURE_ROWS`] rows and [`FIGURE_VALUES`]
/// values.
pub fn bucket_rows(rows: usize, columns: usize) -> usize {
    if rows <= FIGURE_ROWS && rows.saturating_mul(columns) <= FIGURE_VALUES {
        return 1;
    }
    let by_points = rows.div_ceil(DECIMATED_POINTS / 2);
    let by_values = rows.saturating_mul(columns).div_ceil(FIGURE_VALUES / 2);
    by_points.max(by_values).max(1)
}

/// Rows of the figures' copy of a record of `rows` rows and `columns` columns.
pub fn figure_rows(rows: usize, columns: usize) -> usize {
    match bucket_rows(rows, columns) {
        1 => rows,
        b => 2 * rows.div_ceil(b),
    }
}

/// A copy of a record for drawing: every row while the record has at most [`FIGURE_ROWS`]
/// rows and [`FIGURE_VALUES`] values, else per bucket ([`bucket_rows`]) of consecutive rows two rows, each column's minimum and then its
/// maximum over the bucket (the time column's are the bucket's first and last instants).
/// A line through them is the envelope of the signal: every peak is kept, at most
/// [`DECIMATED_POINTS`] points per line (fewer on a route of many spans).
#[derive(Debug, Clone)]
pub struct Decimated {
    record: Record,
    bucket: usize,
    filled: usize,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Decimated {
    /// A decimator for a record of `rows` rows of `channels`.
    pub fn new(channels: &[Channel], rows: usize) -> Self {
        let bucket = bucket_rows(rows, channels.len());
        let mut record = Record::default();
        record.start(channels);
        Self {
            record,
            bucket,
            filled: 0,
            lo: vec![f64::INFINITY; channels.len()],
            hi: vec![f64::NEG_INFINITY; channels.len()],
        }
    }

    /// Add one row.
    pub fn push(&mut self, row: &[f64]) {
        if self.bucket == 1 {
            self.record.record(row);
            return;
        }
        for ((lo, hi), &v) in self.lo.iter_mut().zip(self.hi.iter_mut()).zip(row) {
            *lo = lo.min(v);
            *hi = hi.max(v);
        }
        self.filled += 1;
        if self.filled == self.bucket {
            self.flush();
        }
    }

    fn flush(&mut self) {
        if self.filled == 0 {
            return;
        }
        self.record.record(&self.lo);
        if self.filled > 1 {
            self.record.record(&self.hi);
        }
        self.lo.fill(f64::INFINITY);
        self.hi.fill(f64::NEG_INFINITY);
        self.filled = 0;
    }

    /// The record to draw.
    pub fn finish(mut self) -> Record {
        self.flush();
        self.record
    }
}

/// Where the rows of a run go: the files being written, the ride's columns and the figures'
/// copy. A write error stops the writing; it is returned by [`RunFiles::finish`].
pub struct RunFiles {
    /// The columns written ([`super::select::columns`]), and a row of them.
    written: Vec<usize>,
    picked: Vec<f64>,
    csv: Option<(PathBuf, std::io::BufWriter<std::fs::File>)>,
    parquet: Option<ParquetRows>,
    line: String,
    ride: Option<(usize, Vec<usize>, Record)>,
    figures: Decimated,
    error: Option<anyhow::Error>,
}

/// What a run keeps after its rows are written.
pub struct Kept {
    /// The figures' copy ([`Decimated`]).
    pub figures: Record,
    /// Time and body acceleration, every row (empty without a body acceleration).
    pub ride: Record,
}

impl RunFiles {
    /// Create `csv` and/or `parquet` (with `metadata` in its footer) for a run of `rows` rows
    /// of `channels`, writing the columns `written` (indices into `channels`, ascending); the
    /// CSV header is written at once. The ride's columns and the figures' copy take every
    /// column.
    pub fn create(
        channels: &[Channel],
        written: &[usize],
        rows: usize,
        csv: Option<&Path>,
        parquet: Option<&Path>,
        metadata: &[(&str, &str)],
    ) -> Result<Self> {
        let csv = match csv {
            Some(p) => {
                let f = std::fs::File::create(p).with_context(|| format!("cannot create {}", p.display()))?;
                let mut w = std::io::BufWriter::new(f);
                let names: Vec<&str> = written.iter().map(|&i| channels[i].name.as_str()).collect();
                writeln!(w, "{}", names.join(","))
                    .with_context(|| format!("cannot write {}", p.display()))?;
                Some((p.to_path_buf(), w))
            }
            None => None,
        };
        let picked: Vec<Channel> = written.iter().map(|&i| channels[i].clone()).collect();
        let parquet = parquet
            .map(|p| ParquetRows::create(p, &picked, metadata, rows))
            .transpose()?;
        let find = |q: Quantity| channels.iter().position(|c| c.quantity == q && c.index == 0);
        // Every body's acceleration (a train has one per car).
        let bodies: Vec<usize> = (0..channels.len())
            .filter(|&c| channels[c].quantity == Quantity::BodyAccel)
            .collect();
        let ride = find(Quantity::Time).filter(|_| !bodies.is_empty()).map(|t| {
            let mut r = Record::default();
            let kept: Vec<_> = std::iter::once(t)
                .chain(bodies.iter().copied())
                .map(|c| channels[c].clone())
                .collect();
            r.start(&kept);
            // Reserved when it can be (the resource guard has counted it).
            let _ = r.data.try_reserve_exact(rows.saturating_mul(kept.len()));
            (t, bodies, r)
        });
        Ok(Self {
            written: written.to_vec(),
            picked: vec![0.0; written.len()],
            csv,
            parquet,
            line: String::new(),
            ride,
            figures: Decimated::new(channels, rows),
            error: None,
        })
    }

    fn write(&mut self, row: &[f64]) -> Result<()> {
        let row = if self.written.len() == row.len() {
            row
        } else {
            for (p, &i) in self.picked.iter_mut().zip(&self.written) {
                *p = row[i];
            }
            &self.picked
        };
        if let Some((path, w)) = &mut self.csv {
            csv_line(&mut self.line, row);
            w.write_all(self.line.as_bytes())
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        if let Some(p) = &mut self.parquet {
            p.push(row)?;
        }
        Ok(())
    }

    /// Flush and close the files; what the run keeps, or the first write error.
    pub fn finish(self) -> Result<Kept> {
        if let Some(e) = self.error {
            return Err(e);
        }
        if let Some((path, mut w)) = self.csv {
            w.flush()
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        if let Some(p) = self.parquet {
            p.finish()?;
        }
        Ok(Kept {
            figures: self.figures.finish(),
            ride: self.ride.map(|r| r.2).unwrap_or_default(),
        })
    }
}

impl Recorder for RunFiles {
    fn record(&mut self, row: &[f64]) {
        if self.error.is_none() {
            if let Err(e) = self.write(row) {
                self.error = Some(e);
            }
        }
        if let Some((t, bodies, r)) = &mut self.ride {
            r.data.push(row[*t]);
            r.data.extend(bodies.iter().map(|&c| row[c]));
        }
        self.figures.push(row);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn channels() -> Vec<Channel> {
        vec![
            Channel::new(Quantity::Time, 0),
            Channel::new(Quantity::BodyAccel, 0),
        ]
    }

    /// At or below the threshold every row is kept, unchanged.
    #[test]
    fn short_records_are_kept_whole() {
        let mut d = Decimated::new(&channels(), FIGURE_ROWS);
        let rows: Vec<[f64; 2]> = (0..FIGURE_ROWS).map(|i| [i as f64, (i as f64).sin()]).collect();
        rows.iter().for_each(|r| d.push(r));
        let rec = d.finish();
        assert_eq!(rec.data, rows.concat());
    }

    /// Beyond it, at most DECIMATED_POINTS points a line, and every extreme kept: a single
    /// spike among a million rows survives, and each bucket spans its own instants.
    #[test]
    fn long_records_keep_their_peaks() {
        let n = 1_000_003;
        let mut d = Decimated::new(&channels(), n);
        for i in 0..n {
            let v = if i == 777_777 {
                9.0
            } else if i == 12_345 {
                -7.0
            } else {
                (i as f64 * 0.01).sin()
            };
            d.push(&[i as f64 * 1e-3, v]);
        }
        let rec = d.finish();
        let t = rec.column_of(Quantity::Time, 0).unwrap();
        let a = rec.column_of(Quantity::BodyAccel, 0).unwrap();
        assert!(a.len() <= DECIMATED_POINTS, "{}", a.len());
        assert_eq!(a.len(), figure_rows(n, 2));
        assert!(a.len() as f64 >= 0.95 * DECIMATED_POINTS as f64, "{}", a.len());
        assert_eq!(a.iter().copied().fold(f64::MIN, f64::max), 9.0);
        assert_eq!(a.iter().copied().fold(f64::MAX, f64::min), -7.0);
        assert_eq!((t[0], *t.last().unwrap()), (0.0, (n - 1) as f64 * 1e-3));
        assert!(t.windows(2).all(|w| w[1] >= w[0]));
        // The sine's envelope: its extremes per bucket reach +-1 within the bucket's resolution.
        assert!(a.iter().filter(|&&v| v > 0.999).count() > 10);
    }

    /// Many columns: the copy holds at most FIGURE_VALUES values, whatever the rows.
    #[test]
    fn wide_records_are_bounded_by_values() {
        assert_eq!(bucket_rows(41_001, 63), 1);
        assert_eq!(figure_rows(41_001, 63), 41_001);
        for (rows, cols) in [(2_751, 100_052), (1_000_001, 1_003), (100_001, 300)] {
            let kept = figure_rows(rows, cols);
            assert!(kept * cols <= FIGURE_VALUES + 2 * cols, "{rows} x {cols}: {kept}");
            assert!(kept <= DECIMATED_POINTS + 2, "{rows} x {cols}: {kept}");
        }
        // What Decimated keeps is what figure_rows says.
        let ch: Vec<Channel> = (0..300)
            .map(|i| Channel::new(Quantity::MidspanDeflection, i))
            .collect();
        let mut d = Decimated::new(&ch, 100_001);
        let row = vec![1.0; 300];
        (0..100_001).for_each(|_| d.push(&row));
        assert_eq!(d.finish().rows(), figure_rows(100_001, 300));
    }
}
