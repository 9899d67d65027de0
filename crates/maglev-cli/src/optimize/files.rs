//! What `maglev optimize` writes: `optimize.csv` (every evaluation), `best.toml` (the scenario
//! at the best point, complete), the convergence figure, the runs of the starting and the best
//! point (`start/`, `best/`: the folders `maglev run` writes, at the case with the worst
//! objective) and `optimize.html` with both side by side; and the printed summary.

use super::objective::{Detail, Problem};
use super::search::{self, Evaluation, Search};
use crate::commands;
use crate::outcome::{Format, Outcome};
use crate::output::Staging;
use crate::plots::{render_png, render_svg, Plot, Series, FIGURES};
use crate::report::esc;
use crate::scenario;
use crate::sweep::{csv_line, float_literal, Grid};
use anyhow::{anyhow, Context, Result};
use maglev_core::simulation::Simulation;
use std::fmt::Write as _;
use std::path::Path;

/// The `--set` strings of case `j` (grid order: the first `--case` slowest, `;`-linked keys
/// together), as `maglev sweep` sets its run `j`.
fn case_sets(cases: &[String], j: usize) -> Result<Vec<String>> {
    if cases.is_empty() {
        return Ok(Vec::new());
    }
    Ok(Grid::parse(cases)?.sets(j))
}

fn num(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| x.to_string())
}

/// The best feasible objective after each evaluation (the metric's value), `None` before the
/// first feasible one.
fn best_so_far(log: &[Evaluation], details: &[Detail]) -> Vec<Option<f64>> {
    let mut best: Option<(f64, f64)> = None;
    log.iter()
        .zip(details)
        .map(|(e, d)| {
            if e.score.feasible() {
                let c = e.score.cost();
                if best.is_none_or(|(b, _)| c < b) {
                    best = Some((c, d.objective.unwrap_or(f64::NAN)));
                }
            }
            best.map(|(_, v)| v)
        })
        .collect()
}

/// `optimize.csv`.
fn csv(problem: &Problem, log: &[Evaluation], details: &[Detail]) -> String {
    let mut header = vec!["evaluation".to_string()];
    header.extend(problem.params.iter().map(|p| p.name()));
    header.push(format!("objective:{}", problem.objective));
    header.extend(
        problem
            .constraints
            .iter()
            .map(|c| format!("constraint:{}", c.text())),
    );
    header.extend(["violation", "feasible", "best_objective", "worst_case", "reason"].map(String::from));
    let mut s = csv_line(header.iter().map(String::as_str));
    for (i, ((e, d), b)) in log.iter().zip(details).zip(best_so_far(log, details)).enumerate() {
        let mut row = vec![i.to_string()];
        row.extend(e.values.iter().map(|v| v.to_string()));
        row.push(num(d.objective));
        row.extend(d.constraints.iter().map(|&c| num(c)));
        row.push(e.score.violation.to_string());
        row.push(e.score.feasible().to_string());
        row.push(num(b));
        row.push(d.worst_case.to_string());
        row.push(d.reason.clone());
        s.push_str(&csv_line(row.iter().map(String::as_str)));
    }
    s
}

/// `best.toml`: the scenario with the fixed overrides and the best point's values, complete.
fn best_toml(problem: &Problem, best: &Evaluation) -> Result<String> {
    let doc = scenario::document(&problem.text, &problem.source, &problem.point_sets(&best.values))?;
    let body = toml::to_string(&doc).context("cannot write the best scenario as TOML")?;
    let mut head = format!(
        "# Written by `maglev optimize` from {}: the best point found, objective {} = {}.\n",
        problem.source,
        problem.objective,
        num(best
            .score
            .objective
            .map(|v| if problem.maximize { -v } else { v }))
    );
    for (p, v) in problem.params.iter().zip(&best.values) {
        let _ = writeln!(head, "# {} = {}", p.name(), float_literal(*v));
    }
    Ok(format!("{head}\n{body}"))
}

/// The convergence figure: the best feasible objective against the evaluation; without a
/// feasible point, the least total violation so far.
fn convergence(problem: &Problem, log: &[Evaluation], best: &[Option<f64>]) -> Plot {
    let mut points: Vec<(f64, f64)> = best
        .iter()
        .enumerate()
        .filter_map(|(i, b)| b.map(|v| (i as f64, v)))
        .collect();
    let (title, y_label) = if points.is_empty() {
        let mut least = f64::INFINITY;
        points = log
            .iter()
            .enumerate()
            .map(|(i, e)| {
                least = least.min(e.score.violation);
                (i as f64, least)
            })
            .collect();
        (
            "Convergence: no feasible point, least violation so far",
            "total relative violation".to_string(),
        )
    } else {
        (
            "Convergence: best feasible objective so far",
            problem.objective.clone(),
        )
    };
    Plot {
        title: title.into(),
        x_label: "evaluation".into(),
        y_label,
        series: vec![Series {
            label: "best so far".into(),
            points,
            ..Series::default()
        }],
        ..Plot::default()
    }
}

