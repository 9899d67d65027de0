//! `timeseries.parquet`: the same table as `timeseries.csv`, one `DOUBLE` column per channel
//! (SI units, as in the CSV), for pandas / polars users. Snappy-compressed, one row group per
//! 65 536 rows; the file holds no timestamp, so the same record gives the same bytes. Written
//! row by row ([`ParquetRows`]: one row group is buffered at a time) or from a whole record
//! ([`write_parquet`]): the same rows give the same bytes either way.

use ::parquet::basic::{Compression, Repetition, Type as PhysicalType};
use ::parquet::data_type::DoubleType;
use ::parquet::errors::ParquetError;
use ::parquet::file::metadata::KeyValue;
use ::parquet::file::properties::WriterProperties;
use ::parquet::file::writer::SerializedFileWriter;
use ::parquet::schema::types::Type;
use anyhow::{Context, Result};
use maglev_core::model::Channel;
use maglev_core::simulation::Record;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Rows per row group: large enough for fast scans, small enough to bound writer memory.
pub const ROWS_PER_GROUP: usize = 65_536;

/// A Parquet file written as rows arrive: each row group is buffered (column by column) and
/// written when full; [`ParquetRows::finish`] writes the last one and the footer.
pub struct ParquetRows {
    path: PathBuf,
    writer: SerializedFileWriter<File>,
    /// The buffered group, one vector per column.
    columns: Vec<Vec<f64>>,
}

impl ParquetRows {
    /// Create the file at `path` for `channels`, with `metadata` as key/value pairs in the
    /// footer (e.g. the scenario name); `rows` (the expected total, if known) bounds the buffer.
    pub fn create(path: &Path, channels: &[Channel], metadata: &[(&str, &str)], rows: usize) -> Result<Self> {
        let fields = channels
            .iter()
            .map(|ch| {
                Type::primitive_type_builder(&ch.name, PhysicalType::DOUBLE)
                    .with_repetition(Repetition::REQUIRED)
                    .build()
                    .map(Arc::new)
            })
            .collect::<std::result::Result<Vec<_>, _>>()
            .context("building the Parquet schema")?;
        let schema = Type::group_type_builder("timeseries")
            .with_fields(fields)
            .build()
            .context("building the Parquet schema")?;
        let kv = metadata
            .iter()
            .map(|(k, v)| KeyValue::new(k.to_string(), v.to_string()))
            .collect();
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_key_value_metadata(Some(kv))
            .build();
        let file = File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
        let writer = SerializedFileWriter::new(file, Arc::new(schema), Arc::new(props))
            .with_context(|| format!("cannot write {}", path.display()))?;
        let cap = ROWS_PER_GROUP.min(rows.max(1));
        Ok(Self {
            path: path.to_path_buf(),
            writer,
            columns: (0..channels.len()).map(|_| Vec::with_capacity(cap)).collect(),
        })
    }

    /// Append one row (a value per channel).
    pub fn push(&mut self, row: &[f64]) -> Result<()> {
        for (c, v) in self.columns.iter_mut().zip(row) {
            c.push(*v);
        }
        if self.columns.first().is_some_and(|c| c.len() == ROWS_PER_GROUP) {
            self.flush()?;
        }
        Ok(())
    }

    /// Write the buffered rows as one row group.
    fn flush(&mut self) -> Result<()> {
        let write = |w: &mut SerializedFileWriter<File>,
                     columns: &mut [Vec<f64>]|
         -> std::result::Result<(), ParquetError> {
            let mut group = w.next_row_group()?;
            let mut c = 0;
            while let Some(mut col) = group.next_column()? {
                col.typed::<DoubleType>().write_batch(&columns[c], None, None)?;
                col.close()?;
                columns[c].clear();
                c += 1;
            }
            group.close()?;
            Ok(())
        };
        write(&mut self.writer, &mut self.columns)
            .with_context(|| format!("cannot write {}", self.path.display()))
    }

    /// Write the last row group and the footer.
    pub fn finish(mut self) -> Result<()> {
        if self.columns.first().is_some_and(|c| !c.is_empty()) {
            self.flush()?;
        }
        self.writer
            .close()
            .with_context(|| format!("cannot write {}", self.path.display()))?;
        Ok(())
    }
}

/// Write `rec` as a Parquet file at `path`, with `metadata` as key/value pairs in the footer
/// (e.g. the scenario name).
pub fn write_parquet(path: &Path, rec: &Record, metadata: &[(&str, &str)]) -> Result<()> {
    let mut w = ParquetRows::create(path, &rec.channels, metadata, rec.rows())?;
    let n = rec.channels.len();
    if n > 0 {
        for row in rec.data.chunks_exact(n) {
            w.push(row)?;
        }
    }
    w.finish()
}
