//! Where recorded rows go: a [`Recorder`] receives the channel list once and then one row per
//! output instant. [`Record`] keeps them in memory; the CLI's writers stream them to files.

use crate::model::{Channel, Model, Quantity};

/// A sink for recorded rows.
pub trait Recorder {
    /// Called once before the first row, with the channels in column order.
    fn start(&mut self, channels: &[Channel]) {
        let _ = channels;
    }
    /// One row: a value per channel (all finite).
    fn record(&mut self, row: &[f64]);
}

/// Recorded signals in memory: one row per output instant, columns described by
/// [`Record::channels`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Record {
    /// The channels, in column order.
    pub channels: Vec<Channel>,
    /// Row-major values, `rows * channels.len()`.
    pub data: Vec<f64>,
}

impl Recorder for Record {
    fn start(&mut self, channels: &[Channel]) {
        self.channels = channels.to_vec();
        self.data.clear();
    }
    fn record(&mut self, row: &[f64]) {
        self.data.extend_from_slice(row);
    }
}

impl Record {
    /// An empty record with room for every row of `model`'s run, reserved when it can be: a
    /// record too large for memory grows until it fails instead of aborting here (the CLI
    /// streams and refuses such runs before they start).
    pub fn for_run(model: &Model) -> Self {
        let mut record = Self::default();
        let rows = model.output_rows() as usize + 1;
        let _ = record
            .data
            .try_reserve_exact(rows.saturating_mul(model.channels().len()));
        record
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        if self.channels.is_empty() {
            0
        } else {
            self.data.len() / self.channels.len()
        }
    }
    /// Column names, in order.
    pub fn names(&self) -> Vec<&str> {
        self.channels.iter().map(|c| c.name.as_str()).collect()
    }
    /// Index of the channel named `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.channels.iter().position(|c| c.name == name)
    }
    /// Index of item `index` of `quantity`.
    pub fn find(&self, quantity: Quantity, index: usize) -> Option<usize> {
        self.channels
            .iter()
            .position(|c| c.quantity == quantity && c.index == index)
    }
    /// The columns of every item of `quantity`, in order.
    pub fn columns_of(&self, quantity: Quantity) -> Vec<usize> {
        (0..self.channels.len())
            .filter(|&i| self.channels[i].quantity == quantity)
            .collect()
    }
    /// Column `i` as a vector.
    pub fn column_at(&self, i: usize) -> Vec<f64> {
        let n = self.channels.len();
        self.data.chunks_exact(n).map(|r| r[i]).collect()
    }
    /// The column named `name`, if present.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        self.index(name).map(|i| self.column_at(i))
    }
    /// The column of item `index` of `quantity`, if present.
    pub fn column_of(&self, quantity: Quantity, index: usize) -> Option<Vec<f64>> {
        self.find(quantity, index).map(|i| self.column_at(i))
    }
}
