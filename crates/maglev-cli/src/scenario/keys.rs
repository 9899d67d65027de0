//! Every scenario key with its unit, default and meaning: the one list that the parser reads
//! its defaults from ([`default_of`]), that `maglev keys` and the README's key table print, and
//! that unknown keys are checked against.

use crate::ride::settings::window_name;
use maglev_core::guideway::profile::random::{DEFAULT_WAVELENGTH_MAX, DEFAULT_WAVELENGTH_MIN};
use maglev_core::ride::{DEFAULT_OVERLAP, DEFAULT_WINDOW};
use KeyDefault::{Absent, Bool, Integer, Number, Required, Rule, Word};

/// The default of a key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum KeyDefault {
    /// The key must be given.
    Required,
    /// Optional, with no value of its own (what its absence means is in the meaning).
    Absent,
    /// A number, filled in when the key is left out.
    Number(f64),
    /// A whole number.
    Integer(i64),
    /// A boolean.
    Bool(bool),
    /// A word (a TOML string).
    Word(&'static str),
    /// Derived from other keys or the context, as the text says.
    Rule(&'static str),
}

impl KeyDefault {
    /// The default as `maglev keys` shows it (a value as TOML writes it).
    pub fn shown(&self) -> String {
        match *self {
            KeyDefault::Required => "required".into(),
            KeyDefault::Absent => "-".into(),
            KeyDefault::Number(v) => format!("{v}"),
            KeyDefault::Integer(v) => format!("{v}"),
            KeyDefault::Bool(v) => format!("{v}"),
            KeyDefault::Word(w) => format!("\"{w}\""),
            KeyDefault::Rule(t) => t.into(),
        }
    }
}

/// One documented scenario key.
pub struct KeyDoc {
    /// Dotted path; `[]` marks an array of tables.
    pub key: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// Default.
    pub default: KeyDefault,
    /// Meaning.
    pub meaning: &'static str,
}

macro_rules! keys {
    ($( $k:literal, $u:literal, $d:expr, $m:literal; )*) => { &[ $( KeyDoc { key: $k, unit: $u, default: $d, meaning: $m } ),* ] };
}

/// Every scenario key.
pub const KEYS: &[KeyDoc] = keys! {
    "name", "-", Rule("file name"), "Scenario name; names the default output folder.";
    "guideway.spans", "m", Rule("required unless guideway.structures"), "Span lengths in travel order. An entry may be `{ count = N, length = L }` for N equal spans. Not with [[guideway.structures]].";
    "guideway.support", "-", Word("simply_supported"), "`\"continuous\"` (one beam pinned at every support) or `\"simply_supported\"` (independent spans). For guideway.spans only.";
    "guideway.structures[].spans", "m", Required, "A viaduct as a chain of structures in travel order (instead of guideway.spans): the span lengths of one unit of this structure (entries as in guideway.spans). Between structures, and between repetitions, an expansion joint: both beam ends pinned on one pier, no moment carried, each side deflecting on its own. Rigid ground before and after the route.";
    "guideway.structures[].support", "-", Word("simply_supported"), "`\"continuous\"` (the unit is one beam over its spans, pinned at every support) or `\"simply_supported\"` (each span its own beam).";
    "guideway.structures[].repeat", "-", Integer(1), "Units of this structure in a row, a whole number from 1 to 100000: `spans = [24.8, 24.8]`, `support = \"continuous\"`, `repeat = 500` is 1000 spans in continuous units of two.";
    "guideway.structures[].youngs_modulus", "Pa", Rule("guideway.youngs_modulus"), "Young's modulus E of this structure.";
    "guideway.structures[].density", "kg/m3", Rule("guideway.density"), "Density rho of this structure.";
    "guideway.structures[].area", "m2", Rule("guideway.area"), "Cross-section area A of this structure.";
    "guideway.structures[].second_moment", "m4", Rule("guideway.second_moment"), "Second moment of area I of this structure.";
    "guideway.structures[].damping_ratio", "-", Rule("guideway.damping_ratio"), "Modal damping ratio of this structure's modes.";
    "guideway.youngs_modulus", "Pa", Required, "Young's modulus E.";
    "guideway.density", "kg/m3", Required, "Density rho.";
    "guideway.area", "m2", Required, "Cross-section area A.";
    "guideway.second_moment", "m4", Required, "Second moment of area I about the bending axis.";
    "guideway.damping_ratio", "-", Number(0.02), "Modal damping ratio applied to every mode (assumption: the paper gives none); 0 allowed.";
    "guideway.elements_per_span", "-", Integer(12), "Euler-Bernoulli beam elements per span.";
    "guideway.max_mode_frequency", "Hz", Number(300.0), "Modes above this frequency are not retained in the time integration.";
    "guideway.irregularity.spectrum", "-", Required, "Random irregularity of the levitation surface, added to everything else (the table `[guideway.irregularity]` is optional: without it there is none): the one-sided target PSD of each rail, `\"german_low\"`, `\"german_high\"`, `\"fra_1\"` .. `\"fra_6\"` (formulas, coefficients and sources in docs/surface.md), `\"power_law\"` (with reference_psd, reference_wavenumber, exponent) or `\"file\"` (with file).";
    "guideway.irregularity.file", "-", Absent, "spectrum = \"file\": PSD table, CSV `wavenumber_rad_per_m,psd_m2_per_rad_per_m` (rad/m, m2/(rad/m)), wavenumbers strictly increasing, values positive, interpolated log-log; relative to the scenario's folder.";
    "guideway.irregularity.reference_psd", "m2/(rad/m)", Absent, "spectrum = \"power_law\": A in S = A (Omega / Omega_0)^-n (required for it).";
    "guideway.irregularity.reference_wavenumber", "rad/m", Absent, "spectrum = \"power_law\": Omega_0 (required for it).";
    "guideway.irregularity.exponent", "-", Absent, "spectrum = \"power_law\": n (required for it; 2 for an ISO 8608 class).";
    "guideway.irregularity.seed", "-", Required, "Seed of the random phases, a whole number >= 0: the same seed gives the same profile on every machine and at any thread count.";
    "guideway.irregularity.wavelength_min", "m", Number(DEFAULT_WAVELENGTH_MIN), "Shortest wavelength of the irregularity (the band's upper wavenumber 2 pi / wavelength_min).";
    "guideway.irregularity.wavelength_max", "m", Number(DEFAULT_WAVELENGTH_MAX), "Longest wavelength of the irregularity, above wavelength_min.";
    "guideway.irregularity.scale", "-", Number(1.0), "Amplitude factor: the PSD is multiplied by its square; 0 gives no irregularity.";
    "guideway.irregularity.sides", "-", Word("identical"), "`\"identical\"` (both rails the same: no roll excitation) or `\"independent\"` (each rail a realisation of the spectrum, partly coherent: the same at long wavelengths, independent at short ones, coherence Omega_s^2 / (Omega^2 + Omega_s^2) with Omega_s = 0.438 rad/m; roll is excited; see docs/surface.md).";
    "guideway.profile_file", "-", Absent, "Measured surface profile, added to everything else: CSV `position,elevation` (both rails) or `position,left,right`, in m, positions in route coordinates strictly increasing and at most 1 m apart; natural cubic spline, the end values held beyond; relative to the scenario's folder.";
    "guideway.camber", "m", Absent, "Camber of every span at mid-span, positive upward: 4 c xi (1 - xi) with xi the position in the span (zero at the supports); none when absent.";
    "guideway.settlement[].support", "-", Required, "Support that has settled: 0 at x = 0, k at the end of span k.";
    "guideway.settlement[].value", "m", Required, "Settlement, positive: the support is lower; linear to zero at the neighbouring supports (over one span length along an approach).";
    "guideway.steps[].support", "-", Required, "Support with a step in the surface: 0 at x = 0, k at the end of span k.";
    "guideway.steps[].value", "m", Required, "Step, positive: the surface from the support on is higher (a jump; use a ramp feature for a finite transition).";
    "guideway.features[].kind", "-", Required, "Local feature of the surface: `\"dip\"` (-depth (1 - cos 2 pi xi) / 2), `\"bump\"` (+height (1 - cos 2 pi xi) / 2) or `\"ramp\"` (height (1 - cos pi xi) / 2, then height after it), xi = (x - position) / length.";
    "guideway.features[].position", "m", Required, "Start of the feature (route coordinate).";
    "guideway.features[].length", "m", Required, "Length of the feature, > 0.";
    "guideway.features[].depth", "m", Absent, "dip: depth at its middle, > 0 downward (required for a dip, not for the others).";
    "guideway.features[].height", "m", Absent, "bump: height at its middle, > 0 upward; ramp: level after it, positive upward (required for them, not for a dip).";
    "vehicle.kind", "-", Required, "`\"moving_force\"`, `\"sprung_mass\"` or `\"maglev\"`.";
    "vehicle.forces[].offset", "m", Required, "moving_force: offset of the force from the reference point, positive ahead.";
    "vehicle.forces[].force", "N", Required, "moving_force: force on the guideway, positive downward.";
    "vehicle.mass", "kg", Required, "sprung_mass: mass.";
    "vehicle.stiffness", "N/m", Required, "sprung_mass: spring stiffness.";
    "vehicle.damping", "N s/m", Number(0.0), "sprung_mass: damper coefficient.";
    "vehicle.body.mass", "kg", Required, "maglev: car body mass.";
    "vehicle.body.pitch_inertia", "kg m2", Required, "maglev: body moment of inertia about the lateral axis.";
    "vehicle.body.roll_inertia", "kg m2", Required, "maglev: body moment of inertia about the longitudinal axis.";
    "vehicle.body.initial_heave", "m", Absent, "maglev: heave of the body above its static equilibrium at t = 0, everything else static (absent: none): a disturbance, to see whether the levitation at rest settles or vibrates by itself (`summary.json` `oscillation`).";
    "vehicle.bogies[].mass", "kg", Required, "maglev: bogie mass.";
    "vehicle.bogies[].pitch_inertia", "kg m2", Required, "maglev: bogie pitch inertia.";
    "vehicle.bogies[].roll_inertia", "kg m2", Required, "maglev: bogie roll inertia.";
    "vehicle.bogies[].position", "m", Required, "maglev: bogie centre from the body's centre of gravity, positive ahead.";
    "vehicle.magnets[].bogie", "-", Required, "maglev: index (from 0) of the bogie the magnet hangs from. Magnet k of the file (from 0) is `gap_<k+1>` in the outputs.";
    "vehicle.magnets[].x", "m", Required, "maglev: magnet centre from its bogie's centre, positive ahead.";
    "vehicle.magnets[].y", "m", Number(0.0), "maglev: lateral offset from the vehicle's centre line, positive left.";
    "vehicle.magnets[].mass", "kg", Required, "maglev: magnet mass (or from vehicle.magnet_defaults).";
    "vehicle.magnets[].stiffness", "N/m", Required, "maglev: magnet-to-bogie (hockey stick) stiffness (or from vehicle.magnet_defaults).";
    "vehicle.magnets[].damping", "N s/m", Number(0.0), "maglev: magnet-to-bogie damping.";
    "vehicle.magnets[].length", "m", Number(1.0), "maglev: pole length, used when levitation.spread_over_length is true.";
    "vehicle.magnet_rows[].bogie", "-", Required, "maglev, compact form (instead of vehicle.magnets, not with it): index of the bogie the row's magnets hang from. Rows expand in order, each in list order.";
    "vehicle.magnet_rows[].x", "m", Required, "maglev, compact form: magnet centres from the bogie's centre, positive ahead: a list (one per magnet) or one number for the whole row.";
    "vehicle.magnet_rows[].y", "m", Number(0.0), "maglev, compact form: lateral offsets from the centre line, positive left: a list or one number. All lists of a row have the same length.";
    "vehicle.magnet_rows[].mass", "kg", Required, "maglev, compact form: magnet mass, a list or one number (or from vehicle.magnet_defaults).";
    "vehicle.magnet_rows[].stiffness", "N/m", Required, "maglev, compact form: magnet-to-bogie stiffness, a list or one number (or from vehicle.magnet_defaults).";
    "vehicle.magnet_rows[].damping", "N s/m", Number(0.0), "maglev, compact form: magnet-to-bogie damping, a list or one number.";
    "vehicle.magnet_rows[].length", "m", Number(1.0), "maglev, compact form: pole length, a list or one number.";
    "vehicle.magnet_defaults.mass", "kg", Absent, "maglev: mass of every magnet that gives none itself.";
    "vehicle.magnet_defaults.stiffness", "N/m", Absent, "maglev: magnet-to-bogie stiffness of every magnet that gives none itself.";
    "vehicle.magnet_defaults.damping", "N s/m", Absent, "maglev: magnet-to-bogie damping of every magnet that gives none itself.";
    "vehicle.magnet_defaults.length", "m", Absent, "maglev: pole length of every magnet that gives none itself.";
    "vehicle.springs[].bogie", "-", Required, "maglev: index of the bogie under the secondary spring.";
    "vehicle.springs[].x", "m", Required, "maglev: spring position from the body's centre of gravity, positive ahead (the bogie end is at the same point).";
    "vehicle.springs[].y", "m", Number(0.0), "maglev: lateral position from the centre line, positive left.";
    "vehicle.springs[].stiffness", "N/m", Required, "maglev: vertical stiffness (or from vehicle.spring_defaults).";
    "vehicle.springs[].damping", "N s/m", Absent, "maglev: damping coefficient (give this or damping_ratio).";
    "vehicle.springs[].damping_ratio", "-", Number(0.0), "maglev: damping ratio, c = 2 zeta sqrt(k m) with m the body mass times the spring's stiffness share.";
    "vehicle.spring_defaults.stiffness", "N/m", Absent, "maglev: stiffness of every secondary spring that gives none itself.";
    "vehicle.spring_defaults.damping", "N s/m", Absent, "maglev: damping coefficient of every spring that gives neither damping nor damping_ratio (give this or damping_ratio).";
    "vehicle.spring_defaults.damping_ratio", "-", Absent, "maglev: damping ratio of every spring that gives neither damping nor damping_ratio.";
    "levitation.force_law", "-", Word("nonlinear"), "`\"nonlinear\"` F = C (I/gap)^2 with PD current about a bias; `\"linearized\"` its tangent at the nominal gap; `\"paper\"` the paper's Eqs. 4-7, error signs kept.";
    "levitation.nominal_gap", "m", Number(0.00762), "Desired air gap g0 (0.3 in).";
    "levitation.magnet_constant", "N m2/A2", Number(0.002168), "C = mu0 N^2 A / 4.";
    "levitation.proportional_gain", "A/m", Number(110.0 / 0.0254), "kp (110 A/in).";
    "levitation.derivative_gain", "A s/m", Number(1.5 / 0.0254), "kd (1.5 A s/in).";
    "levitation.spread_over_length", "-", Bool(false), "Spread each magnet's force and sensed gap over its length instead of its centre.";
    "levitation.max_gap", "m", Number(0.02), "A gap above this means levitation is lost: the run fails.";
    "levitation.max_current", "A", Number(100.0), "A current above this fails the run.";
    "levitation.coil", "-", Absent, "The magnet's electrical model: absent or `\"ideal_current\"`, the current follows the command at once (the paper's model); or `\"voltage\"`: a coil of inductance L(gap) = leakage_inductance + 2 C / gap and resistance R with back-EMF, driven by the current loop V = R I + k_I (I_ref - I), |V| <= max_voltage, I >= 0 (docs/electrics.md).";
    "levitation.leakage_inductance", "H", Number(0.0), "voltage coil: inductance in series that does not depend on the gap.";
    "levitation.resistance", "ohm", Number(1.0), "voltage coil: coil resistance R, fed forward by the current loop.";
    "levitation.current_gain", "V/A", Number(360.0), "voltage coil: current-loop gain k_I; the loop's time constant is L(g0) / k_I (0.57 H / 360 V/A = 1.6 ms, about 100 Hz, with the defaults).";
    "levitation.max_voltage", "V", Number(300.0), "voltage coil: supply limit |V| <= max_voltage; it must exceed R I0 of every magnet.";
    "levitation.integral_gain", "A/(m s)", Absent, "Controller (absent: no such term): ki on the integral of the gap error (held while the current is at 0 or at max_current).";
    "levitation.velocity_gain", "A s/m", Absent, "Controller (absent: no such term): kv on the magnet's absolute vertical velocity, positive downward (away from the guideway); sensed at the last step.";
    "levitation.acceleration_gain", "A s2/m", Absent, "Controller (absent: no such term): ka on the magnet's absolute vertical acceleration, positive downward; sensed at the last step.";
    "levitation.rate_filter", "s", Absent, "Controller (absent: no such term): time constant of the first-order low-pass filter on the gap rate (0: none).";
    "levitation.delay", "s", Absent, "Controller (absent: no such term): pure delay of the current command (sensing and computation).";
    "vehicle.magnets[].levitation.magnet_constant", "N m2/A2", Absent, "maglev: this magnet's own levitation.magnet_constant (a table `[vehicle.magnets.levitation]` of the magnet, for mixed designs; what it leaves out comes from levitation.*)";
    "vehicle.magnets[].levitation.proportional_gain", "A/m", Absent, "maglev: this magnet's own levitation.proportional_gain";
    "vehicle.magnets[].levitation.derivative_gain", "A s/m", Absent, "maglev: this magnet's own levitation.derivative_gain";
    "vehicle.magnets[].levitation.coil", "-", Absent, "maglev: this magnet's own levitation.coil";
    "vehicle.magnets[].levitation.leakage_inductance", "H", Absent, "maglev: this magnet's own levitation.leakage_inductance";
    "vehicle.magnets[].levitation.resistance", "ohm", Absent, "maglev: this magnet's own levitation.resistance";
    "vehicle.magnets[].levitation.current_gain", "V/A", Absent, "maglev: this magnet's own levitation.current_gain";
    "vehicle.magnets[].levitation.max_voltage", "V", Absent, "maglev: this magnet's own levitation.max_voltage";
    "vehicle.magnets[].levitation.integral_gain", "A/(m s)", Absent, "maglev: this magnet's own levitation.integral_gain";
    "vehicle.magnets[].levitation.velocity_gain", "A s/m", Absent, "maglev: this magnet's own levitation.velocity_gain";
    "vehicle.magnets[].levitation.acceleration_gain", "A s2/m", Absent, "maglev: this magnet's own levitation.acceleration_gain";
    "vehicle.magnets[].levitation.rate_filter", "s", Absent, "maglev: this magnet's own levitation.rate_filter";
    "vehicle.magnets[].levitation.delay", "s", Absent, "maglev: this magnet's own levitation.delay";
    "train.cars[].offset", "m", Required, "train: distance of the car's reference point (its body's centre of gravity) behind the first car's; 0 for the first car, increasing from front to back. Outputs of car c (from 1) are prefixed `car_<c>_` (`car_2_gap_3`, `car_1_body_accel`).";
    "train.cars[].vehicle", "-", Rule("the scenario's [vehicle]"), "train: the car's vehicle, a file with a `[vehicle]` (and `[levitation]`) table, relative to the scenario's folder (other tables of that file are not read), or an inline table as `[vehicle]`; kind = \"maglev\".";
    "train.cars[].levitation", "-", Rule("the vehicle file's, else the scenario's [levitation]"), "train: the car's levitation, a table as `[levitation]`; every car levitates at the same nominal gap.";
    "train.couplers[].front", "-", Required, "train: number (from 1) of the car ahead joined by the coupler.";
    "train.couplers[].rear", "-", Required, "train: number (from 1) of the car behind.";
    "train.couplers[].stiffness", "N/m", Required, "train: vertical stiffness on the relative heave of the two attachment points.";
    "train.couplers[].damping", "N s/m", Number(0.0), "train: vertical damping on the relative heave rate of the attachment points.";
    "train.couplers[].pitch_stiffness", "N m/rad", Number(0.0), "train: rotational stiffness on the relative pitch of the two bodies.";
    "train.couplers[].front_x", "m", Rule("half-way between the cars' reference points"), "train: attachment on the front car's body from its centre of gravity, positive ahead (its rear end: negative).";
    "train.couplers[].rear_x", "m", Rule("half-way between the cars' reference points"), "train: attachment on the rear car's body from its centre of gravity, positive ahead (its front end: positive).";
    "motion.start", "m", Number(0.0), "Position of the vehicle's reference point at t = 0 (0 = start of the first span; negative = on the approach).";
    "motion.speed", "m/s", Required, "Cruise speed of the hold-ramp-cruise profile (required for it; not with `[[motion.segments]]` or `motion.file`, which replace it).";
    "motion.hold_time", "s", Number(0.0), "Time at rest before the ramp (hold-ramp-cruise profile only).";
    "motion.ramp_time", "s", Number(0.0), "Duration of the linear ramp from rest to cruise speed (hold-ramp-cruise profile only).";
    "motion.initial_speed", "m/s", Number(0.0), "`[[motion.segments]]` only: the speed at t = 0, where the first segment starts.";
    "motion.segments[].kind", "-", Required, "Piecewise speed profile instead of motion.speed (constant acceleration on each segment, each starting at the speed the one before ends with, from motion.start at motion.initial_speed at t = 0; after the last the speed is kept, so a profile ending at 0 stands there): `\"accelerate\"` or `\"brake\"` (exactly two of speed, rate, duration, distance; braking ends at 0 at the lowest), `\"cruise\"` (duration or distance; speed optional, and then it must be the speed it starts with) or `\"dwell\"` (at rest, for duration). An empty list is none (`--set 'motion.segments=[]'` removes a file's).";
    "motion.segments[].speed", "m/s", Absent, "accelerate, brake: the speed at the segment's end; cruise: the speed kept (a check that the segments join).";
    "motion.segments[].rate", "m/s2", Absent, "accelerate, brake: the magnitude of the acceleration or deceleration, > 0.";
    "motion.segments[].duration", "s", Absent, "The segment's duration, > 0 (a dwell needs it).";
    "motion.segments[].distance", "m", Absent, "accelerate, brake, cruise: the distance covered, > 0.";
    "motion.file", "-", Absent, "Piecewise speed profile from a CSV file instead of motion.speed or segments, relative to the scenario's folder: `time,speed` (s from 0, strictly increasing; m/s >= 0; the speed linear in time between rows, from motion.start) or `position,speed` (m, strictly increasing, the first row the start (motion.start, if given, must equal it); m/s >= 0; constant acceleration between rows, so the time between them is 2 dx / (v0 + v1), and two rows at rest in a row are refused). After the last row the last speed is kept.";
    "run.duration", "s", Required, "Simulated time, or `\"auto\"`: until every load point has left the guideway (see `motion.*`; or, for a piecewise profile that ends at rest on it, until the profile's end), plus 1 s for the guideway and vehicle to settle, rounded up to whole output intervals.";
    "run.time_step", "s", Number(0.0005), "Integration time step (Newmark average acceleration).";
    "run.output_interval", "s", Number(0.002), "Interval between output rows; a whole multiple of run.time_step (the default is rounded to the nearest, at least one step).";
    "run.record", "-", Rule("every column (fewer beyond 100 spans)"), "Columns written to timeseries.csv/.parquet, as glob patterns on the column names (`[\"gap_*\", \"deflection_mid_[1-5]\", \"body_accel\"]`): `*` any characters, `?` one, `[abc]` / `[a-z]` one of a set, `[N-M]` a whole number from N to M (all its digits: `[1-50]` is not 500); time is always written. A pattern that matches no column is an error. Left out: every column, except on a route of more than 100 spans: then `[\"*position\", \"*speed\", \"*gap_*\", \"*body_*\", \"*bogie_*\"]` (no mid-span deflection histories, their envelopes are in spans.csv and summary.json; no currents, voltages, forces, surface). The summary, ride quality and figures do not depend on it.";
    "ride.window", "-", Word(window_name(DEFAULT_WINDOW)), "Welch window of the body-acceleration PSD: `\"hann\"`, `\"hamming\"` or `\"rectangular\"`.";
    "ride.segment", "s", Rule("8 s or less"), "Welch segment duration; default 8 s (0.125 Hz bins), shortened so that at least 2 segments fit the record.";
    "ride.overlap", "-", Number(DEFAULT_OVERLAP), "Overlap of consecutive Welch segments, a fraction in [0, 1).";
    "ride.criteria[].file", "-", Absent, "PSD limit-curve CSV (`frequency_hz,limit_g2_per_hz`, optional `# name:` line), relative to the scenario's folder.";
    "ride.criteria[].name", "-", Rule("file's name"), "Name of the limit curve (a name containing UTACV marks the UTACV criterion).";
    "ride.criteria[].vertices", "Hz, g2/Hz", Absent, "Inline limit curve instead of a file: `[[f, G], ...]`, f strictly increasing, all positive; log-log interpolation.";
};

/// The documented key of `key` as the parser names it: indices `[3]` become `[]`, and the index
/// of one value of a list (`vehicle.magnet_rows[0].x[2]`) is dropped.
pub(crate) fn documented(key: &str) -> String {
    let mut out = String::with_capacity(key.len());
    let mut chars = key.chars().peekable();
    while let Some(c) = chars.next() {
        out.push(c);
        if c == '[' {
            while chars.peek().is_some_and(|d| d.is_ascii_digit() || *d == '*') {
                chars.next();
            }
        }
    }
    out.strip_suffix("[]").map(str::to_string).unwrap_or(out)
}

/// The default of `key` (indices allowed: `vehicle.magnets[3].y`).
///
/// # Panics
/// If `key` is not documented in [`KEYS`]: every key the parser reads is (tested).
pub fn default_of(key: &str) -> KeyDefault {
    let k = documented(key);
    KEYS.iter()
        .find(|d| d.key == k)
        .map(|d| d.default)
        .unwrap_or_else(|| panic!("scenario key {key} is not documented in KEYS"))
}

/// The numeric default of `key` (see [`default_of`]).
///
/// # Panics
/// If `key` has no numeric default.
pub fn number_default(key: &str) -> f64 {
    match default_of(key) {
        Number(v) => v,
        Integer(v) => v as f64,
        d => panic!("scenario key {key} has no numeric default ({d:?})"),
    }
}

/// Where positions are measured from, printed above the key table.
const COORDINATES: &str = "\
Positions. `x` runs along the guideway in the direction of travel, from its start (the first \
support, x = 0) to its end (the sum of `guideway.spans`); `y` is lateral, positive to the left of \
the vehicle's centre line. Before the start and past the end the ground is rigid and flat: a \
magnet or force there deflects nothing and sees no deflection. The vehicle's *reference point* \
is the point `motion.start` places and the `position` column follows: a maglev's car-body \
centre of gravity, a sprung mass's contact point, the origin of moving forces' offsets. \
`vehicle.bogies[].position` and `vehicle.springs[].x` are measured from the body's centre of \
gravity, `vehicle.magnets[].x` (and `vehicle.magnet_rows[].x`) from the centre of the magnet's \
bogie, every `y` from the centre line. Vehicle displacements are positive upward, guideway \
deflections positive downward.

Compact vehicle. Instead of one `[[vehicle.magnets]]` table per magnet, `[[vehicle.magnet_rows]]` \
gives magnets of one bogie with a list per field (one value per magnet, all lists of a row \
equally long) or one number shared by the row; they are numbered row by row, in list order \
(`gap_1` is the first magnet of the first row). `[vehicle.magnet_defaults]` and \
`[vehicle.spring_defaults]` give a value to every magnet or spring that leaves it out; its own \
value wins. `--set` and `--vary` address keys as the file writes them \
(`vehicle.magnet_rows[0].mass`, `vehicle.magnet_defaults.mass`); `[*]` stands for every entry of \
an array (`vehicle.springs[*].damping_ratio`). `scenarios/odu_compact.toml` is the built-in \
vehicle in this form.

";

/// The scenario reference in Markdown: where positions are measured from, then the key table
/// (the README's copy is tested against this).
pub fn keys_markdown() -> String {
    let mut s = String::from(COORDINATES);
    s.push_str("| key | unit | default | meaning |\n|---|---|---|---|\n");
    for k in KEYS {
        s.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            k.key,
            k.unit,
            k.default.shown(),
            k.meaning
        ));
    }
    s
}
