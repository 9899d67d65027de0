"""maglev.run against `maglev run` on the same scenarios: the same numbers bit for bit, the same
summary, the same files; the time series as numpy views without copies."""

import csv
import pathlib

import numpy as np
import pytest

import maglev
from conftest import read_json


def read_csv_columns(path):
    """timeseries.csv as {name: float64 array}, parsed exactly (Python's float is correctly rounded)."""
    with open(path, newline="") as f:
        r = csv.reader(f)
        names = next(r)
        rows = [[float(x) for x in row] for row in r]
    data = np.array(rows, dtype=np.float64).reshape(len(rows), len(names))
    return {n: data[:, j] for j, n in enumerate(names)}


def same_bits(a, b):
    a = np.ascontiguousarray(a, dtype=np.float64)
    b = np.ascontiguousarray(b, dtype=np.float64)
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


CASES = [
    ("odu", None, []),
    ("odu_25", None, ["motion.speed=25.0", 'guideway.support="simply_supported"']),
    ("moving_force", "moving_force.toml", []),
    ("sprung_mass", "sprung_mass.toml", []),
    ("odu_voltage", "odu_voltage.toml", []),
]


@pytest.mark.parametrize("name,file,sets", CASES, ids=[c[0] for c in CASES])
def test_run_is_maglev_run_bit_for_bit(cli, root, tmp_path, name, file, sets):
    args = ["run", "--quiet", "--out", "cli"]
    if file:
        args += ["--scenario", str(root / "scenarios" / file)]
        sc = maglev.Scenario.from_file(root / "scenarios" / file)
    else:
        sc = maglev.Scenario.builtin("odu")
    for s in sets:
        args += ["--set", s]
    sc = sc.with_set(sets)
    cli(args, tmp_path)
    res = maglev.run(sc)
    assert res.status == "ok" and res.failure is None
    want = read_csv_columns(tmp_path / "cli" / "timeseries.csv")
    ts = res.timeseries
    assert list(ts) == list(want)
    for col, values in want.items():
        assert same_bits(ts[col], values), col
    assert res.summary == read_json(tmp_path / "cli" / "summary.json")


def test_overrides_from_python_values_are_those_of_set(cli, tmp_path):
    """{"motion.speed": 25.0, "guideway.support": "simply_supported"} is --set motion.speed=25.0 ..."""
    a = maglev.run(maglev.Scenario.builtin().with_set({"motion.speed": 25.0, "guideway.support": "simply_supported"}))
    b = maglev.run(maglev.Scenario.builtin().with_set(["motion.speed=25.0", 'guideway.support="simply_supported"']))
    assert same_bits(a.timeseries.array, b.timeseries.array)
    assert a.summary == b.summary


def test_a_physical_failure_is_a_result_not_an_exception(cli, tmp_path):
    sets = ["levitation.max_gap=0.0077"]
    cli(["run", "--quiet", "--out", "cli", "--set", sets[0]], tmp_path, ok=(1,))
    res = maglev.run(maglev.Scenario.builtin().with_set({"levitation.max_gap": 0.0077}))
    assert res.status == "failed"
    assert res.failure is not None and res.failure["quantity"] and res.failure["reason"]
    assert res.summary == read_json(tmp_path / "cli" / "summary.json")
    want = read_csv_columns(tmp_path / "cli" / "timeseries.csv")
    for col, values in want.items():
        assert same_bits(res.timeseries[col], values), col


def test_write_gives_the_files_of_maglev_run(cli, tmp_path):
    cli(["run", "--quiet", "--format", "both", "--out", "cli"], tmp_path)
    res = maglev.run(maglev.Scenario.builtin())
    out = res.write(tmp_path / "py", format="both")
    assert out == tmp_path / "py"
    cli_files = sorted(p.name for p in (tmp_path / "cli").iterdir())
    assert sorted(p.name for p in out.iterdir()) == cli_files
    for name in cli_files:
        assert (out / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    # A folder that is not a result is not replaced without force.
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="notes.txt"):
        res.write(foreign)
    assert (foreign / "notes.txt").read_text() == "mine"
    with pytest.raises(ValueError, match="format"):
        res.write(tmp_path / "x", format="xlsx")


