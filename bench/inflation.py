"""Obstacle inflation: the exact distance transform of rmbcore.inflation against the run-based inflation it replaced.

The baseline is rmbcore's previous ``inflate`` (kept here, verbatim in
substance): one sliding-window pass per disc row, so its cost grows with the
radius, and a radius wider than the grid failed with "operands could not be
broadcast". ``rmbcore.inflate`` keeps those row passes up to 48 cells (with
the rows clamped to the grid) and beyond thresholds the exact Euclidean
distance transform (Felzenszwalb & Huttenlocher), whose cost does not grow
with the radius; the transform alone is timed too.
scipy.ndimage.distance_transform_edt is shown as a reference. Both results are
checked equal to scipy's before anything is timed. Best of ``--repeat`` runs.

    python bench/inflation.py                 # 1000 x 1000, 1 % obstacles, radii 2, 10, 48, 49, 100
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

import rmbcore
from rmbcore.inflation import distance_transform


def previous_inflate(blocked: np.ndarray, radius_cells: float) -> np.ndarray:
    """rmbcore's inflation before the distance transform (per disc row, cumulative sums)."""
    if radius_cells < 1 - 1e-9 or not blocked.any():
        return blocked.copy()
    h, w = blocked.shape
    k = int(math.floor(radius_cells + 1e-9))
    csum = np.zeros((h, w + 1), dtype=np.int32)
    np.cumsum(blocked, axis=1, out=csum[:, 1:])
    cols = np.arange(w)
    runs: dict[int, np.ndarray] = {}
    out = np.zeros_like(blocked)
    for dr in range(-k, k + 1):
        half = int(math.floor(math.sqrt(max(radius_cells * radius_cells - dr * dr, 0.0)) + 1e-9))
        if half not in runs:
            runs[half] = (csum[:, np.minimum(cols + half + 1, w)] - csum[:, np.maximum(cols - half, 0)]) > 0
        run = runs[half]
        if dr >= 0:
            out[: h - dr] |= run[dr:]
        else:
            out[-dr:] |= run[: h + dr]
    return out


def best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--side", type=int, default=1000)
    parser.add_argument("--density", type=float, default=0.01)
    parser.add_argument("--radii", type=float, nargs="+", default=[2.0, 10.0, 48.0, 49.0, 100.0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    from scipy import ndimage

    rng = np.random.default_rng(0)
    blocked = rng.random((args.side, args.side)) < args.density
    print(f"{args.side} x {args.side}, {args.density:.0%} obstacles, best of {args.repeat}\n")
    print("| radius (cells) | previous inflate | rmbcore.inflate | previous / new | rmbcore distance transform "
          "| scipy EDT + threshold |")
    print("|--:|--:|--:|--:|--:|--:|")
    for r in args.radii:
        want = ndimage.distance_transform_edt(~blocked) <= r + 1e-9
        assert np.array_equal(rmbcore.inflate(blocked, r), want)
        assert np.array_equal(previous_inflate(blocked, r), want)
        old = best(lambda r=r: previous_inflate(blocked, r), args.repeat)
        new = best(lambda r=r: rmbcore.inflate(blocked, r), args.repeat)
        edt = best(lambda r=r: distance_transform(blocked) <= r + 1e-9, args.repeat)
        ref = best(lambda r=r: ndimage.distance_transform_edt(~blocked) <= r, args.repeat)
        print(f"| {r:g} | {old * 1e3:.0f} ms | {new * 1e3:.0f} ms | {old / new:.2f} | {edt * 1e3:.0f} ms "
              f"| {ref * 1e3:.0f} ms |")


if __name__ == "__main__":
    main()
