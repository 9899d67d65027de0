//! Speed profiles through the real `maglev` binary: `[[motion.segments]]` and `motion.file`
//! (scenarios/odu_brake.toml brakes to a stop over mid-span and stands there), and every bad
//! profile refused with its key named, exit 2, nothing written.

mod common;

use common::{assert_nothing_written, csv_rows, maglev, read_json, scenario_path, stderr, stdout, tmp};
use std::path::Path;

/// scenarios/moving_force.toml with its `[motion]` table replaced by `motion` (TOML text).
fn with_motion(motion: &str) -> String {
    let text = std::fs::read_to_string(scenario_path("moving_force.toml")).unwrap();
    let start = text.find("[motion]").expect("a [motion] table");
    let end = text[start..].find("\n[run]").map_or(text.len(), |e| start + e);
    format!("{}{motion}\n{}", &text[..start], &text[end..])
}

/// `maglev run` of `text` (written as `bad.toml` in `d`): exit 2, every `expected` part in
/// stderr, nothing written.
fn refused(d: &Path, text: &str, expected: &[&str]) {
    std::fs::write(d.join("bad.toml"), text).unwrap();
    let o = maglev(&["run", "--scenario", "bad.toml", "--out", "out", "--quiet"], d);
    let e = stderr(&o);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{text}\nstdout:\n{}\nstderr:\n{e}",
        stdout(&o)
    );
    assert!(!e.contains("panicked"), "{e}");
    for x in expected {
        assert!(e.contains(x), "expected `{x}` in:\n{e}");
    }
    assert_nothing_written(d, "out");
}

