//! Numeric CSV tables that a scenario names (a PSD table, a measured surface profile): read
//! whole within the 16 MiB bound of [`crate::input::read_text`], parsed with `csv` (lines
//! starting with `#` are comments, blank lines skipped, fields trimmed), every field a number.
//! The file line of every data row is kept, so that the library's row errors
//! ([`TableError`], 0-based among the data rows) are reported as `file:line: column NAME: reason`.

use crate::input::{read_text, MAX_TEXT_FILE_BYTES};
use crate::ride::settings::excerpt;
use anyhow::{anyhow, Result};
use maglev_core::guideway::profile::TableError;
use std::path::Path;

/// A table read from a file: the columns of the header layout it matched, by column.
#[derive(Debug)]
pub(super) struct Table {
    /// The file as messages name it.
    pub file: String,
    /// Column names, in file order (one of the layouts asked for).
    pub columns: &'static [&'static str],
    /// `values[c][r]`: column `c` of data row `r`.
    pub values: Vec<Vec<f64>>,
    /// File line (1-based) of every data row.
    lines: Vec<u64>,
}

impl Table {
    /// The message of a library error about this table: `file:line: column NAME: reason`
    /// (`file: reason` for the table as a whole).
    pub fn message(&self, e: &TableError) -> String {
        let at = match e.row {
            Some(r) => match self.lines.get(r) {
                Some(line) => format!("{}:{line}", self.file),
                None => format!("{} (data row {})", self.file, r + 1),
            },
            None => self.file.clone(),
        };
        match e.column {
            Some(c) if e.row.is_some() => format!("{at}: column {c}: {}", e.reason),
            _ => format!("{at}: {}", e.reason),
        }
    }

    /// Column `c`, taken out of the table.
    pub fn take(&mut self, c: usize) -> Vec<f64> {
        std::mem::take(&mut self.values[c])
    }
}

/// Reads the CSV file `path` (`what` names the kind of file in messages) whose header must be
/// one of `layouts` exactly. Every field of every data row must parse as a number (`nan` and
/// `inf` parse, for the library to reject with their row).
pub(super) fn read_table(
    path: &Path,
    what: &str,
    layouts: &'static [&'static [&'static str]],
) -> Result<Table> {
    let text = read_text(path, what, MAX_TEXT_FILE_BYTES)?;
    parse_table(&text, &path.display().to_string(), layouts)
}

/// [`read_table`] of the text of a file named `file`.
pub(super) fn parse_table(
    text: &str,
    file: &str,
    layouts: &'static [&'static [&'static str]],
) -> Result<Table> {
    let expected = || {
        layouts
            .iter()
            .map(|l| format!("`{}`", l.join(",")))
            .collect::<Vec<_>>()
            .join(" or ")
    };
    let (kept, file_lines) = data_lines(text);
    let line_of = |p: Option<&csv::Position>| {
        p.and_then(|p| file_lines.get(p.line().saturating_sub(1) as usize))
            .copied()
            .unwrap_or(0)
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(kept.as_bytes());
    let headers = reader.headers().map_err(|e| anyhow!("{file}: {e}"))?.clone();
    if headers.is_empty() || headers.iter().all(str::is_empty) {
        return Err(anyhow!(
            "{file}: empty file; expected the header {} and at least 2 rows",
            expected()
        ));
    }
    let header_line = line_of(headers.position());
    let found: Vec<&str> = headers.iter().collect();
    let Some(columns) = layouts.iter().copied().find(|l| *l == found.as_slice()) else {
        return Err(anyhow!(
            "{file}:{header_line}: expected the header {}, found `{}`",
            expected(),
            excerpt(&found.join(","))
        ));
    };
    let mut values = vec![Vec::new(); columns.len()];
    let mut lines = Vec::new();
    for rec in reader.records() {
        let rec = rec.map_err(|e| anyhow!("{file}: {e}"))?;
        let line = line_of(rec.position());
        if rec.len() != columns.len() {
            return Err(anyhow!(
                "{file}:{line}: {} fields, but the header `{}` has {}",
                rec.len(),
                columns.join(","),
                columns.len()
            ));
        }
        for (c, field) in rec.iter().enumerate() {
            let v: f64 = field.parse().map_err(|_| {
                anyhow!(
                    "{file}:{line}: column {}: `{}` is not a number",
                    columns[c],
                    excerpt(field)
                )
            })?;
            values[c].push(v);
        }
        lines.push(line);
    }
    Ok(Table {
        file: file.to_string(),
        columns,
        values,
        lines,
    })
}

/// The data lines of `text` (neither blank nor a `#` comment), and the file line (1-based) of
/// each: the `csv` crate's own positions count comment lines wrongly.
fn data_lines(text: &str) -> (String, Vec<u64>) {
    let mut kept = String::with_capacity(text.len());
    let mut lines = Vec::new();
    for (i, l) in text.lines().enumerate() {
        let t = l.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        kept.push_str(l);
        kept.push('\n');
        lines.push(i as u64 + 1);
    }
    (kept, lines)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAYOUTS: &[&[&str]] = &[&["position", "elevation"], &["position", "left", "right"]];

    /// Lines count the header, comments and blank lines; a row error names the file's line.
    #[test]
    fn rows_keep_their_file_lines() {
        let text = "# measured 2024\n\nposition,left,right\n0.0,1e-3,2e-3\n# a comment\n0.5, 2e-3 ,3e-3\n\n1.0,0,0\n";
        let t = parse_table(text, "p.csv", LAYOUTS).unwrap();
        assert_eq!(t.columns, ["position", "left", "right"]);
        assert_eq!(t.values[0], [0.0, 0.5, 1.0]);
        assert_eq!(t.values[1], [1e-3, 2e-3, 0.0]);
        assert_eq!(t.lines, [4, 6, 8]);
        let e = TableError {
            row: Some(1),
            column: Some("position"),
            reason: "duplicates the row before".into(),
        };
        assert_eq!(
            t.message(&e),
            "p.csv:6: column position: duplicates the row before"
        );
        let whole = TableError {
            row: None,
            column: None,
            reason: "needs at least 2 rows".into(),
        };
        assert_eq!(t.message(&whole), "p.csv: needs at least 2 rows");
    }

    #[test]
    fn bad_headers_fields_and_numbers_name_the_line() {
        let e = parse_table("pos,elev\n0,0\n", "p.csv", LAYOUTS).unwrap_err();
        assert_eq!(
            e.to_string(),
            "p.csv:1: expected the header `position,elevation` or `position,left,right`, found `pos,elev`"
        );
        let e = parse_table("position,elevation\n0,0\n1,x\n", "p.csv", LAYOUTS).unwrap_err();
        assert_eq!(e.to_string(), "p.csv:3: column elevation: `x` is not a number");
        let e = parse_table("position,elevation\n0,0,1\n", "p.csv", LAYOUTS).unwrap_err();
        assert!(e.to_string().starts_with("p.csv:2: 3 fields"), "{e}");
        let e = parse_table("# only a comment\n", "p.csv", LAYOUTS).unwrap_err();
        assert!(e.to_string().starts_with("p.csv: empty file"), "{e}");
        // NaN parses: the library rejects it with its row.
        let t = parse_table("position,elevation\n0,nan\n", "p.csv", LAYOUTS).unwrap();
        assert!(t.values[1][0].is_nan());
    }
}
