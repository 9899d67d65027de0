//! `maglev profile` (issue 14): the files it writes hold the library's sample of the surface
//! the run uses and the realised PSD of its random part; the same seed gives the same bytes at
//! any thread count; a flat scenario gives a zero profile; deterministic geometry is where its
//! formula puts it; bad input exits 2 writing nothing. And the run report's surface section.

mod common;

use common::{assert_nothing_written, maglev, scenario_path, stderr, stdout, tmp};
use maglev_core::guideway::profile::{realised_psd, sample, GuidewayProfile};
use maglev_core::interaction::Rail;
use maglev_core::model::profile_range;
use std::path::Path;
use std::process::Command;

/// Rows of a CSV file of numbers, with its header.
fn read_csv(p: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut r = csv::Reader::from_path(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(|f| f.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// The library's profile of a shipped scenario, over the run's route range.
fn library_profile(name: &str) -> (GuidewayProfile, (f64, f64)) {
    let sc = scenario_path(name);
    let l = maglev_cli::scenario::load(Some(Path::new(&sc)), &[]).unwrap();
    let s = &l.scenario;
    let range = profile_range(s);
    (
        GuidewayProfile::build(&s.guideway.profile, &s.guideway.spans, range).unwrap(),
        range,
    )
}

/// profile.csv is the library's `sample` of the built profile on both rails, every 0.05 m
/// (finer than a tenth of wavelength_min = 1.5 m) over the run's route range; profile_psd.csv
/// is the realised PSD of the random part alone with the target beside it, and inside the
/// band the realised PSD follows the target (within a factor of 2 on average per decade).
#[test]
fn profile_writes_the_library_sample_and_psd() {
    let d = tmp("profile", "files");
    let o = maglev(
        &[
            "profile",
            "--scenario",
            &scenario_path("odu_irregular.toml"),
            "--out",
            "p",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "profile.csv",
        "profile.svg",
        "profile.png",
        "profile_psd.csv",
        "profile_psd.svg",
        "profile_psd.png",
        "maglev-manifest.json",
    ] {
        assert!(d.join("p").join(f).is_file(), "{f} missing");
    }
    let (profile, range) = library_profile("odu_irregular.toml");
    let spacing = 0.05;
    let (h, rows) = read_csv(&d.join("p/profile.csv"));
    assert_eq!(h, ["position", "left", "right", "slope_left", "slope_right"]);
    let l = sample(&profile, Rail::Left, range.0, range.1, spacing);
    let r = sample(&profile, Rail::Right, range.0, range.1, spacing);
    assert_eq!(rows.len(), l.x.len());
    assert!(
        range.0 < -10.0 && range.1 > 81.0 + 10.0,
        "{range:?}: approaches covered"
    );
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(
            row,
            &vec![l.x[i], l.elevation[i], r.elevation[i], l.slope[i], r.slope[i]],
            "row {i}"
        );
    }
    assert!(
        rows.iter().any(|r| (r[1] - r[2]).abs() > 1e-4),
        "independent rails differ"
    );

    let random = profile.irregularity().unwrap();
    let want_l = realised_psd(
        &sample(random, Rail::Left, range.0, range.1, spacing).elevation,
        spacing,
        None,
    )
    .unwrap();
    let want_r = realised_psd(
        &sample(random, Rail::Right, range.0, range.1, spacing).elevation,
        spacing,
        None,
    )
    .unwrap();
    let (h, psd) = read_csv(&d.join("p/profile_psd.csv"));
    assert_eq!(
        h,
        [
            "wavenumber_rad_per_m",
            "psd_left_m2_per_rad_per_m",
            "psd_right_m2_per_rad_per_m",
            "target_psd_m2_per_rad_per_m"
        ]
    );
    assert_eq!(psd.len(), want_l.wavenumber_rad_per_m.len());
    let loaded =
        maglev_cli::scenario::load(Some(Path::new(&scenario_path("odu_irregular.toml"))), &[]).unwrap();
    let irr = loaded.scenario.guideway.profile.irregularity.unwrap();
    let mut ratios = Vec::new();
    for (i, row) in psd.iter().enumerate() {
        let w = want_l.wavenumber_rad_per_m[i];
        assert_eq!(
            row,
            &vec![
                w,
                want_l.psd_m2_per_rad_per_m[i],
                want_r.psd_m2_per_rad_per_m[i],
                irr.target_psd(w)
            ]
        );
        // German low-disturbance spectrum by hand: A Oc^2 / ((W^2 + Or^2)(W^2 + Oc^2)).
        let (a, oc, or) = (4.032e-7, 0.8246, 0.0206);
        let by_hand = a * oc * oc / ((w * w + or * or) * (w * w + oc * oc));
        if (0.3..3.5).contains(&w) {
            assert!(
                (row[3] - by_hand).abs() <= 1e-12 * by_hand,
                "{w}: {} vs {by_hand}",
                row[3]
            );
            ratios.push((row[1] / by_hand).ln());
        }
    }
    let mean_log = ratios.iter().sum::<f64>() / ratios.len() as f64;
    assert!(
        ratios.len() > 10 && mean_log.abs() < 2f64.ln(),
        "mean log ratio {mean_log} over {}",
        ratios.len()
    );
    let out = stdout(&o);
    assert!(out.contains("german_low") && out.contains("target RMS"), "{out}");
}

/// The same seed gives byte-identical files twice and at other thread counts.
#[test]
fn same_seed_same_bytes_at_any_thread_count() {
    let d = tmp("profile", "determinism");
    let sc = scenario_path("odu_irregular.toml");
    for (out, threads) in [("a", "1"), ("b", "4"), ("c", "1")] {
        let o = Command::new(env!("CARGO_BIN_EXE_maglev"))
            .args(["profile", "--scenario", &sc, "--out", out])
            .current_dir(&d)
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
    }
    for f in ["profile.csv", "profile_psd.csv", "profile.svg", "profile_psd.svg"] {
        let a = std::fs::read(d.join("a").join(f)).unwrap();
        for other in ["b", "c"] {
            assert!(
                a == std::fs::read(d.join(other).join(f)).unwrap(),
                "{f} differs in {other}"
            );
        }
    }
    // Another seed gives another profile.
    let o = maglev(
        &[
            "profile",
            "--scenario",
            &sc,
            "--set",
            "guideway.irregularity.seed=2",
            "--out",
            "s2",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        std::fs::read(d.join("a/profile.csv")).unwrap() != std::fs::read(d.join("s2/profile.csv")).unwrap()
    );
}

/// A flat scenario: a zero profile, no PSD, and the command says so.
#[test]
fn flat_scenario_writes_the_flat_profile() {
    let d = tmp("profile", "flat");
    let o = maglev(
        &["profile", "--scenario", &scenario_path("odu.toml"), "--out", "p"],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("flat"), "{}", stdout(&o));
    let (_, rows) = read_csv(&d.join("p/profile.csv"));
    assert!(rows.len() > 100);
    assert!(rows.iter().all(|r| r[1..].iter().all(|&v| v == 0.0)));
    assert!(!d.join("p/profile_psd.csv").exists());
    assert!(d.join("p/profile.svg").is_file());
}

/// Camber, settlement and a dip, each where its documented formula puts it (both rails the
/// same): camber 4 c xi (1 - xi) per span, a settlement d at support 1 linear to zero at its
/// neighbours, a dip -depth (1 - cos 2 pi xi) / 2.
#[test]
fn deterministic_geometry_follows_its_formulas() {
    let d = tmp("profile", "geometry");
    let (c, s, depth) = (0.002, 0.004, 0.003);
    let o = maglev(
        &[
            "profile",
            "--scenario",
            &scenario_path("odu.toml"),
            "--set",
            &format!("guideway.camber={c}"),
            "--set",
            &format!("guideway.settlement=[{{support=1,value={s}}}]"),
            "--set",
            &format!("guideway.features=[{{kind=\"dip\",position=60.0,length=2.0,depth={depth}}}]"),
            "--out",
            "p",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!d.join("p/profile_psd.csv").exists(), "no random part, no PSD");
    let (_, rows) = read_csv(&d.join("p/profile.csv"));
    let by_hand = |x: f64| {
        let mut e = 0.0;
        if (0.0..=81.0).contains(&x) {
            let k = (x / 27.0).floor().min(2.0);
            let xi = (x - 27.0 * k) / 27.0;
            e += 4.0 * c * xi * (1.0 - xi);
        }
        if (0.0..=54.0).contains(&x) {
            e -= s * (1.0 - (x - 27.0).abs() / 27.0);
        }
        if (60.0..=62.0).contains(&x) {
            let xi = (x - 60.0) / 2.0;
            e -= depth * (1.0 - (2.0 * std::f64::consts::PI * xi).cos()) / 2.0;
        }
        e
    };
    let mut checked = 0;
    for r in &rows {
        assert_eq!(r[1], r[2], "both rails the same at x = {}", r[0]);
        assert!(
            (r[1] - by_hand(r[0])).abs() < 1e-12,
            "x = {}: {} vs {}",
            r[0],
            r[1],
            by_hand(r[0])
        );
        checked += 1;
    }
    assert!(checked > 1000);
    let lowest = rows.iter().map(|r| r[1]).fold(f64::INFINITY, f64::min);
    assert!(
        (lowest + s).abs() < 1e-4,
        "the settled support is the lowest point: {lowest}"
    );
}

/// Bad input: exit 2, the key named, nothing written; `--out` is required.
#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let d = tmp("profile", "bad");
    let o = maglev(
        &[
            "profile",
            "--scenario",
            &scenario_path("odu_irregular.toml"),
            "--set",
            "guideway.irregularity.spectrum=\"fra_9\"",
            "--out",
            "p",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("guideway.irregularity.spectrum"),
        "{}",
        stderr(&o)
    );
    assert_nothing_written(&d, "p");
    let o = maglev(&["profile", "--scenario", &scenario_path("odu.toml")], &d);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--out"), "{}", stderr(&o));
}

/// The run report of a scenario with a surface has its section with both figures, whose files
/// are in the folder; a flat run has neither.
#[test]
fn run_report_shows_the_surface() {
    let d = tmp("profile", "report");
    let o = maglev(
        &[
            "run",
            "--scenario",
            &scenario_path("odu_irregular.toml"),
            "--out",
            "r",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(d.join("r/report.html")).unwrap();
    assert!(html.contains("<h2 id=\"surface\">Guideway surface</h2>"));
    assert!(html.contains("<figure id=\"profile\">") && html.contains("<figure id=\"profile_psd\">"));
    assert!(
        html.contains("german_low") && html.contains("target"),
        "band and RMS shown"
    );
    for f in ["profile.svg", "profile.png", "profile_psd.svg", "profile_psd.png"] {
        assert!(d.join("r").join(f).is_file(), "{f}");
        assert!(html.contains(&format!("<code>{f}</code>")), "{f} listed");
    }
    assert!(html.len() < 2_000_000, "report.html is {} bytes", html.len());
    let o = maglev(
        &[
            "run",
            "--scenario",
            &scenario_path("moving_force.toml"),
            "--out",
            "f",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(d.join("f/report.html")).unwrap();
    assert!(!html.contains("id=\"surface\""));
    assert!(!d.join("f/profile.svg").exists());
}
