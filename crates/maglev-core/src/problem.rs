//! Input problems: every physical quantity is checked in one place, and each problem names the
//! scenario key it belongs to, so the CLI and library users get the same messages.

/// A value that cannot describe a physical system.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}: {reason}")]
pub struct Problem {
    /// Scenario key, e.g. `guideway.spans[1]`.
    pub key: String,
    /// Why it is rejected (and, where useful, what to do).
    pub reason: String,
}

/// Collects every problem found, instead of stopping at the first.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Checker {
    /// Problems so far, in the order found.
    pub problems: Vec<Problem>,
}

impl Checker {
    /// Record a problem.
    pub fn push(&mut self, key: impl Into<String>, reason: impl Into<String>) {
        self.problems.push(Problem {
            key: key.into(),
            reason: reason.into(),
        });
    }
    /// `v` must be finite and > 0.
    pub fn positive(&mut self, key: impl Into<String>, v: f64) {
        if !(v.is_finite() && v > 0.0) {
            self.push(key, format!("must be a positive finite number (got {v})"));
        }
    }
    /// `v` must be finite and >= 0.
    pub fn non_negative(&mut self, key: impl Into<String>, v: f64) {
        if !(v.is_finite() && v >= 0.0) {
            self.push(key, format!("must be a finite number >= 0 (got {v})"));
        }
    }
    /// `v` must be finite.
    pub fn finite(&mut self, key: impl Into<String>, v: f64) {
        if !v.is_finite() {
            self.push(key, format!("must be a finite number (got {v})"));
        }
    }
    /// The first problem, if any.
    pub fn first(self) -> Result<(), Problem> {
        self.problems.into_iter().next().map_or(Ok(()), Err)
    }
}

/// A bad row of a table (a PSD table, a measured profile, a speed profile).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{}{reason}", row.map_or(String::new(), |r| format!("row {r}: ")), column.map_or(String::new(), |c| format!("{c}: ")))]
pub struct TableError {
    /// 0-based index among the data rows (`None`: the table as a whole).
    pub row: Option<usize>,
    /// Column name, when one column is at fault.
    pub column: Option<&'static str>,
    /// Why.
    pub reason: String,
}

impl TableError {
    pub(crate) fn at(row: usize, column: &'static str, reason: String) -> Self {
        Self {
            row: Some(row),
            column: Some(column),
            reason,
        }
    }
    pub(crate) fn table(reason: String) -> Self {
        Self {
            row: None,
            column: None,
            reason,
        }
    }
}
