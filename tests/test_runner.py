"""The runner under reproduce, prepare and select-n: never more workers than work items, a bound on them."""

from __future__ import annotations

import concurrent.futures as cf
import os

import numpy as np
import pytest

from rmbcore.cli import main
from rmbcore.errors import InvalidOptionError
from rmbcore.maps.movingai import write_map, write_scen
from rmbcore.paper import runner
from rmbcore.paper import select_n as select_n_module


class _CountingPool(cf.ProcessPoolExecutor):
    """A process pool that records how many processes it asked for and the most it ever had."""

    made: list[_CountingPool] = []

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.asked = kwargs.get("max_workers", args[0] if args else None)
        self.peak = 0
        _CountingPool.made.append(self)

    def submit(self, *args, **kwargs):
        future = super().submit(*args, **kwargs)
        self.peak = max(self.peak, len(self._processes or {}))
        return future


@pytest.fixture()
def counting_pool(monkeypatch):
    _CountingPool.made = []
    monkeypatch.setattr(cf, "ProcessPoolExecutor", _CountingPool)
    monkeypatch.delenv("RMBCORE_DATASET", raising=False)
    return _CountingPool.made


def test_reproduce_with_1000_workers_on_5_maps_starts_at_most_5(tmp_path, counting_pool):
    code = main(["reproduce", "--out", str(tmp_path / "run"), "--workers", "1000", "--sizes", "261x261",
                 "--maps-per-family", "1", "--configs", "astar", "--no-report"])  # 5 families x 1 map
    assert code == 0
    [pool] = counting_pool
    assert pool.asked <= 5 and 1 <= pool.peak <= 5, (pool.asked, pool.peak)


def test_select_n_shares_the_bound(tmp_path, counting_pool):
    grid = np.zeros((20, 20), bool)
    write_map(tmp_path / "a.map", grid)
    write_scen(tmp_path / "a.map.scen", "a.map", grid.shape, [(0, (0, 0), (19, 19), 26.87)])
    table = select_n_module.select_n([tmp_path], max_n=2, workers=1000, parameters=("expanded", "cost"))
    assert table.settings["queries"] == 1
    [pool] = counting_pool
    assert pool.asked == 1 and pool.peak == 1  # one map, one batch of queries: one worker


def test_worker_count_is_bounded_by_the_items_and_the_machine():
    assert runner.worker_count(1000, items=5) == 5
    assert runner.worker_count(3, items=5) == 3
    assert runner.worker_count(None, items=1) == 1
    assert runner.worker_count(7, items=0) == 1
    assert runner.worker_count(None) == (os.cpu_count() or 1)
    limit = runner.max_workers()
    assert runner.worker_count(limit, items=10**6) == limit
    with pytest.raises(InvalidOptionError, match=rf"workers=100000 would start 100000 .* at most {limit}"):
        runner.worker_count(100_000, items=10**6)


@pytest.mark.parametrize("bad, error", [(0, InvalidOptionError), (-3, InvalidOptionError), (True, TypeError),
                                        ("4", TypeError), (2.0, TypeError)])
def test_worker_count_refuses_what_is_no_count(bad, error):
    with pytest.raises(error, match=f"workers must be an integer >= 1 or None, got {bad!r}"):
        runner.worker_count(bad, items=5)


def test_reproduce_with_more_workers_than_the_machine_holds_is_bad_input(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("RMBCORE_DATASET", raising=False)
    code = main(["reproduce", "--out", str(tmp_path / "run"), "--workers", "100000", "--sizes", "261x261",
                 "--maps-per-family", "800", "--families", "mazes", "--configs", "astar", "--no-report"])
    assert code == 2
    assert "workers=100000 would start" in capsys.readouterr().err


def test_pack_and_unpack_round_trip_any_shape():
    rng = np.random.default_rng(3)
    for shape in ((1, 1), (3, 5), (7, 9), (64, 1)):
        grid = rng.random(shape) < 0.5
        packed, got_shape = runner.pack_grid(grid)
        assert got_shape == shape and len(packed) == (grid.size + 7) // 8
        assert (runner.unpack_grid(packed, got_shape) == grid).all()
