//! Stage 1: the serde mirror of a scenario file (unknown keys rejected).

use serde::{Deserialize, Serialize};

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawScenario {
    pub(super) name: Option<String>,
    pub(super) guideway: Option<RawGuideway>,
    pub(super) vehicle: Option<RawVehicle>,
    pub(super) levitation: Option<RawLevitation>,
    pub(super) motion: Option<RawMotion>,
    pub(super) run: Option<RawRun>,
    pub(super) ride: Option<RawRide>,
    pub(super) train: Option<RawTrain>,
}

/// `[train]`: cars and couplers.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawTrain {
    pub(super) cars: Option<Vec<RawCar>>,
    pub(super) couplers: Option<Vec<RawCoupler>>,
}

/// `[[train.cars]]`: its vehicle (a file name or a table, read when validated) and levitation.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCar {
    pub(super) offset: Option<f64>,
    pub(super) vehicle: Option<toml::Value>,
    pub(super) levitation: Option<toml::Value>,
}

/// `[[train.couplers]]`.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCoupler {
    pub(super) front: Option<i64>,
    pub(super) rear: Option<i64>,
    pub(super) stiffness: Option<f64>,
    pub(super) damping: Option<f64>,
    pub(super) pitch_stiffness: Option<f64>,
    pub(super) front_x: Option<f64>,
    pub(super) rear_x: Option<f64>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(untagged, try_from = "toml::Value")]
pub(super) enum RawSpan {
    Length(f64),
    Repeat { count: i64, length: f64 },
}

/// `run.duration`: seconds, or `"auto"`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(untagged, try_from = "toml::Value")]
pub(super) enum RawDuration {
    Seconds(f64),
    Auto(String),
}

impl TryFrom<toml::Value> for RawDuration {
    type Error = String;
    fn try_from(v: toml::Value) -> std::result::Result<Self, String> {
        match v {
            toml::Value::Float(x) => Ok(RawDuration::Seconds(x)),
            toml::Value::Integer(i) => Ok(RawDuration::Seconds(i as f64)),
            toml::Value::String(s) if s == "auto" => Ok(RawDuration::Auto(s)),
            _ => Err(format!(
                "must be a duration in s (e.g. 5.5) or \"auto\" (until the vehicle has left the guideway, plus a settling time) (got {v})"
            )),
        }
    }
}

impl TryFrom<toml::Value> for RawSpan {
    type Error = String;
    fn try_from(v: toml::Value) -> std::result::Result<Self, String> {
        let number = |v: &toml::Value| match v {
            toml::Value::Float(x) => Some(*x),
            toml::Value::Integer(i) => Some(*i as f64),
            _ => None,
        };
        if let Some(l) = number(&v) {
            return Ok(RawSpan::Length(l));
        }
        if let toml::Value::Table(t) = &v {
            if let (Some(toml::Value::Integer(count)), Some(length), 2) =
                (t.get("count"), t.get("length").and_then(number), t.len())
            {
                return Ok(RawSpan::Repeat {
                    count: *count,
                    length,
                });
            }
        }
        Err(format!(
            "must be a span length in m (e.g. 27.0) or {{ count = N, length = L }} with N a whole number (got {v})"
        ))
    }
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawGuideway {
    pub(super) spans: Option<Vec<RawSpan>>,
    pub(super) support: Option<String>,
    pub(super) youngs_modulus: Option<f64>,
    pub(super) density: Option<f64>,
    pub(super) area: Option<f64>,
    pub(super) second_moment: Option<f64>,
    pub(super) damping_ratio: Option<f64>,
    pub(super) elements_per_span: Option<i64>,
    pub(super) max_mode_frequency: Option<f64>,
    pub(super) irregularity: Option<RawIrregularity>,
    pub(super) profile_file: Option<String>,
    pub(super) camber: Option<f64>,
    pub(super) settlement: Option<Vec<RawSupportOffset>>,
    pub(super) steps: Option<Vec<RawSupportOffset>>,
    pub(super) features: Option<Vec<RawFeature>>,
    pub(super) structures: Option<Vec<RawStructure>>,
}

/// `[[guideway.structures]]`: a structure of the viaduct (its spans, support and section),
/// repeated.
#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawStructure {
    pub(super) spans: Option<Vec<RawSpan>>,
    pub(super) support: Option<String>,
    pub(super) youngs_modulus: Option<f64>,
    pub(super) density: Option<f64>,
    pub(super) area: Option<f64>,
    pub(super) second_moment: Option<f64>,
    pub(super) damping_ratio: Option<f64>,
    pub(super) repeat: Option<i64>,
}

