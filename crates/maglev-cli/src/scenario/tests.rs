//! Tests of scenario parsing: keys, defaults, messages, the compact vehicle form, `--set`.

use super::raw::*;
use super::*;
use maglev_core::guideway::Support;
use maglev_core::vehicle::{MaglevVehicle, Magnet, SpringDamping, Vehicle};

const MF: &str = r#"
[guideway]
spans = [27.0]
youngs_modulus = 3.498e10
density = 2409.0
area = 0.5203
second_moment = 0.0895
[vehicle]
kind = "moving_force"
forces = [{ offset = 0.0, force = 1e5 }]
[motion]
speed = 20.0
[run]
duration = 1.0
"#;

fn errs(text: &str, sets: &[&str]) -> String {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    match parse(text, "t.toml", "t", &sets) {
        Ok(_) => String::new(),
        Err(e) => e.to_string(),
    }
}

#[test]
fn minimal_moving_force_parses_with_defaults() {
    let l = parse(MF, "t.toml", "t", &[]).unwrap();
    assert_eq!(l.scenario.guideway.elements_per_span, 12);
    assert_eq!(l.scenario.run.time_step, 0.0005);
    assert!(l
        .defaults_used
        .iter()
        .any(|d| d.starts_with("guideway.damping_ratio")));
    assert_eq!(l.scenario.name, "t");
}

