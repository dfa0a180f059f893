"""Whether two results databases hold the same rows, every column but the measured ``time_s``.

Usage::

    python bench/same_rows.py OUT_A/results.sqlite OUT_B/results.sqlite

Prints the row counts and ``same rows`` (exit 0), or the first differing rows (exit 1).
"""

from __future__ import annotations

import sqlite3
import sys


def rows(path: str) -> tuple[list[str], list[tuple]]:
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        names = [r[1] for r in con.execute("PRAGMA table_info(runs)") if r[1] != "time_s"]
        return names, con.execute(f"SELECT {', '.join(names)} FROM runs ORDER BY map_id, query, config").fetchall()
    finally:
        con.close()


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    (names_a, a), (names_b, b) = rows(argv[0]), rows(argv[1])
    if names_a != names_b:
        print(f"different columns: {names_a} / {names_b}")
        return 1
    print(f"{len(a)} rows / {len(b)} rows")
    if a == b:
        print("same rows (every column but time_s)")
        return 0
    for x, y in [(x, y) for x, y in zip(a, b) if x != y][:5]:
        print(f"differ:\n  {x}\n  {y}")
    return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
