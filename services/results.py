"""The results database: one SQLite file, one row per trial, campaigns listed and reopened.

Every trial's row is written in its own transaction by one writer (the campaign's parent
process), so a campaign killed at any moment (kill -9 included) loses at most the trials in
flight; started again with the same key it runs only the missing indices. The primary key
(campaign, index) makes a second row for an index impossible.

A file given as the results database must be one: a missing file is created, but an existing
one that is empty (0 bytes), not SQLite, damaged (truncated, garbled), read-only or another
program's database is refused before anything is read or written (`ResultsDatabaseError`,
naming the file and what to do). An empty file is refused, not taken as a new database: a
resume on it would fly every trial again while the campaign's rows are elsewhere.
"""

from __future__ import annotations

import csv
import json
import os
import sqlite3
import stat
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

SCHEMA = """
CREATE TABLE IF NOT EXISTS campaigns (
    id TEXT PRIMARY KEY,
    kind TEXT NOT NULL,
    created_utc TEXT NOT NULL,
    scenario_name TEXT NOT NULL,
    scenario_hash TEXT NOT NULL,
    scenario_json TEXT NOT NULL,
    options_json TEXT NOT NULL,
    seed INTEGER NOT NULL,
    trials INTEGER NOT NULL,
    code_version TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS trials (
    campaign_id TEXT NOT NULL REFERENCES campaigns(id),
    idx INTEGER NOT NULL,
    seed INTEGER NOT NULL,
    status TEXT NOT NULL,
    reason TEXT NOT NULL,
    inputs_json TEXT NOT NULL,
    outputs_json TEXT NOT NULL,
    wall_s REAL NOT NULL,
    code_version TEXT NOT NULL,
    scenario_hash TEXT NOT NULL,
    PRIMARY KEY (campaign_id, idx)
);
"""


SQLITE_MAGIC = b"SQLite format 3\x00"
"""The first 16 bytes of every SQLite 3 database file."""

COLUMNS: dict[str, tuple[str, ...]] = {
    "campaigns": (
        "id",
        "kind",
        "created_utc",
        "scenario_name",
        "scenario_hash",
        "scenario_json",
        "options_json",
        "seed",
        "trials",
        "code_version",
    ),
    "trials": (
        "campaign_id",
        "idx",
        "seed",
        "status",
        "reason",
        "inputs_json",
        "outputs_json",
        "wall_s",
        "code_version",
        "scenario_hash",
    ),
}
"""The results database's tables and their columns, in order (SCHEMA)."""


STAND_TABLES_ELSEWHERE = ("api_runs",)
"""Tables the stand keeps in the same file through other modules (services/run_store.py's
API runs): a file holding only those is the stand's too."""


class ResultsDatabaseError(Exception):
    """The results database cannot be used: the message names the file, what is wrong and what
    to do (the CLI exits 2 with it, the API answers 503 with it)."""


def _damaged(path: Path, why: str, done: str = "nothing was written to it") -> ResultsDatabaseError:
    return ResultsDatabaseError(
        f"results database {path}: damaged ({why}); {done}. Restore it from a copy, or move "
        "it away and give a new file (its campaigns cannot be resumed)"
    )


