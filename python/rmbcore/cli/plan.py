"""``rmbcore plan``: one query on a map file, printed, optionally drawn.

    rmbcore plan MAP --start R,C --goal R,C [--algorithm rmb --n 3 --alpha A
                 --heuristic H --diagonal D --strict] [--robot-radius M] [--smooth]
                 [--plot out.png] [--json]
    rmbcore plan MAP.yaml --start-world X,Y --goal-world X,Y ...
    rmbcore plan MAP --costmap [--robot-radius M] [--inflation-radius R]
                 [--cost-scaling-factor K] [--cost-travel-multiplier C]
                 [--compare-occupancy] [--plot out.png] ...

MAP is anything :func:`rmbcore.load_map` reads (ROS YAML, PNG/PGM/BMP,
MovingAI ``.map``, ``.npy``). Cells are ``row,col`` (row 0 is the top of the
image); world poses are ``x,y`` in metres in the map frame. ``--robot-radius``
is in metres (cells on maps without a resolution). Exit status: 0 a path was
found, 1 none was (``no_path``, or ``not_found`` with ``--strict``), 2 bad input
(3 out of memory or disk, 4 an internal error: see :mod:`rmbcore.cli`). ``--json``
prints strict JSON: a number that is not finite is ``null``.

``--costmap`` plans over a nav2-style costmap of the map (:func:`rmbcore.costmap`:
``--robot-radius`` is the inscribed radius, ``--inflation-radius`` and
``--cost-scaling-factor`` the inflation layer's, nav2's defaults
(:mod:`rmbcore.costmaps.codes`); cells and per cell on maps without a resolution), with cell costs
``1 + C * code / 252`` (:func:`rmbcore.traversal_costs`); a costmap file saved
by :func:`rmbcore.save_map` is planned over as it is. ``--compare-occupancy``
also plans without costs on the same inscribed-radius grid and prints and draws
that path.
"""

from __future__ import annotations

import argparse
import json
import math
import re
from typing import Any

from .. import registry
from ..costmaps.codes import COST_SCALING_FACTOR, COST_TRAVEL_MULTIPLIER, INFLATION_RADIUS, NAV2_DEFAULTS
from ..errors import InvalidOptionError
from ..registry import OPTIONS

_UNSIGNED = r"(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
_NUMBER = rf"[+-]?{_UNSIGNED}"
_INT_PAIR = re.compile(r"\s*([+-]?\d{1,18})\s*,\s*([+-]?\d{1,18})\s*")
_REAL_PAIR = re.compile(rf"\s*({_NUMBER})\s*,\s*({_NUMBER})\s*")


def parse_cell(text: str, option: str = "--start") -> tuple[int, int]:
    """Parse ``"R,C"`` into a ``(row, col)`` pair of integers.

    Raises :class:`~rmbcore.errors.InvalidOptionError` naming the option and
    the text when it is not two integers separated by a comma.

    >>> parse_cell("12, 40")
    (12, 40)
    >>> parse_cell("12;40", "--goal")
    Traceback (most recent call last):
    ...
    rmbcore._core.InvalidOptionError: --goal: expected R,C (two integers, row then column), got '12;40'
    """
    if not isinstance(text, str):
        raise TypeError(f"{option}: expected a string 'R,C', got {type(text).__name__}")
    m = _INT_PAIR.fullmatch(text)
    if not m:
        raise InvalidOptionError(f"{option}: expected R,C (two integers, row then column), got {text!r}")
    return int(m.group(1)), int(m.group(2))


def parse_point(text: str, option: str = "--start-world") -> tuple[float, float]:
    """Parse ``"X,Y"`` (metres) into a pair of finite floats.

    >>> parse_point("1.5,-2e-1")
    (1.5, -0.2)
    """
    if not isinstance(text, str):
        raise TypeError(f"{option}: expected a string 'X,Y', got {type(text).__name__}")
    m = _REAL_PAIR.fullmatch(text)
    if not m:
        raise InvalidOptionError(f"{option}: expected X,Y (two numbers in metres), got {text!r}")
    x, y = float(m.group(1)), float(m.group(2))
    if not (math.isfinite(x) and math.isfinite(y)):
        raise InvalidOptionError(f"{option}: the point {text!r} is not finite")
    return x, y


