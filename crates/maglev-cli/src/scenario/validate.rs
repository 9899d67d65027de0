//! Stage 2: values, defaults and cross-field rules, from the raw mirror to the library's
//! [`Scenario`]. Physical checks are the library's (one set of rules and messages); this stage
//! fills defaults (from [`super::keys`]), expands the compact vehicle form and names every
//! problem by the key the file gives.

use super::keys::{default_of, number_default, KeyDefault};
use super::raw::*;
use crate::output::select::{columns, Pattern};
use crate::ride::settings::{load_criterion_file, parse_window, Criterion, RideOptions, RideSettings};
use maglev_core::guideway::{GuidewaySpec, Section, StructureSpec, Support};
use maglev_core::model::signals::catalog;
use maglev_core::problem::Checker;
use maglev_core::ride::{LimitCurve, RideError};
use maglev_core::scenario::{RunSettings, Scenario};
use std::collections::HashMap;

mod levitation;
mod motion;
mod surface;
mod train;
mod vehicle;

#[derive(Default)]
pub(super) struct Validator {
    pub problems: Vec<(String, String)>,
    pub defaults: Vec<String>,
    /// Every number the file gives, by the key it gives it under.
    given: Vec<(String, f64)>,
    /// The file's key of every span after `{ count, length }` entries are expanded.
    span_keys: Vec<String>,
    /// The file's key of a value of the expanded vehicle that the file gives elsewhere
    /// (`vehicle.magnets[7].x` -> `vehicle.magnet_rows[1].x[1]`, `vehicle.springs[2].stiffness`
    /// -> `vehicle.spring_defaults.stiffness`).
    file_keys: HashMap<String, String>,
}

