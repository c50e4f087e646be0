"""The API's runs: queued, flown by a bounded pool of worker processes (real JSBSim, the same
run as `python -m app run`), stored in the results database (`services.run_store`) so that
a restart keeps the finished ones' summaries and queues the unfinished ones again.

Retention (stated in GET /runs and settable in `ApiLimits`): the last max_runs_kept finished
runs keep their status and summary (in the database, across restarts); the last
max_series_kept of them keep their time series too (in memory: not across a restart). Queued
and running runs are never dropped."""

from __future__ import annotations

import contextlib
import json
import logging
import multiprocessing
import secrets
import threading
import time
from collections import OrderedDict
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dynamics.scenario import Scenario
from dynamics.scenario_input import scenario_from_dict
from services.limits import ApiLimits
from services.results import ResultsDatabaseError, utc_now
from services.run_store import RunStore
from services.takeoff_run import assess, effective_scenario, prepare, with_provenance

RUN_STATES = ("queued", "running", "done", "failed")
LOG = logging.getLogger("takeoff_stand.api")


def retention_text(limits: ApiLimits) -> str:
    """The retention rule of runs, in words."""
    return (
        f"the last {limits.max_runs_kept} finished runs keep their status and summary (in the "
        f"results database, across restarts); the last {limits.max_series_kept} of them keep "
        "their time series (in memory, not across a restart); queued and running runs are "
        "kept and, after a restart, queued again"
    )


def _run_job(scenario_json: str) -> dict[str, Any]:
    """Fly one scenario in a worker process: its summary and time series, or an error."""
    try:
        sim = prepare(scenario_from_dict(json.loads(scenario_json)))
        sim.run()
        r = assess(sim)
        s = with_provenance(r.summary, sim.sc)
        return {"summary": s, "series": {k: np.asarray(v) for k, v in r.series.items()}}
    except ValueError as exc:  # e.g. a CG the loading cannot reach
        return {"error": f"bad input: {exc}"}
    except Exception as exc:
        return {"error": f"{type(exc).__name__}: {exc}"}


@dataclass
class RunRecord:
    """One submitted run and, once flown, its summary and time series."""

    id: str
    scenario_name: str
    scenario_hash: str
    scenario_json: str
    status: str = "queued"
    reason: str = ""
    submitted_utc: str = field(default_factory=utc_now)
    started_utc: str | None = None
    finished_utc: str | None = None
    wall_s: float | None = None
    summary: dict[str, Any] | None = None
    series: dict[str, np.ndarray] | None = None

    def public(self) -> dict[str, Any]:
        """The run's status as the API shows it."""
        return {
            "id": self.id,
            "status": self.status,
            "reason": self.reason,
            "scenario": self.scenario_name,
            "scenario_hash": self.scenario_hash,
            "submitted_utc": self.submitted_utc,
            "started_utc": self.started_utc,
            "finished_utc": self.finished_utc,
            "wall_s": self.wall_s,
            "outcome": self.summary.get("outcome") if self.summary else None,
            "timeseries_kept": self.series is not None,
            # the data card's word on the runway ("runway too short": flown all the same)
            "card_verdict": self.summary.get("card_verdict") if self.summary else None,
            "links": {
                "self": f"/runs/{self.id}",
                "summary": f"/runs/{self.id}/summary",
                "timeseries": f"/runs/{self.id}/timeseries",
            },
        }


class QueueFullError(Exception):
    """More runs are queued or running than the limit allows."""