def register(subparsers: Any) -> None:
    """Add the ``plan`` subcommand."""
    p = subparsers.add_parser(
        "plan",
        help="plan one path on a map file (ROS YAML, image, MovingAI .map, .npy)",
        description=__doc__.split("\n\n")[2] if __doc__ else None,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("map", metavar="MAP", help="map file: .yaml/.yml, .png/.pgm/.bmp, .map or .npy")
    where = p.add_argument_group("start and goal (cells or world poses)")
    where.add_argument("--start", metavar="R,C", help="start cell, row,col")
    where.add_argument("--goal", metavar="R,C", help="goal cell, row,col")
    where.add_argument("--start-world", metavar="X,Y", help="start in metres in the map frame")
    where.add_argument("--goal-world", metavar="X,Y", help="goal in metres in the map frame")
    planner = p.add_argument_group("planner")
    # Defaults and choices are the registry's (rmbcore.registry); the values are checked by plan().
    o = OPTIONS
    planner.add_argument("--algorithm", default=o["algorithm"].default,
                         help=f"planner (see 'rmbcore algorithms'); default {o['algorithm'].default}")
    planner.add_argument("--n", type=int, default=o["n"].default,
                         help=f"RMB motion block size (default {o['n'].default})")
    planner.add_argument("--alpha", type=float, default=o["alpha"].default,
                         help=f"RMB adaptive-cost weight ({o['alpha'].default:g})")
    planner.add_argument("--heuristic", default=o["heuristic"].default, help=" or ".join(o["heuristic"].choices))
    planner.add_argument("--diagonal", default=o["diagonal"].default,
                         help=", ".join(o["diagonal"].choices[:-1]) + " or " + o["diagonal"].choices[-1])
    planner.add_argument("--successors", default=o["successors"].default, choices=o["successors"].choices,
                         help=f"RMB successor rule: {o['successors'].default} (default) or paper "
                              "(the paper's reading)")
    planner.add_argument("--corridor", type=int, default=o["corridor"].default, metavar="R",
                         help="RMB: then an optimal search over the cells within R of RMB's path "
                              f"(0 to {o['corridor'].max}; default {o['corridor'].default}: RMB alone)")
    planner.add_argument("--open-list", default=o["open_list"].default,
                         help="astar, dijkstra: the OPEN list, " + ", ".join(o["open_list"].choices)
                              + f" (default {o['open_list'].default})")
    planner.add_argument("--strict", action="store_true",
                         help="RMB: the paper's strict search, which may give up (status not_found)")
    robot = p.add_argument_group("robot and map")
    robot.add_argument("--robot-radius", type=float, default=0.0, metavar="M",
                       help="inflate obstacles by this radius (metres; cells if the map has no resolution)")
    robot.add_argument("--unknown", choices=("blocked", "free"), default=None,
                       help="unknown cells (ROS -1, transparent pixels): blocked (default) or free")
    robot.add_argument("--threshold", type=float, default=None,
                       help="images: grey level below which a pixel is blocked (128); "
                            "ROS YAML: occupancy percent at or above which a cell is blocked (65)")
    robot.add_argument("--negate", action="store_true", help="images: white pixels are obstacles")
    costs = p.add_argument_group("costmap (plan over nav2-style inflation costs)")
    costs.add_argument("--costmap", action="store_true",
                       help="plan over a costmap of the map (--robot-radius is its inscribed radius)")
    costs.add_argument("--inflation-radius", type=float, default=None, metavar="R",
                       help="inflation layer radius (metres; cells without a resolution); "
                            f"default {INFLATION_RADIUS:g}")
    costs.add_argument("--cost-scaling-factor", type=float, default=None, metavar="K",
                       help="decay 252 * exp(-K * (d - inscribed)) (per metre; per cell); "
                            f"default {COST_SCALING_FACTOR:g}")
    costs.add_argument("--cost-travel-multiplier", type=float, default=None, metavar="C",
                       help="cell cost 1 + C * code / 252 (nav2 Smac's cost_travel_multiplier); "
                            f"default {COST_TRAVEL_MULTIPLIER:g}")
    costs.add_argument("--compare-occupancy", action="store_true",
                       help="also plan on occupancy alone (same inscribed radius) and show that path")
    out = p.add_argument_group("output")
    out.add_argument("--smooth", action="store_true", help="shortcut the path's waypoints by line of sight")
    out.add_argument("--plot", metavar="OUT.png", help="draw the map, searched cells and path to this file")
    out.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    # argparse takes "-0.6,0.2" for an option because it is not a plain negative
    # number; ROS maps put the origin at negative coordinates, so widen its test.
    if hasattr(p, "_negative_number_matcher"):
        p._negative_number_matcher = re.compile(rf"^-{_UNSIGNED}(?:\s*,\s*{_NUMBER})?$")
    p.set_defaults(func=run)


def _map_options(args: argparse.Namespace, kind: str) -> dict[str, Any]:
    options: dict[str, Any] = {}
    if args.unknown is not None:
        if kind not in ("ros", "image"):
            raise InvalidOptionError(f"--unknown: {kind} maps have no unknown cells ({args.map})")
        options["unknown"] = args.unknown
    if args.threshold is not None:
        if kind == "ros":
            if not args.threshold.is_integer():
                raise InvalidOptionError(f"--threshold: ROS maps take a whole percent, got {args.threshold}")
            options["threshold"] = int(args.threshold)
        elif kind == "image":
            options["threshold"] = args.threshold
        else:
            raise InvalidOptionError(f"--threshold: does not apply to {kind} maps ({args.map})")
    if args.negate:
        if kind != "image":
            raise InvalidOptionError("--negate: for image maps only; ROS YAML has its own 'negate' key")
        options["negate"] = True
    return options


def _endpoints(args: argparse.Namespace, gridmap: Any) -> tuple[tuple[int, int], tuple[int, int]]:
    from ..planning.world import world_to_cell

    cells = []
    for name in ("start", "goal"):
        cell_text, world_text = getattr(args, name), getattr(args, f"{name}_world")
        if cell_text is not None and world_text is not None:
            raise InvalidOptionError(f"give --{name} or --{name}-world, not both")
        if cell_text is not None:
            cells.append(parse_cell(cell_text, f"--{name}"))
        elif world_text is not None:
            xy = parse_point(world_text, f"--{name}-world")
            try:
                cells.append(world_to_cell(gridmap, xy))
            except IndexError as exc:
                raise type(exc)(f"--{name}-world: {exc}") from None
        else:
            raise InvalidOptionError(f"missing --{name} R,C (or --{name}-world X,Y)")
    return cells[0], cells[1]


_COSTMAP_DEFAULTS = {name: NAV2_DEFAULTS[name] for name in ("inflation_radius", "cost_scaling_factor",
                                                             "cost_travel_multiplier")}


def _costmap_for(args: argparse.Namespace, gridmap: Any) -> Any:
    """The costmap to plan over, or None when planning on occupancy alone."""
    from ..costmaps.model import Costmap, costmap

    inflation_options = ("inflation_radius", "cost_scaling_factor")
    given = [name for name in inflation_options if getattr(args, name) is not None]
    if isinstance(gridmap, Costmap):
        if given or args.robot_radius:
            option = "--" + (given[0] if given else "robot_radius").replace("_", "-")
            raise InvalidOptionError(f"{option}: {args.map} is a costmap already; it is planned over as it is")
        return gridmap
    needs = given + (["cost_travel_multiplier"] if args.cost_travel_multiplier is not None else [])
    needs += ["compare_occupancy"] if args.compare_occupancy else []
    if not args.costmap:
        if needs:
            raise InvalidOptionError(f"--{needs[0].replace('_', '-')}: only with --costmap")
        return None
    if args.smooth:
        raise InvalidOptionError("--smooth shortcuts by line of sight and ignores costs; not with --costmap")
    values = {name: getattr(args, name) for name in inflation_options}
    values = {k: (_COSTMAP_DEFAULTS[k] if v is None else v) for k, v in values.items()}
    try:
        return costmap(gridmap, inscribed_radius=args.robot_radius, **values)
    except ValueError as exc:
        raise InvalidOptionError(f"--costmap: {exc}") from None


def run(args: argparse.Namespace) -> int:
    """Execute ``rmbcore plan``; return the exit status (0 found, 1 not)."""
    from .. import maps
    from ..costmaps.inflation import inflate
    from ..costmaps.model import check_cells, traversal_costs
    from ..planning.api import plan
    from ..planning.world import cell_to_world

    kind = maps.map_format(args.map)
    gridmap = maps.load_map(args.map, **_map_options(args, kind))
    start, goal = _endpoints(args, gridmap)
    options = dict(
        algorithm=args.algorithm, n=args.n, alpha=args.alpha, heuristic=args.heuristic,
        diagonal=args.diagonal, complete=not args.strict, successors=args.successors,
        corridor=args.corridor, open_list=args.open_list,
    )
    cm = _costmap_for(args, gridmap)
    registry.check(has_costs=cm is not None, **options)  # a bad value or combination: a typed error naming it
    args.costmap = cm is not None  # a costmap file is planned over too
    occupancy_result = None
    if cm is None:
        result = plan(gridmap, start, goal, robot_radius=args.robot_radius, record_expanded=bool(args.plot),
                      **options)
    else:
        multiplier = args.cost_travel_multiplier
        if multiplier is None:
            multiplier = _COSTMAP_DEFAULTS["cost_travel_multiplier"]
        grid, costs = traversal_costs(cm, cost_travel_multiplier=multiplier, unknown=args.unknown or "blocked")
        check_cells(cm, grid, [("start", start), ("goal", goal)])
        result = plan(grid, start, goal, costs=costs, record_expanded=bool(args.plot), **options)
        if args.compare_occupancy:
            occupancy_result = plan(grid, start, goal, **options)
    raw_cost = result.cost
    if args.smooth and result.found:
        from ..planning.smoothing import smooth

        planned_on = inflate(gridmap, args.robot_radius) if args.robot_radius else gridmap
        result = smooth(result, planned_on)
    metric = gridmap.resolution != 1.0 or gridmap.origin != (0.0, 0.0, 0.0)
    plot_path = _plot(gridmap, result, args, start, goal, cm, occupancy_result) if args.plot else None
    if args.json:
        doc: dict[str, Any] = {
            "map": str(args.map), "format": kind, "shape": list(gridmap.shape),
            "resolution": gridmap.resolution, "origin": list(gridmap.origin),
            "start": list(start), "goal": list(goal),
            "status": result.status, "found": result.found,
            "cost": result.cost if result.found else None,
            "cost_m": result.cost * gridmap.resolution if result.found else None,
            "cost_before_smoothing": (raw_cost if result.found else None) if args.smooth else None,
            "expanded": result.expanded, "generated": result.generated, "checked": result.checked,
            "time_s": result.time_s, "algorithm": result.algorithm, "options": result.options,
            "robot_radius": args.robot_radius, "smoothed": bool(args.smooth),
            "weighted_cost": result.weighted_cost if result.found else None,
            "costmap": None if cm is None else cm.parameters,
            "occupancy_only": None if occupancy_result is None else {
                "status": occupancy_result.status,
                "cost": occupancy_result.cost if occupancy_result.found else None,
                "expanded": occupancy_result.expanded,
                "path": occupancy_result.path.tolist(),
            },
            "path": result.path.tolist(),
            "path_world": cell_to_world(gridmap, result.path).tolist() if len(result.path) else [],
            "plot": None if plot_path is None else str(plot_path),
        }
        print(json.dumps(_json_safe(doc), allow_nan=False))
    else:
        unit = f"{gridmap.resolution:g} m/cell" if metric else "no resolution"
        lines = [
            ("map", f"{args.map} ({kind}, {gridmap.shape[0]} x {gridmap.shape[1]} cells, {unit})"),
            ("start", _describe(gridmap, start, metric)),
            ("goal", _describe(gridmap, goal, metric)),
            ("algorithm", _algorithm_line(result, args)),
            ("status", result.status),
        ]
        if result.found:
            cost = f"{result.cost:.3f} cells"
            if metric:
                cost += f" = {result.cost * gridmap.resolution:.3f} m"
            if args.smooth:
                cost += f" (smoothed from {raw_cost:.3f}; {len(result.path)} waypoints)"
            lines.append(("cost", cost))
            if cm is not None:
                lines.append(("weighted cost", f"{result.weighted_cost:.3f} (over the costmap's cell costs)"))
        if occupancy_result is not None:
            text = occupancy_result.status
            if occupancy_result.found:
                text += f", cost {occupancy_result.cost:.3f} cells, {occupancy_result.expanded} expanded"
            lines.append(("occupancy only", text))
        lines += [
            ("expanded", str(result.expanded)),
            ("time", f"{result.time_s * 1e3:.3f} ms"),
        ]
        if plot_path is not None:
            lines.append(("plot", str(plot_path)))
        width = max(len(k) for k, _ in lines)
        for key, value in lines:
            print(f"{key:<{width}}  {value}")
    return 0 if result.found else 1


def _json_safe(value: Any) -> Any:
    """``value`` with every float that is not finite replaced by None: JSON has no Infinity or NaN.

    >>> _json_safe({"cost_m": float("inf"), "path": [[0.5, float("nan")]], "n": 3})
    {'cost_m': None, 'path': [[0.5, None]], 'n': 3}
    """
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def _describe(gridmap: Any, cell: tuple[int, int], metric: bool) -> str:
    from ..planning.world import cell_to_world

    text = f"cell {cell[0]},{cell[1]}"
    if metric:
        x, y = cell_to_world(gridmap, cell)
        text += f" (x {x:.3f} m, y {y:.3f} m)"
    return text


def _algorithm_line(result: Any, args: argparse.Namespace) -> str:
    parts = [result.algorithm]
    if result.algorithm == "rmb":
        parts.append(f"n={args.n} alpha={args.alpha:g}" + (" strict" if args.strict else ""))
    if args.robot_radius:
        parts.append(f"robot radius {args.robot_radius:g}")
    if args.costmap:
        parts.append("over a costmap")
    return ", ".join(parts)


def _plot(
    gridmap: Any, result: Any, args: argparse.Namespace, start: Any, goal: Any, cm: Any = None,
    occupancy_result: Any = None,
) -> Any:
    """Draw the plan into ``args.plot``; return the path written (``.png`` added to a path without extension)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..costmaps.inflation import inflate
    from ..plot import plot_result, save_figure

    bits = [f"{gridmap.source}"]
    if args.robot_radius:
        bits.append(f"robot radius {args.robot_radius:g}")
    if args.smooth:
        bits.append("smoothed")
    if cm is not None:
        p = cm.parameters
        bits.append(
            f"costmap: inscribed {p['inscribed_radius']:g}, inflation {p['inflation_radius']:g}, "
            f"scaling {p['cost_scaling_factor']:g}"
        )
    inflated = inflate(gridmap, args.robot_radius) if args.robot_radius and cm is None else None
    ax = plot_result(gridmap, result, caption=", ".join(bits), inflated=inflated, costs=cm,
                     compare=occupancy_result)
    try:
        return save_figure(ax.figure, args.plot, dpi=120, bbox_inches="tight")
    except OSError as exc:  # the errno stays: a full disk is out of resources (exit 3), a missing folder bad input
        raise OSError(exc.errno, f"--plot: cannot write {args.plot!r} ({exc.strerror or exc})") from None
    finally:
        plt.close(ax.figure)
