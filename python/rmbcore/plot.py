"""Pictures of a plan: the map, the searched cells, the path, start and goal.

The style is the paper's Fig. 8 (Kabir et al., Section IV): obstacles black,
free space white, searched (expanded) cells as cyan crosses, the path red, the
start green and the goal blue. Maps are drawn upright, with row 0 on top
(``origin="upper"``, the image's own orientation); a :class:`~rmbcore.maps.GridMap`
whose resolution or origin is known (and whose yaw is 0) is drawn in metres in
the map frame, anything else in cell indices (x = column, y = row).

Matplotlib is imported only when a picture is drawn, and never shown: the
caller saves or shows the figure (``ax.figure.savefig(...)``), so this works
under the non-interactive Agg backend.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .costmaps.codes import INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE, MAX_NON_OBSTACLE, NO_INFORMATION
from .planning.api import PlanResult, as_grid

SEARCHED_COLOUR = "cyan"
PATH_COLOUR = "red"
START_COLOUR = "green"
GOAL_COLOUR = "blue"
UNKNOWN_GREY = 0.78  # drawn between white (free) and black (blocked)
INFLATION_COLOUR = "#c6d4ea"  # free on the map, but within the robot's radius of an obstacle
COST_COLOURMAP = "YlGnBu"  # costmap codes 1..252: pale far from obstacles, dark blue next to them
INSCRIBED_COLOUR = "#6a3d9a"  # costmap code 253: the robot's centre there puts it on an obstacle
COMPARE_COLOUR = "#ff7f00"  # the occupancy-only path drawn beside a costmap plan


def _metric(grid: Any) -> bool:
    from .maps import GridMap

    return isinstance(grid, GridMap) and grid.origin[2] == 0 and (
        grid.resolution != 1.0 or grid.origin[:2] != (0.0, 0.0)
    )


def plot_result(
    grid: Any,
    result: Any = None,
    ax: Any = None,
    show_searched: bool = True,
    *,
    title: str | None = None,
    caption: str | None = None,
    legend: bool = True,
    path_width: float | None = None,
    marker_size: float | None = None,
    inflated: Any = None,
    costs: Any = None,
    compare: Any = None,
    compare_label: str = "occupancy only",
) -> Any:
    """Draw a map and, optionally, one plan on it; return the matplotlib Axes.

    Parameters
    ----------
    grid : array-like or GridMap
        The map (non-zero = blocked). A GridMap with a resolution is drawn in
        metres; its unknown cells are grey.
    result : PlanResult, WorldPlan or None
        The plan to draw (``plan(..., record_expanded=True)`` to have searched
        cells). ``None`` draws the map alone.
    ax : matplotlib Axes, optional
        Where to draw; a new figure is made when omitted.
    show_searched : bool
        Draw ``result.expanded_cells`` as cyan crosses (when recorded).
    title : str, optional
        Axes title; by default the algorithm, status, cost and expanded count.
    caption : str, optional
        A line of text under the axes.
    legend : bool
        Add a legend naming path, start, goal and searched cells.
    path_width, marker_size : float, optional
        Line width of the path and size of the start/goal markers (points);
        scaled to the map size when omitted.
    inflated : (H, W) bool array, optional
        The grid the plan searched after inflation (:func:`rmbcore.inflate`);
        cells it blocks beyond the map's own obstacles are tinted.
    costs : Costmap or (H, W) uint8 array of nav2 codes, optional
        Drawn as a colour layer under the path, as RViz draws a costmap:
        inflated codes 1..252 on a pale-to-dark ramp (with a colour bar),
        inscribed (253) purple, lethal (254) black, unknown (255) grey.
    compare : PlanResult, optional
        A second path drawn dashed (e.g. the occupancy-only plan beside a
        costmap plan), labelled ``compare_label``.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> import numpy as np, rmbcore
    >>> grid = np.zeros((30, 40), bool); grid[5:25, 20] = True
    >>> r = rmbcore.plan(grid, (15, 5), (15, 35), record_expanded=True)
    >>> ax = plot_result(grid, r)
    >>> ax.get_title()
    'rmb (n=3): found, cost 39.94, 57 searched cells'
    >>> ax.figure.savefig(__import__("os").devnull, format="png")
    """
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    from .planning.world import WorldPlan, cell_to_world

    if isinstance(result, WorldPlan):
        result = result.result
    if result is not None and not isinstance(result, PlanResult):
        raise TypeError(f"result must be a PlanResult, a WorldPlan or None, got {type(result).__name__}")
    blocked = as_grid(grid) != 0
    h, w = blocked.shape
    if ax is None:
        aspect = h / w
        width_in = 7.0
        _, ax = plt.subplots(figsize=(width_in, max(2.5, min(width_in * aspect + 0.8, 12.0))))

    # Map: 0 free (white), 1 unknown (grey), 2 blocked (black), 3 inflation (tint).
    shade = blocked.astype(np.uint8) * 2
    unknown = getattr(grid, "unknown", None)
    if unknown is not None:
        shade[unknown] = 1
    patches = []
    from matplotlib.patches import Patch

    if unknown is not None and unknown.any():
        patches.append(Patch(facecolor=(UNKNOWN_GREY,) * 3, label="unknown"))
    if inflated is not None:
        inflated = np.asarray(inflated) != 0
        if inflated.shape != blocked.shape:
            raise ValueError(f"inflated has shape {inflated.shape}, the map {blocked.shape}")
        shade[inflated & (shade == 0)] = 3
        patches.append(Patch(facecolor=INFLATION_COLOUR, label="robot radius"))
    codes = None
    if costs is not None:
        codes = np.asarray(getattr(costs, "values", costs))
        if codes.shape != blocked.shape:
            raise ValueError(f"costs has shape {codes.shape}, the map {blocked.shape}")
        shade[codes == INSCRIBED_INFLATED_OBSTACLE] = 4
        shade[codes == LETHAL_OBSTACLE] = 2
        shade[codes == NO_INFORMATION] = 1
        patches.append(Patch(facecolor=INSCRIBED_COLOUR, label=f"inscribed ({INSCRIBED_INFLATED_OBSTACLE})"))
    cmap = ListedColormap([(1, 1, 1), (UNKNOWN_GREY,) * 3, (0, 0, 0), INFLATION_COLOUR, INSCRIBED_COLOUR])
    metric = _metric(grid)
    if metric:
        ox, oy, _ = grid.origin
        extent = (ox, ox + grid.width_m, oy, oy + grid.height_m)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")

        def to_xy(cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            xy = cell_to_world(grid, cells).reshape(-1, 2)
            return xy[:, 0], xy[:, 1]
    else:
        extent = (-0.5, w - 0.5, h - 0.5, -0.5)
        ax.set_xlabel("column")
        ax.set_ylabel("row")

        def to_xy(cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            c = np.asarray(cells).reshape(-1, 2)
            return c[:, 1], c[:, 0]

    ax.imshow(shade, cmap=cmap, vmin=0, vmax=4, origin="upper", extent=extent, interpolation="nearest")
    if codes is not None:
        inflated_codes = np.ma.masked_where((codes == 0) | (codes > MAX_NON_OBSTACLE), codes)
        layer = ax.imshow(inflated_codes, cmap=COST_COLOURMAP, vmin=1, vmax=MAX_NON_OBSTACLE, origin="upper",
                          extent=extent, interpolation="nearest")
        # Below the legend, outside the axes on the right, so neither moves the map.
        bar = ax.figure.colorbar(layer, cax=ax.inset_axes((1.04, 0.0, 0.035, 0.4)))
        bar.set_label("costmap code", fontsize="small")
        bar.ax.tick_params(labelsize="small")
    scale = 300.0 / max(h, w)  # points per cell, roughly, on a 7-inch figure
    line_width = path_width if path_width is not None else float(np.clip(scale * 0.6, 1.0, 3.0))
    marker = marker_size if marker_size is not None else float(np.clip(scale * 2.5, 5.0, 11.0))

    if result is not None:
        searched = result.expanded_cells
        if show_searched and searched is not None and len(searched):
            x, y = to_xy(searched)
            ax.plot(x, y, "x", color=SEARCHED_COLOUR, markersize=float(np.clip(scale * 0.9, 1.5, 6.0)),
                    markeredgewidth=0.8, linestyle="none", label=f"searched cells ({len(searched)})")
        if compare is not None and len(compare.path):
            x, y = to_xy(compare.path)
            label = f"{compare_label} ({compare.algorithm}, {_length_text(compare, grid, metric)})"
            ax.plot(x, y, "--", color=COMPARE_COLOUR, linewidth=line_width, label=label, zorder=3)
        if len(result.path):
            x, y = to_xy(result.path)
            ax.plot(x, y, "-", color=PATH_COLOUR, linewidth=line_width, label="path", zorder=3)
            ax.plot(x[:1], y[:1], "o", color=START_COLOUR, markersize=marker, label="start", zorder=4,
                    markeredgecolor="black", markeredgewidth=0.6)
            ax.plot(x[-1:], y[-1:], "o", color=GOAL_COLOUR, markersize=marker, label="goal", zorder=4,
                    markeredgecolor="black", markeredgewidth=0.6)
        if title is None:
            opts = result.options
            name = result.algorithm + (f" (n={opts.get('n')})" if result.algorithm == "rmb" else "")
            if not result.found:
                cost = "no path"
            else:
                cost = "cost " + _length_text(result, grid, metric)
            title = f"{name}: {result.status}, {cost}, {result.expanded} searched cells"
        if legend:
            handles, _ = ax.get_legend_handles_labels()
            ax.legend(handles=handles + patches, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                      fontsize="small", frameon=False, borderaxespad=0.0)
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    if title:
        ax.set_title(title, fontsize="medium")
    if caption:
        # Below the x label: offset in points, so it does not depend on the figure size.
        ax.annotate(caption, xy=(0.0, 0.0), xycoords="axes fraction", xytext=(0, -36),
                    textcoords="offset points", va="top", fontsize="small")
    return ax


def _length_text(result: Any, grid: Any, metric: bool) -> str:
    if not result.found:
        return "no path"
    return f"{result.cost * grid.resolution:.2f} m" if metric else f"{result.cost:.2f}"


def save_figure(figure: Any, path: str | Any, *, dpi: int = 120, **options: Any) -> Any:
    """Save ``figure`` where ``path`` says and return the path actually written (a :class:`pathlib.Path`).

    The format is the extension's (``.png``, ``.svg``, ``.pdf``, ...; one
    matplotlib cannot write is an :class:`~rmbcore.errors.InvalidOptionError`).
    A path without an extension gets ``.png`` appended, as matplotlib does,
    and that is the path returned, unless it names an existing device or
    pipe (``/dev/stdout``): then the PNG is written into it. The picture is
    drawn in memory first and written by Python, checking every write, to a
    temporary file renamed over the target (docs/design.md §8): a full disk
    or a file size limit raises ``OSError`` (with its errno) and leaves no
    empty or partial file, and the old picture, if any, as it was.
    """
    import io
    import os
    import stat
    from pathlib import Path

    from ._files import replacing
    from .errors import InvalidOptionError

    target = Path(path)
    special = False
    if target.suffix:
        image_format = target.suffix[1:].lower()
    else:
        image_format = "png"
        try:
            special = not stat.S_ISREG(os.stat(target).st_mode) and not target.is_dir()
        except OSError:
            special = False
        if not special:
            target = target.with_name(target.name + ".png")
    supported = figure.canvas.get_supported_filetypes()
    if image_format not in supported:
        raise InvalidOptionError(
            f"{path}: matplotlib cannot write {image_format!r} pictures; use one of: {', '.join(sorted(supported))}"
        )
    encoded = io.BytesIO()
    figure.savefig(encoded, format=image_format, dpi=dpi, **options)
    if special:
        with open(target, "wb") as f:
            f.write(encoded.getbuffer())
        return target
    with replacing(target) as (tmp,):
        with open(tmp, "wb") as f:
            f.write(encoded.getbuffer())
    return target
