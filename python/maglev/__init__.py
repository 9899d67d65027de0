"""EMS maglev vehicle / flexible guideway dynamic interaction, from Python.

The same Rust library as the ``maglev`` command (no copy of the physics)::

    import maglev
    sc = maglev.Scenario.builtin("odu").with_set({"motion.speed": 25.0})
    res = maglev.run(sc)                    # releases the GIL while it runs
    res.status, res.failure, res.summary    # summary: the dict of summary.json
    res.timeseries["gap_1"]                 # numpy arrays, one per column, no copies
    df = res.to_pandas()
    table = maglev.sweep(sc, vary={"motion.speed": [15, 20, 25]}, jobs=2)
    res.write("out/odu")                    # the files `maglev run` writes

Units are SI throughout (m, s, N, A, m/s2). Bad input raises :class:`ScenarioError` with
every problem and its key; a physical failure (a gap closing, a current limit) is not an
exception: the result's status is ``"failed"`` and ``failure`` says why. Studies across
machines: :mod:`maglev.dask`.
"""

from __future__ import annotations

import difflib
import os
import pathlib
import warnings
from collections.abc import Iterable, Iterator, Mapping
from typing import TYPE_CHECKING, Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._errors import MaglevWarning, ScenarioError
from ._table import frame as _frame
from ._table import vary_specs

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    import polars

__version__: str = _native.__version__

__all__ = [
    "Scenario",
    "RunResult",
    "Timeseries",
    "ScenarioError",
    "MaglevWarning",
    "run",
    "modes",
    "check",
    "ride",
    "sweep",
    "vary_specs",
]

PathLike = Union[str, "os.PathLike[str]"]


def _path(p: PathLike) -> str:
    return os.fspath(p)


class Scenario:
    """A scenario: TOML text (a file, the built-in ODU case, a string or a dict) and overrides.

    Immutable: :meth:`with_set` returns a new scenario. Every constructor validates at once
    and raises :class:`ScenarioError` listing every problem with its key. Scenarios pickle
    (their text and overrides), so they travel to Dask workers.
    """

    __slots__ = ("_native",)

    def __init__(self, native: Any) -> None:
        # Use the class methods; this wraps a validated native scenario.
        self._native = native

    @classmethod
    def builtin(cls, name: str = "odu") -> "Scenario":
        """The built-in scenario: ``"odu"``, the Old Dominion University vehicle of the paper
        (``scenarios/odu.toml``, what ``maglev run`` runs without ``--scenario``)."""
        return cls(_native.NativeScenario.builtin(name))

    @classmethod
    def from_file(cls, path: PathLike) -> "Scenario":
        """A scenario file (TOML); files it names (criterion curves, surface tables) are
        relative to its folder."""
        return cls(_native.NativeScenario.from_file(_path(path)))

    @classmethod
    def from_toml(cls, text: str, name: str = "scenario", base_dir: Optional[PathLike] = None) -> "Scenario":
        """A scenario from TOML text. ``name`` is its default name (a file's stem) and
        ``base_dir`` the folder files it names are relative to (default: the current one)."""
        if not isinstance(text, str):
            raise TypeError(f"text: expected the TOML text as a str, got {type(text).__name__}")
        return cls(_native.NativeScenario.from_toml(text, name, None if base_dir is None else _path(base_dir)))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], name: str = "scenario", base_dir: Optional[PathLike] = None) -> "Scenario":
        """A scenario from a dict shaped like the TOML document: ``{"motion": {"speed": 20.0},
        "vehicle": {...}, ...}`` (the keys of ``maglev keys``)."""
        if not isinstance(d, Mapping):
            raise TypeError(f"d: expected a dict of the scenario's tables, got {type(d).__name__}")
        return cls(_native.NativeScenario.from_dict(dict(d), name, None if base_dir is None else _path(base_dir)))

    def with_set(self, overrides: Union[Mapping[str, Any], Iterable[str]]) -> "Scenario":
        """A copy with overrides, the keys and values of ``--set``: ``{"motion.speed": 25.0,
        "guideway.support": "simply_supported", "vehicle.springs[*].damping_ratio": 0.05}``,
        or ``"KEY=LITERAL"`` strings exactly as ``--set`` takes them. Values are numbers,
        bools, strings, lists (``"guideway.spans": [27.0, 27.0]``) or dicts; NaN and
        infinities are refused, as are unknown keys and values of the wrong type
        (:class:`ScenarioError` naming each key)."""
        if isinstance(overrides, Mapping):
            items: List[Any] = list(overrides.items())
        elif isinstance(overrides, str):
            items = [overrides]
        else:
            items = list(overrides)
        return Scenario(self._native.with_values(items))

    @property
    def name(self) -> str:
        """The scenario's name (its ``name`` key, else the file's stem)."""
        return str(self._native.name)

    @property
    def source(self) -> str:
        """Where the scenario came from (a path, "built-in ODU scenario ...", "dict (...)")."""
        return str(self._native.source)

    @property
    def sets(self) -> List[str]:
        """The overrides so far, as ``--set KEY=VALUE`` arguments."""
        return list(self._native.sets)

    @property
    def text(self) -> str:
        """The TOML text, without the overrides."""
        return str(self._native.text)

    @property
    def base_dir(self) -> pathlib.Path:
        """The folder files named in the scenario are relative to."""
        return pathlib.Path(self._native.base_dir)

    @property
    def defaults_used(self) -> List[str]:
        """The keys left out and given their default, as ``key = value``."""
        return list(self._native.defaults_used())

    def __reduce__(self) -> Tuple[Any, Tuple[Any, ...]]:
        return (_restore_scenario, (self._native.state(),))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Scenario) and self._native.state() == other._native.state()

    def __hash__(self) -> int:
        text, source, stem, base, sets = self._native.state()
        return hash((text, source, stem, str(base), tuple(sets)))

    def __repr__(self) -> str:
        sets = f", sets={self.sets!r}" if self.sets else ""
        return f"<maglev.Scenario {self.name!r} from {self.source}{sets}>"


