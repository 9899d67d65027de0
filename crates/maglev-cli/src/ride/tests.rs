//! Unit tests of the ride command's files and records.

use super::record::*;
use super::settings::*;
use maglev_core::model::Quantity;
use maglev_core::simulation::Record;

#[test]
fn criterion_file_names_and_lines() {
    let c = parse_criterion(
        "# name: Test curve\nfrequency_hz,limit_g2_per_hz\n1,1e-4\n10,1e-3\n",
        "c.csv",
        "c",
    )
    .unwrap();
    assert_eq!(c.curve.name(), "Test curve");
    assert_eq!(c.curve.vertices(), &[(1.0, 1e-4), (10.0, 1e-3)]);
    let c = parse_criterion("frequency_hz,limit_g2_per_hz\n1,1\n2,1\n", "c.csv", "stem").unwrap();
    assert_eq!(c.curve.name(), "stem");

    let e = |t: &str| parse_criterion(t, "c.csv", "c").unwrap_err().to_string();
    let h = "frequency_hz,limit_g2_per_hz\n";
    assert!(e(&format!("{h}1,1\n# x\n0.5,1\n")).starts_with("c.csv:4: column frequency_hz:"));
    assert!(e(&format!("{h}1,1\n2,-1\n")).starts_with("c.csv:3: column limit_g2_per_hz:"));
    assert!(e(&format!("{h}-1,1\n2,1\n")).starts_with("c.csv:2: column frequency_hz:"));
    assert!(e(&format!("{h}1,x\n")).starts_with("c.csv:2: column limit_g2_per_hz: `x` is not a number"));
    assert!(e("f,g\n").starts_with("c.csv:1: expected the header"));
    assert!(e(&format!("{h}1,1\n")).contains("at least 2"));
    assert!(e("").contains("empty criterion file"));
}

#[test]
fn uneven_and_decreasing_times_name_the_sample() {
    assert_eq!(sample_rate_from_times(&[0.0, 0.5, 1.0]), Ok(2.0));
    let (i, why) = sample_rate_from_times(&[0.0, 0.1, 0.1, 0.3]).unwrap_err();
    assert_eq!(i, 2);
    assert!(why.contains("not after"), "{why}");
    let (i, why) = sample_rate_from_times(&[0.0, 0.1, 0.25, 0.3]).unwrap_err();
    assert_eq!(i, 2);
    assert!(why.contains("not evenly spaced"), "{why}");
    // One long step at the end shifts the mean step (0.125 s) away from every other step;
    // the median (0.1 s) does not move, so the long step itself is named.
    let (i, why) = sample_rate_from_times(&[0.0, 0.1, 0.2, 0.3, 0.5]).unwrap_err();
    assert_eq!(i, 4, "{why}");
    assert!(
        why.contains("step 0.2 s differs from the median step 0.1 s"),
        "{why}"
    );
    // Steps within 0.1 % of the median pass; the rate is 1 / mean step.
    let fs = sample_rate_from_times(&[0.0, 0.1, 0.20005, 0.3]).unwrap();
    assert!((fs - 10.0).abs() < 1e-12, "{fs}");
}

/// Line numbers kept only at breaks give every row's line.
#[test]
fn row_lines_across_breaks() {
    let mut l = RowLines::default();
    let lines = [2, 3, 5, 6, 7, 10, 11];
    for line in lines {
        l.push(line);
    }
    assert_eq!(l.breaks.len(), 3);
    for (row, line) in lines.iter().enumerate() {
        assert_eq!(l.line(row), *line);
    }
}

/// More rows than the limit: an error naming the first row beyond it; at the limit, fine.
#[test]
fn row_limit_is_enforced() {
    let text = "a\n1\n2\n3\n";
    let s = read_signal_from(text.as_bytes(), "r.csv", "a", Some(10.0), 3).unwrap();
    assert_eq!(s.values, vec![1.0, 2.0, 3.0]);
    let e = read_signal_from(text.as_bytes(), "r.csv", "a", Some(10.0), 2)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("r.csv:4: more than 2 rows, the limit of maglev ride"),
        "{e}"
    );
}

/// A long unparsable field is quoted only in part.
#[test]
fn long_fields_are_shortened_in_messages() {
    let text = format!("a\n1\n{}\n", "x".repeat(5000));
    let e = read_signal_from(text.as_bytes(), "r.csv", "a", Some(10.0), 10)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        format!(
            "r.csv:3: column a (column 1): `{}...` is not a number",
            "x".repeat(40)
        )
    );
}

#[test]
fn failed_run_extra_row_is_dropped() {
    use maglev_core::model::Channel;
    let rec = Record {
        channels: vec![
            Channel::new(Quantity::Time, 0),
            Channel::new(Quantity::BodyAccel, 0),
        ],
        data: vec![0.0, 1.0, 0.01, 2.0, 0.02, 3.0, 0.025, 4.0],
    };
    let s = run_signal(&rec).unwrap().unwrap();
    assert_eq!(s.values, vec![1.0, 2.0, 3.0]);
    assert!((s.fs - 100.0).abs() < 1e-9);
    let rec = Record {
        channels: vec![Channel::new(Quantity::Time, 0)],
        data: vec![0.0],
    };
    assert!(run_signal(&rec).is_none());
}
