//! The progress bar of `maglev run`: simulated time, speed and ETA, drawn only when stderr is
//! an interactive terminal and `--quiet` is not given, so it never reaches pipes or CI logs.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use maglev_core::simulation::Progress;
use std::io::IsTerminal;

/// Ticks per simulated second: the bar's position is simulated time in milliseconds.
const TICKS_PER_S: f64 = 1000.0;

/// A progress bar that may be hidden (then every call is a no-op).
pub struct RunProgress {
    bar: Option<ProgressBar>,
}

impl RunProgress {
    /// A bar for a run of `duration` simulated seconds; hidden when `quiet` or when stderr is
    /// not a terminal.
    pub fn new(duration: f64, quiet: bool) -> Self {
        if quiet || !std::io::stderr().is_terminal() {
            return Self { bar: None };
        }
        let bar = ProgressBar::with_draw_target(
            Some((duration.max(0.0) * TICKS_PER_S).round() as u64),
            ProgressDrawTarget::stderr(),
        );
        let style = ProgressStyle::with_template("  [{elapsed_precise}] {wide_bar} {msg}  ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar());
        bar.set_style(style);
        bar.set_message(message(0.0, duration, 0.0));
        Self { bar: Some(bar) }
    }

    /// Show the state reported by the time loop.
    pub fn update(&self, p: Progress) {
        if let Some(bar) = &self.bar {
            bar.set_position((p.time.max(0.0) * TICKS_PER_S).round() as u64);
            bar.set_message(message(p.time, p.duration, p.speed));
        }
    }

    /// Remove the bar from the terminal (the run summary follows).
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

fn message(time: f64, duration: f64, speed: f64) -> String {
    format!("t = {time:.3} / {duration:.3} s  v = {speed:.2} m/s")
}
