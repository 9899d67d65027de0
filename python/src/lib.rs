//! `maglev._native`: the simulator's library crates (`maglev-core`, `maglev-cli`) seen from
//! Python. Only plain data crosses: scenarios as their text and overrides, results as numpy
//! arrays and the JSON objects of the CLI as dicts. The Python package (`python/maglev/`) wraps
//! these functions in its documented API; every long computation releases the GIL.

use anyhow::anyhow;
use maglev_cli::outcome::Format;
use maglev_cli::ride::{self as cli_ride, Criterion, RideOptions, Signal};
use maglev_cli::scenario::{self, Loaded, ScenarioErrors};
use maglev_cli::sweep::points::{Column, PointRow, Points};
use maglev_cli::{check, commands, limits};
use maglev_core::levitation::OperatingPoint;
use maglev_core::ride::{Axis, LimitCurve};
use maglev_core::simulation::{RunOutput, Simulation};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A problem with a key: `(key or None, reason)`.
type Problem = (Option<String>, String);

/// Raise `maglev.ScenarioError(message, problems, source)`.
fn scenario_error(py: Python<'_>, source: &str, problems: Vec<Problem>) -> PyErr {
    let message = problems
        .iter()
        .map(|(k, r)| match k {
            Some(k) => format!("  {k}: {r}"),
            None => format!("  {r}"),
        })
        .collect::<Vec<_>>()
        .join("\n");
    let message = format!("invalid scenario {source}:\n{message}");
    let made = py
        .import("maglev._errors")
        .and_then(|m| m.getattr("ScenarioError"))
        .and_then(|cls| cls.call1((message.clone(), problems, source)));
    match made {
        Ok(e) => PyErr::from_value(e),
        Err(e) => e,
    }
}

/// The problems of a scenario error: those of [`ScenarioErrors`], a failed `--set` under its
/// key, anything else without a key.
fn problems_of(e: &anyhow::Error, sets: &[String]) -> Vec<Problem> {
    if let Some(se) = e.downcast_ref::<ScenarioErrors>() {
        return se
            .problems
            .iter()
            .map(|(k, r)| (Some(k.clone()), r.clone()))
            .collect();
    }
    let msg = format!("{e:#}").trim_end().to_string();
    for s in sets {
        if let Some(rest) = msg.strip_prefix(&format!("--set {s}: ")) {
            let key = s.split_once('=').map_or(s.as_str(), |(k, _)| k).trim();
            return vec![(Some(key.to_string()), rest.to_string())];
        }
    }
    vec![(None, msg)]
}

/// A `ValueError` with the whole message of `e`.
fn value_error(e: anyhow::Error) -> PyErr {
    PyValueError::new_err(format!("{e:#}").trim_end().to_string())
}

// ---------------------------------------------------------------------------------------------
// Python values to TOML

/// A Python value as a TOML value; `key` names it in the reason of a refusal.
fn to_toml(v: &Bound<'_, PyAny>, key: &str) -> Result<toml::Value, Problem> {
    let bad = |why: String| (Some(key.to_string()), why);
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(
            v.extract::<bool>().map_err(|e: PyErr| bad(e.to_string()))?,
        ));
    }
    if v.is_instance_of::<PyInt>() {
        return v
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| bad(format!("{} does not fit a 64-bit integer", repr(v))));
    }
    if v.is_instance_of::<PyFloat>() {
        let x: f64 = v.extract().map_err(|e: PyErr| bad(e.to_string()))?;
        if !x.is_finite() {
            return Err(bad(format!("{} is not a finite number", repr(v))));
        }
        return Ok(toml::Value::Float(x));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(
            v.extract().map_err(|e: PyErr| bad(e.to_string()))?,
        ));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| bad(format!("table keys must be strings, got {}", repr(&k))))?;
            let sub = format!("{key}.{k}");
            t.insert(k, to_toml(&x, &sub)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut a = Vec::new();
        for (i, x) in v.try_iter().map_err(|e| bad(e.to_string()))?.enumerate() {
            let x = x.map_err(|e| bad(e.to_string()))?;
            a.push(to_toml(&x, &format!("{key}[{i}]"))?);
        }
        return Ok(toml::Value::Array(a));
    }
    // numpy scalars and arrays, and other numbers: through what they convert to.
    if v.hasattr("tolist").unwrap_or(false) {
        let plain = v.call_method0("tolist").map_err(|e| bad(e.to_string()))?;
        if !plain.is(v) {
            return to_toml(&plain, key);
        }
    }
    if v.hasattr("__index__").unwrap_or(false) {
        if let Ok(i) = v.call_method0("__index__") {
            return to_toml(&i, key);
        }
    }
    if v.hasattr("__float__").unwrap_or(false) {
        if let Ok(f) = v.call_method0("__float__") {
            return to_toml(&f, key);
        }
    }
    Err(bad(format!(
        "{} of type {} is not a scenario value (a number, bool, str, list or dict)",
        repr(v),
        v.get_type().name().map_or("?".into(), |n| n.to_string())
    )))
}

