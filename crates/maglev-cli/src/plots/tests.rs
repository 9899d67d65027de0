//! Tests of the figures: grouping and ranges of the run figures, legend placement, glyphs,
//! decimation, bad data and determinism.

use super::plot::palette;
use super::*;
use crate::ride::Criterion;
use maglev_core::simulation::Record;
use maglev_core::vehicle::Vehicle;
use std::cell::RefCell;
use std::rc::Rc;

fn plot(points: Vec<(f64, f64)>, log_log: bool) -> Plot {
    Plot {
        title: "t".into(),
        x_label: "x".into(),
        y_label: "y".into(),
        series: vec![Series::data("s", points)],
        log_log,
        ..Plot::default()
    }
}

/// The built-in ODU scenario and a record shaped like its crossing: 500 Hz for 5 s, each
/// magnet's gap about the nominal gap (left and right a little apart), the body
/// acceleration, three mid-span deflections and the position.
fn odu_record() -> (crate::scenario::Loaded, Record) {
    let loaded = crate::scenario::load(None, &[]).unwrap();
    let n = 2500;
    use maglev_core::model::{Channel, Quantity};
    let mut channels = vec![
        Channel::new(Quantity::Time, 0),
        Channel::new(Quantity::Position, 0),
        Channel::new(Quantity::BodyAccel, 0),
    ];
    channels.extend((0..12).map(|j| Channel::new(Quantity::Gap, j)));
    channels.extend((0..3).map(|k| Channel::new(Quantity::MidspanDeflection, k)));
    let mut data = Vec::with_capacity(n * channels.len());
    for i in 0..n {
        let t = i as f64 / 500.0;
        data.extend([t, 20.0 * t, 0.12 * (2.6 * t).sin() + 0.03 * (44.0 * t).sin()]);
        for j in 0..12 {
            let side = if j % 2 == 0 { 4e-5 } else { -4e-5 };
            data.push(0.00762 + side + 2e-4 * (3.0 * t - 0.2 * (j / 2) as f64).sin());
        }
        for k in 0..3 {
            let bump = (-(t - 1.4 * (k + 1) as f64).powi(2) / 0.3).exp();
            data.push(8e-3 * bump - 1e-3 * (5.0 * t).sin());
        }
    }
    (loaded, Record { channels, data })
}

fn odu_plots() -> Vec<(&'static str, Plot)> {
    let (loaded, rec) = odu_record();
    let accel = rec.column("body_accel").unwrap();
    let curve =
        maglev_core::ride::LimitCurve::new("test curve", vec![(1.0, 1e-4), (10.0, 1e-4), (20.0, 4e-4)])
            .unwrap();
    let ride = maglev_core::ride::assess(
        &accel,
        500.0,
        maglev_core::ride::Axis::Vertical,
        &maglev_core::ride::WelchOptions::default(),
        std::slice::from_ref(&curve),
    )
    .unwrap();
    let criteria = [Criterion {
        curve,
        source: "test".into(),
    }];
    run_plots(&rec, Some(&ride), "", &criteria, &loaded.scenario)
        .into_iter()
        .map(|(n, p)| (n, p.unwrap()))
        .collect()
}

