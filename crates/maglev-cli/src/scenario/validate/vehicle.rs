//! `[vehicle]` and `[levitation]`: moving forces, a sprung mass, or a maglev vehicle (its
//! magnets one table each or in rows with shared defaults, its springs, its levitation), to the
//! library's [`Vehicle`], every problem named by the key the file gives.

use super::super::keys::{default_of, KeyDefault};
use super::super::raw::*;
use super::{levitation, Validator};
use maglev_core::levitation::{ForceLaw, Levitation};
use maglev_core::vehicle::{
    Bogie, CarBody, MaglevVehicle, Magnet, PointForce, SecondarySpring, SpringDamping, SprungMass, Vehicle,
};

/// The fields of a magnet, in the order of [`MagnetInput::keys`].
const MAGNET_FIELDS: [&str; 7] = ["bogie", "x", "y", "mass", "stiffness", "damping", "length"];

fn field_index(field: &str) -> usize {
    MAGNET_FIELDS
        .iter()
        .position(|f| *f == field)
        .expect("a magnet field")
}

/// One magnet of the vehicle as the file gives it, and the file's key of each of its fields.
struct MagnetInput {
    magnet: RawMagnet,
    /// Keys in [`MAGNET_FIELDS`] order.
    keys: [String; 7],
}

impl Validator {
    /// A required value that a defaults table (`vehicle.magnet_defaults`, ...) may also give.
    fn required_or_shared(&mut self, key: &str, v: Option<f64>, table: &str) -> f64 {
        v.unwrap_or_else(|| {
            self.bad(key, format!("is required (here or in {table})"));
            f64::NAN
        })
    }

    /// The magnets in output order (`gap_1` first): the `[[vehicle.magnets]]` entries, or the
    /// `[[vehicle.magnet_rows]]` expanded row by row and in list order within a row; fields
    /// left out taken from `[vehicle.magnet_defaults]`. Each with the file's key of its fields.
    fn magnet_inputs(
        &mut self,
        magnets: Option<Vec<RawMagnet>>,
        rows: Option<Vec<RawMagnetRow>>,
        shared: Option<RawMagnetDefaults>,
    ) -> Vec<MagnetInput> {
        let shared = shared.unwrap_or_default();
        let fill = |input: &mut MagnetInput| {
            let m = &mut input.magnet;
            for (field, slot, value) in [
                ("mass", &mut m.mass, shared.mass),
                ("stiffness", &mut m.stiffness, shared.stiffness),
                ("damping", &mut m.damping, shared.damping),
                ("length", &mut m.length, shared.length),
            ] {
                if slot.is_none() && value.is_some() {
                    *slot = value;
                    input.keys[field_index(field)] = format!("vehicle.magnet_defaults.{field}");
                }
            }
        };
        let mut out = Vec::new();
        if magnets.is_some() && rows.is_some() {
            self.bad(
                "vehicle.magnet_rows",
                "give the magnets either as [[vehicle.magnets]] or as [[vehicle.magnet_rows]], not both",
            );
        }
        if let Some(ms) = magnets {
            for (i, magnet) in ms.into_iter().enumerate() {
                let mut input = MagnetInput {
                    magnet,
                    keys: MAGNET_FIELDS.map(|f| format!("vehicle.magnets[{i}].{f}")),
                };
                fill(&mut input);
                out.push(input);
            }
            return out;
        }
        let Some(rows) = rows else { return out };
        self.file_keys
            .insert("vehicle.magnets".into(), "vehicle.magnet_rows".into());
        for (r, row) in rows.into_iter().enumerate() {
            let key = |f: &str| format!("vehicle.magnet_rows[{r}].{f}");
            let fields = [
                ("x", &row.x),
                ("y", &row.y),
                ("mass", &row.mass),
                ("stiffness", &row.stiffness),
                ("damping", &row.damping),
                ("length", &row.length),
            ];
            let lists: Vec<(&str, usize)> = fields
                .iter()
                .filter_map(|(f, v)| match v {
                    Some(Numbers::Many(xs)) => Some((*f, xs.len())),
                    _ => None,
                })
                .collect();
            if let Some((f, _)) = lists.iter().find(|(_, n)| *n == 0) {
                self.bad(key(f), "must list at least one value (one per magnet of the row)");
                continue;
            }
            let n = lists.first().map_or(1, |l| l.1);
            if let Some((f, m)) = lists.iter().find(|(_, m)| *m != n) {
                self.bad(
                    format!("vehicle.magnet_rows[{r}]"),
                    format!(
                        "lists of different lengths: {} has {n} values, {f} has {m}; each list gives one value per magnet of the row",
                        lists[0].0
                    ),
                );
                continue;
            }
            for i in 0..n {
                let mut keys = MAGNET_FIELDS.map(&key);
                let mut pick = |field: &str| -> Option<f64> {
                    match fields
                        .iter()
                        .find(|(f, _)| *f == field)
                        .and_then(|(_, v)| v.as_ref())?
                    {
                        Numbers::One(x) => Some(*x),
                        Numbers::Many(xs) => {
                            keys[field_index(field)] = format!("{}[{i}]", key(field));
                            Some(xs[i])
                        }
                    }
                };
                let magnet = RawMagnet {
                    bogie: row.bogie,
                    x: pick("x"),
                    y: pick("y"),
                    mass: pick("mass"),
                    stiffness: pick("stiffness"),
                    damping: pick("damping"),
                    length: pick("length"),
                    levitation: None,
                };
                let mut input = MagnetInput { magnet, keys };
                fill(&mut input);
                out.push(input);
            }
        }
        out
    }

