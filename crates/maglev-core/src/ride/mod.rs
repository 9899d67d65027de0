//! Ride quality: Welch PSD, ISO 2631-1 weighting, Sperling index, PSD limit curves.
//!
//! Everything works in SI units on dynamic acceleration (perturbation about the static
//! equilibrium, gravity removed) in m/s^2 unless a name says otherwise; PSDs are one-sided.
//! [`assess()`] runs the whole evaluation of one axis. Conventions and sources: `docs/ride-quality.md`.

mod assess;
mod criteria;
mod error;
mod iso2631;
mod psd;
mod sperling;

pub use assess::{assess, RideAssessment, PEAK_LIMIT, PEAK_LIMIT_G, STANDARD_GRAVITY};
pub use criteria::{CriterionResult, LimitCurve};
pub use error::{compact_number, RideError};
pub use iso2631::{
    comfort_reaction, filter, filter_with, weighted_rms_from_psd, Weighting, ISO_F_HI_HZ, ISO_F_LO_HZ,
};
pub use psd::{
    default_segment_length, welch, Detrend, Psd, WelchOptions, Window, DEFAULT_OVERLAP, DEFAULT_SEGMENT_S,
    DEFAULT_WINDOW,
};
pub use sperling::{
    sperling_comfort, sperling_correction, sperling_from_psd, sperling_sine, sperling_weighting,
    SPERLING_BAND_HZ,
};

/// Direction of the carbody acceleration being assessed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// Vertical (z): ISO 2631-1 Wk, Sperling B_z.
    Vertical,
    /// Lateral (y): ISO 2631-1 Wd, Sperling B_y = 1.25 B_z.
    Lateral,
}

impl Axis {
    /// ISO 2631-1 weighting for this axis (Wk vertical, Wd lateral).
    pub fn iso_weighting(self) -> Weighting {
        match self {
            Axis::Vertical => Weighting::Wk,
            Axis::Lateral => Weighting::Wd,
        }
    }
}
