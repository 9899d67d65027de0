//! `run.record`: which columns of the time series are written, by glob patterns on the column
//! names.
//!
//! A pattern matches a whole column name. `*` matches any run of characters (none too), `?`
//! one character, `[abc]` / `[a-z]` one character of the set or range, and `[N-M]` (two whole
//! numbers) a whole number from N to M: all the digits there, so `deflection_mid_[1-50]` is
//! spans 1 to 50, not `deflection_mid_500`. Any other character matches itself. The time
//! column is always written; the others in the order of the catalog, whatever the order of the
//! patterns.
//!
//! Without `run.record` every column is written, except on a route of more than
//! [`SPAN_HISTORIES`] spans (a long line, whose run is long too), where the default is
//! [`LONG_LINE_DEFAULT`]: the vehicle's motions and gaps, not the mid-span deflection histories
//! (their envelopes are in `spans.csv` and `summary.json`) nor the magnets' currents, voltages,
//! forces and surface elevations. That keeps a 1000-span line crossed by a 3-car train at
//! 100 m/s under 100 MB; `run.record = ["*"]` writes everything.

use maglev_core::model::{Channel, Quantity};

/// Routes of more spans than this write [`LONG_LINE_DEFAULT`] by default.
pub const SPAN_HISTORIES: usize = 100;

/// The default columns of a route of more than [`SPAN_HISTORIES`] spans (any car prefix
/// included).
pub const LONG_LINE_DEFAULT: [&str; 5] = ["*position", "*speed", "*gap_*", "*body_*", "*bogie_*"];

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Char(char),
    Any,
    One,
    Set(Vec<(char, char)>),
    Number(u64, u64),
}

/// A parsed `run.record` pattern.
#[derive(Debug, Clone, PartialEq)]
pub struct Pattern(Vec<Token>);

impl Pattern {
    /// Parse `text`; the reason when it is not a pattern (an unclosed or empty `[`, a reversed
    /// range).
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut out = Vec::new();
        let mut chars = text.chars().peekable();
        while let Some(c) = chars.next() {
            match c {
                '*' => out.push(Token::Any),
                '?' => out.push(Token::One),
                '[' => {
                    let mut body = String::new();
                    loop {
                        match chars.next() {
                            Some(']') => break,
                            Some(c) => body.push(c),
                            None => return Err(format!("`{text}`: `[` without its `]`")),
                        }
                    }
                    out.push(bracket(&body).map_err(|why| format!("`{text}`: [{body}] {why}"))?);
                }
                c => out.push(Token::Char(c)),
            }
        }
        if out.is_empty() {
            return Err("is empty".into());
        }
        Ok(Pattern(out))
    }

    /// Whether the pattern matches all of `name`.
    pub fn matches(&self, name: &str) -> bool {
        let name: Vec<char> = name.chars().collect();
        matches_at(&self.0, &name)
    }
}

fn bracket(body: &str) -> Result<Token, String> {
    if let Some((a, b)) = body.split_once('-') {
        let digits = |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_digit());
        if digits(a) && digits(b) {
            let (lo, hi) = (a.parse::<u64>(), b.parse::<u64>());
            let (Ok(lo), Ok(hi)) = (lo, hi) else {
                return Err("has a number too large".into());
            };
            if lo > hi {
                return Err(format!("is an empty range ({lo} > {hi})"));
            }
            return Ok(Token::Number(lo, hi));
        }
    }
    let cs: Vec<char> = body.chars().collect();
    if cs.is_empty() {
        return Err("is an empty set".into());
    }
    let mut set = Vec::new();
    let mut i = 0;
    while i < cs.len() {
        if i + 2 < cs.len() && cs[i + 1] == '-' {
            if cs[i] > cs[i + 2] {
                return Err(format!("is an empty range ({} > {})", cs[i], cs[i + 2]));
            }
            set.push((cs[i], cs[i + 2]));
            i += 3;
        } else {
            set.push((cs[i], cs[i]));
            i += 1;
        }
    }
    Ok(Token::Set(set))
}

fn matches_at(p: &[Token], s: &[char]) -> bool {
    let Some((first, rest)) = p.split_first() else {
        return s.is_empty();
    };
    match first {
        Token::Char(c) => s.first() == Some(c) && matches_at(rest, &s[1..]),
        Token::One => !s.is_empty() && matches_at(rest, &s[1..]),
        Token::Set(set) => {
            s.first()
                .is_some_and(|c| set.iter().any(|(a, b)| (a..=b).contains(&c)))
                && matches_at(rest, &s[1..])
        }
        Token::Any => (0..=s.len()).any(|k| matches_at(rest, &s[k..])),
        Token::Number(lo, hi) => {
            let n = s.iter().take_while(|c| c.is_ascii_digit()).count();
            if n == 0 {
                return false;
            }
            let text: String = s[..n].iter().collect();
            text.parse::<u64>().is_ok_and(|v| (*lo..=*hi).contains(&v)) && matches_at(rest, &s[n..])
        }
    }
}