impl Validator {
    fn bad(&mut self, key: impl Into<String>, reason: impl Into<String>) {
        // A field shared by a row of magnets is reported once.
        let p = (key.into(), reason.into());
        if !self.problems.contains(&p) {
            self.problems.push(p);
        }
    }
    fn required(&mut self, key: &str, v: Option<f64>) -> f64 {
        match v {
            Some(x) => {
                self.given.push((key.to_string(), x));
                x
            }
            None => {
                self.bad(key, "is required");
                f64::NAN
            }
        }
    }
    /// `v`, or the key's default from [`super::keys::KEYS`] (recorded as used).
    fn or_default(&mut self, key: &str, v: Option<f64>) -> f64 {
        if let Some(x) = v {
            self.given.push((key.to_string(), x));
        }
        v.unwrap_or_else(|| {
            let default = number_default(key);
            self.used_default(key, &format!("{default}"));
            default
        })
    }
    /// Record that `key` took its default, shown as `value` (a row of magnets shares one entry).
    fn used_default(&mut self, key: &str, value: &str) {
        let entry = format!("{key} = {value}");
        if !self.defaults.contains(&entry) {
            self.defaults.push(entry);
        }
    }
    /// The word default of `key` (recorded as used).
    fn word_default(&mut self, key: &str) -> &'static str {
        let KeyDefault::Word(w) = default_of(key) else {
            panic!("scenario key {key} has no word default");
        };
        self.used_default(key, &format!("\"{w}\""));
        w
    }
    /// When the scenario has problems, the numbers given that look like a unit slip
    /// (`levitation.nominal_gap = 7.62`) are named too: they are often the cause.
    pub fn note_implausible(&mut self) {
        if self.problems.is_empty() {
            return;
        }
        for (key, v) in std::mem::take(&mut self.given) {
            if let Some(why) = maglev_core::diagnostics::implausible(&key, v) {
                self.problems.push((key, format!("note: {why}")));
            }
        }
    }
    /// Add the library's findings, except for keys already reported (a missing value is
    /// reported once, as "is required", not again as "got NaN").
    fn absorb(&mut self, c: Checker) {
        for p in c.problems {
            // The library numbers expanded spans; name them as the file does.
            let key = p
                .key
                .strip_prefix("guideway.spans[")
                .and_then(|r| r.strip_suffix(']'))
                .and_then(|i| i.parse::<usize>().ok())
                .and_then(|i| self.span_keys.get(i).cloned())
                .or_else(|| self.file_keys.get(&p.key).cloned())
                .unwrap_or(p.key);
            if !self.problems.iter().any(|(k, _)| *k == key) {
                self.problems.push((key, p.reason));
            }
        }
    }

    /// The model input of `raw`, named `stem` unless it names itself; the files it names are
    /// relative to `base`.
    pub fn scenario(&mut self, raw: RawScenario, stem: &str, base: &std::path::Path) -> Option<Scenario> {
        let name = raw.name.unwrap_or_else(|| stem.to_string());
        if name.is_empty() || name.contains(['/', '\\']) || name == "." || name == ".." {
            self.bad("name", "must be a plain folder name (no slashes)");
        }
        let mut g = raw.guideway.unwrap_or_default();
        let raw_structures = g.structures.take();
        let spans = match (&raw_structures, g.spans.take()) {
            (Some(_), Some(_)) => {
                self.bad(
                    "guideway.structures",
                    "give the route either as guideway.spans (with guideway.support) or as [[guideway.structures]], not both",
                );
                Vec::new()
            }
            (Some(_), None) => Vec::new(),
            (None, spans) => self.spans(spans, "guideway.spans"),
        };
        if raw_structures.is_some() && g.support.is_some() {
            self.bad(
                "guideway.support",
                "applies to guideway.spans; with [[guideway.structures]] each structure gives its own support",
            );
        }
        let support = match g.support.as_deref() {
            Some(w) => w,
            None => self.word_default("guideway.support"),
        };
        let support = self.support("guideway.support", support);
        let section = Section {
            youngs_modulus: self.required("guideway.youngs_modulus", g.youngs_modulus),
            density: self.required("guideway.density", g.density),
            area: self.required("guideway.area", g.area),
            second_moment: self.required("guideway.second_moment", g.second_moment),
        };
        let damping_ratio = self.or_default("guideway.damping_ratio", g.damping_ratio);
        let epp = match g.elements_per_span {
            None => {
                let n = number_default("guideway.elements_per_span");
                self.used_default("guideway.elements_per_span", &format!("{n}"));
                n as usize
            }
            Some(n) if (1..=10_000).contains(&n) => n as usize,
            Some(n) => {
                self.bad(
                    "guideway.elements_per_span",
                    format!("must be a whole number from 1 to 10000 (got {n})"),
                );
                1
            }
        };
        let max_f = self.or_default("guideway.max_mode_frequency", g.max_mode_frequency);
        let profile = self.surface(&mut g, base);
        let (spans, structures) = match raw_structures {
            Some(list) => self.structures(list, &section, damping_ratio),
            None => (spans, Vec::new()),
        };
        let guideway = GuidewaySpec {
            spans,
            support,
            section,
            damping_ratio,
            elements_per_span: epp,
            max_mode_frequency: max_f,
            profile,
            structures,
        };
        // A train's cars default to the scenario's own vehicle and levitation tables.
        let tables = raw.train.is_some().then(|| {
            let value = |t: Option<toml::Value>| t.filter(|v| v.as_table().is_some_and(|t| !t.is_empty()));
            (
                value(raw.vehicle.as_ref().and_then(|v| toml::Value::try_from(v).ok())),
                value(
                    raw.levitation
                        .as_ref()
                        .and_then(|l| toml::Value::try_from(l).ok()),
                ),
            )
        });
        let vehicle = match (raw.train, tables) {
            (Some(train), Some((v, l))) => self.train(train, v.as_ref(), l.as_ref(), base),
            _ => self.vehicle(raw.vehicle, raw.levitation),
        };
        let motion = self.motion(raw.motion.unwrap_or_default(), base);
        let r = raw.run.unwrap_or_default();
        let auto = matches!(r.duration, Some(RawDuration::Auto(_)));
        let duration = match r.duration {
            Some(RawDuration::Seconds(d)) => d,
            // Resolved below, once the vehicle and the guideway are known.
            Some(RawDuration::Auto(_)) => 1.0,
            None => self.required("run.duration", None),
        };
        let time_step = self.or_default("run.time_step", r.time_step);
        let output_interval = match r.output_interval {
            Some(v) => v,
            None => {
                // The default, rounded to a whole multiple of the time step (at least one).
                let d = number_default("run.output_interval");
                let v = (d / time_step).round().max(1.0) * time_step;
                self.used_default("run.output_interval", &format!("{v}"));
                v
            }
        };
        let run = RunSettings {
            duration,
            time_step,
            output_interval,
        };
        // Physical checks are the library's: one set of rules and messages.
        let mut c = Checker::default();
        guideway.validate(&mut c);
        if let Some(v) = &vehicle {
            v.validate(&mut c);
        }
        motion.validate(&mut c);
        run.validate(&mut c);
        self.absorb(c);
        let vehicle = vehicle?;
        let mut scenario = Scenario {
            name,
            guideway,
            vehicle,
            motion,
            run,
        };
        if auto && self.problems.is_empty() {
            match scenario.auto_duration() {
                Some(d) => {
                    scenario.run.duration = d;
                    self.used_default("run.duration", &format!("{d} (\"auto\")"));
                }
                None => self.bad(
                    "run.duration",
                    "\"auto\" runs until the vehicle has left the guideway (or a speed profile has brought it to rest for good), which it never does here (motion.speed = 0 or the guideway is not ahead): give the duration in s",
                ),
            }
        }
        self.problems.is_empty().then_some(scenario)
    }

    pub fn ride(&mut self, raw: Option<RawRide>, base: &std::path::Path) -> RideSettings {
        let r = raw.unwrap_or_default();
        let mut options = RideOptions::default();
        if let Some(w) = r.window {
            match parse_window(&w) {
                Some(w) => options.window = w,
                None => self.bad(
                    "ride.window",
                    format!("`{w}` is not a window; choose \"hann\", \"hamming\" or \"rectangular\""),
                ),
            }
        }
        if let Some(s) = r.segment {
            if s.is_finite() && s > 0.0 {
                options.segment_s = Some(s);
            } else {
                self.bad(
                    "ride.segment",
                    format!("must be a positive finite number of seconds (got {s})"),
                );
            }
        }
        if let Some(o) = r.overlap {
            if o.is_finite() && (0.0..1.0).contains(&o) {
                options.overlap = o;
            } else {
                self.bad("ride.overlap", format!("must be a fraction in [0, 1) (got {o})"));
            }
        }
        let mut criteria = Vec::new();
        for (i, c) in r.criteria.unwrap_or_default().into_iter().enumerate() {
            let key = format!("ride.criteria[{i}]");
            match (c.file, c.vertices) {
                (Some(_), Some(_)) => self.bad(&key, "give file or vertices, not both"),
                (None, None) => self.bad(&key, "needs file = \"curve.csv\" or vertices = [[f, G], ...]"),
                (Some(f), None) => match load_criterion_file(&base.join(&f)) {
                    Ok(mut crit) => {
                        if let Some(n) = c.name {
                            crit.curve = LimitCurve::new(n, crit.curve.vertices().to_vec())
                                .expect("vertices already checked");
                        }
                        criteria.push(crit);
                    }
                    Err(e) => self.bad(format!("{key}.file"), format!("{e:#}")),
                },
                (None, Some(vs)) => {
                    let Some(name) = c.name else {
                        self.bad(format!("{key}.name"), "is required for an inline curve");
                        continue;
                    };
                    let mut pairs = Vec::new();
                    for (k, v) in vs.iter().enumerate() {
                        match v.as_slice() {
                            [f, g] => pairs.push((*f, *g)),
                            _ => self.bad(
                                format!("{key}.vertices[{k}]"),
                                "must be a pair [frequency_hz, limit_g2_per_hz]",
                            ),
                        }
                    }
                    if pairs.len() != vs.len() {
                        continue;
                    }
                    match LimitCurve::new(name, pairs) {
                        Ok(curve) => criteria.push(Criterion {
                            curve,
                            source: format!("scenario {key}"),
                        }),
                        Err(e) => {
                            let at = match &e {
                                RideError::NonPositiveFrequency { index, .. }
                                | RideError::NonPositiveLimit { index, .. }
                                | RideError::UnsortedVertex { index, .. } => {
                                    format!("{key}.vertices[{index}]")
                                }
                                _ => format!("{key}.vertices"),
                            };
                            self.bad(at, e.to_string());
                        }
                    }
                }
            }
        }
        RideSettings { options, criteria }
    }

    /// `run.record`: each pattern parsed, and matched against the columns of `scenario` (a
    /// pattern that matches none is a problem).
    pub fn record(&mut self, raw: Option<Vec<String>>, scenario: Option<&Scenario>) -> Option<Vec<Pattern>> {
        let raw = raw?;
        if raw.is_empty() {
            self.bad(
                "run.record",
                "must list at least one pattern (leave it out to record the default columns)",
            );
            return None;
        }
        let mut out = Vec::new();
        for (i, text) in raw.iter().enumerate() {
            match Pattern::parse(text) {
                Ok(p) => out.push(p),
                Err(why) => self.bad(format!("run.record[{i}]"), why),
            }
        }
        if out.len() < raw.len() {
            return None;
        }
        if let Some(sc) = scenario {
            let g = &sc.guideway;
            let channels = catalog(sc, g.spans.len(), !g.profile.is_flat());
            if let Err((i, why)) = columns(Some(&out), &channels, g.spans.len()) {
                self.bad(format!("run.record[{i}]"), format!("`{}` {why}", raw[i]));
            }
        }
        Some(out)
    }

    /// A support word (`"continuous"`, `"simply_supported"`) given under `key`.
    fn support(&mut self, key: &str, word: &str) -> Support {
        match word {
            "continuous" => Support::Continuous,
            "simply_supported" => Support::SimplySupported,
            other => {
                self.bad(
                    key,
                    format!("`{other}` is not a support; choose \"continuous\" or \"simply_supported\""),
                );
                Support::SimplySupported
            }
        }
    }

    /// `[[guideway.structures]]`: every span of the route (each repetition expanded) and the
    /// structures over them, sections and damping defaulting to the guideway's.
    fn structures(
        &mut self,
        list: Vec<RawStructure>,
        section: &Section,
        damping_ratio: f64,
    ) -> (Vec<f64>, Vec<StructureSpec>) {
        /// Most spans a route of structures may expand to.
        const MAX_SPANS: usize = 1_000_000;
        if list.is_empty() {
            self.bad("guideway.structures", "must list at least one structure");
        }
        let (mut spans, mut out) = (Vec::new(), Vec::new());
        for (i, st) in list.into_iter().enumerate() {
            let key = |k: &str| format!("guideway.structures[{i}].{k}");
            let keys_before = self.span_keys.len();
            let unit = self.spans(st.spans, &key("spans"));
            let unit_keys = self.span_keys.split_off(keys_before);
            let repeat = match st.repeat {
                None => {
                    self.used_default("guideway.structures[].repeat", "1");
                    1
                }
                Some(n) if (1..=100_000).contains(&n) => n as usize,
                Some(n) => {
                    self.bad(
                        key("repeat"),
                        format!("must be a whole number from 1 to 100000 (got {n})"),
                    );
                    continue;
                }
            };
            if spans.len() + unit.len() * repeat > MAX_SPANS {
                self.bad(
                    key("repeat"),
                    format!("gives more than {MAX_SPANS} spans in the route"),
                );
                continue;
            }
            let word = match st.support.as_deref() {
                Some(w) => w,
                None => self.word_default("guideway.structures[].support"),
            };
            let support = self.support(&key("support"), word);
            let mut own = |k: &str, v: Option<f64>, default: f64| match v {
                Some(x) => {
                    self.given.push((key(k), x));
                    x
                }
                None => default,
            };
            let section = Section {
                youngs_modulus: own("youngs_modulus", st.youngs_modulus, section.youngs_modulus),
                density: own("density", st.density, section.density),
                area: own("area", st.area, section.area),
                second_moment: own("second_moment", st.second_moment, section.second_moment),
            };
            let damping_ratio = own("damping_ratio", st.damping_ratio, damping_ratio);
            for _ in 0..repeat {
                spans.extend_from_slice(&unit);
                self.span_keys.extend_from_slice(&unit_keys);
            }
            out.push(StructureSpec {
                span_count: unit.len(),
                support,
                section,
                damping_ratio,
                repeat,
            });
        }
        (spans, out)
    }

    /// The span lengths of the list under `key` (`guideway.spans`), `{ count, length }` entries
    /// expanded; the file's key of each is pushed to `span_keys`.
    fn spans(&mut self, raw: Option<Vec<RawSpan>>, key: &str) -> Vec<f64> {
        let Some(raw) = raw else {
            let or = if key == "guideway.spans" {
                ", or [[guideway.structures]]"
            } else {
                ""
            };
            self.bad(key, format!("is required (list of span lengths in m{or})"));
            return vec![];
        };
        let list = key;
        let mut out = Vec::new();
        for (i, s) in raw.into_iter().enumerate() {
            let key = format!("{list}[{i}]");
            match s {
                RawSpan::Length(l) => {
                    out.push(l);
                    self.span_keys.push(key);
                }
                RawSpan::Repeat { count, length } => {
                    if !(1..=100_000).contains(&count) {
                        self.bad(
                            format!("{key}.count"),
                            format!("must be a whole number from 1 to 100000 (got {count})"),
                        );
                        continue;
                    }
                    out.extend(std::iter::repeat_n(length, count as usize));
                    self.span_keys
                        .extend(std::iter::repeat_n(format!("{key}.length"), count as usize));
                }
            }
        }
        out
    }
}