def _restore_scenario(state: Tuple[Any, ...]) -> Scenario:
    return Scenario(_native.NativeScenario.from_state(tuple(state)))


class Timeseries(Mapping):  # type: ignore[type-arg]
    """A run's time series: one read-only float64 numpy array per column, by name.

    The columns are rows of one (columns x rows) block, :attr:`array`, made once from the
    run's record: ``ts["gap_1"]`` is a view of it, not a copy. Names and units as in
    ``timeseries.csv`` (``time`` in s, ``gap_j`` in m, ``body_accel`` in m/s2, ...).
    """

    __slots__ = ("_array", "_index", "_names", "_units", "_meanings")

    def __init__(self, array: np.ndarray, names: Sequence[str], units: Sequence[str], meanings: Sequence[str]) -> None:
        self._array = array
        self._names = list(names)
        self._index = {n: i for i, n in enumerate(self._names)}
        self._units = dict(zip(self._names, units))
        self._meanings = dict(zip(self._names, meanings))

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self._array[self._index[name]]  # type: ignore[no-any-return]
        except KeyError:
            close = difflib.get_close_matches(str(name), self._names, n=3)
            hint = f"; did you mean {', '.join(close)}?" if close else ""
            raise KeyError(f"no column {name!r} in this run's time series{hint}") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)

    @property
    def array(self) -> np.ndarray:
        """All columns as one read-only (columns x rows) float64 array, in column order."""
        return self._array

    @property
    def names(self) -> List[str]:
        """Column names, in order."""
        return list(self._names)

    @property
    def units(self) -> Dict[str, str]:
        """The unit of every column (``"m"``, ``"m/s2"``, ``"A"``, ...)."""
        return dict(self._units)

    @property
    def meanings(self) -> Dict[str, str]:
        """What every column measures (``"air gap of magnet 3"``)."""
        return dict(self._meanings)

    def __repr__(self) -> str:
        return f"<maglev.Timeseries {len(self._names)} columns x {self._array.shape[1]} rows>"


