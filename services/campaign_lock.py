"""One process at a time runs a campaign on a results database; the others are refused.

The holder keeps a POSIX record lock (`fcntl.lockf`) on a side file beside the database,
`<db>.campaign-<id>.lock`, for as long as it runs the campaign's trials, with its pid written
in it. A second process resuming the same campaign on the same database finds the lock taken
and is refused with `CampaignBusyError`, naming the campaign, the database and the holder's
pid (the CLI exits 2 with it). The kernel releases the lock when its process ends, kill -9
included, so a file left behind by a killed process blocks nothing: the next resume takes it.
A record lock is per process and not inherited by forked children, so the pool workers of a
killed campaign never hold it. The holder removes the file at its end while still holding
the lock; a process that opened the file just before checks that it locked the file still
there, else it opens the new one. A lock taken twice in one process is refused too (record
locks do not exclude their own process). Local file systems; on NFS it is as good as the
server's lock manager.
"""

from __future__ import annotations

import fcntl
import os
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

_HELD: set[str] = set()
_HELD_GUARD = threading.Lock()


class CampaignBusyError(RuntimeError):
    """Another process runs this campaign on this database now (the message names the
    campaign, the database and the holder's pid, and what to do)."""


def lock_path(db_path: Path, campaign_id: str) -> Path:
    """The side file whose lock marks the campaign as being run: beside the database."""
    return db_path.with_name(f"{db_path.name}.campaign-{campaign_id}.lock")


def _busy(db_path: Path, campaign_id: str, holder: str) -> CampaignBusyError:
    if holder == str(os.getpid()):
        who = f"this process (pid {holder}) already"
    else:
        who = f"another process (pid {holder})" if holder else "another process"
    return CampaignBusyError(
        f"campaign {campaign_id} in {db_path}: {who} holds it and is running its trials "
        f"now (lock {lock_path(db_path, campaign_id).name}); wait for that process to end "
        "or stop it, then give the same command again to resume the missing trials"
    )


def _acquire(db_path: Path, campaign_id: str) -> int:
    """The locked side file's descriptor, its pid written; CampaignBusyError when held."""
    path = lock_path(db_path, campaign_id)
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        try:
            fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:  # EAGAIN or EACCES: held by a living process
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
            os.close(fd)
            raise _busy(db_path, campaign_id, holder) from None
        try:
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if same:
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
            return fd
        os.close(fd)  # its holder removed it as we opened it: lock the file there now


@contextmanager
def campaign_lock(db_path: Path, campaign_id: str) -> Iterator[None]:
    """Hold the campaign's lock on this database for the block; CampaignBusyError (naming
    the campaign, the database and the holder) when another process holds it."""
    key = str(lock_path(db_path, campaign_id).resolve())
    with _HELD_GUARD:
        if key in _HELD:
            raise _busy(db_path, campaign_id, str(os.getpid()))
        _HELD.add(key)
    try:
        fd = _acquire(db_path, campaign_id)
        try:
            yield
        finally:
            lock_path(db_path, campaign_id).unlink(missing_ok=True)  # still held here
            os.close(fd)
    finally:
        with _HELD_GUARD:
            _HELD.discard(key)
