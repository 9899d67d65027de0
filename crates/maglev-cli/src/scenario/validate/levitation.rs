//! The coil and controller keys (`levitation.coil`, `levitation.current_gain`, ...) and each
//! magnet's own levitation (`vehicle.magnets[j].levitation`), to the library's [`Coil`] and
//! [`Controller`]. The values themselves are checked by [`Levitation::validate`].
//!
//! Defaults are recorded as used only where they matter: the coil's figures for a voltage
//! coil. Without `coil` the magnet is the paper's ideal current source, and the controller's
//! terms are off unless given (their keys have no default value).

use super::super::raw::{RawLevitation, RawMagnetLevitation};
use super::Validator;
use maglev_core::levitation::{Coil, CoilModel, Controller, Levitation};

/// The coil and controller keys of one table, as given.
pub(super) struct ElectricsInput {
    coil: Option<String>,
    numbers: [Option<f64>; 9],
}

/// The numeric keys of [`ElectricsInput::numbers`], in order.
const NUMBERS: [&str; 9] = [
    "leakage_inductance",
    "resistance",
    "current_gain",
    "max_voltage",
    "integral_gain",
    "velocity_gain",
    "acceleration_gain",
    "rate_filter",
    "delay",
];

macro_rules! electrics_of {
    ($l:expr) => {
        ElectricsInput {
            coil: $l.coil.take(),
            numbers: [
                $l.leakage_inductance,
                $l.resistance,
                $l.current_gain,
                $l.max_voltage,
                $l.integral_gain,
                $l.velocity_gain,
                $l.acceleration_gain,
                $l.rate_filter,
                $l.delay,
            ],
        }
    };
}

impl ElectricsInput {
    pub(super) fn of_vehicle(l: &mut RawLevitation) -> Self {
        electrics_of!(l)
    }
    fn of_magnet(l: &mut RawMagnetLevitation) -> Self {
        electrics_of!(l)
    }
}

impl Validator {
    /// The coil and controller of `[levitation]`.
    pub(super) fn electrics(&mut self, e: ElectricsInput) -> (Coil, Controller) {
        let model = match e.coil.as_deref() {
            None => CoilModel::IdealCurrent,
            Some(w) => self.coil_model("levitation.coil", w),
        };
        let voltage = model == CoilModel::Voltage;
        let mut n = [0.0; 9];
        for (i, key) in NUMBERS.iter().enumerate() {
            let key = format!("levitation.{key}");
            // The coil's figures (the first four) are assumptions only for a voltage coil (their
            // defaults recorded then); the controller's terms are off unless given.
            n[i] = match e.numbers[i] {
                Some(v) => self.or_default(&key, Some(v)),
                None if i >= 4 => 0.0,
                None if voltage => self.or_default(&key, None),
                None => super::number_default(&key),
            };
        }
        (
            Coil {
                model,
                leakage_inductance: n[0],
                resistance: n[1],
                current_gain: n[2],
                max_voltage: n[3],
            },
            Controller {
                integral_gain: n[4],
                velocity_gain: n[5],
                acceleration_gain: n[6],
                rate_filter: n[7],
                delay: n[8],
            },
        )
    }

    /// Magnet `j`'s own levitation: `base` with what `raw` sets.
    pub(super) fn magnet_levitation(
        &mut self,
        j: usize,
        mut raw: RawMagnetLevitation,
        base: &Levitation,
    ) -> Levitation {
        let prefix = format!("vehicle.magnets[{j}].levitation");
        let mut own = *base;
        let given = |s: &mut Self, f: &str, v: Option<f64>, to: &mut f64| {
            if let Some(v) = v {
                s.given.push((format!("{prefix}.{f}"), v));
                *to = v;
            }
        };
        given(
            self,
            "magnet_constant",
            raw.magnet_constant,
            &mut own.magnet_constant,
        );
        given(
            self,
            "proportional_gain",
            raw.proportional_gain,
            &mut own.proportional_gain,
        );
        given(
            self,
            "derivative_gain",
            raw.derivative_gain,
            &mut own.derivative_gain,
        );
        let e = ElectricsInput::of_magnet(&mut raw);
        if let Some(w) = e.coil.as_deref() {
            own.coil.model = self.coil_model(&format!("{prefix}.coil"), w);
        }
        let c = &mut own.coil;
        let k = &mut own.controller;
        let fields: [&mut f64; 9] = [
            &mut c.leakage_inductance,
            &mut c.resistance,
            &mut c.current_gain,
            &mut c.max_voltage,
            &mut k.integral_gain,
            &mut k.velocity_gain,
            &mut k.acceleration_gain,
            &mut k.rate_filter,
            &mut k.delay,
        ];
        for ((f, v), to) in NUMBERS.iter().zip(e.numbers).zip(fields) {
            given(self, f, v, to);
        }
        own
    }

    fn coil_model(&mut self, key: &str, word: &str) -> CoilModel {
        match word {
            "ideal_current" => CoilModel::IdealCurrent,
            "voltage" => CoilModel::Voltage,
            o => {
                self.bad(
                    key,
                    format!("`{o}` is not a coil model; choose \"ideal_current\" or \"voltage\""),
                );
                CoilModel::IdealCurrent
            }
        }
    }
}