class RunResult:
    """The result of :func:`run`: status, failure, summary, time series, and its files.

    A run that failed physically is a result too, ``status == "failed"``, with what was
    recorded up to the failure (as ``maglev run`` writes it).
    """

    __slots__ = ("_native", "_summary", "_timeseries", "scenario")

    def __init__(self, native: Any, scenario: Scenario) -> None:
        self._native = native
        self._summary: Dict[str, Any] = native.summary
        self._timeseries: Optional[Timeseries] = None
        self.scenario = scenario
        """The scenario that was run."""

    @property
    def status(self) -> str:
        """``"ok"``, or ``"failed"`` when the run stopped on a physical failure."""
        return str(self._native.status)

    @property
    def failure(self) -> Optional[Dict[str, Any]]:
        """``None``, or why and where the run failed: ``time`` (s), ``position`` (m),
        ``magnet`` (from 1, or None), ``quantity``, ``value`` and ``reason``."""
        return self._summary.get("failure")

    @property
    def summary(self) -> Dict[str, Any]:
        """The object of ``summary.json`` (the dict itself: a copy is yours to change)."""
        return self._summary

    @property
    def timeseries(self) -> Timeseries:
        """The time series, one numpy array per column (made on first use, then shared)."""
        if self._timeseries is None:
            n = self._native
            self._timeseries = Timeseries(n.columns(), n.names, n.units, n.meanings)
        return self._timeseries

    @property
    def units(self) -> Dict[str, str]:
        """The unit of every column."""
        return dict(zip(self._native.names, self._native.units))

    def to_pandas(self) -> "pandas.DataFrame":
        """The time series as a pandas DataFrame, one column per channel (the columns of
        ``timeseries.csv``), over the shared block (no copy of the data where pandas allows)."""
        import pandas as pd

        ts = self.timeseries
        return pd.DataFrame(ts.array.T, columns=ts.names, copy=False)

    def to_polars(self) -> "polars.DataFrame":
        """The time series as a polars DataFrame (needs ``polars``)."""
        try:
            import polars as pl
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("RunResult.to_polars needs polars: pip install polars") from e
        ts = self.timeseries
        return pl.DataFrame({n: ts[n] for n in ts.names})

    def write(self, out: PathLike, *, force: bool = False, format: str = "csv") -> pathlib.Path:
        """Write the folder ``maglev run --out OUT`` writes, byte for byte the same files:
        ``timeseries.csv`` (or ``.parquet``, or both: ``format``), ``summary.json``,
        ``psd.csv``, the figures, ``report.html`` and the manifest. A folder that is not a
        previous result is not replaced unless ``force``. Returns where the result went (``OUT``,
        or ``OUT.1``, ... when another process wrote ``OUT`` meanwhile)."""
        return pathlib.Path(self._native.write(_path(out), force, format))

    def __repr__(self) -> str:
        return f"<maglev.RunResult {self.scenario.name!r} status={self.status!r}, {self._native.rows} rows>"


def _scenario(sc: Any, what: str = "scenario") -> Scenario:
    if not isinstance(sc, Scenario):
        raise TypeError(f"{what}: expected a maglev.Scenario, got {type(sc).__name__}")
    return sc


def run(scenario: Scenario, *, allow_unstable: bool = False) -> RunResult:
    """Simulate a scenario, as ``maglev run`` does, without writing anything.

    The GIL is released while the model is built and run, so threads run scenarios in
    parallel. A scenario the simulator refuses (invalid, too large, or with an unstable
    levitation loop unless ``allow_unstable``) raises :class:`ScenarioError`; settings that
    make a result suspect are issued as :class:`MaglevWarning` (and listed in the summary).
    """
    sc = _scenario(scenario)
    res = RunResult(_native.run(sc._native, bool(allow_unstable)), sc)
    for w in res.summary.get("warnings") or []:
        warnings.warn(f"{w.get('key')}: {w.get('message')}", MaglevWarning, stacklevel=2)
    return res


