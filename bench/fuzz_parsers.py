"""Fuzz the text parsers with hypothesis: only documented, typed errors may come out.

The generators and targets are in ``tests/parser_fuzz.py`` (the suite runs a
short run of them); this is the full run::

    python bench/fuzz_parsers.py --examples 100000          # the full run (bench/README.md)
    python bench/fuzz_parsers.py --examples 3000 --seed 1   # a quick one
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from parser_fuzz import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
