//! Published values of the seed paper (ODU maglev, MADYMO/NASTRAN), for side-by-side reports.
//! These are the paper's numbers, never inputs to the model.

/// Table 2, guideway modes 1-3 (Hz): Euler-Bernoulli beam as the paper reports it.
pub const TABLE2_EULER_BERNOULLI_HZ: [f64; 3] = [2.82, 11.71, 25.43];
/// Table 2, guideway modes 1-3 (Hz): experiment.
pub const TABLE2_EXPERIMENT_HZ: [f64; 3] = [3.18, 11.93, 25.56];
/// Table 2, guideway modes 1-3 (Hz): NASTRAN FE model.
pub const TABLE2_NASTRAN_HZ: [f64; 3] = [2.92, 11.11, 23.57];
/// Vehicle body modes (Hz) from MADYMO: heave, pitch, roll.
pub const MADYMO_BODY_HZ: [f64; 3] = [4.13, 4.98, 1.74];
/// Vehicle body modes (Hz) from MSC-NASTRAN: heave, pitch, roll.
pub const NASTRAN_BODY_HZ: [f64; 3] = [4.72, 4.35, 1.96];
/// Reported mid-span deflections of spans 2 and 3 at 20 m/s (m).
pub const MIDSPAN_DEFLECTION_SPANS_2_3: [f64; 2] = [0.011, 0.0105];
/// The AGT peak vertical acceleration limit: 0.05 g (m/s^2, with g = 9.80665).
pub const ACCEL_LIMIT: f64 = crate::ride::PEAK_LIMIT;
