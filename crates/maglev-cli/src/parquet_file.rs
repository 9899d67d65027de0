//! `timeseries.parquet`: the same table as `timeseries.csv`, one `DOUBLE` column per channel
//! (SI units, as in the CSV), for pandas / polars users. Snappy-compressed, one row group per
//! 65 536 rows; the file holds no timestamp, so the same record gives the same bytes.

use ::parquet::basic::{Compression, Repetition, Type as PhysicalType};
use ::parquet::data_type::DoubleType;
use ::parquet::file::metadata::KeyValue;
use ::parquet::file::properties::WriterProperties;
use ::parquet::file::writer::SerializedFileWriter;
use ::parquet::schema::types::Type;
use anyhow::{Context, Result};
use maglev_core::simulation::Record;
use std::path::Path;
use std::sync::Arc;

/// Rows per row group: large enough for fast scans, small enough to bound writer memory.
const ROWS_PER_GROUP: usize = 65_536;

/// Write `rec` as a Parquet file at `path`, with `metadata` as key/value pairs in the footer
/// (e.g. the scenario name).
pub fn write_parquet(path: &Path, rec: &Record, metadata: &[(&str, &str)]) -> Result<()> {
    let fields = rec
        .channels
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
    let file = std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    let write = || -> std::result::Result<(), ::parquet::errors::ParquetError> {
        let mut w = SerializedFileWriter::new(file, Arc::new(schema), Arc::new(props))?;
        let n = rec.channels.len();
        let rows = rec.rows();
        let mut column = Vec::with_capacity(ROWS_PER_GROUP.min(rows));
        for start in (0..rows).step_by(ROWS_PER_GROUP) {
            let end = (start + ROWS_PER_GROUP).min(rows);
            let mut group = w.next_row_group()?;
            let mut c = 0;
            while let Some(mut col) = group.next_column()? {
                column.clear();
                column.extend((start..end).map(|r| rec.data[r * n + c]));
                col.typed::<DoubleType>().write_batch(&column, None, None)?;
                col.close()?;
                c += 1;
            }
            group.close()?;
        }
        w.close()?;
        Ok(())
    };
    write().with_context(|| format!("cannot write {}", path.display()))
}
