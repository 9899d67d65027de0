//! Longitudinal motion of the vehicle's reference point ([`Motion`]): the hold-ramp-cruise
//! profile ([`SpeedProfile`]), or a piecewise-linear speed ([`Piecewise`]) made of segments
//! (accelerate, cruise, brake, dwell: [`Segment`]) or of a time/speed or position/speed table.
//!
//! The speed is never negative, so the position never decreases; after its last segment or row
//! a piecewise profile keeps its last speed (it stands if that is 0).

use crate::problem::{Checker, Problem, TableError};

/// Speed profile: at rest at `start` for `hold_time`, then speed ramps linearly from 0 to
/// `speed` over `ramp_time`, then constant `speed`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedProfile {
    /// Position of the reference point at t = 0 (m); 0 is the start of the first span.
    pub start: f64,
    /// Cruise speed (m/s).
    pub speed: f64,
    /// Time at rest before the ramp (s).
    pub hold_time: f64,
    /// Duration of the linear ramp to cruise speed (s); 0 means the speed is reached at once.
    pub ramp_time: f64,
}

impl SpeedProfile {
    /// Check the profile, adding each problem to `c`.
    pub fn validate(&self, c: &mut crate::problem::Checker) {
        c.finite("motion.start", self.start);
        c.non_negative("motion.speed", self.speed);
        c.non_negative("motion.hold_time", self.hold_time);
        c.non_negative("motion.ramp_time", self.ramp_time);
    }

    /// Position of the reference point at time `t` (m).
    pub fn position(&self, t: f64) -> f64 {
        let t1 = t - self.hold_time;
        if t1 <= 0.0 {
            return self.start;
        }
        if t1 < self.ramp_time {
            return self.start + 0.5 * self.speed / self.ramp_time * t1 * t1;
        }
        self.start + self.speed * (t1 - 0.5 * self.ramp_time)
    }

    /// Speed at time `t` (m/s).
    pub fn speed_at(&self, t: f64) -> f64 {
        let t1 = t - self.hold_time;
        if t1 <= 0.0 {
            0.0
        } else if t1 < self.ramp_time {
            self.speed * t1 / self.ramp_time
        } else {
            self.speed
        }
    }

    /// Acceleration of the reference point at time `t` (m/s^2): `speed / ramp_time` on the ramp
    /// (from its start, exclusive of its end), else 0.
    pub fn acceleration_at(&self, t: f64) -> f64 {
        let t1 = t - self.hold_time;
        if t1 > 0.0 && t1 < self.ramp_time {
            self.speed / self.ramp_time
        } else {
            0.0
        }
    }

    /// Time at which the reference point reaches `x` (s), or `None` if it never does.
    pub fn time_at(&self, x: f64) -> Option<f64> {
        let d = x - self.start;
        if d <= 0.0 {
            return Some(0.0).filter(|_| d == 0.0);
        }
        if self.speed <= 0.0 {
            return None;
        }
        let ramp_dist = 0.5 * self.speed * self.ramp_time;
        if d < ramp_dist {
            Some(self.hold_time + (2.0 * d * self.ramp_time / self.speed).sqrt())
        } else {
            Some(self.hold_time + self.ramp_time + (d - ramp_dist) / self.speed)
        }
    }
}

/// The motion of the vehicle's reference point.
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// At rest, a linear ramp, then cruise (`motion.speed`, `motion.hold_time`,
    /// `motion.ramp_time`).
    HoldRampCruise(SpeedProfile),
    /// A piecewise-linear speed (`motion.segments` or `motion.file`).
    Piecewise(Piecewise),
}

impl From<SpeedProfile> for Motion {
    fn from(p: SpeedProfile) -> Self {
        Motion::HoldRampCruise(p)
    }
}

impl From<Piecewise> for Motion {
    fn from(p: Piecewise) -> Self {
        Motion::Piecewise(p)
    }
}

impl Motion {
    /// Check the motion, adding each problem to `c` (a [`Piecewise`] is checked when made).
    pub fn validate(&self, c: &mut Checker) {
        match self {
            Motion::HoldRampCruise(p) => p.validate(c),
            Motion::Piecewise(p) => c.finite("motion.start", p.start()),
        }
    }

    /// Position of the reference point at t = 0 (m).
    pub fn start(&self) -> f64 {
        match self {
            Motion::HoldRampCruise(p) => p.start,
            Motion::Piecewise(p) => p.start(),
        }
    }

    /// Position of the reference point at time `t` (m).
    #[inline]
    pub fn position(&self, t: f64) -> f64 {
        match self {
            Motion::HoldRampCruise(p) => p.position(t),
            Motion::Piecewise(p) => p.position(t),
        }
    }

    /// Speed at time `t` (m/s), never negative.
    #[inline]
    pub fn speed_at(&self, t: f64) -> f64 {
        match self {
            Motion::HoldRampCruise(p) => p.speed_at(t),
            Motion::Piecewise(p) => p.speed_at(t),
        }
    }

    /// Acceleration of the reference point at time `t` (m/s^2): exact, the value after `t`
    /// where the speed has a kink there.
    pub fn acceleration_at(&self, t: f64) -> f64 {
        match self {
            Motion::HoldRampCruise(p) => p.acceleration_at(t),
            Motion::Piecewise(p) => p.acceleration_at(t),
        }
    }

    /// The first time at which the reference point reaches `x` (s), or `None` if it never does
    /// (`x` behind the start, or beyond where the vehicle comes to rest for good).
    pub fn time_at(&self, x: f64) -> Option<f64> {
        match self {
            Motion::HoldRampCruise(p) => p.time_at(x),
            Motion::Piecewise(p) => p.time_at(x),
        }
    }