#[test]
fn bad_profiles_name_their_key_exit_2_and_write_nothing() {
    let d = tmp("motion", "bad");
    let seg = |body: &str| with_motion(&format!("[motion]\nstart = -5.0\n{body}"));
    // Braking below 0, in each way it can be given.
    refused(
        &d,
        &seg("initial_speed = 10.0\n[[motion.segments]]\nkind = \"brake\"\nrate = 2.0\nduration = 6.0\n"),
        &["motion.segments[0]: brakes below 0 m/s", "after 5 s"],
    );
    refused(
        &d,
        &seg("initial_speed = 10.0\n[[motion.segments]]\nkind = \"brake\"\nrate = 2.0\ndistance = 30.0\n"),
        &["motion.segments[0]: brakes below 0 m/s"],
    );
    // Segments that do not join.
    refused(
        &d,
        &seg("[[motion.segments]]\nkind = \"accelerate\"\nspeed = 10.0\nrate = 1.0\n[[motion.segments]]\nkind = \"dwell\"\nduration = 1.0\n"),
        &["motion.segments[1]: a dwell stands at rest, but the segment before ends at 10 m/s"],
    );
    refused(
        &d,
        &seg("[[motion.segments]]\nkind = \"accelerate\"\nspeed = 10.0\nrate = 1.0\n[[motion.segments]]\nkind = \"cruise\"\nspeed = 12.0\nduration = 1.0\n"),
        &["motion.segments[1].speed: 12 m/s, but the segment before ends at 10 m/s"],
    );
    // Missing, extra, negative fields; unknown kind, unknown key, wrong type.
    refused(
        &d,
        &seg("[[motion.segments]]\nkind = \"accelerate\"\nspeed = 10.0\n"),
        &["motion.segments[0]: an accelerate segment takes exactly two of"],
    );
    refused(
        &d,
        &seg("[[motion.segments]]\nkind = \"dwell\"\nduration = 1.0\nrate = 1.0\n"),
        &["motion.segments[0].rate: is not a field of a dwell segment"],
    );
    refused(
        &d,
        &seg("[[motion.segments]]\nkind = \"dwell\"\nduration = -1.0\n"),
        &["motion.segments[0].duration: must be a positive finite number (got -1)"],
    );
    refused(
        &d,
        &seg("[[motion.segments]]\nkind = \"coast\"\nduration = 1.0\n"),
        &["motion.segments[0].kind: `coast` is not a segment kind"],
    );
    refused(
        &d,
        &seg("[[motion.segments]]\nkind = \"dwell\"\nduraton = 1.0\n"),
        &["motion.segments[0].duraton: unknown key (did you mean `motion.segments[0].duration`?)"],
    );
    refused(
        &d,
        &seg("[[motion.segments]]\nkind = \"dwell\"\nduration = \"long\"\n"),
        &["motion.segments[0].duration"],
    );
    refused(
        &d,
        &seg("[[motion.segments]]\nduration = 1.0\n"),
        &["motion.segments[0].kind: is required"],
    );
    // A profile with the hold-ramp-cruise keys; segments and a file; initial_speed alone.
    refused(
        &d,
        &seg("speed = 20.0\nramp_time = 1.0\n[[motion.segments]]\nkind = \"dwell\"\nduration = 1.0\n"),
        &[
            "motion.speed: not with [[motion.segments]]",
            "motion.ramp_time: not with [[motion.segments]]",
        ],
    );
    std::fs::write(d.join("v.csv"), "time,speed\n0,0\n1,1\n").unwrap();
    refused(
        &d,
        &seg("file = \"v.csv\"\n[[motion.segments]]\nkind = \"dwell\"\nduration = 1.0\n"),
        &["motion.file: give the speed profile as [[motion.segments]] or as motion.file, not both"],
    );
    refused(
        &d,
        &with_motion("[motion]\nspeed = 20.0\ninitial_speed = 3.0\n"),
        &["motion.initial_speed: only with [[motion.segments]]"],
    );
    refused(
        &d,
        &with_motion("[motion]\nfile = \"v.csv\"\nspeed = 20.0\n"),
        &["motion.speed: not with motion.file"],
    );
    // Files: non-monotone time or position, negative speed, NaN, a wrong header, none at all.
    for (name, text, expected) in [
        (
            "t.csv",
            "time,speed\n0,0\n2,1\n# a comment\n1,2\n",
            "t.csv:5: column time: must increase strictly (1 after 2)",
        ),
        (
            "x.csv",
            "position,speed\n0,1\n5,1\n5,1\n",
            "x.csv:4: column position: must increase strictly (5 after 5)",
        ),
        (
            "n.csv",
            "time,speed\n0,0\n1,-1\n",
            "n.csv:3: column speed: must be a finite number >= 0 (got -1)",
        ),
        (
            "nan.csv",
            "time,speed\n0,0\n1,nan\n",
            "nan.csv:3: column speed: must be a finite number >= 0 (got NaN)",
        ),
        (
            "h.csv",
            "t,v\n0,0\n1,1\n",
            "h.csv:1: expected the header `time,speed` or `position,speed`, found `t,v`",
        ),
        (
            "z.csv",
            "position,speed\n0,0\n5,0\n",
            "z.csv:3: column speed: 0 here and on the row before",
        ),
        (
            "s.csv",
            "time,speed\n0.5,0\n1,1\n",
            "s.csv:2: column time: must be 0 (the run's start)",
        ),
    ] {
        std::fs::write(d.join(name), text).unwrap();
        refused(
            &d,
            &with_motion(&format!("[motion]\nfile = \"{name}\"\n")),
            &["motion.file: ", expected],
        );
    }
    refused(
        &d,
        &with_motion("[motion]\nfile = \"none.csv\"\n"),
        &["motion.file: ", "none.csv"],
    );
    std::fs::write(d.join("p.csv"), "position,speed\n2,0\n5,1\n").unwrap();
    refused(
        &d,
        &with_motion("[motion]\nstart = 1.0\nfile = \"p.csv\"\n"),
        &["motion.start: 1 m, but the position file", "starts at 2 m"],
    );
}

/// The value of `col` in every row.
fn column(rows: &[std::collections::HashMap<String, String>], col: &str) -> Vec<f64> {
    rows.iter().map(|r| r[col].parse().unwrap()).collect()
}

