"""The results store of the experiment: ``OUT/results.sqlite``, its schema, the protocol check, CSV export.

The schema (``runs`` and ``meta``) is the contract between the runner and
:mod:`rmbcore.paper.report`: one row per (config, map_id, query); ``cost`` is the
polyline length of the path in cells, NULL when none was found; ``time_s`` is
the search's wall time in seconds measured in C++; ``optimal_cost`` is the A*
optimum of the query. The database is in WAL mode and written by one process
(the run's parent), one transaction per case, so an interrupted run loses no
finished case. The ``protocol`` meta row holds the run's settings; resuming
with other settings is refused, naming the key that differs
(docs/design.md §7).
"""

from __future__ import annotations

import csv
import json
import os
import sqlite3
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

__all__ = [
    "COLUMNS",
    "DB_NAME",
    "SCHEMA",
    "ProtocolMismatchError",
    "ResultsDatabaseError",
    "check_protocol",
    "database_error",
    "export_csv",
    "finished_maps",
    "open_db",
    "read_meta",
    "set_meta",
    "store_rows",
]

#: Database file inside the output folder.
DB_NAME = "results.sqlite"

SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
  config TEXT NOT NULL,
  algorithm TEXT NOT NULL, n INTEGER NOT NULL, alpha REAL NOT NULL, diagonal TEXT NOT NULL,
  family TEXT NOT NULL, size TEXT NOT NULL, map_id TEXT NOT NULL, query INTEGER NOT NULL,
  direction TEXT NOT NULL,
  start_row INTEGER, start_col INTEGER, goal_row INTEGER, goal_col INTEGER,
  status TEXT NOT NULL, cost REAL, expanded INTEGER, generated INTEGER, checked INTEGER, time_s REAL,
  optimal_cost REAL,
  PRIMARY KEY (config, map_id, query));
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT);
"""

#: The columns of ``runs``, in table order.
COLUMNS: tuple[str, ...] = (
    "config", "algorithm", "n", "alpha", "diagonal", "family", "size", "map_id", "query", "direction",
    "start_row", "start_col", "goal_row", "goal_col", "status", "cost", "expanded", "generated", "checked",
    "time_s", "optimal_cost",
)


class ProtocolMismatchError(ValueError):
    """The output folder holds a run made with other settings."""


class ResultsDatabaseError(ValueError):
    """``results.sqlite`` is not a database this runner can read (corrupt, or not SQLite)."""


def database_error(exc: sqlite3.DatabaseError, db_path: object) -> Exception:
    """A corrupt or foreign file as a :class:`ResultsDatabaseError` naming it; other errors as they are."""
    name = getattr(exc, "sqlite_errorname", "")
    if name in ("SQLITE_NOTADB", "SQLITE_CORRUPT") or type(exc) is sqlite3.DatabaseError:
        return ResultsDatabaseError(f"{db_path}: not a usable results database ({exc}); move it away or use "
                                    "another --out")
    return exc


def open_db(path: str | os.PathLike[str]) -> sqlite3.Connection:
    """Open (creating if needed) a results database in WAL mode.

    Raises :class:`ResultsDatabaseError` (a ValueError) naming the file when
    it is not an SQLite database or is corrupt.
    """
    con = sqlite3.connect(str(path), timeout=60.0)
    try:
        con.execute("PRAGMA journal_mode=WAL")
        con.execute("PRAGMA synchronous=NORMAL")
        con.executescript(SCHEMA)
        con.execute("SELECT COUNT(*) FROM meta").fetchone()
    except sqlite3.DatabaseError as exc:
        con.close()
        raise database_error(exc, path) from None
    return con


def read_meta(con: sqlite3.Connection) -> dict[str, str]:
    return dict(con.execute("SELECT key, value FROM meta"))


def set_meta(con: sqlite3.Connection, items: dict[str, str]) -> None:
    con.executemany("INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)", items.items())


#: Protocol keys recorded since, with the value every run recorded before them had.
_LATER_PROTOCOL_KEYS: dict[str, Any] = {"open_list": "heap"}


def check_protocol(con: sqlite3.Connection, protocol: dict[str, Any], db_path: object) -> None:
    """Record ``protocol``, or refuse if the database was written with other settings.

    The read and the write are one ``BEGIN IMMEDIATE`` transaction, so two
    processes opening a new database together cannot both record theirs.
    """
    con.execute("BEGIN IMMEDIATE")
    try:
        stored = read_meta(con).get("protocol")
        if stored is None:
            set_meta(con, {"protocol": json.dumps(protocol, sort_keys=True)})
        con.commit()
    except BaseException:
        con.rollback()
        raise
    if stored is None:
        return
    previous = json.loads(stored)
    for key, value in _LATER_PROTOCOL_KEYS.items():
        if key in protocol:
            previous.setdefault(key, value)
    for key in sorted(set(previous) | set(protocol)):
        if previous.get(key) != protocol.get(key):
            raise ProtocolMismatchError(
                f"{db_path} holds a run with {key}={previous.get(key)!r}, but this run has "
                f"{key}={protocol.get(key)!r}; rerun with the same settings to resume, or use another --out"
            )


def finished_maps(con: sqlite3.Connection, n_configs: int) -> set[str]:
    """map_ids whose rows for every configuration are in the database."""
    rows = con.execute("SELECT map_id FROM runs GROUP BY map_id HAVING COUNT(*) >= ?", (n_configs,))
    return {map_id for (map_id,) in rows}



def store_rows(con: sqlite3.Connection, rows: Iterable[Mapping[str, Any]]) -> None:
    """Write one case's rows (dicts keyed by :data:`COLUMNS`) in one transaction."""
    placeholders = ", ".join("?" for _ in COLUMNS)
    sql = f"INSERT OR REPLACE INTO runs ({', '.join(COLUMNS)}) VALUES ({placeholders})"
    with con:
        con.executemany(sql, [tuple(row[c] for c in COLUMNS) for row in rows])


def export_csv(db: str | os.PathLike[str], path: str | os.PathLike[str]) -> int:
    """Write every row of ``runs`` to a CSV file (header = column names); return the row count.

    Rows are ordered by size, family, map_id, query and configuration; a NULL
    ``cost`` (no path) is an empty field.
    """
    db = Path(db)
    if db.is_dir():
        db = db / DB_NAME
    if not db.is_file():
        raise FileNotFoundError(f"{db}: no results database here (run 'rmbcore reproduce' first)")
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    try:
        try:
            cursor = con.execute(
                f"SELECT {', '.join(COLUMNS)} FROM runs ORDER BY size, family, map_id, query, config"
            )
        except sqlite3.DatabaseError as exc:
            raise database_error(exc, db) from None
        count = 0
        with open(path, "w", newline="") as out:
            writer = csv.writer(out)
            writer.writerow(COLUMNS)
            try:
                for row in cursor:
                    writer.writerow(["" if v is None else v for v in row])
                    count += 1
            except sqlite3.DatabaseError as exc:
                raise database_error(exc, db) from None
    finally:
        con.close()
    return count

