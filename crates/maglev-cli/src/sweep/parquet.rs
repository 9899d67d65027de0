//! `sweep.parquet`: the table of `sweep.csv` with typed, nullable columns, written from the CSV
//! (so both hold the same cells). A column is INT64 if every cell is an integer, DOUBLE if every
//! cell is a number, BOOLEAN if every cell is `true` or `false`, and UTF-8 text otherwise; an
//! empty cell is null. The kinds are gathered ([`Kinds`]) while the CSV is written, so the CSV
//! is read once. Uncompressed, row groups of [`ROW_GROUP`] rows.

use super::table::parse_csv_line;
use anyhow::{anyhow, Context, Result};
use parquet::basic::{LogicalType, Repetition, Type as PhysicalType};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use std::io::BufRead;
use std::path::Path;
use std::sync::Arc;

/// Rows per row group.
const ROW_GROUP: usize = 4096;

/// The type of a column.
#[derive(Clone, Copy, PartialEq, Debug)]
pub(super) enum Kind {
    /// Every cell an integer (INT64).
    Int,
    /// Every cell a number (DOUBLE).
    Double,
    /// Every cell `true` or `false` (BOOLEAN).
    Bool,
    /// Anything else (UTF-8).
    Text,
}

impl Kind {
    /// The narrowest kind holding both.
    fn widen(self, cell: &str) -> Kind {
        if cell.is_empty() {
            return self;
        }
        let int = cell.parse::<i64>().is_ok();
        // Digits, sign, point and exponent only: "inf" or "NaN" stay text.
        let num =
            cell.parse::<f64>().is_ok() && cell.chars().all(|c| c.is_ascii_digit() || "+-.eE".contains(c));
        let boolean = cell == "true" || cell == "false";
        match self {
            Kind::Int if int => Kind::Int,
            Kind::Int | Kind::Double if num => Kind::Double,
            Kind::Bool if boolean => Kind::Bool,
            _ => Kind::Text,
        }
    }
}

/// The column kinds of a table, gathered row by row (a column starts as whatever its first
/// non-empty cell is).
pub struct Kinds(Vec<Option<Kind>>);

impl Kinds {
    pub fn new(columns: usize) -> Self {
        Self(vec![None; columns])
    }

    /// Take one row's cells, in column order.
    pub fn add<'a>(&mut self, cells: impl IntoIterator<Item = &'a str>) {
        for (k, cell) in self.0.iter_mut().zip(cells) {
            if cell.is_empty() {
                continue;
            }
            let start = match cell {
                "true" | "false" => Kind::Bool,
                _ => Kind::Int,
            };
            *k = Some(k.unwrap_or(start).widen(cell));
        }
    }

    /// A column without a non-empty cell is text.
    pub(super) fn resolve(self) -> Vec<Kind> {
        self.0.into_iter().map(|k| k.unwrap_or(Kind::Text)).collect()
    }
}

fn rows(csv: &Path) -> Result<(Vec<String>, impl Iterator<Item = Result<Vec<String>>>)> {
    let f = std::fs::File::open(csv).with_context(|| format!("cannot read {}", csv.display()))?;
    let mut lines = std::io::BufReader::new(f).lines();
    let header = parse_csv_line(&lines.next().ok_or_else(|| anyhow!("empty table"))??)?;
    Ok((
        header,
        lines.map(|l| -> Result<Vec<String>> { parse_csv_line(&l?) }),
    ))
}

/// Write the table at `csv`, whose cells `kinds` has seen, as Parquet at `out`.
pub fn write(csv: &Path, kinds: Kinds, out: &Path) -> Result<()> {
    let kinds = kinds.resolve();
    let (header, body) = rows(csv)?;
    debug_assert_eq!(header.len(), kinds.len());
    let fields = header
        .iter()
        .zip(&kinds)
        .map(|(name, kind)| {
            let (physical, logical) = match kind {
                Kind::Int => (PhysicalType::INT64, None),
                Kind::Double => (PhysicalType::DOUBLE, None),
                Kind::Bool => (PhysicalType::BOOLEAN, None),
                Kind::Text => (PhysicalType::BYTE_ARRAY, Some(LogicalType::String)),
            };
            Type::primitive_type_builder(name, physical)
                .with_repetition(Repetition::OPTIONAL)
                .with_logical_type(logical)
                .build()
                .map(Arc::new)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let schema = Arc::new(Type::group_type_builder("sweep").with_fields(fields).build()?);
    let file = std::fs::File::create(out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut writer = SerializedFileWriter::new(file, schema, Arc::new(WriterProperties::builder().build()))?;
    let mut body = body.peekable();
    while body.peek().is_some() {
        let chunk: Vec<Vec<String>> = body.by_ref().take(ROW_GROUP).collect::<Result<_>>()?;
        let mut group = writer.next_row_group()?;
        let mut c = 0;
        while let Some(mut col) = group.next_column()? {
            let cells = chunk.iter().map(|r| r[c].as_str());
            let def: Vec<i16> = cells.clone().map(|s| i16::from(!s.is_empty())).collect();
            let present = cells.filter(|s| !s.is_empty());
            match kinds[c] {
                Kind::Int => {
                    let v: Vec<i64> = present.map(|s| s.parse().expect("checked")).collect();
                    col.typed::<Int64Type>().write_batch(&v, Some(&def), None)?;
                }
                Kind::Double => {
                    let v: Vec<f64> = present.map(|s| s.parse().expect("checked")).collect();
                    col.typed::<DoubleType>().write_batch(&v, Some(&def), None)?;
                }
                Kind::Bool => {
                    let v: Vec<bool> = present.map(|s| s == "true").collect();
                    col.typed::<BoolType>().write_batch(&v, Some(&def), None)?;
                }
                Kind::Text => {
                    let v: Vec<ByteArray> = present.map(ByteArray::from).collect();
                    col.typed::<ByteArrayType>().write_batch(&v, Some(&def), None)?;
                }
            }
            col.close()?;
            c += 1;
        }
        group.close()?;
    }
    writer.close()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn column_kinds_widen() {
        assert_eq!(Kind::Int.widen("12"), Kind::Int);
        assert_eq!(Kind::Int.widen("1.5"), Kind::Double);
        assert_eq!(Kind::Double.widen("12"), Kind::Double);
        assert_eq!(Kind::Int.widen("1e-7"), Kind::Double);
        assert_eq!(Kind::Int.widen("ok"), Kind::Text);
        assert_eq!(Kind::Bool.widen("false"), Kind::Bool);
        assert_eq!(Kind::Bool.widen("1"), Kind::Text);
        assert_eq!(Kind::Double.widen(""), Kind::Double);
    }
}