/// `[guideway.irregularity]`: the random irregularity of the surface.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawIrregularity {
    pub(super) spectrum: Option<String>,
    pub(super) file: Option<String>,
    pub(super) reference_psd: Option<f64>,
    pub(super) reference_wavenumber: Option<f64>,
    pub(super) exponent: Option<f64>,
    pub(super) seed: Option<i64>,
    pub(super) wavelength_min: Option<f64>,
    pub(super) wavelength_max: Option<f64>,
    pub(super) scale: Option<f64>,
    pub(super) sides: Option<String>,
}

/// An entry of `guideway.settlement` or `guideway.steps`.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSupportOffset {
    pub(super) support: Option<i64>,
    pub(super) value: Option<f64>,
}

/// `[[guideway.features]]`: a dip, bump or ramp.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFeature {
    pub(super) kind: Option<String>,
    pub(super) position: Option<f64>,
    pub(super) length: Option<f64>,
    pub(super) depth: Option<f64>,
    pub(super) height: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawForce {
    pub(super) offset: Option<f64>,
    pub(super) force: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBody {
    pub(super) mass: Option<f64>,
    pub(super) pitch_inertia: Option<f64>,
    pub(super) roll_inertia: Option<f64>,
    pub(super) initial_heave: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBogie {
    pub(super) mass: Option<f64>,
    pub(super) pitch_inertia: Option<f64>,
    pub(super) roll_inertia: Option<f64>,
    pub(super) position: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMagnet {
    pub(super) bogie: Option<i64>,
    pub(super) x: Option<f64>,
    pub(super) y: Option<f64>,
    pub(super) mass: Option<f64>,
    pub(super) stiffness: Option<f64>,
    pub(super) damping: Option<f64>,
    pub(super) length: Option<f64>,
    pub(super) levitation: Option<RawMagnetLevitation>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSpring {
    pub(super) bogie: Option<i64>,
    pub(super) x: Option<f64>,
    pub(super) y: Option<f64>,
    pub(super) stiffness: Option<f64>,
    pub(super) damping: Option<f64>,
    pub(super) damping_ratio: Option<f64>,
}

/// A number, or a list of numbers (one per magnet of a `vehicle.magnet_rows` entry).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(untagged, try_from = "toml::Value")]
pub(super) enum Numbers {
    One(f64),
    Many(Vec<f64>),
}

impl TryFrom<toml::Value> for Numbers {
    type Error = String;
    fn try_from(v: toml::Value) -> std::result::Result<Self, String> {
        let number = |v: &toml::Value| match v {
            toml::Value::Float(x) => Some(*x),
            toml::Value::Integer(i) => Some(*i as f64),
            _ => None,
        };
        if let Some(x) = number(&v) {
            return Ok(Numbers::One(x));
        }
        if let toml::Value::Array(a) = &v {
            if let Some(xs) = a.iter().map(number).collect::<Option<Vec<f64>>>() {
                return Ok(Numbers::Many(xs));
            }
        }
        Err(format!(
            "must be a number or a list of numbers, one per magnet of the row (got {v})"
        ))
    }
}

/// `[[vehicle.magnet_rows]]`: several magnets of one bogie; every field a list (one value per
/// magnet) or one number shared by the row.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMagnetRow {
    pub(super) bogie: Option<i64>,
    pub(super) x: Option<Numbers>,
    pub(super) y: Option<Numbers>,
    pub(super) mass: Option<Numbers>,
    pub(super) stiffness: Option<Numbers>,
    pub(super) damping: Option<Numbers>,
    pub(super) length: Option<Numbers>,
}

/// `[vehicle.magnet_defaults]`: properties of every magnet that leaves them out.
#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMagnetDefaults {
    pub(super) mass: Option<f64>,
    pub(super) stiffness: Option<f64>,
    pub(super) damping: Option<f64>,
    pub(super) length: Option<f64>,
}

/// `[vehicle.spring_defaults]`: properties of every secondary spring that leaves them out.
#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSpringDefaults {
    pub(super) stiffness: Option<f64>,
    pub(super) damping: Option<f64>,
    pub(super) damping_ratio: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawVehicle {
    pub(super) kind: Option<String>,
    pub(super) forces: Option<Vec<RawForce>>,
    pub(super) mass: Option<f64>,
    pub(super) stiffness: Option<f64>,
    pub(super) damping: Option<f64>,
    pub(super) body: Option<RawBody>,
    pub(super) bogies: Option<Vec<RawBogie>>,
    pub(super) magnets: Option<Vec<RawMagnet>>,
    pub(super) magnet_rows: Option<Vec<RawMagnetRow>>,
    pub(super) magnet_defaults: Option<RawMagnetDefaults>,
    pub(super) springs: Option<Vec<RawSpring>>,
    pub(super) spring_defaults: Option<RawSpringDefaults>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLevitation {
    pub(super) force_law: Option<String>,
    pub(super) nominal_gap: Option<f64>,
    pub(super) magnet_constant: Option<f64>,
    pub(super) proportional_gain: Option<f64>,
    pub(super) derivative_gain: Option<f64>,
    pub(super) spread_over_length: Option<bool>,
    pub(super) max_gap: Option<f64>,
    pub(super) max_current: Option<f64>,
    pub(super) coil: Option<String>,
    pub(super) leakage_inductance: Option<f64>,
    pub(super) resistance: Option<f64>,
    pub(super) current_gain: Option<f64>,
    pub(super) max_voltage: Option<f64>,
    pub(super) integral_gain: Option<f64>,
    pub(super) velocity_gain: Option<f64>,
    pub(super) acceleration_gain: Option<f64>,
    pub(super) rate_filter: Option<f64>,
    pub(super) delay: Option<f64>,
}

/// `vehicle.magnets[j].levitation`: what one magnet sets differently from `[levitation]`.
#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMagnetLevitation {
    pub(super) magnet_constant: Option<f64>,
    pub(super) proportional_gain: Option<f64>,
    pub(super) derivative_gain: Option<f64>,
    pub(super) coil: Option<String>,
    pub(super) leakage_inductance: Option<f64>,
    pub(super) resistance: Option<f64>,
    pub(super) current_gain: Option<f64>,
    pub(super) max_voltage: Option<f64>,
    pub(super) integral_gain: Option<f64>,
    pub(super) velocity_gain: Option<f64>,
    pub(super) acceleration_gain: Option<f64>,
    pub(super) rate_filter: Option<f64>,
    pub(super) delay: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMotion {
    pub(super) start: Option<f64>,
    pub(super) speed: Option<f64>,
    pub(super) hold_time: Option<f64>,
    pub(super) ramp_time: Option<f64>,
    pub(super) initial_speed: Option<f64>,
    pub(super) segments: Option<Vec<RawSegment>>,
    pub(super) file: Option<String>,
}

/// `[[motion.segments]]`: one segment of a piecewise speed profile.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSegment {
    pub(super) kind: Option<String>,
    pub(super) speed: Option<f64>,
    pub(super) rate: Option<f64>,
    pub(super) duration: Option<f64>,
    pub(super) distance: Option<f64>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRun {
    pub(super) duration: Option<RawDuration>,
    pub(super) time_step: Option<f64>,
    pub(super) output_interval: Option<f64>,
    pub(super) record: Option<Vec<String>>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRide {
    pub(super) window: Option<String>,
    pub(super) segment: Option<f64>,
    pub(super) overlap: Option<f64>,
    pub(super) criteria: Option<Vec<RawCriterion>>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCriterion {
    pub(super) file: Option<String>,
    pub(super) name: Option<String>,
    pub(super) vertices: Option<Vec<Vec<f64>>>,
}