    /// The speed kept for ever after the profile's end (m/s): `motion.speed`, or a piecewise
    /// profile's last speed.
    pub fn final_speed(&self) -> f64 {
        match self {
            Motion::HoldRampCruise(p) => p.speed,
            Motion::Piecewise(p) => p.final_speed(),
        }
    }

    /// The largest speed of the profile (m/s).
    pub fn max_speed(&self) -> f64 {
        match self {
            Motion::HoldRampCruise(p) => p.speed,
            Motion::Piecewise(p) => p.max_speed(),
        }
    }

    /// The time from which the vehicle stands for good (s), for a piecewise profile that ends
    /// at rest; `None` otherwise (a hold-ramp-cruise profile at `motion.speed = 0` included).
    pub fn rest_time(&self) -> Option<f64> {
        match self {
            Motion::HoldRampCruise(_) => None,
            Motion::Piecewise(p) => (p.final_speed() == 0.0).then(|| p.end_time()),
        }
    }
}

/// A stretch of a [`Piecewise`] profile at constant acceleration, from its start until the
/// next piece's (the last piece lasts for ever, at acceleration 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    /// Start time (s).
    pub time: f64,
    /// Position of the reference point at the start (m).
    pub position: f64,
    /// Speed at the start (m/s), >= 0.
    pub speed: f64,
    /// Constant acceleration (m/s^2).
    pub acceleration: f64,
}

impl Piece {
    /// Position (m) at `tau` (s) after the piece's start: the exact integral of the speed.
    #[inline]
    fn position_after(&self, tau: f64) -> f64 {
        self.position + (self.speed + 0.5 * self.acceleration * tau) * tau
    }

    /// Speed (m/s) at `tau` (s) after the piece's start (round-off below 0 at the end of a
    /// brake to rest is 0).
    #[inline]
    fn speed_after(&self, tau: f64) -> f64 {
        (self.speed + self.acceleration * tau).max(0.0)
    }
}

/// A speed that is piecewise linear in time (constant acceleration on each piece), continuous,
/// never negative, from t = 0; the last speed is kept after the last piece. Position is the
/// exact integral of the speed on each piece. Made from segments ([`Piecewise::from_segments`])
/// or tables ([`Piecewise::from_time_table`], [`Piecewise::from_position_table`]), which check
/// everything: a `Piecewise` is valid by construction.
#[derive(Debug, Clone, PartialEq)]
pub struct Piecewise {
    /// Pieces in time order, the first at t = 0; the last has acceleration 0 and lasts for ever.
    pieces: Vec<Piece>,
}

/// What a segment of `motion.segments` does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SegmentKind {
    /// Speed up at a constant rate.
    Accelerate,
    /// Keep the speed.
    Cruise,
    /// Slow down at a constant rate (to rest at most).
    Brake,
    /// Stand at rest.
    Dwell,
}

impl SegmentKind {
    /// The word with its article (`"an accelerate"`), for messages.
    fn with_article(self) -> &'static str {
        match self {
            SegmentKind::Accelerate => "an accelerate",
            SegmentKind::Cruise => "a cruise",
            SegmentKind::Brake => "a brake",
            SegmentKind::Dwell => "a dwell",
        }
    }

    /// The word of the scenario file (`"accelerate"`, ...).
    pub fn name(self) -> &'static str {
        match self {
            SegmentKind::Accelerate => "accelerate",
            SegmentKind::Cruise => "cruise",
            SegmentKind::Brake => "brake",
            SegmentKind::Dwell => "dwell",
        }
    }

    /// The kind named `word`, if any.
    pub fn from_name(word: &str) -> Option<Self> {
        [
            SegmentKind::Accelerate,
            SegmentKind::Cruise,
            SegmentKind::Brake,
            SegmentKind::Dwell,
        ]
        .into_iter()
        .find(|k| k.name() == word)
    }
}

/// One entry of `motion.segments`, as given: the fields it needs depend on its kind (see
/// [`Piecewise::from_segments`]); each segment starts at the speed the one before ends with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// What it does.
    pub kind: SegmentKind,
    /// Speed at the segment's end (m/s); for a cruise, the speed kept (it must be the speed
    /// the segment starts with).
    pub speed: Option<f64>,
    /// Magnitude of the acceleration or deceleration (m/s^2), > 0.
    pub rate: Option<f64>,
    /// Duration (s), > 0.
    pub duration: Option<f64>,
    /// Distance travelled (m), > 0.
    pub distance: Option<f64>,
}

/// Round-off allowed between a cruise's stated speed and the speed it starts with (relative).
const JOIN_TOLERANCE: f64 = 1e-9;

impl Piecewise {
    /// A profile from `pieces` that is already consistent, closed by a last piece holding the
    /// last speed.
    fn close(mut pieces: Vec<Piece>, end: (f64, f64, f64)) -> Self {
        let (time, position, speed) = end;
        pieces.push(Piece {
            time,
            position,
            speed,
            acceleration: 0.0,
        });
        Self { pieces }
    }

