//! Reading input files within size limits, so that a huge file or a special file
//! (`/dev/zero`, a FIFO fed forever) fails quickly with a message instead of filling memory.
//!
//! - Scenario and limit-curve files are read whole, at most [`MAX_TEXT_FILE_BYTES`] (16 MiB).
//! - Acceleration records (`maglev ride`) are streamed row by row through [`RowBound`]: at
//!   most [`MAX_ROW_BYTES`] (1 MiB) per row, and the caller counts rows against
//!   [`MAX_RECORD_ROWS`].

use anyhow::{anyhow, Result};
use std::cell::Cell;
use std::io::Read;
use std::path::Path;
use std::rc::Rc;

/// Largest scenario or limit-curve file read (bytes): 16 MiB, far above any real one (the
/// ODU scenario is 3 kB; a limit curve of 100,000 vertices is about 3 MB).
pub const MAX_TEXT_FILE_BYTES: u64 = 16 * 1024 * 1024;

/// Largest row of an acceleration record (bytes), with the comment lines before it: 1 MiB.
pub const MAX_ROW_BYTES: u64 = 1024 * 1024;

/// Most data rows of an acceleration record `maglev ride` reads: 36 million, 10 hours at
/// 1 kHz (8 bytes per sample and per time: under 1 GB of memory at the limit).
pub const MAX_RECORD_ROWS: usize = 36_000_000;

/// `bytes` in binary units for messages (`16 MiB`, `1 MiB`, `512 kiB`, `100 bytes`).
pub fn size_text(bytes: u64) -> String {
    const MIB: u64 = 1024 * 1024;
    if bytes >= MIB && bytes % MIB == 0 {
        format!("{} MiB", bytes / MIB)
    } else if bytes >= 1024 && bytes % 1024 == 0 {
        format!("{} kiB", bytes / 1024)
    } else {
        format!("{bytes} bytes")
    }
}

/// The text of `path`, read whole if it holds at most `limit` bytes of UTF-8. `what` names
/// the kind of file in messages (`scenario`, `criterion file`): `cannot read scenario
/// /dev/zero: larger than the 16 MiB limit ...`. Special files are read through the same
/// bound, so an endless one stops after `limit + 1` bytes.
pub fn read_text(path: &Path, what: &str, limit: u64) -> Result<String> {
    let name = path.display();
    let fail = |why: String| anyhow!("cannot read {what} {name}: {why}");
    let file = std::fs::File::open(path).map_err(|e| fail(e.to_string()))?;
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| fail(e.to_string()))?;
    if bytes.len() as u64 > limit {
        let found = match std::fs::metadata(path) {
            Ok(m) if m.is_file() => format!("it has {} bytes", m.len()),
            _ => format!("more than {limit} bytes were read and it is not a regular file"),
        };
        return Err(fail(format!(
            "larger than the {} limit of {what}s ({found}); is this the right file?",
            size_text(limit)
        )));
    }
    String::from_utf8(bytes).map_err(|e| {
        fail(format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ))
    })
}

/// The error a [`RowBound`] returns when a row is too long; its text names the limit.
#[derive(Debug)]
pub struct RowTooLong {
    /// The limit (bytes).
    pub limit: u64,
}

impl std::fmt::Display for RowTooLong {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "no complete row within {} (the limit of a row and the comment lines before it); is this a CSV text file?",
            size_text(self.limit)
        )
    }
}

impl std::error::Error for RowTooLong {}

/// A reader that fails with [`RowTooLong`] once more than `limit` bytes have been read
/// since the last [`RowCounter::next_row`]: the CSV parser above it then cannot buffer an
/// endless row. Read-ahead of the parser's buffer (8 kiB) counts towards the next row.
pub struct RowBound<R> {
    inner: R,
    read: Rc<Cell<u64>>,
    limit: u64,
}

/// Handle to tell a [`RowBound`] that a row is complete.
#[derive(Clone)]
pub struct RowCounter(Rc<Cell<u64>>);

impl RowCounter {
    /// A row was parsed: its bytes no longer count.
    pub fn next_row(&self) {
        self.0.set(0);
    }
}

impl<R: Read> RowBound<R> {
    /// Bounds `inner` to `limit` bytes per row; the counter resets the count.
    pub fn new(inner: R, limit: u64) -> (Self, RowCounter) {
        let read = Rc::new(Cell::new(0));
        let counter = RowCounter(Rc::clone(&read));
        (Self { inner, read, limit }, counter)
    }
}

impl<R: Read> Read for RowBound<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.read.get() > self.limit {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                RowTooLong { limit: self.limit },
            ));
        }
        let n = self.inner.read(buf)?;
        self.read.set(self.read.get() + n as u64);
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows within the bound pass, one beyond it fails with `RowTooLong`, and resetting after
    /// each row lets a long stream of short rows through.
    #[test]
    fn row_bound_limits_each_row() {
        let rows = "1,2\n".repeat(10_000);
        let (bound, counter) = RowBound::new(rows.as_bytes(), 64);
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .buffer_capacity(16)
            .from_reader(bound);
        let mut rec = csv::StringRecord::new();
        let mut n = 0;
        while reader.read_record(&mut rec).unwrap() {
            counter.next_row();
            n += 1;
        }
        assert_eq!(n, 10_000);

        let long = format!("1,2\n{}\n", "9".repeat(200));
        let (bound, counter) = RowBound::new(long.as_bytes(), 64);
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .buffer_capacity(16)
            .from_reader(bound);
        assert!(reader.read_record(&mut rec).unwrap());
        counter.next_row();
        let e = reader.read_record(&mut rec).unwrap_err();
        let csv::ErrorKind::Io(io) = e.kind() else {
            panic!("{e}")
        };
        assert!(io.get_ref().is_some_and(|e| e.is::<RowTooLong>()), "{io}");
    }

    #[test]
    fn sizes_in_binary_units() {
        assert_eq!(size_text(16 * 1024 * 1024), "16 MiB");
        assert_eq!(size_text(1024 * 1024), "1 MiB");
        assert_eq!(size_text(2048), "2 kiB");
        assert_eq!(size_text(100), "100 bytes");
    }
}
