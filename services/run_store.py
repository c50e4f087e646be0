"""The API's runs in the results database (table `api_runs`), so that they survive a restart.

One row per run: its status, the scenario as submitted, and once finished its summary (the
time series are not stored: they stay in memory). A queued or running run is stored when it
is accepted; after a restart it is queued again. The retention rule (the caller's: the last
`ApiLimits.max_runs_kept` finished runs) deletes the oldest finished rows, never a queued one.

A database that cannot be used (corrupt, read-only, another program's file, a folder) is
refused by services/results.py's checks: `ResultsDatabaseError`, whose message names the file
and what to do; the API answers it 503.
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from services.output import jsonable
from services.results import ResultsDatabaseError, database_error, database_problem

SCHEMA = """
CREATE TABLE IF NOT EXISTS api_runs (
    id TEXT PRIMARY KEY,
    status TEXT NOT NULL,
    reason TEXT NOT NULL,
    scenario_name TEXT NOT NULL,
    scenario_hash TEXT NOT NULL,
    scenario_json TEXT NOT NULL,
    submitted_utc TEXT NOT NULL,
    started_utc TEXT,
    finished_utc TEXT,
    wall_s REAL,
    summary_json TEXT
);
"""
COLUMNS = (
    "id",
    "status",
    "reason",
    "scenario_name",
    "scenario_hash",
    "scenario_json",
    "submitted_utc",
    "started_utc",
    "finished_utc",
    "wall_s",
    "summary",
)


class RunStore:
    """The `api_runs` table of a results database file (created on first use)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.problem = ""
        """Why the database cannot be used ("" when it can)."""
        try:
            refused = database_problem(path)
            if refused is not None:
                raise refused
            path.parent.mkdir(parents=True, exist_ok=True)
            with self._conn() as c:
                c.executescript(SCHEMA)
        except ResultsDatabaseError as exc:
            self.problem = str(exc)

    @contextmanager
    def _conn(self) -> Iterator[sqlite3.Connection]:
        try:
            c = sqlite3.connect(self.path, timeout=10.0)
        except (sqlite3.Error, OSError) as exc:
            raise database_error(self.path, exc) from None
        try:
            yield c
            c.commit()
        except (sqlite3.Error, OSError) as exc:
            raise database_error(self.path, exc) from None
        finally:
            c.close()

    def insert(self, row: dict[str, Any]) -> None:
        """Store a new run (its keys: COLUMNS; summary a dict or None)."""
        vals = [row[k] for k in COLUMNS]
        vals[-1] = None if row["summary"] is None else json.dumps(jsonable(row["summary"]))
        with self._conn() as c:
            c.execute(f"INSERT INTO api_runs VALUES ({','.join('?' * len(COLUMNS))})", vals)

    def update(self, run_id: str, **fields: Any) -> None:
        """Change stored fields of a run (summary a dict)."""
        if "summary" in fields:
            s = fields.pop("summary")
            fields["summary_json"] = None if s is None else json.dumps(jsonable(s))
        sets = ", ".join(f"{k} = ?" for k in fields)
        with self._conn() as c:
            c.execute(f"UPDATE api_runs SET {sets} WHERE id = ?", [*fields.values(), run_id])

    def delete(self, run_ids: list[str]) -> None:
        """Forget runs."""
        if not run_ids:
            return
        with self._conn() as c:
            c.executemany("DELETE FROM api_runs WHERE id = ?", [(i,) for i in run_ids])

    def rows(self) -> list[dict[str, Any]]:
        """Every stored run, oldest first (summary as a dict or None)."""
        with self._conn() as c:
            got = c.execute(
                "SELECT id, status, reason, scenario_name, scenario_hash, scenario_json, "
                "submitted_utc, started_utc, finished_utc, wall_s, summary_json "
                "FROM api_runs ORDER BY rowid"
            ).fetchall()
        out = []
        for r in got:
            d = dict(zip(COLUMNS, r, strict=True))
            d["summary"] = None if r[-1] is None else json.loads(r[-1])
            out.append(d)
        return out