def test_timeseries_are_views_of_one_block():
    res = maglev.run(maglev.Scenario.builtin())
    ts = res.timeseries
    block = ts.array
    assert block.dtype == np.float64 and block.shape == (len(ts), res._native.rows)
    gap = ts["gap_1"]
    assert gap.flags["C_CONTIGUOUS"] and not gap.flags["WRITEABLE"]
    assert np.shares_memory(gap, block)
    assert res.timeseries is ts  # made once
    with pytest.raises(ValueError):
        gap[0] = 1.0
    with pytest.raises(KeyError, match="gap_1"):
        ts["gap1"]
    assert ts.units["gap_1"] == "m" and ts.units["time"] == "s"
    df = res.to_pandas()
    assert list(df.columns) == ts.names and len(df) == block.shape[1]
    assert same_bits(df["gap_3"].to_numpy(), ts["gap_3"])


def test_to_polars():
    pl = pytest.importorskip("polars")
    res = maglev.run(maglev.Scenario.builtin())
    df = res.to_polars()
    assert isinstance(df, pl.DataFrame)
    assert df.columns == res.timeseries.names
    assert same_bits(df["body_accel"].to_numpy(), res.timeseries["body_accel"])


def test_modes_and_check_are_the_json_of_the_cli(cli, tmp_path):
    import json

    sc = maglev.Scenario.builtin()
    assert maglev.modes(sc) == json.loads(cli(["modes", "--json"], tmp_path).stdout)
    assert maglev.check(sc) == json.loads(cli(["check", "--json"], tmp_path).stdout)
    bad = ["levitation.proportional_gain=100.0"]
    got = maglev.check(sc.with_set(bad))
    want = json.loads(cli(["check", "--json", "--set", bad[0]], tmp_path, ok=(2,)).stdout)
    assert got == want and got["valid"] is False
    assert got["problems"][0]["key"].startswith("levitation.proportional_gain")
    assert maglev.check(sc.with_set(bad), allow_unstable=True)["valid"] is True


def test_ride_is_maglev_ride_json(cli, root, tmp_path):
    import json

    with open(root / "examples" / "measured_accel.csv", newline="") as f:
        lines = [line for line in f if not line.startswith("#")]
    rows = list(csv.DictReader(lines))
    data = {"az": np.array([float(r["az"]) for r in rows])}
    curve = root / "examples" / "criterion_curve.csv"
    want = json.loads(
        cli(["ride", str(root / "examples" / "measured_accel.csv"), "--column", "az", "--rate", "500", "--json",
             "--criterion", str(curve)], tmp_path).stdout
    )
    got = maglev.ride(data["az"], rate=500.0, criteria=[curve])
    for k in ("file", "column"):
        want.pop(k)
    assert want.pop("rate_source") == "--rate 500 Hz" and got.pop("rate_source") == "rate=500 Hz"
    assert got == want
    t = np.arange(len(data["az"])) / 500.0
    by_time = maglev.ride(data["az"], time=t, criteria=[curve])
    # The rate from the times is 500 Hz to the last bits only.
    assert np.allclose(by_time["psd_g2_per_hz"], got["psd_g2_per_hz"], rtol=1e-12, atol=0)
    inline = maglev.ride(data["az"], rate=500.0, criteria=[{"name": "flat", "vertices": [[1.0, 1e-4], [10.0, 1e-4]]}])
    assert inline["criteria"][0]["name"] == "flat"


def test_run_releases_the_gil_for_other_threads():
    """While a run goes on in one thread, another thread's Python code keeps running: the
    longest pause of a busy loop is far shorter than the run."""
    import threading
    import time

    # 200 s simulated: about 0.4 s on an idle machine (20 s was 0.05 s, too short to tell).
    sc = maglev.Scenario.builtin().with_set({"run.duration": 200.0, "run.output_interval": 0.01})
    done = threading.Event()
    t0 = time.perf_counter()
    th = threading.Thread(target=lambda: (maglev.run(sc), done.set()))
    th.start()
    longest, last, loops = 0.0, time.perf_counter(), 0
    while not done.is_set():
        now = time.perf_counter()
        longest = max(longest, now - last)
        last = now
        loops += 1
    th.join()
    elapsed = time.perf_counter() - t0
    assert elapsed > 0.05, "the run is too short to tell"
    assert longest < 0.5 * elapsed, f"the loop stood still {longest:.3f} s of a {elapsed:.3f} s run"
