//! The guideway surface keys to the library's [`ProfileSpec`]: `[guideway.irregularity]`,
//! `guideway.profile_file`, `guideway.camber`, `guideway.settlement`, `guideway.steps` and
//! `[[guideway.features]]`. Which keys go together (a power law's coefficients, a PSD file, a
//! dip's depth) and the files are checked here; the values themselves by
//! [`ProfileSpec::validate`] (called with the guideway's), whose problems keep their keys.

use super::super::raw::{RawFeature, RawGuideway, RawIrregularity, RawSupportOffset};
use super::super::table_file::read_table;
use super::Validator;
use maglev_core::guideway::profile::measured::{ELEVATION, LEFT, POSITION, RIGHT};
use maglev_core::guideway::profile::spectra::SPECTRUM_NAMES;
use maglev_core::guideway::profile::{
    Feature, Irregularity, MeasuredProfile, PowerLaw, ProfileSpec, Sides, Spectrum, SupportOffset,
};
use std::path::Path;

const IRR: &str = "guideway.irregularity";

/// Header of a PSD table file.
pub(super) const PSD_COLUMNS: &[&[&str]] = &[&["wavenumber_rad_per_m", "psd_m2_per_rad_per_m"]];

/// Headers of a measured profile file: one column for both rails, or one per rail.
pub(super) const PROFILE_COLUMNS: &[&[&str]] = &[&[POSITION, ELEVATION], &[POSITION, LEFT, RIGHT]];

/// The power-law coefficients' keys.
const POWER_LAW_KEYS: [&str; 3] = ["reference_psd", "reference_wavenumber", "exponent"];

impl Validator {
    /// The surface profile of guideway `g` (its surface keys are taken out); files are found
    /// relative to `base`. Nothing given: the flat surface, and no default recorded.
    pub(super) fn surface(&mut self, g: &mut RawGuideway, base: &Path) -> ProfileSpec {
        let irregularity = g.irregularity.take().map(|r| self.irregularity(r, base));
        let measured = g.profile_file.take().and_then(|f| self.measured(&f, base));
        let settlement = self.offsets("settlement", g.settlement.take());
        let steps = self.offsets("steps", g.steps.take());
        let features = self.features(g.features.take());
        ProfileSpec {
            irregularity,
            measured,
            camber: g.camber.unwrap_or(0.0),
            settlement,
            steps,
            features,
        }
    }

    /// `[guideway.irregularity]`. With problems, a stand-in spectrum keeps the band's checks.
    fn irregularity(&mut self, r: RawIrregularity, base: &Path) -> Irregularity {
        let key = |f: &str| format!("{IRR}.{f}");
        let given_power = [&r.reference_psd, &r.reference_wavenumber, &r.exponent].map(Option::is_some);
        let spectrum = r.spectrum.as_deref().unwrap_or("");
        let stray = |s: &mut Self, which: &[&str], why: &str| {
            for (f, _) in POWER_LAW_KEYS
                .iter()
                .zip(given_power)
                .filter(|(f, given)| *given && which.contains(f))
            {
                s.bad(
                    key(f),
                    format!("does not apply to spectrum = \"{spectrum}\" ({why})"),
                );
            }
            if r.file.is_some() && which.contains(&"file") {
                s.bad(
                    key("file"),
                    format!("does not apply to spectrum = \"{spectrum}\" (only to \"file\")"),
                );
            }
        };
        let spectrum = match r.spectrum.as_deref() {
            None => {
                self.bad(
                    key("spectrum"),
                    format!("is required: one of {}", SPECTRUM_NAMES.join(", ")),
                );
                None
            }
            Some("power_law") => {
                stray(self, &["file"], "");
                Some(Spectrum::PowerLaw(PowerLaw {
                    reference_psd: self.required(&key("reference_psd"), r.reference_psd),
                    reference_wavenumber: self.required(&key("reference_wavenumber"), r.reference_wavenumber),
                    exponent: self.required(&key("exponent"), r.exponent),
                }))
            }
            Some("file") => {
                stray(self, &POWER_LAW_KEYS, "only to \"power_law\"");
                match &r.file {
                    None => {
                        self.bad(
                            key("file"),
                            "is required for spectrum = \"file\": a CSV table wavenumber_rad_per_m,psd_m2_per_rad_per_m",
                        );
                        None
                    }
                    Some(f) => self.psd_file(f, base),
                }
            }
            Some(name) => {
                let all = ["reference_psd", "reference_wavenumber", "exponent", "file"];
                stray(self, &all, "only to \"power_law\"");
                match Spectrum::parse_name(name) {
                    Ok(s) => Some(s),
                    Err(p) => {
                        self.bad(p.key, p.reason);
                        None
                    }
                }
            }
        };
        let seed = match r.seed {
            None => {
                self.bad(
                    key("seed"),
                    "is required: a whole number >= 0 (the same seed gives the same profile)",
                );
                0
            }
            Some(s) => u64::try_from(s).unwrap_or_else(|_| {
                self.bad(key("seed"), format!("must be a whole number >= 0 (got {s})"));
                0
            }),
        };
        let wavelength_min = self.or_default(&key("wavelength_min"), r.wavelength_min);
        let wavelength_max = self.or_default(&key("wavelength_max"), r.wavelength_max);
        let scale = self.or_default(&key("scale"), r.scale);
        let sides_word = match r.sides.as_deref() {
            Some(w) => w,
            None => self.word_default(&key("sides")),
        };
        let sides = Sides::from_name(sides_word).unwrap_or_else(|| {
            self.bad(
                key("sides"),
                format!(
                    "`{sides_word}` is not a side model; choose {}",
                    Sides::NAMES.map(|n| format!("\"{n}\"")).join(" or ")
                ),
            );
            Sides::Identical
        });
        Irregularity {
            spectrum: spectrum.unwrap_or(Spectrum::GermanLow),
            seed,
            wavelength_min,
            wavelength_max,
            scale,
            sides,
        }
    }

