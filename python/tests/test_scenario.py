"""Scenarios from Python: constructors, overrides, pickling, and bad input raising
ScenarioError with every problem under its key."""

import math
import pickle
import tomllib

import numpy as np
import pytest

import maglev


def keys(e):
    return [k for k, _ in e.value.problems]


def test_constructors_give_the_same_scenario(root):
    text = (root / "scenarios" / "odu.toml").read_text()
    a = maglev.run(maglev.Scenario.builtin("odu"))
    b = maglev.run(maglev.Scenario.from_toml(text, name="odu"))
    with open(root / "scenarios" / "odu.toml", "rb") as f:
        c = maglev.run(maglev.Scenario.from_dict(tomllib.load(f), name="odu"))
    d = maglev.run(maglev.Scenario.from_file(root / "scenarios" / "odu.toml"))
    for r in (b, c, d):
        assert np.array_equal(r.timeseries.array, a.timeseries.array)
    assert maglev.Scenario.builtin().name == "odu"
    with pytest.raises(ValueError, match="built-in"):
        maglev.Scenario.builtin("maglev2000")


def test_scenarios_pickle_and_compare(tmp_path):
    sc = maglev.Scenario.builtin().with_set({"motion.speed": 25.0})
    back = pickle.loads(pickle.dumps(sc))
    assert back == sc and hash(back) == hash(sc)
    assert back.sets == ["motion.speed=25.0"]
    assert sc != maglev.Scenario.builtin()
    assert "odu" in repr(sc)


def test_override_values_become_toml_literals():
    sc = maglev.Scenario.builtin().with_set(
        {
            "guideway.spans": [27.0, 27.0],
            "guideway.support": "simply_supported",
            "guideway.elements_per_span": np.int64(6),
            "motion.speed": np.float64(18.5),
            "levitation.spread_over_length": True,
            "vehicle.springs[*].damping_ratio": 0.05,
        }
    )
    assert sc.sets == [
        "guideway.spans=[27.0, 27.0]",
        'guideway.support="simply_supported"',
        "guideway.elements_per_span=6",
        "motion.speed=18.5",
        "levitation.spread_over_length=true",
        "vehicle.springs[*].damping_ratio=0.05",
    ]
    assert "motion.speed = 18.5" not in sc.defaults_used


def test_an_unknown_key_is_named():
    with pytest.raises(maglev.ScenarioError) as e:
        maglev.Scenario.builtin().with_set({"motion.sped": 25.0})
    assert keys(e) == ["motion.sped"]
    assert "motion.sped" in str(e.value)


def test_a_string_for_a_number_is_named():
    with pytest.raises(maglev.ScenarioError) as e:
        maglev.Scenario.builtin().with_set({"motion.speed": "fast"})
    assert keys(e) == ["motion.speed"]


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, np.float64("nan")])
def test_nan_and_infinity_are_refused_with_their_key(bad):
    with pytest.raises(maglev.ScenarioError) as e:
        maglev.Scenario.builtin().with_set({"levitation.nominal_gap": bad})
    assert keys(e) == ["levitation.nominal_gap"]
    assert "finite" in e.value.problems[0][1]
    with pytest.raises(maglev.ScenarioError) as e:
        maglev.Scenario.builtin().with_set({"guideway.spans": [27.0, bad]})
    assert keys(e) == ["guideway.spans[1]"]


def test_a_list_of_the_wrong_length_is_named():
    with pytest.raises(maglev.ScenarioError) as e:
        maglev.Scenario.builtin().with_set({"ride.criteria": [{"name": "c", "vertices": [[1.0, 1e-4], [10.0]]}]})
    assert keys(e) == ["ride.criteria[0].vertices[1]"]


def test_every_problem_is_listed():
    with pytest.raises(maglev.ScenarioError) as e:
        maglev.Scenario.builtin().with_set({"motion.speed": -5.0, "run.time_step": 0.0, "vehicle.body.mass": -1.0})
    assert {"motion.speed", "run.time_step", "vehicle.body.mass"} <= set(keys(e))
    assert isinstance(e.value, ValueError)


def test_bad_set_strings_and_types():
    with pytest.raises(maglev.ScenarioError) as e:
        maglev.Scenario.builtin().with_set(["motion.speed=fast"])
    assert keys(e) == ["motion.speed"]
    with pytest.raises(maglev.ScenarioError) as e:
        maglev.Scenario.builtin().with_set({"motion.speed": object()})
    assert keys(e) == ["motion.speed"]
    with pytest.raises(maglev.ScenarioError) as e:
        maglev.Scenario.builtin().with_set({"vehicle.magnets[99].mass": 1.0})
    assert keys(e) == ["vehicle.magnets[99].mass"]
    with pytest.raises(TypeError):
        maglev.Scenario.builtin().with_set([("motion.speed",)])
    with pytest.raises(TypeError):
        maglev.run("odu")
    with pytest.raises(TypeError):
        maglev.Scenario.from_dict([("motion", {})])


def test_bad_files_and_text(tmp_path):
    with pytest.raises(maglev.ScenarioError) as e:
        maglev.Scenario.from_file(tmp_path / "missing.toml")
    assert keys(e) == [None] and "missing.toml" in str(e.value)
    with pytest.raises(maglev.ScenarioError) as e:
        maglev.Scenario.from_toml("[motion\nspeed = 1")
    assert keys(e) == [None]
    with pytest.raises(maglev.ScenarioError) as e:
        maglev.Scenario.from_dict({"motion": {"speed": math.nan}})
    assert keys(e) == ["motion.speed"]


def test_an_unstable_loop_is_refused_unless_allowed():
    sc = maglev.Scenario.builtin().with_set({"levitation.proportional_gain": 100.0, "run.duration": 0.2})
    with pytest.raises(maglev.ScenarioError) as e:
        maglev.run(sc)
    assert keys(e)[0].startswith("levitation.proportional_gain")
    res = maglev.run(sc, allow_unstable=True)
    assert res.status in ("ok", "failed")


def test_ride_bad_input():
    with pytest.raises(TypeError, match="accel"):
        maglev.ride(["a", "b"], rate=100.0)
    with pytest.raises(ValueError, match=r"accel\[1\]"):
        maglev.ride([0.0, math.nan, 0.0], rate=100.0)
    with pytest.raises(ValueError, match="rate"):
        maglev.ride(np.zeros(100))
    with pytest.raises(ValueError, match="rate"):
        maglev.ride(np.zeros(100), rate=-1.0)
    with pytest.raises(ValueError, match="criteria"):
        maglev.ride(np.zeros(1000), rate=100.0, criteria=[{"vertices": [[1.0, -1.0], [2.0, 1.0]]}])
    with pytest.raises(ValueError, match="one dimension"):
        maglev.ride(np.zeros((10, 2)), rate=100.0)
