"""Procedural maps of the five dataset families: deterministic, any shape, dataset-like density."""

from __future__ import annotations

import numpy as np
import pytest

import rmbcore
from rmbcore.errors import InvalidOptionError
from rmbcore.paper.datasets import FAMILIES, SIZES, load_image, prepared_maps
from rmbcore.paper.generators import generate


@pytest.mark.parametrize("family", FAMILIES)
def test_deterministic_from_the_seed(family):
    a = generate(family, (201, 201), seed=11)
    assert np.array_equal(a, generate(family, (201, 201), seed=11))
    others = [generate(family, (201, 201), seed=s) for s in range(12, 16)]
    assert any(not np.array_equal(a, b) for b in others), "different seeds give different maps"


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("shape", [(201, 201), (64, 300), (402, 402), (500, 90)])
def test_any_shape(family, shape):
    grid = generate(family, shape, seed=2)
    assert grid.shape == shape and grid.dtype == bool and grid.flags.c_contiguous
    assert 0.02 < grid.mean() < 0.6


def test_generate_is_exported_and_checks_its_arguments():
    assert rmbcore.generate is generate
    with pytest.raises(InvalidOptionError, match="'woods'"):
        generate("woods")
    with pytest.raises(InvalidOptionError, match=r"\(10, 300\)"):
        generate("forest", (10, 300))
    with pytest.raises(InvalidOptionError, match="-1"):
        generate("forest", seed=-1)
    with pytest.raises(TypeError, match="shape"):
        generate("forest", shape=201)


def _real_densities(dataset, family, count=120):
    return np.array([load_image(dataset / family / "train" / f"{i}.png").mean() for i in range(count)])


@pytest.mark.parametrize("family", FAMILIES)
def test_density_in_the_range_of_the_real_family(paper_dataset_dir, family):
    real = _real_densities(paper_dataset_dir, family)
    generated = np.array([generate(family, (201, 201), seed=s).mean() for s in range(120)])
    # The average obstacle density is the family's to within 0.025 (absolute) ...
    assert abs(generated.mean() - real.mean()) < 0.025, (generated.mean(), real.mean())
    # ... and nearly every map lies within the real spread, widened by 0.03 each side.
    low, high = real.min() - 0.03, real.max() + 0.03
    inside = ((generated >= low) & (generated <= high)).mean()
    assert inside >= 0.95, (family, low, high, generated.min(), generated.max())


def test_alternating_gaps_have_one_gap_per_wall():
    grid = generate("alternating_gaps", (201, 402), seed=5)
    walls = np.flatnonzero(grid.sum(axis=0) > 150)
    # two walls, each broken by one 18-cell gap; the gaps lie in opposite halves
    starts = [c for c in walls if c - 1 not in walls]
    assert len(starts) == 2
    gap_rows = [np.flatnonzero(~grid[:, c]) for c in starts]
    assert [len(g) for g in gap_rows] == [18, 18]
    assert (gap_rows[0].mean() < 100) != (gap_rows[1].mean() < 100)


@pytest.mark.parametrize("size", SIZES)
def test_prepared_procedural_queries_are_reachable(size):
    for family in FAMILIES:
        for m in prepared_maps(None, family, size, indices=range(4), seed=7):
            assert not m.grid[m.start] and not m.grid[m.goal]
            assert rmbcore.plan(m.grid, m.start, m.goal, algorithm="astar").found, m.map_id