#[test]
fn every_documented_key_is_accepted_and_every_accepted_key_is_documented() {
    // Documented -> accepted: the unknown-key check passes for every key in KEYS.
    for k in KEYS {
        let text = match k.key.rsplit_once('.') {
            None => format!("{} = 0", k.key),
            Some((table, leaf)) => match (table.strip_suffix("[]"), table.split_once("[].")) {
                (Some(arr), _) => format!("[[{arr}]]\n{leaf} = 0\n"),
                // A table within an array's entry (`vehicle.magnets[].levitation`).
                (None, Some((arr, sub))) => format!("[[{arr}]]\n{sub}.{leaf} = 0\n"),
                (None, None) => format!("[{table}]\n{leaf} = 0\n"),
            },
        };
        let v: toml::Value = toml::from_str(&text).unwrap();
        let mut p = Vec::new();
        check_keys(&v, "", &mut p);
        assert!(p.is_empty(), "{}: {p:?}", k.key);
    }
    // Accepted -> documented: serialise a fully populated raw scenario and list its keys.
    let full = RawScenario {
        name: Some("x".into()),
        guideway: Some(RawGuideway {
            spans: Some(vec![RawSpan::Length(1.0)]),
            support: Some("x".into()),
            youngs_modulus: Some(1.0),
            density: Some(1.0),
            area: Some(1.0),
            second_moment: Some(1.0),
            damping_ratio: Some(1.0),
            elements_per_span: Some(1),
            max_mode_frequency: Some(1.0),
            irregularity: Some(RawIrregularity {
                spectrum: Some("x".into()),
                file: Some("x".into()),
                reference_psd: Some(1.0),
                reference_wavenumber: Some(1.0),
                exponent: Some(1.0),
                seed: Some(1),
                wavelength_min: Some(1.0),
                wavelength_max: Some(1.0),
                scale: Some(1.0),
                sides: Some("x".into()),
            }),
            profile_file: Some("x".into()),
            camber: Some(1.0),
            settlement: Some(vec![RawSupportOffset {
                support: Some(1),
                value: Some(1.0),
            }]),
            steps: Some(vec![RawSupportOffset {
                support: Some(1),
                value: Some(1.0),
            }]),
            features: Some(vec![RawFeature {
                kind: Some("x".into()),
                position: Some(1.0),
                length: Some(1.0),
                depth: Some(1.0),
                height: Some(1.0),
            }]),
            structures: Some(vec![RawStructure {
                spans: Some(vec![RawSpan::Length(1.0)]),
                support: Some("x".into()),
                youngs_modulus: Some(1.0),
                density: Some(1.0),
                area: Some(1.0),
                second_moment: Some(1.0),
                damping_ratio: Some(1.0),
                repeat: Some(1),
            }]),
        }),
        vehicle: Some(RawVehicle {
            kind: Some("x".into()),
            forces: Some(vec![RawForce {
                offset: Some(0.0),
                force: Some(0.0),
            }]),
            mass: Some(1.0),
            stiffness: Some(1.0),
            damping: Some(1.0),
            body: Some(RawBody {
                mass: Some(1.0),
                pitch_inertia: Some(1.0),
                roll_inertia: Some(1.0),
                initial_heave: Some(1.0),
            }),
            bogies: Some(vec![RawBogie {
                mass: Some(1.0),
                pitch_inertia: Some(1.0),
                roll_inertia: Some(1.0),
                position: Some(1.0),
            }]),
            magnets: Some(vec![RawMagnet {
                bogie: Some(0),
                x: Some(1.0),
                y: Some(1.0),
                mass: Some(1.0),
                stiffness: Some(1.0),
                damping: Some(1.0),
                length: Some(1.0),
                levitation: Some(RawMagnetLevitation {
                    magnet_constant: Some(1.0),
                    proportional_gain: Some(1.0),
                    derivative_gain: Some(1.0),
                    coil: Some("x".into()),
                    leakage_inductance: Some(1.0),
                    resistance: Some(1.0),
                    current_gain: Some(1.0),
                    max_voltage: Some(1.0),
                    integral_gain: Some(1.0),
                    velocity_gain: Some(1.0),
                    acceleration_gain: Some(1.0),
                    rate_filter: Some(1.0),
                    delay: Some(1.0),
                }),
            }]),
            magnet_rows: Some(vec![RawMagnetRow {
                bogie: Some(0),
                x: Some(Numbers::Many(vec![1.0, 2.0])),
                y: Some(Numbers::One(1.0)),
                mass: Some(Numbers::One(1.0)),
                stiffness: Some(Numbers::One(1.0)),
                damping: Some(Numbers::One(1.0)),
                length: Some(Numbers::One(1.0)),
            }]),
            magnet_defaults: Some(RawMagnetDefaults {
                mass: Some(1.0),
                stiffness: Some(1.0),
                damping: Some(1.0),
                length: Some(1.0),
            }),
            springs: Some(vec![RawSpring {
                bogie: Some(0),
                x: Some(1.0),
                y: Some(1.0),
                stiffness: Some(1.0),
                damping: Some(1.0),
                damping_ratio: Some(1.0),
            }]),
            spring_defaults: Some(RawSpringDefaults {
                stiffness: Some(1.0),
                damping: Some(1.0),
                damping_ratio: Some(1.0),
            }),
        }),
        levitation: Some(RawLevitation {
            force_law: Some("x".into()),
            nominal_gap: Some(1.0),
            magnet_constant: Some(1.0),
            proportional_gain: Some(1.0),
            derivative_gain: Some(1.0),
            spread_over_length: Some(true),
            max_gap: Some(1.0),
            max_current: Some(1.0),
            coil: Some("x".into()),
            leakage_inductance: Some(1.0),
            resistance: Some(1.0),
            current_gain: Some(1.0),
            max_voltage: Some(1.0),
            integral_gain: Some(1.0),
            velocity_gain: Some(1.0),
            acceleration_gain: Some(1.0),
            rate_filter: Some(1.0),
            delay: Some(1.0),
        }),
        motion: Some(RawMotion {
            start: Some(0.0),
            speed: Some(1.0),
            hold_time: Some(0.0),
            ramp_time: Some(0.0),
            initial_speed: Some(0.0),
            segments: Some(vec![RawSegment {
                kind: Some("x".into()),
                speed: Some(1.0),
                rate: Some(1.0),
                duration: Some(1.0),
                distance: Some(1.0),
            }]),
            file: Some("x".into()),
        }),
        run: Some(RawRun {
            duration: Some(RawDuration::Seconds(1.0)),
            time_step: Some(1.0),
            output_interval: Some(1.0),
            record: Some(vec!["x".into()]),
        }),
        ride: Some(RawRide {
            window: Some("x".into()),
            segment: Some(1.0),
            overlap: Some(0.5),
            criteria: Some(vec![RawCriterion {
                file: Some("x".into()),
                name: Some("x".into()),
                vertices: Some(vec![vec![1.0, 1.0]]),
            }]),
        }),
        train: Some(RawTrain {
            cars: Some(vec![RawCar {
                offset: Some(1.0),
                vehicle: Some(toml::Value::String("x".into())),
                levitation: Some(toml::Value::String("x".into())),
            }]),
            couplers: Some(vec![RawCoupler {
                front: Some(1),
                rear: Some(2),
                stiffness: Some(1.0),
                damping: Some(1.0),
                pitch_stiffness: Some(1.0),
                front_x: Some(1.0),
                rear_x: Some(1.0),
            }]),
        }),
    };
    let v = toml::Value::try_from(&full).unwrap();
    let mut found = Vec::new();
    fn walk(v: &toml::Value, prefix: &str, out: &mut Vec<String>) {
        match v {
            toml::Value::Table(t) => {
                for (k, x) in t {
                    let p = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(x, &p, out);
                }
            }
            toml::Value::Array(a) if a.first().is_some_and(|x| x.is_table()) => {
                walk(&a[0], &format!("{prefix}[]"), out)
            }
            _ => out.push(prefix.to_string()),
        }
    }
    walk(&v, "", &mut found);
    for k in &found {
        assert!(
            KEYS.iter().any(|d| d.key == k),
            "accepted key {k} is not documented in KEYS"
        );
    }
    assert_eq!(found.len(), KEYS.len(), "{found:?}");
}