/// Run point `values` at case `case` into `dir` as `maglev run` writes it.
fn write_point_run(problem: &Problem, values: &[f64], case: usize, dir: &Path) -> Result<()> {
    let mut sets = problem.point_sets(values);
    sets.extend(case_sets(&problem.cases, case)?);
    let loaded = scenario::parse_in(&problem.text, &problem.source, &problem.stem, &sets, &problem.dir)?;
    let model = commands::build(&loaded)?;
    let ops = model.operating_points.clone();
    let modes = commands::modes_json(&loaded, &model);
    let res = Simulation::new(model).run();
    commands::write_run(dir, true, &loaded, &res, &ops, &modes, Format::Csv)?;
    Ok(())
}

/// Everything into `staging`; the outcome is [`Outcome::PhysicalFailure`] when no evaluation
/// was feasible.
pub(super) fn write(
    staging: &Staging,
    problem: &Problem,
    search: &Search,
    log: &[Evaluation],
    details: &[Detail],
    ncases: usize,
) -> Result<Outcome> {
    let w = |name: &str, bytes: &[u8]| {
        let p = staging.path(name);
        std::fs::write(&p, bytes).with_context(|| format!("cannot write {}", p.display()))
    };
    w("optimize.csv", csv(problem, log, details).as_bytes())?;
    let b = search::best(log).expect("at least one evaluation");
    let bi = log.iter().position(|e| std::ptr::eq(e, b)).expect("in the log");
    w("best.toml", best_toml(problem, b)?.as_bytes())?;
    let plot = convergence(problem, log, &best_so_far(log, details));
    let svg = render_svg(&plot).map_err(|e| anyhow!("convergence figure: {e}"))?;
    w("convergence.svg", svg.as_bytes())?;
    w(
        "convergence.png",
        &render_png(&plot).map_err(|e| anyhow!("convergence figure: {e}"))?,
    )?;
    // The two runs, side by side on the page.
    let runs = [("start", &log[0], &details[0]), ("best", b, &details[bi])];
    let made: Vec<Result<()>> = std::thread::scope(|s| {
        let handles: Vec<_> = runs
            .iter()
            .map(|(name, e, d)| {
                let dir = staging.path(name);
                s.spawn(move || write_point_run(problem, &e.values, d.worst_case, &dir))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|_| Err(anyhow!("the run panicked"))))
            .collect()
    });
    let html = page(problem, search, log, details, bi, ncases, &svg, &made, staging);
    w("optimize.html", html.as_bytes())?;
    Ok(if b.score.feasible() {
        Outcome::Ok
    } else {
        Outcome::PhysicalFailure
    })
}