class RunManager:
    """Runs queued and flown by a bounded pool of worker processes, kept in memory."""

    def __init__(self, limits: ApiLimits, store: RunStore) -> None:
        self.limits = limits
        self.store = store
        self._lock = threading.Lock()
        self._runs: OrderedDict[str, RunRecord] = OrderedDict()
        self._queue: list[str] = []
        self._store_warned = False
        self.requeued = self._load()
        self._wake = threading.Condition(self._lock)
        self._pool: ProcessPoolExecutor | None = None
        self._closed = False
        self._threads = [
            threading.Thread(target=self._worker, name=f"api-run-{i}", daemon=True)
            for i in range(max(1, limits.run_workers))
        ]
        for t in self._threads:
            t.start()

    def _load(self) -> int:
        """The stored runs into memory; unfinished ones queued again. Their count."""
        if self.store.problem:
            LOG.warning("API runs: %s; new runs are refused (503)", self.store.problem)
            return 0
        try:
            rows = self.store.rows()
        except ResultsDatabaseError as exc:
            self.store.problem = str(exc)
            LOG.warning("API runs: %s; new runs are refused (503)", exc)
            return 0
        for row in rows:
            rec = RunRecord(
                row["id"], row["scenario_name"], row["scenario_hash"], row["scenario_json"]
            )
            rec.status, rec.reason = row["status"], row["reason"]
            rec.submitted_utc, rec.started_utc = row["submitted_utc"], row["started_utc"]
            rec.finished_utc, rec.wall_s, rec.summary = (
                row["finished_utc"],
                row["wall_s"],
                row["summary"],
            )
            if rec.status not in ("done", "failed"):
                rec.status, rec.started_utc = "queued", None
                rec.reason = "queued again after a restart"
                self._queue.append(rec.id)
            self._runs[rec.id] = rec
        try:
            self.store.delete(self._evict())  # the rule as set now (it may have been lowered)
        except ResultsDatabaseError as exc:
            LOG.warning("API runs: %s", exc)
        return len(self._queue)

    def _store_write(self, run_id: str, **fields: Any) -> None:
        """Update a stored run; a database gone bad is logged once, the run stays in memory."""
        try:
            self.store.update(run_id, **fields)
        except ResultsDatabaseError as exc:
            if not self._store_warned:
                self._store_warned = True
                LOG.warning("API runs: %s; runs finishing now are kept in memory only", exc)

    def _get_pool(self) -> ProcessPoolExecutor:
        with self._lock:
            if self._pool is None:
                self._pool = ProcessPoolExecutor(
                    max_workers=max(1, self.limits.run_workers),
                    mp_context=multiprocessing.get_context("spawn"),
                )
            return self._pool

    def submit(self, sc: Scenario) -> RunRecord:
        """Queue a run (stored first); QueueFullError when the queue is at its limit,
        ResultsDatabaseError when the results database cannot store it."""
        # the hash of the scenario as flown (defaults filled in), the one its summary carries
        flown_hash = effective_scenario(sc).content_hash()
        rec = RunRecord(secrets.token_hex(8), sc.name, flown_hash, sc.model_dump_json())
        with self._lock:
            if self._closed:
                raise QueueFullError("the server is stopping")
            pending = sum(1 for r in self._runs.values() if r.status in ("queued", "running"))
            if pending >= self.limits.max_pending_runs:
                raise QueueFullError(
                    f"{pending} runs are queued or running (this server's limit is "
                    f"{self.limits.max_pending_runs}); retry when some are done"
                )
            if self.store.problem:
                raise ResultsDatabaseError(self.store.problem)
            self.store.insert(
                {
                    "id": rec.id,
                    "status": rec.status,
                    "reason": rec.reason,
                    "scenario_name": rec.scenario_name,
                    "scenario_hash": rec.scenario_hash,
                    "scenario_json": rec.scenario_json,
                    "submitted_utc": rec.submitted_utc,
                    "started_utc": None,
                    "finished_utc": None,
                    "wall_s": None,
                    "summary": None,
                }
            )
            self._runs[rec.id] = rec
            self._queue.append(rec.id)
            self._wake.notify()
        return rec

    def get(self, run_id: str) -> RunRecord | None:
        """A run by id, or None (unknown, or forgotten)."""
        with self._lock:
            return self._runs.get(run_id)

    def listing(self, status: str | None, limit: int) -> list[dict[str, Any]]:
        """The most recent runs first."""
        with self._lock:
            runs = [r for r in reversed(self._runs.values()) if status in (None, r.status)]
            return [r.public() for r in runs[:limit]]

    def counts(self) -> dict[str, int]:
        """Runs per status."""
        with self._lock:
            out = dict.fromkeys(RUN_STATES, 0)
            for r in self._runs.values():
                out[r.status] += 1
            return out

    def _worker(self) -> None:
        while True:
            with self._lock:
                while not self._queue and not self._closed:
                    self._wake.wait()
                if self._closed:
                    return
                rec = self._runs[self._queue.pop(0)]
                rec.status, rec.started_utc, rec.reason = "running", utc_now(), ""
            self._store_write(rec.id, status="running", reason="", started_utc=rec.started_utc)
            t0 = time.perf_counter()
            try:
                res = self._get_pool().submit(_run_job, rec.scenario_json).result()
            except BrokenProcessPool:
                res = {"error": "the worker process died during the run"}
                with self._lock:
                    if self._pool is not None:
                        self._pool.shutdown(wait=False, cancel_futures=True)
                    self._pool = None
            except Exception as exc:  # e.g. the pool shut down while stopping
                res = {"error": f"{type(exc).__name__}: {exc}"}
            with self._lock:
                rec.wall_s = round(time.perf_counter() - t0, 4)
                rec.finished_utc = utc_now()
                if "error" in res:
                    rec.status, rec.reason = "failed", str(res["error"])
                else:
                    rec.summary, rec.series = res["summary"], res["series"]
                    rec.status = "done"
                    if rec.summary and rec.summary.get("outcome") == "diverged":
                        rec.reason = str(rec.summary.get("outcome_reason", "diverged"))
                forgotten = self._evict()
                if self._closed and rec.status == "failed":
                    continue  # stopped with the server: stays queued in the database
            self._store_write(
                rec.id,
                status=rec.status,
                reason=rec.reason,
                finished_utc=rec.finished_utc,
                wall_s=rec.wall_s,
                summary=rec.summary,
            )
            # a delete that fails is done at the next finish, or at the next start
            with contextlib.suppress(ResultsDatabaseError):
                self.store.delete(forgotten)

    def _evict(self) -> list[str]:
        """Apply the retention rule in memory; the ids of runs forgotten."""
        finished = [k for k, r in self._runs.items() if r.status in ("done", "failed")]
        for k in finished[: max(0, len(finished) - self.limits.max_series_kept)]:
            self._runs[k].series = None
        gone = finished[: max(0, len(finished) - self.limits.max_runs_kept)]
        for k in gone:
            del self._runs[k]
        return gone

    def close(self) -> None:
        """Stop the workers; queued runs stay queued in the database (queued again at the next
        start), running ones finish first."""
        with self._lock:
            self._closed = True
            self._queue.clear()
            self._wake.notify_all()
            pool, self._pool = self._pool, None
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)


# ----------------------------------------------------------------------------- campaigns