#[test]
fn unknown_key_suggests_the_closest() {
    let e = errs(&MF.replace("density", "densty"), &[]);
    assert!(
        e.contains("guideway.densty: unknown key (did you mean `guideway.density`?)"),
        "{e}"
    );
}

#[test]
fn all_problems_reported_at_once_with_keys() {
    let e = errs(
        MF,
        &[
            "guideway.area=-1.0",
            "guideway.spans=[]",
            "guideway.elements_per_span=0",
            "guideway.second_moment=nan",
        ],
    );
    for k in [
        "guideway.area: must be a positive",
        "guideway.spans: must list",
        "guideway.elements_per_span: must be",
        "guideway.second_moment: must be a positive finite number (got NaN)",
    ] {
        assert!(e.contains(k), "missing `{k}` in\n{e}");
    }
}

#[test]
fn syntax_error_names_the_line() {
    let e = errs("[guideway]\nspans = [27.0\n", &[]);
    assert!(e.contains("t.toml") && e.contains("line 2"), "{e}");
}

#[test]
fn set_overrides_and_rejects_bad_values() {
    let l = parse(
        MF,
        "t",
        "t",
        &[
            "guideway.spans=[10.0, 20.0]".into(),
            "guideway.support=\"continuous\"".into(),
        ],
    )
    .unwrap();
    assert_eq!(l.scenario.guideway.spans, vec![10.0, 20.0]);
    assert_eq!(l.scenario.guideway.support, Support::Continuous);
    assert!(errs(MF, &["guideway.support=continuous"]).contains("is not a TOML value"));
    assert!(errs(MF, &["motion.speed"]).contains("expected KEY=VALUE"));
    assert!(errs(MF, &["guideway.spanz=[1.0]"]).contains("did you mean `guideway.spans`"));
    assert!(errs(MF, &["vehicle.forces[3].force=1.0"]).contains("index 3 is out of range"));
    assert!(errs(MF, &["guideway.support=\"roller\""]).contains("is not a support"));
}

