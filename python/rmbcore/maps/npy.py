"""numpy maps: a 2-D ``.npy`` array, non-zero = blocked (as in :func:`rmbcore.plan`)."""

from __future__ import annotations

import os

import numpy as np

from .._files import replacing
from ..errors import MapFormatError
from .model import GridMap

__all__ = ["read_npy", "write_npy"]


def read_npy(path: str | os.PathLike[str]) -> GridMap:
    """Read a 2-D numeric or bool ``.npy`` array; non-zero is blocked (as in :func:`rmbcore.plan`)."""
    try:
        array = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise MapFormatError(f"{path}: cannot read the file (no such file)") from None
    except (OSError, ValueError, EOFError) as exc:
        raise MapFormatError(f"{path}: not a readable .npy array ({str(exc)[:100]})") from None
    if not isinstance(array, np.ndarray):
        raise MapFormatError(f"{path}: expected one array, got {type(array).__name__}")
    if array.ndim != 2 or array.size == 0:
        raise MapFormatError(f"{path}: expected a non-empty 2-D array, got shape {array.shape}")
    if not (np.issubdtype(array.dtype, np.number) or array.dtype == np.bool_):
        raise MapFormatError(f"{path}: expected a numeric or bool array, got dtype {array.dtype}")
    if np.issubdtype(array.dtype, np.floating) and not np.isfinite(array).all():
        r, c = np.argwhere(~np.isfinite(array))[0]
        raise MapFormatError(f"{path}: cell ({r}, {c}) is {array[r, c]!r}, not a finite number")
    return GridMap(array != 0, source=str(path))


def write_npy(gridmap: GridMap, path: str | os.PathLike[str]) -> None:
    """Write the bool occupancy as ``.npy`` (no pickle), atomically: a failed write leaves the old file."""
    with replacing(path) as (tmp,):
        with open(tmp, "wb") as f:
            np.save(f, gridmap.occupancy, allow_pickle=False)