/// scenarios/odu_brake.toml runs: it stops with its centre over the middle of span 2 and stands
/// there to the end; span 2 is not crossed (no DAF), span 1 is. The same profile as a time/speed
/// file and as a position/speed file gives the same run (to round-off in the knot times).
#[test]
fn odu_brake_stops_over_mid_span_and_files_give_the_same_run() {
    let d = tmp("motion", "brake");
    let o = maglev(
        &[
            "run",
            "--scenario",
            &scenario_path("odu_brake.toml"),
            "--out",
            "seg",
            "--quiet",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s = read_json(&d.join("seg/summary.json"));
    let daf = s["dynamic_amplification"].as_array().unwrap();
    assert!(
        daf[0].as_f64().is_some() && daf[1].is_null() && daf[2].is_null(),
        "{daf:?}"
    );
    let (_, rows) = csv_rows(&d.join("seg/timeseries.csv"));
    let (x, v) = (column(&rows, "position"), column(&rows, "speed"));
    // Standing from the end of the brake (t = 0.5 + 5 + 2/3 + 4.4667 s) on.
    let stop = rows
        .iter()
        .position(|r| r["time"].parse::<f64>().unwrap() > 10.64)
        .unwrap();
    assert!(x[stop..].iter().all(|&x| x == 40.5) && v[stop..].iter().all(|&v| v == 0.0));
    assert!(x.windows(2).all(|w| w[1] >= w[0]));
    // The knots of the profile: dwell 0.5 s, 0 -> 7.5 m/s in 5 s (18.75 m), cruise 5 m
    // (2/3 s), brake over 16.75 m (2 x 16.75 / 7.5 s), dwell 8 s.
    let (t2, t3) = (5.5, 5.5 + 2.0 / 3.0);
    let t4 = t3 + 2.0 * 16.75 / 7.5;
    let by_time = format!(
        "time,speed\n0,0\n0.5,0\n{t2:?},7.5\n{t3:?},7.5\n{t4:?},0\n{:?},0\n",
        t4 + 8.0
    );
    std::fs::write(d.join("by_time.csv"), by_time).unwrap();
    // A position file cannot dwell: it starts moving at t = 0 and ends at the stop.
    std::fs::write(
        d.join("by_position.csv"),
        "position,speed\n0,0\n18.75,7.5\n23.75,7.5\n40.5,0\n",
    )
    .unwrap();
    let base = std::fs::read_to_string(scenario_path("odu_brake.toml")).unwrap();
    let motion = base.find("[motion]").unwrap();
    let run_table = base.find("[run]").unwrap();
    for (file, shift) in [("by_time.csv", 0.0), ("by_position.csv", 0.5)] {
        let text = format!(
            "{}[motion]\nfile = \"{file}\"\n{}",
            &base[..motion],
            &base[run_table..]
        );
        std::fs::write(d.join("f.toml"), text).unwrap();
        let out = file.replace(".csv", "");
        let o = maglev(&["run", "--scenario", "f.toml", "--out", &out, "--quiet"], &d);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let (_, frows) = csv_rows(&d.join(&out).join("timeseries.csv"));
        let (fx, fv) = (column(&frows, "position"), column(&frows, "speed"));
        // The same rows, the position file's shifted by the 0.5 s dwell it cannot give.
        let k = (shift / 2e-3_f64).round() as usize;
        let n = fx.len().min(x.len() - k);
        assert!(n > 4000, "{file}: {n} rows");
        for i in 0..n {
            assert!(
                (fx[i] - x[i + k]).abs() < 1e-9,
                "{file} row {i}: x {} vs {}",
                fx[i],
                x[i + k]
            );
            assert!(
                (fv[i] - v[i + k]).abs() < 1e-9,
                "{file} row {i}: v {} vs {}",
                fv[i],
                v[i + k]
            );
        }
        if shift == 0.0 {
            // The same motion: the same vehicle response, to round-off (the knot times differ
            // in the last bits, and the Newton iterations of the magnet forces carry it; 1e-10
            // m is 1.3e-8 of the gap).
            let (a, b) = (column(&frows, "gap_1"), column(&rows, "gap_1"));
            let worst = a.iter().zip(&b).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(worst < 1e-10, "{file}: gap_1 differs by {worst} m");
        }
    }
}
