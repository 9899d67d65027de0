//! `[train]`: `[[train.cars]]`, each a maglev vehicle (the scenario's `[vehicle]`, a vehicle
//! file, or an inline table) at an offset behind the first car, and `[[train.couplers]]`
//! between car bodies, to the library's [`Train`]. Each car's vehicle and levitation are read
//! by the same rules as `[vehicle]` and `[levitation]`; their problems are named under
//! `train.cars[c].` (and the file, for a vehicle file).

use super::super::raw::{RawCar, RawCoupler, RawLevitation, RawTrain, RawVehicle};
use super::super::structure::{check_keys, type_problem};
use super::Validator;
use maglev_core::vehicle::{Car, Coupler, Train, Vehicle};

impl Validator {
    /// The train of `raw`, its cars defaulting to the scenario's `vehicle` and `levitation`
    /// tables (as given in the file); vehicle files are relative to `base`.
    pub(super) fn train(
        &mut self,
        raw: RawTrain,
        vehicle: Option<&toml::Value>,
        levitation: Option<&toml::Value>,
        base: &std::path::Path,
    ) -> Option<Vehicle> {
        let Some(raw_cars) = raw.cars.filter(|c| !c.is_empty()) else {
            self.bad(
                "train.cars",
                "must list at least one car ([[train.cars]] with its offset)",
            );
            return None;
        };
        let n = raw_cars.len();
        let mut cars: Vec<Car> = Vec::with_capacity(n);
        for (i, car) in raw_cars.into_iter().enumerate() {
            if let Some(c) = self.car(i, car, vehicle, levitation, base) {
                cars.push(c);
            }
        }
        let couplers: Vec<Coupler> = raw
            .couplers
            .unwrap_or_default()
            .into_iter()
            .enumerate()
            .filter_map(|(i, c)| self.coupler(i, c, n, &cars))
            .collect();
        if cars.len() < n {
            return None;
        }
        if let ([car], true) = (cars.as_slice(), couplers.is_empty()) {
            // One car is the vehicle alone: the same model and outputs.
            if car.offset != 0.0 {
                self.bad(
                    "train.cars[0].offset",
                    "the first car is the train's reference: its offset is 0",
                );
                return None;
            }
            let car = cars.pop().expect("one car");
            return Some(Vehicle::Maglev(Box::new(car.vehicle), car.levitation));
        }
        Some(Vehicle::Train(Box::new(Train { cars, couplers })))
    }

