"""The exceptions rmbcore raises, all derived from the standard ones.

* :class:`OutOfGridError` (``IndexError``): a start or goal outside the grid.
* :class:`BlockedCellError` (``ValueError``): a start or goal on an obstacle.
* :class:`InvalidOptionError` (``ValueError``): a bad grid or option value.
* :class:`MapFormatError` (``ValueError``): a malformed map, scenario or
  map-metadata file; the message names the file, the line or key, and the value.
"""

from __future__ import annotations

from ._core import BlockedCellError, InvalidOptionError, OutOfGridError


class MapFormatError(ValueError):
    """A map, scenario or metadata file that cannot be read as its format says.

    The message starts with ``path:line:`` (or ``path: key 'name':``).
    """


__all__ = ["BlockedCellError", "InvalidOptionError", "MapFormatError", "OutOfGridError"]