/// `optimize.html`.
#[allow(clippy::too_many_arguments)]
fn page(
    problem: &Problem,
    search: &Search,
    log: &[Evaluation],
    details: &[Detail],
    bi: usize,
    ncases: usize,
    convergence_svg: &str,
    made: &[Result<()>],
    staging: &Staging,
) -> String {
    let mut h = String::new();
    let feasible = log.iter().filter(|e| e.score.feasible()).count();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Optimisation of {src}</title>\n<style>\nbody {{ font-family: sans-serif; margin: 2em auto; max-width: 1200px; padding: 0 1em; color: #222; }}\ntable {{ border-collapse: collapse; font-size: 0.9em; }}\nth, td {{ border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: right; }}\nth {{ background: #f0f0f0; }}\ntd.k {{ text-align: left; }}\n.pair {{ display: flex; gap: 1em; }}\n.pair figure {{ flex: 1; margin: 0.5em 0; }}\n.pair img, figure svg {{ width: 100%; height: auto; }}\n</style>\n</head>\n<body>\n<h1>Optimisation of <code>{src}</code></h1>\n",
        src = esc(&problem.source)
    );
    let _ = writeln!(
        h,
        "<p>{} of <code>{}</code> ({} over {} case{}), {:?}, {} evaluations of a budget of {} (seed {}); {} feasible. Every evaluation is in <code>optimize.csv</code>; the best scenario is <code>best.toml</code>.</p>",
        if problem.maximize { "Maximise" } else { "Minimise" },
        esc(&problem.objective),
        match problem.aggregate {
            super::Aggregate::Worst => "worst".to_string(),
            super::Aggregate::Mean => "mean".to_string(),
            super::Aggregate::Percentile(p) => format!("{p}th percentile"),
        },
        ncases,
        if ncases == 1 { "" } else { "s" },
        search.method,
        log.len(),
        search.budget,
        search.seed,
        feasible
    );
    if !problem.cases.is_empty() {
        let c: Vec<String> = problem
            .cases
            .iter()
            .map(|c| format!("<code>{}</code>", esc(c)))
            .collect();
        let _ = writeln!(h, "<p>Cases: {}.</p>", c.join(", "));
    }
    let _ = writeln!(h, "<h2>Starting point and best point (evaluation {bi})</h2>\n<table>\n<tr><th>quantity</th><th>bounds</th><th>start</th><th>best</th></tr>");
    let (s, b) = (&log[0], &log[bi]);
    for (i, p) in problem.params.iter().enumerate() {
        let _ = writeln!(
            h,
            "<tr><td class=\"k\"><code>{}</code></td><td>{} to {}{}</td><td>{}</td><td>{}</td></tr>",
            esc(&p.name()),
            p.bounds.lo,
            p.bounds.hi,
            if p.bounds.log { " (log)" } else { "" },
            s.values[i],
            b.values[i]
        );
    }
    let _ = writeln!(
        h,
        "<tr><td class=\"k\">objective <code>{}</code></td><td></td><td>{}</td><td>{}</td></tr>",
        esc(&problem.objective),
        num(details[0].objective),
        num(details[bi].objective)
    );
    for (k, c) in problem.constraints.iter().enumerate() {
        let _ = writeln!(
            h,
            "<tr><td class=\"k\">constraint <code>{}</code></td><td></td><td>{}</td><td>{}</td></tr>",
            esc(&c.text()),
            num(details[0].constraints[k]),
            num(details[bi].constraints[k])
        );
    }
    let verdict = |e: &Evaluation, d: &Detail| {
        if e.score.feasible() {
            "feasible".to_string()
        } else if d.reason.is_empty() {
            format!("infeasible (violation {})", e.score.violation)
        } else {
            format!("infeasible: {}", esc(&d.reason))
        }
    };
    let _ = writeln!(
        h,
        "<tr><td class=\"k\">verdict</td><td></td><td>{}</td><td>{}</td></tr>\n</table>",
        verdict(s, &details[0]),
        verdict(b, &details[bi])
    );
    let _ = writeln!(h, "<h2>Convergence</h2>\n<figure>{convergence_svg}</figure>");
    let _ = writeln!(
        h,
        "<h2>The runs</h2>\n<p>Left the starting point (<code>start/</code>), right the best point (<code>best/</code>){}, each run as <code>maglev run</code> writes it.</p>",
        if problem.cases.is_empty() { String::new() } else { " at each one's case of worst objective".to_string() }
    );
    for (name, r) in ["start", "best"].iter().zip(made) {
        if let Err(e) = r {
            let _ = writeln!(
                h,
                "<p>The {name} run could not be written: {}</p>",
                esc(&format!("{e:#}"))
            );
        }
    }
    for (fig, caption) in FIGURES {
        let file = format!("{fig}.svg");
        let have = |d: &str| staging.path(d).join(&file).exists();
        if !have("start") && !have("best") {
            continue;
        }
        let _ = writeln!(h, "<h3>{}</h3>\n<div class=\"pair\">", esc(caption));
        for d in ["start", "best"] {
            if have(d) {
                let _ = writeln!(h, "<figure><img src=\"{d}/{file}\" alt=\"{d}: {fig}\"><figcaption>{d}</figcaption></figure>");
            } else {
                let _ = writeln!(h, "<figure><figcaption>{d}: no figure</figcaption></figure>");
            }
        }
        let _ = writeln!(h, "</div>");
    }
    h.push_str("</body>\n</html>\n");
    h
}

/// The printed summary, and the message of an infeasible problem.
pub(super) fn report(
    problem: &Problem,
    log: &[Evaluation],
    details: &[Detail],
    dir: &Path,
    wall: f64,
    quiet: bool,
) {
    let b = search::best(log).expect("at least one evaluation");
    let bi = log.iter().position(|e| std::ptr::eq(e, b)).expect("in the log");
    let values: Vec<String> = problem
        .params
        .iter()
        .zip(&b.values)
        .map(|(p, v)| format!("{} = {v}", p.name()))
        .collect();
    if !b.score.feasible() {
        let d = &details[bi];
        eprintln!(
            "error: no feasible point in {} evaluations; the least infeasible is evaluation {bi}: {} (total violation {}{}); see {}",
            log.len(),
            values.join(", "),
            b.score.violation,
            if d.reason.is_empty() { String::new() } else { format!("; {}", d.reason) },
            dir.join("optimize.csv").display()
        );
        return;
    }
    if quiet {
        return;
    }
    println!(
        "best of {} evaluations (evaluation {bi}): {} = {} (start {})",
        log.len(),
        problem.objective,
        num(details[bi].objective),
        num(details[0].objective)
    );
    for v in values {
        println!("  {v}");
    }
    for (k, c) in problem.constraints.iter().enumerate() {
        println!("  constraint {}: {}", c.text(), num(details[bi].constraints[k]));
    }
    println!("wrote {} in {wall:.1} s", dir.display());
}
