//! The motion keys to the library's [`Motion`]: the hold-ramp-cruise profile
//! (`motion.speed`, `motion.hold_time`, `motion.ramp_time`), or a piecewise profile given as
//! `[[motion.segments]]` (with `motion.initial_speed`) or as `motion.file`. Which keys go
//! together and the file are checked here; the segments and the table by the library
//! ([`Piecewise`]), whose problems keep their keys.

use super::super::raw::{RawMotion, RawSegment};
use super::super::table_file::read_table;
use super::Validator;
use maglev_core::motion::{Motion, Piecewise, Segment, SegmentKind, SpeedProfile};
use std::path::Path;

/// Headers of a speed profile file: speed against time, or against position (SI units).
pub(super) const MOTION_COLUMNS: &[&[&str]] = &[&["time", "speed"], &["position", "speed"]];

/// The keys of the hold-ramp-cruise profile, which a piecewise profile replaces.
const CRUISE_KEYS: [&str; 3] = ["motion.speed", "motion.hold_time", "motion.ramp_time"];

/// A vehicle at rest at `start` (at 0 if `start` is not finite): what stands in for a motion
/// with problems, so that no other check fails because of it.
fn at_rest(start: f64) -> Motion {
    Motion::from(SpeedProfile {
        start: if start.is_finite() { start } else { 0.0 },
        speed: 0.0,
        hold_time: 0.0,
        ramp_time: 0.0,
    })
}

impl Validator {
    /// The motion of `m`; a file is found relative to `base`. With problems, a vehicle at rest
    /// at the start stands in (so that no other check fails because of it).
    pub(super) fn motion(&mut self, mut m: RawMotion, base: &Path) -> Motion {
        // No segments at all is no segmented profile (`--set 'motion.segments=[]'` removes
        // a file's).
        if m.segments.as_ref().is_some_and(|s| s.is_empty()) {
            m.segments = None;
        }
        let piecewise = match (&m.segments, &m.file) {
            (None, None) => None,
            (Some(_), None) => Some("[[motion.segments]]"),
            (_, Some(_)) => Some("motion.file"),
        };
        let Some(form) = piecewise else {
            if m.initial_speed.is_some() {
                self.bad(
                    "motion.initial_speed",
                    "only with [[motion.segments]]: the hold-ramp-cruise profile starts at rest",
                );
            }
            return SpeedProfile {
                start: self.or_default("motion.start", m.start),
                speed: self.required("motion.speed", m.speed),
                hold_time: self.or_default("motion.hold_time", m.hold_time),
                ramp_time: self.or_default("motion.ramp_time", m.ramp_time),
            }
            .into();
        };
        // A piecewise profile gives its own speeds: the cruise keys would be ignored.
        for (key, v) in CRUISE_KEYS.iter().zip([m.speed, m.hold_time, m.ramp_time]) {
            if v.is_some() {
                self.bad(
                    *key,
                    format!("not with {form}, which gives the speed profile: remove {key} (motion.speed, hold_time and ramp_time make the hold-ramp-cruise profile)"),
                );
            }
        }
        if let (Some(_), Some(_)) = (&m.segments, &m.file) {
            self.bad(
                "motion.file",
                "give the speed profile as [[motion.segments]] or as motion.file, not both",
            );
            return at_rest(m.start.unwrap_or(0.0));
        }
        if let Some(segments) = m.segments {
            return self.segments(m.start, m.initial_speed, segments);
        }
        if m.initial_speed.is_some() {
            self.bad(
                "motion.initial_speed",
                "not with motion.file: the file's first row gives the speed at the start",
            );
        }
        let file = m.file.expect("a file");
        self.motion_file(&file, m.start, base)
            .unwrap_or_else(|| at_rest(m.start.unwrap_or(0.0)))
    }

    /// `[[motion.segments]]` from `start` at `initial_speed`.
    fn segments(&mut self, start: Option<f64>, initial_speed: Option<f64>, raw: Vec<RawSegment>) -> Motion {
        let start = self.or_default("motion.start", start);
        let v0 = initial_speed.unwrap_or_else(|| {
            self.used_default("motion.initial_speed", "0");
            0.0
        });
        let before = self.problems.len();
        let mut segments = Vec::with_capacity(raw.len());
        for (i, s) in raw.into_iter().enumerate() {
            let key = format!("motion.segments[{i}].kind");
            let kind = match s.kind.as_deref() {
                None => {
                    self.bad(key, "is required: \"accelerate\", \"cruise\", \"brake\" or \"dwell\"");
                    None
                }
                Some(w) => SegmentKind::from_name(w).or_else(|| {
                    self.bad(
                        key,
                        format!("`{w}` is not a segment kind; choose \"accelerate\", \"cruise\", \"brake\" or \"dwell\""),
                    );
                    None
                }),
            };
            segments.extend(kind.map(|kind| Segment {
                kind,
                speed: s.speed,
                rate: s.rate,
                duration: s.duration,
                distance: s.distance,
            }));
        }
        if self.problems.len() > before {
            // A segment of unknown kind would shift the others' speeds: check no further.
            return at_rest(start);
        }
        match Piecewise::from_segments(start, v0, &segments) {
            Ok(p) => p.into(),
            Err(problems) => {
                for p in problems {
                    self.bad(p.key, p.reason);
                }
                at_rest(start)
            }
        }
    }

    /// `motion.file`: speed against time (from `motion.start`) or against position (which
    /// gives the start: `motion.start`, if given, must be the first position).
    fn motion_file(&mut self, file: &str, start: Option<f64>, base: &Path) -> Option<Motion> {
        let key = "motion.file";
        let mut t = match read_table(&base.join(file), "speed profile file", MOTION_COLUMNS) {
            Ok(t) => t,
            Err(e) => {
                self.bad(key, format!("{e:#}"));
                return None;
            }
        };
        let (x, v) = (t.take(0), t.take(1));
        if t.columns[0] == "time" {
            let start = self.or_default("motion.start", start);
            return Piecewise::from_time_table(start, &x, &v)
                .map_err(|e| self.bad(key, t.message(&e)))
                .ok()
                .map(Motion::from);
        }
        let p = Piecewise::from_position_table(&x, &v)
            .map_err(|e| self.bad(key, t.message(&e)))
            .ok()?;
        if let Some(s) = start.filter(|s| *s != p.start()) {
            self.bad(
                "motion.start",
                format!(
                    "{s} m, but the position file {} starts at {} m: leave motion.start out (the file's first position is the start)",
                    t.file,
                    p.start()
                ),
            );
            return None;
        }
        Some(p.into())
    }
}