#[test]
fn span_repeat_form() {
    let l = parse(
        MF,
        "t",
        "t",
        &["guideway.spans=[{ count = 3, length = 27.0 }, 10.0]".into()],
    )
    .unwrap();
    assert_eq!(l.scenario.guideway.spans, vec![27.0, 27.0, 27.0, 10.0]);
    assert!(errs(MF, &["guideway.spans=[{ count = 0, length = 27.0 }]"]).contains("guideway.spans[0].count"));
}

#[test]
fn kind_specific_keys_are_checked() {
    let e = errs(MF, &["vehicle.mass=1.0"]);
    assert!(
        e.contains("vehicle.mass: does not apply to vehicle.kind = \"moving_force\""),
        "{e}"
    );
    let e = errs(MF, &["vehicle.kind=\"sprung_mass\""]);
    assert!(
        e.contains("vehicle.mass: is required") && e.contains("vehicle.forces: does not apply"),
        "{e}"
    );
}

const ODU_COMPACT: &str = include_str!("../../../../scenarios/odu_compact.toml");

fn maglev_of(l: &Loaded) -> &MaglevVehicle {
    match &l.scenario.vehicle {
        Vehicle::Maglev(v, _) => v,
        _ => panic!("not a maglev"),
    }
}

#[test]
fn compact_odu_expands_to_the_built_in_model() {
    let full = parse(ODU_TOML, "odu.toml", "odu", &[]).unwrap();
    let compact = parse(ODU_COMPACT, "odu_compact.toml", "odu_compact", &[]).unwrap();
    assert_eq!(compact.scenario.name, "odu_compact");
    let renamed = Scenario {
        name: full.scenario.name.clone(),
        ..compact.scenario.clone()
    };
    assert_eq!(renamed, full.scenario);
    assert_eq!(compact.defaults_used, full.defaults_used);
    // The 96 lines of magnet tables are a few lines of rows.
    assert!(ODU_COMPACT.lines().count() * 3 < ODU_TOML.lines().count() * 2);
    assert_eq!(maglev_of(&compact).magnets.len(), 12);
}

#[test]
fn rows_take_lists_and_shared_numbers_and_defaults_only_fill_gaps() {
    // Two rows on a bogie: a list per magnet, one number for the row, defaults for the rest.
    let rows = [
        "vehicle.magnet_rows=[\
         { bogie = 0, x = [-1.5, 0.0, 1.5], y = 0.9, mass = [80.0, 85.0, 90.0] },\
         { bogie = 0, x = [-1.5, 0.0, 1.5], y = -0.9, mass = 88.0, stiffness = 2.0e7 },\
         { bogie = 1, x = [-1.5, 0.0, 1.5, -1.5, 0.0, 1.5], y = [0.9, 0.9, 0.9, -0.9, -0.9, -0.9], mass = 89.8 }]",
        "vehicle.magnet_defaults.length=1.1",
    ];
    let sets: Vec<String> = rows.iter().map(|s| s.to_string()).collect();
    let compact = parse(ODU_COMPACT, "c.toml", "c", &sets).unwrap();
    let m = &maglev_of(&compact).magnets;
    assert_eq!(m.len(), 12);
    let want = |bogie, x, y, mass, stiffness| Magnet {
        bogie,
        x,
        y,
        mass,
        stiffness,
        damping: 2692.0,
        length: 1.1,
        levitation: None,
    };
    assert_eq!(m[0], want(0, -1.5, 0.9, 80.0, 3.23e7));
    assert_eq!(m[2], want(0, 1.5, 0.9, 90.0, 3.23e7));
    // The row's own stiffness wins over vehicle.magnet_defaults.stiffness.
    assert_eq!(m[3], want(0, -1.5, -0.9, 88.0, 2.0e7));
    assert_eq!(m[5], want(0, 1.5, -0.9, 88.0, 2.0e7));
    assert_eq!(m[6], want(1, -1.5, 0.9, 89.8, 3.23e7));
    assert_eq!(m[11], want(1, 1.5, -0.9, 89.8, 3.23e7));
    // A spring's own damping wins over vehicle.spring_defaults.damping_ratio.
    let l = parse(
        ODU_COMPACT,
        "c.toml",
        "c",
        &["vehicle.springs[2].damping=5000.0".into()],
    )
    .unwrap();
    let s = &maglev_of(&l).springs;
    assert_eq!(s[2].damping, SpringDamping::Coefficient(5000.0));
    assert_eq!(s[1].damping, SpringDamping::Ratio(0.025));
}

