"""Obstacle inflation: rmbcore.inflate against the row-pass method it used alone before, and the distance transforms.

The baseline is the method of rmbcore's previous ``inflate``: one
sliding-window pass per row of the disc, so its cost grows with the radius
(it is kept in ``rmbcore.inflation``, now with its rows clamped to the grid;
before, a radius wider than the grid failed with "operands could not be
broadcast"). ``rmbcore.inflate`` uses those passes up to 48 cells and beyond
thresholds the exact Euclidean distance transform (Felzenszwalb &
Huttenlocher), whose cost does not grow with the radius; the transform alone
is timed too, and scipy.ndimage.distance_transform_edt as a reference. Every
result is checked equal to scipy's before anything is timed. Best of
``--repeat`` runs.

    python bench/inflation.py                 # 1000 x 1000, 1 % obstacles, radii 2, 10, 48, 49, 100
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import rmbcore
from rmbcore.inflation import _inflate_by_runs as previous_inflate  # the old method, rows clamped to the grid
from rmbcore.inflation import distance_transform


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