/// The figures read each channel by the quantity it measures, not by its column name: the
/// same record with every column renamed gives the same figures; without the body
/// acceleration that figure is missing with its reason and the others are unchanged.
#[test]
fn figures_find_channels_by_quantity_not_by_name() {
    use maglev_core::model::Quantity;
    let (loaded, rec) = odu_record();
    let plots = |r: &Record| run_plots(r, None, "no ride", &[], &loaded.scenario);
    let mut renamed = rec.clone();
    for (i, c) in renamed.channels.iter_mut().enumerate() {
        c.name = format!("column {i}");
    }
    let (by_name, by_quantity) = (plots(&rec), plots(&renamed));
    for ((name, a), (_, b)) in by_name.iter().zip(&by_quantity) {
        if *name != "fig14_psd" {
            assert!(b.is_ok(), "{name}: {:?}", b.as_ref().err());
        }
        assert!(a == b, "{name}: another figure from the renamed record");
    }
    // One deflection line per span, in span order, from that span's channel (mm).
    let deflection = by_quantity[2].1.as_ref().unwrap();
    assert_eq!(deflection.series.len(), 3);
    for (k, line) in deflection.series.iter().enumerate() {
        let expected = rec.column_of(Quantity::MidspanDeflection, k).unwrap();
        assert_eq!(line.label, format!("span {}", k + 1));
        assert!(line.points.iter().zip(&expected).all(|(p, d)| p.1 == d * 1e3));
    }
    // The same record without the body acceleration channel.
    let drop = renamed.find(Quantity::BodyAccel, 0).unwrap();
    let n = renamed.channels.len();
    let mut no_body = renamed.clone();
    no_body.channels.remove(drop);
    no_body.data = renamed
        .data
        .iter()
        .enumerate()
        .filter(|(i, _)| i % n != drop)
        .map(|(_, v)| *v)
        .collect();
    let without = plots(&no_body);
    assert_eq!(
        without[1].1,
        Err("no car body in this vehicle (no body_accel channel)".to_string())
    );
    for i in [0, 2, 4] {
        assert!(without[i] == by_quantity[i], "{}: changed", without[i].0);
    }
}

#[test]
fn air_gaps_are_grouped_by_bogie_and_side_with_the_nominal_gap() {
    let (loaded, rec) = odu_record();
    let plots = run_plots(&rec, None, "no ride", &[], &loaded.scenario);
    let gaps = plots[0].1.as_ref().unwrap();
    let labels: Vec<&str> = gaps
        .series
        .iter()
        .map(|s| s.label.as_str())
        .filter(|l| !l.is_empty())
        .collect();
    // scenarios/odu.toml: magnets 1, 3, 5 on the front bogie at y = +0.9 m (left) ...
    assert_eq!(
        labels,
        [
            "bogie 1 (front) left: magnets 1, 3, 5",
            "bogie 1 (front) right: magnets 2, 4, 6",
            "bogie 2 (rear) left: magnets 7, 9, 11",
            "bogie 2 (rear) right: magnets 8, 10, 12",
            "nominal gap 7.62 mm",
        ]
    );
    let Vehicle::Maglev(v, _) = &loaded.scenario.vehicle else {
        panic!("ODU is a maglev")
    };
    let data: Vec<&Series> = gaps.series.iter().filter(|s| !s.reference).collect();
    assert_eq!(data.len(), 12);
    for (j, m) in v.magnets.iter().enumerate() {
        // The line drawn from magnet j's channel (mm).
        let gap_j = rec.column(&format!("gap_{}", j + 1)).unwrap();
        let line = data
            .iter()
            .find(|s| s.points.iter().zip(&gap_j).all(|(p, g)| p.1 == g * 1e3))
            .unwrap_or_else(|| panic!("no line for magnet {}", j + 1));
        assert_eq!(
            line.color,
            Some(palette(m.bogie)),
            "magnet {}: colour of its bogie",
            j + 1
        );
        assert_eq!(line.dashed, m.y < 0.0, "magnet {}: dashed on the right", j + 1);
    }
    let colours: Vec<_> = v.bogies.iter().enumerate().map(|(b, _)| palette(b)).collect();
    assert_ne!(colours[0], colours[1]);
    let nominal = gaps.series.iter().find(|s| s.reference).unwrap();
    assert!(nominal.points.iter().all(|p| (p.1 - 7.62).abs() < 1e-12));
}

#[test]
fn the_psd_shows_the_ride_band_and_the_decades_that_matter() {
    let plots = odu_plots();
    let psd = &plots.iter().find(|p| p.0 == "fig14_psd").unwrap().1;
    assert_eq!(psd.x_range, Some((0.5, 80.0)));
    let (lo, hi) = psd.y_range.unwrap();
    let body_max = psd.series[0]
        .points
        .iter()
        .filter(|p| (0.5..=80.0).contains(&p.0))
        .map(|p| p.1)
        .fold(0.0, f64::max);
    // The curve and the limit curve inside the frame, with room above; at most five
    // decades below the peak's decade.
    assert!(hi >= 1.4 * body_max.max(4e-4), "{hi} vs {body_max}");
    assert!(hi <= 20.0 * body_max.max(4e-4));
    assert!(lo <= 1e-4 && lo >= 10f64.powf(body_max.log10().floor() - 5.0) * 0.999);
    // Drawn: every line inside the frame.
    let (_, drawn) = render_png_with(psd, None).unwrap();
    let f = drawn.frame;
    for p in drawn.lines.iter().flatten() {
        assert!(
            p.0 >= f.x0 - 1.0 && p.0 <= f.x1 + 1.0 && p.1 >= f.y0 - 1.0 && p.1 <= f.y1 + 1.0,
            "{p:?} outside {f:?}"
        );
    }
}