#[test]
fn compact_form_problems_name_the_key_the_file_gives() {
    let e = |sets: &[&str]| errs(ODU_COMPACT, sets);
    let cases: &[(&[&str], &str)] = &[
        (
            &["vehicle.magnet_rows[0].y=[0.9, -0.9]"],
            "vehicle.magnet_rows[0]: lists of different lengths: x has 6 values, y has 2",
        ),
        (
            &["vehicle.magnet_rows[1].bogie=5"],
            "vehicle.magnet_rows[1].bogie: bogie 5 does not exist (there are 2 bogies",
        ),
        (&["vehicle.magnet_rows[0].x=[]"], "vehicle.magnet_rows[0].x: must list at least one value"),
        (
            &["vehicle.magnet_rows[0].x=\"front\""],
            "vehicle.magnet_rows[0].x: must be a number or a list of numbers",
        ),
        (
            &["vehicle.magnet_rows[0].mass=[89.8, 89.8, -1.0, 89.8, 89.8, 89.8]"],
            "vehicle.magnet_rows[0].mass[2]: must be a positive finite number (got -1)",
        ),
        (
            &["vehicle.magnet_defaults.stiffness=0.0"],
            "vehicle.magnet_defaults.stiffness: must be a positive finite number (got 0)",
        ),
        (
            &["vehicle.magnet_defaults={ stiffness = 3.23e7 }"],
            "vehicle.magnet_rows[0].mass: is required (here or in vehicle.magnet_defaults)",
        ),
        (
            &["vehicle.magnets=[{ bogie = 0, x = 0.0, mass = 1.0, stiffness = 1.0 }]"],
            "vehicle.magnet_rows: give the magnets either as [[vehicle.magnets]] or as [[vehicle.magnet_rows]], not both",
        ),
        (
            &["vehicle.magnet_rows=[]"],
            "vehicle.magnet_rows: must list at least one magnet",
        ),
        (
            &["vehicle.spring_defaults.damping=1000.0"],
            "vehicle.spring_defaults.damping: give damping or damping_ratio, not both",
        ),
        (
            &["vehicle.spring_defaults.damping_ratio=-0.1"],
            "vehicle.spring_defaults.damping_ratio: must be a finite number >= 0",
        ),
        (
            &["vehicle.magnet_rows[0].colour=1"],
            "vehicle.magnet_rows[0].colour: unknown key",
        ),
    ];
    for (sets, want) in cases {
        let got = e(sets);
        assert!(got.contains(want), "{sets:?}: expected `{want}` in\n{got}");
    }
    // A problem in a shared value is reported once, not once per magnet.
    let got = e(&["vehicle.magnet_defaults.stiffness=0.0"]);
    assert_eq!(got.matches("magnet_defaults.stiffness").count(), 1, "{got}");
    // The compact keys belong to a maglev.
    let got = errs(MF, &["vehicle.magnet_defaults.mass=1.0"]);
    assert!(
        got.contains("vehicle.magnet_defaults: does not apply to vehicle.kind = \"moving_force\""),
        "{got}"
    );
}

