//! Tests of the study: resonance speeds and the excitations that apply, metric selection,
//! the plots and the page, units of varied keys.

use super::figures::unit_of;
use super::resonance::HARMONICS;
use super::*;

#[test]
fn resonance_speeds_follow_the_formulas() {
    let b = Basis {
        frequencies_hz: vec![3.4, 13.6],
        span_lengths: vec![27.0],
        load_pitch: Some(1.5),
        spans: 3,
        load_points: 6,
    };
    let all = b.speeds(0.0, 1e9);
    assert_eq!(all.len(), 2 * 2 * HARMONICS);
    let find = |e: &str, n: usize, k: usize| {
        all.iter()
            .find(|r| r.excitation == e && r.mode == n && r.k == k)
            .unwrap()
            .speed
    };
    assert!((find("span_passing", 1, 1) - 3.4 * 27.0).abs() < 1e-12);
    assert!((find("span_passing", 2, 3) - 13.6 * 27.0 / 3.0).abs() < 1e-12);
    assert!((find("load_spacing", 2, 2) - 13.6 * 1.5 / 2.0).abs() < 1e-12);
    assert!(all.windows(2).all(|w| w[0].speed <= w[1].speed));
    let some = b.speeds(20.0, 50.0);
    assert!(some.iter().all(|r| (20.0..=50.0).contains(&r.speed)));
    // f_1 L / 2 = 45.9 m/s.
    assert!(some.iter().any(|r| r.excitation == "span_passing" && r.k == 2));
}

fn basis(spans: usize, load_points: usize) -> Basis {
    Basis {
        frequencies_hz: vec![3.405, 13.622, 30.657],
        span_lengths: vec![27.0],
        load_pitch: (load_points > 1).then_some(1.5),
        spans,
        load_points,
    }
}

fn kinds(b: &Basis) -> Vec<&'static str> {
    let mut k: Vec<&'static str> = b.speeds(0.0, 1e9).iter().map(|r| r.excitation).collect();
    k.sort_unstable();
    k.dedup();
    k
}

#[test]
fn resonance_marks_are_those_that_apply_to_the_case() {
    // One force on one span: no periodic span passing, no load row; the moving-load
    // speeds v = 2 f1 L / k (k = 1: critical speed, alpha = 1; k = 2: alpha = 0.5).
    let single = basis(1, 1);
    assert_eq!(kinds(&single), ["moving_load"]);
    let v = single.speeds(0.0, 1e9);
    assert_eq!(v.len(), HARMONICS);
    for r in &v {
        assert_eq!(r.mode, 1);
        assert!((r.speed - 2.0 * 3.405 * 27.0 / r.k as f64).abs() < 1e-9, "{r:?}");
    }
    // A row of loads on several spans: span passing and load spacing, no moving load.
    assert_eq!(kinds(&basis(3, 6)), ["load_spacing", "span_passing"]);
    // One load point over several spans: span passing and the moving-load speeds.
    assert_eq!(kinds(&basis(3, 1)), ["moving_load", "span_passing"]);
    // Several loads on one span: span passing and load spacing.
    assert_eq!(kinds(&basis(1, 6)), ["load_spacing", "span_passing"]);
    // A basis without the counts (older sweep.json) keeps what was marked before.
    assert_eq!(kinds(&basis(0, 0)), ["span_passing"]);
}

#[test]
fn the_shipped_scenarios_get_their_own_resonances() {
    let mf = crate::scenario::parse(
        include_str!("../../../../../scenarios/moving_force.toml"),
        "moving_force.toml",
        "moving_force",
        &[],
    )
    .unwrap();
    let b = Basis::of(&mf.scenario).unwrap();
    assert_eq!((b.spans, b.load_points, b.load_pitch), (1, 1, None));
    assert_eq!(b.excitations(), ["moving_load"]);
    let odu = crate::scenario::load(None, &[]).unwrap();
    let b = Basis::of(&odu.scenario).unwrap();
    // Two bogies of three magnet stations each, left and right at the same x.
    assert_eq!((b.spans, b.load_points, b.load_pitch), (3, 6, Some(1.5)));
    assert_eq!(b.excitations(), ["span_passing", "load_spacing"]);
}

fn row(run: usize, cells: &[(&str, String)]) -> TableRow {
    TableRow {
        run,
        cells: cells.iter().map(|(k, v)| (k.to_string(), v.clone())).collect(),
    }
}

