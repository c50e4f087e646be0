"""The HTTP API: runs and statistical campaigns over the scenario model, on uvicorn (FastAPI).

A run is submitted as JSON (a full scenario object, or a shipped / user scenario name plus
dotted overrides), answered at once with its id (202), and flown by a bounded pool of worker
processes (real JSBSim, the same `run_scenario` as `python -m app run`). Campaigns run in
their own process and store their trials in the results database, as `campaign stats` does.

Limits (`ApiLimits`, one place, with defaults): request body size (413), trials per campaign
(413: the request is well formed, it is too large for this server), runs queued or running
and campaigns running (429). Bad input gets 422 with one message per field (the scenario
model's own: field, value given, allowed range).

Who may do what (`app.auth.AccessPolicy`): bound to loopback everyone on the machine may
change state; bound to any other address every state-changing call needs
`Authorization: Bearer <operator token>` (401 without it, 403 with a wrong one), and with no
token configured the API is read-only (403). The token is never logged or echoed.
"""

import asyncio
import errno
import json
import math
import multiprocessing
import re
import secrets
import signal
import socket
import sys
import threading
import time
from collections import OrderedDict
from collections.abc import AsyncIterator
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from contextlib import asynccontextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from fastapi import Depends, FastAPI, HTTPException, Query, Request
from fastapi import Path as PathParam
from fastapi.exceptions import RequestValidationError
from fastapi.openapi.utils import get_openapi
from fastapi.responses import JSONResponse, RedirectResponse
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from pydantic import BaseModel, ConfigDict, Field, ValidationError
from starlette.requests import ClientDisconnect

from app.auth import AccessPolicy
from dynamics.scenario import (
    Scenario,
    ScenarioError,
    derive,
    field_range,
    load_scenario_dict,
    scenario_from_dict,
)

API_VERSION = "1"
NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,59}$")
"""A scenario name: a file stem in a scenarios folder (no separators, no '..')."""
KEY_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]{0,39}(\.[A-Za-z_][A-Za-z0-9_]{0,39}){0,4}$")
"""A dotted override key, e.g. mass.gross_kg."""
RUN_ID_RE = r"^[0-9a-f]{16}$"
CAMPAIGN_ID_RE = r"^[0-9a-f]{4,16}$"
RUN_STATES = ("queued", "running", "done", "failed")


@dataclass(frozen=True)
class ApiLimits:
    """Every limit of the API in one place (defaults suit a 2-core machine)."""

    max_body_bytes: int = 256 * 1024
    """Largest request body, bytes (beyond: 413)."""
    run_workers: int = 2
    """Worker processes flying runs at once."""
    max_pending_runs: int = 64
    """Runs queued or running at once (beyond: 429)."""
    max_runs_kept: int = 200
    """Finished runs kept in memory with their time series (the oldest are forgotten)."""
    max_trials: int = 2000
    """Trials of one campaign (beyond: 413)."""
    max_active_campaigns: int = 1
    """Campaigns running at once (beyond: 429)."""
    campaign_workers: int = 2
    """Processes of a running campaign."""
    max_wait_s: float = 30.0
    """Longest long-poll of GET /runs/{id}?wait_s=, s."""
    max_overrides: int = 100
    """Dotted overrides per request."""


class ApiPortBusyError(OSError):
    """The API's port is taken: the server does not move to another one."""


# ----------------------------------------------------------------------------- request models


JsonScalar = str | float | int | bool | None


class _RunEnvelope(BaseModel):
    model_config = ConfigDict(extra="forbid")

    scenario: dict[str, Any] | str | None = Field(
        default=None,
        description="a full scenario object, or the name of a shipped or user scenario "
        "(GET /scenarios); none: the embedded defaults",
    )
    overrides: dict[str, JsonScalar] = Field(
        default_factory=dict,
        description='dotted scenario keys and their values, e.g. {"mass.gross_kg": 95000}',
    )


class _CampaignEnvelope(_RunEnvelope):
    trials: int = Field(
        default=100, ge=1, description="trials of the campaign (this server's limit: 413 above)"
    )
    mass_3sigma_pct: float = Field(
        default=5.0, ge=0.0, le=30.0, description="3 sigma of the mass, % of nominal"
    )
    cg_3sigma_pct: float = Field(
        default=10.0, ge=0.0, le=60.0, description="3 sigma of the CG, % of nominal"
    )
    dist: Literal["normal", "uniform"] = "normal"
    takeoff_data: Literal["nominal", "actual"] = "nominal"
    seed: int | None = Field(
        default=None, ge=0, le=2**31 - 2, description="campaign seed; none: drawn and returned"
    )


ScenarioName = Annotated[str, Field(pattern=NAME_RE.pattern, description="a scenario name")]


class RunRequest(_RunEnvelope):
    """POST /runs: the scenario to fly (an object or a name) and dotted overrides."""

    scenario: Scenario | ScenarioName | None = None  # type: ignore[assignment]


class CampaignRequest(_CampaignEnvelope):
    """POST /campaigns: the nominal scenario and the statistical test's options."""

    scenario: Scenario | ScenarioName | None = None  # type: ignore[assignment]


# ----------------------------------------------------------------------------- helpers