fn repr(v: &Bound<'_, PyAny>) -> String {
    v.repr().map_or_else(|_| "<value>".into(), |r| r.to_string())
}

/// `value` as the TOML literal of `--set KEY=VALUE`.
fn literal(v: &toml::Value) -> String {
    match v {
        toml::Value::Table(t) => {
            let items: Vec<String> = t
                .iter()
                .map(|(k, x)| format!("{} = {}", key_literal(k), literal(x)))
                .collect();
            format!("{{ {} }}", items.join(", "))
        }
        toml::Value::Array(a) => format!("[{}]", a.iter().map(literal).collect::<Vec<_>>().join(", ")),
        other => other.to_string(),
    }
}

/// A table key as TOML writes it: bare when it can be, else quoted.
fn key_literal(k: &str) -> String {
    if !k.is_empty()
        && k.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        k.to_string()
    } else {
        toml::Value::String(k.to_string()).to_string()
    }
}

// ---------------------------------------------------------------------------------------------
// JSON to Python

fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(to_py(py, x)?)?;
            }
            l.into_any()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

// ---------------------------------------------------------------------------------------------
// Scenarios

/// A scenario: its TOML text, where it came from, and the `--set` overrides on top.
#[pyclass(module = "maglev._native", frozen)]
#[derive(Clone)]
struct NativeScenario {
    text: String,
    source: String,
    stem: String,
    /// The folder files named in the scenario are relative to (absolute).
    base: PathBuf,
    sets: Vec<String>,
    /// `name` of the validated scenario.
    name: String,
}

fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

impl NativeScenario {
    /// Validate and name a scenario.
    fn new(
        py: Python<'_>,
        text: String,
        source: String,
        stem: String,
        base: PathBuf,
        sets: Vec<String>,
    ) -> PyResult<Self> {
        let mut s = Self {
            text,
            source,
            stem,
            base: absolute(&base),
            sets,
            name: String::new(),
        };
        s.name = s.loaded(py)?.scenario.name;
        Ok(s)
    }

    /// The scenario as `maglev run` loads it; bad input as `ScenarioError`.
    fn loaded(&self, py: Python<'_>) -> PyResult<Loaded> {
        self.try_loaded()
            .map_err(|e| scenario_error(py, &self.source, problems_of(&e, &self.sets)))
    }

    fn try_loaded(&self) -> anyhow::Result<Loaded> {
        scenario::parse_in(&self.text, &self.source, &self.stem, &self.sets, &self.base)
    }
}

#[pymethods]
impl NativeScenario {
    /// The built-in scenario `name` (only "odu": scenarios/odu.toml, as `maglev run` without
    /// --scenario uses it).
    #[staticmethod]
    fn builtin(py: Python<'_>, name: &str) -> PyResult<Self> {
        if name != "odu" {
            return Err(PyValueError::new_err(format!(
                "no built-in scenario `{name}`: the built-in one is \"odu\"; load the others with Scenario.from_file(\"scenarios/NAME.toml\")"
            )));
        }
        let (text, source, stem) = scenario::read_source(None).map_err(value_error)?;
        Self::new(py, text, source, stem, ".".into(), Vec::new())
    }

