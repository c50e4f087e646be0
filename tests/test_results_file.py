"""Issue 18, item 8: a results database that is damaged, empty, read-only or another program's.

Real SQLite files and real processes: the CLI exits 2 with a message naming the file and what
to do, nothing is written to the file (no bytes changed, no journal left beside it), a new
campaign does not write into it and an empty file is not a new database; the API answers 503
with the same words.
"""

from __future__ import annotations

import os
import sqlite3
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import httpx
import pytest

from api.app import create_app
from api.server import ApiServer
from services.results import Campaign, ResultsDatabaseError, ResultsDB, utc_now

ROOT = Path(__file__).resolve().parent.parent
FAST = "table1_070t_energetic"


def good_db(path: Path, trials: int = 40) -> Path:
    """A results file of the stand with one campaign of `trials` stored rows."""
    db = ResultsDB(path)
    camp = db.open_campaign(
        Campaign("c0ffee", "stats", utc_now(), FAST, "h", "{}", {}, 1, trials, "test")
    )
    blob = {f"figure_{i}_m": i * 1.5 for i in range(60)}
    for i in range(trials):
        db.record(camp, i, {"seed": i, "status": "ok", "inputs": blob, "outputs": blob})
    for side in ("-wal", "-shm"):  # checkpointed: the file alone is the database
        path.with_name(path.name + side).unlink(missing_ok=True)
    return path


def truncated(p: Path) -> None:
    good_db(p)
    with p.open("r+b") as f:
        f.truncate(p.stat().st_size // 2 + 100)


def garbled(p: Path) -> None:
    good_db(p)
    with p.open("r+b") as f:
        f.seek(4096)  # page 2's header and cells: not a b-tree page any more
        f.write(b"\xa5" * 3000)


def empty(p: Path) -> None:
    p.write_bytes(b"")


def other_program(p: Path) -> None:
    c = sqlite3.connect(p)
    c.execute("CREATE TABLE moz_places (id INTEGER PRIMARY KEY, url TEXT)")
    c.execute("INSERT INTO moz_places (url) VALUES ('https://example.org')")
    c.commit()
    c.close()


def wrong_columns(p: Path) -> None:
    c = sqlite3.connect(p)
    c.execute("CREATE TABLE campaigns (id TEXT, name TEXT)")
    c.commit()
    c.close()


def read_only(p: Path) -> None:
    good_db(p)
    p.chmod(0o444)


def not_sqlite(p: Path) -> None:
    p.write_text("campaign,idx\nabc,1\n")


BAD: dict[str, tuple[Callable[[Path], None], str]] = {
    "truncated": (truncated, "damaged"),
    "garbled": (garbled, "damaged"),
    "empty": (empty, "empty (0 bytes)"),
    "other_program": (other_program, "another program"),
    "wrong_columns": (wrong_columns, "another program"),
    "read_only": (read_only, "read-only"),
    "not_sqlite": (not_sqlite, "not an SQLite database"),
}


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every file of a folder and its bytes."""
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "app", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.mark.parametrize("kind", list(BAD))
def test_the_library_refuses_it_by_name_and_writes_nothing(kind: str, tmp_path: Path) -> None:
    """ResultsDB on the file: ResultsDatabaseError naming the file, what is wrong and what to
    do; the folder unchanged."""
    make, words = BAD[kind]
    db = tmp_path / "results.sqlite"
    make(db)
    before = snapshot(tmp_path)
    with pytest.raises(ResultsDatabaseError) as exc:
        ResultsDB(db)
    msg = str(exc.value)
    assert msg.startswith(f"results database {db}: ") and words in msg, msg
    assert "give" in msg or "make it" in msg, msg  # what to do
    assert snapshot(tmp_path) == before
    lazy = ResultsDB(db, lazy=True)  # a server's: refused at each use
    with pytest.raises(ResultsDatabaseError):
        lazy.campaigns()
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("kind", list(BAD))
def test_the_cli_exits_2_naming_the_file_and_writes_nothing(kind: str, tmp_path: Path) -> None:
    """`campaign list` and a new (or resumed) `campaign stats` on the file: exit 2, one error
    naming the file, no trial flown into it, the folder unchanged."""
    make, words = BAD[kind]
    db = tmp_path / "results.sqlite"
    make(db)
    before = snapshot(tmp_path)
    for args in (
        ("campaign", "list", "--db", str(db)),
        ("campaign", "stats", FAST, "--trials", "3", "--seed", "1", "--db", str(db)),
        (
            "campaign",
            "stats",
            FAST,
            "--trials",
            "3",
            "--seed",
            "1",
            "--db",
            str(db),
            "--workers",
            "1",
        ),
    ):
        p = cli(*args, *(["--no-progress", "--no-sensitivity"] if args[1] == "stats" else []))
        assert p.returncode == 2, (args, p.returncode, p.stderr)
        assert f"error: results database {db}: " in p.stderr and words in p.stderr, p.stderr
        assert "internal error" not in p.stderr, p.stderr
        assert snapshot(tmp_path) == before, args


def test_a_missing_file_is_created_and_a_good_one_read(tmp_path: Path) -> None:
    """The rule's other side: a missing path (and its folder) is a new database; a good file
    with a table of a later version beside the stand's is read."""
    db = tmp_path / "new" / "results.sqlite"
    p = cli("campaign", "list", "--db", str(db))
    assert p.returncode == 0, p.stderr
    good = good_db(tmp_path / "good.sqlite", trials=3)
    c = sqlite3.connect(good)
    c.execute("CREATE TABLE api_runs (id TEXT PRIMARY KEY)")
    c.commit()
    c.close()
    assert [c["done"] for c in ResultsDB(good).campaigns()] == [3]


def test_the_api_answers_503_with_the_same_words(tmp_path: Path) -> None:
    """A server on a damaged file starts; its campaign calls answer 503 with the message the
    CLI prints, never 500; the file unchanged."""
    folder = tmp_path / "db"
    folder.mkdir()
    db = folder / "results.sqlite"
    garbled(db)
    before = snapshot(folder)
    want = ""
    try:
        ResultsDB(db)
    except ResultsDatabaseError as exc:
        want = str(exc)
    assert want
    srv = ApiServer(create_app(db, user_dir=tmp_path / "user"), "127.0.0.1", 0)
    srv.start()
    try:
        with httpx.Client(base_url=f"http://127.0.0.1:{srv.port}", timeout=60.0) as c:
            for r in (
                c.get("/campaigns"),
                c.get("/campaigns/c0ffee"),
                c.get("/campaigns/c0ffee/trials"),
                c.post("/campaigns", json={"scenario": FAST, "trials": 2, "seed": 1}),
            ):
                assert r.status_code == 503, (r.request.url, r.status_code, r.text)
                assert r.json()["detail"] == want, r.text
            assert c.get("/health").status_code == 200
    finally:
        srv.stop()
    assert snapshot(folder) == before


def test_a_file_damaged_while_in_use_is_named_too(tmp_path: Path) -> None:
    """A file that passed the check and is then overwritten (another program, a bad copy):
    the next use raises ResultsDatabaseError naming it, not sqlite3's bare DatabaseError."""
    db = good_db(tmp_path / "results.sqlite", trials=200)
    rdb = ResultsDB(db)
    size = db.stat().st_size
    with db.open("r+b") as f:
        f.write(b"\x00" * 100)
        f.seek(8192)
        f.write(os.urandom(size - 8192))
    with pytest.raises(ResultsDatabaseError) as exc:
        rdb.trials("c0ffee")
    assert str(exc.value).startswith(f"results database {db}: ")
