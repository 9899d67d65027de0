//! Ride quality: Welch PSD, ISO 2631-1 weighting, Sperling index, PSD limit curves.