    /// The profile of `segments` from `start` (m) at `initial_speed` (m/s) at t = 0. Problems
    /// name `motion.initial_speed` or `motion.segments[i].FIELD`.
    ///
    /// - `accelerate` and `brake`: exactly two of `speed` (at the end), `rate`, `duration`,
    ///   `distance`; the speed goes up (accelerate) or down (brake, to 0 at the lowest).
    /// - `cruise`: `duration` or `distance` (one), and optionally `speed`, which must be the
    ///   speed it starts with; not at rest (that is a dwell).
    /// - `dwell`: `duration` only, at rest (the segment before ends at 0 m/s).
    pub fn from_segments(start: f64, initial_speed: f64, segments: &[Segment]) -> Result<Self, Vec<Problem>> {
        let mut c = Checker::default();
        c.finite("motion.start", start);
        c.non_negative("motion.initial_speed", initial_speed);
        if segments.is_empty() {
            c.push("motion.segments", "needs at least one segment");
        }
        if !c.problems.is_empty() {
            return Err(c.problems);
        }
        let mut pieces = Vec::with_capacity(segments.len() + 1);
        let (mut t, mut x, mut v) = (0.0, start, initial_speed);
        for (i, s) in segments.iter().enumerate() {
            let before = c.problems.len();
            let Some((duration, end_speed, distance)) = segment_extent(i, s, v, &mut c) else {
                continue;
            };
            // Only a valid segment moves the profile on (its successors are checked from
            // where it ends).
            if c.problems.len() > before {
                continue;
            }
            let key = format!("motion.segments[{i}]");
            let (t1, x1) = (t + duration, x + distance);
            if !(t1.is_finite() && x1.is_finite() && end_speed.is_finite()) {
                c.push(key, "gives a time, position or speed that is not finite");
                continue;
            }
            pieces.push(Piece {
                time: t,
                position: x,
                speed: v,
                acceleration: (end_speed - v) / duration,
            });
            (t, x, v) = (t1, x1, end_speed);
        }
        if !c.problems.is_empty() {
            return Err(c.problems);
        }
        Ok(Self::close(pieces, (t, x, v)))
    }

    /// The profile of a table of `time` (s, from 0, strictly increasing) and `speed` (m/s,
    /// >= 0), linear in time between rows, from `start` (m).
    pub fn from_time_table(start: f64, time: &[f64], speed: &[f64]) -> Result<Self, TableError> {
        check_columns(("time", time), speed)?;
        if time[0] != 0.0 {
            return Err(row_error(
                0,
                "time",
                format!("must be 0 (the run's start), got {}", time[0]),
            ));
        }
        let mut pieces = Vec::with_capacity(time.len());
        let mut x = start;
        for r in 1..time.len() {
            let dt = time[r] - time[r - 1];
            pieces.push(Piece {
                time: time[r - 1],
                position: x,
                speed: speed[r - 1],
                acceleration: (speed[r] - speed[r - 1]) / dt,
            });
            x += 0.5 * (speed[r - 1] + speed[r]) * dt;
        }
        let last = time.len() - 1;
        Ok(Self::close(pieces, (time[last], x, speed[last])))
    }

    /// The profile of a table of `position` (m, strictly increasing; the first is the start)
    /// and `speed` (m/s, >= 0), at constant acceleration between rows (the speed linear in time,
    /// its square linear in position), so that the time between rows, the integral of dx / v,
    /// is `2 dx / (v0 + v1)`: finite where one of the two speeds is 0 (a start from rest, a
    /// stop), impossible where both are (no distance is covered at rest: an error).
    pub fn from_position_table(position: &[f64], speed: &[f64]) -> Result<Self, TableError> {
        check_columns(("position", position), speed)?;
        let mut pieces = Vec::with_capacity(position.len());
        let mut t = 0.0;
        for r in 1..position.len() {
            let dx = position[r] - position[r - 1];
            let sum = speed[r - 1] + speed[r];
            if sum == 0.0 {
                return Err(row_error(
                    r,
                    "speed",
                    format!(
                        "0 here and on the row before: no distance is covered at rest (from {} to {} m)",
                        position[r - 1],
                        position[r]
                    ),
                ));
            }
            let dt = 2.0 * dx / sum;
            if !(dt.is_finite() && t + dt > t) {
                return Err(row_error(
                    r,
                    "speed",
                    format!("gives a time step of {dt} s from the row before"),
                ));
            }
            pieces.push(Piece {
                time: t,
                position: position[r - 1],
                speed: speed[r - 1],
                acceleration: (speed[r] - speed[r - 1]) / dt,
            });
            t += dt;
        }
        let last = position.len() - 1;
        Ok(Self::close(pieces, (t, position[last], speed[last])))
    }

    /// The pieces in time order; the last has acceleration 0 and lasts for ever.
    pub fn pieces(&self) -> &[Piece] {
        &self.pieces
    }

    /// Position at t = 0 (m).
    pub fn start(&self) -> f64 {
        self.pieces[0].position
    }

    /// The time the last segment or row ends (s); the last speed is kept from then on.
    pub fn end_time(&self) -> f64 {
        self.last().time
    }

    /// The speed kept after [`Piecewise::end_time`] (m/s).
    pub fn final_speed(&self) -> f64 {
        self.last().speed
    }

    /// The largest speed (m/s): at a piece's start or at the end.
    pub fn max_speed(&self) -> f64 {
        self.pieces.iter().map(|p| p.speed).fold(0.0, f64::max)
    }

    fn last(&self) -> &Piece {
        self.pieces.last().expect("a profile has a piece")
    }

    /// The piece in force at time `t` (s): the last that starts at or before it (the first
    /// for `t` < 0).
    #[inline]
    fn piece_at(&self, t: f64) -> &Piece {
        let i = self.pieces.partition_point(|p| p.time <= t);
        &self.pieces[i.saturating_sub(1)]
    }

