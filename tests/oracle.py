"""Independent checks for the planners: a scipy shortest-path oracle, random
maps, and a validator for returned paths. Nothing here calls rmbcore's search.
"""

from __future__ import annotations

import math

import numpy as np

SQRT2 = math.sqrt(2.0)
CARDINAL = [(1, 0), (0, 1), (-1, 0), (0, -1)]
DIAGONAL = [(-1, -1), (-1, 1), (1, -1), (1, 1)]


def movingai_tolerance(ref: float) -> float:
    """How far a cost may be from a MovingAI optimal length: the files print lengths
    to 2 decimals (bg512) or about 6 significant digits (the 2011 files)."""
    return max(1e-3 * ref, 0.006)


def spread(scenarios, count: int, offset: float = 0.0):
    """``count`` scenarios spread evenly over the file's buckets, starting ``offset`` of a step in."""
    ordered = sorted(scenarios, key=lambda s: (s.bucket, s.line))
    step = max(1, len(ordered) // count)
    return ordered[int(step * offset) :: step][:count]


def grid_graph(grid: np.ndarray, diagonal: str, costs: np.ndarray | None = None):
    """The 8-connected (or 4-connected) move graph of a grid as a scipy CSR matrix.

    With ``costs`` (the grid's shape) a move's weight is its length (1 or
    sqrt 2) times the cost of the cell it enters, computed in float64.
    """
    from scipy.sparse import csr_matrix

    blocked = np.asarray(grid) != 0
    h, w = blocked.shape
    free = ~blocked
    index = np.arange(h * w).reshape(h, w)
    rows, cols, weights = [], [], []
    moves = CARDINAL + ([] if diagonal == "never" else DIAGONAL)
    for dr, dc in moves:
        r0, r1 = max(0, -dr), h - max(0, dr)
        c0, c1 = max(0, -dc), w - max(0, dc)
        ok = free[r0:r1, c0:c1] & free[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        if dr and dc and diagonal == "no_corner_cut":
            ok &= free[r0 + dr : r1 + dr, c0:c1] & free[r0:r1, c0 + dc : c1 + dc]
        src = index[r0:r1, c0:c1][ok]
        dst = index[r0 + dr : r1 + dr, c0 + dc : c1 + dc][ok]
        rows.append(src)
        cols.append(dst)
        length = SQRT2 if dr and dc else 1.0
        if costs is None:
            weights.append(np.full(src.size, length))
        else:
            entered = np.asarray(costs, dtype=np.float64)[r0 + dr : r1 + dr, c0 + dc : c1 + dc][ok]
            weights.append(length * entered)
    return csr_matrix(
        (np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))), shape=(h * w, h * w)
    )


def optimal_costs(grid: np.ndarray, start, diagonal: str, costs: np.ndarray | None = None) -> np.ndarray:
    """Shortest path length (weighted by ``costs`` when given) from ``start`` to every cell, inf where unreachable."""
    from scipy.sparse.csgraph import dijkstra

    g = np.asarray(grid)
    dist = dijkstra(grid_graph(g, diagonal, costs), indices=start[0] * g.shape[1] + start[1])
    return dist.reshape(g.shape)


def weighted_path_cost(cells: np.ndarray, costs: np.ndarray) -> float:
    """Cost of a chain of single moves: sum of move length x cost of the cell entered (float64)."""
    cells = np.asarray(cells)
    if len(cells) < 2:
        return 0.0
    steps = np.abs(np.diff(cells, axis=0)).sum(axis=1)
    lengths = np.where(steps == 2, SQRT2, 1.0)
    entered = np.asarray(costs, dtype=np.float64)[cells[1:, 0], cells[1:, 1]]
    return float((lengths * entered).sum())


def random_costs(rng: np.random.Generator, shape, kind: str = "mixed") -> np.ndarray:
    """Random float32 cell costs >= 1: uniform noise, smooth hills, or plateaus of a few levels."""
    h, w = shape
    if kind == "noise":
        return (1.0 + rng.random((h, w)) * rng.uniform(0.1, 9.0)).astype(np.float32)
    if kind == "levels":
        return rng.choice(np.array([1.0, 1.5, 3.0, 20.0]), size=(h, w)).astype(np.float32)
    if kind == "hills":
        rr, cc = np.mgrid[0:h, 0:w]
        out = np.ones((h, w))
        for _ in range(3):
            r0, c0, s = rng.uniform(0, h), rng.uniform(0, w), rng.uniform(2, max(3, max(h, w) / 3))
            out += rng.uniform(1, 10) * np.exp(-((rr - r0) ** 2 + (cc - c0) ** 2) / (2 * s * s))
        return out.astype(np.float32)
    return random_costs(rng, shape, ("noise", "levels", "hills")[int(rng.integers(0, 3))])


def random_grid(rng: np.random.Generator, shape, density: float) -> np.ndarray:
    """Random obstacles: a mix of single cells and short walls, so gaps and corners occur."""
    h, w = shape
    grid = rng.random((h, w)) < density * 0.6
    for _ in range(int(density * h * w / 8)):
        r, c = rng.integers(0, h), rng.integers(0, w)
        length = int(rng.integers(2, max(3, min(h, w) // 2)))
        if rng.random() < 0.5:
            grid[r, c : c + length] = True
        else:
            grid[r : r + length, c] = True
    return grid


def random_free_cell(rng: np.random.Generator, grid: np.ndarray) -> tuple[int, int]:
    free = np.argwhere(~np.asarray(grid, bool))
    r, c = free[rng.integers(0, len(free))]
    return int(r), int(c)


def assert_legal_path(grid: np.ndarray, cells: np.ndarray, start, goal, diagonal: str) -> None:
    """``cells`` (densified) is a chain of legal single moves over free cells from start to goal."""
    g = np.asarray(grid) != 0
    cells = np.asarray(cells)
    assert cells.ndim == 2 and cells.shape[1] == 2 and len(cells) >= 1
    assert tuple(cells[0]) == tuple(start), (cells[0], start)
    assert tuple(cells[-1]) == tuple(goal), (cells[-1], goal)
    h, w = g.shape
    for (r, c) in cells:
        assert 0 <= r < h and 0 <= c < w, (r, c)
        assert not g[r, c], f"path crosses obstacle {(r, c)}"
    for (r, c), (r2, c2) in zip(cells[:-1], cells[1:]):
        dr, dc = int(r2 - r), int(c2 - c)
        assert max(abs(dr), abs(dc)) == 1, f"not a single move: {(r, c)} -> {(r2, c2)}"
        if dr and dc:
            assert diagonal != "never", f"diagonal move {(r, c)} -> {(r2, c2)} on a 4-connected grid"
            if diagonal == "no_corner_cut":
                assert not g[r + dr, c] and not g[r, c + dc], f"corner cut at {(r, c)} -> {(r2, c2)}"
