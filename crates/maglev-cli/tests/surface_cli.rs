//! The guideway surface in scenarios (issue 14): every surface key parses into the library's
//! `ProfileSpec` built here by hand; every bad input of the issue exits 2 naming the key or
//! the file and line, writing nothing; `maglev run` records `surface_<j>` equal to the
//! library's profile under each magnet, and a flat scenario's outputs are unchanged.

mod common;

use common::{assert_nothing_written, maglev, scenario_path, stderr, tmp};
use maglev_cli::scenario::parse_in;
use maglev_core::guideway::profile::{
    Feature, FraClass, GuidewayProfile, Irregularity, MeasuredProfile, PowerLaw, ProfileSpec, Sides,
    Spectrum, SupportOffset,
};
use maglev_core::interaction::{Rail, SurfaceProfile};
use maglev_core::model::profile_range;
use std::path::Path;

fn compact() -> String {
    std::fs::read_to_string(scenario_path("odu_compact.toml")).unwrap()
}

/// `odu_compact.toml` with `extra` (TOML tables) appended, parsed with files relative to `base`.
fn profile_of(extra: &str, base: &Path) -> Result<(ProfileSpec, Vec<String>), String> {
    let text = format!("{}\n{extra}\n", compact());
    parse_in(&text, "test.toml", "test", &[], base)
        .map(|l| (l.scenario.guideway.profile, l.defaults_used))
        .map_err(|e| format!("{e:#}"))
}

/// Every key of the surface, each with a value unlike its default, gives the `ProfileSpec`
/// written out here field by field.
#[test]
fn every_surface_key_parses_into_the_profile_spec() {
    let d = tmp("surface", "keys");
    std::fs::write(
        d.join("measured.csv"),
        "# survey\nposition,left,right\n0.0,0.001,0.002\n0.5,0.0015,0.0025\n1.0,0.0,-0.001\n",
    )
    .unwrap();
    let extra = "[guideway.irregularity]\nspectrum = \"german_high\"\nseed = 7\nwavelength_min = 2.0\n\
                 wavelength_max = 100.0\nscale = 0.5\nsides = \"independent\"\n";
    // Keys of [guideway] itself go into its table, before the sub-tables.
    let text = compact().replacen(
        "max_mode_frequency = 300.0\n",
        "max_mode_frequency = 300.0\nprofile_file = \"measured.csv\"\ncamber = 0.003\n\
         settlement = [{ support = 1, value = 0.004 }, { support = 3, value = 0.001 }]\n\
         steps = [{ support = 2, value = -0.0005 }]\n",
        1,
    );
    let text = format!(
        "{text}\n{extra}\n\
         [[guideway.features]]\nkind = \"dip\"\nposition = 10.0\nlength = 2.0\ndepth = 0.002\n\
         [[guideway.features]]\nkind = \"bump\"\nposition = 30.0\nlength = 1.5\nheight = 0.001\n\
         [[guideway.features]]\nkind = \"ramp\"\nposition = 50.0\nlength = 4.0\nheight = -0.003\n"
    );
    let loaded = parse_in(&text, "test.toml", "test", &[], &d).unwrap_or_else(|e| panic!("{e:#}"));
    let want = ProfileSpec {
        irregularity: Some(Irregularity {
            spectrum: Spectrum::GermanHigh,
            seed: 7,
            wavelength_min: 2.0,
            wavelength_max: 100.0,
            scale: 0.5,
            sides: Sides::Independent,
        }),
        measured: Some(
            MeasuredProfile::left_right(
                vec![0.0, 0.5, 1.0],
                vec![0.001, 0.0015, 0.0],
                vec![0.002, 0.0025, -0.001],
            )
            .unwrap(),
        ),
        camber: 0.003,
        settlement: vec![
            SupportOffset {
                support: 1,
                value: 0.004,
            },
            SupportOffset {
                support: 3,
                value: 0.001,
            },
        ],
        steps: vec![SupportOffset {
            support: 2,
            value: -0.0005,
        }],
        features: vec![
            Feature::Dip {
                position: 10.0,
                length: 2.0,
                depth: 0.002,
            },
            Feature::Bump {
                position: 30.0,
                length: 1.5,
                height: 0.001,
            },
            Feature::Ramp {
                position: 50.0,
                length: 4.0,
                height: -0.003,
            },
        ],
    };
    assert_eq!(loaded.scenario.guideway.profile, want);
    assert!(
        !loaded
            .defaults_used
            .iter()
            .any(|k| k.starts_with("guideway.irregularity")),
        "{:?}",
        loaded.defaults_used
    );
}