    /// Position of the reference point at time `t` (m); the start before t = 0.
    #[inline]
    pub fn position(&self, t: f64) -> f64 {
        let p = self.piece_at(t);
        p.position_after((t - p.time).max(0.0))
    }

    /// Speed at time `t` (m/s).
    #[inline]
    pub fn speed_at(&self, t: f64) -> f64 {
        let p = self.piece_at(t);
        p.speed_after((t - p.time).max(0.0))
    }

    /// Acceleration at time `t` (m/s^2), the piece's after a kink at `t`.
    pub fn acceleration_at(&self, t: f64) -> f64 {
        self.piece_at(t).acceleration
    }

    /// The first time the reference point reaches `x` (s), or `None` if it never does.
    pub fn time_at(&self, x: f64) -> Option<f64> {
        if x.is_nan() {
            return None;
        }
        // The first piece that starts at or beyond x.
        let j = self.pieces.partition_point(|p| p.position < x);
        if let Some(p) = self.pieces.get(j).filter(|p| p.position == x) {
            return Some(p.time);
        }
        // x is behind the start, or inside piece j - 1 (which starts before it).
        let p = self.pieces.get(j.checked_sub(1)?)?;
        let d = x - p.position;
        if j == self.pieces.len() {
            // Beyond the last piece's start: reached only if the last speed carries it on.
            return (p.speed > 0.0)
                .then(|| p.time + d / p.speed)
                .filter(|t| t.is_finite());
        }
        // p.position + v tau + a tau^2 / 2 = x, the smaller root, written without cancellation.
        let disc = (p.speed * p.speed + 2.0 * p.acceleration * d).max(0.0);
        let tau = 2.0 * d / (p.speed + disc.sqrt());
        let span = self.pieces[j].time - p.time;
        Some(p.time + tau.clamp(0.0, span))
    }
}

/// Duration (s), end speed (m/s) and distance (m) of segment `i` starting at speed `v`; the
/// problems with it added to `c`, and `None` when it cannot be placed.
fn segment_extent(i: usize, s: &Segment, v: f64, c: &mut Checker) -> Option<(f64, f64, f64)> {
    let key = |f: &str| format!("motion.segments[{i}].{f}");
    let kind = s.kind.with_article();
    let fields = [
        ("speed", s.speed),
        ("rate", s.rate),
        ("duration", s.duration),
        ("distance", s.distance),
    ];
    let mut ok = true;
    for (f, value) in fields {
        let Some(x) = value else { continue };
        let good = if f == "speed" {
            x.is_finite() && x >= 0.0
        } else {
            x.is_finite() && x > 0.0
        };
        if !good {
            let what = if f == "speed" {
                "a finite number >= 0"
            } else {
                "a positive finite number"
            };
            c.push(key(f), format!("must be {what} (got {x})"));
            ok = false;
        }
    }
    let given: Vec<&str> = fields
        .iter()
        .filter(|(_, x)| x.is_some())
        .map(|(f, _)| *f)
        .collect();
    let allowed: &[&str] = match s.kind {
        SegmentKind::Accelerate | SegmentKind::Brake => &["speed", "rate", "duration", "distance"],
        SegmentKind::Cruise => &["speed", "duration", "distance"],
        SegmentKind::Dwell => &["duration"],
    };
    for f in given.iter().filter(|f| !allowed.contains(f)) {
        c.push(
            key(f),
            format!(
                "is not a field of {kind} segment (it takes {})",
                allowed.join(", ")
            ),
        );
        ok = false;
    }
    let seg = format!("motion.segments[{i}]");
    let joins = format!("the segment before ends at {v} m/s");
    match s.kind {
        SegmentKind::Accelerate | SegmentKind::Brake => {
            let up = s.kind == SegmentKind::Accelerate;
            if given.len() != 2 {
                c.push(
                    seg,
                    format!(
                        "{kind} segment takes exactly two of speed (at its end), rate, duration, distance (got {})",
                        if given.is_empty() { "none".to_string() } else { given.join(", ") }
                    ),
                );
                return None;
            }
            if !ok {
                return None;
            }
            ramp(i, s, v, up, c)
        }
        SegmentKind::Cruise => {
            if let Some(w) = s.speed.filter(|w| (w - v).abs() > JOIN_TOLERANCE * v.max(*w)) {
                c.push(
                    key("speed"),
                    format!("{w} m/s, but {joins}: segments join (accelerate or brake to {w} m/s first)"),
                );
                ok = false;
            }
            if v == 0.0 {
                c.push(
                    seg,
                    format!("a cruise at 0 m/s ({joins}): use a dwell to stand at rest"),
                );
                return None;
            }
            match (s.duration, s.distance) {
                (Some(_), Some(_)) | (None, None) => {
                    c.push(seg, "a cruise segment takes one of duration, distance");
                    None
                }
                _ if !ok => None,
                (Some(d), None) => Some((d, v, v * d)),
                (None, Some(l)) => Some((l / v, v, l)),
            }
        }
        SegmentKind::Dwell => {
            let Some(d) = s.duration else {
                c.push(key("duration"), "is required for a dwell");
                return None;
            };
            if v != 0.0 {
                c.push(
                    seg,
                    format!("a dwell stands at rest, but {joins}: brake to 0 first"),
                );
                return None;
            }
            ok.then_some((d, 0.0, 0.0))
        }
    }
}

