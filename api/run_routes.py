"""The API's run calls: submit a takeoff, follow it, read its summary and time series.

No `from __future__ import annotations`: FastAPI reads the routes' annotations at run time,
and they name this module's limits.
"""

import asyncio
import time
from typing import Annotated, Any, Literal

import numpy as np
from fastapi import APIRouter, Depends, HTTPException, Query, Request
from fastapi import Path as PathParam
from fastapi.responses import JSONResponse

from api.context import ApiContext
from api.errors import BadInputError, body_spec, error_responses, short_repr
from api.requests import RunEnvelope, RunRequest, prefixed, request_scenario
from api.runs import QueueFullError, RunRecord, retention_text
from dynamics.scenario_input import ScenarioError
from services.output import jsonable
from services.results import ResultsDatabaseError

RUN_ID_RE = r"^[0-9a-f]{16}$"
RunId = Annotated[str, PathParam(pattern=RUN_ID_RE, description="a run id (16 hex digits)")]


def run_routes(ctx: ApiContext) -> APIRouter:
    """POST /runs, GET /runs, /runs/{id}, /runs/{id}/summary, /runs/{id}/timeseries."""
    r = APIRouter()
    runs, lim = ctx.runs, ctx.limits

    @r.post(
        "/runs",
        status_code=202,
        dependencies=[Depends(ctx.operator_check())],
        openapi_extra=body_spec(RunRequest),
        responses=error_responses(401, 403, 413, 415, 422, 429, 503),
        summary="Submit a takeoff to fly",
    )
    async def submit_run(request: Request) -> JSONResponse:
        """Queue a run of a scenario (object or name, plus overrides); 202 with its id."""
        env = await ctx.envelope(RunEnvelope, request)
        sc = request_scenario(ctx.library, env)
        try:
            rec = runs.submit(sc)
        except QueueFullError as exc:
            raise HTTPException(429, str(exc), headers={"Retry-After": "2"}) from None
        except ResultsDatabaseError as exc:  # nothing queued: it could not be stored
            raise HTTPException(503, f"run not accepted: {exc}") from None
        except ScenarioError as exc:  # the defaults file's correction refuses its coefficients
            raise BadInputError(prefixed("scenario", exc.problems)) from None
        return JSONResponse(
            status_code=202, content=rec.public(), headers={"Location": f"/runs/{rec.id}"}
        )

    @r.get(
        "/runs", responses=error_responses(422), summary="Runs kept by this server, newest first"
    )
    def list_runs(
        status: Literal["queued", "running", "done", "failed"] | None = None,
        limit: Annotated[int, Query(ge=1, le=1000)] = 100,
    ) -> dict[str, Any]:
        """The runs this server keeps, and its retention rule (ApiLimits.max_runs_kept...)."""
        return {
            "runs": runs.listing(status, limit),
            "counts": runs.counts(),
            "retention": retention_text(lim),
        }

    def run_or_404(run_id: str) -> RunRecord:
        rec = runs.get(run_id)
        if rec is None:
            raise HTTPException(
                404,
                f"run {run_id}: not known (never submitted, or forgotten: {retention_text(lim)})",
            )
        return rec

    @r.get("/runs/{run_id}", responses=error_responses(404, 422), summary="A run's status")
    async def get_run(
        request: Request,
        run_id: RunId,
        wait_s: Annotated[
            float,
            Query(ge=0.0, le=lim.max_wait_s, description="wait up to this long for the end, s"),
        ] = 0.0,
    ) -> dict[str, Any]:
        """Status: queued, running, done or failed (with its reason)."""
        rec = run_or_404(run_id)
        deadline = time.monotonic() + wait_s
        while rec.status in ("queued", "running") and time.monotonic() < deadline:
            await asyncio.sleep(0.05)
            if await request.is_disconnected():
                break
        return rec.public()

    def finished(run_id: str) -> RunRecord:
        rec = run_or_404(run_id)
        if rec.status != "done":
            raise HTTPException(
                409,
                f"run {run_id} is {rec.status}"
                + (f": {rec.reason}" if rec.reason else "; poll GET /runs/{id} until done"),
            )
        return rec

    @r.get("/runs/{run_id}/summary", responses=error_responses(404, 409, 422))
    def run_summary(run_id: RunId) -> dict[str, Any]:
        """The run's summary: the same object as `python -m app run --json`."""
        out: dict[str, Any] = jsonable(finished(run_id).summary)
        return out

    @r.get("/runs/{run_id}/timeseries", responses=error_responses(404, 409, 410, 422))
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
        rec = finished(run_id)
        if rec.series is None:
            raise HTTPException(
                410,
                f"run {run_id}: its time series is no longer kept ({retention_text(lim)}); "
                f"its summary is at /runs/{run_id}/summary",
            )
        ser = rec.series
        names = list(ser) if not columns else [c.strip() for c in columns.split(",") if c.strip()]
        unknown = [c for c in names if c not in ser]
        if unknown:
            raise BadInputError(
                [f"columns: unknown {short_repr(unknown)} (allowed: {', '.join(sorted(ser))})"]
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

    return r
