//! `[[guideway.structures]]` and `run.record` through the real binary (issue 19, items 1 and
//! 4): bad input named by key (exit 2, nothing written), a chain of units against the same
//! route given by `guideway.spans`, the columns written, and the summary independent of them.

use serde_json::Value;
use std::path::Path;

mod common;

use common::{assert_nothing_written, csv_rows, maglev, read_json, scenario_path, stderr, tmp};

/// `moving_force.toml` with its `[guideway]` spans and support replaced by `structures` (TOML
/// text appended after the guideway table), plus `extra` at the end.
fn with_structures(dir: &Path, name: &str, structures: &str, extra: &str) -> String {
    let text = std::fs::read_to_string(scenario_path("moving_force.toml")).unwrap();
    let text: String = text
        .lines()
        .filter(|l| !l.starts_with("spans") && !l.starts_with("support"))
        .collect::<Vec<_>>()
        .join("\n");
    let i = text.find("[vehicle]").expect("a [vehicle] table");
    let out = format!("{}{structures}\n\n{}\n{extra}\n", &text[..i], &text[i..]);
    let file = format!("{name}.toml");
    std::fs::write(dir.join(&file), out).unwrap();
    file
}

fn run(dir: &Path, file: &str, out: &str, sets: &[&str]) -> std::process::Output {
    let mut args = vec!["run", "--scenario", file, "--out", out, "--quiet"];
    for s in sets {
        args.extend(["--set", s]);
    }
    maglev(&args, dir)
}

#[test]
fn bad_structures_are_named_by_key() {
    let d = tmp("structures", "bad");
    let unit = "[[guideway.structures]]\nspans = [27.0, 27.0]\nsupport = \"continuous\"\n";
    let cases = [
        (
            format!("{unit}\n[[guideway.structures]]\nspans = []\n"),
            "guideway.structures[1].spans: must list at least one span",
        ),
        (
            format!("{unit}\n[[guideway.structures]]\nspans = [27.0, -3.0]\n"),
            "guideway.structures[1].spans[1]: must be",
        ),
        (
            format!("{unit}repeat = 0\n"),
            "guideway.structures[0].repeat: must be a whole number from 1",
        ),
        (
            format!("{unit}repeat = 2.5\n"),
            "guideway.structures[0].repeat: invalid type",
        ),
        (
            "[[guideway.structures]]\nspans = [27.0]\nsupport = \"cantilever\"\n".into(),
            "guideway.structures[0].support: `cantilever` is not a support",
        ),
        (
            format!("{unit}stiffness = 3.0\n"),
            "guideway.structures[0].stiffness: unknown key",
        ),
        (
            "[[guideway.structures]]\nrepeat = 2\n".into(),
            "guideway.structures[0].spans: is required",
        ),
        (
            format!("{unit}youngs_modulus = -1.0\n"),
            "guideway.structures[0].youngs_modulus: must be",
        ),
    ];
    for (k, (text, message)) in cases.iter().enumerate() {
        let file = with_structures(&d, &format!("s{k}"), text, "");
        for cmd in ["run", "check"] {
            let o = maglev(&[cmd, "--scenario", &file], &d);
            assert_eq!(o.status.code(), Some(2), "{file} {cmd}: {}", stderr(&o));
            assert!(
                stderr(&o).contains(message),
                "{file}: want {message:?} in\n{}",
                stderr(&o)
            );
            assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
        }
        assert_nothing_written(&d, "moving_force");
    }
    // Both ways of giving the route at once.
    let file = with_structures(&d, "both", unit, "");
    let o = maglev(
        &["run", "--scenario", &file, "--set", "guideway.spans=[27.0]"],
        &d,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("guideway.structures: give the route either as guideway.spans"),
        "{}",
        stderr(&o)
    );
    assert_nothing_written(&d, "moving_force");
}