#[test]
fn star_index_sets_every_entry_of_an_array() {
    let l = parse(
        ODU_TOML,
        "t",
        "t",
        &["vehicle.springs[*].damping_ratio=0.05".into()],
    )
    .unwrap();
    let springs = &maglev_of(&l).springs;
    assert_eq!(springs.len(), 4);
    assert!(springs.iter().all(|s| s.damping == SpringDamping::Ratio(0.05)));
    // Equal to setting each entry by hand.
    let by_hand: Vec<String> = (0..4)
        .map(|i| format!("vehicle.springs[{i}].damping_ratio=0.05"))
        .collect();
    assert_eq!(parse(ODU_TOML, "t", "t", &by_hand).unwrap().scenario, l.scenario);
    // The array's length is the scenario's after the earlier overrides.
    let l = parse(
        ODU_COMPACT,
        "t",
        "t",
        &[
            "vehicle.magnet_rows=[{ bogie = 0, x = [-1.5, 1.5], y = [0.9, -0.9] }, { bogie = 1, x = [-1.5, 1.5], y = [-0.9, 0.9] }]".into(),
            "vehicle.magnet_rows[*].y=0.5".into(),
        ],
    )
    .unwrap();
    assert!(maglev_of(&l).magnets.iter().all(|m| m.y == 0.5));
    let bad = |sets: &[&str]| errs(ODU_TOML, sets);
    assert!(bad(&["motion[*].speed=1.0"]).contains("`motion` is not an array in the scenario"));
    assert!(bad(&["vehicle.body[*].mass=1.0"]).contains("`body` is not an array"));
    assert!(bad(&["vehicle.springs[*]x=1.0"]).contains("bad index in `springs[*]x`"));
    assert!(bad(&["guideway.spans[*].count=2"]).contains("`spans[0]` is not a table"));
    assert!(errs(ODU_COMPACT, &["vehicle.magnets[*].mass=1.0"])
        .contains("this vehicle gives its magnets as vehicle.magnet_rows"));
}

#[test]
fn built_in_odu_scenario_is_valid() {
    let l = load(None, &[]).unwrap();
    assert_eq!(l.scenario.name, "odu");
    assert_eq!(l.scenario.guideway.spans, vec![27.0; 3]);
}

/// A maglev vehicle with only its required keys: one bogie, two magnets, one spring.
const MAGLEV_MIN: &str = r#"
[guideway]
spans = [27.0]
youngs_modulus = 3.498e10
density = 2409.0
area = 0.5203
second_moment = 0.0895
[vehicle]
kind = "maglev"
body = { mass = 5000.0, pitch_inertia = 2e4, roll_inertia = 3e3 }
bogies = [{ mass = 500.0, pitch_inertia = 300.0, roll_inertia = 100.0, position = 0.0 }]
magnets = [
  { bogie = 0, x = -1.0, mass = 50.0, stiffness = 1e7 },
  { bogie = 0, x = 1.0, mass = 50.0, stiffness = 1e7 },
]
springs = [{ bogie = 0, x = 0.0, stiffness = 5e5 }]
[motion]
speed = 20.0
[run]
duration = 1.0
"#;

/// A sprung mass with only its required keys.
const SPRUNG_MIN: &str = r#"
[guideway]
spans = [27.0]
youngs_modulus = 3.498e10
density = 2409.0
area = 0.5203
second_moment = 0.0895
[vehicle]
kind = "sprung_mass"
mass = 1000.0
stiffness = 1e6
[motion]
speed = 20.0
[run]
duration = 1.0
"#;

