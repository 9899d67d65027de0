"""Sweeps across machines on Dask: every grid point a task on any ``dask.distributed`` cluster.

::

    from dask.distributed import Client, LocalCluster
    import maglev, maglev.dask

    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        table = maglev.dask.sweep(maglev.Scenario.builtin(), {"motion.speed": "15:35:1"}, client=client)

The table is the one of :func:`maglev.sweep` and ``maglev sweep`` (the same code runs each
point; identical values, grid order). Every worker needs the ``maglev`` package and the files
the scenario names, at the same absolute path (a shared file system on a cluster).

When the cluster goes away mid-sweep (a client closed, the scheduler lost, workers killed
beyond Dask's retries, Ctrl-C), :class:`SweepInterrupted` is raised with the completed points
(``.completed``, ``.table``, and the ``save`` file when given); pass them back as
``completed=`` to run only the rest. A partial table is never returned as if complete.
"""

from __future__ import annotations

import functools
import json
import os
import pathlib
import uuid
from typing import TYPE_CHECKING, Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from . import Scenario, _native, _scenario
from ._table import frame, vary_specs

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    from distributed import Client

__all__ = ["sweep", "SweepInterrupted"]

#: First line of a ``save`` file: what it belongs to.
_SAVE_FORMAT = "maglev-dask-sweep-rows/1"

Completed = Union[Mapping[int, str], "os.PathLike[str]", str]


class SweepInterrupted(RuntimeError):
    """A Dask sweep that could not finish: the cluster went away, a task was lost beyond
    Dask's retries, or it was interrupted.

    ``completed`` maps run numbers to their rows (pass it back as ``completed=`` to run only
    the rest), ``missing`` lists the runs not done, ``table`` is the DataFrame of the
    completed rows alone (in grid order; not the sweep's table), ``saved`` the ``save`` file
    holding them (or None), and ``__cause__`` the error that stopped the sweep.
    """

    completed: Dict[int, str]
    missing: List[int]
    saved: Optional[pathlib.Path]

    def __init__(self, message: str, completed: Dict[int, str], missing: List[int], table: Any, saved: Optional[pathlib.Path]) -> None:
        super().__init__(message)
        self.completed = completed
        self.missing = missing
        self.table = table
        self.saved = saved


def _state(sc: Scenario) -> Tuple[str, str, str, str, Tuple[str, ...]]:
    text, source, stem, base, sets = sc._native.state()
    return (text, source, stem, os.fspath(base), tuple(sets))


@functools.lru_cache(maxsize=8)
def _grid(state: Tuple[str, str, str, str, Tuple[str, ...]], specs: Tuple[str, ...], allow_unstable: bool) -> Any:
    # One per worker process and sweep: the grid and its checks are made once, not per task.
    return _native.NativeSweep(_native.NativeScenario.from_state(state), list(specs), allow_unstable)


def _run_points(state: Tuple[str, str, str, str, Tuple[str, ...]], specs: Tuple[str, ...], allow_unstable: bool, runs: Tuple[int, ...]) -> List[str]:
    """The task: rows (JSON) of grid points ``runs``, on one thread of the worker."""
    return list(_grid(state, specs, allow_unstable).run_many(list(runs), 1))


