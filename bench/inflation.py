"""Map preparation: rmbcore's C++ distance transform, inflate and costmap against the numpy code they replace.

The baseline is rmbcore's previous numpy code, kept in tests/reference_costmap.py
as an independent check: ``inflate_by_runs`` (one sliding-window pass per
row of the disc; inflate used it up to 48 cells), the strip-wise
Felzenszwalb & Huttenlocher transform ``squared_distance_strips``
(inflate beyond 48 cells, the transform, costmap) and the cost rule on arrays
``strip_codes``. Every result is checked equal to the baseline's
(and the transform to scipy.ndimage.distance_transform_edt) before anything is
timed; old and new alternate, ``--repeat`` times each, and the ratio is new /
old of the medians. Maps: ``side`` x ``side``, ``--density`` random obstacles
(seed 0); costmap with inscribed radius 0.5, inflation radius 6, scaling 0.7
(cells), as bench/navfn.py; traversal_costs (multiplier 2) of those codes
against the rule on whole arrays it replaced (median of 5 x --repeat).

    taskset -c 1 python bench/inflation.py                    # 1000^2 inflate radii; costmap 512^2, 2000^2, 4000^2
    taskset -c 1 python bench/inflation.py --sides 512 --radii 2 100
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

import numpy as np

import rmbcore
from rmbcore.costmaps.inflation import distance_transform, squared_distance_transform

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
from reference_costmap import inflate_by_runs, squared_distance_strips, strip_codes  # noqa: E402

PARAMETERS = {"inscribed_radius": 0.5, "inflation_radius": 6.0, "cost_scaling_factor": 0.7}


def numpy_squared(blocked: np.ndarray) -> np.ndarray:
    out = np.empty(blocked.shape)
    for index, values in squared_distance_strips(blocked):
        out[index] = values
    return out


def numpy_inflate(blocked: np.ndarray, radius: float) -> np.ndarray:
    """The previous rmbcore.inflate: row runs up to 48 cells, the numpy transform beyond."""
    if radius <= 48:
        return inflate_by_runs(blocked, radius)
    return np.sqrt(numpy_squared(blocked)) <= radius + 1e-9


def numpy_costmap(blocked: np.ndarray) -> np.ndarray:
    """The previous rmbcore.costmap's codes of a bare grid: the numpy transform and cost rule a strip at a time."""
    unknown = np.zeros(blocked.shape, bool)
    codes = np.empty(blocked.shape, np.uint8)
    for index, squared in squared_distance_strips(blocked):
        codes[index] = strip_codes(
            squared, blocked[index], unknown[index], None, 1.0, PARAMETERS["inscribed_radius"],
            PARAMETERS["inflation_radius"], PARAMETERS["cost_scaling_factor"], False)
    return codes


def numpy_traversal_costs(codes: np.ndarray, multiplier: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """The previous rmbcore.traversal_costs (unknown blocked): the rule on whole arrays."""
    grid = (codes == 253) | (codes == 254) | (codes == 255)
    effective = np.minimum(codes, 252).astype(np.float32)
    return grid, (1.0 + (multiplier / 252) * effective.astype(np.float64)).astype(np.float32)


def alternate(old, new, repeat: int) -> tuple[float, float]:
    """Median wall times of old() and new(), run alternately."""
    times: tuple[list[float], list[float]] = ([], [])
    for i in range(repeat):
        for which in ((0, 1) if i % 2 == 0 else (1, 0)):
            t0 = time.perf_counter()
            (old, new)[which]()
            times[which].append(time.perf_counter() - t0)
    return statistics.median(times[0]), statistics.median(times[1])


def ms(seconds: float) -> str:
    return f"{seconds * 1e3:.1f} ms" if seconds < 1 else f"{seconds:.2f} s"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--inflate-side", type=int, default=1000)
    parser.add_argument("--radii", type=float, nargs="+", default=[2.0, 10.0, 48.0, 100.0])
    parser.add_argument("--sides", type=int, nargs="+", default=[512, 2000, 4000])
    parser.add_argument("--density", type=float, default=0.01)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    from scipy import ndimage

    print(f"{args.density:.0%} obstacles, median of {args.repeat} alternating runs, load average "
          f"{os.getloadavg()[0]:.1f}\n")
    print("| what | map | numpy (before) | C++ (now) | now / before |")
    print("|---|--:|--:|--:|--:|")
    rng = np.random.default_rng(0)
    side = args.inflate_side
    blocked = rng.random((side, side)) < args.density
    for r in args.radii:
        want = ndimage.distance_transform_edt(~blocked) <= r + 1e-9
        assert np.array_equal(rmbcore.inflate(blocked, r), want) and np.array_equal(numpy_inflate(blocked, r), want)
        old, new = alternate(lambda r=r: numpy_inflate(blocked, r), lambda r=r: rmbcore.inflate(blocked, r),
                             args.repeat)
        print(f"| inflate, radius {r:g} | {side}² | {ms(old)} | {ms(new)} | {new / old:.3f} |")
    for side in args.sides:
        blocked = np.random.default_rng(0).random((side, side)) < args.density
        exact = np.rint(ndimage.distance_transform_edt(~blocked) ** 2)
        assert np.array_equal(squared_distance_transform(blocked), exact)
        old, new = alternate(lambda b=blocked: np.sqrt(numpy_squared(b)), lambda b=blocked: distance_transform(b),
                             args.repeat)
        print(f"| distance_transform | {side}² | {ms(old)} | {ms(new)} | {new / old:.3f} |")
        assert np.array_equal(rmbcore.costmap(blocked, **PARAMETERS).values, numpy_costmap(blocked))
        old, new = alternate(lambda b=blocked: rmbcore.Costmap(numpy_costmap(b), **PARAMETERS),
                             lambda b=blocked: rmbcore.costmap(b, **PARAMETERS), args.repeat)
        print(f"| costmap() | {side}² | {ms(old)} | {ms(new)} | {new / old:.3f} |")
        codes = rmbcore.costmap(blocked, **PARAMETERS).values
        got, want = rmbcore.traversal_costs(codes), numpy_traversal_costs(codes)
        assert np.array_equal(got.grid, want[0]) and np.array_equal(got.costs, want[1])
        old, new = alternate(lambda c=codes: numpy_traversal_costs(c), lambda c=codes: rmbcore.traversal_costs(c),
                             args.repeat * 5)
        print(f"| traversal_costs | {side}² | {ms(old)} | {ms(new)} | {new / old:.3f} |")


if __name__ == "__main__":
    main()
