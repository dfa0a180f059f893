"""Optimal robot-motion-block selection (Eqs. 5-7) and the paper's evaluation measures (Eqs. 8-9).

Kabir et al., "Enhanced Robot Motion Block of A-star Algorithm for Robotic Path
Planning", Section III-C: the means of p = 3 parameters (search cells, path
cost, time) per motion block n are brought into [0, R] (Eq. 5, R = 1000),
averaged over the parameters (Eq. 6), averaged over the q map types, and the
n with the smallest score is the optimal RMB (Eq. 7). Section IV-B: the impact
of Eq. 8 and the performance percentage of Eq. 9.

The same selection runs on any set of maps (:func:`select_n`, the command
``rmbcore select-n MAPS...``): RMB A* with n = 1..N on every query of every
map, the means per map type and n, Eqs. 5-7 on them.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidOptionError

#: Range of Eq. 5's ranged values.
R_RANGE = 1000.0
#: A spread of means at or below this fraction of their magnitude is rounding: Eq. 5 treats them as equal.
EQUAL_SPREAD = 1e-9
#: The motion-block sizes of the paper's experiment.
N_VALUES: tuple[int, ...] = (1, 2, 3, 4, 5, 6)
#: The p = 3 parameters of Eq. 6, as ``runs`` columns.
PARAMETERS: tuple[str, ...] = ("expanded", "cost", "time_s")
PARAMETER_LABELS: dict[str, str] = {"expanded": "search cells", "cost": "path cost", "time_s": "time (s)"}


def ranged(values: ArrayLike, R: float = R_RANGE) -> np.ndarray:
    """Eq. 5: bring ``values`` (one parameter's means over n) into ``[0, R]``.

    ``Ra_j = R * (A_j - min A) / (max A - min A)``. When every value is equal
    (max = min) the ranged values are 0; so they are when the spread is
    floating-point rounding (below :data:`EQUAL_SPREAD` of the magnitude,
    e.g. one path's length summed over other waypoints), which the division
    would otherwise blow up to 0 or R. NaN entries (a motion block that was
    not run) stay NaN and do not take part in the min and max.

    >>> ranged([10.0, 20.0, 30.0]).tolist()
    [0.0, 500.0, 1000.0]
    >>> ranged([5.0, 5.0]).tolist(), ranged([46.899, 46.899 + 1e-14]).tolist()
    ([0.0, 0.0], [0.0, 0.0])
    """
    array = np.asarray(values, dtype=float)
    if array.ndim != 1:
        raise ValueError(f"ranged() takes a 1-D sequence, got shape {array.shape}")
    result = np.full(array.shape, np.nan)
    finite = np.isfinite(array)
    if not finite.any():
        return result
    low, high = array[finite].min(), array[finite].max()
    equal = high - low <= EQUAL_SPREAD * max(abs(high), abs(low))
    result[finite] = 0.0 if equal else R * (array[finite] - low) / (high - low)
    return result


def ranged_average(rows: ArrayLike) -> np.ndarray:
    """Eq. 6: the element-wise mean of the p ranged rows (p = 3: cells, cost, time).

    >>> ranged_average([[1000, 0], [0, 1000], [1000, 500]]).round(2).tolist()
    [666.67, 500.0]
    """
    array = np.asarray(rows, dtype=float)
    if array.ndim != 2 or array.shape[0] == 0:
        raise ValueError(f"ranged_average() takes p rows of equal length, got shape {array.shape}")
    return array.mean(axis=0)


class Selection(NamedTuple):
    """The outcome of Eq. 7: the selected motion block ``n`` and the score of each n."""

    n: int
    scores: dict[int, float]


def optimal_rmb(
    per_map_type_averages: Mapping[str, ArrayLike] | Sequence[ArrayLike],
    n_values: Sequence[int] = N_VALUES,
) -> Selection:
    """Eq. 7: the n whose Eq. 6 average, meaned over the q map types, is smallest.

    ``per_map_type_averages`` holds one Eq. 6 row per map type (q = 5 in the
    paper), as a mapping or a sequence; entry ``j`` of each row belongs to
    ``n_values[j]``. An n whose score is NaN (not run for some map type) is
    not selectable.

    >>> selection = optimal_rmb({"forest": [600, 100, 300], "mazes": [700, 200, 100]}, n_values=(1, 2, 3))
    >>> selection.n, selection.scores
    (2, {1: 650.0, 2: 150.0, 3: 200.0})
    """
    rows = list(per_map_type_averages.values()) if isinstance(per_map_type_averages, Mapping) else list(
        per_map_type_averages
    )
    array = np.asarray(rows, dtype=float)
    if array.ndim != 2 or array.shape[0] == 0 or array.shape[1] != len(n_values):
        raise ValueError(
            f"optimal_rmb() takes q rows of {len(n_values)} values (one per n in {tuple(n_values)}), "
            f"got shape {array.shape}"
        )
    scores = array.mean(axis=0)
    if not np.isfinite(scores).any():
        raise ValueError("optimal_rmb(): no motion block has a score for every map type")
    best = int(np.nanargmin(np.where(np.isfinite(scores), scores, np.nan)))
    return Selection(int(n_values[best]), {int(n): float(s) for n, s in zip(n_values, scores)})


def impact(conventional: ArrayLike, proposed: ArrayLike) -> float:
    """Eq. 8: percentage reduction of the mean over the m sizes, conventional -> proposed.

    ``IE = (mean(x) - mean(y)) / mean(x) * 100``; positive means the proposed
    value is smaller. A scalar is a single size.

    >>> round(impact([46878.88], [2824.45]), 2)  # Table IV averages: A* vs proposed
    93.98
    """
    x = np.atleast_1d(np.asarray(conventional, dtype=float))
    y = np.atleast_1d(np.asarray(proposed, dtype=float))
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"impact() needs the same sizes on both sides, got {x.shape} and {y.shape}")
    mean_x = float(x.mean())
    if mean_x == 0:
        raise ValueError("impact(): the conventional mean is 0; the reduction is undefined")
    return (mean_x - float(y.mean())) / mean_x * 100.0


def performance(values: ArrayLike, maximum: float) -> float:
    """Eq. 9: the mean of the per-size values as a percentage of ``maximum``.

    >>> round(performance([43440.25, 73496.51, 137696.72], 133654.33), 2)  # Dijkstra cells, Fig. 14
    63.51
    """
    if not maximum > 0:
        raise ValueError(f"performance(): the maximum must be > 0, got {maximum!r}")
    return float(np.mean(np.atleast_1d(np.asarray(values, dtype=float)))) / float(maximum) * 100.0



def ranged_block(means: Mapping[str, ArrayLike], parameters: Sequence[str] = PARAMETERS) -> dict[str, np.ndarray]:
    """Eqs. 5-6 on one map type: ``{parameter: Ra, ..., "average": Ra'}`` from the means per n.

    >>> block = ranged_block({"expanded": [30, 20, 10], "cost": [10, 11, 12], "time_s": [3, 2, 1]})
    >>> block["cost"].tolist(), block["average"].round(2).tolist()
    ([0.0, 500.0, 1000.0], [666.67, 500.0, 333.33])
    """
    block = {p: ranged(means[p]) for p in parameters}
    block["average"] = ranged_average([block[p] for p in parameters])
    return block


def select_from_rows(
    rows: Iterable[Mapping[str, Any]],
    n_values: Sequence[int],
    parameters: Sequence[str] = PARAMETERS,
) -> tuple[list[dict[str, Any]], Selection, list[str]]:
    """Eqs. 5-7 on per-query rows (``map_type``, ``map``, ``query``, ``n``, ``status``, and the parameters).

    Per map type and n, every parameter is meaned over the queries that every
    n found (``compared``), so each n is measured on the same queries and a
    search that gave up (strict mode's ``not_found``, cheap because it stops
    early) does not count as a fast one; ``found`` says how many each n found.
    A map type with no such query is left out. Returns the table rows, the
    selection and the map types left out.
    """
    by_type: dict[str, dict[tuple[str, int], dict[int, Mapping[str, Any]]]] = {}
    for row in rows:
        by_type.setdefault(row["map_type"], {}).setdefault((row["map"], row["query"]), {})[int(row["n"])] = row
    table: list[dict[str, Any]] = []
    averages: dict[str, np.ndarray] = {}
    excluded = []
    for map_type, queries in by_type.items():
        complete = [q for q in queries.values() if all(n in q for n in n_values)]
        common = [q for q in complete if all(q[n]["status"] == "found" for n in n_values)]
        if not common:
            excluded.append(map_type)
            continue
        means = {p: [float(np.mean([q[n][p] for q in common])) for n in n_values] for p in parameters}
        block = ranged_block(means, parameters)
        averages[map_type] = block["average"]
        for j, n in enumerate(n_values):
            entry: dict[str, Any] = {"map_type": map_type, "n": int(n), "queries": len(complete),
                                     "found": sum(q[n]["status"] == "found" for q in complete),
                                     "compared": len(common)}
            entry.update({p: means[p][j] for p in parameters})
            entry.update({f"Ra {p}": float(block[p][j]) for p in parameters})
            entry["Ra'"] = float(block["average"][j])
            table.append(entry)
    if not averages:
        raise InvalidOptionError(
            "no map type has a query that every n = "
            f"{', '.join(map(str, n_values))} found, so no n can be compared with another"
            + (f" (left out: {', '.join(excluded)})" if excluded else "")
        )
    return table, optimal_rmb(averages, n_values), excluded