    /// The scenario file at `path` (files it names are relative to its folder).
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let (text, source, stem) = match scenario::read_source(Some(&path)) {
            Ok(x) => x,
            Err(e) => {
                return Err(scenario_error(
                    py,
                    &path.display().to_string(),
                    vec![(None, format!("{e:#}"))],
                ))
            }
        };
        let base = scenario::base_dir(Some(&path)).to_path_buf();
        Self::new(py, text, source, stem, base, Vec::new())
    }

    /// A scenario from TOML text; `name` is its default name (as a file's stem), `base_dir`
    /// the folder files it names are relative to (default: the current one).
    #[staticmethod]
    #[pyo3(signature = (text, name = "scenario", base_dir = None))]
    fn from_toml(py: Python<'_>, text: String, name: &str, base_dir: Option<PathBuf>) -> PyResult<Self> {
        Self::new(
            py,
            text,
            format!("TOML text ({name})"),
            name.to_string(),
            base_dir.unwrap_or_else(|| ".".into()),
            Vec::new(),
        )
    }

    /// A scenario from a dict of the TOML document's tables.
    #[staticmethod]
    #[pyo3(signature = (d, name = "scenario", base_dir = None))]
    fn from_dict(
        py: Python<'_>,
        d: &Bound<'_, PyDict>,
        name: &str,
        base_dir: Option<PathBuf>,
    ) -> PyResult<Self> {
        let source = format!("dict ({name})");
        let mut table = toml::Table::new();
        let mut problems = Vec::new();
        for (k, v) in d.iter() {
            let Ok(k) = k.extract::<String>() else {
                problems.push((None, format!("top-level keys must be strings, got {}", repr(&k))));
                continue;
            };
            match to_toml(&v, &k) {
                Ok(x) => {
                    table.insert(k, x);
                }
                Err(p) => problems.push(p),
            }
        }
        if !problems.is_empty() {
            return Err(scenario_error(py, &source, problems));
        }
        let text = toml::to_string(&table).map_err(|e| {
            scenario_error(
                py,
                &source,
                vec![(None, format!("cannot write the dict as TOML: {e}"))],
            )
        })?;
        Self::new(
            py,
            text,
            source,
            name.to_string(),
            base_dir.unwrap_or_else(|| ".".into()),
            Vec::new(),
        )
    }

    /// Rebuild from [`NativeScenario::state`] (unpickling), validating again.
    #[staticmethod]
    fn from_state(py: Python<'_>, state: (String, String, String, PathBuf, Vec<String>)) -> PyResult<Self> {
        let (text, source, stem, base, sets) = state;
        Self::new(py, text, source, stem, base, sets)
    }

    /// `(text, source, stem, base_dir, sets)`: everything the scenario is made of.
    fn state(&self) -> (String, String, String, PathBuf, Vec<String>) {
        (
            self.text.clone(),
            self.source.clone(),
            self.stem.clone(),
            self.base.clone(),
            self.sets.clone(),
        )
    }

    /// A copy with more overrides: `(key, value)` pairs of Python values, or `KEY=LITERAL`
    /// strings exactly as `--set` takes them.
    fn with_values(&self, py: Python<'_>, items: Vec<Bound<'_, PyAny>>) -> PyResult<Self> {
        let mut sets = self.sets.clone();
        let mut problems = Vec::new();
        for it in &items {
            if let Ok(s) = it.extract::<String>() {
                sets.push(s);
                continue;
            }
            let (k, v): (Bound<'_, PyAny>, Bound<'_, PyAny>) = it.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "an override is a (key, value) pair or a \"KEY=VALUE\" string, got {}",
                    repr(it)
                ))
            })?;
            let Ok(key) = k.extract::<String>() else {
                problems.push((
                    None,
                    format!("keys are strings such as \"motion.speed\", got {}", repr(&k)),
                ));
                continue;
            };
            match to_toml(&v, &key) {
                Ok(x) => sets.push(format!("{key}={}", literal(&x))),
                Err(p) => problems.push(p),
            }
        }
        if !problems.is_empty() {
            return Err(scenario_error(py, &self.source, problems));
        }
        Self::new(
            py,
            self.text.clone(),
            self.source.clone(),
            self.stem.clone(),
            self.base.clone(),
            sets,
        )
    }

    /// The scenario's name (`name` in the file, else the file's stem).
    #[getter]
    fn name(&self) -> String {
        self.name.clone()
    }
    /// Where the scenario came from.
    #[getter]
    fn source(&self) -> String {
        self.source.clone()
    }
    /// The overrides, as `--set KEY=VALUE` arguments.
    #[getter]
    fn sets(&self) -> Vec<String> {
        self.sets.clone()
    }
    /// The TOML text (without the overrides).
    #[getter]
    fn text(&self) -> String {
        self.text.clone()
    }
    /// The folder files named in the scenario are relative to.
    #[getter]
    fn base_dir(&self) -> PathBuf {
        self.base.clone()
    }
    /// The keys filled in with their default, as `key = value`.
    fn defaults_used(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        Ok(self.loaded(py)?.defaults_used)
    }
}

