//! The levitation surface of a scenario as `maglev profile`, `maglev check` and the run
//! report show it: built as the run builds it ([`GuidewayProfile::build`] over
//! [`profile_range`]), sampled on a uniform grid, the random part's realised PSD and RMS
//! against its target, and the parts in words.

use maglev_core::guideway::profile::{
    realised_psd, sample, Feature, GuidewayProfile, Irregularity, ProfileSamples, ProfileSpec, Sides,
    SpatialPsd, SupportOffset,
};
use maglev_core::interaction::{Flat, Rail, SurfaceProfile};
use maglev_core::model::profile_range;
use maglev_core::problem::Problem;
use maglev_core::scenario::Scenario;
use serde_json::{json, Value};

/// The finest grid spacing of the sampled profile (m).
pub const MAX_SPACING: f64 = 0.05;
/// Grid points per shortest wavelength of the irregularity.
pub const POINTS_PER_WAVELENGTH: f64 = 10.0;
/// Most rows of `profile.csv` (about 45 MB): a longer route is sampled more coarsely.
pub const MAX_ROWS: f64 = 400_000.0;

/// The surface of a scenario, built.
pub struct SurfaceView {
    /// The scenario's profile keys.
    pub spec: ProfileSpec,
    /// The built profile; `None` when the surface is flat.
    pub profile: Option<GuidewayProfile>,
    /// The route range it covers (m): the guideway and the approaches the load points travel.
    pub range: (f64, f64),
    /// Grid spacing of the samples (m).
    pub spacing: f64,
    /// Support positions (m), the guideway's ends included.
    pub supports: Vec<f64>,
}

/// The random part's realised statistics, per rail.
pub struct RandomStats {
    /// Its keys.
    pub irregularity: Irregularity,
    /// RMS of each rail's profile the spectrum gives over the band (m).
    pub target_rms: f64,
    /// RMS of the realised left and right rails over the route range (m).
    pub realised_rms: [f64; 2],
    /// Realised one-sided PSD of the left and right rails.
    pub psd: [SpatialPsd; 2],
}

impl SurfaceView {
    /// The surface `scenario` runs on.
    ///
    /// # Errors
    /// The library's refusal of the profile (a problem naming its key).
    pub fn of(scenario: &Scenario) -> Result<Self, Problem> {
        let spec = scenario.guideway.profile.clone();
        let range = profile_range(scenario);
        let profile = if spec.is_flat() {
            None
        } else {
            Some(GuidewayProfile::build(&spec, &scenario.guideway.spans, range)?).filter(|p| !p.is_flat())
        };
        let mut spacing = MAX_SPACING;
        if let Some(irr) = spec
            .irregularity
            .as_ref()
            .filter(|_| profile.as_ref().is_some_and(|p| p.irregularity().is_some()))
        {
            spacing = spacing.min(irr.wavelength_min / POINTS_PER_WAVELENGTH);
        }
        spacing = spacing.max((range.1 - range.0) / MAX_ROWS);
        let mut supports = vec![0.0];
        for l in &scenario.guideway.spans {
            supports.push(supports[supports.len() - 1] + l);
        }
        Ok(Self {
            spec,
            profile,
            range,
            spacing,
            supports,
        })
    }

    /// Whether the surface is flat.
    pub fn is_flat(&self) -> bool {
        self.profile.is_none()
    }

    /// The whole profile sampled on the left and right rails.
    pub fn samples(&self) -> [ProfileSamples; 2] {
        let p: &dyn SurfaceProfile = match &self.profile {
            Some(p) => p,
            None => &Flat,
        };
        [Rail::Left, Rail::Right].map(|r| sample(p, r, self.range.0, self.range.1, self.spacing))
    }

    /// The random part's realised PSD and RMS; `None` without one.
    ///
    /// # Errors
    /// Why the PSD cannot be estimated (a route too short for the grid).
    pub fn random(&self) -> Option<Result<RandomStats, String>> {
        let r = self.profile.as_ref()?.irregularity()?;
        let irr = self.spec.irregularity.clone()?;
        let rails = [Rail::Left, Rail::Right]
            .map(|rail| sample(r, rail, self.range.0, self.range.1, self.spacing).elevation);
        let rms = |e: &[f64]| (e.iter().map(|v| v * v).sum::<f64>() / e.len().max(1) as f64).sqrt();
        let psd = |e: &[f64]| realised_psd(e, self.spacing, None).map_err(|e| format!("realised PSD: {e}"));
        Some((|| {
            Ok(RandomStats {
                target_rms: irr.target_variance().sqrt(),
                realised_rms: [rms(&rails[0]), rms(&rails[1])],
                psd: [psd(&rails[0])?, psd(&rails[1])?],
                irregularity: irr,
            })
        })())
    }

