"""maglev.sweep and maglev.dask.sweep against `maglev sweep`: the same table (columns, grid
order, every cell), on threads and on a 2-worker Dask LocalCluster; a cluster gone mid-sweep
raises with the completed points, which a second call completes."""

import csv
import math

import numpy as np
import pandas as pd
import pytest

import maglev


def read_table(path):
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = next(r)
        rows = list(r)
    return header, rows


def assert_table_is_csv(df, path):
    """Every cell of the DataFrame is the CSV's cell: numbers parsed exactly, text as is,
    an empty cell missing."""
    header, rows = read_table(path)
    assert list(df.columns) == header
    assert len(df) == len(rows)
    for j, name in enumerate(header):
        col = df[name]
        for i, row in enumerate(rows):
            cell, v = row[j], col.iloc[i]
            if cell == "":
                assert v is None or v is pd.NA or (isinstance(v, float) and math.isnan(v)), (name, i, v)
            elif pd.api.types.is_bool_dtype(col.dtype):
                assert bool(v) == (cell == "true"), (name, i)
            elif pd.api.types.is_integer_dtype(col.dtype):
                assert int(v) == int(cell), (name, i)
            elif pd.api.types.is_float_dtype(col.dtype):
                assert float(v) == float(cell), (name, i, v, cell)
            else:
                assert v == cell, (name, i)


GRID = {"motion.speed": [15, 20, 25], "vehicle.springs[*].damping_ratio": [0.05, 0.1]}
GRID_ARGS = ["--vary", "motion.speed=15,20,25", "--vary", "vehicle.springs[*].damping_ratio=0.05,0.1"]
SETS = {"run.duration": 2.0}


@pytest.fixture(scope="module")
def cli_table(cli, tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    cli(["sweep", "--quiet", "--jobs", "2", "--set", "run.duration=2.0", *GRID_ARGS, "--out", "s"], d)
    return d / "s" / "sweep.csv"


@pytest.fixture(scope="module")
def serial():
    return maglev.sweep(maglev.Scenario.builtin().with_set(SETS), GRID, jobs=2)


def test_sweep_is_maglev_sweep(serial, cli_table):
    assert_table_is_csv(serial, cli_table)
    assert list(serial["run"]) == list(range(6))
    assert list(serial["motion.speed"]) == [15, 15, 20, 20, 25, 25]
    assert serial["min_gap"].dtype == np.float64


def test_sweep_with_ranges_linked_keys_and_bad_points(cli, tmp_path):
    cli(
        ["sweep", "--quiet", "--scenario", str(_root() / "scenarios/moving_force.toml"),
         "--vary", "motion.speed=-40:120:40; run.duration=0.5,0.5,0.4,0.4,0.3", "--vary", 'guideway.support="continuous","simply_supported"',
         "--out", "s"],
        tmp_path,
    )
    sc = maglev.Scenario.from_file(_root() / "scenarios/moving_force.toml")
    df = maglev.sweep(
        sc,
        {("motion.speed", "run.duration"): ("-40:120:40", [0.5, 0.5, 0.4, 0.4, 0.3]), "guideway.support": ["continuous", "simply_supported"]},
    )
    assert_table_is_csv(df, tmp_path / "s" / "sweep.csv")
    assert set(df["status"]) == {"ok", "invalid"}
    assert df.loc[df["motion.speed"] == -40, "reason"].str.contains("motion.speed").all()


def _root():
    import pathlib

    return pathlib.Path(__file__).resolve().parents[2]


def test_sweep_bad_input():
    sc = maglev.Scenario.builtin()
    with pytest.raises(maglev.ScenarioError) as e:
        maglev.sweep(sc, {"motion.sped": [1, 2]})
    assert e.value.problems[0][0] == "motion.sped"
    with pytest.raises(maglev.ScenarioError) as e:
        maglev.sweep(sc, {"motion.speed": [10.0, float("nan")]})
    assert e.value.problems[0][0] == "motion.speed"
    with pytest.raises(TypeError):
        maglev.sweep(sc, {"motion.speed": 20.0})
    with pytest.raises(ValueError, match="no values"):
        maglev.sweep(sc, {"motion.speed": []})
    with pytest.raises(ValueError, match="jobs"):
        maglev.sweep(sc, {"motion.speed": [20]}, jobs=0)
    with pytest.raises(maglev.ScenarioError):
        maglev.sweep(sc, {("motion.speed", "run.duration"): ([10, 20], [1.0])})


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        yield c


def test_dask_sweep_on_a_local_cluster_is_the_serial_sweep(cluster, serial, cli_table):
    import distributed
    import maglev.dask

    with distributed.Client(cluster) as client:
        df = maglev.dask.sweep(maglev.Scenario.builtin().with_set(SETS), GRID, client=client)
        pd.testing.assert_frame_equal(df, serial, check_exact=True)
        assert_table_is_csv(df, cli_table)
        for per in (1, 4):
            grouped = maglev.dask.sweep(maglev.Scenario.builtin().with_set(SETS), GRID, client=client, points_per_task=per)
            pd.testing.assert_frame_equal(grouped, serial, check_exact=True)


def test_a_client_gone_mid_sweep_raises_with_the_completed_points(cluster, serial, tmp_path):
    import distributed
    import maglev.dask

    sc = maglev.Scenario.builtin().with_set(SETS)
    saved = tmp_path / "rows.jsonl"
    client = distributed.Client(cluster)
    seen = []

    def close_after_two(run, status):
        seen.append(run)
        if len(seen) == 2:
            client.close()

    with pytest.raises(maglev.dask.SweepInterrupted) as e:
        maglev.dask.sweep(sc, GRID, client=client, on_point=close_after_two, save=saved, points_per_task=1)
    err = e.value
    assert len(err.completed) >= 2 and len(err.completed) + len(err.missing) == 6
    assert sorted(err.completed) == sorted(set(range(6)) - set(err.missing))
    assert err.saved == saved and err.__cause__ is not None
    assert list(err.table["run"]) == sorted(err.completed)
    done = serial.set_index("run").loc[sorted(err.completed)].reset_index()
    pd.testing.assert_frame_equal(err.table[["run", "min_gap"]], done[["run", "min_gap"]], check_exact=True)
    # The rest, from the exception or from the saved file, on a new client: the whole table.
    with distributed.Client(cluster) as again:
        whole = maglev.dask.sweep(sc, GRID, client=again, completed=err.completed)
        pd.testing.assert_frame_equal(whole, serial, check_exact=True)
        ran = []
        from_file = maglev.dask.sweep(sc, GRID, client=again, completed=saved, on_point=lambda r, s: ran.append(r))
        pd.testing.assert_frame_equal(from_file, serial, check_exact=True)
        assert sorted(ran) == err.missing
        with pytest.raises(ValueError, match="another scenario or grid"):
            maglev.dask.sweep(sc.with_set({"motion.speed": 20.0}), GRID, client=again, completed=saved)