/// `value` of a Python override as the literal of `--set KEY=VALUE`.
#[pyfunction]
fn toml_literal(py: Python<'_>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    to_toml(value, key)
        .map(|v| literal(&v))
        .map_err(|p| scenario_error(py, "the overrides", vec![p]))
}

// ---------------------------------------------------------------------------------------------
// Runs

/// A finished run: the record, the summary.json object, and what writing its folder needs.
#[pyclass(module = "maglev._native", frozen)]
struct NativeRun {
    loaded: Loaded,
    ops: Vec<OperatingPoint>,
    modes: Value,
    out: RunOutput,
    summary: Value,
    columns: PyOnceLock<Py<PyAny>>,
}

/// Load, refuse, build and run as `maglev run` does, without the GIL; the model's modes JSON.
fn run_loaded(
    loaded: &Loaded,
    allow_unstable: bool,
) -> anyhow::Result<(Vec<OperatingPoint>, Value, RunOutput, Value)> {
    limits::Sizes::of(&loaded.scenario, None, limits::Keep::Record).and_then(|s| s.check(&loaded.source))?;
    let model = commands::build(loaded)?;
    if let Some(e) = commands::maglev_modes(&model).and_then(|vm| commands::instability(vm, &loaded.source)) {
        if !allow_unstable {
            return Err(e);
        }
    }
    let ops = model.operating_points.clone();
    let modes = commands::modes_json(loaded, &model);
    let out = Simulation::new(model).run();
    let (summary, _) = commands::run_summary(loaded, &out, &ops);
    Ok((ops, modes, out, summary))
}

/// Run a scenario (the GIL released while it runs).
#[pyfunction]
#[pyo3(signature = (scenario, allow_unstable = false))]
fn run(py: Python<'_>, scenario: &NativeScenario, allow_unstable: bool) -> PyResult<NativeRun> {
    let loaded = scenario.loaded(py)?;
    let done = py.detach(|| run_loaded(&loaded, allow_unstable));
    let (ops, modes, out, summary) =
        done.map_err(|e| scenario_error(py, &loaded.source, problems_of(&e, &scenario.sets)))?;
    Ok(NativeRun {
        loaded,
        ops,
        modes,
        out,
        summary,
        columns: PyOnceLock::new(),
    })
}

#[pymethods]
impl NativeRun {
    /// `"ok"` or `"failed"`.
    #[getter]
    fn status(&self) -> &'static str {
        if self.out.failure.is_some() {
            "failed"
        } else {
            "ok"
        }
    }
    /// The summary.json object, as a new dict.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.summary)
    }
    /// Column names, in order.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.out.record.channels.iter().map(|c| c.name.clone()).collect()
    }
    /// Unit of every column.
    #[getter]
    fn units(&self) -> Vec<&'static str> {
        self.out.record.channels.iter().map(|c| c.unit).collect()
    }
    /// Meaning of every column.
    #[getter]
    fn meanings(&self) -> Vec<String> {
        self.out
            .record
            .channels
            .iter()
            .map(|c| c.meaning.clone())
            .collect()
    }
    /// Number of rows.
    #[getter]
    fn rows(&self) -> usize {
        self.out.record.rows()
    }
    /// The record as one read-only float64 array of shape (columns, rows): row j is column j,
    /// contiguous. Made once (a transpose without the GIL), then shared.
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let made = self.columns.get_or_try_init(py, || -> PyResult<Py<PyAny>> {
            let rec = &self.out.record;
            let (n, rows) = (rec.channels.len(), rec.rows());
            let t = py.detach(|| {
                let mut t = vec![0.0; n * rows];
                if n > 0 {
                    for (i, row) in rec.data.chunks_exact(n).enumerate() {
                        for (j, v) in row.iter().enumerate() {
                            t[j * rows + i] = *v;
                        }
                    }
                }
                t
            });
            let a = Array2::from_shape_vec((n, rows), t).map_err(|e| PyValueError::new_err(e.to_string()))?;
            let a = a.into_pyarray(py);
            a.getattr("flags")?.setattr("writeable", false)?;
            Ok(a.into_any().unbind())
        })?;
        Ok(made.bind(py).clone())
    }
    /// Write the folder `maglev run` writes; returns where it went.
    #[pyo3(signature = (out, force = false, format = "csv"))]
    fn write(&self, py: Python<'_>, out: PathBuf, force: bool, format: &str) -> PyResult<PathBuf> {
        let format = match format {
            "csv" => Format::Csv,
            "parquet" => Format::Parquet,
            "both" => Format::Both,
            f => {
                return Err(PyValueError::new_err(format!(
                    "format must be \"csv\", \"parquet\" or \"both\", got {f:?}"
                )))
            }
        };
        py.detach(|| {
            commands::write_run(
                &out,
                force,
                &self.loaded,
                &self.out,
                &self.ops,
                &self.modes,
                format,
            )
        })
        .map_err(value_error)
    }
}