def database_problem(path: Path) -> ResultsDatabaseError | None:
    """Why an existing file cannot be the results database (None: usable, or missing and to
    be created); reads its first page and its integrity, writes nothing."""
    try:
        st = path.stat()
    except FileNotFoundError:
        return None
    except OSError as exc:
        return ResultsDatabaseError(f"results database {path}: cannot be read ({exc.strerror})")
    if not stat.S_ISREG(st.st_mode):
        return ResultsDatabaseError(
            f"results database {path}: not a regular file; give the path of a results file "
            "(a missing one is created)"
        )
    if st.st_size == 0:
        return ResultsDatabaseError(
            f"results database {path}: empty (0 bytes), not a results database, so nothing "
            "stored can be resumed from it; give the file that holds the campaigns, or delete "
            "this one to start a new database there"
        )
    if not os.access(path, os.R_OK):
        return ResultsDatabaseError(
            f"results database {path}: not readable; make it readable (chmod u+r) or give "
            "another file"
        )
    with path.open("rb") as f:
        head = f.read(len(SQLITE_MAGIC))
    if head != SQLITE_MAGIC:
        return ResultsDatabaseError(
            f"results database {path}: not an SQLite database (garbled, or another kind of "
            "file); give the stand's results file, or a new path"
        )
    file_ro = not os.access(path, os.W_OK) or not st.st_mode & 0o222  # bits: root too
    if file_ro or not os.access(path.parent, os.W_OK):
        where = path if file_ro else path.parent
        return ResultsDatabaseError(
            f"results database {path}: read-only ({where} cannot be written; SQLite writes "
            f"its journal beside the file); make it writable (chmod u+w {where}) or give "
            "another file"
        )
    side = [path.with_name(path.name + x) for x in ("-wal", "-shm")]
    had_side = [p.exists() for p in side]
    problem, tables = _integrity(path)
    if problem is not None:  # the check's read leaves no -wal/-shm of its own beside the file
        for p, had in zip(side, had_side, strict=True):
            if not had:
                p.unlink(missing_ok=True)
        return problem
    ours = {n: cols for n, cols in tables.items() if n in COLUMNS}
    wrong = any(cols != COLUMNS[n] for n, cols in ours.items())
    stand = ours or any(n in STAND_TABLES_ELSEWHERE for n in tables)
    if wrong or (tables and not stand):  # tables of its own beside ours: a later version's
        return ResultsDatabaseError(
            f"results database {path}: an SQLite database of another program (tables: "
            f"{', '.join(sorted(tables))}; the stand's are campaigns and trials); give the "
            "stand's results file, or a new path"
        )
    return None


def _integrity(path: Path) -> tuple[ResultsDatabaseError | None, dict[str, tuple[str, ...]]]:
    """SQLite's quick check of a file, read only, and its tables with their columns."""
    try:
        c = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=30.0)
    except sqlite3.Error as exc:
        return _damaged(path, str(exc)), {}
    try:
        check = [str(r[0]) for r in c.execute("PRAGMA quick_check").fetchall()]
        if check != ["ok"]:
            lines = [ln for r in check for ln in r.splitlines() if not ln.startswith("***")]
            return _damaged(path, "; ".join(lines[:3])), {}
        names = [
            str(r[0])
            for r in c.execute("SELECT name FROM sqlite_master WHERE type = 'table'")
            if not str(r[0]).startswith("sqlite_")
        ]
        tables = {
            n: tuple(str(col[1]) for col in c.execute("SELECT * FROM pragma_table_info(?)", (n,)))
            for n in names
        }
    except sqlite3.DatabaseError as exc:
        return _damaged(path, str(exc)), {}
    finally:
        c.close()
    return None, tables


@dataclass(frozen=True)
class Campaign:
    """A campaign's stored header."""

    id: str
    kind: str
    created_utc: str
    scenario_name: str
    scenario_hash: str
    scenario_json: str
    options: dict[str, Any]
    seed: int
    trials: int
    code_version: str