/// Defaults are defined once, in `KEYS`: a scenario that leaves a key out gets the value `KEYS`
/// shows (checked on the model input itself, field by field), every default filled in is
/// reported as the value shown, and every key with a value default is filled in from there by
/// one of the minimal scenarios.
#[test]
fn defaults_come_from_the_key_table() {
    let rows = MAGLEV_MIN.replace(
        "magnets = [\n  { bogie = 0, x = -1.0, mass = 50.0, stiffness = 1e7 },\n  { bogie = 0, x = 1.0, mass = 50.0, stiffness = 1e7 },\n]",
        "magnet_rows = [{ bogie = 0, x = [-1.0, 1.0], mass = 50.0, stiffness = 1e7 }]",
    );
    assert_ne!(rows, MAGLEV_MIN);
    // The irregularity's band, scale and sides take their defaults when only the required
    // keys are given.
    let irregular = format!("{MF}\n[guideway.irregularity]\nspectrum = \"german_low\"\nseed = 1\n");
    // A voltage coil takes the coil's figures from the table.
    let voltage = MAGLEV_MIN.replace("[motion]", "[levitation]\ncoil = \"voltage\"\n[motion]");
    // A train of two cars with a coupler of stiffness only.
    let train = format!("{MAGLEV_MIN}\n[[train.cars]]\noffset = 0.0\n[[train.cars]]\noffset = 10.0\n[[train.couplers]]\nfront = 1\nrear = 2\nstiffness = 1e6\n");
    // A structure takes its support and repeat from the table.
    let structures = MF
        .replace("spans = [27.0]", "")
        .replace("[vehicle]", "[[guideway.structures]]\nspans = [27.0]\n[vehicle]");
    assert_ne!(structures, MF);
    // A segmented profile starts at motion.initial_speed's default.
    let segments = MF.replace(
        "speed = 20.0",
        "[[motion.segments]]\nkind = \"accelerate\"\nspeed = 20.0\nrate = 1.0",
    );
    assert_ne!(segments, MF);
    let parsed: Vec<Loaded> = [
        MF,
        SPRUNG_MIN,
        MAGLEV_MIN,
        &rows,
        &irregular,
        &voltage,
        &train,
        &structures,
        &segments,
    ]
    .iter()
    .map(|t| parse(t, "t.toml", "t", &[]).unwrap())
    .collect();
    let d = super::keys::number_default;
    let mf = &parsed[0].scenario;
    assert_eq!(mf.guideway.damping_ratio, d("guideway.damping_ratio"));
    assert_eq!(
        mf.guideway.elements_per_span as f64,
        d("guideway.elements_per_span")
    );
    assert_eq!(mf.guideway.max_mode_frequency, d("guideway.max_mode_frequency"));
    assert_eq!(mf.guideway.support, Support::SimplySupported);
    assert_eq!(
        default_of("guideway.support"),
        KeyDefault::Word("simply_supported")
    );
    let maglev_core::motion::Motion::HoldRampCruise(m) = &mf.motion else {
        panic!("hold-ramp-cruise")
    };
    assert_eq!(m.start, d("motion.start"));
    assert_eq!(m.hold_time, d("motion.hold_time"));
    assert_eq!(m.ramp_time, d("motion.ramp_time"));
    assert_eq!(mf.run.time_step, d("run.time_step"));
    assert_eq!(mf.run.output_interval, d("run.output_interval"));
    let Vehicle::SprungMass(s) = &parsed[1].scenario.vehicle else {
        panic!()
    };
    assert_eq!(s.damping, d("vehicle.damping"));
    let Vehicle::Maglev(v, lev) = &parsed[2].scenario.vehicle else {
        panic!()
    };
    let Vehicle::Maglev(compact, _) = &parsed[3].scenario.vehicle else {
        panic!()
    };
    assert_eq!(
        compact.magnets, v.magnets,
        "the compact form takes the same defaults"
    );
    for m in &v.magnets {
        assert_eq!(
            (m.y, m.damping, m.length),
            (
                d("vehicle.magnets[].y"),
                d("vehicle.magnets[].damping"),
                d("vehicle.magnets[].length")
            )
        );
    }
    assert_eq!(v.springs[0].y, d("vehicle.springs[].y"));
    assert_eq!(
        v.springs[0].damping,
        SpringDamping::Ratio(d("vehicle.springs[].damping_ratio"))
    );
    assert_eq!(lev.nominal_gap, d("levitation.nominal_gap"));
    assert_eq!(lev.magnet_constant, d("levitation.magnet_constant"));
    assert_eq!(lev.proportional_gain, d("levitation.proportional_gain"));
    assert_eq!(lev.derivative_gain, d("levitation.derivative_gain"));
    assert_eq!(lev.max_gap, d("levitation.max_gap"));
    assert_eq!(lev.max_current, d("levitation.max_current"));
    assert_eq!(lev.force_law, maglev_core::levitation::ForceLaw::Nonlinear);
    assert_eq!(default_of("levitation.force_law"), KeyDefault::Word("nonlinear"));
    assert_eq!(
        KeyDefault::Bool(lev.spread_over_length),
        default_of("levitation.spread_over_length")
    );
    assert_eq!(lev.coil.model, maglev_core::levitation::CoilModel::IdealCurrent);
    assert!(lev.controller.is_pd(), "no controller term unless given");
    let Vehicle::Maglev(_, vl) = &parsed[5].scenario.vehicle else {
        panic!()
    };
    assert_eq!(vl.coil.model, maglev_core::levitation::CoilModel::Voltage);
    assert_eq!(vl.coil.resistance, d("levitation.resistance"));
    assert_eq!(vl.coil.leakage_inductance, d("levitation.leakage_inductance"));
    assert_eq!(vl.coil.current_gain, d("levitation.current_gain"));
    assert_eq!(vl.coil.max_voltage, d("levitation.max_voltage"));
    let Vehicle::Train(t) = &parsed[6].scenario.vehicle else {
        panic!("a train")
    };
    let cp = &t.couplers[0];
    assert_eq!(
        (cp.damping, cp.pitch_stiffness),
        (
            d("train.couplers[].damping"),
            d("train.couplers[].pitch_stiffness")
        )
    );
    assert_eq!((cp.front_x, cp.rear_x), (-5.0, 5.0), "half-way between the cars");
    assert_eq!(t.cars[1].vehicle, t.cars[0].vehicle, "the scenario's [vehicle]");
    let irr = parsed[4].scenario.guideway.profile.irregularity.as_ref().unwrap();
    assert_eq!(irr.wavelength_min, d("guideway.irregularity.wavelength_min"));
    assert_eq!(irr.wavelength_max, d("guideway.irregularity.wavelength_max"));
    assert_eq!(irr.scale, d("guideway.irregularity.scale"));
    assert_eq!(irr.sides, maglev_core::guideway::profile::Sides::Identical);
    assert_eq!(
        default_of("guideway.irregularity.sides"),
        KeyDefault::Word("identical")
    );
    // The ride options' defaults are the library's Welch defaults, which KEYS shows.
    let ride = &parsed[0].ride.options;
    assert_eq!(KeyDefault::Number(ride.overlap), default_of("ride.overlap"));
    assert_eq!(
        KeyDefault::Word(crate::ride::window_name(ride.window)),
        default_of("ride.window")
    );
    // Every default reported as used is the value shown, and every value default is used.
    let mut filled = std::collections::BTreeSet::new();
    for entry in parsed.iter().flat_map(|l| &l.defaults_used) {
        let (key, value) = entry.split_once(" = ").unwrap();
        assert_eq!(value, default_of(key).shown(), "{key}");
        filled.insert(super::keys::documented(key));
    }
    for k in KEYS {
        let has_value = !matches!(
            k.default,
            KeyDefault::Required | KeyDefault::Absent | KeyDefault::Rule(_)
        );
        let from_ride_options = k.key.starts_with("ride.");
        if has_value && !from_ride_options {
            assert!(
                filled.contains(k.key),
                "{} has a default no minimal scenario took",
                k.key
            );
        }
    }
}