class BadInputError(Exception):
    """Request input the API refuses with 422; one message per problem, each naming its field."""

    def __init__(self, problems: list[str]) -> None:
        super().__init__("\n".join(problems))
        self.problems = problems


def _problem(message: str) -> dict[str, str]:
    """A message as {field, message}: the field is what precedes the first ': '."""
    head, sep, _ = message.partition(": ")
    return {"field": head if sep and " " not in head else "(request)", "message": message}


def _bad_input_response(problems: list[str]) -> JSONResponse:
    return JSONResponse(status_code=422, content={"detail": [_problem(p) for p in problems]})


def _short_repr(v: Any, most: int = 80) -> str:
    r = repr(v)
    return r if len(r) <= most else r[: most - 3] + "..."


_UNION_TAG = re.compile(r"^(str|int|float|bool|none|(dict|list|literal|function-\w+)\[.*\])$")
"""A union member's tag in a pydantic error location (not a field name)."""


Bounds = dict[str, tuple[Any, Any]]


def _allowed_text(lo: Any, hi: Any) -> str:
    if lo is not None and hi is not None:
        return f" (allowed: {lo} to {hi})"
    if lo is not None:
        return f" (allowed: {lo} or more)"
    return f" (allowed: up to {hi})" if hi is not None else ""


def model_bounds(model: type[BaseModel]) -> Bounds:
    """The declared (low, high) bounds of a model's fields, by field name."""
    out: Bounds = {}
    for name in model.model_fields:
        rng = field_range((name,), root=model)
        if rng is not None:
            out[name] = rng
    return out


def format_request_errors(errors: list[Any], bounds: Bounds | None = None) -> list[str]:
    """One message per field of pydantic / FastAPI errors: the field, the value given, what
    is allowed (declared bounds when known; a union's alternatives joined in one message)."""
    by_field: dict[str, list[str]] = {}
    given: dict[str, str] = {}
    for e in errors:
        loc = [
            str(p)
            for p in e.get("loc", ())
            if p not in ("body", "query", "path", "header") and not _UNION_TAG.match(str(p))
        ]
        name = ".".join(loc) if loc else "(request)"
        ctx = e.get("ctx") or {}
        msg = str(e.get("msg", "invalid")).removeprefix("Value error, ")
        if bounds and name in bounds:
            allowed = _allowed_text(*bounds[name])
        elif any(k in ctx for k in ("ge", "gt", "le", "lt")):
            allowed = _allowed_text(ctx.get("ge", ctx.get("gt")), ctx.get("le", ctx.get("lt")))
        elif "pattern" in ctx:
            allowed = f" (allowed: matching {ctx['pattern']})"
        else:
            allowed = ""
        if e.get("type") == "extra_forbidden":
            msg = "unknown key"
        if e.get("type") != "missing":
            given[name] = f"; given {_short_repr(e.get('input'))}"
        msgs = by_field.setdefault(name, [])
        if msg + allowed not in msgs:
            msgs.append(msg + allowed)
    return [f"{k}: {' or '.join(v)}{given.get(k, '')}" for k, v in by_field.items()]


def route_bounds(request: Request) -> Bounds:
    """The declared bounds of the query and path parameters of the request's route."""
    route = request.scope.get("route")
    dep = getattr(route, "dependant", None)
    out: Bounds = {}
    for f in [*getattr(dep, "query_params", []), *getattr(dep, "path_params", [])]:
        lo = hi = None
        for m in getattr(f.field_info, "metadata", []):
            lo = getattr(m, "ge", getattr(m, "gt", lo))
            hi = getattr(m, "le", getattr(m, "lt", hi))
        if lo is not None or hi is not None:
            out[f.alias] = (lo, hi)
    return out