    pub(super) fn vehicle(&mut self, raw: Option<RawVehicle>, lev: Option<RawLevitation>) -> Option<Vehicle> {
        let Some(v) = raw else {
            self.bad(
                "vehicle",
                "is required ([vehicle] with kind = \"moving_force\", \"sprung_mass\" or \"maglev\")",
            );
            return None;
        };
        let kind = v.kind.clone().unwrap_or_default();
        let stray = |v: &RawVehicle, allowed: &[&str]| -> Vec<&'static str> {
            let present = [
                ("forces", v.forces.is_some()),
                ("mass", v.mass.is_some()),
                ("stiffness", v.stiffness.is_some()),
                ("damping", v.damping.is_some()),
                ("body", v.body.is_some()),
                ("bogies", v.bogies.is_some()),
                ("magnets", v.magnets.is_some()),
                ("magnet_rows", v.magnet_rows.is_some()),
                ("magnet_defaults", v.magnet_defaults.is_some()),
                ("springs", v.springs.is_some()),
                ("spring_defaults", v.spring_defaults.is_some()),
            ];
            present
                .iter()
                .filter(|(k, p)| *p && !allowed.contains(k))
                .map(|(k, _)| *k)
                .collect()
        };
        let allowed: &[&str] = match kind.as_str() {
            "moving_force" => &["forces"],
            "sprung_mass" => &["mass", "stiffness", "damping"],
            "maglev" => &[
                "body",
                "bogies",
                "magnets",
                "magnet_rows",
                "magnet_defaults",
                "springs",
                "spring_defaults",
            ],
            "" => {
                self.bad(
                    "vehicle.kind",
                    "is required: \"moving_force\", \"sprung_mass\" or \"maglev\"",
                );
                return None;
            }
            other => {
                self.bad("vehicle.kind", format!("`{other}` is not a vehicle kind; choose \"moving_force\", \"sprung_mass\" or \"maglev\""));
                return None;
            }
        };
        for k in stray(&v, allowed) {
            self.bad(
                format!("vehicle.{k}"),
                format!("does not apply to vehicle.kind = \"{kind}\""),
            );
        }
        if kind != "maglev" && lev.is_some() {
            self.bad(
                "levitation",
                format!("does not apply to vehicle.kind = \"{kind}\" (only to \"maglev\")"),
            );
        }
        match kind.as_str() {
            "moving_force" => {
                let forces = v.forces.unwrap_or_default();
                let out = forces
                    .into_iter()
                    .enumerate()
                    .map(|(i, f)| {
                        let o = self.required(&format!("vehicle.forces[{i}].offset"), f.offset);
                        let p = self.required(&format!("vehicle.forces[{i}].force"), f.force);
                        PointForce { offset: o, force: p }
                    })
                    .collect();
                Some(Vehicle::MovingForce(out))
            }
            "sprung_mass" => {
                let mass = self.required("vehicle.mass", v.mass);
                let stiffness = self.required("vehicle.stiffness", v.stiffness);
                let damping = self.or_default("vehicle.damping", v.damping);
                Some(Vehicle::SprungMass(SprungMass {
                    mass,
                    stiffness,
                    damping,
                }))
            }
            _ => self.maglev(v, lev.unwrap_or_default()),
        }
    }

    fn maglev(&mut self, mut v: RawVehicle, mut l: RawLevitation) -> Option<Vehicle> {
        let b = v.body.unwrap_or_default();
        let body = CarBody {
            mass: self.required("vehicle.body.mass", b.mass),
            pitch_inertia: self.required("vehicle.body.pitch_inertia", b.pitch_inertia),
            roll_inertia: self.required("vehicle.body.roll_inertia", b.roll_inertia),
            initial_heave: b.initial_heave.map_or(0.0, |h| {
                self.given.push(("vehicle.body.initial_heave".into(), h));
                h
            }),
        };
        let bogies: Vec<Bogie> = v
            .bogies
            .unwrap_or_default()
            .into_iter()
            .enumerate()
            .map(|(i, b)| Bogie {
                mass: self.required(&format!("vehicle.bogies[{i}].mass"), b.mass),
                pitch_inertia: self.required(&format!("vehicle.bogies[{i}].pitch_inertia"), b.pitch_inertia),
                roll_inertia: self.required(&format!("vehicle.bogies[{i}].roll_inertia"), b.roll_inertia),
                position: self.required(&format!("vehicle.bogies[{i}].position"), b.position),
            })
            .collect();
        // The range is checked with the vehicle (library); here only what is not an index.
        let index = |s: &mut Self, key: String, b: Option<i64>| -> usize {
            match b {
                None => {
                    s.bad(key, "is required (bogie index from 0)");
                    0
                }
                Some(b) => usize::try_from(b).unwrap_or_else(|_| {
                    s.bad(key, format!("must be a bogie index, numbered from 0 (got {b})"));
                    0
                }),
            }
        };
        let mut own_levitation = Vec::new();
        let mut magnets: Vec<Magnet> = self
            .magnet_inputs(v.magnets.take(), v.magnet_rows.take(), v.magnet_defaults.take())
            .into_iter()
            .enumerate()
            .map(|(j, MagnetInput { magnet: mut m, keys })| {
                own_levitation.push(m.levitation.take());
                for (field, key) in MAGNET_FIELDS.iter().zip(&keys) {
                    let expanded = format!("vehicle.magnets[{j}].{field}");
                    if *key != expanded {
                        self.file_keys.insert(expanded, key.clone());
                    }
                }
                let k = |f: &str| keys[field_index(f)].clone();
                Magnet {
                    bogie: index(self, k("bogie"), m.bogie),
                    x: self.required(&k("x"), m.x),
                    y: self.or_default(&k("y"), m.y),
                    mass: self.required_or_shared(&k("mass"), m.mass, "vehicle.magnet_defaults"),
                    stiffness: self.required_or_shared(
                        &k("stiffness"),
                        m.stiffness,
                        "vehicle.magnet_defaults",
                    ),
                    damping: self.or_default(&k("damping"), m.damping),
                    length: self.or_default(&k("length"), m.length),
                    levitation: None,
                }
            })
            .collect();
        let shared = v.spring_defaults.clone().unwrap_or_default();
        if shared.damping.is_some() && shared.damping_ratio.is_some() {
            self.bad(
                "vehicle.spring_defaults.damping",
                "give damping or damping_ratio, not both",
            );
        }
        let springs: Vec<SecondarySpring> = v
            .springs
            .unwrap_or_default()
            .into_iter()
            .enumerate()
            .map(|(i, s)| {
                let k = |f: &str| format!("vehicle.springs[{i}].{f}");
                let from_defaults = |f: &str| format!("vehicle.spring_defaults.{f}");
                let own_damping = s.damping.is_some() || s.damping_ratio.is_some();
                let (c, z) = if own_damping {
                    (s.damping, s.damping_ratio)
                } else {
                    for (f, given) in [
                        ("damping", shared.damping),
                        ("damping_ratio", shared.damping_ratio),
                    ] {
                        if given.is_some() {
                            self.file_keys.insert(k(f), from_defaults(f));
                        }
                    }
                    (shared.damping, shared.damping_ratio)
                };
                let damping = match (c, z) {
                    (Some(_), Some(_)) if own_damping => {
                        self.bad(k("damping"), "give damping or damping_ratio, not both");
                        SpringDamping::Coefficient(0.0)
                    }
                    // Both in spring_defaults: reported once above.
                    (Some(_), Some(_)) => SpringDamping::Coefficient(0.0),
                    (Some(c), None) => SpringDamping::Coefficient(c),
                    (None, Some(z)) => SpringDamping::Ratio(z),
                    (None, None) => SpringDamping::Ratio(self.or_default(&k("damping_ratio"), None)),
                };
                let stiffness = match s.stiffness {
                    Some(x) => x,
                    None if shared.stiffness.is_some() => {
                        self.file_keys.insert(k("stiffness"), from_defaults("stiffness"));
                        shared.stiffness.expect("given")
                    }
                    None => self.required_or_shared(&k("stiffness"), None, "vehicle.spring_defaults"),
                };
                SecondarySpring {
                    bogie: index(self, k("bogie"), s.bogie),
                    x: self.required(&k("x"), s.x),
                    y: self.or_default(&k("y"), s.y),
                    stiffness,
                    damping,
                }
            })
            .collect();
        let law = match l.force_law.as_deref() {
            Some(law) => law,
            None => self.word_default("levitation.force_law"),
        };
        let force_law = match law {
            "nonlinear" => ForceLaw::Nonlinear,
            "linearized" => ForceLaw::Linearized,
            "paper" => ForceLaw::Paper,
            o => {
                self.bad(
                    "levitation.force_law",
                    format!("`{o}` is not a force law; choose \"nonlinear\", \"linearized\" or \"paper\""),
                );
                ForceLaw::Nonlinear
            }
        };
        let g0 = self.or_default("levitation.nominal_gap", l.nominal_gap);
        let (coil, controller) = self.electrics(levitation::ElectricsInput::of_vehicle(&mut l));
        let lev = Levitation {
            force_law,
            nominal_gap: g0,
            magnet_constant: self.or_default("levitation.magnet_constant", l.magnet_constant),
            proportional_gain: self.or_default("levitation.proportional_gain", l.proportional_gain),
            derivative_gain: self.or_default("levitation.derivative_gain", l.derivative_gain),
            spread_over_length: l.spread_over_length.unwrap_or_else(|| {
                let KeyDefault::Bool(b) = default_of("levitation.spread_over_length") else {
                    panic!("levitation.spread_over_length has a boolean default");
                };
                self.used_default("levitation.spread_over_length", &format!("{b}"));
                b
            }),
            max_gap: self.or_default("levitation.max_gap", l.max_gap),
            max_current: self.or_default("levitation.max_current", l.max_current),
            coil,
            controller,
        };
        for (j, (m, raw)) in magnets.iter_mut().zip(own_levitation).enumerate() {
            if let Some(raw) = raw {
                m.levitation = Some(self.magnet_levitation(j, raw, &lev));
            }
        }
        let veh = MaglevVehicle {
            body,
            bogies,
            magnets,
            springs,
        };
        Some(Vehicle::Maglev(Box::new(veh), lev))
    }
}
