//! Output files: written into a temporary folder and renamed into place only when complete
//! ([`Staging`]), with a manifest that marks the folder as a maglev result ([`manifest`]).

pub mod manifest;
pub mod select;
mod staging;
pub mod stream;

pub use staging::{leave_signals_to_host, Staging};

use anyhow::{Context, Result};
use maglev_core::simulation::Record;
use std::io::{Read, Write};
use std::path::Path;

/// Write a record as CSV: header, then one row per output instant (shortest round-trip decimal).
pub fn write_csv(path: &Path, rec: &Record) -> Result<()> {
    write_table(path, &rec.names(), &rec.data)
}

/// Write a table as CSV: the header `names`, then `data` row by row (row-major, one value per
/// name; shortest round-trip decimal).
pub fn write_table(path: &Path, names: &[impl AsRef<str>], data: &[f64]) -> Result<()> {
    let f = std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    let mut w = std::io::BufWriter::new(f);
    let header: Vec<&str> = names.iter().map(|n| n.as_ref()).collect();
    writeln!(w, "{}", header.join(","))?;
    let n = names.len();
    let mut line = String::new();
    for row in data.chunks_exact(n) {
        csv_line(&mut line, row);
        w.write_all(line.as_bytes())?;
    }
    w.flush()
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

/// One CSV row into `line` (cleared first): the values' shortest round-trip decimals, comma
/// separated, and the newline.
pub(crate) fn csv_line(line: &mut String, row: &[f64]) {
    use std::fmt::Write as _;
    line.clear();
    for (i, v) in row.iter().enumerate() {
        if i > 0 {
            line.push(',');
        }
        write!(line, "{v}").ok();
    }
    line.push('\n');
}

/// Write JSON, pretty-printed, with a trailing newline.
pub fn write_json(path: &Path, v: &serde_json::Value) -> Result<()> {
    let mut s = serde_json::to_string_pretty(v)?;
    s.push('\n');
    std::fs::write(path, s).with_context(|| format!("cannot write {}", path.display()))
}

/// A JSON number, or null if not finite.
pub fn num(v: f64) -> serde_json::Value {
    serde_json::Number::from_f64(v).map_or(serde_json::Value::Null, serde_json::Value::Number)
}

/// SHA-256 of a file's bytes, as lower-case hex (what `sha256sum` prints).
pub fn sha256_file(path: &Path) -> std::io::Result<String> {
    use sha2::Digest;
    let mut f = std::fs::File::open(path)?;
    let mut h = sha2::Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        h.update(&buf[..n]);
    }
    Ok(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
}
