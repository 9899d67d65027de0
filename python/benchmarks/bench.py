"""Timings of the Python package against the library and the CLI (BENCHMARKS.md, issue 17).

    target/python-venv/bin/python python/benchmarks/bench.py [--points 200] [--repeats 30] [--rounds 3]

1. `maglev.run` of the ODU scenario against the library's own time for the same work (load,
   build, stability check, run, summary: `_native.bench_library_run`, Rust alone), interleaved,
   medians. Target: within 5 %.
2. The time series to numpy: the first `res.timeseries` of a fresh result (the transpose into
   one column-major block and its wrapping). Target: under 5 ms.
3. Two threads running one ODU scenario each against one thread running one.
4. An ODU speed sweep of `--points` points on a 2-worker `LocalCluster` against `maglev sweep
   --jobs 2` of the same grid (the binary, wall time of the command). Target: at most 1.3 x.

Prints one line per figure and the machine's load average (the machine is shared: read the
figures with it).
"""

import argparse
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import threading
import time

import maglev
from maglev import _native

ROOT = pathlib.Path(__file__).resolve().parents[2]


def median_ms(xs):
    return 1e3 * statistics.median(xs)


def bench_run(repeats):
    sc = maglev.Scenario.builtin()
    maglev.run(sc)
    py, lib = [], []
    for _ in range(repeats):
        t = time.perf_counter()
        maglev.run(sc)
        py.append(time.perf_counter() - t)
        lib.extend(_native.bench_library_run(sc._native, 1))
    p, l = median_ms(py), median_ms(lib)
    print(f"maglev.run(ODU): {p:.2f} ms, library alone {l:.2f} ms: {100 * (p / l - 1):+.1f} % (target within 5 %)")


def bench_numpy(repeats):
    sc = maglev.Scenario.builtin()
    ts = []
    for _ in range(repeats):
        res = maglev.run(sc)
        t = time.perf_counter()
        res.timeseries["gap_1"]
        ts.append(time.perf_counter() - t)
    n = res.timeseries.array.shape
    print(f"time series to numpy ({n[0]} columns x {n[1]} rows): {median_ms(ts):.3f} ms (target under 5 ms)")


def bench_threads(repeats):
    sc = maglev.Scenario.builtin().with_set({"run.duration": 10.0})
    maglev.run(sc)
    ones, twos = [], []
    for _ in range(repeats):
        t = time.perf_counter()
        maglev.run(sc)
        ones.append(time.perf_counter() - t)
        th = [threading.Thread(target=maglev.run, args=(sc,)) for _ in range(2)]
        t = time.perf_counter()
        for x in th:
            x.start()
        for x in th:
            x.join()
        twos.append(time.perf_counter() - t)
    o, w = median_ms(ones), median_ms(twos)
    print(f"ODU 10 s: one run {o:.1f} ms; two threads, one run each {w:.1f} ms: {w / o:.2f} x one")


def bench_sweep(points, rounds):
    """The CLI, the threaded sweep and the Dask sweep in turn, `rounds` times (the machine's load
    moves: each round compares them under about the same load); the fastest of each."""
    import distributed

    import maglev.dask

    stop = 15 + (points - 1) * 0.05
    spec = f"15:{stop:.2f}:0.05"
    exe = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release" / "maglev"
    if not exe.is_absolute():
        exe = ROOT / exe
    sc = maglev.Scenario.builtin()
    cli, threads, dask_s = [], [], []
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c, distributed.Client(c) as client:
        maglev.dask.sweep(sc, {"motion.speed": spec}, client=client)  # workers warm
        for _ in range(rounds):
            with tempfile.TemporaryDirectory() as d:
                t = time.perf_counter()
                subprocess.run([str(exe), "sweep", "--quiet", "--jobs", "2", "--vary", f"motion.speed={spec}", "--out", "s"], cwd=d, check=True)
                cli.append(time.perf_counter() - t)
            t = time.perf_counter()
            table = maglev.dask.sweep(sc, {"motion.speed": spec}, client=client)
            dask_s.append(time.perf_counter() - t)
            t = time.perf_counter()
            serial = maglev.sweep(sc, {"motion.speed": spec}, jobs=2)
            threads.append(time.perf_counter() - t)
            assert table.equals(serial) and len(table) == points
    ratios = ", ".join(f"{d / c:.2f}" for d, c in zip(dask_s, cli))
    print(
        f"ODU sweep of {points} points, fastest of {rounds}: maglev sweep --jobs 2 {min(cli):.2f} s; "
        f"maglev.sweep(jobs=2) {min(threads):.2f} s; maglev.dask.sweep on a 2-worker LocalCluster {min(dask_s):.2f} s "
        f"= {min(dask_s) / min(cli):.2f} x the CLI (per round {ratios}; target at most 1.3 x)"
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--points", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=3)
    a = ap.parse_args()
    print(f"maglev {maglev.__version__}, Python {sys.version.split()[0]}, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}")
    bench_run(a.repeats)
    bench_numpy(a.repeats)
    bench_threads(max(3, a.repeats // 5))
    bench_sweep(a.points, a.rounds)
    print(f"load average at the end {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
