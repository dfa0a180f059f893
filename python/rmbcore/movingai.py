"""Moved to :mod:`rmbcore.maps.movingai`; ``rmbcore.movingai`` is the same module under its old name."""

import sys

from .maps import movingai as _movingai

sys.modules[__name__] = _movingai