def jsonable(v: Any) -> Any:
    """A value with NaN and infinities as null, numpy scalars and arrays as Python ones."""
    if isinstance(v, dict):
        return {str(k): jsonable(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [jsonable(x) for x in v]
    if isinstance(v, np.ndarray):
        return jsonable(v.tolist())
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


async def read_json(request: Request, max_bytes: int) -> Any:
    """The request body as JSON, read at most max_bytes (413 beyond, 422 when not JSON)."""
    chunks, n = [], 0
    try:
        async for chunk in request.stream():
            n += len(chunk)
            if n > max_bytes:
                raise HTTPException(
                    413, f"request body over this server's limit of {max_bytes} bytes"
                )
            chunks.append(chunk)
    except ClientDisconnect:  # gone before the body was complete: nothing to answer
        raise HTTPException(400, "the client disconnected before the body was complete") from None
    raw = b"".join(chunks)
    if not raw.strip():
        raise BadInputError(["(body): empty; a JSON object is expected"])
    try:
        return json.loads(raw)
    except UnicodeDecodeError:
        raise BadInputError(["(body): not UTF-8 text; a JSON object is expected"]) from None
    except json.JSONDecodeError as exc:
        raise BadInputError(
            [f"(body): not valid JSON ({exc.msg} at character {exc.pos})"]
        ) from None
    except RecursionError:
        raise BadInputError(["(body): JSON nested too deeply"]) from None


# ----------------------------------------------------------------------------- scenarios


@dataclass(frozen=True)
class ScenarioEntry:
    """One scenario file the API may read: its name, file and folder."""

    name: str
    path: Path
    folder: str
    shipped: bool


class ScenarioIndex:
    """The scenario files under the shipped folder (and its subfolders) and the user folder.

    A name is looked up in a listing of these folders, never turned into a path: '../',
    absolute paths, encoded forms and names that are not file stems match nothing; a file
    (or symlink) whose real path lies outside its folder is not listed.
    """

    def __init__(self, shipped_dir: Path, user_dir: Path | None) -> None:
        self.shipped_dir = shipped_dir
        self.user_dir = user_dir

    @staticmethod
    def _real(p: Path) -> Path | None:
        try:
            return p.resolve(strict=True)
        except (OSError, RuntimeError):
            return None

    def entries(self) -> dict[str, ScenarioEntry]:
        """Every readable scenario by name (shipped, then its subfolders, then the user's)."""
        out: dict[str, ScenarioEntry] = {}
        shipped_root = self._real(self.shipped_dir)
        user_root = self._real(self.user_dir) if self.user_dir is not None else None

        def add(files: list[Path], root: Path, folder: str, shipped: bool) -> None:
            for p in files:
                real = self._real(p)
                if real is None or not real.is_file() or not real.is_relative_to(root):
                    continue
                if NAME_RE.match(p.stem) and ".." not in p.stem and p.stem not in out:
                    out[p.stem] = ScenarioEntry(p.stem, real, folder, shipped)

        if shipped_root is not None:
            add(sorted(self.shipped_dir.glob("*.toml")), shipped_root, "", True)
            for sub in sorted(q for q in self.shipped_dir.iterdir() if q.is_dir()):
                real_sub = self._real(sub)
                if real_sub is None or not real_sub.is_relative_to(shipped_root):
                    continue
                if user_root is not None and real_sub == user_root:
                    continue
                add(sorted(sub.glob("*.toml")), real_sub, sub.name, True)
        if user_root is not None:
            add(sorted(self.user_dir.glob("*.toml")), user_root, "user", False)  # type: ignore[union-attr]
        return out

    def find(self, name: str) -> ScenarioEntry | None:
        """The entry of that name, or None; BadInputError when it is not a valid name at all."""
        check_scenario_name(name)
        return self.entries().get(name.removesuffix(".toml"))


def check_scenario_name(name: str, field_name: str = "name") -> None:
    """BadInputError unless name is a plain scenario name (letters, digits, '_', '-', '.')."""
    stem = name.removesuffix(".toml")
    if not NAME_RE.match(stem) or ".." in stem:
        raise BadInputError(
            [
                f"{field_name}: {_short_repr(name)} is not a scenario name (allowed: 1 to 60 letters, "
                "digits, '_', '-', '.', starting with a letter or digit; no paths)"
            ]
        )


def _prefixed(prefix: str, problems: list[str]) -> list[str]:
    """Scenario messages with their field names put under a request field."""
    out = []
    for p in problems:
        p = p.removeprefix("(scenario)").lstrip(":").strip() if p.startswith("(scenario)") else p
        head, sep, _ = p.partition(": ")
        out.append(f"{prefix}.{p}" if sep and " " not in head else f"{prefix}: {p}")
    return out


def build_request_scenario(index: ScenarioIndex, env: _RunEnvelope) -> Scenario:
    """The scenario of a request: an object or a name, with the dotted overrides applied."""
    bad_keys = [k for k in env.overrides if not KEY_RE.match(k)]
    if bad_keys:
        raise BadInputError(
            [
                f"overrides: {_short_repr(k)} is not a dotted scenario key (e.g. mass.gross_kg)"
                for k in bad_keys
            ]
        )
    if isinstance(env.scenario, str):
        check_scenario_name(env.scenario, "scenario")
        entry = index.find(env.scenario)
        if entry is None:
            raise BadInputError(
                [f"scenario: no scenario named {env.scenario!r} (see GET /scenarios)"]
            )
        try:
            data = load_scenario_dict(entry.path)
        except ScenarioError:
            raise BadInputError(
                [f"scenario: the file of {env.scenario!r} cannot be read"]
            ) from None
        data.pop("expect", None)
    else:
        data = dict(env.scenario or {})
    try:
        sc = scenario_from_dict(data)
    except ScenarioError as exc:
        if isinstance(env.scenario, str):
            raise BadInputError(
                [
                    f"scenario: the file of {env.scenario!r} does not validate: {p}"
                    for p in exc.problems
                ]
            ) from None
        raise BadInputError(_prefixed("scenario", exc.problems)) from None
    if not env.overrides:
        return sc
    try:
        return derive(sc, dict(env.overrides))
    except ScenarioError as exc:
        raise BadInputError(_prefixed("overrides", exc.problems)) from None


# ----------------------------------------------------------------------------- runs


def _run_job(scenario_json: str) -> dict[str, Any]:
    """Fly one scenario in a worker process: its summary and time series, or an error."""
    try:
        from app.provenance import code_version
        from app.runner import run_scenario

        sc = scenario_from_dict(json.loads(scenario_json))
        r = run_scenario(sc)
        s = dict(r.summary)
        s["code_version"] = code_version()
        s["seed"] = sc.sim.seed
        return {"summary": s, "series": {k: np.asarray(v) for k, v in r.series.items()}}
    except ValueError as exc:  # e.g. a CG the loading cannot reach
        return {"error": f"bad input: {exc}"}
    except Exception as exc:
        return {"error": f"{type(exc).__name__}: {exc}"}


def utc_now() -> str:
    """The present time, ISO 8601 UTC."""
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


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

    def __init__(self, limits: ApiLimits) -> None:
        self.limits = limits
        self._lock = threading.Lock()
        self._runs: OrderedDict[str, RunRecord] = OrderedDict()
        self._queue: list[str] = []
        self._wake = threading.Condition(self._lock)
        self._pool: ProcessPoolExecutor | None = None
        self._closed = False
        self._threads = [
            threading.Thread(target=self._worker, name=f"api-run-{i}", daemon=True)
            for i in range(max(1, limits.run_workers))
        ]
        for t in self._threads:
            t.start()

    def _get_pool(self) -> ProcessPoolExecutor:
        with self._lock:
            if self._pool is None:
                self._pool = ProcessPoolExecutor(
                    max_workers=max(1, self.limits.run_workers),
                    mp_context=multiprocessing.get_context("spawn"),
                )
            return self._pool

    def submit(self, sc: Scenario) -> RunRecord:
        """Queue a run; QueueFullError when the queue is at its limit."""
        from app.runner import effective_scenario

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
                rec.status, rec.started_utc = "running", utc_now()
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
                self._evict()

    def _evict(self) -> None:
        finished = [k for k, r in self._runs.items() if r.status in ("done", "failed")]
        for k in finished[: max(0, len(finished) - self.limits.max_runs_kept)]:
            del self._runs[k]

    def close(self) -> None:
        """Stop the workers; queued runs fail with a reason, running ones are abandoned."""
        with self._lock:
            self._closed = True
            for rid in self._queue:
                self._runs[rid].status, self._runs[rid].reason = "failed", "the server stopped"
            self._queue.clear()
            self._wake.notify_all()
            pool, self._pool = self._pool, None
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)


# ----------------------------------------------------------------------------- campaigns


def _campaign_job(
    scenario_json: str,
    options: dict[str, Any],
    seed: int,
    db_path: str,
    workers: int,
    conn: Any,
) -> None:
    """A statistical campaign in its own process (stored trial by trial; resumable)."""
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    try:
        from app.campaign import StatsOptions, run_stats_campaign
        from app.results import ResultsDB

        sc = scenario_from_dict(json.loads(scenario_json))
        run_stats_campaign(
            sc, StatsOptions(**options), ResultsDB(Path(db_path)), seed=seed, workers=workers
        )
        conn.send(("done", ""))
    except Exception as exc:
        conn.send(("failed", f"{type(exc).__name__}: {exc}"))
    finally:
        conn.close()


@dataclass
class CampaignJob:
    """A campaign this server started, and its process."""

    id: str
    scenario_name: str
    trials: int
    seed: int
    options: dict[str, Any]
    status: str = "queued"
    reason: str = ""
    started_utc: str = field(default_factory=utc_now)
    process: Any = None


class CampaignBusyError(Exception):
    """As many campaigns are running as the limit allows."""


class CampaignManager:
    """Statistical campaigns started through the API, each in its own process."""

    def __init__(self, db_path: Path, limits: ApiLimits) -> None:
        from app.results import ResultsDB

        self.db_path = db_path
        self.db = ResultsDB(db_path)
        self.limits = limits
        self._lock = threading.Lock()
        self._jobs: dict[str, CampaignJob] = {}
        self._summaries: dict[str, dict[str, Any]] = {}

    def start(self, sc: Scenario, options: dict[str, Any], seed: int) -> tuple[CampaignJob, bool]:
        """Start (or resume) a campaign; (job, started) with started False when already
        complete in the database or already running here."""
        from app.campaign import campaign_id

        cid = campaign_id(sc, options, seed, "stats")
        with self._lock:
            job = self._jobs.get(cid)
            if job is not None and job.status in ("queued", "running"):
                return job, False
            camp = self.db.campaign(cid)
            if (
                camp is not None
                and camp.id == cid
                and len(self.db.done_indices(cid)) >= camp.trials
            ):
                done = CampaignJob(cid, sc.name, camp.trials, seed, options, status="done")
                return self._jobs.setdefault(cid, done), False
            active = sum(1 for j in self._jobs.values() if j.status in ("queued", "running"))
            if active >= self.limits.max_active_campaigns:
                raise CampaignBusyError(
                    f"{active} campaign(s) running (this server's limit is "
                    f"{self.limits.max_active_campaigns}); retry when it is done"
                )
            job = CampaignJob(cid, sc.name, int(options["trials"]), seed, options)
            self._jobs[cid] = job
            self._summaries.pop(cid, None)
        ctx = multiprocessing.get_context("spawn")
        parent, child = ctx.Pipe(duplex=False)
        proc = ctx.Process(
            target=_campaign_job,
            args=(
                sc.model_dump_json(),
                options,
                seed,
                str(self.db_path),
                self.limits.campaign_workers,
                child,
            ),
            daemon=False,
        )
        proc.start()
        child.close()
        job.process, job.status = proc, "running"
        threading.Thread(target=self._watch, args=(job, parent), daemon=True).start()
        return job, True

    def _watch(self, job: CampaignJob, conn: Any) -> None:
        job.process.join()
        msg: tuple[str, str] | None = None
        try:
            if conn.poll():
                msg = conn.recv()
        except (EOFError, OSError):
            msg = None
        with self._lock:
            if msg is not None:
                job.status, job.reason = msg
            else:
                job.status = "failed"
                job.reason = f"the campaign process ended with exit code {job.process.exitcode}"

    def job(self, cid: str) -> CampaignJob | None:
        """The API-started job of that id, or None."""
        with self._lock:
            return self._jobs.get(cid)

    def status(self, cid: str) -> dict[str, Any] | None:
        """A campaign's status and progress (from the database and the job), or None."""
        camp = self.db.campaign(cid)
        job = self.job(camp.id if camp is not None else cid)
        if camp is None and job is None:
            return None
        trials = camp.trials if camp is not None else job.trials  # type: ignore[union-attr]
        stored = len(self.db.done_indices(camp.id)) if camp is not None else 0
        if job is not None and job.status in ("queued", "running", "failed"):
            status, reason = job.status, job.reason
        elif stored >= trials:
            status, reason = "done", ""
        else:
            status, reason = "incomplete", "stored, not running: POST it again to resume"
        out: dict[str, Any] = {
            "id": camp.id if camp is not None else cid,
            "status": status,
            "reason": reason,
            "kind": camp.kind if camp is not None else "stats",
            "scenario": camp.scenario_name if camp is not None else job.scenario_name,  # type: ignore[union-attr]
            "seed": camp.seed if camp is not None else job.seed,  # type: ignore[union-attr]
            "options": camp.options if camp is not None else job.options,  # type: ignore[union-attr]
            "created_utc": camp.created_utc if camp is not None else job.started_utc,  # type: ignore[union-attr]
            "progress": {
                "stored": stored,
                "trials": trials,
                "fraction": round(stored / trials, 4) if trials else 1.0,
            },
            "links": {"self": f"/campaigns/{cid}", "trials": f"/campaigns/{cid}/trials"},
        }
        return out

    def summary(self, cid: str) -> dict[str, Any] | None:
        """The statistical summary of a complete campaign (cached), or None."""
        from app.campaign import stats_summary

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
            jobs = dict(self._jobs)
        for r in rows:
            j = jobs.get(r["id"])
            r["status"] = (
                j.status
                if j is not None and j.status in ("queued", "running", "failed")
                else ("done" if r["done"] >= r["trials"] else "incomplete")
            )
        extra = [
            {
                "id": j.id,
                "kind": "stats",
                "created_utc": j.started_utc,
                "scenario": j.scenario_name,
                "seed": j.seed,
                "trials": j.trials,
                "done": 0,
                "ok": 0,
                "status": j.status,
            }
            for j in jobs.values()
            if j.id not in known
        ]
        return extra + rows

    def close(self) -> None:
        """Stop running campaigns (each is resumable: POST it again)."""
        with self._lock:
            jobs = [j for j in self._jobs.values() if j.process is not None]
        for j in jobs:
            if j.process.is_alive():
                j.process.terminate()
        for j in jobs:
            j.process.join(timeout=15)
            if j.process.is_alive():
                j.process.kill()


# ----------------------------------------------------------------------------- the app


def _error_responses(*codes: int) -> dict[int | str, dict[str, Any]]:
    text = {
        401: "the operator token is needed (server bound beyond loopback)",
        403: "token refused, or the server is read-only",
        404: "not known",
        409: "not finished yet, or failed",
        413: "request body, or trials, over this server's limit",
        422: "bad input: one message per field",
        429: "too many runs or campaigns at once; retry later",
    }
    return {c: {"description": text[c]} for c in codes}


def _body_spec(model: type[BaseModel]) -> dict[str, Any]:
    return {
        "requestBody": {
            "required": True,
            "content": {
                "application/json": {"schema": {"$ref": f"#/components/schemas/{model.__name__}"}}
            },
        }
    }


class BodySizeLimit:
    """ASGI middleware: a declared Content-Length over the limit is answered 413 at once."""

    def __init__(self, app: Any, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    async def __call__(self, scope: Any, receive: Any, send: Any) -> None:
        if scope["type"] == "http":
            for k, v in scope.get("headers", ()):
                if k == b"content-length":
                    try:
                        n = int(v)
                    except ValueError:
                        n = -1
                    if n < 0 or n > self.max_bytes:
                        code, msg = (
                            (
                                413,
                                f"request body over this server's limit of {self.max_bytes} bytes",
                            )
                            if n > self.max_bytes
                            else (400, "Content-Length is not a number")
                        )
                        resp = JSONResponse(
                            status_code=code,
                            content={"detail": msg},
                            headers={"Connection": "close"},
                        )
                        await resp(scope, receive, send)
                        return
        await self.app(scope, receive, send)


def create_app(
    db_path: Path,
    access: AccessPolicy | None = None,
    limits: ApiLimits | None = None,
    shipped_dir: Path | None = None,
    user_dir: Path | None = None,
) -> FastAPI:
    """The API application: runs, campaigns (stored in db_path) and scenarios."""
    from app.cli import SCENARIOS_DIR, USER_SCENARIOS_DIR

    lim = limits or ApiLimits()
    policy = access or AccessPolicy("127.0.0.1", None)
    index = ScenarioIndex(shipped_dir or SCENARIOS_DIR, user_dir or USER_SCENARIOS_DIR)
    runs = RunManager(lim)
    campaigns = CampaignManager(db_path, lim)

    @asynccontextmanager
    async def lifespan(_: FastAPI) -> AsyncIterator[None]:
        yield
        await asyncio.to_thread(runs.close)
        await asyncio.to_thread(campaigns.close)

    app = FastAPI(
        title="Takeoff test stand API",
        version=API_VERSION,
        description=(
            "Runs and statistical campaigns of the takeoff stand over its scenario model. "
            "State-changing calls need `Authorization: Bearer <operator token>` when the "
            "server is bound beyond loopback."
        ),
        lifespan=lifespan,
        redirect_slashes=False,
    )
    app.state.runs, app.state.campaigns, app.state.index = runs, campaigns, index
    app.state.limits, app.state.access = lim, policy
    app.add_middleware(BodySizeLimit, max_bytes=lim.max_body_bytes)
    bearer = HTTPBearer(auto_error=False, description="the operator token")

    def operator(
        creds: Annotated[HTTPAuthorizationCredentials | None, Depends(bearer)],
    ) -> None:
        """Refuse a state change the access policy does not allow (401 / 403)."""
        if policy.open:
            return
        if policy.read_only:
            raise HTTPException(
                403,
                "this server is read-only: it is bound beyond loopback and no operator token "
                "is configured (STAND_OPERATOR_TOKEN or STAND_OPERATOR_TOKEN_FILE)",
            )
        if creds is None or not creds.credentials:
            raise HTTPException(
                401,
                "this call changes state: send the operator token as 'Authorization: Bearer <token>'",
                headers={"WWW-Authenticate": "Bearer"},
            )
        if not policy.allows(creds.credentials):
            raise HTTPException(403, "the operator token was refused")

    @app.exception_handler(BadInputError)
    async def _bad(_: Request, exc: BadInputError) -> JSONResponse:
        return _bad_input_response(exc.problems)

    @app.exception_handler(RequestValidationError)
    async def _invalid(request: Request, exc: RequestValidationError) -> JSONResponse:
        return _bad_input_response(format_request_errors(list(exc.errors()), route_bounds(request)))

    def envelope(model: type[_RunEnvelope], raw: Any) -> Any:
        if not isinstance(raw, dict):
            raise BadInputError([f"(body): a JSON object is expected; given {type(raw).__name__}"])
        try:
            env = model.model_validate(raw)
        except ValidationError as err:
            raise BadInputError(
                format_request_errors(list(err.errors()), model_bounds(model))
            ) from None
        if len(env.overrides) > lim.max_overrides:
            raise BadInputError(
                [f"overrides: {len(env.overrides)} keys (allowed: 0 to {lim.max_overrides})"]
            )
        return env

    # ------------------------------------------------------------------ runs

    @app.post(
        "/runs",
        status_code=202,
        dependencies=[Depends(operator)],
        openapi_extra=_body_spec(RunRequest),
        responses=_error_responses(401, 403, 413, 422, 429),
        summary="Submit a takeoff to fly",
    )
    async def submit_run(request: Request) -> JSONResponse:
        """Queue a run of a scenario (object or name, plus overrides); 202 with its id."""
        env = envelope(_RunEnvelope, await read_json(request, lim.max_body_bytes))
        sc = build_request_scenario(index, env)
        try:
            rec = runs.submit(sc)
        except QueueFullError as exc:
            raise HTTPException(429, str(exc), headers={"Retry-After": "2"}) from None
        return JSONResponse(
            status_code=202, content=rec.public(), headers={"Location": f"/runs/{rec.id}"}
        )

    @app.get("/runs", summary="Runs kept by this server, newest first")
    def list_runs(
        status: Literal["queued", "running", "done", "failed"] | None = None,
        limit: Annotated[int, Query(ge=1, le=1000)] = 100,
    ) -> dict[str, Any]:
        """The runs this server keeps (the last ApiLimits.max_runs_kept finished ones)."""
        return {"runs": runs.listing(status, limit), "counts": runs.counts()}

    RunId = Annotated[str, PathParam(pattern=RUN_ID_RE, description="a run id (16 hex digits)")]

    def _run_or_404(run_id: str) -> RunRecord:
        rec = runs.get(run_id)
        if rec is None:
            raise HTTPException(
                404,
                f"run {run_id}: not known (never submitted, or forgotten: this server keeps "
                f"the last {lim.max_runs_kept} finished runs)",
            )
        return rec

    @app.get("/runs/{run_id}", responses=_error_responses(404, 422), summary="A run's status")
    async def get_run(
        request: Request,
        run_id: RunId,
        wait_s: Annotated[
            float,
            Query(ge=0.0, le=lim.max_wait_s, description="wait up to this long for the end, s"),
        ] = 0.0,
    ) -> dict[str, Any]:
        """Status: queued, running, done or failed (with its reason)."""
        rec = _run_or_404(run_id)
        deadline = time.monotonic() + wait_s
        while rec.status in ("queued", "running") and time.monotonic() < deadline:
            await asyncio.sleep(0.05)
            if await request.is_disconnected():
                break
        return rec.public()

    def _finished(run_id: str) -> RunRecord:
        rec = _run_or_404(run_id)
        if rec.status != "done":
            raise HTTPException(
                409,
                f"run {run_id} is {rec.status}"
                + (f": {rec.reason}" if rec.reason else "; poll GET /runs/{id} until done"),
            )
        return rec

    @app.get("/runs/{run_id}/summary", responses=_error_responses(404, 409, 422))
    def run_summary(run_id: RunId) -> dict[str, Any]:
        """The run's summary: the same object as `python -m app run --json`."""
        out: dict[str, Any] = jsonable(_finished(run_id).summary)
        return out

    @app.get("/runs/{run_id}/timeseries", responses=_error_responses(404, 409, 422))
    def run_timeseries(
        run_id: RunId,
        columns: Annotated[
            str | None, Query(max_length=4000, description="comma-separated names; none: all")
        ] = None,
        max_points: Annotated[
            int | None, Query(ge=2, le=100_000, description="decimate to at most this many")
        ] = None,
    ) -> dict[str, Any]:
        """The time series as JSON columns (SI; NaN as null), decimated if asked."""
        rec = _finished(run_id)
        ser = rec.series or {}
        names = list(ser) if not columns else [c.strip() for c in columns.split(",") if c.strip()]
        unknown = [c for c in names if c not in ser]
        if unknown:
            raise BadInputError(
                [f"columns: unknown {_short_repr(unknown)} (allowed: {', '.join(sorted(ser))})"]
            )
        n = len(ser["t_s"]) if "t_s" in ser else 0
        idx = np.arange(n)
        if max_points is not None and n > max_points:
            idx = np.unique(np.round(np.linspace(0, n - 1, max_points)).astype(int))
        return {
            "id": rec.id,
            "samples_total": n,
            "samples": len(idx),
            "columns": {c: jsonable(np.asarray(ser[c])[idx]) for c in names},
        }

    # ------------------------------------------------------------------ campaigns

    CampaignId = Annotated[
        str, PathParam(pattern=CAMPAIGN_ID_RE, description="campaign id or a unique prefix")
    ]

    @app.post(
        "/campaigns",
        status_code=202,
        dependencies=[Depends(operator)],
        openapi_extra=_body_spec(CampaignRequest),
        responses=_error_responses(401, 403, 413, 422, 429),
        summary="Start (or resume) a statistical campaign",
    )
    async def start_campaign(request: Request) -> JSONResponse:
        """The paper's statistical test on a scenario: random mass and CG, N trials, stored."""
        env = envelope(_CampaignEnvelope, await read_json(request, lim.max_body_bytes))
        if env.trials > lim.max_trials:
            raise HTTPException(
                413,
                f"trials: {env.trials} is over this server's limit of {lim.max_trials} per campaign "
                "(run larger campaigns with `python -m app campaign stats`)",
            )
        sc = build_request_scenario(index, env)
        seed = env.seed if env.seed is not None else secrets.randbelow(2**31 - 1)
        options = {
            "trials": env.trials,
            "mass_3sigma_pct": env.mass_3sigma_pct,
            "cg_3sigma_pct": env.cg_3sigma_pct,
            "dist": env.dist,
            "takeoff_data": env.takeoff_data,
        }
        from app.campaign import StatsOptions

        options = asdict(StatsOptions(**options))  # the campaign's own key order and fields
        try:
            job, started = await asyncio.to_thread(campaigns.start, sc, options, seed)
        except CampaignBusyError as exc:
            raise HTTPException(429, str(exc), headers={"Retry-After": "10"}) from None
        body = await asyncio.to_thread(campaigns.status, job.id) or {"id": job.id}
        return JSONResponse(
            status_code=202 if started or job.status != "done" else 200,
            content=body,
            headers={"Location": f"/campaigns/{job.id}"},
        )

    @app.get("/campaigns", summary="Campaigns in the results database, newest first")
    def list_campaigns() -> dict[str, Any]:
        """Every campaign stored (and those starting), with progress and status."""
        return {"campaigns": campaigns.listing(), "db": str(db_path)}

    @app.get("/campaigns/{campaign_id}", responses=_error_responses(404, 422))
    def get_campaign(campaign_id: CampaignId) -> dict[str, Any]:
        """Status, progress and, once complete, the statistical summary."""
        st = campaigns.status(campaign_id)
        if st is None:
            raise HTTPException(404, f"campaign {campaign_id}: not in {db_path.name}")
        st["summary"] = campaigns.summary(st["id"]) if st["status"] == "done" else None
        return st

    @app.get("/campaigns/{campaign_id}/trials", responses=_error_responses(404, 422))
    def campaign_trials(
        campaign_id: CampaignId,
        offset: Annotated[int, Query(ge=0, le=10_000_000)] = 0,
        limit: Annotated[int, Query(ge=1, le=5000)] = 500,
    ) -> dict[str, Any]:
        """The stored trials (inputs drawn, seed, outputs, status), by index."""
        camp = campaigns.db.campaign(campaign_id)
        if camp is None:
            if campaigns.job(campaign_id) is not None:
                return {"id": campaign_id, "total": 0, "offset": offset, "trials": []}
            raise HTTPException(404, f"campaign {campaign_id}: not in {db_path.name}")
        rows = campaigns.db.trials(camp.id)
        return {
            "id": camp.id,
            "total": len(rows),
            "offset": offset,
            "trials": jsonable(rows[offset : offset + limit]),
        }

    # ------------------------------------------------------------------ scenarios

    @app.get("/scenarios", summary="Shipped and user scenarios by name")
    def list_scenarios() -> dict[str, Any]:
        """The scenario names a run or campaign may name."""
        return {
            "scenarios": [
                {"name": e.name, "folder": e.folder, "shipped": e.shipped}
                for e in index.entries().values()
            ]
        }

    @app.get("/scenarios/{name}", responses=_error_responses(404, 422))
    def get_scenario(name: Annotated[str, PathParam(max_length=200)]) -> dict[str, Any]:
        """A scenario by name: its validated content (or the file's problems) and [expect]."""
        entry = index.find(name)
        if entry is None:
            raise HTTPException(404, f"scenario {name!r}: not in the scenarios folders")
        try:
            data = load_scenario_dict(entry.path)
        except ScenarioError:
            raise HTTPException(404, f"scenario {name!r}: the file cannot be read") from None
        expect = data.pop("expect", None)
        try:
            sc: dict[str, Any] | None = scenario_from_dict(data).model_dump(mode="json")
            problems: list[str] = []
        except ScenarioError as exc:
            sc, problems = None, exc.problems
        return jsonable(
            {
                "name": entry.name,
                "folder": entry.folder,
                "shipped": entry.shipped,
                "valid": sc is not None,
                "problems": problems,
                "scenario": sc,
                "expect": expect,
            }
        )

    @app.get("/", include_in_schema=False)
    def root_redirect() -> RedirectResponse:
        """The printed URL leads to the browsable API document."""
        return RedirectResponse("/docs")

    @app.get("/health", summary="Liveness and load")
    def health() -> dict[str, Any]:
        """The server answers: runs per status, the access mode, the limits."""
        return {
            "status": "ok",
            "runs": runs.counts(),
            "access": "open" if policy.open else ("read-only" if policy.read_only else "token"),
            "limits": asdict(lim),
        }

    def openapi() -> dict[str, Any]:
        if app.openapi_schema:
            return app.openapi_schema
        doc = get_openapi(
            title=app.title, version=app.version, description=app.description, routes=app.routes
        )
        comps = doc.setdefault("components", {}).setdefault("schemas", {})
        for m in (RunRequest, CampaignRequest):
            s = m.model_json_schema(ref_template="#/components/schemas/{model}")
            comps.update(s.pop("$defs", {}))
            comps[m.__name__] = s
        app.openapi_schema = doc
        return doc

    app.openapi = openapi  # type: ignore[method-assign]
    return app


# ----------------------------------------------------------------------------- serving


def bind_api_socket(host: str, port: int) -> socket.socket:
    """A listening-ready socket on host:port; ApiPortBusyError naming the port when taken."""
    # IPPROTO_TCP named: asyncio then sets TCP_NODELAY on each connection (no 40 ms stalls
    # of Nagle against delayed ACKs on keep-alive connections)
    s = socket.socket(
        socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM, socket.IPPROTO_TCP
    )
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    try:
        s.bind((host, port))
    except OSError as exc:
        s.close()
        if exc.errno in (errno.EADDRINUSE, errno.EACCES):
            raise ApiPortBusyError(
                exc.errno,
                f"port {port} on {host} is busy (another program is listening there); "
                "stop it or choose another with --api-port",
            ) from None
        raise
    s.set_inheritable(True)
    return s


class ApiServer:
    """The API on uvicorn in a thread of this process; stop() ends it."""

    def __init__(self, app: FastAPI, host: str, port: int, log_level: str = "warning") -> None:
        import uvicorn

        self.host = host
        self.sock = bind_api_socket(host, port)
        self.port = int(self.sock.getsockname()[1])
        cfg = uvicorn.Config(
            app,
            log_level=log_level,
            access_log=False,
            timeout_graceful_shutdown=5,
            lifespan="on",
        )
        self.server = uvicorn.Server(cfg)
        self.thread = threading.Thread(
            target=self.server.run, kwargs={"sockets": [self.sock]}, name="api", daemon=True
        )

    @property
    def url(self) -> str:
        """The address to open (loopback shown for a wildcard bind)."""
        h = "127.0.0.1" if self.host in ("0.0.0.0", "") else self.host
        h = f"[{h}]" if ":" in h else h
        return f"http://{h}:{self.port}/"

    def start(self, timeout_s: float = 20.0) -> None:
        """Start serving; returns once uvicorn listens (RuntimeError if it does not)."""
        self.thread.start()
        t_end = time.monotonic() + timeout_s
        while not self.server.started:
            if not self.thread.is_alive() or time.monotonic() > t_end:
                raise RuntimeError("the API server did not start")
            time.sleep(0.02)

    def stop(self, timeout_s: float = 30.0) -> None:
        """Ask uvicorn to exit, wait for it (runs and campaigns stopped by its shutdown)."""
        self.server.should_exit = True
        if self.thread.is_alive():
            self.thread.join(timeout_s)
        self.sock.close()
