//! `maglev calibrate`: fit scenario values (`--param KEY=LO:HI`) to measured figures
//! (`--target NAME=VALUE[:WEIGHT]`) by least squares; report the fitted values, the residuals,
//! the sensitivities and which parameters the targets identify; write the calibrated scenario.
//!
//! | module | holds |
//! |---|---|
//! | `params` | `--param` bounds, linked keys, the bound-scaled coordinate |
//! | `targets` | `--target` names and the evaluation of every target at one point |
//! | `fit` | Levenberg-Marquardt over the bounded parameters, the finite-difference Jacobian, identifiability |
//! | `doc` | the scenario text edited in place: the calibrated scenario file |
//! | `report` | `calibrate.json`, `calibrate.csv`, the calibrated scenario and the printed summary |

mod doc;
mod fit;
mod params;
mod report;
mod targets;

use crate::outcome::Outcome;
use crate::output::Staging;
use crate::scenario;
use crate::sweep::float_literal;
use crate::ScenarioArgs;
use anyhow::{anyhow, bail, Context, Result};
use doc::Doc;
use fit::{identify, solve, Fit};
use params::{check_distinct, Param};
use std::path::PathBuf;
use targets::{Setup, Source, Target};

/// Options of `maglev calibrate`.
#[derive(clap::Args, Clone)]
pub struct CalibrateArgs {
    /// The scenario and its fixed overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// A value to fit: KEY=LO:HI with KEY any numeric scenario key (as --set takes it; `[*]`
    /// for every entry of an array) and its bounds; the fit starts from the scenario's value.
    /// Keys joined by `;` move together from their LO to their HI (a linked key may fall:
    /// 'vehicle.bogies[*].mass=400:1200; vehicle.body.mass=9012.4:7412.4'). Repeatable.
    // The text is also the --help text, where `[*]` is literal, not a link.
    #[allow(rustdoc::broken_intra_doc_links)]
    #[arg(long, value_name = "KEY=LO:HI", required = true)]
    pub param: Vec<String>,
    /// A figure to fit: NAME=VALUE or NAME=VALUE:WEIGHT (default weight 1; the residual is
    /// (model - VALUE) / VALUE * WEIGHT). NAME: modes.heave, modes.pitch, modes.roll or any
    /// vehicle mode label of `maglev modes` (spaces as `_`, a shared label numbered: modes.magnets.1),
    /// modes.guideway.N, static.midspan_deflection.N, static.magnet_force.N,
    /// static.bias_current.N (no time run), or any numeric summary column of `maglev sweep`
    /// (one run per evaluation). Repeatable.
    #[arg(long, value_name = "NAME=VALUE[:WEIGHT]")]
    pub target: Vec<String>,
    /// Output folder (default: `<scenario file stem>-calibrate`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace an existing output folder even if it does not hold a previous result.
    #[arg(long)]
    pub force: bool,
    /// Threads for the Jacobian's perturbed points (default: RAYON_NUM_THREADS if set, else one
    /// per core; no more than the cores nor the points).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Relative finite-difference step of the Jacobian.
    #[arg(long, value_name = "REL", default_value_t = 1e-4)]
    pub step: f64,
    /// Most residual evaluations of the solver (about; the Jacobian's are not counted).
    #[arg(long, value_name = "N", default_value_t = 200, value_parser = clap::value_parser!(u64).range(1..))]
    pub max_evaluations: u64,
    /// Accept parameter values whose linearised levitation loop is unstable (for summary
    /// targets, whose runs are refused otherwise).
    #[arg(long)]
    pub allow_unstable: bool,
    /// Print nothing but warnings and errors.
    #[arg(long)]
    pub quiet: bool,
}