// ---------------------------------------------------------------------------------------------
// Modes, check, ride

/// The object of `maglev modes --json`.
#[pyfunction]
fn modes<'py>(py: Python<'py>, scenario: &NativeScenario) -> PyResult<Bound<'py, PyAny>> {
    let loaded = scenario.loaded(py)?;
    let v = py.detach(|| commands::build(&loaded).map(|m| commands::modes_json(&loaded, &m)));
    let v = v.map_err(|e| scenario_error(py, &loaded.source, problems_of(&e, &scenario.sets)))?;
    to_py(py, &v)
}

/// The object of `maglev check --json`.
#[pyfunction]
#[pyo3(signature = (scenario, allow_unstable = false))]
fn check_scenario<'py>(
    py: Python<'py>,
    scenario: &NativeScenario,
    allow_unstable: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let s = scenario.clone();
    let v = py.detach(|| check::check_json(s.try_loaded(), allow_unstable));
    to_py(py, &v)
}

/// A limit curve: a file path, or a dict with `vertices` (and an optional `name`).
fn criterion(c: &Bound<'_, PyAny>, i: usize) -> PyResult<Criterion> {
    if let Ok(d) = c.cast::<PyDict>() {
        let name: String = match d.get_item("name")? {
            Some(n) => n.extract()?,
            None => format!("criterion {}", i + 1),
        };
        let raw: Vec<Vec<f64>> = d
            .get_item("vertices")?
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "criteria[{i}]: a dict criterion needs \"vertices\": [[f_hz, limit_g2_per_hz], ...]"
                ))
            })?
            .extract()
            .map_err(|_| {
                PyValueError::new_err(format!(
                    "criteria[{i}].vertices: expected pairs of numbers [f_hz, limit_g2_per_hz]"
                ))
            })?;
        let mut vertices = Vec::with_capacity(raw.len());
        for (k, v) in raw.iter().enumerate() {
            match v.as_slice() {
                [f, g] => vertices.push((*f, *g)),
                _ => {
                    return Err(PyValueError::new_err(format!(
                    "criteria[{i}].vertices[{k}]: expected a pair [f_hz, limit_g2_per_hz], got {} numbers",
                    v.len()
                )))
                }
            }
        }
        let curve = LimitCurve::new(name, vertices)
            .map_err(|e| PyValueError::new_err(format!("criteria[{i}]: {e}")))?;
        return Ok(Criterion {
            curve,
            source: format!("criteria[{i}]"),
        });
    }
    let path: PathBuf = c.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "criteria[{i}]: a limit-curve file path or a dict with \"vertices\", got {}",
            repr(c)
        ))
    })?;
    cli_ride::load_criterion_file(&path).map_err(value_error)
}