/// Duration, end speed and distance of an accelerate (`up`) or brake segment `i` from speed
/// `v`, from the two fields it gives (all valid numbers).
fn ramp(i: usize, s: &Segment, v: f64, up: bool, c: &mut Checker) -> Option<(f64, f64, f64)> {
    let seg = format!("motion.segments[{i}]");
    let kind = s.kind.with_article();
    let sign = if up { 1.0 } else { -1.0 };
    let below_zero = |c: &mut Checker, what: String| {
        c.push(
            seg.clone(),
            format!("brakes below 0 m/s: {what}; a speed profile never goes negative (brake to speed = 0, then dwell)"),
        );
    };
    let end = match (s.speed, s.rate, s.duration, s.distance) {
        (Some(w), _, _, _) => {
            if (up && w <= v) || (!up && w >= v) {
                c.push(
                    format!("motion.segments[{i}].speed"),
                    format!(
                        "{kind} segment ends {} its start, but it ends at {w} m/s and the segment before ends at {v} m/s",
                        if up { "faster than" } else { "slower than" }
                    ),
                );
                return None;
            }
            w
        }
        (None, Some(r), Some(d), None) => {
            let w = v + sign * r * d;
            if w < 0.0 {
                below_zero(
                    c,
                    format!(
                        "from {v} m/s at {r} m/s^2 the vehicle stops after {} s, before the {d} s duration",
                        v / r
                    ),
                );
                return None;
            }
            w
        }
        (None, Some(r), None, Some(l)) => {
            let w2 = v * v + sign * 2.0 * r * l;
            if w2 < 0.0 {
                below_zero(
                    c,
                    format!(
                        "from {v} m/s at {r} m/s^2 the vehicle stops after {} m, before the {l} m distance",
                        v * v / (2.0 * r)
                    ),
                );
                return None;
            }
            w2.sqrt()
        }
        (None, None, Some(d), Some(l)) => {
            let w = 2.0 * l / d - v;
            if up && w <= v {
                c.push(seg, format!("covering {l} m in {d} s from {v} m/s needs a speed of at most {v} m/s: that is not an acceleration"));
                return None;
            }
            if !up && w >= v {
                c.push(seg, format!("covering {l} m in {d} s from {v} m/s needs a speed of at least {v} m/s: that is not braking"));
                return None;
            }
            if w < 0.0 {
                below_zero(
                    c,
                    format!("{l} m in {d} s from {v} m/s needs an end speed of {w} m/s"),
                );
                return None;
            }
            w
        }
        _ => unreachable!("two fields given"),
    };
    let dv = (end - v).abs();
    let duration = match (s.rate, s.duration, s.distance) {
        (_, Some(d), _) => d,
        (Some(r), None, _) => dv / r,
        (None, None, Some(l)) => 2.0 * l / (v + end),
        (None, None, None) => unreachable!("two fields given"),
    };
    let distance = s.distance.unwrap_or(0.5 * (v + end) * duration);
    if !(duration > 0.0 && duration.is_finite()) {
        c.push(seg, format!("gives a duration of {duration} s"));
        return None;
    }
    Some((duration, end, distance))
}