/// Text content of every `<text>` element of an SVG.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| Some(t.split_once('>')?.1.split_once("</text>")?.0.trim().to_string()))
        .collect()
}

#[test]
fn metrics_that_matter_are_plotted_and_constants_are_not() {
    let header: Vec<String> = [
        "run",
        "motion.speed",
        "status",
        "reason",
        "max_abs_body_accel",
        "min_gap",
        "max_gap",
        "ride.duration_s",
        "ride.iso_band_lo_hz",
        "ride.status",
        "ride.weighted_rms_wk",
        "ride.criteria.1.worst_ratio",
        "ride.criteria.2.worst_ratio",
        "spans.1.dynamic_amplification",
        "spans.2.dynamic_amplification",
    ]
    .map(String::from)
    .to_vec();
    let axes = vec!["motion.speed".to_string()];
    let mut st = Study::new(&header, &axes);
    for (i, v) in [20.0, 25.0, 30.0].iter().enumerate() {
        let f = i as f64;
        let cells = [
            ("motion.speed", v.to_string()),
            ("status", "ok".to_string()),
            ("max_abs_body_accel", (0.1 + 0.05 * f).to_string()),
            ("min_gap", "0.0074".to_string()),
            // Gaps that differ in the fifth significant digit (0.0079, 0.00791, ...).
            ("max_gap", (0.0079 + 1e-5 * f).to_string()),
            ("ride.duration_s", "5.5".to_string()),
            ("ride.iso_band_lo_hz", "0.5".to_string()),
            ("ride.status", "assessed".to_string()),
            ("ride.weighted_rms_wk", (0.02 + 0.01 * f).to_string()),
            ("ride.criteria.1.worst_ratio", (0.5 + f).to_string()),
            ("ride.criteria.2.worst_ratio", (2.0 + f).to_string()),
            ("spans.1.dynamic_amplification", (1.01 + 0.01 * f).to_string()),
            ("spans.2.dynamic_amplification", (1.02 + 0.02 * f).to_string()),
        ];
        st.add(&row(i, &cells), Status::Ok);
    }
    let report = st.report(None);
    let plots = st.plots(&report).unwrap();
    let files: Vec<&str> = plots.iter().map(|p| p.file.as_str()).collect();
    assert_eq!(
        files,
        [
            "max_abs_body_accel",
            "ride_weighted_rms_wk",
            "max_criterion_ratio",
            "max_gap",
            "max_dynamic_amplification"
        ]
    );
    // The worst ratio and the DAF are the largest over their columns; gaps are in mm.
    let col = |name: &str| st.metrics.iter().position(|m| m.spec.name == name).unwrap();
    assert_eq!(st.points[2].values[col("max_criterion_ratio")], Some(4.0));
    assert!((st.points[2].values[col("max_dynamic_amplification")].unwrap() - 1.06).abs() < 1e-12);
    assert!((st.points[1].values[col("max_gap")].unwrap() - 7.91).abs() < 1e-9);
    // The gap's y tick labels differ from one another.
    let labels: Vec<String> = svg_texts(&plots[3].svg)
        .into_iter()
        .filter(|t| t.parse::<f64>().is_ok_and(|v| (7.85..7.95).contains(&v)))
        .collect();
    let mut distinct = labels.clone();
    distinct.sort();
    distinct.dedup();
    assert!(labels.len() >= 3 && distinct.len() == labels.len(), "{labels:?}");
    // The page tabulates what varies, names what does not, and nothing else.
    let html = st.html("t", "t.toml", &[], &report, None, &plots);
    let table = &html[html.find("<h2>Runs</h2>").unwrap()..];
    assert!(table.contains("max gap<br>(mm)") && table.contains("PSD / limit"));
    assert!(!table.contains("min gap") && !table.contains("reason"));
    for constant in [
        "ride.duration_s",
        "ride_duration_s",
        "iso_band",
        "ride_status",
        "ride.status",
    ] {
        assert!(!html.contains(constant), "{constant} in the page");
    }
    assert!(html.contains("The same in every ok run (not plotted): minimum air gap 7.40000 mm."));
}

#[test]
fn units_come_from_the_key_reference() {
    assert_eq!(unit_of("motion.speed"), Some("m/s"));
    assert_eq!(unit_of("vehicle.magnets[3].mass"), Some("kg"));
    assert_eq!(unit_of("guideway.support"), None);
}