class ResultsDB:
    """An SQLite results file (created on first use). ResultsDatabaseError when the file
    cannot be one (`database_problem`); with lazy, that is raised by the first use instead
    (a server starts and answers each call with it), and the check is repeated until it
    passes."""

    def __init__(self, path: Path, lazy: bool = False) -> None:
        self.path = path
        self._ready = False
        if not lazy:
            self._prepare()

    def _prepare(self) -> None:
        if self._ready:
            return
        if (problem := database_problem(self.path)) is not None:
            raise problem
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ResultsDatabaseError(
                f"results database {self.path}: its folder cannot be made ({exc.strerror}); "
                "give another file"
            ) from None
        self._ready = True
        with self._conn() as c:
            c.executescript(SCHEMA)

    @contextmanager
    def _conn(self) -> Iterator[sqlite3.Connection]:
        self._prepare()
        try:
            c = sqlite3.connect(self.path, timeout=30.0)
        except sqlite3.Error as exc:
            raise ResultsDatabaseError(
                f"results database {self.path}: cannot be opened ({exc}); give another file"
            ) from None
        try:
            c.execute("PRAGMA journal_mode=WAL")
            c.execute("PRAGMA synchronous=NORMAL")
            yield c
            c.commit()
        except (sqlite3.OperationalError, sqlite3.DatabaseError) as exc:
            if isinstance(exc, sqlite3.IntegrityError | sqlite3.ProgrammingError):
                raise
            raise database_error(self.path, exc) from None
        finally:
            c.close()

    def open_campaign(self, camp: Campaign) -> Campaign:
        """Store a new campaign's header, or return the stored one of that id (resume)."""
        with self._conn() as c:
            c.execute(
                "INSERT OR IGNORE INTO campaigns VALUES (?,?,?,?,?,?,?,?,?,?)",
                (
                    camp.id,
                    camp.kind,
                    camp.created_utc,
                    camp.scenario_name,
                    camp.scenario_hash,
                    camp.scenario_json,
                    json.dumps(camp.options, sort_keys=True),
                    camp.seed,
                    camp.trials,
                    camp.code_version,
                ),
            )
        got = self.campaign(camp.id)
        assert got is not None
        return got

    def campaign(self, campaign_id: str) -> Campaign | None:
        """A campaign's header by id (or a unique id prefix), or None."""
        with self._conn() as c:
            rows = c.execute(
                "SELECT * FROM campaigns WHERE id = ? OR id LIKE ?",
                (campaign_id, f"{campaign_id}%"),
            ).fetchall()
        if len(rows) != 1:
            return None
        r = rows[0]
        return Campaign(r[0], r[1], r[2], r[3], r[4], r[5], json.loads(r[6]), r[7], r[8], r[9])

    def namesakes(self, camp: Campaign) -> list[Campaign]:
        """Other campaigns of the same kind, scenario name, options and seed: earlier ones a
        resume was meant for, whose scenario (or its canonical form) has changed since."""
        with self._conn() as c:
            rows = c.execute(
                "SELECT * FROM campaigns WHERE kind = ? AND scenario_name = ? AND seed = ? "
                "AND options_json = ? AND id != ? ORDER BY created_utc",
                (
                    camp.kind,
                    camp.scenario_name,
                    camp.seed,
                    json.dumps(camp.options, sort_keys=True),
                    camp.id,
                ),
            ).fetchall()
        return [
            Campaign(r[0], r[1], r[2], r[3], r[4], r[5], json.loads(r[6]), r[7], r[8], r[9])
            for r in rows
        ]

    def campaigns(self) -> list[dict[str, Any]]:
        """Every campaign with its progress, newest first."""
        with self._conn() as c:
            rows = c.execute(
                "SELECT c.id, c.kind, c.created_utc, c.scenario_name, c.seed, c.trials, "
                "COUNT(t.idx), SUM(t.status = 'ok') FROM campaigns c "
                "LEFT JOIN trials t ON t.campaign_id = c.id GROUP BY c.id ORDER BY c.created_utc DESC"
            ).fetchall()
        return [
            {
                "id": r[0],
                "kind": r[1],
                "created_utc": r[2],
                "scenario": r[3],
                "seed": r[4],
                "trials": r[5],
                "done": r[6],
                "ok": r[7] or 0,
            }
            for r in rows
        ]

    def done_indices(self, campaign_id: str) -> set[int]:
        """Trial indices already recorded."""
        with self._conn() as c:
            return {
                int(r[0])
                for r in c.execute("SELECT idx FROM trials WHERE campaign_id = ?", (campaign_id,))
            }

    def record(self, campaign: Campaign, idx: int, row: dict[str, Any]) -> bool:
        """Store one trial's result (one transaction); False when that index was already stored."""
        with self._conn() as c:
            cur = c.execute(
                "INSERT OR IGNORE INTO trials VALUES (?,?,?,?,?,?,?,?,?,?)",
                (
                    campaign.id,
                    idx,
                    int(row["seed"]),
                    str(row["status"]),
                    str(row.get("reason", "")),
                    json.dumps(row["inputs"], sort_keys=True),
                    json.dumps(row.get("outputs", {}), sort_keys=True),
                    float(row.get("wall_s", 0.0)),
                    campaign.code_version,
                    campaign.scenario_hash,
                ),
            )
            return cur.rowcount == 1

    def trials(self, campaign_id: str) -> list[dict[str, Any]]:
        """All stored trials of a campaign, by index."""
        with self._conn() as c:
            rows = c.execute(
                "SELECT idx, seed, status, reason, inputs_json, outputs_json, wall_s FROM trials "
                "WHERE campaign_id = ? ORDER BY idx",
                (campaign_id,),
            ).fetchall()
        return [
            {
                "idx": r[0],
                "seed": r[1],
                "status": r[2],
                "reason": r[3],
                "inputs": json.loads(r[4]),
                "outputs": json.loads(r[5]),
                "wall_s": r[6],
            }
            for r in rows
        ]

    def _export_parts(
        self, campaign_id: str
    ) -> tuple[list[dict[str, Any]], list[str], list[str], dict[str, Any]]:
        """A campaign to export: its trials, their input and output keys, its provenance."""
        camp = self.campaign(campaign_id)
        if camp is None:
            raise KeyError(f"campaign {campaign_id!r}: not in {self.path}")
        rows = self.trials(camp.id)
        prov = {
            "campaign": camp.id,
            "kind": camp.kind,
            "scenario": camp.scenario_name,
            "scenario_hash": camp.scenario_hash,
            "seed": camp.seed,
            "code_version": camp.code_version,
            "options": camp.options,
        }
        return (
            rows,
            sorted({k for r in rows for k in r["inputs"]}),
            sorted({k for r in rows for k in r["outputs"]}),
            prov,
        )

    def export(self, campaign_id: str, path: Path) -> int:
        """Write a campaign's trials as .csv or .parquet (provenance in the schema metadata)."""
        suffix = path.suffix.lower()
        if suffix == ".csv":
            return self.export_csv(campaign_id, path)
        if suffix != ".parquet":
            raise ValueError(f"--out {path}: extension must be .csv or .parquet")
        import pyarrow as pa
        import pyarrow.parquet as pq

        rows, in_keys, out_keys, prov = self._export_parts(campaign_id)
        cols: dict[str, list[Any]] = {
            "idx": [r["idx"] for r in rows],
            "seed": [r["seed"] for r in rows],
            "status": [r["status"] for r in rows],
            "reason": [r["reason"] for r in rows],
        }
        for k in in_keys:
            cols[k] = [r["inputs"].get(k) for r in rows]
        for k in out_keys:
            vals = [r["outputs"].get(k) for r in rows]
            if any(isinstance(v, float) for v in vals):  # ints and floats of one figure: floats
                vals = [
                    float(v) if isinstance(v, int | float) and not isinstance(v, bool) else v
                    for v in vals
                ]
            cols[k] = vals
        table = pa.table(cols)
        table = table.replace_schema_metadata({b"takeoff_stand": json.dumps(prov).encode()})
        tmp = path.with_name(f".{path.name}.tmp")
        pq.write_table(table, tmp)
        tmp.replace(path)
        return len(rows)

    def export_csv(self, campaign_id: str, path: Path) -> int:
        """Write a campaign's trials as CSV with a provenance header; the number of rows."""
        rows, in_keys, out_keys, prov = self._export_parts(campaign_id)
        tmp = path.with_name(f".{path.name}.tmp")
        with tmp.open("w", newline="", encoding="utf-8") as f:
            for k, v in prov.items():
                f.write(f"# {k}: {json.dumps(v, sort_keys=True) if isinstance(v, dict) else v}\n")
            w = csv.writer(f)
            w.writerow(["idx", "seed", "status", "reason", *in_keys, *out_keys])
            for r in rows:
                w.writerow(
                    [r["idx"], r["seed"], r["status"], r["reason"]]
                    + [r["inputs"].get(k) for k in in_keys]
                    + [r["outputs"].get(k) for k in out_keys]
                )
        tmp.replace(path)
        return len(rows)


def database_error(path: Path, exc: sqlite3.Error | OSError) -> ResultsDatabaseError:
    """A failure of SQLite on a file that passed the checks (changed since, or busy), with
    the file's name and what to do."""
    text = str(exc)
    if "readonly" in text or "read-only" in text:
        return ResultsDatabaseError(
            f"results database {path}: read-only ({text}); make it writable (chmod u+w) or "
            "give another file"
        )
    if "locked" in text or "busy" in text:
        return ResultsDatabaseError(
            f"results database {path}: busy ({text}: another process holds it); try again "
            "when it has finished"
        )
    return _damaged(path, text, "the change under way was not stored")


def utc_now() -> str:
    """The present time, ISO 8601 UTC."""
    return datetime.now(UTC).isoformat(timespec="seconds")