/// The other spectra (a power law, an FRA class, a PSD table) and the defaults of the band,
/// scale and sides; a single-column measured profile applies to both rails.
#[test]
fn spectra_files_and_defaults() {
    let d = tmp("surface", "spectra");
    let (p, used) = profile_of(
        "[guideway.irregularity]\nspectrum = \"power_law\"\nseed = 0\nreference_psd = 2.55e-6\n\
         reference_wavenumber = 0.628\nexponent = 2.0\n",
        &d,
    )
    .unwrap();
    let want = Irregularity {
        spectrum: Spectrum::PowerLaw(PowerLaw {
            reference_psd: 2.55e-6,
            reference_wavenumber: 0.628,
            exponent: 2.0,
        }),
        seed: 0,
        wavelength_min: 1.5,
        wavelength_max: 300.0,
        scale: 1.0,
        sides: Sides::Identical,
    };
    assert_eq!(p.irregularity, Some(want));
    for k in [
        "guideway.irregularity.wavelength_min = 1.5",
        "guideway.irregularity.wavelength_max = 300",
        "guideway.irregularity.scale = 1",
        "guideway.irregularity.sides = \"identical\"",
    ] {
        assert!(used.iter().any(|u| u == k), "{k} not in {used:?}");
    }

    let (p, _) = profile_of("[guideway.irregularity]\nspectrum = \"fra_3\"\nseed = 12\n", &d).unwrap();
    assert_eq!(
        p.irregularity.unwrap().spectrum,
        Spectrum::Fra(FraClass::new(3).unwrap())
    );

    std::fs::write(
        d.join("psd.csv"),
        "wavenumber_rad_per_m,psd_m2_per_rad_per_m\n0.01,1e-3\n1.0,1e-6\n10.0,1e-9\n",
    )
    .unwrap();
    std::fs::write(d.join("m.csv"), "position,elevation\n-5,0\n-4.2,0.001\n-3.5,0\n").unwrap();
    let (p, _) = profile_of(
        "[guideway.irregularity]\nspectrum = \"file\"\nfile = \"psd.csv\"\nseed = 3\n\
         wavelength_max = 100.0\n",
        &d,
    )
    .unwrap();
    assert_eq!(
        p.irregularity.unwrap().spectrum,
        Spectrum::tabulated(&[0.01, 1.0, 10.0], &[1e-3, 1e-6, 1e-9]).unwrap()
    );
    let text = compact().replacen(
        "max_mode_frequency = 300.0\n",
        "max_mode_frequency = 300.0\nprofile_file = \"m.csv\"\n",
        1,
    );
    let l = parse_in(&text, "t.toml", "t", &[], &d).unwrap();
    assert_eq!(
        l.scenario.guideway.profile.measured,
        Some(MeasuredProfile::single(vec![-5.0, -4.2, -3.5], vec![0.0, 0.001, 0.0]).unwrap())
    );

    // No surface key: the flat default, and no surface default reported.
    let (p, used) = profile_of("", &d).unwrap();
    assert_eq!(p, ProfileSpec::default());
    assert!(p.is_flat());
    assert!(
        !used.iter().any(|u| u.starts_with("guideway.irregularity")),
        "{used:?}"
    );
}