    /// The parts of the surface, one line each (empty when flat).
    pub fn parts(&self) -> Vec<String> {
        let s = &self.spec;
        let mut out = Vec::new();
        if let Some(i) = s.irregularity.as_ref().filter(|i| i.scale != 0.0) {
            out.push(format!(
                "random irregularity: spectrum {}, seed {}, wavelengths {} to {} m, scale {}, sides {}",
                i.spectrum.name(),
                i.seed,
                i.wavelength_min,
                i.wavelength_max,
                i.scale,
                sides_name(i.sides)
            ));
        }
        if let Some(m) = &s.measured {
            let (a, b) = m.range();
            out.push(format!(
                "measured profile (guideway.profile_file) over x = {a} to {b} m"
            ));
        }
        if s.camber != 0.0 {
            out.push(format!(
                "camber {} mm at mid-span of every span (positive upward)",
                s.camber * 1e3
            ));
        }
        for (name, list, sign) in [
            ("settlement", &s.settlement, "positive: lower"),
            ("steps", &s.steps, "positive: higher after it"),
        ] {
            let given: Vec<String> = list.iter().filter(|o| o.value != 0.0).map(offset_words).collect();
            if !given.is_empty() {
                out.push(format!("{name} ({sign}): {}", given.join(", ")));
            }
        }
        for f in &s.features {
            out.push(feature_words(f));
        }
        out
    }

    /// The `surface` object of `maglev check --json`.
    pub fn json(&self) -> Value {
        let random = match self.random() {
            None => Value::Null,
            Some(Err(e)) => json!({ "error": e }),
            Some(Ok(r)) => {
                let i = &r.irregularity;
                let (lo, hi) = i.band();
                json!({
                    "spectrum": i.spectrum.name(),
                    "seed": i.seed,
                    "wavelength_min": i.wavelength_min,
                    "wavelength_max": i.wavelength_max,
                    "band_rad_per_m": [lo, hi],
                    "scale": i.scale,
                    "sides": sides_name(i.sides),
                    "target_rms": r.target_rms,
                    "realised_rms_left": r.realised_rms[0],
                    "realised_rms_right": r.realised_rms[1],
                })
            }
        };
        json!({
            "flat": self.is_flat(),
            "parts": self.parts(),
            "range": [self.range.0, self.range.1],
            "irregularity": random,
        })
    }

    /// The surface in words, a line each, for `maglev check` and `maglev profile`.
    pub fn lines(&self) -> Vec<String> {
        if self.is_flat() {
            return vec!["surface: flat (no guideway surface key, or every one zero)".into()];
        }
        let mut out = vec![format!(
            "surface: over x = {:.3} to {:.3} m (the guideway and the approaches the vehicle travels):",
            self.range.0, self.range.1
        )];
        out.extend(self.parts().into_iter().map(|p| format!("  {p}")));
        match self.random() {
            None => {}
            Some(Err(e)) => out.push(format!("  {e}")),
            Some(Ok(r)) => {
                let (lo, hi) = r.irregularity.band();
                out.push(format!(
                    "  band {lo:.4} to {hi:.4} rad/m: target RMS {:.3} mm per rail, realised RMS left {:.3} mm, right {:.3} mm (over the route range: a record shorter than a few wavelength_max holds less of the longest waves)",
                    r.target_rms * 1e3,
                    r.realised_rms[0] * 1e3,
                    r.realised_rms[1] * 1e3
                ));
            }
        }
        out
    }
}

/// The `sides` key's word.
pub fn sides_name(s: Sides) -> &'static str {
    match s {
        Sides::Identical => "identical",
        Sides::Independent => "independent",
    }
}

fn offset_words(o: &SupportOffset) -> String {
    format!("support {} {} mm", o.support, o.value * 1e3)
}

fn feature_words(f: &Feature) -> String {
    let (position, length) = f.extent();
    let amount = match *f {
        Feature::Dip { depth, .. } => format!("depth {} mm", depth * 1e3),
        Feature::Bump { height, .. } | Feature::Ramp { height, .. } => format!("height {} mm", height * 1e3),
    };
    format!("{} at x = {position} m, length {length} m, {amount}", f.kind())
}
