"""The API's statistical campaigns: each run by the stand's one campaign job (a child process,
`services.campaign_job`), stored in the results database as `campaign stats` stores them."""

from __future__ import annotations

import sqlite3
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dynamics.scenario import Scenario
from services.campaign import campaign_id, resume_note
from services.campaign_job import CampaignJob
from services.limits import ApiLimits
from services.output import jsonable
from services.results import ResultsDB, utc_now
from services.run_store import StoreUnavailableError, db_problem
from services.stats_campaign import StatsOptions, stats_summary

JOB_STATES = {"starting": "running", "running": "running", "failed": "failed", "done": "done"}
"""The job's states as the API names them (a stopped job is judged by what is stored)."""


@dataclass
class ApiCampaign:
    """A campaign this server was asked for: its key and, when started here, its job."""

    id: str
    scenario_name: str
    trials: int
    seed: int
    options: dict[str, Any]
    job: CampaignJob | None = None  # None: found complete in the database, nothing to run
    started_utc: str = ""

    @property
    def status(self) -> str:
        """running, failed, done, or "" when the database decides (stopped, or not started)."""
        if self.job is None:
            return "done"
        return JOB_STATES.get(self.job.poll().state, "")

    @property
    def reason(self) -> str:
        """Why a failed campaign failed."""
        return self.job.status.message if self.job is not None else ""

    @property
    def active(self) -> bool:
        """True while its job runs."""
        return self.job is not None and self.job.poll().active


class CampaignBusyError(Exception):
    """As many campaigns are running as the limit allows."""


class CampaignManager:
    """Statistical campaigns started through the API, each in its own process."""

    def __init__(self, db_path: Path, limits: ApiLimits) -> None:
        self.db_path = db_path
        try:
            self._db: ResultsDB | None = ResultsDB(db_path)
            self.db_problem = ""
        except (sqlite3.Error, OSError) as exc:  # served all the same: its calls answer 503
            self._db, self.db_problem = None, db_problem(db_path, exc)
        self.limits = limits
        self._lock = threading.Lock()
        self._campaigns: dict[str, ApiCampaign] = {}
        self._summaries: dict[str, dict[str, Any]] = {}

    @property
    def db(self) -> ResultsDB:
        """The results database; StoreUnavailableError when it could not be opened."""
        if self._db is None:
            raise StoreUnavailableError(self.db_problem)
        return self._db

    def start(self, sc: Scenario, opt: StatsOptions, seed: int) -> tuple[ApiCampaign, bool]:
        """Start (or resume) a campaign; (campaign, started) with started False when already
        complete in the database or already running here."""
        options = opt.model_dump()
        cid = campaign_id(sc, options, seed, "stats")
        with self._lock:
            known = self._campaigns.get(cid)
            if known is not None and known.active:
                return known, False
            camp = self.db.campaign(cid)
            if (
                camp is not None
                and camp.id == cid
                and len(self.db.done_indices(cid)) >= camp.trials
            ):
                done = ApiCampaign(cid, sc.name, camp.trials, seed, options)
                return self._campaigns.setdefault(cid, done), False
            active = sum(1 for c in self._campaigns.values() if c.active)
            if active >= self.limits.max_active_campaigns:
                raise CampaignBusyError(
                    f"{active} campaign(s) running (this server's limit is "
                    f"{self.limits.max_active_campaigns}); retry when it is done"
                )
            job = CampaignJob(self.db_path)
            started = ApiCampaign(cid, sc.name, opt.trials, seed, options, job, utc_now())
            self._campaigns[cid] = started
            self._summaries.pop(cid, None)
        msg = job.start(sc.model_dump_json(), sc.name, opt, seed, self.limits.campaign_workers)
        if msg:  # the child could not start: the job says failed, with this message
            return started, False
        return started, True

    def get(self, cid: str) -> ApiCampaign | None:
        """The campaign of that id asked for here, or None."""
        with self._lock:
            return self._campaigns.get(cid)

    def status(self, cid: str) -> dict[str, Any] | None:
        """A campaign's status and progress (from the database and its job), or None."""
        camp = self.db.campaign(cid)
        here = self.get(camp.id if camp is not None else cid)
        if camp is None and here is None:
            return None
        trials = camp.trials if camp is not None else here.trials  # type: ignore[union-attr]
        stored = len(self.db.done_indices(camp.id)) if camp is not None else 0
        running = here.status if here is not None else ""
        if running in ("running", "failed"):
            status, reason = running, here.reason if here is not None else ""
        elif stored >= trials:
            status, reason = "done", ""
        else:
            status, reason = "incomplete", "stored, not running: POST it again to resume"
        return {
            "id": camp.id if camp is not None else cid,
            "status": status,
            "reason": reason,
            "kind": camp.kind if camp is not None else "stats",
            "scenario": camp.scenario_name if camp is not None else here.scenario_name,  # type: ignore[union-attr]
            "seed": camp.seed if camp is not None else here.seed,  # type: ignore[union-attr]
            "options": camp.options if camp is not None else here.options,  # type: ignore[union-attr]
            "created_utc": camp.created_utc if camp is not None else here.started_utc,  # type: ignore[union-attr]
            "progress": {
                "stored": stored,
                "trials": trials,
                "fraction": round(stored / trials, 4) if trials else 1.0,
            },
            "links": {"self": f"/campaigns/{cid}", "trials": f"/campaigns/{cid}/trials"},
            "note": resume_note(self.db, camp) if camp is not None else "",
        }

    def summary(self, cid: str) -> dict[str, Any] | None:
        """The statistical summary of a complete campaign (cached), or None."""
        camp = self.db.campaign(cid)
        if camp is None:
            return None
        with self._lock:
            if camp.id in self._summaries:
                return self._summaries[camp.id]
        try:
            s = jsonable(stats_summary(self.db, camp))
        except Exception as exc:  # e.g. no trial scored: say so, keep serving
            s = {"error": f"no summary: {type(exc).__name__}: {exc}"}
        with self._lock:
            self._summaries[camp.id] = s
        return s

    def listing(self) -> list[dict[str, Any]]:
        """The campaigns in the database (newest first) and those starting here."""
        rows = self.db.campaigns()
        known = {r["id"] for r in rows}
        with self._lock:
            here = dict(self._campaigns)
        for r in rows:
            c = here.get(r["id"])
            running = c.status if c is not None else ""
            r["status"] = (
                running
                if running in ("running", "failed")
                else ("done" if r["done"] >= r["trials"] else "incomplete")
            )
        extra = [
            {
                "id": c.id,
                "kind": "stats",
                "created_utc": c.started_utc,
                "scenario": c.scenario_name,
                "seed": c.seed,
                "trials": c.trials,
                "done": 0,
                "ok": 0,
                "status": c.status or "incomplete",
            }
            for c in here.values()
            if c.id not in known
        ]
        return extra + rows

    def close(self) -> None:
        """Stop running campaigns (each is resumable: POST it again)."""
        with self._lock:
            jobs = [c.job for c in self._campaigns.values() if c.job is not None]
        for j in jobs:
            j.stop()
        for j in jobs:
            j.close(timeout_s=15.0)