/// The columns written: their indices into `channels`, ascending, time first. With
/// `patterns`, every column one of them matches (a pattern that matches nothing is an error:
/// its index and the reason); without, the default of the module documentation.
pub fn columns(
    patterns: Option<&[Pattern]>,
    channels: &[Channel],
    spans: usize,
) -> Result<Vec<usize>, (usize, String)> {
    let long: Vec<Pattern> = LONG_LINE_DEFAULT
        .iter()
        .map(|p| Pattern::parse(p).expect("a pattern"))
        .collect();
    let keep = |c: &Channel| -> bool {
        c.quantity == Quantity::Time
            || match patterns {
                Some(ps) => ps.iter().any(|p| p.matches(&c.name)),
                None if default_leaves_out_spans(spans) => long.iter().any(|p| p.matches(&c.name)),
                None => true,
            }
    };
    if let Some(ps) = patterns {
        if let Some(i) = ps
            .iter()
            .position(|p| !channels.iter().any(|c| p.matches(&c.name)))
        {
            let names: Vec<&str> = channels.iter().map(|c| c.name.as_str()).take(12).collect();
            let more = if channels.len() > 12 { ", ..." } else { "" };
            return Err((
                i,
                format!("matches no column (the columns are {}{more})", names.join(", ")),
            ));
        }
    }
    Ok((0..channels.len()).filter(|&i| keep(&channels[i])).collect())
}

/// Whether the default of a route of `spans` spans is [`LONG_LINE_DEFAULT`].
pub fn default_leaves_out_spans(spans: usize) -> bool {
    spans > SPAN_HISTORIES
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(p: &str, s: &str) -> bool {
        Pattern::parse(p).unwrap().matches(s)
    }

    #[test]
    fn patterns_match_whole_names() {
        assert!(m("gap_*", "gap_1") && m("gap_*", "gap_") && !m("gap_*", "xgap_1"));
        assert!(m("*", "time") && m("body_*", "body_accel") && !m("body", "body_accel"));
        assert!(m("gap_?", "gap_3") && !m("gap_?", "gap_13"));
        assert!(m("bogie_[1-3]_heave", "bogie_2_heave") && !m("bogie_[1-3]_heave", "bogie_4_heave"));
        assert!(m("car_[ab]*", "car_b1") && !m("car_[ab]*", "car_c1"));
        assert!(m("[a-c]ar_1_*", "car_1_gap_2"));
    }

    /// A number range takes all the digits at its place: `[1-50]` is 1..50, not 500.
    #[test]
    fn number_ranges_take_whole_numbers() {
        let p = "deflection_mid_[1-50]";
        for k in 1..=50 {
            assert!(m(p, &format!("deflection_mid_{k}")), "{k}");
        }
        for k in [0, 51, 500, 123] {
            assert!(!m(p, &format!("deflection_mid_{k}")), "{k}");
        }
        assert!(m("car_[1-3]_gap_[10-12]", "car_2_gap_11") && !m("car_[1-3]_gap_[10-12]", "car_2_gap_1"));
        assert!(m("deflection_mid_[5-5]", "deflection_mid_5"));
    }

    #[test]
    fn bad_patterns_say_why() {
        for (p, why) in [
            ("gap_[1-", "without its"),
            ("gap_[]", "empty set"),
            ("gap_[9-2]", "empty range"),
            ("", "empty"),
        ] {
            let e = Pattern::parse(p).unwrap_err();
            assert!(e.contains(why), "{p}: {e}");
        }
    }

    fn chans(spans: usize) -> Vec<Channel> {
        let mut c = vec![
            Channel::new(Quantity::Time, 0),
            Channel::new(Quantity::Position, 0),
        ];
        c.extend((0..spans).map(|i| Channel::new(Quantity::MidspanDeflection, i)));
        c.extend((0..4).map(|i| Channel::new(Quantity::Gap, i)));
        c
    }

    #[test]
    fn selection_keeps_time_and_catalog_order() {
        let c = chans(3);
        let ps = [
            Pattern::parse("gap_[2-3]").unwrap(),
            Pattern::parse("deflection_mid_1").unwrap(),
        ];
        let cols = columns(Some(&ps), &c, 3).unwrap();
        let names: Vec<&str> = cols.iter().map(|&i| c[i].name.as_str()).collect();
        assert_eq!(names, ["time", "deflection_mid_1", "gap_2", "gap_3"]);
        let e = columns(Some(&[ps[0].clone(), Pattern::parse("car_*").unwrap()]), &c, 3).unwrap_err();
        assert_eq!(e.0, 1);
        assert_eq!(columns(None, &c, 3).unwrap().len(), c.len());
    }

    /// Default: everything up to SPAN_HISTORIES spans; beyond, no per-span histories.
    #[test]
    fn default_leaves_out_many_span_histories() {
        let c = chans(SPAN_HISTORIES);
        assert_eq!(columns(None, &c, SPAN_HISTORIES).unwrap().len(), c.len());
        let c = chans(SPAN_HISTORIES + 1);
        let kept = columns(None, &c, SPAN_HISTORIES + 1).unwrap();
        assert_eq!(kept.len(), 2 + 4);
        let mut c = c;
        c.push(Channel::new(Quantity::Current, 0));
        c.push(Channel::new(Quantity::BodyAccel, 0));
        let kept = columns(None, &c, SPAN_HISTORIES + 1).unwrap();
        let names: Vec<&str> = kept.iter().map(|&i| c[i].name.as_str()).collect();
        assert_eq!(
            names,
            [
                "time",
                "position",
                "gap_1",
                "gap_2",
                "gap_3",
                "gap_4",
                "body_accel"
            ]
        );
        assert!(kept.iter().all(|&i| c[i].quantity != Quantity::MidspanDeflection));
        let all = columns(Some(&[Pattern::parse("*").unwrap()]), &c, SPAN_HISTORIES + 1).unwrap();
        assert_eq!(all.len(), c.len());
    }
}