    /// Car `i`: its offset, vehicle and levitation.
    fn car(
        &mut self,
        i: usize,
        raw: RawCar,
        vehicle: Option<&toml::Value>,
        levitation: Option<&toml::Value>,
        base: &std::path::Path,
    ) -> Option<Car> {
        let key = |f: &str| format!("train.cars[{i}].{f}");
        let offset = self.required(&key("offset"), raw.offset);
        // The car's tables, as the file gives them, and where they come from.
        let (veh, mut lev, source) = match raw.vehicle {
            None => (vehicle.cloned(), None, None),
            Some(toml::Value::String(file)) => {
                let path = base.join(&file);
                let text =
                    match crate::input::read_text(&path, "vehicle file", crate::input::MAX_TEXT_FILE_BYTES) {
                        Ok(t) => t,
                        Err(e) => {
                            self.bad(key("vehicle"), format!("{e:#}"));
                            return None;
                        }
                    };
                let doc: toml::Table = match toml::from_str(&text) {
                    Ok(d) => d,
                    Err(e) => {
                        self.bad(
                            key("vehicle"),
                            format!("{}: {}", path.display(), e.to_string().trim_end()),
                        );
                        return None;
                    }
                };
                if !doc.contains_key("vehicle") {
                    self.bad(
                        key("vehicle"),
                        format!("{} has no [vehicle] table", path.display()),
                    );
                    return None;
                }
                (
                    doc.get("vehicle").cloned(),
                    doc.get("levitation").cloned(),
                    Some(path.display().to_string()),
                )
            }
            Some(t @ toml::Value::Table(_)) => (Some(t), None, None),
            Some(other) => {
                self.bad(
                    key("vehicle"),
                    format!("must be a vehicle file name or a table like [vehicle] (got {other})"),
                );
                return None;
            }
        };
        if raw.levitation.is_some() {
            lev = raw.levitation;
        } else if lev.is_none() {
            lev = levitation.cloned();
        }
        let Some(veh) = veh else {
            self.bad(
                key("vehicle"),
                "no vehicle: give the car's vehicle, or the scenario's [vehicle]",
            );
            return None;
        };
        // The car's problems are named under its key (and the file it comes from).
        let prefix = match &source {
            Some(file) => format!("train.cars[{i}].vehicle ({file}): "),
            None => format!("train.cars[{i}]."),
        };
        let mut doc = toml::Table::new();
        doc.insert("vehicle".into(), veh);
        if let Some(l) = lev {
            doc.insert("levitation".into(), l);
        }
        let mut problems = Vec::new();
        check_keys(&toml::Value::Table(doc.clone()), "", &mut problems);
        if problems.is_empty() {
            #[derive(serde::Deserialize)]
            #[serde(deny_unknown_fields)]
            struct CarTables {
                vehicle: Option<RawVehicle>,
                levitation: Option<RawLevitation>,
            }
            match toml::Value::Table(doc.clone()).try_into::<CarTables>() {
                Ok(t) => {
                    let mut sub = Validator::default();
                    let v = sub.vehicle(t.vehicle, t.levitation);
                    problems.append(&mut sub.problems);
                    // The car's defaults are those of [vehicle] and [levitation], named so.
                    for d in sub.defaults {
                        if !self.defaults.contains(&d) {
                            self.defaults.push(d);
                        }
                    }
                    match v {
                        Some(Vehicle::Maglev(vehicle, levitation)) if problems.is_empty() => {
                            return Some(Car {
                                vehicle: *vehicle,
                                levitation,
                                offset,
                            });
                        }
                        Some(_) if problems.is_empty() => problems.push((
                            "vehicle.kind".into(),
                            "a train's cars are maglev vehicles (kind = \"maglev\")".into(),
                        )),
                        _ => {}
                    }
                }
                Err(e) => problems.push(type_problem(&doc, &e)),
            }
        }
        for (k, why) in problems {
            self.bad(format!("{prefix}{k}"), why);
        }
        None
    }

    /// Coupler `i` of a train of `n` cars (those of `cars` read so far).
    fn coupler(&mut self, i: usize, raw: RawCoupler, n: usize, cars: &[Car]) -> Option<Coupler> {
        let key = |f: &str| format!("train.couplers[{i}].{f}");
        let mut car = |f: &str, v: Option<i64>| -> Option<usize> {
            let Some(c) = v else {
                self.bad(
                    key(f),
                    format!(
                        "is required: the number (from 1) of the car {}",
                        if f == "front" { "ahead" } else { "behind" }
                    ),
                );
                return None;
            };
            if c < 1 || c as usize > n {
                self.bad(
                    key(f),
                    format!("car {c} does not exist (the train has {n} cars, numbered from 1)"),
                );
                return None;
            }
            Some(c as usize - 1)
        };
        let (front, rear) = (car("front", raw.front), car("rear", raw.rear));
        let stiffness = self.required(&key("stiffness"), raw.stiffness);
        let damping = self.or_default(&key("damping"), raw.damping);
        let pitch_stiffness = self.or_default(&key("pitch_stiffness"), raw.pitch_stiffness);
        let (front, rear) = (front?, rear?);
        // Half-way between the two cars' reference points unless given.
        let half = match (cars.get(front), cars.get(rear)) {
            (Some(f), Some(r)) => 0.5 * (r.offset - f.offset),
            _ => 0.0,
        };
        Some(Coupler {
            front,
            rear,
            stiffness,
            damping,
            pitch_stiffness,
            front_x: raw.front_x.unwrap_or(-half),
            rear_x: raw.rear_x.unwrap_or(half),
        })
    }
}