def modes(scenario: Scenario) -> Dict[str, Any]:
    """The object of ``maglev modes --json``: guideway frequencies (Hz) with the closed form
    and the paper's Table 2, and for a maglev the vehicle modes, the stability verdict and the
    levitation figures of every magnet."""
    return dict(_native.modes(_scenario(scenario)._native))


def check(scenario: Scenario, *, allow_unstable: bool = False) -> Dict[str, Any]:
    """The object of ``maglev check --json``: ``"valid": True`` with the derived figures,
    defaults and warnings; or ``"valid": False`` with ``problems`` (each ``key``, ``reason``),
    e.g. for a scenario too large to run or an unstable loop without ``allow_unstable``."""
    return dict(_native.check_scenario(_scenario(scenario)._native, bool(allow_unstable)))


def _floats(x: Any, what: str) -> np.ndarray:
    try:
        a = np.ascontiguousarray(x, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise TypeError(f"{what}: expected a sequence of numbers ({e})") from None
    if a.ndim != 1:
        raise ValueError(f"{what}: expected one dimension, got shape {a.shape}")
    return a


def ride(
    accel: Any,
    *,
    rate: Optional[float] = None,
    time: Any = None,
    criteria: Sequence[Union[PathLike, Mapping[str, Any]]] = (),
    axis: str = "vertical",
    window: str = "hann",
    segment: Optional[float] = None,
    overlap: float = 0.5,
) -> Dict[str, Any]:
    """Ride quality of an acceleration record in m/s2 (gravity removed): the object of
    ``maglev ride --json`` (peak against 0.05 g, RMS, Welch PSD in g2/Hz, ISO 2631-1 weighted
    RMS, Sperling index, PSD limit curves, verdicts, hints).

    Give the sample rate ``rate`` (Hz) or the sample times ``time`` (s, evenly spaced).
    ``criteria`` are limit-curve CSV files or dicts ``{"name": ..., "vertices": [[f_hz,
    limit_g2_per_hz], ...]}``. ``axis`` is ``"vertical"`` or ``"lateral"``; ``window``,
    ``segment`` (s) and ``overlap`` are the Welch settings of ``maglev ride``.
    """
    a = _floats(accel, "accel")
    t = None if time is None else _floats(time, "time")
    crit = [c if isinstance(c, Mapping) else _path(c) for c in criteria]
    crit = [dict(c) if isinstance(c, Mapping) else c for c in crit]
    return dict(_native.ride(a, rate, t, crit, axis, window, segment, overlap))


def sweep(
    scenario: Scenario,
    vary: Mapping[Any, Any],
    *,
    jobs: Optional[int] = None,
    allow_unstable: bool = False,
) -> "pandas.DataFrame":
    """Run a grid of scenarios and tabulate every run's summary: the table of ``maglev
    sweep`` (``sweep.csv``), one row per run in grid order, typed as ``sweep.parquet``.

    ``vary`` maps scenario keys to their values (see :func:`vary_specs`):
    ``{"motion.speed": [15, 20, 25]}``, ``{"motion.speed": "15:35:1"}``. Runs that fail
    physically or are invalid are rows with their ``status`` and ``reason``. ``jobs``
    threads run the points (default: one per core), without the GIL. For many machines see
    :func:`maglev.dask.sweep`.
    """
    sc = _scenario(scenario)
    if jobs is not None and (not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 1):
        raise ValueError(f"jobs: expected a positive integer, got {jobs!r}")
    grid = _native.NativeSweep(sc._native, vary_specs(vary), bool(allow_unstable))
    rows = grid.run_many(list(range(len(grid))), None if jobs is None else min(jobs, 65535))
    return _frame(grid.table(rows))


def __getattr__(name: str) -> Any:
    # `maglev.dask` without importing dask with the package.
    if name == "dask":
        import importlib

        return importlib.import_module(".dask", __name__)
    raise AttributeError(f"module 'maglev' has no attribute {name!r}")