/// The object of `maglev ride --json` for an acceleration record (m/s2).
#[pyfunction]
#[pyo3(signature = (accel, rate = None, time = None, criteria = Vec::new(), axis = "vertical", window = "hann", segment = None, overlap = 0.5))]
#[allow(clippy::too_many_arguments)]
fn ride<'py>(
    py: Python<'py>,
    accel: PyReadonlyArray1<'py, f64>,
    rate: Option<f64>,
    time: Option<PyReadonlyArray1<'py, f64>>,
    criteria: Vec<Bound<'py, PyAny>>,
    axis: &str,
    window: &str,
    segment: Option<f64>,
    overlap: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let values = accel.as_slice()?.to_vec();
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "accel[{i}] = {} is not a finite number",
            values[i]
        )));
    }
    let (fs, rate_source) = match (rate, &time) {
        (Some(_), Some(_)) => return Err(PyValueError::new_err("give rate or time, not both")),
        (Some(r), None) => {
            if !(r.is_finite() && r > 0.0) {
                return Err(PyValueError::new_err(format!(
                    "rate must be a positive number of Hz, got {r}"
                )));
            }
            (r, format!("rate={} Hz", maglev_core::ride::compact_number(r)))
        }
        (None, Some(t)) => {
            let t = t.as_slice()?;
            if t.len() != values.len() {
                return Err(PyValueError::new_err(format!(
                    "time has {} samples, accel {}",
                    t.len(),
                    values.len()
                )));
            }
            let fs = cli_ride::record::sample_rate_from_times(t)
                .map_err(|(i, why)| PyValueError::new_err(format!("time[{i}]: {why}")))?;
            (fs, "the time array".to_string())
        }
        (None, None) => {
            return Err(PyValueError::new_err(
                "give the sample rate (rate=HZ) or the times (time=array)",
            ))
        }
    };
    let axis = match axis {
        "vertical" => Axis::Vertical,
        "lateral" => Axis::Lateral,
        a => {
            return Err(PyValueError::new_err(format!(
                "axis must be \"vertical\" or \"lateral\", got {a:?}"
            )))
        }
    };
    let window = cli_ride::parse_window(window).ok_or_else(|| {
        PyValueError::new_err(format!(
            "window must be \"hann\", \"hamming\" or \"rectangular\", got {window:?}"
        ))
    })?;
    if !(overlap.is_finite() && (0.0..1.0).contains(&overlap)) {
        return Err(PyValueError::new_err(format!(
            "overlap must be a fraction in [0, 1), got {overlap}"
        )));
    }
    if let Some(s) = segment {
        if !(s.is_finite() && s > 0.0) {
            return Err(PyValueError::new_err(format!(
                "segment must be a positive number of seconds, got {s}"
            )));
        }
    }
    let criteria = criteria
        .iter()
        .enumerate()
        .map(|(i, c)| criterion(c, i))
        .collect::<PyResult<Vec<_>>>()?;
    let signal = Signal {
        values,
        fs,
        rate_source: rate_source.clone(),
    };
    let opts = RideOptions {
        window,
        segment_s: segment,
        overlap,
    };
    let v = py.detach(|| -> anyhow::Result<Value> {
        let a = cli_ride::assess_signal(&signal, axis, &opts, &criteria, "segment")?;
        let mut v = serde_json::json!({"rate_source": rate_source, "hints": cli_ride::record_hints(&a)});
        if let (Value::Object(m), Value::Object(extra)) =
            (&mut v, cli_ride::assessment_json(&a, &criteria, true))
        {
            m.extend(extra);
        }
        Ok(v)
    });
    to_py(py, &v.map_err(value_error)?)
}

// ---------------------------------------------------------------------------------------------
// Sweeps

/// A sweep's grid over a scenario, checked as `maglev sweep` checks it.
#[pyclass(module = "maglev._native", frozen)]
struct NativeSweep {
    points: Points,
}

#[pymethods]
impl NativeSweep {
    /// The grid of `vary` (`--vary KEY=SPEC` strings) over `scenario`.
    #[new]
    #[pyo3(signature = (scenario, vary, allow_unstable = false))]
    fn new(
        py: Python<'_>,
        scenario: &NativeScenario,
        vary: Vec<String>,
        allow_unstable: bool,
    ) -> PyResult<Self> {
        let s = scenario;
        let points = Points::new(
            s.text.clone(),
            s.source.clone(),
            s.stem.clone(),
            s.base.clone(),
            s.sets.clone(),
            &vary,
            allow_unstable,
        );
        // A key or value the scenario refuses is named as the CLI names it (`--vary KEY: value V: ...`).
        points.map(|points| Self { points }).map_err(|e| {
            scenario_error(
                py,
                &s.source,
                vec![(vary_key(&e, &vary), format!("{e:#}").trim_end().to_string())],
            )
        })
    }

    /// Number of grid points.
    fn __len__(&self) -> usize {
        self.points.len()
    }

    /// The varied keys in order.
    fn keys(&self) -> Vec<String> {
        self.points.keys()
    }