/// Two columns of equal length, at least 2 rows, all finite, the first strictly increasing,
/// the speeds >= 0.
fn check_columns((name, x): (&'static str, &[f64]), speed: &[f64]) -> Result<(), TableError> {
    if x.len() < 2 || x.len() != speed.len() {
        return Err(TableError::table(format!(
            "needs at least 2 rows of {name} and speed (got {})",
            x.len().min(speed.len())
        )));
    }
    for r in 0..x.len() {
        if !x[r].is_finite() {
            return Err(row_error(
                r,
                name,
                format!("must be a finite number (got {})", x[r]),
            ));
        }
        if !(speed[r].is_finite() && speed[r] >= 0.0) {
            return Err(row_error(
                r,
                "speed",
                format!("must be a finite number >= 0 (got {})", speed[r]),
            ));
        }
        if r > 0 && x[r] <= x[r - 1] {
            return Err(row_error(
                r,
                name,
                format!("must increase strictly ({} after {})", x[r], x[r - 1]),
            ));
        }
    }
    Ok(())
}

fn row_error(row: usize, column: &'static str, reason: String) -> TableError {
    TableError::at(row, column, reason)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_is_continuous_and_consistent() {
        let p = SpeedProfile {
            start: -5.0,
            speed: 20.0,
            hold_time: 1.0,
            ramp_time: 2.0,
        };
        assert_eq!(p.position(0.5), -5.0);
        assert_eq!(p.speed_at(0.5), 0.0);
        assert!((p.position(3.0) - (-5.0 + 20.0)).abs() < 1e-12);
        assert!((p.speed_at(2.0) - 10.0).abs() < 1e-12);
        // Derivative of position equals speed.
        for &t in &[1.5, 2.9, 3.0, 3.1, 7.0] {
            let e = 1e-6;
            let num = (p.position(t + e) - p.position(t - e)) / (2.0 * e);
            assert!((num - p.speed_at(t)).abs() < 1e-4, "{t}");
        }
        for &x in &[-5.0, 0.0, 14.0, 15.0, 100.0] {
            let t = p.time_at(x).unwrap();
            assert!((p.position(t) - x).abs() < 1e-9);
        }
        assert_eq!(SpeedProfile { speed: 0.0, ..p }.time_at(1.0), None);
    }

    fn seg(kind: SegmentKind) -> Segment {
        Segment {
            kind,
            speed: None,
            rate: None,
            duration: None,
            distance: None,
        }
    }

    /// Every way of giving a segment, and a stop with a dwell: 0 -> 20 m/s at 1.25 m/s^2,
    /// cruise 30 m, brake to 12 m/s in 40 m, accelerate at 0.5 m/s^2 for 4 s, cruise 3 s,
    /// brake 50 m in 6 s, brake at 2 m/s^2 to rest, dwell 5 s.
    fn brake_and_dwell() -> Piecewise {
        use SegmentKind::*;
        let segments = [
            Segment {
                speed: Some(20.0),
                rate: Some(1.25),
                ..seg(Accelerate)
            },
            Segment {
                distance: Some(30.0),
                ..seg(Cruise)
            },
            Segment {
                speed: Some(12.0),
                distance: Some(40.0),
                ..seg(Brake)
            },
            Segment {
                rate: Some(0.5),
                duration: Some(4.0),
                ..seg(Accelerate)
            },
            Segment {
                speed: Some(14.0),
                duration: Some(3.0),
                ..seg(Cruise)
            },
            Segment {
                distance: Some(50.0),
                duration: Some(6.0),
                ..seg(Brake)
            },
            Segment {
                speed: Some(0.0),
                rate: Some(2.0),
                ..seg(Brake)
            },
            Segment {
                duration: Some(5.0),
                ..seg(Dwell)
            },
        ];
        Piecewise::from_segments(-5.0, 0.0, &segments).unwrap()
    }

    /// Each segment's closed form: its duration, end speed and distance.
    #[test]
    fn segments_follow_their_closed_forms() {
        let p = brake_and_dwell();
        let k = p.pieces();
        assert_eq!(k.len(), 9);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(1.0);
        // Accelerate: t = v / a, x = v^2 / (2 a).
        assert!(close(k[1].time, 16.0) && close(k[1].position, -5.0 + 160.0));
        // Cruise 30 m at 20 m/s: 1.5 s.
        assert!(close(k[2].time - k[1].time, 1.5) && close(k[2].position - k[1].position, 30.0));
        // Brake 20 -> 12 m/s in 40 m: t = 2 x / (v0 + v1) = 2.5 s, a = -3.2 m/s^2.
        assert!(close(k[3].time - k[2].time, 2.5) && close(k[2].acceleration, -3.2));
        // 0.5 m/s^2 for 4 s from 12 m/s: 14 m/s, 52 m.
        assert!(close(k[4].speed, 14.0) && close(k[4].position - k[3].position, 52.0));
        // 50 m in 6 s from 14 m/s: v1 = 2 x / t - v0 = 2.666.. m/s.
        assert!(close(k[6].speed, 100.0 / 6.0 - 14.0));
        // To rest at 2 m/s^2: v0 / 2 s, v0^2 / 4 m.
        let v = k[6].speed;
        assert!(close(k[7].time - k[6].time, v / 2.0) && close(k[7].position - k[6].position, v * v / 4.0));
        assert_eq!(k[7].speed, 0.0);
        // Dwell 5 s, then stands for ever.
        assert!(close(k[8].time - k[7].time, 5.0) && k[8].position == k[7].position);
        assert_eq!((p.final_speed(), k[8].acceleration), (0.0, 0.0));
        assert!(close(p.max_speed(), 20.0));
        let m = Motion::from(p.clone());
        assert_eq!(m.rest_time(), Some(p.end_time()));
        assert_eq!(m.position(1e6), k[8].position);
        assert_eq!(m.speed_at(1e6), 0.0);
    }

    /// Position is the exact integral of speed (Simpson's rule is exact on every piece, where
    /// the speed is linear), both are continuous at the joins, and the acceleration is the
    /// speed's derivative.
    #[test]
    fn position_integrates_speed_and_joins_are_continuous() {
        let p = brake_and_dwell();
        let k = p.pieces().to_vec();
        for w in k.windows(2) {
            let (a, b) = (w[0].time, w[1].time);
            let simpson =
                (b - a) / 6.0 * (p.speed_at(a) + 4.0 * p.speed_at(0.5 * (a + b)) + p.speed_at(b - 1e-300));
            let dx = p.position(b) - p.position(a);
            assert!(
                (simpson - dx).abs() <= 1e-11 * dx.abs().max(1.0),
                "{a}..{b}: {simpson} {dx}"
            );
            // Continuity at the join b: the piece before, evaluated at its end, meets the next.
            let end_x = w[0].position_after(b - a);
            let end_v = w[0].speed_after(b - a);
            assert!(
                (end_x - w[1].position).abs() <= 1e-12 * end_x.abs().max(1.0),
                "x at {b}"
            );
            assert!((end_v - w[1].speed).abs() <= 1e-12 * end_v.max(1.0), "v at {b}");
            // Acceleration: the speed's slope inside the piece.
            let t = 0.5 * (a + b);
            let e = 1e-3 * (b - a);
            let slope = (p.speed_at(t + e) - p.speed_at(t - e)) / (2.0 * e);
            assert!((slope - p.acceleration_at(t)).abs() < 1e-8, "a at {t}");
        }
        // The speed never goes negative and the position never decreases.
        let mut last = f64::NEG_INFINITY;
        for i in 0..=5000 {
            let t = 50.0 * i as f64 / 5000.0;
            assert!(p.speed_at(t) >= 0.0);
            assert!(p.position(t) >= last);
            last = p.position(t);
        }
    }

    /// time_at inverts position wherever the vehicle moves; during the dwell it gives the
    /// dwell's start (the first time the place is reached); behind the start and beyond the
    /// place of rest, never.
    #[test]
    fn time_at_inverts_position() {
        let p = brake_and_dwell();
        let m = Motion::from(p.clone());
        let rest = p.pieces()[7];
        for i in 0..=4000 {
            let t = rest.time * i as f64 / 4000.0;
            if p.speed_at(t) == 0.0 {
                continue;
            }
            let back = m.time_at(m.position(t)).unwrap();
            assert!((back - t).abs() <= 1e-9 * t.max(1.0), "{t} -> {back}");
        }
        assert_eq!(m.time_at(-5.0), Some(0.0));
        assert_eq!(m.time_at(-5.0 - 1e-9), None);
        assert_eq!(m.time_at(rest.position), Some(rest.time));
        assert_eq!(m.time_at(rest.position + 1e-6), None);
        // A profile that ends moving reaches every place ahead.
        let on = Piecewise::from_segments(
            0.0,
            10.0,
            &[Segment {
                duration: Some(1.0),
                ..seg(SegmentKind::Cruise)
            }],
        )
        .unwrap();
        assert!((on.time_at(35.0).unwrap() - 3.5).abs() < 1e-12);
    }

    /// The same piecewise-linear speed as a time/speed table and as a position/speed table.
    #[test]
    fn tables_equal_the_same_profile_given_as_segments() {
        let p = brake_and_dwell();
        let k = p.pieces();
        let (t, v): (Vec<f64>, Vec<f64>) = k.iter().map(|k| (k.time, k.speed)).unzip();
        let by_time = Piecewise::from_time_table(-5.0, &t, &v).unwrap();
        // A position table cannot dwell: the same profile to its stop.
        let n = 8;
        let x: Vec<f64> = k[..n].iter().map(|k| k.position).collect();
        let by_position = Piecewise::from_position_table(&x, &v[..n]).unwrap();
        for i in 0..=3000 {
            let s = 45.0 * i as f64 / 3000.0;
            let (x0, v0) = (p.position(s), p.speed_at(s));
            assert!((by_time.position(s) - x0).abs() < 1e-9, "time table x at {s}");
            assert!((by_time.speed_at(s) - v0).abs() < 1e-9, "time table v at {s}");
            if s <= k[7].time {
                assert!(
                    (by_position.position(s) - x0).abs() < 1e-9,
                    "position table x at {s}"
                );
                assert!(
                    (by_position.speed_at(s) - v0).abs() < 1e-9,
                    "position table v at {s}"
                );
            }
        }
        // From rest, the position table's first step takes 2 dx / v1.
        let q = Piecewise::from_position_table(&[0.0, 10.0, 30.0], &[0.0, 10.0, 10.0]).unwrap();
        assert!((q.pieces()[1].time - 2.0).abs() < 1e-15 && (q.pieces()[2].time - 4.0).abs() < 1e-15);
        assert!((q.acceleration_at(1.0) - 5.0).abs() < 1e-15);
    }

    /// Going through `Motion` changes no bit of the hold-ramp-cruise profile.
    #[test]
    fn hold_ramp_cruise_through_motion_is_the_same() {
        let p = SpeedProfile {
            start: -5.0,
            speed: 20.0,
            hold_time: 1.0,
            ramp_time: 2.0,
        };
        let m = Motion::from(p);
        for i in 0..200 {
            let t = 0.037 * i as f64;
            assert_eq!(m.position(t).to_bits(), p.position(t).to_bits());
            assert_eq!(m.speed_at(t).to_bits(), p.speed_at(t).to_bits());
            let x = -5.0 + 0.5 * i as f64;
            assert_eq!(m.time_at(x), p.time_at(x));
        }
        assert_eq!(
            (
                m.acceleration_at(0.5),
                m.acceleration_at(2.0),
                m.acceleration_at(3.5)
            ),
            (0.0, 10.0, 0.0)
        );
        assert_eq!(
            (m.start(), m.final_speed(), m.max_speed(), m.rest_time()),
            (-5.0, 20.0, 20.0, None)
        );
    }

    fn problems(v0: f64, segments: &[Segment]) -> String {
        Piecewise::from_segments(0.0, v0, segments)
            .unwrap_err()
            .iter()
            .map(|p| p.to_string())
            .collect::<Vec<_>>()
            .join("\n")
    }

    #[test]
    fn bad_segments_name_their_key() {
        use SegmentKind::*;
        let s = |kind| seg(kind);
        // Braking below 0.
        let e = problems(
            10.0,
            &[Segment {
                rate: Some(2.0),
                duration: Some(6.0),
                ..s(Brake)
            }],
        );
        assert!(
            e.starts_with("motion.segments[0]: brakes below 0 m/s") && e.contains("after 5 s"),
            "{e}"
        );
        let e = problems(
            10.0,
            &[Segment {
                rate: Some(2.0),
                distance: Some(30.0),
                ..s(Brake)
            }],
        );
        assert!(
            e.contains("brakes below 0 m/s") && e.contains("after 25 m"),
            "{e}"
        );
        let e = problems(
            10.0,
            &[Segment {
                distance: Some(60.0),
                duration: Some(5.0),
                ..s(Brake)
            }],
        );
        assert!(e.contains("at least 10 m/s"), "{e}");
        let e = problems(
            10.0,
            &[Segment {
                distance: Some(10.0),
                duration: Some(5.0),
                ..s(Brake)
            }],
        );
        assert!(e.contains("brakes below 0 m/s"), "{e}");
        // Segments that do not join.
        let e = problems(
            10.0,
            &[Segment {
                duration: Some(1.0),
                ..s(Dwell)
            }],
        );
        assert!(
            e.contains("motion.segments[0]: a dwell stands at rest") && e.contains("ends at 10 m/s"),
            "{e}"
        );
        let e = problems(
            10.0,
            &[Segment {
                speed: Some(12.0),
                duration: Some(1.0),
                ..s(Cruise)
            }],
        );
        assert!(
            e.starts_with("motion.segments[0].speed: 12 m/s") && e.contains("segments join"),
            "{e}"
        );
        let e = problems(
            10.0,
            &[Segment {
                speed: Some(5.0),
                rate: Some(1.0),
                ..s(Accelerate)
            }],
        );
        assert!(
            e.starts_with("motion.segments[0].speed: an accelerate segment ends faster"),
            "{e}"
        );
        let e = problems(
            0.0,
            &[Segment {
                speed: Some(5.0),
                rate: Some(1.0),
                ..s(Brake)
            }],
        );
        assert!(
            e.starts_with("motion.segments[0].speed: a brake segment ends slower"),
            "{e}"
        );
        let e = problems(
            0.0,
            &[Segment {
                distance: Some(5.0),
                ..s(Cruise)
            }],
        );
        assert!(e.contains("use a dwell"), "{e}");
        // Missing, extra and negative fields.
        let e = problems(
            0.0,
            &[Segment {
                speed: Some(5.0),
                ..s(Accelerate)
            }],
        );
        assert!(
            e.contains("exactly two of speed") && e.contains("(got speed)"),
            "{e}"
        );
        let e = problems(
            0.0,
            &[Segment {
                speed: Some(5.0),
                rate: Some(1.0),
                duration: Some(5.0),
                ..s(Accelerate)
            }],
        );
        assert!(e.contains("exactly two of speed"), "{e}");
        let e = problems(
            0.0,
            &[Segment {
                duration: Some(5.0),
                rate: Some(1.0),
                ..s(Dwell)
            }],
        );
        assert!(
            e.starts_with("motion.segments[0].rate: is not a field of a dwell segment"),
            "{e}"
        );
        let e = problems(
            3.0,
            &[Segment {
                rate: Some(1.0),
                duration: Some(5.0),
                ..s(Cruise)
            }],
        );
        assert!(
            e.contains("motion.segments[0].rate: is not a field of a cruise"),
            "{e}"
        );
        let e = problems(
            0.0,
            &[Segment {
                speed: Some(5.0),
                rate: Some(-1.0),
                ..s(Accelerate)
            }],
        );
        assert!(
            e.starts_with("motion.segments[0].rate: must be a positive finite number (got -1)"),
            "{e}"
        );
        let e = problems(
            0.0,
            &[Segment {
                speed: Some(f64::NAN),
                rate: Some(1.0),
                ..s(Accelerate)
            }],
        );
        assert!(
            e.starts_with("motion.segments[0].speed: must be a finite number >= 0 (got NaN)"),
            "{e}"
        );
        let e = problems(0.0, &[s(Dwell)]);
        assert!(e.starts_with("motion.segments[0].duration: is required"), "{e}");
        let e = problems(
            -1.0,
            &[Segment {
                duration: Some(1.0),
                ..s(Dwell)
            }],
        );
        assert!(
            e.starts_with("motion.initial_speed: must be a finite number >= 0"),
            "{e}"
        );
        assert!(problems(0.0, &[]).contains("motion.segments: needs at least one segment"));
        // Every bad segment is reported, each checked from where the last good one ends.
        let e = problems(
            0.0,
            &[
                Segment {
                    speed: Some(10.0),
                    duration: Some(-1.0),
                    ..s(Accelerate)
                },
                Segment {
                    duration: Some(2.0),
                    ..s(Dwell)
                },
                Segment {
                    duration: Some(2.0),
                    ..s(Cruise)
                },
            ],
        );
        assert_eq!(e.lines().count(), 2, "{e}");
        assert!(
            e.contains("segments[0].duration") && e.contains("segments[2]: a cruise at 0 m/s"),
            "{e}"
        );
    }

    #[test]
    fn bad_tables_name_their_row_and_column() {
        let t = |x: &[f64], v: &[f64]| Piecewise::from_time_table(0.0, x, v).unwrap_err().to_string();
        let x = |x: &[f64], v: &[f64]| Piecewise::from_position_table(x, v).unwrap_err().to_string();
        assert_eq!(
            t(&[0.0, 2.0, 1.0], &[0.0, 1.0, 2.0]),
            "row 2: time: must increase strictly (1 after 2)"
        );
        assert_eq!(
            t(&[0.0, 1.0, 1.0], &[0.0, 1.0, 2.0]),
            "row 2: time: must increase strictly (1 after 1)"
        );
        assert_eq!(
            t(&[0.0, 1.0], &[0.0, -1.0]),
            "row 1: speed: must be a finite number >= 0 (got -1)"
        );
        assert_eq!(
            t(&[0.0, f64::NAN], &[0.0, 1.0]),
            "row 1: time: must be a finite number (got NaN)"
        );
        assert_eq!(
            t(&[0.0, 1.0], &[f64::NAN, 1.0]),
            "row 0: speed: must be a finite number >= 0 (got NaN)"
        );
        assert_eq!(
            t(&[1.0, 2.0], &[0.0, 1.0]),
            "row 0: time: must be 0 (the run's start), got 1"
        );
        assert!(t(&[0.0], &[0.0]).starts_with("needs at least 2 rows"));
        assert_eq!(
            x(&[0.0, 5.0, 4.0], &[1.0, 1.0, 1.0]),
            "row 2: position: must increase strictly (4 after 5)"
        );
        assert!(
            x(&[0.0, 5.0, 6.0], &[1.0, 0.0, 0.0]).starts_with("row 2: speed: 0 here and on the row before")
        );
    }
}