    /// The PSD table of `spectrum = "file"`.
    fn psd_file(&mut self, file: &str, base: &Path) -> Option<Spectrum> {
        let key = format!("{IRR}.file");
        let mut t = match read_table(&base.join(file), "PSD file", PSD_COLUMNS) {
            Ok(t) => t,
            Err(e) => {
                self.bad(key, format!("{e:#}"));
                return None;
            }
        };
        let (w, s) = (t.take(0), t.take(1));
        Spectrum::tabulated(&w, &s)
            .map_err(|e| self.bad(&key, t.message(&e)))
            .ok()
    }

    /// `guideway.profile_file`.
    fn measured(&mut self, file: &str, base: &Path) -> Option<MeasuredProfile> {
        let key = "guideway.profile_file";
        let mut t = match read_table(&base.join(file), "profile file", PROFILE_COLUMNS) {
            Ok(t) => t,
            Err(e) => {
                self.bad(key, format!("{e:#}"));
                return None;
            }
        };
        let position = t.take(0);
        let made = if t.columns.len() == 2 {
            MeasuredProfile::single(position, t.take(1))
        } else {
            let (l, r) = (t.take(1), t.take(2));
            MeasuredProfile::left_right(position, l, r)
        };
        made.map_err(|e| self.bad(key, t.message(&e))).ok()
    }

    /// `guideway.settlement` or `guideway.steps` (`name`). An entry with a bad support index
    /// keeps its place (so that the library's messages number the entries as the file does).
    fn offsets(&mut self, name: &str, raw: Option<Vec<RawSupportOffset>>) -> Vec<SupportOffset> {
        let mut out = Vec::new();
        for (i, o) in raw.unwrap_or_default().into_iter().enumerate() {
            let key = |f: &str| format!("guideway.{name}[{i}].{f}");
            let support = match o.support {
                None => {
                    self.bad(
                        key("support"),
                        "is required (support index: 0 at x = 0, k at the end of span k)",
                    );
                    usize::MAX
                }
                Some(k) => usize::try_from(k).unwrap_or_else(|_| {
                    self.bad(
                        key("support"),
                        format!("must be a support index, numbered from 0 at x = 0 (got {k})"),
                    );
                    usize::MAX
                }),
            };
            let value = self.required(&key("value"), o.value);
            out.push(SupportOffset { support, value });
        }
        out
    }

    /// `[[guideway.features]]`. An entry of an unknown kind keeps its place as a stand-in.
    fn features(&mut self, raw: Option<Vec<RawFeature>>) -> Vec<Feature> {
        let mut out = Vec::new();
        for (i, f) in raw.unwrap_or_default().into_iter().enumerate() {
            let key = |k: &str| format!("guideway.features[{i}].{k}");
            let position = self.required(&key("position"), f.position);
            let length = self.required(&key("length"), f.length);
            let kind = f.kind.as_deref();
            // The amplitude key of the kind, and the one that must not be given.
            let (own, other) = match kind {
                Some("dip") => ("depth", "height"),
                Some("bump" | "ramp") => ("height", "depth"),
                other => {
                    let choose = Feature::KINDS.map(|n| format!("\"{n}\"")).join(", ");
                    let why = match other {
                        Some(k) => format!("`{k}` is not a feature kind; choose {choose}"),
                        None => format!("is required: {choose}"),
                    };
                    self.bad(key("kind"), why);
                    out.push(Feature::Dip {
                        position,
                        length,
                        depth: 1.0,
                    });
                    continue;
                }
            };
            let kind = kind.unwrap_or_default();
            let (amplitude, stray) = if own == "depth" {
                (f.depth, f.height)
            } else {
                (f.height, f.depth)
            };
            if stray.is_some() {
                self.bad(
                    key(other),
                    format!("does not apply to kind = \"{kind}\" (give {own})"),
                );
            }
            let a = self.required(&key(own), amplitude);
            out.push(match kind {
                "dip" => Feature::Dip {
                    position,
                    length,
                    depth: a,
                },
                "bump" => Feature::Bump {
                    position,
                    length,
                    height: a,
                },
                _ => Feature::Ramp {
                    position,
                    length,
                    height: a,
                },
            });
        }
        out
    }
}