/// `maglev calibrate`.
pub fn calibrate(a: &CalibrateArgs) -> Result<Outcome> {
    if !(a.step.is_finite() && a.step > 0.0 && a.step < 0.5) {
        bail!("--step {}: the relative step must be in (0, 0.5)", a.step);
    }
    let path = a.scenario.scenario.as_deref();
    let (text, source, stem) = scenario::read_source(path)?;
    let params: Vec<Param> = a.param.iter().map(|p| Param::parse(p)).collect::<Result<_>>()?;
    check_distinct(&params)?;
    if a.target.is_empty() {
        bail!("--target: nothing to fit; give at least one --target NAME=VALUE (e.g. --target modes.heave=4.13)");
    }
    let targets: Vec<Target> = a.target.iter().map(|t| Target::parse(t)).collect::<Result<_>>()?;
    for (i, t) in targets.iter().enumerate() {
        if targets[..i].iter().any(|u| u.name == t.name) {
            bail!(
                "--target {}: the target is given twice; give it once (with a weight if it counts more)",
                t.name
            );
        }
    }
    // The text must load as given; then every parameter key must take a number.
    scenario::check_structure(&text, &source, &a.scenario.set)?;
    for p in &params {
        for b in &p.keys {
            let mut sets = a.scenario.set.clone();
            sets.push(format!("{}={}", b.key, float_literal(b.lo)));
            scenario::check_structure(&text, &source, &sets).map_err(|e| {
                anyhow!(
                    "--param {}: {} does not take a number: {}",
                    p.arg,
                    b.key,
                    crate::sweep::one_line(&format!("{e:#}"))
                )
            })?;
        }
    }
    let mut doc = Doc::parse(&text, &source)?;
    for s in &a.scenario.set {
        doc.set(s)?;
    }
    let mut t0 = Vec::with_capacity(params.len());
    for p in &params {
        let t = match p.start(&doc)? {
            Some(t) if (0.0..=1.0).contains(&t) => t,
            Some(t) => {
                let c = t.clamp(0.0, 1.0);
                eprintln!(
                    "warning: --param {}: the scenario's value {} is outside the bounds; the fit starts from {}",
                    p.arg,
                    p.value(t),
                    p.value(c)
                );
                c
            }
            None => {
                eprintln!(
                    "warning: --param {}: the key is not in the scenario file; the fit starts from the middle of the bounds, {}",
                    p.arg,
                    p.value(0.5)
                );
                0.5
            }
        };
        // On a bound the bounded coordinate has no slope: start just inside.
        t0.push(t.clamp(1e-3, 1.0 - 1e-3));
    }
    if params.len() > targets.len() {
        eprintln!(
            "warning: {} parameters and {} targets: at least {} parameter direction(s) cannot be determined (see the identifiability)",
            params.len(),
            targets.len(),
            params.len() - targets.len()
        );
    }
    let setup = Setup {
        text: text.clone(),
        source: source.clone(),
        stem: stem.clone(),
        dir: scenario::base_dir(path).to_path_buf(),
        sets: a.scenario.set.clone(),
        allow_unstable: a.allow_unstable,
    };
    // As `maglev sweep` counts them, for the Jacobian's 2 points per parameter (assembled in
    // order: the result does not depend on the count).
    let threads = crate::sweep::thread_count(a.jobs, 2 * params.len(), true);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot start the worker threads")?;
    let fit = Fit {
        setup: &setup,
        params: &params,
        targets: &targets,
        pool: &pool,
        step: a.step,
    };
    // The start, with the names checked (an unknown one lists those the scenario has); a
    // point that cannot be evaluated names the parameters.
    let named = |e: anyhow::Error| match format!("{e:#}") {
        m if m.starts_with("--target ") => e,
        m => anyhow!("--param {}: {m}", a.param.join(" --param ")),
    };
    fit.values(&t0, true).map_err(named)?;
    let target_dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{stem}-calibrate")));
    let sol = solve(&fit, &t0, a.max_evaluations as usize).map_err(named)?;
    let values = fit.values(&sol.t, false).map_err(named)?;
    let jm = fit.jacobian(&sol.t, &values).map_err(named)?;
    let id = identify(&fit.residual_jacobian(&jm));
    let command = command_line();
    let out = report::Report {
        fit: &fit,
        sol: &sol,
        values: &values,
        jm: &jm,
        id: &id,
        command: &command,
        source: &source,
        runs: targets.iter().any(|t| t.source == Source::Run),
    };
    let calibrated = out.scenario(&mut doc)?;
    // The written scenario must give the fitted values by itself.
    let check = Setup {
        text: calibrated.clone(),
        source: source.clone(),
        stem: stem.clone(),
        dir: setup.dir.clone(),
        sets: Vec::new(),
        allow_unstable: a.allow_unstable,
    };
    let again = check.evaluate(&[], &targets, false)?;
    for ((a, b), t) in again.iter().zip(&values).zip(&targets) {
        if (a - b).abs() > 1e-9 * b.abs().max(f64::MIN_POSITIVE) {
            bail!(
                "internal error: the calibrated scenario gives {a} for {}, the fit {b}; please report it",
                t.name
            );
        }
    }
    let staging = Staging::new(&target_dir, a.force)?;
    out.write(&staging, &calibrated)?;
    let dir = staging.commit()?;
    if !a.quiet {
        out.print(&dir);
    }
    Ok(Outcome::Ok)
}

/// The command line as run, for the record (arguments quoted for a POSIX shell when needed).
fn command_line() -> String {
    let quote = |s: String| {
        if !s.is_empty()
            && s.chars()
                .all(|c| c.is_ascii_alphanumeric() || "._-+=:/,@%".contains(c))
        {
            s
        } else {
            format!("'{}'", s.replace('\'', r"'\''"))
        }
    };
    let mut parts = vec!["maglev".to_string()];
    parts.extend(std::env::args().skip(1).map(quote));
    parts.join(" ")
}