def _auto_points_per_task(client: Any, points: int) -> int:
    """About four tasks per worker thread; one point a task on a cluster without workers."""
    try:
        threads = sum(client.nthreads().values())
    except Exception:  # an unusual client: the finest scheduling
        threads = 0
    if threads <= 0:
        return 1
    return max(1, -(-points // (4 * threads)))


def _fingerprint(state: Tuple[Any, ...], specs: Sequence[str], allow_unstable: bool) -> str:
    import hashlib

    h = hashlib.sha256(json.dumps([list(state[:2]), state[2], state[4], list(specs), allow_unstable]).encode())
    h.update(state[0].encode())
    return h.hexdigest()


def _read_saved(path: pathlib.Path, fingerprint: str) -> Dict[int, str]:
    rows: Dict[int, str] = {}
    with open(path, encoding="utf-8") as f:
        head = f.readline()
        try:
            meta = json.loads(head)
        except json.JSONDecodeError:
            meta = None
        if not isinstance(meta, dict) or meta.get("format") != _SAVE_FORMAT:
            raise ValueError(f"completed={os.fspath(path)!r}: not a file written by maglev.dask.sweep(save=...)")
        if meta.get("fingerprint") != fingerprint:
            raise ValueError(
                f"completed={os.fspath(path)!r}: its rows belong to another scenario or grid (fingerprint differs)"
            )
        for line in f:
            line = line.strip()
            if line:
                run, _ = _native.row_info(line)
                rows[run] = line
    return rows


def sweep(
    scenario: Scenario,
    vary: Mapping[Any, Any],
    client: Optional["Client"] = None,
    *,
    allow_unstable: bool = False,
    points_per_task: Optional[int] = None,
    completed: Optional[Completed] = None,
    save: Optional[Union[str, "os.PathLike[str]"]] = None,
    on_point: Optional[Callable[[int, str], None]] = None,
) -> "pandas.DataFrame":
    """Run the grid of ``vary`` over ``scenario`` as Dask tasks on ``client``'s cluster.

    Returns the table of ``maglev sweep`` (and of :func:`maglev.sweep`): one row per grid
    point in grid order, identical values. ``client`` defaults to the current Dask client.
    The grid is checked whole before anything is submitted (:class:`maglev.ScenarioError`).

    ``points_per_task`` grid points make one task; by default as many as make about four
    tasks per worker thread of the cluster when the sweep starts (one per task if it has no
    worker yet): a task costs the scheduler a few milliseconds, an ODU run about 30 ms. Give
    it explicitly on an adaptive cluster that grows after the start (1: the finest scheduling). ``save`` names a file that receives every completed row
    as it arrives (JSON lines), so that even a crash of this process keeps them;
    ``completed`` (a dict from :attr:`SweepInterrupted.completed`, or such a file) holds rows
    already done, which are not run again. ``on_point(run, status)`` is called after each
    completed point, in completion order.

    Raises :class:`SweepInterrupted` with the completed points when the sweep cannot finish.
    """
    from distributed import as_completed, get_client

    sc = _scenario(scenario)
    if points_per_task is not None and (
        not isinstance(points_per_task, int) or isinstance(points_per_task, bool) or points_per_task < 1
    ):
        raise ValueError(f"points_per_task: expected a positive integer, got {points_per_task!r}")
    specs = tuple(vary_specs(vary))
    grid = _native.NativeSweep(sc._native, list(specs), bool(allow_unstable))
    n = len(grid)
    state = _state(sc)
    fp = _fingerprint(state, specs, bool(allow_unstable))
    rows: Dict[int, str] = {}
    if isinstance(completed, Mapping):
        for run, row in completed.items():
            got, _ = _native.row_info(row)
            if got != run or not 0 <= run < n:
                raise ValueError(f"completed: entry {run!r} is not a row of this grid")
            rows[run] = row
    elif completed is not None:
        rows.update(_read_saved(pathlib.Path(completed), fp))
    saved = None if save is None else pathlib.Path(save)
    out = None
    if saved is not None:
        out = open(saved, "w", encoding="utf-8")
        out.write(json.dumps({"format": _SAVE_FORMAT, "fingerprint": fp, "runs": n}) + "\n")
        for row in rows.values():
            out.write(row + "\n")
        out.flush()
    todo = [r for r in range(n) if r not in rows]
    cause: Optional[BaseException] = None
    futures: List[Any] = []
    try:
        if todo:
            if client is None:
                client = get_client()
            tag = uuid.uuid4().hex[:12]
            per = points_per_task or _auto_points_per_task(client, len(todo))
            chunks = [tuple(todo[i : i + per]) for i in range(0, len(todo), per)]
            futures = [
                client.submit(_run_points, state, specs, bool(allow_unstable), c, key=f"maglev-sweep-{tag}-{c[0]}", pure=False)
                for c in chunks
            ]
            for fut in as_completed(futures):
                try:
                    got = fut.result()
                except BaseException as e:  # the cluster's errors: cancelled, lost, killed
                    cause = e
                    break
                for row in got:
                    run, status = _native.row_info(row)
                    rows[run] = row
                    if out is not None:
                        out.write(row + "\n")
                        out.flush()
                    if on_point is not None:
                        on_point(run, status)
    except BaseException as e:  # KeyboardInterrupt, a closed client, an on_point that raised
        cause = e
    finally:
        if out is not None:
            out.close()
    missing = [r for r in range(n) if r not in rows]
    if cause is not None or missing:
        for f in futures:
            try:
                f.cancel()
            except Exception:  # the client may be gone already
                pass
        why = f"{type(cause).__name__}: {cause}" if cause is not None else "the cluster returned no result for them"
        where = f"; they are also in {os.fspath(saved)}" if saved is not None else ""
        partial = frame(grid.table(list(rows.values()), True)) if rows else None
        err = SweepInterrupted(
            f"the Dask sweep stopped with {len(rows)} of {n} points done ({why}): the completed points are in "
            f".completed and .table{where}; pass completed= to run the {len(missing)} missing",
            dict(sorted(rows.items())),
            missing,
            partial,
            saved,
        )
        raise err from cause
    return frame(grid.table(list(rows.values())))
