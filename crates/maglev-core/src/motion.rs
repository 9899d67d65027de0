//! Longitudinal motion of the vehicle's reference point: hold at rest, linear speed ramp,
//! cruise.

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
}
