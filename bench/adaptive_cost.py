"""Two readings of the paper's adaptive cost (Eqs. 2-3), side by side with A*.

* accumulated (docs/design.md §3, the default): g(q) = g(cn) + |q - cn| + alpha h(q)
* ordering only: g stays geometric and OPEN is ordered by f = g + (1 + alpha) h,
  i.e. ``rmbcore.plan(..., alpha=0, weight=1 + alpha)``

Usage: python bench/adaptive_cost.py [--dataset DIR] [--size 261x261] [--maps 40] [--step 4]
Prints mean expansions and path cost per configuration, and the reduction against A*.
"""

from __future__ import annotations

import argparse
import itertools

import numpy as np

import rmbcore
from rmbcore.paper import datasets


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", default="../shared/datasets/motion_planning_datasets")
    parser.add_argument("--size", default="261x261", choices=datasets.SIZES)
    parser.add_argument("--maps", type=int, default=40, help="first K maps of each family")
    parser.add_argument("--step", type=int, default=4, help="take every STEP-th of them")
    parser.add_argument("--alpha", type=float, default=0.007)
    args = parser.parse_args()
    configs = {"astar": {"algorithm": "astar"}}
    for n in (1, 3):
        configs[f"rmb n={n} accumulated"] = {"n": n, "alpha": args.alpha}
        configs[f"rmb n={n} ordering"] = {"n": n, "alpha": 0.0, "weight": 1.0 + args.alpha}
        configs[f"rmb n={n} alpha=0"] = {"n": n, "alpha": 0.0}
    expanded = {k: [] for k in configs}
    cost = {k: [] for k in configs}
    for family in datasets.FAMILIES:
        for m in itertools.islice(datasets.prepared_maps(args.dataset, family, args.size), 0, args.maps, args.step):
            planner = rmbcore.Planner(m.grid)
            for name, options in configs.items():
                r = planner.plan(m.start, m.goal, **options)
                expanded[name].append(r.expanded)
                cost[name].append(r.cost)
    base = np.mean(expanded["astar"])
    print(f"{len(expanded['astar'])} maps of {args.size}")
    for name in configs:
        e = np.mean(expanded[name])
        fewer = 100 * (1 - e / base)
        print(f"{name:24s} expanded {e:9.1f} ({fewer:6.1f} % fewer than A*)  cost {np.mean(cost[name]):.2f}")


if __name__ == "__main__":
    main()
