"""One validation rule everywhere: a wrong type is a TypeError, a bad value an InvalidOptionError, both naming it."""

from __future__ import annotations

import re

import numpy as np
import pytest

import rmbcore
from rmbcore import _checks
from rmbcore.errors import InvalidOptionError
from rmbcore.maps import GridMap, from_occupancy_grid
from rmbcore.paper import experiment
from rmbcore.paper import select_n as select_n_module


@pytest.mark.parametrize("value", [2.5, "3", True, None, [1]])
def test_integer_refuses_other_types_with_a_type_error(value):
    with pytest.raises(TypeError, match=re.escape(f"n must be an integer >= 1, got {value!r}")):
        _checks.integer(value, "n", minimum=1)
    with pytest.raises(InvalidOptionError):  # as such errors were before the rule was one
        _checks.integer(value, "n", minimum=1)


def test_helpers_accept_numpy_scalars_and_name_bad_values():
    assert _checks.integer(np.int64(4), "n", minimum=1, maximum=9) == 4
    assert _checks.number(np.float32(0.5), "alpha", minimum=0) == 0.5
    assert _checks.flag(np.bool_(True), "complete") is True
    assert _checks.choice("map", "group", ("map", "folder")) == "map"
    cases = ((lambda: _checks.integer(10, "n", minimum=1, maximum=9), r"n must be an integer in 1\.\.9, got 10"),
             (lambda: _checks.number(float("nan"), "alpha"), r"alpha must be finite, got nan"),
             (lambda: _checks.number(-0.5, "alpha", minimum=0), r"alpha must be a number >= 0, got -0\.5"),
             (lambda: _checks.choice("x", "group", ("map", "folder")), r"unknown group 'x'; expected one of: map"),
             (lambda: _checks.seed(-1), r"seed must be an integer >= 0, got -1"))
    for call, match in cases:
        with pytest.raises(InvalidOptionError, match=match) as info:
            call()
        assert not isinstance(info.value, TypeError)
    for call in (lambda: _checks.flag(1, "complete"), lambda: _checks.choice(3, "group", ("map",)),
                 lambda: _checks.number("0.5", "alpha")):
        with pytest.raises(TypeError):
            call()


def test_one_seed_check_for_generate_select_n_and_the_experiment(tmp_path):
    for call in (lambda s: rmbcore.generate("mazes", (64, 64), seed=s),
                 lambda s: select_n_module.select_n([tmp_path], seed=s, queries=1),
                 lambda s: experiment.run_experiment(tmp_path / "run", seed=s, maps_per_family=1),
                 lambda s: experiment.prepare_maps(tmp_path / "prep", seed=s, maps_per_family=1)):
        with pytest.raises(InvalidOptionError, match=r"seed must be an integer >= 0, got -1"):
            call(-1)
        with pytest.raises(TypeError, match=r"seed must be an integer >= 0, got 1\.5"):
            call(1.5)
    assert not (tmp_path / "run").exists() and not (tmp_path / "prep").exists()


@pytest.mark.parametrize("run", [experiment.run_experiment, experiment.prepare_maps])
def test_maps_per_family_must_be_a_whole_count(tmp_path, run):
    with pytest.raises(TypeError, match=r"maps_per_family must be an integer >= 1 or None \(all\), got 2\.5"):
        run(tmp_path / "out", maps_per_family=2.5)
    with pytest.raises(InvalidOptionError, match=r"maps_per_family must be an integer >= 1 or None \(all\), got 0"):
        run(tmp_path / "out", maps_per_family=0)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("options, error, match", [
    ({"diagonal": "sideways"}, InvalidOptionError, r"unknown diagonal rule 'sideways'"),
    ({"split": "nope"}, InvalidOptionError, r"unknown split 'nope'; expected one of: train, validation, test"),
    ({"families": ["woods"]}, InvalidOptionError, r"woods"),
    ({"families": "mazes"}, TypeError, r"families and sizes must be sequences of names"),
    ({"sizes": ["10x10"]}, InvalidOptionError, r"10x10"),
])
def test_prepare_maps_validates_before_writing_anything(tmp_path, options, error, match):
    with pytest.raises(error, match=match):
        experiment.prepare_maps(tmp_path / "prep", maps_per_family=1, **options)
    with pytest.raises(error, match=match):
        experiment.run_experiment(tmp_path / "run", maps_per_family=1, **options)
    assert not (tmp_path / "prep").exists() and not (tmp_path / "run").exists()


def test_map_types_follow_the_rule():
    with pytest.raises(TypeError, match=r"resolution must be a number, got '0\.05'"):
        GridMap(np.zeros((2, 2)), resolution="0.05")
    with pytest.raises(InvalidOptionError, match=r"resolution must be > 0"):
        GridMap(np.zeros((2, 2)), resolution=-1.0)
    with pytest.raises(TypeError, match=r"width must be an integer, got 2\.0"):
        from_occupancy_grid([0, 0, 0, 0], width=2.0, height=2)
    with pytest.raises(TypeError, match=r"Costmap inscribed_radius must be a number, got 'big'"):
        rmbcore.Costmap(np.zeros((2, 2), np.uint8), inscribed_radius="big")
    with pytest.raises(TypeError, match=r"max_n must be an integer >= 1, got 2\.5"):
        select_n_module.select_n(["nowhere"], max_n=2.5)