/// Each bad input of the issue: `maglev run` exits 2, the message names the key (and for a
/// file the file and its line), and no result folder or staging folder is left.
#[test]
fn bad_surface_inputs_exit_2_naming_key_or_line_and_write_nothing() {
    let d = tmp("surface", "bad");
    std::fs::copy(scenario_path("odu_compact.toml"), d.join("s.toml")).unwrap();
    let files = [
        ("nan.csv", "position,elevation\n0,0\n0.5,NaN\n1,0\n"),
        ("text.csv", "# measured\nposition,elevation\n0,0\n\n0.5,abc\n"),
        ("unsorted.csv", "position,left,right\n0,0,0\n1,0,0\n0.5,0,0\n"),
        ("dup.csv", "position,elevation\n0,0\n# repeated\n0.5,0\n0.5,0\n"),
        ("coarse.csv", "position,elevation\n0,0\n5,0\n"),
        (
            "psd.csv",
            "wavenumber_rad_per_m,psd_m2_per_rad_per_m\n0.01,1e-3\n0.02,-1\n10,1e-9\n",
        ),
    ];
    for (f, t) in files {
        std::fs::write(d.join(f), t).unwrap();
    }
    let irr = |body: &str| format!("guideway.irregularity={{{body}}}");
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            irr("spectrum=\"german_lo\",seed=1"),
            vec![
                "guideway.irregularity.spectrum",
                "german_low",
                "fra_6",
                "power_law",
            ],
        ),
        (
            irr("spectrum=\"german_low\",seed=-1"),
            vec!["guideway.irregularity.seed", ">= 0"],
        ),
        (
            irr("spectrum=\"german_low\""),
            vec!["guideway.irregularity.seed", "required"],
        ),
        (
            irr("spectrum=\"german_low\",seed=1,wavelength_min=-1.0"),
            vec!["guideway.irregularity.wavelength_min", "positive"],
        ),
        (
            irr("spectrum=\"german_low\",seed=1,wavelength_min=50.0,wavelength_max=10.0"),
            vec!["guideway.irregularity.wavelength_max", "inverted"],
        ),
        (
            irr("spectrum=\"power_law\",seed=1,reference_psd=1e-6,exponent=2.0"),
            vec!["guideway.irregularity.reference_wavenumber", "required"],
        ),
        (
            irr("spectrum=\"german_low\",seed=1,exponent=2.0"),
            vec!["guideway.irregularity.exponent", "does not apply"],
        ),
        (
            irr("spectrum=\"german_low\",seed=1,sides=\"both\""),
            vec!["guideway.irregularity.sides", "independent"],
        ),
        (
            irr("spectrum=\"file\",seed=1,file=\"psd.csv\""),
            vec!["guideway.irregularity.file", "psd.csv:3:", "psd_m2_per_rad_per_m"],
        ),
        (
            "guideway.profile_file=\"nan.csv\"".into(),
            vec![
                "guideway.profile_file",
                "nan.csv:3:",
                "column elevation",
                "finite",
            ],
        ),
        (
            "guideway.profile_file=\"text.csv\"".into(),
            vec!["guideway.profile_file", "text.csv:5:", "`abc` is not a number"],
        ),
        (
            "guideway.profile_file=\"unsorted.csv\"".into(),
            vec!["guideway.profile_file", "unsorted.csv:4:", "not sorted"],
        ),
        (
            "guideway.profile_file=\"dup.csv\"".into(),
            vec!["guideway.profile_file", "dup.csv:5:", "duplicates"],
        ),
        (
            "guideway.profile_file=\"coarse.csv\"".into(),
            vec!["guideway.profile_file", "coarse.csv:3:", "too coarse"],
        ),
        (
            "guideway.profile_file=\"missing.csv\"".into(),
            vec!["guideway.profile_file", "missing.csv"],
        ),
        (
            "guideway.settlement=[{support=4,value=0.01}]".into(),
            vec![
                "guideway.settlement[0].support",
                "support 4 does not exist",
                "0 to 3",
            ],
        ),
        (
            "guideway.steps=[{support=1,value=0.01},{support=1,value=0.02}]".into(),
            vec!["guideway.steps[1].support", "already given"],
        ),
        (
            "guideway.settlement=[{support=-1,value=0.01}]".into(),
            vec!["guideway.settlement[0].support", "support index"],
        ),
        (
            "guideway.features=[{kind=\"hole\",position=1.0,length=1.0,depth=0.01}]".into(),
            vec!["guideway.features[0].kind", "\"dip\""],
        ),
        (
            "guideway.features=[{kind=\"dip\",position=1.0,length=1.0}]".into(),
            vec!["guideway.features[0].depth", "required"],
        ),
        (
            "guideway.features=[{kind=\"bump\",position=1.0,length=0.0,height=0.01}]".into(),
            vec!["guideway.features[0].length", "positive"],
        ),
        ("guideway.camber=\"high\"".into(), vec!["guideway.camber"]),
    ];
    for (set, wants) in &cases {
        let o = maglev(&["run", "--scenario", "s.toml", "--set", set, "--out", "out"], &d);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "--set {set}: {e}");
        for w in wants {
            assert!(e.contains(w), "--set {set}: `{w}` not in: {e}");
        }
        assert!(!e.contains("panicked"), "{e}");
        assert_nothing_written(&d, "out");
    }
    // `maglev check` refuses them the same way.
    let o = maglev(
        &[
            "check",
            "--scenario",
            "s.toml",
            "--set",
            "guideway.profile_file=\"dup.csv\"",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("dup.csv:5:"), "{}", stderr(&o));
}