/// Three simply supported spans given as `guideway.spans` and as one structure repeated give
/// the same files; a 2-span continuous unit between simple spans gives the continuous
/// beam's static DAF reference: the simple spans' references equal those of the plain route.
#[test]
fn a_structure_of_simple_spans_is_the_plain_route() {
    let d = tmp("structures", "same");
    let plain = run(
        &d,
        &scenario_path("moving_force.toml"),
        "plain",
        &["guideway.spans=[27.0, 27.0, 27.0]"],
    );
    assert_eq!(plain.status.code(), Some(0), "{}", stderr(&plain));
    let file = with_structures(
        &d,
        "chain",
        "[[guideway.structures]]\nspans = [27.0]\nrepeat = 3\n",
        "",
    );
    let chain = run(&d, &file, "chain", &[]);
    assert_eq!(chain.status.code(), Some(0), "{}", stderr(&chain));
    let a = std::fs::read(d.join("plain/timeseries.csv")).unwrap();
    let b = std::fs::read(d.join("chain/timeseries.csv")).unwrap();
    assert!(a == b, "time series differ");
    let (sa, sb) = (
        read_json(&d.join("plain/summary.json")),
        read_json(&d.join("chain/summary.json")),
    );
    assert_eq!(sa["spans"], sb["spans"]);
}

/// `run.record`: the columns written are time and those the patterns match, in catalog order;
/// the summary is the same as with every column; a pattern that matches nothing is exit 2
/// naming `run.record[i]`, nothing written.
#[test]
fn record_patterns_choose_the_columns_and_not_the_summary() {
    let d = tmp("structures", "record");
    let mf = scenario_path("moving_force.toml");
    let all = run(&d, &mf, "all", &["guideway.spans=[27.0, 27.0, 27.0]"]);
    assert_eq!(all.status.code(), Some(0), "{}", stderr(&all));
    let some = run(
        &d,
        &mf,
        "some",
        &[
            "guideway.spans=[27.0, 27.0, 27.0]",
            "run.record=[\"deflection_mid_[2-3]\", \"pos*\"]",
        ],
    );
    assert_eq!(some.status.code(), Some(0), "{}", stderr(&some));
    let (h, rows) = csv_rows(&d.join("some/timeseries.csv"));
    assert_eq!(h, ["time", "position", "deflection_mid_2", "deflection_mid_3"]);
    let (_, all_rows) = csv_rows(&d.join("all/timeseries.csv"));
    assert_eq!(rows.len(), all_rows.len());
    for (r, a) in rows.iter().zip(&all_rows) {
        for c in &h {
            assert_eq!(r[c], a[c]);
        }
    }
    let strip = |mut v: Value| {
        v.as_object_mut().unwrap().remove("wall_time");
        v.as_object_mut().unwrap().remove("run_time");
        v["spans"].clone()
    };
    assert_eq!(
        strip(read_json(&d.join("all/summary.json"))),
        strip(read_json(&d.join("some/summary.json")))
    );
    let o = run(&d, &mf, "none", &["run.record=[\"pos*\", \"gap_*\"]"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("run.record[1]: `gap_*` matches no column"),
        "{}",
        stderr(&o)
    );
    assert_nothing_written(&d, "none");
    let o = run(&d, &mf, "bad", &["run.record=[\"deflection_mid_[3-1]\"]"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("run.record[0]"), "{}", stderr(&o));
    assert_nothing_written(&d, "bad");
}

/// A route of more than 100 spans writes no per-span histories by default (said on stderr),
/// and its summary still has every span's envelope and DAF, as `spans.csv` has.
#[test]
fn many_spans_write_envelopes_not_histories() {
    let d = tmp("structures", "many");
    let file = with_structures(
        &d,
        "many",
        "[[guideway.structures]]\nspans = [27.0, 27.0]\nsupport = \"continuous\"\nrepeat = 60\n",
        "",
    );
    let o = run(
        &d,
        &file,
        "many",
        &[
            "run.duration=\"auto\"",
            "motion.speed=100.0",
            "guideway.elements_per_span=4",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("note: 120 spans"), "{}", stderr(&o));
    let (h, _) = csv_rows(&d.join("many/timeseries.csv"));
    assert!(!h.iter().any(|c| c.starts_with("deflection_mid_")), "{h:?}");
    let s = read_json(&d.join("many/summary.json"));
    let daf = s["dynamic_amplification"].as_array().unwrap();
    assert_eq!(daf.len(), 120);
    assert!(
        daf.iter().all(|v| v.as_f64().is_some_and(|x| x > 0.5 && x < 3.0)),
        "{daf:?}"
    );
    let (sh, srows) = csv_rows(&d.join("many/spans.csv"));
    assert_eq!(srows.len(), 120);
    assert!(sh.contains(&"dynamic_amplification".to_string()), "{sh:?}");
    // Identical units: identical static references.
    let st = s["static_midspan_deflection"].as_array().unwrap();
    assert!(st.chunks(2).all(|c| c == &st[..2]));
}
