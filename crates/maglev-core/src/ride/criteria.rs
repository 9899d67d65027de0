//! PSD limit curves supplied as data (e.g. a digitised UTACV curve) and the bin-by-bin
//! comparison of an acceleration PSD with them (`docs/ride-quality.md` §2.3).
//! No curve is built in: the UTACV break points are not available from a citable source.

use super::error::RideError;
use super::psd::Psd;

/// A named upper-limit curve on a one-sided acceleration PSD: vertices `(f [Hz], G [g^2/Hz])`,
/// strictly increasing in frequency, interpolated linearly in log-log coordinates and valid
/// only between the first and the last vertex frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitCurve {
    name: String,
    vertices: Vec<(f64, f64)>,
}

/// Outcome of comparing a PSD with one [`LimitCurve`].
#[derive(Debug, Clone, PartialEq)]
pub struct CriterionResult {
    /// Name of the curve.
    pub name: String,
    /// Largest `G(f_k) / G_lim(f_k)` over the compared bins (dimensionless); `None` when no
    /// bin was compared.
    pub worst_ratio: Option<f64>,
    /// Bin frequency where the largest ratio occurs (Hz); `None` when no bin was compared.
    pub worst_frequency_hz: Option<f64>,
    /// Number of PSD bins inside the curve's frequency range.
    pub bins_compared: usize,
    /// `true` when at least one bin was compared and every ratio is `<= 1`. A curve whose
    /// range holds no PSD bin does **not** pass (`bins_compared == 0`, `pass == false`):
    /// nothing was checked.
    pub pass: bool,
}

impl LimitCurve {
    /// Builds a curve from `(f [Hz], G [g^2/Hz])` vertices.
    ///
    /// # Errors
    /// [`RideError::TooFewVertices`] for fewer than 2 vertices,
    /// [`RideError::NonPositiveFrequency`] / [`RideError::NonPositiveLimit`] for a zero,
    /// negative or non-finite value, [`RideError::UnsortedVertex`] when a frequency is not
    /// above the previous one. Each names the zero-based vertex index.
    pub fn new(name: impl Into<String>, vertices: Vec<(f64, f64)>) -> Result<Self, RideError> {
        let name = name.into();
        if vertices.len() < 2 {
            return Err(RideError::TooFewVertices {
                name,
                count: vertices.len(),
            });
        }
        for (index, &(frequency_hz, limit)) in vertices.iter().enumerate() {
            if !(frequency_hz.is_finite() && frequency_hz > 0.0) {
                return Err(RideError::NonPositiveFrequency {
                    name,
                    index,
                    frequency_hz,
                });
            }
            if !(limit.is_finite() && limit > 0.0) {
                return Err(RideError::NonPositiveLimit { name, index, limit });
            }
        }
        if let Some(index) = (1..vertices.len()).find(|&i| vertices[i].0 <= vertices[i - 1].0) {
            return Err(RideError::UnsortedVertex {
                name,
                index,
                frequency_hz: vertices[index].0,
                previous: index - 1,
                previous_hz: vertices[index - 1].0,
            });
        }
        Ok(Self { name, vertices })
    }

    /// Name of the curve.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Vertices `(f [Hz], G [g^2/Hz])`, strictly increasing in frequency.
    pub fn vertices(&self) -> &[(f64, f64)] {
        &self.vertices
    }

    /// Frequency range `[f_first, f_last]` over which the curve is defined (Hz).
    pub fn frequency_range(&self) -> (f64, f64) {
        let first = self.vertices.first().map_or(f64::NAN, |v| v.0);
        let last = self.vertices.last().map_or(f64::NAN, |v| v.0);
        (first, last)
    }

    /// Limit `G_lim(f)` (g^2/Hz) at `f` (Hz) by log-log interpolation,
    /// `G_i (f / f_i)^n_i` with `n_i = ln(G_{i+1}/G_i) / ln(f_{i+1}/f_i)`; exact at the
    /// vertices. `None` outside `[f_first, f_last]` or for non-finite `f`.
    pub fn limit_at(&self, f: f64) -> Option<f64> {
        let (first, last) = self.frequency_range();
        if !(f >= first && f <= last) {
            return None;
        }
        // Index of the first vertex above f; 1..=len because f >= first.
        let upper = self.vertices.partition_point(|v| v.0 <= f);
        let (f_i, g_i) = self.vertices[upper - 1];
        if f == f_i {
            return Some(g_i);
        }
        let (f_j, g_j) = *self.vertices.get(upper)?;
        let slope = (g_j / g_i).ln() / (f_j / f_i).ln();
        Some(g_i * (f / f_i).powf(slope))
    }

    /// Compares a one-sided PSD **in g^2/Hz** with the curve, bin by bin, at every bin with
    /// `f_first <= f_k <= f_last`. Ties keep the lowest-frequency worst bin.
    pub fn compare(&self, psd_g2: &Psd) -> CriterionResult {
        let mut worst: Option<(f64, f64)> = None;
        let mut bins_compared = 0;
        for (&f, &g) in psd_g2.frequency_hz.iter().zip(&psd_g2.density) {
            let Some(limit) = self.limit_at(f) else {
                continue;
            };
            bins_compared += 1;
            let ratio = g / limit;
            if worst.is_none_or(|(r, _)| ratio > r) {
                worst = Some((ratio, f));
            }
        }
        CriterionResult {
            name: self.name.clone(),
            worst_ratio: worst.map(|w| w.0),
            worst_frequency_hz: worst.map(|w| w.1),
            bins_compared,
            pass: worst.is_some_and(|(r, _)| r <= 1.0),
        }
    }
}