/// A table of a CSV file: header and rows of numbers.
fn read_csv(p: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut r = csv::Reader::from_path(p).unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(|f| f.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

/// `maglev run` on the shipped irregular scenario records the surface under each magnet: for
/// magnets 1 (front bogie, rear left: 3.03 - 1.5 m ahead of the reference point, y = +0.9)
/// and 2 (the same on the right), `surface_<j>` equals the library's profile built over the
/// run's route range, at the row's position, on the magnet's rail. The rails differ
/// (independent sides), and the surface is not flat.
#[test]
fn run_records_the_surface_under_each_magnet() {
    let d = tmp("surface", "run");
    let sc = scenario_path("odu_irregular.toml");
    let o = maglev(&["run", "--scenario", &sc, "--out", "out"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, rows) = read_csv(&d.join("out/timeseries.csv"));
    let loaded = maglev_cli::scenario::load(Some(Path::new(&sc)), &[]).unwrap();
    let s = &loaded.scenario;
    let spans: Vec<f64> = s.guideway.spans.clone();
    let profile = GuidewayProfile::build(&s.guideway.profile, &spans, profile_range(s)).unwrap();
    let (pos, s1, s2) = (
        column(&h, "position"),
        column(&h, "surface_1"),
        column(&h, "surface_2"),
    );
    assert_eq!(column(&h, "surface_12"), s1 + 11);
    let offset = 3.03 - 1.5;
    let mut differ = 0usize;
    for i in (0..rows.len()).step_by(97) {
        let x = rows[i][pos] + offset;
        let left = profile.at(Rail::Left, x).0;
        let right = profile.at(Rail::Right, x).0;
        assert!(
            (rows[i][s1] - left).abs() <= 1e-12,
            "row {i}: {} vs {left}",
            rows[i][s1]
        );
        assert!(
            (rows[i][s2] - right).abs() <= 1e-12,
            "row {i}: {} vs {right}",
            rows[i][s2]
        );
        if (left - right).abs() > 1e-5 {
            differ += 1;
        }
    }
    assert!(
        differ > 5,
        "the rails should differ (independent sides): {differ}"
    );
    let peak = rows.iter().map(|r| r[s1].abs()).fold(0.0, f64::max);
    assert!(peak > 5e-4 && peak < 0.03, "surface peak {peak} m");
}

/// A scenario without surface keys has no `surface_` column, and a surface that is flat by its
/// values (zero camber, zero scale) gives byte-identical outputs to no surface at all.
#[test]
fn a_flat_surface_changes_nothing() {
    let d = tmp("surface", "flat");
    let sc = scenario_path("odu_compact.toml");
    let a = maglev(&["run", "--scenario", &sc, "--out", "a"], &d);
    assert!(a.status.success(), "{}", stderr(&a));
    let b = maglev(
        &[
            "run",
            "--scenario",
            &sc,
            "--set",
            "guideway.camber=0.0",
            "--set",
            // Every key given: no default filled in, so that summary.json's list is the same too.
            "guideway.irregularity={spectrum=\"german_low\",seed=4,scale=0.0,wavelength_min=1.5,\
             wavelength_max=300.0,sides=\"identical\"}",
            "--out",
            "b",
        ],
        &d,
    );
    assert!(b.status.success(), "{}", stderr(&b));
    let (h, _) = read_csv(&d.join("a/timeseries.csv"));
    assert!(!h.iter().any(|c| c.starts_with("surface_")), "{h:?}");
    for f in ["timeseries.csv", "summary.json", "psd.csv"] {
        let (x, y) = (
            std::fs::read(d.join("a").join(f)).unwrap(),
            std::fs::read(d.join("b").join(f)).unwrap(),
        );
        assert!(x == y, "{f} differs");
    }
}

fn check_json(args: &[&str], dir: &Path) -> serde_json::Value {
    let mut all = vec!["check", "--json"];
    all.extend_from_slice(args);
    let o = maglev(&all, dir);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// The irregularity's shortest wavelength at 20 m/s (ODU): 0.1 m passes at 200 Hz, under the
/// 250 Hz output Nyquist frequency but with 5 steps of 1 ms per period (a warning naming
/// run.time_step); 0.05 m at 400 Hz is above the Nyquist frequency too (a second warning,
/// naming run.output_interval); 1.5 m (13 Hz) and a zero scale give none.
#[test]
fn an_unresolved_band_warns_naming_the_keys() {
    let d = tmp("surface", "warn");
    let sc = scenario_path("odu_irregular.toml");
    let ours = |v: &serde_json::Value| -> Vec<String> {
        v["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|w| w["key"] == "guideway.irregularity.wavelength_min")
            .map(|w| w["message"].as_str().unwrap().to_string())
            .collect()
    };
    let w = ours(&check_json(
        &[
            "--scenario",
            &sc,
            "--set",
            "guideway.irregularity.wavelength_min=0.1",
        ],
        &d,
    ));
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("200.0000 Hz") && w[0].contains("run.time_step") && w[0].contains("5.0 time steps"),
        "{w:?}"
    );
    let w = ours(&check_json(
        &[
            "--scenario",
            &sc,
            "--set",
            "guideway.irregularity.wavelength_min=0.05",
        ],
        &d,
    ));
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(
        w.iter()
            .any(|m| m.contains("run.output_interval") && m.contains("Nyquist")),
        "{w:?}"
    );
    assert!(ours(&check_json(&["--scenario", &sc], &d)).is_empty());
    let zero = [
        "--scenario",
        &sc,
        "--set",
        "guideway.irregularity.wavelength_min=0.05",
        "--set",
        "guideway.irregularity.scale=0.0",
    ];
    assert!(ours(&check_json(&zero, &d)).is_empty());
    // The run prints it too, and still runs.
    let o = maglev(
        &[
            "run",
            "--scenario",
            &sc,
            "--set",
            "guideway.irregularity.wavelength_min=0.1",
            "--set",
            "run.duration=0.2",
            "--out",
            "r",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: guideway.irregularity.wavelength_min:"),
        "{}",
        stderr(&o)
    );
}

/// `maglev check` shows the surface: the parts, the band, the target RMS (the German
/// low-disturbance spectrum integrated over 1.5 to 80 m here, by the trapezoidal rule) and the
/// realised RMS of the library's random part on the 0.05 m grid; a flat scenario says nothing
/// in text and `"flat": true` in JSON.
#[test]
fn check_shows_the_surface() {
    let d = tmp("surface", "check");
    let sc = scenario_path("odu_irregular.toml");
    let s = &check_json(&["--scenario", &sc], &d)["surface"];
    assert_eq!(s["flat"], false);
    let i = &s["irregularity"];
    assert_eq!(i["spectrum"], "german_low");
    assert_eq!(i["seed"], 1);
    assert_eq!(i["sides"], "independent");
    let pi2 = 2.0 * std::f64::consts::PI;
    let (lo, hi) = (pi2 / 80.0, pi2 / 1.5);
    assert!((i["band_rad_per_m"][0].as_f64().unwrap() - lo).abs() < 1e-12);
    assert!((i["band_rad_per_m"][1].as_f64().unwrap() - hi).abs() < 1e-12);
    let german =
        |w: f64| 4.032e-7 * 0.8246f64.powi(2) / ((w * w + 0.0206f64.powi(2)) * (w * w + 0.8246f64.powi(2)));
    let n = 20_000;
    let ws: Vec<f64> = (0..=n)
        .map(|k| lo * (hi / lo).powf(k as f64 / n as f64))
        .collect();
    let var: f64 = ws
        .windows(2)
        .map(|p| 0.5 * (german(p[0]) + german(p[1])) * (p[1] - p[0]))
        .sum();
    let target = i["target_rms"].as_f64().unwrap();
    assert!(
        (target - var.sqrt()).abs() < 1e-4 * var.sqrt(),
        "{target} vs {}",
        var.sqrt()
    );
    let loaded = maglev_cli::scenario::load(Some(Path::new(&sc)), &[]).unwrap();
    let range = profile_range(&loaded.scenario);
    let p = GuidewayProfile::build(
        &loaded.scenario.guideway.profile,
        &loaded.scenario.guideway.spans,
        range,
    )
    .unwrap();
    let e = maglev_core::guideway::profile::sample(
        p.irregularity().unwrap(),
        Rail::Right,
        range.0,
        range.1,
        0.05,
    )
    .elevation;
    let rms = (e.iter().map(|v| v * v).sum::<f64>() / e.len() as f64).sqrt();
    assert!((i["realised_rms_right"].as_f64().unwrap() - rms).abs() < 1e-15);
    assert!(s["parts"]
        .as_array()
        .unwrap()
        .iter()
        .any(|p| p.as_str().unwrap().contains("camber 2 mm")));
    let o = maglev(&["check", "--scenario", &sc], &d);
    let text = common::stdout(&o);
    assert!(
        text.contains("surface: over x = ")
            && text.contains(&format!("target RMS {:.3} mm", var.sqrt() * 1e3)),
        "{text}"
    );

    let flat = scenario_path("odu.toml");
    let s = &check_json(&["--scenario", &flat], &d)["surface"];
    assert_eq!(s["flat"], true);
    assert!(s["irregularity"].is_null());
    let o = maglev(&["check", "--scenario", &flat], &d);
    assert!(!common::stdout(&o).contains("surface:"));
}