#[test]
fn no_legend_hides_a_line_and_every_glyph_exists() {
    for (name, plot) in odu_plots() {
        let texts = Rc::new(RefCell::new(Vec::new()));
        let (png, drawn) = render_png_with(&plot, Some(texts.clone())).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let legend = drawn.legend.unwrap_or_else(|| panic!("{name}: a legend"));
        // Exact geometry: no drawn segment (data, limit lines, supports, nominal gap)
        // meets the legend box.
        for line in &drawn.lines {
            for w in line.windows(2) {
                assert!(
                    !legend.touches_segment(w[0], w[1]),
                    "{name}: legend {legend:?} over {w:?}"
                );
            }
        }
        let (w, h) = (f64::from(SIZE.0 * PNG_SCALE), f64::from(SIZE.1 * PNG_SCALE));
        assert!(legend.x0 >= 0.0 && legend.x1 <= w && legend.y0 >= 0.0 && legend.y1 <= h);
        let texts = texts.borrow();
        assert!(texts.contains(&plot.title), "{name}: title drawn");
        for t in texts.iter() {
            assert!(
                text::missing_glyphs(t).is_empty(),
                "{name}: no glyph for {:?} in {t:?}",
                text::missing_glyphs(t)
            );
        }
    }
}

#[test]
fn a_plot_full_of_data_gets_its_legend_beside_it() {
    let zigzag: Vec<(f64, f64)> = (0..400)
        .map(|i| (i as f64, if i % 2 == 0 { -1.0 } else { 1.0 }))
        .collect();
    let (_, drawn) = render_png_with(&plot(zigzag, false), None).unwrap();
    let legend = drawn.legend.unwrap();
    assert!(
        legend.x0 > drawn.frame.x1,
        "{legend:?} right of {:?}",
        drawn.frame
    );
}

#[test]
fn svg_text_names_the_font_the_png_uses() {
    let svg = render_svg(&plot(vec![(0.0, 1.0), (1.0, 2.0)], false)).unwrap();
    assert!(svg.contains("font-family=\"DejaVu Sans, sans-serif\""));
    assert!(!svg.contains("font-family=\"sans-serif\""));
}

#[test]
fn decimation_keeps_extremes_and_order() {
    let pts: Vec<(f64, f64)> = (0..10_000)
        .map(|i| (i as f64, ((i * 7919) % 1000) as f64))
        .collect();
    let d = decimate(&pts, 100);
    assert!(d.len() <= 200);
    assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
    assert_eq!(d.iter().map(|p| p.1).fold(f64::MIN, f64::max), 999.0);
    assert_eq!(d.iter().map(|p| p.1).fold(f64::MAX, f64::min), 0.0);
}

#[test]
fn bad_data_is_an_error_not_a_panic() {
    assert!(render_svg(&plot(vec![], false)).is_err());
    assert!(render_svg(&plot(vec![(f64::NAN, 1.0)], false)).is_err());
    assert!(render_svg(&plot(vec![(1.0, 0.0), (2.0, -1.0)], true)).is_err());
    // A constant signal still gets a non-empty axis.
    assert!(render_svg(&plot(vec![(0.0, 2.0), (1.0, 2.0)], false)).is_ok());
}

#[test]
fn svg_and_png_are_deterministic() {
    let p = plot(
        (0..500)
            .map(|i| (i as f64 * 0.01, (i as f64 * 0.1).sin()))
            .collect(),
        false,
    );
    assert_eq!(render_svg(&p).unwrap(), render_svg(&p).unwrap());
    let a = render_png(&p).unwrap();
    assert_eq!(a, render_png(&p).unwrap());
    assert_eq!(&a[1..4], b"PNG");
}