    /// Run the points `runs` on `jobs` threads (GIL released); their rows as JSON strings.
    #[pyo3(signature = (runs, jobs = None))]
    fn run_many(&self, py: Python<'_>, runs: Vec<usize>, jobs: Option<u16>) -> PyResult<Vec<String>> {
        let rows = py
            .detach(|| self.points.run_many(&runs, jobs))
            .map_err(value_error)?;
        Ok(rows.iter().map(PointRow::to_json).collect())
    }

    /// The table from every point's row: `[(name, kind, values)]` in column order, `kind` one
    /// of "int", "double", "bool", "text" and `None` for an empty cell; `partial` allows
    /// missing points (the rows present, in grid order).
    #[pyo3(signature = (rows, partial = false))]
    fn table<'py>(&self, py: Python<'py>, rows: Vec<String>, partial: bool) -> PyResult<Bound<'py, PyList>> {
        let rows = rows
            .iter()
            .map(|r| PointRow::from_json(r))
            .collect::<anyhow::Result<Vec<_>>>()
            .map_err(value_error)?;
        let table = if partial {
            self.points.partial_table(rows)
        } else {
            self.points.table(rows)
        }
        .map_err(value_error)?;
        let out = PyList::empty(py);
        for (name, col) in table.columns() {
            let (kind, values) = match col {
                Column::Int(v) => ("int", v.into_pyobject(py)?.into_any()),
                Column::Double(v) => ("double", v.into_pyobject(py)?.into_any()),
                Column::Bool(v) => ("bool", v.into_pyobject(py)?.into_any()),
                Column::Text(v) => ("text", v.into_pyobject(py)?.into_any()),
            };
            out.append((name, kind, values))?;
        }
        Ok(out)
    }

    /// The table as `sweep.csv` holds it, byte for byte.
    fn csv(&self, rows: Vec<String>) -> PyResult<String> {
        let rows = rows
            .iter()
            .map(|r| PointRow::from_json(r))
            .collect::<anyhow::Result<Vec<_>>>()
            .map_err(value_error)?;
        Ok(self.points.table(rows).map_err(value_error)?.csv())
    }
}

/// The `--vary` key an error is about, when the message names one.
fn vary_key(e: &anyhow::Error, vary: &[String]) -> Option<String> {
    let msg = format!("{e:#}");
    vary.iter()
        .flat_map(|v| {
            v.split(';')
                .filter_map(|p| p.split_once('=').map(|(k, _)| k.trim().to_string()))
        })
        .find(|k| msg.contains(&format!("--vary {k}")))
}

/// The run number and status of a row (JSON) from [`NativeSweep::run_many`].
#[pyfunction]
fn row_info(row: &str) -> PyResult<(usize, String)> {
    let r = PointRow::from_json(row).map_err(value_error)?;
    Ok((r.run(), r.status().to_string()))
}

// ---------------------------------------------------------------------------------------------
// Benchmarks

/// Wall times (s) of `repeats` runs of `scenario` by the library alone, as `maglev.run` does them
/// (load, build, check, run, summary), without Python in between: the reference of
/// `python/benchmarks/bench.py`.
#[pyfunction]
fn bench_library_run(py: Python<'_>, scenario: &NativeScenario, repeats: usize) -> PyResult<Vec<f64>> {
    let s = scenario.clone();
    py.detach(|| {
        (0..repeats)
            .map(|_| {
                let t = std::time::Instant::now();
                let l = s.try_loaded()?;
                let r = run_loaded(&l, false)?;
                std::hint::black_box(r);
                Ok(t.elapsed().as_secs_f64())
            })
            .collect::<anyhow::Result<Vec<f64>>>()
    })
    .map_err(|e: anyhow::Error| value_error(anyhow!("{e:#}")))
}

/// The simulator's library crates for the `maglev` Python package.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Ctrl-C belongs to Python (a KeyboardInterrupt in a notebook), not to the output folders.
    maglev_cli::output::leave_signals_to_host();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<NativeScenario>()?;
    m.add_class::<NativeRun>()?;
    m.add_class::<NativeSweep>()?;
    m.add_function(wrap_pyfunction!(toml_literal, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add_function(wrap_pyfunction!(check_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(ride, m)?)?;
    m.add_function(wrap_pyfunction!(row_info, m)?)?;
    m.add_function(wrap_pyfunction!(bench_library_run, m)?)?;
    Ok(())
}
